//! Fair claims with real flights (issue 25): a 1000-rocket evaluation posted while a 100 000-rocket
//! one runs is not left waiting for it. `store::batches` shows the order of the claims with
//! synthetic impacts; this flies the rockets through the server and its worker, and times them.

use std::time::{Duration, Instant};

use serde_json::{Value, json};

use crate::common::{self, TestApp};

const SHORT: u64 = 1000;
const LONG: u64 = 100_000;

/// Posts an evaluation of `samples` rockets of `mix` with `seed`; its job's id.
async fn post(app: &TestApp, mix: &Value, samples: u64, seed: u64) -> i64 {
    let body = json!({"mix": mix, "samples": samples, "seed": seed});
    let posted: Value = app.client.post(format!("{}/api/evaluations", app.base)).json(&body).send().await.unwrap().json().await.unwrap();
    posted["job"]["id"].as_i64().unwrap_or_else(|| panic!("a new job: {posted}"))
}

/// Job `id` once `until` holds of it, polled every 10 ms for at most 120 s.
async fn job_when(app: &TestApp, id: i64, what: &str, until: impl Fn(&Value) -> bool) -> Value {
    let deadline = Instant::now() + Duration::from_secs(120);
    loop {
        let job = app.get(&format!("/api/jobs/{id}")).await;
        if until(&job) {
            return job;
        }
        assert!(Instant::now() < deadline, "job {id} was not {what} within 120 s: {job}");
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
}

/// The wall time of a new evaluation of `samples` rockets of `mix`, from its POST until its job
/// reads done.
async fn run(app: &TestApp, mix: &Value, samples: u64, seed: u64) -> Duration {
    let started = Instant::now();
    let job = post(app, mix, samples, seed).await;
    job_when(app, job, "done", |j| j["state"] == "done").await;
    started.elapsed()
}

/// A 1000-rocket evaluation posted once a 100 000-rocket one is under way finishes within five
/// times its own time alone (issue 25's "a few multiples"; with the two jobs taking turns at the
/// one worker, about two), where with oldest job first it waited for all 100 000 (340 s, as the
/// issue measured). Its time alone is the mean of two runs on the idle server, one before the long
/// job and one after it is cancelled, so that a change of the machine's load during the test falls
/// on both sides; each run is a new evaluation (another seed of the same mix), timed from its POST
/// to its job reading done. The long job is a different mix, and it is cancelled once the short one
/// is done. Ratios of 1.7–2.7 in fourteen runs here (both backends, `uptime`'s load 2.3–4.2 from
/// other builds), 4–10 s a run: 1000 rockets alone took 0.8–2.5 s (docs/speed.md).
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_short_job_behind_a_long_one_finishes_within_a_few_multiples_of_its_time_alone() {
    let app = TestApp::start(common::config("fair", "flights", None)).await;
    let short = json!({"warhead": "SQ", "warhead_chamber": "HQ", "propellant": "SQ", "nozzle": "HQ"});
    let long = json!({"warhead": "LQ", "warhead_chamber": "LQ", "propellant": "LQ", "nozzle": "LQ"});
    // The first POST of a design flies its checks; a few rockets take that out of the timings.
    run(&app, &short, 4, 100).await;
    run(&app, &long, 4, 100).await;

    let alone_before = run(&app, &short, SHORT, 1).await;
    let long_job = post(&app, &long, LONG, 9).await;
    job_when(&app, long_job, "under way", |j| j["state"] == "running" && j["samples_done"].as_i64() > Some(0)).await;
    let behind = run(&app, &short, SHORT, 2).await;
    let cancelled: Value = app.client.post(format!("{}/api/jobs/{long_job}/cancel", app.base)).send().await.unwrap().json().await.unwrap();
    assert_eq!(cancelled["state"], "cancelled", "the long job was still running: {cancelled}");
    let long_done = cancelled["samples_done"].as_i64().unwrap();
    // The worker gives up the long job's batch in flight within a batch's time or a renewal.
    job_when(&app, long_job, "cancelled", |j| j["state"] == "cancelled").await;
    tokio::time::sleep(Duration::from_millis(300)).await;
    let alone_after = run(&app, &short, SHORT, 3).await;

    let alone = (alone_before + alone_after) / 2;
    let ratio = behind.as_secs_f64() / alone.as_secs_f64();
    println!(
        "{SHORT} rockets alone: {:.2} s and {:.2} s (mean {:.2} s); behind a {LONG}-rocket job: {:.2} s, {ratio:.2} times; \
         the long job had {long_done} rockets done when cancelled",
        alone_before.as_secs_f64(),
        alone_after.as_secs_f64(),
        alone.as_secs_f64(),
        behind.as_secs_f64()
    );
    assert!(ratio <= 5.0, "behind the long job the short one took {ratio:.2} times its time alone ({behind:?} against {alone:?})");
    // Untimed: the two took turns, so the long job flew about as many rockets meanwhile (1050 in
    // every run here: its first batch, and 20 in turns with the short job's 20).
    assert!(long_done <= 2 * SHORT as i64, "the long job flew {long_done} rockets while the short one's {SHORT} flew");
}
