//! Durability: a server killed with SIGKILL in the middle of a job, restarted on the same database,
//! finishes the job with results identical to an uninterrupted run.

use std::process::Command;
use std::time::{Duration, Instant};

use serde_json::{Value, json};

use crate::common;

fn get(base: &str, path: &str) -> Value {
    // A blocking client keeps this test free of an async runtime.
    let rt = tokio::runtime::Builder::new_current_thread().enable_all().build().unwrap();
    rt.block_on(async { reqwest::get(format!("{base}{path}")).await.unwrap().json().await.unwrap() })
}

fn post(base: &str, path: &str, body: &Value) -> Value {
    let rt = tokio::runtime::Builder::new_current_thread().enable_all().build().unwrap();
    rt.block_on(async { reqwest::Client::new().post(format!("{base}{path}")).json(body).send().await.unwrap().json().await.unwrap() })
}

fn wait_for(base: &str, job: i64, until: impl Fn(&Value) -> bool, timeout: Duration) -> Value {
    let start = Instant::now();
    loop {
        let j = get(base, &format!("/api/jobs/{job}"));
        if until(&j) {
            return j;
        }
        assert!(start.elapsed() < timeout, "timed out waiting on job {job}: {j}");
        std::thread::sleep(Duration::from_millis(25));
    }
}

#[test]
fn a_killed_job_resumes_and_ends_as_an_uninterrupted_run() {
    let body =
        json!({ "mix": { "warhead": "LQ", "warhead_chamber": "SQ", "propellant": "HQ", "nozzle": "LQ" }, "samples": 4000, "seed": 77 });

    // Interrupted: kill the server once some batches have committed, but not all.
    let db = common::temp_db("crash", "killed");
    let (mut server, base) = common::spawn_server(&db, &["--lease-s", "2"], &[]);
    let posted = post(&base, "/api/evaluations", &body);
    let (eval, job) = (posted["evaluation_id"].as_i64().unwrap(), posted["job"]["id"].as_i64().unwrap());
    wait_for(&base, job, |j| j["samples_done"].as_i64().unwrap() >= 200, Duration::from_secs(60));
    // Frozen while it holds a batch, then killed: that batch was in flight and must be flown again.
    let rt = tokio::runtime::Builder::new_current_thread().enable_all().build().unwrap();
    let store = rt.block_on(tolplan::store::Store::open(&db)).unwrap();
    let held = rt.block_on(common::freeze_holding_a_batch(&store, job, server.id()));
    server.kill().unwrap(); // SIGKILL
    server.wait().unwrap();
    let done_at_kill = rt.block_on(store.job(job)).unwrap().unwrap().samples_done;
    // 4000 rockets are about 2.6 s of work at the benchmarked 1 525 rockets/s on two threads, so the
    // kill lands mid-job even on a busy machine.
    assert!(done_at_kill < 4000, "the job finished before the kill; make it longer");

    // Restart on the same database: the lease runs out and the job resumes from its batches.
    let (mut server, base) = common::spawn_server(&db, &["--lease-s", "2"], &[]);
    let finished = wait_for(&base, job, |j| j["state"] == "done", Duration::from_secs(120));
    assert!(finished["attempts"].as_i64().unwrap() >= 2, "{finished}");
    let again = rt.block_on(store.batches_of_job(job)).unwrap().into_iter().find(|b| b.first_sample == held.first_sample).unwrap();
    assert!(again.attempts >= 2 && again.committed_by.is_some(), "the batch in flight at the kill: {again:?}");
    let resumed = get(&base, &format!("/api/evaluations/{eval}"));
    server.kill().unwrap();
    server.wait().unwrap();

    // Uninterrupted, on a fresh database.
    let (mut server, base) = common::spawn_server(&common::temp_db("crash", "clean"), &["--lease-s", "2"], &[]);
    let posted = post(&base, "/api/evaluations", &body);
    wait_for(&base, posted["job"]["id"].as_i64().unwrap(), |j| j["state"] == "done", Duration::from_secs(120));
    let clean = get(&base, &format!("/api/evaluations/{}", posted["evaluation_id"]));
    server.kill().unwrap();
    server.wait().unwrap();

    assert_eq!(resumed["impacts"], clean["impacts"]);
    assert_eq!(resumed["result"], clean["result"]);
    assert_eq!(resumed["impacts"].as_array().unwrap().len(), 4000);
}

#[test]
fn sigterm_stops_cleanly_and_gives_the_running_job_back() {
    let db = common::temp_db("crash", "term");
    let (mut server, base) = common::spawn_server(&db, &["--lease-s", "2"], &[]);
    let body =
        json!({ "mix": { "warhead": "LQ", "warhead_chamber": "LQ", "propellant": "LQ", "nozzle": "LQ" }, "samples": 20000, "seed": 5 });
    let job = post(&base, "/api/evaluations", &body)["job"]["id"].as_i64().unwrap();
    wait_for(&base, job, |j| j["samples_done"].as_i64().unwrap() >= 100, Duration::from_secs(60));
    let status = Command::new("kill").args(["-TERM", &server.id().to_string()]).status().unwrap();
    assert!(status.success());
    let start = Instant::now();
    let exit = loop {
        if let Some(s) = server.try_wait().unwrap() {
            break s;
        }
        assert!(start.elapsed() < Duration::from_secs(15), "the server did not stop on SIGTERM");
        std::thread::sleep(Duration::from_millis(20));
    };
    assert!(exit.success(), "exit status {exit}");
    // On the next start the job is queued again (released, not left to its lease) with its batches.
    let (mut server, base) = common::spawn_server(&db, &["--lease-s", "2"], &[]);
    let j = get(&base, &format!("/api/jobs/{job}"));
    assert!(j["samples_done"].as_i64().unwrap() >= 100, "{j}");
    assert_ne!(j["state"], "failed");
    post(&base, &format!("/api/jobs/{job}/cancel"), &json!({}));
    server.kill().unwrap();
    server.wait().unwrap();
}
