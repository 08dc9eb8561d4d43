//! The API as an HTTP client expects it: every error an RFC 9457 problem (axum's own refusals
//! included), `Location` on what a POST creates, lists paged by an opaque cursor with nothing
//! missed or repeated while rows are added, strong ETags with 304 on finished evaluations, and a
//! cost table's `If-Match` and idempotent `PUT`.

use std::collections::BTreeSet;

use reqwest::header::{ALLOW, CACHE_CONTROL, CONTENT_TYPE, ETAG, IF_MATCH, IF_NONE_MATCH, LOCATION};
use reqwest::{Client, StatusCode};
use serde_json::{Value, json};

use crate::common;

const MIX: &str = r#"{"warhead": "SQ", "warhead_chamber": "HQ", "propellant": 1.4, "nozzle": "LQ"}"#;

/// The body of a problem response, after checking its media type and members.
async fn problem(res: reqwest::Response, status: StatusCode) -> Value {
    assert_eq!(res.status(), status);
    let media = res.headers()[CONTENT_TYPE].to_str().unwrap().to_string();
    assert_eq!(media, "application/problem+json", "{status}");
    let v: Value = res.json().await.unwrap();
    assert_eq!(v["type"], "about:blank", "{v}");
    assert_eq!(v["status"], status.as_u16(), "{v}");
    assert_eq!(v["title"], status.canonical_reason().unwrap(), "{v}");
    assert!(v["detail"].as_str().is_some_and(|d| !d.is_empty()), "{v}");
    assert!(v["code"].is_string(), "{v}");
    v
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn every_error_is_a_problem_document() {
    let base = common::start(common::config("conventions", "problems", None)).await;
    let c = Client::new();

    // A path id that is not a number: axum's rejection was text/plain.
    let v = problem(c.get(format!("{base}/api/evaluations/abc")).send().await.unwrap(), StatusCode::BAD_REQUEST).await;
    assert_eq!(v["field"], "id", "{v}");
    assert!(v["detail"].as_str().unwrap().contains("abc"), "{v}");
    // A method the route does not take: the 405 was empty; it keeps its Allow header.
    let res = c.delete(format!("{base}/api/rockets")).send().await.unwrap();
    let allow = res.headers()[ALLOW].to_str().unwrap().to_string();
    assert!(allow.contains("GET") && allow.contains("POST"), "{allow}");
    let v = problem(res, StatusCode::METHOD_NOT_ALLOWED).await;
    assert_eq!(v["code"], "method_not_allowed");
    assert!(v["detail"].as_str().unwrap().contains("DELETE"), "{v}");
    // An unknown route under /api, and a file the page does not have.
    let v = problem(c.get(format!("{base}/api/no-such-thing")).send().await.unwrap(), StatusCode::NOT_FOUND).await;
    assert_eq!(v["code"], "not_found");
    problem(c.get(format!("{base}/no-such-file.js")).send().await.unwrap(), StatusCode::NOT_FOUND).await;
    // A body declared over the limit, its head sent alone (the server answers before the body, so
    // a client still writing it would see a broken pipe).
    let raw = {
        use tokio::io::{AsyncReadExt, AsyncWriteExt};
        let mut s = tokio::net::TcpStream::connect(base.trim_start_matches("http://")).await.unwrap();
        let head = format!(
            "POST /api/cost-tables?name=x&currency=EUR HTTP/1.1\r\nhost: x\r\ncontent-type: text/csv\r\ncontent-length: {}\r\nconnection: close\r\n\r\n",
            5 << 20
        );
        s.write_all(head.as_bytes()).await.unwrap();
        let mut out = String::new();
        let _ = s.read_to_string(&mut out).await;
        out
    };
    assert!(raw.starts_with("HTTP/1.1 413"), "{raw}");
    assert!(raw.to_ascii_lowercase().contains("content-type: application/problem+json"), "{raw}");
    assert!(raw.contains(r#""code":"payload_too_large""#), "{raw}");
    // Our own errors keep their field.
    let res = c.post(format!("{base}/api/evaluations")).json(&json!({"mix": 5})).send().await.unwrap();
    let v = problem(res, StatusCode::BAD_REQUEST).await;
    assert!(v["field"].as_str().unwrap().starts_with("mix"), "{v}");
    // A successful answer is still plain JSON.
    let res = c.get(format!("{base}/api/health")).send().await.unwrap();
    assert_eq!(res.headers()[CONTENT_TYPE], "application/json");
}

/// Follows a `Location` and returns the resource there.
async fn follow(c: &Client, base: &str, res: reqwest::Response, expect: StatusCode, prefix: &str) -> Value {
    assert_eq!(res.status(), expect);
    let location = res.headers().get(LOCATION).unwrap_or_else(|| panic!("no Location on {prefix}")).to_str().unwrap().to_string();
    assert!(location.starts_with(prefix), "{location}");
    let created: Value = res.json().await.unwrap();
    let id = created.get("id").or(created.get("evaluation_id")).unwrap().as_i64().unwrap();
    assert_eq!(location, format!("{prefix}{id}"));
    let there = c.get(format!("{base}{location}")).send().await.unwrap();
    assert_eq!(there.status(), StatusCode::OK, "{location}");
    there.json().await.unwrap()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn what_a_post_creates_has_a_location() {
    let base = common::start(common::config("conventions", "location", None)).await;
    let c = Client::new();
    let mut design: Value = c.get(format!("{base}/api/rockets/reference")).send().await.unwrap().json().await.unwrap();
    design["design"]["name"] = json!("located");
    let res = c.post(format!("{base}/api/rockets")).json(&json!({"design": design["design"]})).send().await.unwrap();
    follow(&c, &base, res, StatusCode::CREATED, "/api/rockets/").await;
    let res = c.post(format!("{base}/api/cost-tables")).json(&json!({"name": "t", "table": common::table(95.0)})).send().await.unwrap();
    let table = follow(&c, &base, res, StatusCode::CREATED, "/api/cost-tables/").await;
    let body: Value = serde_json::from_str(&format!(r#"{{"mix": {MIX}, "samples": 8, "seed": 2}}"#)).unwrap();
    let res = c.post(format!("{base}/api/evaluations")).json(&body).send().await.unwrap();
    follow(&c, &base, res, StatusCode::ACCEPTED, "/api/evaluations/").await;
    let res = c.post(format!("{base}/api/surfaces")).json(&json!({})).send().await.unwrap();
    let status = res.status();
    follow(&c, &base, res, status, "/api/surfaces/").await;
    let goal = json!({"cost_table_id": table["id"], "target_area_m2": 60000.0, "samples": 8});
    let res = c.post(format!("{base}/api/optimisations")).json(&goal).send().await.unwrap();
    let status = res.status();
    assert!(status == StatusCode::CREATED || status == StatusCode::ACCEPTED, "{status}");
    follow(&c, &base, res, status, "/api/optimisations/").await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_hundred_and_fifty_jobs_are_listed_in_pages_of_fifty_with_none_missing_or_repeated() {
    let mut config = common::config("conventions", "pages", None);
    config.max_queue = 400;
    let base = common::start(config).await;
    let c = Client::new();
    let submit = |seed: u64| {
        let c = c.clone();
        let url = format!("{base}/api/evaluations");
        async move {
            let body: Value = serde_json::from_str(&format!(r#"{{"mix": {MIX}, "samples": 4, "seed": {seed}}}"#)).unwrap();
            let res = c.post(url).json(&body).send().await.unwrap();
            assert_eq!(res.status(), StatusCode::ACCEPTED);
            res.json::<Value>().await.unwrap()["job"]["id"].as_i64().unwrap()
        }
    };
    let mut posted = BTreeSet::new();
    for seed in 0..150 {
        posted.insert(submit(seed).await);
    }
    let mut seen = Vec::new();
    let mut url = format!("{base}/api/jobs?limit=50");
    let mut pages = 0;
    loop {
        let page = common::get_json(&c, &url).await;
        let jobs = page["jobs"].as_array().unwrap();
        assert!(jobs.len() <= 50);
        seen.extend(jobs.iter().map(|j| j["id"].as_i64().unwrap()));
        pages += 1;
        if pages == 1 {
            // Jobs added between pages come before the cursor (newest first): they do not shift it.
            for seed in 1000..1005 {
                submit(seed).await;
            }
        }
        match page["next"].as_str() {
            Some(cursor) => url = format!("{base}/api/jobs?limit=50&cursor={cursor}"),
            None => break,
        }
    }
    assert_eq!(pages, 3, "150 jobs in pages of 50");
    let unique: BTreeSet<i64> = seen.iter().copied().collect();
    assert_eq!(unique.len(), seen.len(), "no job is listed twice");
    assert_eq!(unique, posted, "every job posted before the first page is listed, and nothing else");
    assert!(seen.windows(2).all(|w| w[0] > w[1]), "newest first");

    // The default page is 50; the other lists page the same way.
    let page = common::get_json(&c, &format!("{base}/api/jobs")).await;
    assert_eq!(page["jobs"].as_array().unwrap().len(), 50);
    let page = common::get_json(&c, &format!("{base}/api/evaluations?limit=100")).await;
    assert_eq!(page["evaluations"].as_array().unwrap().len(), 100);
    assert!(page["evaluations"][0]["impacts"].is_null());
    let rest = common::get_json(&c, &format!("{base}/api/evaluations?limit=100&cursor={}", page["next"].as_str().unwrap())).await;
    assert_eq!(rest["evaluations"].as_array().unwrap().len(), 55);
    assert!(rest["next"].is_null());
    // A filter: every job is queued or done by now, none failed.
    let failed = common::get_json(&c, &format!("{base}/api/jobs?state=failed")).await;
    assert_eq!(failed["jobs"].as_array().unwrap().len(), 0);

    // Unknown parameters, limits out of range, a cursor of another list and a foreign filter: 400.
    let jobs_cursor = c.get(format!("{base}/api/jobs?limit=1")).send().await.unwrap().json::<Value>().await.unwrap()["next"].clone();
    for (query, field) in [
        ("/api/jobs?offset=50", "offset"),
        ("/api/jobs?limit=0", "limit"),
        ("/api/jobs?limit=101", "limit"),
        ("/api/jobs?limit=ten", "limit"),
        ("/api/jobs?state=sleeping", "state"),
        ("/api/jobs?cursor=xyz", "cursor"),
        (&format!("/api/rockets?cursor={}", jobs_cursor.as_str().unwrap()), "cursor"),
        ("/api/rockets?state=done", "state"),
        ("/api/optimisations?cost_table_id=one", "cost_table_id"),
    ] {
        let v = problem(c.get(format!("{base}{query}")).send().await.unwrap(), StatusCode::BAD_REQUEST).await;
        assert_eq!(v["field"], field, "{query}: {v}");
    }
    // An empty cursor is the first page (the spec's string allows it; it was a 400 before).
    let ids = |page: Value| {
        (page["jobs"].as_array().unwrap().iter().map(|j| j["id"].as_i64().unwrap()).collect::<Vec<_>>(), page["next"].clone())
    };
    let first = ids(common::get_json(&c, &format!("{base}/api/jobs?limit=2")).await);
    assert_eq!(ids(common::get_json(&c, &format!("{base}/api/jobs?limit=2&cursor=")).await), first);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_finished_evaluation_has_a_strong_etag_and_answers_304() {
    let base = common::start(common::config("conventions", "etag", None)).await;
    let c = Client::new();
    let body: Value = serde_json::from_str(&format!(r#"{{"mix": {MIX}, "samples": 20, "seed": 5}}"#)).unwrap();
    let accepted: Value = c.post(format!("{base}/api/evaluations")).json(&body).send().await.unwrap().json().await.unwrap();
    let url = format!("{base}/api/evaluations/{}", accepted["evaluation_id"]);
    // Until it is done it may change: no tag, and no caching.
    let first = c.get(&url).send().await.unwrap();
    if first.json::<Value>().await.unwrap()["state"] != "done" {
        let again = c.get(&url).send().await.unwrap();
        if again.headers().get(ETAG).is_none() {
            assert_eq!(again.headers()[CACHE_CONTROL], "no-cache");
        }
    }
    let res = loop {
        let res = c.get(&url).send().await.unwrap();
        if res.headers().get(ETAG).is_some() {
            break res;
        }
        tokio::time::sleep(std::time::Duration::from_millis(50)).await;
    };
    let etag = res.headers()[ETAG].to_str().unwrap().to_string();
    assert!(etag.starts_with('"') && !etag.starts_with("W/"), "strong: {etag}");
    assert_eq!(res.headers()[CACHE_CONTROL], "public, max-age=31536000, immutable");
    let whole: Value = res.json().await.unwrap();
    assert_eq!(whole["impacts"].as_array().unwrap().len(), 20);
    // Read twice (the second from the answer cache), the tag is the same.
    let again = c.get(&url).send().await.unwrap();
    assert_eq!(again.headers()[ETAG].to_str().unwrap(), etag);
    // If-None-Match with it: 304, no body, the tag and the caching headers.
    for tags in [etag.clone(), format!("\"other\", {etag}"), "*".to_string()] {
        let res = c.get(&url).header(IF_NONE_MATCH, &tags).send().await.unwrap();
        assert_eq!(res.status(), StatusCode::NOT_MODIFIED, "{tags}");
        assert_eq!(res.headers()[ETAG].to_str().unwrap(), etag);
        assert_eq!(res.headers()[CACHE_CONTROL], "public, max-age=31536000, immutable");
        assert!(res.bytes().await.unwrap().is_empty());
    }
    let res = c.get(&url).header(IF_NONE_MATCH, "\"stale\"").send().await.unwrap();
    assert_eq!(res.status(), StatusCode::OK);
    // The CSV is another representation with its own tag, and its own 304.
    let csv = c.get(&url).header("accept", "text/csv").send().await.unwrap();
    let csv_tag = csv.headers()[ETAG].to_str().unwrap().to_string();
    assert_ne!(csv_tag, etag);
    let res = c.get(&url).header("accept", "text/csv").header(IF_NONE_MATCH, &csv_tag).send().await.unwrap();
    assert_eq!(res.status(), StatusCode::NOT_MODIFIED);
    let res = c.get(&url).header("accept", "text/csv").header(IF_NONE_MATCH, &etag).send().await.unwrap();
    assert_eq!(res.status(), StatusCode::OK, "the JSON tag does not validate the CSV");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_stale_if_match_gets_412_and_an_identical_put_writes_nothing() {
    let base = common::start(common::config("conventions", "if-match", None)).await;
    let c = Client::new();
    let res = c.post(format!("{base}/api/cost-tables")).json(&json!({"name": "shop", "table": common::table(95.0)})).send().await.unwrap();
    assert_eq!(res.headers()[ETAG], "\"v1\"");
    let t: Value = res.json().await.unwrap();
    let url = format!("{base}/api/cost-tables/{}", t["id"]);
    let goal = json!({"cost_table_id": t["id"], "target_area_m2": 60000.0, "samples": 8});
    let g: Value = c.post(format!("{base}/api/optimisations")).json(&goal).send().await.unwrap().json().await.unwrap();
    let history = format!("{base}/api/optimisations/{}/history", g["id"]);
    let versions_of_goal =
        || async { c.get(&history).send().await.unwrap().json::<Value>().await.unwrap()["versions"].as_array().unwrap().len() };
    let versions_of_table = || async {
        c.get(format!("{url}/versions")).send().await.unwrap().json::<Value>().await.unwrap()["versions"].as_array().unwrap().len()
    };
    let solved = versions_of_goal().await;

    // Two editors read v1; the first writes v2.
    let etag = c.get(&url).send().await.unwrap().headers()[ETAG].to_str().unwrap().to_string();
    assert_eq!(etag, "\"v1\"");
    let res = c.put(&url).header(IF_MATCH, &etag).json(&json!({"table": common::table(80.0)})).send().await.unwrap();
    assert_eq!(res.status(), StatusCode::OK);
    assert_eq!(res.headers()[ETAG], "\"v2\"");
    // The second, still holding v1, is refused and writes nothing.
    let res = c.put(&url).header(IF_MATCH, &etag).json(&json!({"table": common::table(70.0)})).send().await.unwrap();
    let v = problem(res, StatusCode::PRECONDITION_FAILED).await;
    assert_eq!(v["field"], "If-Match");
    assert!(v["detail"].as_str().unwrap().contains("version 2"), "{v}");
    assert_eq!(versions_of_table().await, 2);
    // A weak or foreign tag never matches; `*` matches any version.
    for tag in ["W/\"v2\"", "\"2\"", "\"abc\""] {
        let res = c.put(&url).header(IF_MATCH, tag).json(&json!({"table": common::table(70.0)})).send().await.unwrap();
        assert_eq!(res.status(), StatusCode::PRECONDITION_FAILED, "{tag}");
    }
    // The duty pass solves the goal again on v2.
    let app = common::TestApp { base: base.clone(), client: c.clone() };
    app.goal_when(g["id"].as_i64().unwrap(), "solved on v2", |g| g["solution"]["cost_table_version"] == 2).await;
    let after_v2 = versions_of_goal().await;
    assert!(after_v2 > solved, "v2 solved the goal again");

    // The same table again (without and with a matching If-Match): no version, no re-solve.
    for tag in [None, Some("\"v2\""), Some("*")] {
        let mut req = c.put(&url).json(&json!({"table": common::table(80.0)}));
        if let Some(tag) = tag {
            req = req.header(IF_MATCH, tag);
        }
        let res = req.send().await.unwrap();
        assert_eq!(res.status(), StatusCode::OK, "{tag:?}");
        assert_eq!(res.headers()[ETAG], "\"v2\"");
        let v: Value = res.json().await.unwrap();
        assert_eq!(v["version"], 2);
        assert_eq!(v["goals_to_solve"], json!([]));
    }
    assert_eq!(versions_of_table().await, 2);
    assert_eq!(versions_of_goal().await, after_v2, "an identical PUT solves nothing");
}

#[test]
fn the_built_binary_serves_its_page_from_any_directory() {
    use std::io::{Read, Write};
    let dir = std::env::temp_dir().join(format!("tolplan-conventions-{}-elsewhere", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    // No static/ here, and the database in this directory: nothing of the checkout is at hand.
    let (mut child, base) = common::spawn_server_in(Some(&dir), std::path::Path::new("here.db"), &[], &[]);
    let addr = base.strip_prefix("http://").unwrap().to_string();
    let get = |path: &str| {
        let mut s = std::net::TcpStream::connect(&addr).unwrap();
        write!(s, "GET {path} HTTP/1.1\r\nhost: x\r\nconnection: close\r\n\r\n").unwrap();
        let mut out = String::new();
        s.read_to_string(&mut out).unwrap();
        out
    };
    let page = get("/");
    let script = get("/app.js");
    // The page's files carry a strong tag and revalidate with 304.
    let tag = script.lines().find_map(|l| l.strip_prefix("etag: ")).expect("an ETag").trim().to_string();
    let again = {
        let mut s = std::net::TcpStream::connect(&addr).unwrap();
        write!(s, "GET /app.js HTTP/1.1\r\nhost: x\r\nif-none-match: {tag}\r\nconnection: close\r\n\r\n").unwrap();
        let mut out = String::new();
        s.read_to_string(&mut out).unwrap();
        out
    };
    let _ = child.kill();
    let _ = child.wait();
    assert!(page.starts_with("HTTP/1.1 200"), "{}", &page[..page.len().min(300)]);
    assert!(page.to_ascii_lowercase().contains("content-type: text/html"), "{}", &page[..300]);
    assert!(page.contains("<title>"), "the page itself");
    assert!(script.starts_with("HTTP/1.1 200") && script.to_ascii_lowercase().contains("javascript"), "{}", &script[..300]);
    assert!(again.starts_with("HTTP/1.1 304"), "{}", &again[..again.len().min(300)]);
    assert!(dir.join("here.db").exists());
    assert!(!dir.join("static").exists());
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_goal_posted_again_with_its_idempotency_key_is_the_same_goal() {
    let base = common::start(common::config("conventions", "idempotency", None)).await;
    let c = Client::new();
    let t = common::post_table(&c, &base, "t").await;
    let goal = json!({"cost_table_id": t["id"], "target_area_m2": 60000.0, "samples": 8});
    let post = |key: &'static str, body: Value| {
        let (c, url) = (c.clone(), format!("{base}/api/optimisations"));
        async move { c.post(url).header("idempotency-key", key).json(&body).send().await.unwrap() }
    };
    // Five at once with one key (a client retrying while the first is in flight): one goal.
    let answers = futures_util::future::join_all((0..5).map(|_| post("7f1c0b7e-plan-a", goal.clone()))).await;
    let mut ids = BTreeSet::new();
    let mut replayed = 0;
    for res in answers {
        assert!(res.status() == StatusCode::CREATED || res.status() == StatusCode::ACCEPTED, "{}", res.status());
        replayed += usize::from(res.headers().get("idempotent-replayed").is_some_and(|v| v == "true"));
        ids.insert(res.json::<Value>().await.unwrap()["id"].as_i64().unwrap());
    }
    assert_eq!(ids.len(), 1, "one goal: {ids:?}");
    assert_eq!(replayed, 4, "the four after the first are replays");
    let listed = common::get_json(&c, &format!("{base}/api/optimisations")).await;
    assert_eq!(listed["optimisations"].as_array().unwrap().len(), 1);
    // The key with another body is refused; a new key is a new goal.
    let mut other = goal.clone();
    other["target_area_m2"] = json!(70000.0);
    let v = problem(post("7f1c0b7e-plan-a", other.clone()).await, StatusCode::UNPROCESSABLE_ENTITY).await;
    assert_eq!(v["field"], "Idempotency-Key");
    let res = post("7f1c0b7e-plan-b", other).await;
    assert!(res.status().is_success());
    assert!(!ids.contains(&res.json::<Value>().await.unwrap()["id"].as_i64().unwrap()));
    // Keys that are not 1 to 255 visible ASCII characters.
    for bad in ["", "two words", &"k".repeat(256)] {
        let res = c.post(format!("{base}/api/optimisations")).header("idempotency-key", bad).json(&goal).send().await.unwrap();
        let v = problem(res, StatusCode::BAD_REQUEST).await;
        assert_eq!(v["field"], "Idempotency-Key", "{bad:?}");
    }
}

/// A replay answers what the goal is now, never less than the original answered: as measured when
/// issue 25 was filed, 6 of 80 replays sent while the first request was solving answered 202 with
/// no solution, for a goal whose first request answered 201 solved.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn replays_in_flight_with_the_first_request_answer_its_solution() {
    let app = common::TestApp::start(common::config("conventions", "replay-in-flight", None)).await;
    let (c, base) = (app.client.clone(), app.base.clone());
    let table = app.create_table().await;
    let goal = |target: f64| json!({"cost_table_id": table, "target_area_m2": target, "samples": 8});
    // A first goal fits the surface, so the goals below are solved within their requests (201).
    let first = c.post(format!("{base}/api/optimisations")).json(&goal(90000.0)).send().await.unwrap();
    assert!(first.status().is_success());
    app.solved(first.json::<Value>().await.unwrap()["id"].as_i64().unwrap()).await;
    for round in 0..4 {
        let key = format!("replay-round-{round}");
        let body = goal(60000.0 + 1000.0 * round as f64);
        let answers = futures_util::future::join_all((0..20).map(|_| {
            let (c, url, key, body) = (c.clone(), format!("{base}/api/optimisations"), key.clone(), body.clone());
            async move { c.post(url).header("idempotency-key", key).json(&body).send().await.unwrap() }
        }))
        .await;
        let mut ids = BTreeSet::new();
        for res in answers {
            let (status, replayed) = (res.status(), res.headers().contains_key("idempotent-replayed"));
            let v: Value = res.json().await.unwrap();
            assert_eq!(status, StatusCode::CREATED, "round {round}, replayed {replayed}: {v}");
            assert_eq!(v["state"], "solved", "round {round}, replayed {replayed}: {v}");
            assert!(v["solution"]["version"].as_i64().is_some(), "{v}");
            ids.insert(v["id"].as_i64().unwrap());
        }
        assert_eq!(ids.len(), 1, "one goal a key: {ids:?}");
        let id = ids.into_iter().next().unwrap();
        assert_eq!(app.history(id).await.len(), 1, "the replays that solved too added no version");
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_gzip_answer_has_its_own_strong_etag_and_each_form_revalidates() {
    let base = common::start(common::config("conventions", "coding", None)).await;
    // reqwest here decodes nothing and sends no Accept-Encoding of its own: the gzip bytes arrive as sent.
    let c = Client::new();
    let get = |url: String, gzip: bool, tag: Option<String>| {
        let mut req = c.get(url);
        if gzip {
            req = req.header("accept-encoding", "gzip");
        }
        if let Some(tag) = tag {
            req = req.header(IF_NONE_MATCH, tag);
        }
        req.send()
    };
    // A page file, and a cost table (whose tag If-Match takes back).
    let t = common::post_table(&c, &base, "coded").await;
    for url in [format!("{base}/docs.html"), format!("{base}/api/cost-tables/{}", t["id"])] {
        let plain = get(url.clone(), false, None).await.unwrap();
        assert!(plain.headers().get("content-encoding").is_none(), "{url}");
        let plain_tag = plain.headers()[ETAG].to_str().unwrap().to_string();
        let plain_body = plain.bytes().await.unwrap();
        let gz = get(url.clone(), true, None).await.unwrap();
        assert_eq!(gz.headers()["content-encoding"], "gzip", "{url}");
        let gz_tag = gz.headers()[ETAG].to_str().unwrap().to_string();
        let mut decoded = Vec::new();
        std::io::Read::read_to_end(&mut flate2::read::GzDecoder::new(&gz.bytes().await.unwrap()[..]), &mut decoded).unwrap();
        assert_eq!(decoded, plain_body, "{url}: the same content");
        // Different bytes, different strong tags (RFC 9110 §8.8.3).
        assert_ne!(gz_tag, plain_tag, "{url}");
        assert!(!gz_tag.starts_with("W/") && gz_tag == format!("{}-gzip\"", plain_tag.trim_end_matches('"')), "{url}: {gz_tag}");
        if url.contains("cost-tables") {
            continue; // a cost table answers If-Match, not If-None-Match: below
        }
        // Each form revalidates, and the 304 names the form the client holds.
        for (gzip, tag) in [(false, &plain_tag), (true, &gz_tag), (true, &plain_tag)] {
            let res = get(url.clone(), gzip, Some(tag.clone())).await.unwrap();
            assert_eq!(res.status(), StatusCode::NOT_MODIFIED, "{url} gzip {gzip} {tag}");
            assert_eq!(res.headers()[ETAG].to_str().unwrap(), tag, "{url}");
        }
        let res = get(url.clone(), true, Some("\"other-gzip\"".into())).await.unwrap();
        assert_eq!(res.status(), StatusCode::OK);
    }
    // The gzip form of a cost table's tag is its version still, for If-Match.
    let url = format!("{base}/api/cost-tables/{}", t["id"]);
    let res = c.put(&url).header(IF_MATCH, "\"v1-gzip\"").json(&json!({"table": common::table(80.0)})).send().await.unwrap();
    assert_eq!(res.status(), StatusCode::OK);
    let res = c.put(&url).header(IF_MATCH, "\"v1-gzip\"").json(&json!({"table": common::table(70.0)})).send().await.unwrap();
    assert_eq!(res.status(), StatusCode::PRECONDITION_FAILED);
}
