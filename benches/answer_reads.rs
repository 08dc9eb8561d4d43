//! The first and the second gzip read of a 100 000-rocket answer, as JSON and as CSV, over HTTP
//! from a `tolplan serve` on loopback; then twenty concurrent gzip CSV reads of it.
//!
//! `cargo bench --bench answer_reads`; with `TOLPLAN_BENCH_BEFORE=/path/to/an/older/tolplan`, the
//! trials alternate between that binary and this one, so that a change of load on the machine
//! falls on both. The evaluation is stored through the store with synthetic impacts
//! (`tests/common/large_evaluation.rs`), the same answer path as a flown one. Each trial starts a
//! fresh server on that database, so its first read finds nothing kept; a read is timed from the
//! request to the last byte of the body, which is left compressed (the client only sends
//! `Accept-Encoding: gzip`). Medians of the trials are printed, with the plain (identity) reads for
//! comparison and the load average before and after. (Not criterion: a read is up to seconds and
//! the first of each trial needs a fresh process.)

#[path = "../tests/common/large_evaluation.rs"]
mod large_evaluation;

use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const SAMPLES: usize = 100_000;
const TRIALS: usize = 5;
/// Reads of each kind per trial: the first, the second, and one more.
const READS: usize = 3;
const CONCURRENT_READERS: usize = 20;

fn serve(binary: &str, db: &std::path::Path) -> (Child, String) {
    let mut child = Command::new(binary)
        .args(["serve", "--bind", "127.0.0.1:0", "--workers", "0", "--db", db.to_str().unwrap()])
        .env("RUST_LOG", "warn")
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("the tolplan binary starts");
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap()).read_line(&mut line).unwrap();
    let base = line.trim().strip_prefix("listening on ").expect("the server's first line").to_string();
    (child, base)
}

/// One read of the answer: its time and its size on the wire.
async fn read(client: &reqwest::Client, url: &str, csv: bool, gzip: bool) -> (Duration, usize) {
    let mut request = client.get(url);
    if csv {
        request = request.header("accept", "text/csv");
    }
    if gzip {
        request = request.header("accept-encoding", "gzip");
    }
    let start = Instant::now();
    let response = request.send().await.unwrap();
    assert_eq!(response.status(), 200);
    assert_eq!(response.headers().get("content-encoding").is_some(), gzip);
    let body = response.bytes().await.unwrap();
    (start.elapsed(), body.len())
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn load() -> String {
    std::fs::read_to_string("/proc/loadavg").unwrap_or_default().split_whitespace().take(3).collect::<Vec<_>>().join(" ")
}

fn main() {
    // `cargo bench` passes `--bench`; `cargo test --benches` would pass nothing: run only for the former.
    if !std::env::args().any(|a| a == "--bench") {
        return;
    }
    let dir = std::env::temp_dir().join(format!("tolplan-bench-answers-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let db = dir.join("answers.db");
    let runtime = tokio::runtime::Runtime::new().unwrap();
    let id = runtime.block_on(large_evaluation::store(&db, SAMPLES));
    println!("load average before: {}", load());
    let mut binaries = vec![("this build", env!("CARGO_BIN_EXE_tolplan").to_string())];
    if let Ok(before) = std::env::var("TOLPLAN_BENCH_BEFORE") {
        binaries.insert(0, ("before", before));
    }
    let client = reqwest::Client::new();
    let kinds = [("JSON gzip", false, true), ("CSV gzip", true, true), ("JSON plain", false, false), ("CSV plain", true, false)];
    // times[binary][kind][read] over the trials, s
    let mut times = vec![vec![vec![Vec::new(); READS]; kinds.len()]; binaries.len()];
    let mut sizes = vec![vec![0; kinds.len()]; binaries.len()];
    for trial in 0..TRIALS {
        for (b, (label, binary)) in binaries.iter().enumerate() {
            let (mut server, base) = serve(binary, &db);
            let url = format!("{base}/api/evaluations/{id}");
            for (k, &(name, csv, gzip)) in kinds.iter().enumerate() {
                for (r, reads) in times[b][k].iter_mut().enumerate() {
                    let (took, size) = runtime.block_on(read(&client, &url, csv, gzip));
                    println!("trial {trial}, {label}: {name} read {}: {:.3} s, {size} bytes", r + 1, took.as_secs_f64());
                    reads.push(took.as_secs_f64());
                    sizes[b][k] = size;
                }
            }
            let _ = server.kill();
            let _ = server.wait();
        }
    }
    let mut concurrent = Vec::new();
    for (_, binary) in &binaries {
        let (mut server, base) = serve(binary, &db);
        let url = format!("{base}/api/evaluations/{id}");
        let start = Instant::now();
        let all = runtime.block_on(futures_util::future::join_all((0..CONCURRENT_READERS).map(|_| read(&client, &url, true, true))));
        let slowest = all.iter().map(|(t, _)| t.as_secs_f64()).fold(0.0, f64::max);
        concurrent.push((start.elapsed().as_secs_f64(), slowest));
        let _ = server.kill();
        let _ = server.wait();
    }
    println!("load average after: {}", load());
    println!("{SAMPLES} rockets, medians of {TRIALS} trials (a fresh server each):");
    for (b, (label, _)) in binaries.iter().enumerate() {
        for (k, &(name, _, _)) in kinds.iter().enumerate() {
            let m: Vec<String> = times[b][k].iter().map(|t| format!("{:.3} s", median(t.clone()))).collect();
            println!("  {label}: {name} ({} bytes): first {}, second {}, third {}", sizes[b][k], m[0], m[1], m[2]);
        }
        let (wall, slowest) = concurrent[b];
        println!(
            "  {label}: {CONCURRENT_READERS} concurrent CSV gzip reads on a fresh server: all done in {wall:.2} s (slowest {slowest:.2} s)"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
