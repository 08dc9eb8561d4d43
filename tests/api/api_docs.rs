//! `GET /api/docs`: the spec in a browser, from the Swagger UI built into the binary. No token is
//! needed (like the spec), and the page asks for nothing but this server's own files.

use reqwest::header::{CONTENT_TYPE, ETAG, IF_NONE_MATCH};
use reqwest::{Client, StatusCode};

use crate::common;

/// The values of every `src="…"` and `href="…"` in `html`.
fn references(html: &str) -> Vec<String> {
    let mut out = Vec::new();
    for attr in ["src=\"", "href=\""] {
        for piece in html.split(attr).skip(1) {
            out.push(piece.split('"').next().unwrap().to_string());
        }
    }
    out
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_docs_page_renders_the_spec_from_this_server_only() {
    let base = common::start(common::config("api-docs", "page", Some("secret"))).await;
    let c = Client::new();
    let res = c.get(format!("{base}/api/docs")).send().await.unwrap();
    assert_eq!(res.status(), StatusCode::OK, "no token needed");
    assert!(res.headers()[CONTENT_TYPE].to_str().unwrap().starts_with("text/html"), "{:?}", res.headers());
    let etag = res.headers()[ETAG].to_str().unwrap().to_string();
    let page = res.text().await.unwrap();
    assert!(page.contains("SwaggerUIBundle") && page.contains(r#"url: "/api/openapi.yaml""#), "{page}");
    // The same page as the static file, and it revalidates.
    assert_eq!(c.get(format!("{base}/docs.html")).send().await.unwrap().text().await.unwrap(), page);
    let res = c.get(format!("{base}/api/docs")).header(IF_NONE_MATCH, &etag).send().await.unwrap();
    assert_eq!(res.status(), StatusCode::NOT_MODIFIED);

    // Only same-origin references (paths from the root), each served with its type.
    let refs = references(&page);
    assert!(refs.len() >= 2, "{refs:?}");
    let mut scripts = 0;
    for r in &refs {
        assert!(r.starts_with('/') && !r.starts_with("//") && !r.contains("://"), "{r} is not on this server");
        let res = c.get(format!("{base}{r}")).send().await.unwrap();
        assert_eq!(res.status(), StatusCode::OK, "{r}");
        let media = res.headers()[CONTENT_TYPE].to_str().unwrap().to_string();
        if r.ends_with(".js") {
            assert!(media.starts_with("text/javascript") || media.starts_with("application/javascript"), "{r}: {media}");
            assert!(res.text().await.unwrap().contains("SwaggerUIBundle"), "{r} is the viewer");
            scripts += 1;
        } else if r.ends_with(".css") {
            assert!(media.starts_with("text/css"), "{r}: {media}");
        }
    }
    assert_eq!(scripts, 1, "{refs:?}");
    // What it loads: the spec, without a token; and the viewer's licence is served beside it.
    assert_eq!(c.get(format!("{base}/api/openapi.yaml")).send().await.unwrap().status(), StatusCode::OK);
    assert_eq!(c.get(format!("{base}/vendor/swagger-ui/LICENSE")).send().await.unwrap().status(), StatusCode::OK);
    // The rest of the API still wants the token.
    assert_eq!(c.get(format!("{base}/api/rockets")).send().await.unwrap().status(), StatusCode::UNAUTHORIZED);
}

/// `GET /api/schemas/design.json`: the design format's JSON Schema, without a token (it holds no
/// data), as the library generates it, and a design posted by the page passes it.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_design_schema_is_served_without_a_token() {
    let base = common::start(common::config("api-docs", "schema", Some("secret"))).await;
    let res = Client::new().get(format!("{base}/api/schemas/design.json")).send().await.unwrap();
    assert_eq!(res.status(), StatusCode::OK);
    assert_eq!(res.headers()[CONTENT_TYPE], "application/schema+json");
    let served: serde_json::Value = res.json().await.unwrap();
    assert_eq!(served, tolplan::rocket::schema::design_schema());
    assert_eq!(served["$id"], "/api/schemas/design.json");
    let validator = jsonschema::validator_for(&served).unwrap();
    assert!(validator.is_valid(&served["examples"][0]), "the schema's own example validates");
}
