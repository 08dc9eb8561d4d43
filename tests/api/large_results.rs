//! Bounded memory under huge results read many times at once: 20 concurrent reads of a
//! 100 000-rocket evaluation, as CSV and as JSON, keep the server under 150 MB resident.
//!
//! Measured before: such an answer is 10.2 MB of JSON; 20 concurrent CSV reads pushed the server to
//! 485 MB resident, and it stayed at 460 MB (each read built the whole answer in memory).
//!
//! The evaluation is written into the database through the store, as a worker would commit it
//! ([`common::large_evaluation`]).

use futures_util::future::join_all;
use serde_json::Value;

use crate::common;

const SAMPLES: usize = 100_000;
/// The bound of the issue: resident set of the server, bytes.
const RESIDENT_BOUND_BYTES: u64 = 150 << 20;

/// A field of /proc/PID/status in bytes (VmHWM: the peak resident set; VmRSS: now).
fn status_bytes(pid: u32, field: &str) -> u64 {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap();
    let line = status.lines().find(|l| l.starts_with(field)).unwrap();
    line.split_whitespace().nth(1).unwrap().parse::<u64>().unwrap() * 1024
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn twenty_concurrent_reads_of_a_100_000_rocket_result_stay_under_150_mb() {
    let dir = std::env::temp_dir().join(format!("tolplan-large-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let db = dir.join("t.db");
    let id = common::large_evaluation::store(&db, SAMPLES).await;
    let (mut server, base) = common::spawn_server(&db, &[], &[]);
    let pid = server.id();
    let c = reqwest::Client::new();
    let before = status_bytes(pid, "VmRSS");

    let csvs = join_all((0..20).map(|_| {
        let (c, url) = (c.clone(), format!("{base}/api/evaluations/{id}"));
        async move { c.get(url).header("accept", "text/csv").send().await.unwrap().text().await.unwrap() }
    }))
    .await;
    for csv in &csvs {
        assert_eq!(csv.lines().count(), SAMPLES + 1);
        assert!(csv.ends_with('\n') && csv.lines().nth(SAMPLES).unwrap().starts_with("99999,"));
    }
    let jsons = join_all((0..20).map(|_| {
        let (c, url) = (c.clone(), format!("{base}/api/evaluations/{id}"));
        async move { c.get(url).send().await.unwrap().bytes().await.unwrap() }
    }))
    .await;
    for body in &jsons {
        let v: Value = serde_json::from_slice(body).unwrap();
        let impacts = v["impacts"].as_array().unwrap();
        assert_eq!(impacts.len(), SAMPLES);
        assert_eq!(impacts[SAMPLES - 1]["sample"], SAMPLES as i64 - 1);
        assert_eq!(v["state"], "done");
        assert_eq!(v["result"]["dispersion"]["n"], SAMPLES);
    }
    assert!(jsons[0].len() > 8 << 20, "a large answer: {} bytes", jsons[0].len());
    // Gzipped, the answer ends whole (before the gzip was kept, the compression layer's encoder
    // polled the streamed body once more after its end, which panicked the unfused stream and cut
    // the answer off; found by schemathesis).
    let gz = c.get(format!("{base}/api/evaluations/{id}")).header("accept-encoding", "gzip").send().await.unwrap();
    assert_eq!(gz.headers()["content-encoding"], "gzip");
    let gz = gz.bytes().await.unwrap();
    let mut text = Vec::new();
    std::io::Read::read_to_end(&mut flate2::read::GzDecoder::new(&gz[..]), &mut text).unwrap();
    assert_eq!(text, jsons[0], "the gzip answer is the same bytes");

    let (peak, after) = (status_bytes(pid, "VmHWM"), status_bytes(pid, "VmRSS"));
    eprintln!("server resident: {} MB before, {} MB peak, {} MB after", before >> 20, peak >> 20, after >> 20);
    assert!(peak < RESIDENT_BOUND_BYTES, "peak resident {} MB", peak >> 20);
    assert!(after < RESIDENT_BOUND_BYTES, "resident after {} MB", after >> 20);
    server.kill().unwrap();
    server.wait().unwrap();
}

/// `gz` decompressed.
fn gunzip(gz: &[u8]) -> Vec<u8> {
    let mut plain = Vec::new();
    std::io::Read::read_to_end(&mut flate2::read::GzDecoder::new(gz), &mut plain).unwrap();
    plain
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_finished_answer_is_gzipped_once_to_its_exact_plain_bytes_and_its_gzip_tag_revalidates() {
    let dir = std::env::temp_dir().join(format!("tolplan-large-gzip-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let db = dir.join("t.db");
    let id = common::large_evaluation::store(&db, SAMPLES).await;
    let (mut server, base) = common::spawn_server(&db, &[], &[]);
    let c = reqwest::Client::new();
    let url = format!("{base}/api/evaluations/{id}");
    for accept in ["application/json", "text/csv"] {
        let get = |encoding: Option<&'static str>, held: Option<String>| {
            let mut request = c.get(&url).header("accept", accept);
            if let Some(e) = encoding {
                request = request.header("accept-encoding", e);
            }
            if let Some(tag) = held {
                request = request.header("if-none-match", tag);
            }
            request.send()
        };
        let plain = get(None, None).await.unwrap();
        assert!(plain.headers().get("content-encoding").is_none(), "{accept}");
        let tag = plain.headers()["etag"].to_str().unwrap().to_string();
        let plain = plain.bytes().await.unwrap();
        assert!(plain.len() > 5 << 20, "{accept}: a large answer, {} bytes", plain.len());

        // Twice gzipped: the same bytes, whole (with their length), which are the plain answer.
        let mut coded = Vec::new();
        for _ in 0..2 {
            let r = get(Some("gzip"), None).await.unwrap();
            assert_eq!(r.status(), 200);
            assert_eq!(r.headers()["content-encoding"], "gzip", "{accept}");
            assert_eq!(r.headers()["vary"], "accept, accept-encoding", "{accept}");
            assert_eq!(r.headers().get_all("vary").iter().count(), 1, "{accept}: Vary once");
            assert_eq!(r.headers()["etag"].to_str().unwrap(), format!("{}-gzip\"", tag.trim_end_matches('"')), "{accept}");
            let length: usize = r.headers()["content-length"].to_str().unwrap().parse().unwrap();
            let body = r.bytes().await.unwrap();
            assert_eq!(body.len(), length, "{accept}");
            coded.push(body);
        }
        assert_eq!(coded[0], coded[1], "{accept}: one strong tag, one byte sequence");
        assert!(coded[0].len() < plain.len() / 2, "{accept}: {} gzipped bytes", coded[0].len());
        assert_eq!(gunzip(&coded[0]), plain, "{accept}: the gzip is the plain answer");

        // The gzip tag revalidates gzipped, and the plain tag plainly.
        let gzip_tag = format!("{}-gzip\"", tag.trim_end_matches('"'));
        let r = get(Some("gzip"), Some(gzip_tag.clone())).await.unwrap();
        assert_eq!(r.status(), 304, "{accept}");
        assert_eq!(r.headers()["etag"].to_str().unwrap(), gzip_tag, "{accept}");
        assert!(r.bytes().await.unwrap().is_empty());
        let r = get(None, Some(tag.clone())).await.unwrap();
        assert_eq!((r.status().as_u16(), r.headers()["etag"].to_str().unwrap()), (304, tag.as_str()), "{accept}");
        // Another tag is a full answer.
        assert_eq!(get(Some("gzip"), Some("\"json-0-gzip\"".into())).await.unwrap().status(), 200, "{accept}");
    }
    server.kill().unwrap();
    server.wait().unwrap();
    let _ = std::fs::remove_dir_all(&dir);
}
