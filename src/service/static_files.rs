//! The planning page's files: embedded in the binary (rust-embed, from `static/` at build time),
//! so an installed tolplan serves its page from any directory; or, for page development, read
//! from a directory (`--static-dir`, `ServeDir`) at each request. Embedded files carry a strong
//! ETag (their SHA-256) and answer `If-None-Match` with 304.
//!
//! Both sit behind a guard: a path that cannot name a file gets 404 before it reaches the file
//! system, and no I/O error of `ServeDir` becomes a 500. Without it a NUL byte (`HEAD /%00`) or a
//! 300-byte file name (ENAMETOOLONG) answered 500.

use axum::body::Body;
use axum::extract::Request;
use axum::http::{HeaderValue, Method, StatusCode, header};
use axum::response::Response;
use rust_embed::Embed;
use tower_http::services::ServeDir;

use super::listener::is_out_of_descriptors;

/// Longest request path served from the static directory, bytes (before percent-decoding). The
/// page's own paths are under 40; Linux refuses paths over 4096 (PATH_MAX) anyway.
pub const MAX_PATH_BYTES: usize = 1024;
/// Longest path segment, bytes (after decoding): NAME_MAX of Linux's file systems.
pub const MAX_SEGMENT_BYTES: usize = 255;

/// The page as built into the binary.
#[derive(Embed)]
#[folder = "static/"]
struct Page;

/// Where the page comes from.
#[derive(Clone)]
pub enum Files {
    Embedded,
    Directory(ServeDir),
}

/// Answers a request for a page file.
pub async fn serve(files: Files, req: Request) -> Response {
    match files {
        Files::Embedded => embedded(req),
        Files::Directory(dir) => from_directory(dir, req).await,
    }
}

/// A file of the embedded page (`/` is `index.html`), for GET and HEAD.
fn embedded(req: Request) -> Response {
    if req.method() != Method::GET && req.method() != Method::HEAD {
        let mut res = status(StatusCode::METHOD_NOT_ALLOWED);
        res.headers_mut().insert(header::ALLOW, HeaderValue::from_static("GET, HEAD"));
        return res;
    }
    let path = req.uri().path();
    if !can_name_a_file(path) {
        return status(StatusCode::NOT_FOUND);
    }
    let decoded = percent_decode(path.as_bytes());
    let Ok(name) = std::str::from_utf8(&decoded) else { return status(StatusCode::NOT_FOUND) };
    let name = name.trim_start_matches('/');
    let name = if name.is_empty() || name.ends_with('/') { format!("{name}index.html") } else { name.to_string() };
    let Some(file) = Page::get(&name) else { return status(StatusCode::NOT_FOUND) };
    let hash: String = file.metadata.sha256_hash().iter().take(16).map(|b| format!("{b:02x}")).collect();
    let etag = format!("\"{hash}\"");
    let matches = super::conditional::none_match_hits(req.headers(), &etag);
    let mut res = if matches { status(StatusCode::NOT_MODIFIED) } else { Response::new(Body::from(file.data.into_owned())) };
    let h = res.headers_mut();
    if let Ok(v) = HeaderValue::from_str(&etag) {
        h.insert(header::ETAG, v);
    }
    // The page changes with the binary: revalidate (a 304 is cheap) rather than keep a stale one.
    h.insert(header::CACHE_CONTROL, HeaderValue::from_static("no-cache"));
    if !matches && let Ok(v) = HeaderValue::from_str(file.metadata.mimetype()) {
        h.insert(header::CONTENT_TYPE, v);
    }
    res
}

/// A file of the page directory.
async fn from_directory(mut files: ServeDir, req: Request) -> Response {
    if !can_name_a_file(req.uri().path()) {
        tracing::debug!(path = %req.uri().path(), "not a file name");
        return status(StatusCode::NOT_FOUND);
    }
    match files.try_call(req).await {
        // ServeDir's only 500 of its own is a redirect it cannot build (for a directory): no page.
        Ok(res) if res.status().is_server_error() => status(StatusCode::NOT_FOUND),
        Ok(res) => res.map(Body::new),
        Err(e) if is_out_of_descriptors(&e) => {
            tracing::warn!(error = %e, "cannot open a static file");
            let mut res = status(StatusCode::SERVICE_UNAVAILABLE);
            res.headers_mut().insert(header::RETRY_AFTER, HeaderValue::from_static("1"));
            res
        }
        // Not a directory, a name the file system refuses, a file we may not read: none is a page.
        Err(e) => {
            tracing::debug!(error = %e, "static file not served");
            status(StatusCode::NOT_FOUND)
        }
    }
}

fn status(code: StatusCode) -> Response {
    let mut res = Response::new(Body::empty());
    *res.status_mut() = code;
    res
}

/// Whether a request path (still percent-encoded) could name a file under the static directory: at
/// most [`MAX_PATH_BYTES`], valid UTF-8 once decoded, and no segment that is `..`, longer than
/// [`MAX_SEGMENT_BYTES`] or holding a control byte (NUL, newline, DEL, …).
pub fn can_name_a_file(path: &str) -> bool {
    if path.len() > MAX_PATH_BYTES {
        return false;
    }
    let decoded = percent_decode(path.as_bytes());
    std::str::from_utf8(&decoded).is_ok()
        && decoded
            .split(|&b| b == b'/')
            .all(|segment| segment.len() <= MAX_SEGMENT_BYTES && segment != b".." && !segment.iter().any(|&b| b < 0x20 || b == 0x7f))
}

/// `%XX` escapes decoded; a `%` not followed by two hex digits stays as it is (as `ServeDir` reads it).
fn percent_decode(s: &[u8]) -> Vec<u8> {
    fn hex(b: u8) -> Option<u8> {
        (b as char).to_digit(16).map(|d| d as u8)
    }
    let mut out = Vec::with_capacity(s.len());
    let mut i = 0;
    while i < s.len() {
        if s[i] == b'%'
            && let (Some(hi), Some(lo)) = (s.get(i + 1).copied().and_then(hex), s.get(i + 2).copied().and_then(hex))
        {
            out.push(hi << 4 | lo);
            i += 3;
        } else {
            out.push(s[i]);
            i += 1;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_that_cannot_name_a_file_are_refused() {
        for ok in ["/", "/app.js", "/examples/cost-table.json", "/a%20b.txt", "/100%", "/%zz", "/./app.js"] {
            assert!(can_name_a_file(ok), "{ok}");
        }
        let long_name = format!("/{}", "a".repeat(256));
        let long_path = format!("/{}", "abcdefghi/".repeat(103));
        for bad in [
            "/%00",
            "/app.js%00",
            "/a%0ab",
            "/%7f",
            "/%1b[31m",
            "/..%2f..%2fetc/passwd",
            "/%2e%2e/x",
            "/../etc/passwd",
            "/%ff%fe",
            long_name.as_str(),
            long_path.as_str(),
        ] {
            assert!(!can_name_a_file(bad), "{bad}");
        }
        assert!(can_name_a_file(&format!("/{}", "a".repeat(255))));
    }

    #[test]
    fn percent_decoding_keeps_broken_escapes() {
        assert_eq!(percent_decode(b"/a%2Fb%2f%41%4"), b"/a/b/A%4");
        assert_eq!(percent_decode(b"%"), b"%");
    }
}
