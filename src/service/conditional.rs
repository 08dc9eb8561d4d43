//! Conditional requests (RFC 9110 §13): whether an `If-None-Match` names a representation the
//! client holds already.

use axum::http::{HeaderMap, header};

/// Whether `If-None-Match` names `etag` or is `*` (weak comparison, §13.1.2: `W/"x"` matches `"x"`).
pub fn none_match_hits(headers: &HeaderMap, etag: &str) -> bool {
    let Some(v) = headers.get(header::IF_NONE_MATCH).and_then(|v| v.to_str().ok()) else { return false };
    v.split(',').map(str::trim).any(|t| t == "*" || t.trim_start_matches("W/") == etag)
}

#[cfg(test)]
mod tests {
    use super::*;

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
