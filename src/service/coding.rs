//! The content coding of the answers a handler codes itself (a finished evaluation's, gzipped once
//! and kept): whether a request takes gzip, decided as the compression layer decides it, and the
//! gzip of a body stream.
//!
//! The compression layer is built with gzip alone (tower-http's `compression-gzip`): a request
//! asking for `br`, `deflate` or `zstd` only gets identity from it, and so from here. A response
//! that already has `Content-Encoding` passes through the layer untouched, so what is coded here
//! is never coded again.

use std::io::{self, Write};
use std::pin::pin;

use axum::body::Bytes;
use axum::http::{HeaderMap, header};
use flate2::Compression;
use flate2::write::GzEncoder;
use futures_util::{Stream, StreamExt};

/// A q-value (RFC 9110 §12.4.2) in thousandths; none when it is not one.
fn q_of(param: Option<&str>) -> Option<u16> {
    let Some(param) = param else { return Some(1000) };
    let (name, value) = param.split_once('=')?;
    if !name.trim().eq_ignore_ascii_case("q") {
        return None;
    }
    let q: f64 = value.trim().parse().ok()?;
    (0.0..=1.0).contains(&q).then(|| (q * 1000.0).round() as u16)
}

/// Whether the compression layer would answer `headers` in gzip: gzip's q-value (`gzip` or
/// `x-gzip`, else `*`) is above 0 and no lower than identity's (`identity`, else `*`, else none),
/// ties going to gzip, as tower-http picks. Entries that do not parse are left out, as there.
pub fn takes_gzip(headers: &HeaderMap) -> bool {
    let (mut gzip, mut identity, mut any) = (None::<u16>, None::<u16>, None::<u16>);
    let entries = headers.get_all(header::ACCEPT_ENCODING).iter().filter_map(|v| v.to_str().ok()).flat_map(|v| v.split(','));
    for entry in entries {
        let mut parts = entry.splitn(2, ';');
        let coding = parts.next().unwrap_or_default().trim();
        let Some(q) = q_of(parts.next()) else { continue };
        let slot = if coding.eq_ignore_ascii_case("gzip") || coding.eq_ignore_ascii_case("x-gzip") {
            &mut gzip
        } else if coding.eq_ignore_ascii_case("identity") {
            &mut identity
        } else if coding == "*" {
            &mut any
        } else {
            continue;
        };
        *slot = Some(slot.map_or(q, |s| s.max(q)));
    }
    let gzip = gzip.or(any).unwrap_or(0);
    gzip > 0 && gzip >= identity.or(any).unwrap_or(0)
}

/// Chunks read ahead of the compressor, at most: the store's next page is read while the last one
/// is compressed, and no more is held than that.
const CHUNKS_AHEAD: usize = 2;

/// `body` gzipped whole, at flate2's default level (6, the compression layer's default too). The
/// compression runs on the blocking pool (a page of 2000 impacts, about 200 kB, is milliseconds of
/// a core, too long for an async thread) while the body's next chunks are read, so that the
/// store's pages and their serialisation overlap it rather than wait for it.
pub async fn gzip(body: impl Stream<Item = io::Result<Bytes>>) -> io::Result<Bytes> {
    let (chunks, mut to_compress) = tokio::sync::mpsc::channel::<Bytes>(CHUNKS_AHEAD);
    let compressor = tokio::task::spawn_blocking(move || {
        let mut encoder = GzEncoder::new(Vec::new(), Compression::default());
        while let Some(chunk) = to_compress.blocking_recv() {
            encoder.write_all(&chunk)?;
        }
        encoder.finish()
    });
    let mut body = pin!(body);
    while let Some(chunk) = body.next().await {
        // A send fails only when the compressor has stopped on an error, which it returns below.
        if chunks.send(chunk?).await.is_err() {
            break;
        }
    }
    drop(chunks);
    Ok(Bytes::from(compressor.await.map_err(io::Error::other)??))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn with(accept: &str) -> HeaderMap {
        let mut h = HeaderMap::new();
        h.insert(header::ACCEPT_ENCODING, accept.parse().unwrap());
        h
    }

    #[test]
    fn gzip_is_taken_as_the_compression_layer_takes_it() {
        assert!(!takes_gzip(&HeaderMap::new()));
        for yes in ["gzip", "gzip, deflate, br", "br;q=1.0, gzip;q=0.8", "x-gzip", "*", "gzip;q=0.5, identity;q=0.5", "GZIP"] {
            assert!(takes_gzip(&with(yes)), "{yes}");
        }
        for no in ["identity", "br", "deflate, zstd", "gzip;q=0", "*;q=0", "gzip;q=0.4, identity;q=0.5", "gzip;q=2", "*, gzip;q=0"] {
            assert!(!takes_gzip(&with(no)), "{no}");
        }
    }

    #[tokio::test]
    async fn the_gzip_of_a_stream_is_its_bytes() {
        let chunks: Vec<io::Result<Bytes>> = vec![Ok(Bytes::from_static(b"sample,range_m\n")), Ok(Bytes::from(b"0,1\n".repeat(5000)))];
        let gz = gzip(futures_util::stream::iter(chunks)).await.unwrap();
        let mut plain = Vec::new();
        std::io::Read::read_to_end(&mut flate2::read::GzDecoder::new(&gz[..]), &mut plain).unwrap();
        assert_eq!(plain, [&b"sample,range_m\n"[..], &b"0,1\n".repeat(5000)].concat());
        assert!(gz.len() < plain.len() / 10);
    }
}
