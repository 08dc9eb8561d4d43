//! Conditional requests (RFC 9110 §13): whether an `If-None-Match` names a representation the
//! client holds already; and strong entity tags per content coding.
//!
//! The handlers tag what they produce (`"abc"`); the compression layer then may gzip it. A strong
//! tag names one exact byte sequence, so the gzip-coded answer needs a tag of its own (RFC 9110
//! §8.8.3: "abc" and its gzip coding are different representations). [`tag_per_coding`] sits
//! outside the compression layer: it appends the coding to a strong tag of a coded answer
//! (`"abc"` → `"abc-gzip"`), and takes the suffix off the tags of `If-None-Match` and `If-Match`
//! before the handlers compare them, so each handler knows only its own tags and either form
//! revalidates. A 304 carries the form the client sent. Weak tags (`W/"…"`) are left alone: they
//! already promise only equivalent content.

use axum::extract::Request;
use axum::http::{HeaderMap, HeaderValue, StatusCode, header};
use axum::middleware::Next;
use axum::response::Response;

/// The content codings the compression layer may apply, as they appear in `Content-Encoding`.
const CODINGS: [&str; 1] = ["gzip"];

/// Whether `If-None-Match` names `etag` or is `*` (weak comparison, §13.1.2: `W/"x"` matches `"x"`).
pub fn none_match_hits(headers: &HeaderMap, etag: &str) -> bool {
    let Some(v) = headers.get(header::IF_NONE_MATCH).and_then(|v| v.to_str().ok()) else { return false };
    v.split(',').map(str::trim).any(|t| t == "*" || t.trim_start_matches("W/") == etag)
}

/// `etag` for the representation coded with `coding`: a strong `"abc"` becomes `"abc-gzip"`; a weak
/// or malformed tag, or no coding (identity), leaves it as it is.
pub fn with_coding(etag: &str, coding: &str) -> String {
    let coding = coding.trim();
    match etag.strip_prefix('"').and_then(|t| t.strip_suffix('"')) {
        Some(opaque) if !coding.is_empty() && !coding.eq_ignore_ascii_case("identity") => format!("\"{opaque}-{coding}\""),
        _ => etag.to_string(),
    }
}

/// The tag a handler gave, and the coding, of an entity tag this layer made (`"abc-gzip"` →
/// (`"abc"`, `gzip`)); none for any other tag.
fn split_coding(tag: &str) -> Option<(String, &'static str)> {
    let opaque = tag.strip_prefix('"')?.strip_suffix('"')?;
    CODINGS.iter().find_map(|&c| opaque.strip_suffix(c)?.strip_suffix('-').map(|base| (format!("\"{base}\""), c)))
}

/// A list of entity tags (`If-None-Match`, `If-Match`) with the codings taken off: `"abc-gzip",
/// W/"x"` → `"abc", W/"x"`.
pub fn without_codings(list: &str) -> String {
    list.split(',')
        .map(str::trim)
        .map(|t| match (t.strip_prefix("W/"), split_coding(t)) {
            (None, Some((base, _))) => base,
            (Some(weak), _) => match split_coding(weak) {
                Some((base, _)) => format!("W/{base}"),
                None => t.to_string(),
            },
            _ => t.to_string(),
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// The layer (outside compression) that gives each content coding its own strong tag; see the
/// module's text.
pub async fn tag_per_coding(mut req: Request, next: Next) -> Response {
    let held = req.headers().get(header::IF_NONE_MATCH).and_then(|v| v.to_str().ok()).map(str::to_owned);
    for name in [header::IF_NONE_MATCH, header::IF_MATCH] {
        let stripped = req.headers().get(&name).and_then(|v| v.to_str().ok()).map(without_codings);
        if let Some(v) = stripped.and_then(|v| HeaderValue::from_str(&v).ok()) {
            req.headers_mut().insert(name, v);
        }
    }
    let mut res = next.run(req).await;
    let coding = res.headers().get(header::CONTENT_ENCODING).and_then(|v| v.to_str().ok()).map(str::to_owned);
    let Some(etag) = res.headers().get(header::ETAG).and_then(|v| v.to_str().ok()).map(str::to_owned) else { return res };
    let tag = match coding {
        Some(coding) => with_coding(&etag, &coding),
        // A 304 is not coded (no body): it names what the client holds, so a held "abc-gzip"
        // comes back as it was sent, unless the client holds the identity form too.
        None if res.status() == StatusCode::NOT_MODIFIED => {
            let held: Vec<&str> = held.as_deref().unwrap_or_default().split(',').map(str::trim).collect();
            let coded =
                held.iter().filter_map(|t| split_coding(t).filter(|(base, _)| *base == etag)).map(|(_, c)| with_coding(&etag, c)).next();
            match coded {
                Some(coded) if !held.contains(&etag.as_str()) => coded,
                _ => etag,
            }
        }
        None => etag,
    };
    if let Ok(v) = HeaderValue::from_str(&tag) {
        res.headers_mut().insert(header::ETAG, v);
    }
    res
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_coded_representation_has_its_own_strong_tag() {
        assert_eq!(with_coding("\"abc\"", "gzip"), "\"abc-gzip\"");
        assert_eq!(with_coding("\"v3\"", "gzip"), "\"v3-gzip\"");
        assert_eq!(with_coding("W/\"abc\"", "gzip"), "W/\"abc\"", "weak tags stay");
        assert_eq!(with_coding("\"abc\"", "identity"), "\"abc\"");
        assert_eq!(with_coding("\"abc\"", ""), "\"abc\"");
        assert_eq!(with_coding("abc", "gzip"), "abc", "not a tag: left alone");
    }

    #[test]
    fn conditions_compare_without_the_coding() {
        assert_eq!(without_codings("\"abc-gzip\""), "\"abc\"");
        assert_eq!(without_codings("\"abc\""), "\"abc\"");
        assert_eq!(without_codings("\"a-gzip\", W/\"b-gzip\", \"c\", *"), "\"a\", W/\"b\", \"c\", *");
        assert_eq!(without_codings("\"json-0a1b-gzip\""), "\"json-0a1b\"");
        assert_eq!(without_codings("\"gzip\""), "\"gzip\"", "a tag that is only the coding is not ours");
        // The handlers then match either form.
        let mut h = HeaderMap::new();
        h.insert(header::IF_NONE_MATCH, without_codings("\"x\", \"abc-gzip\"").parse().unwrap());
        assert!(none_match_hits(&h, "\"abc\""));
    }

    #[test]
    fn if_none_match_compares_weakly_and_takes_lists_and_a_star() {
        let with = |v: &str| {
            let mut h = HeaderMap::new();
            h.insert(header::IF_NONE_MATCH, v.parse().unwrap());
            h
        };
        assert!(none_match_hits(&with("\"a\""), "\"a\""));
        assert!(none_match_hits(&with("W/\"a\""), "\"a\""));
        assert!(none_match_hits(&with("\"b\", \"a\""), "\"a\""));
        assert!(none_match_hits(&with("*"), "\"a\""));
        assert!(!none_match_hits(&with("\"b\""), "\"a\""));
        assert!(!none_match_hits(&HeaderMap::new(), "\"a\""));
    }
}
