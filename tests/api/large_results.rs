//! Bounded memory under huge results read many times at once: 20 concurrent reads of a
//! 100 000-rocket evaluation, as CSV and as JSON, keep the server under 150 MB resident.
//!
//! Measured before: such an answer is 10.2 MB of JSON; 20 concurrent CSV reads pushed the server to
//! 485 MB resident, and it stayed at 460 MB (each read built the whole answer in memory).
//!
//! The evaluation is written into the database through the store, as a worker would commit it
//! (its impacts are made up, its statistics computed from them): flying 100 000 rockets would take
//! a minute here and has nothing to do with how the answer is served.

use std::path::Path;

use futures_util::future::join_all;
use serde_json::Value;
use tolplan::dispersion::{EvaluationResult, dispersion};
use tolplan::planning::commands::Evaluate;
use tolplan::planning::records::StoredRequest;
use tolplan::quality::{Quality, QualityMix};
use tolplan::store::Store;
use tolplan::store::batches::Committed;
use tolplan::store::evaluations::{ImpactRow, NewEvaluation};

use crate::common;

const SAMPLES: usize = 100_000;
/// The bound of the issue: resident set of the server, bytes.
const RESIDENT_BOUND_BYTES: u64 = 150 << 20;

/// A 100 000-impact evaluation, done; its id.
async fn store_large_evaluation(db: &Path) -> i64 {
    // Batches of 5000: the fixture commits 20 of them instead of 2000.
    let store = Store::open(db).await.unwrap().with_batch_samples(5000);
    let body = Evaluate {
        rocket_id: None,
        scenario: Default::default(),
        mix: QualityMix::uniform(&tolplan::rocket::reference_design().characteristics, Quality::Low),
        samples: SAMPLES as u64,
        seed: 1,
    };
    let request = StoredRequest::new(&body, tolplan::rocket::reference_design()).unwrap();
    let text = serde_json::to_string(&request).unwrap();
    let key = request.key();
    let submitted =
        store.submit_evaluation(NewEvaluation { key: &key, request_json: &text, samples: SAMPLES as i64 }, 10).await.unwrap().unwrap();
    let evaluation = submitted.evaluation_id();
    // Impacts spread like a Monte Carlo's (a fixed-increment sequence, no random numbers needed).
    let impacts: Vec<ImpactRow> = (0..SAMPLES)
        .map(|i| {
            let (a, b) = ((i as f64 * 0.618_033_988_75).fract(), (i as f64 * 0.414_213_562_37).fract());
            ImpactRow { sample: i as i64, range_m: 13_700.0 + 240.0 * (a - 0.5), drift_m: 15.0 + 130.0 * (b - 0.5), time_s: 48.0 + a }
        })
        .collect();
    let mix = body.mix.clone();
    let finish = move |all: Vec<ImpactRow>| {
        let range: Vec<f64> = all.iter().map(|i| i.range_m).collect();
        let drift: Vec<f64> = all.iter().map(|i| i.drift_m).collect();
        let result = EvaluationResult {
            mix,
            samples: SAMPLES as u64,
            seed: 1,
            qe_deg: 20.0,
            ideal: tolplan::flight::Impact { range_m: 13_700.0, drift_m: 15.0, time_s: 48.0, speed_m_s: 300.0 },
            dispersion: dispersion(&range, &drift).unwrap(),
            characteristics: vec![],
        };
        Ok(serde_json::to_string(&result).unwrap())
    };
    let mut last = None;
    while let Some(batch) = store.claim_batch("fixture", 0.0, f64::MAX).await.unwrap() {
        let chunk = &impacts[batch.first_sample as usize..batch.end_sample as usize];
        last = Some(store.commit_batch(&batch, "fixture", chunk, finish.clone()).await.unwrap());
    }
    assert_eq!(last, Some(Committed::Finished));
    store.pool.close().await;
    evaluation
}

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
    let id = store_large_evaluation(&db).await;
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
    // Compressed, the streamed answer ends whole: the gzip encoder polls the body once more after
    // its end, which panicked the unfused stream and cut the answer off (found by schemathesis).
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
