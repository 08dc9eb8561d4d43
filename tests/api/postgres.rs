//! The store on PostgreSQL: what only a second process or a second backend can show.
//!
//! The tests that need a server are `#[ignore]`d, so a plain `cargo test` needs no PostgreSQL and
//! lists them as ignored. `.ci/run` starts one, sets `TOLPLAN_TEST_POSTGRES_URL` and runs them with
//! `-- --ignored`; then a server that cannot be reached fails them. (`.ci/run` also runs the
//! store's and the service's own tests on PostgreSQL, with `TOLPLAN_TEST_BACKEND=postgres`.)

use crate::common;

use std::path::PathBuf;

use serde_json::{Value, json};
use tolplan::store::Store;
use tolplan::store::evaluations::NewEvaluation;

/// The test server's URL. These tests are `#[ignore]`d, so they run only when asked for
/// (`cargo test --release -- --ignored`, as `.ci/run` does); asked for without a server, they fail.
fn server() -> String {
    std::env::var("TOLPLAN_TEST_POSTGRES_URL")
        .expect("TOLPLAN_TEST_POSTGRES_URL names the PostgreSQL server these tests need (.ci/postgres starts one)")
}

/// A fresh database on the test server, as `--db` takes it.
fn fresh(base: &str, name: &str) -> PathBuf {
    PathBuf::from(tolplan::store::fresh_database_url(base, &format!("pg_{name}")))
}

/// Without the claim's row lock (`FOR UPDATE SKIP LOCKED`, `Store::claim_batch`) this failed 3
/// runs in 3 ("a batch was claimed twice"; measured when the claim took whole jobs, and again with
/// batches).
#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
#[ignore = "needs PostgreSQL: TOLPLAN_TEST_POSTGRES_URL (.ci/run starts one and runs these with --ignored)"]
async fn two_stores_on_one_database_never_claim_the_same_batch() {
    let base = server();
    let db = fresh(&base, "claims");
    // 40 jobs of 10 samples in batches of 2: 200 batches.
    let a = Store::open(&db).await.expect("the test server answers").with_batch_samples(2);
    let b = Store::open(&db).await.unwrap();
    let jobs = 40;
    for k in 0..jobs {
        let key = format!("k{k}");
        let new = NewEvaluation { key: &key, request_json: "{}", samples: 10, batch_samples: None };
        a.submit_evaluation(new, 1000).await.unwrap().expect("room in the queue");
    }
    // Eight claimers, four on each store (each its own pool of connections), all at once.
    let claimers: Vec<_> = (0..8)
        .map(|k| {
            let store = if k % 2 == 0 { a.clone() } else { b.clone() };
            tokio::spawn(async move {
                let mut got = Vec::new();
                while let Some(batch) = store.claim_batch(&format!("w{k}"), 0.0, 1e12).await.unwrap() {
                    got.push(batch.id);
                }
                got
            })
        })
        .collect();
    let mut claimed = Vec::new();
    for c in claimers {
        claimed.extend(c.await.unwrap());
    }
    claimed.sort_unstable();
    let n = claimed.len();
    claimed.dedup();
    assert_eq!(claimed.len(), n, "a batch was claimed twice");
    assert_eq!(n, jobs * 5, "every batch was claimed once");
}

/// Eight workers on two stores commit the batches of one job at once (commits lock rows, not the
/// store): each batch is stored once, the progress adds up, and the result is computed exactly
/// once, by whichever commit was the last. (With the count of open batches moved before the job's
/// row is locked, no commit finished the job: 3 runs in 3.)
#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
#[ignore = "needs PostgreSQL: TOLPLAN_TEST_POSTGRES_URL (.ci/run starts one and runs these with --ignored)"]
async fn concurrent_commits_of_one_job_finish_it_exactly_once() {
    use std::sync::Arc;
    use std::sync::atomic::{AtomicUsize, Ordering};
    use tolplan::store::batches::Committed;
    use tolplan::store::evaluations::ImpactRow;
    let base = server();
    let db = fresh(&base, "commits");
    let a = Store::open(&db).await.expect("the test server answers").with_batch_samples(3);
    let b = Store::open(&db).await.unwrap();
    let samples = 600;
    let new = NewEvaluation { key: "k", request_json: "{}", samples, batch_samples: None };
    let job = match a.submit_evaluation(new, 10).await.unwrap().unwrap() {
        tolplan::planning::Submitted::Pending { job, .. } => job.id,
        other => panic!("{other:?}"),
    };
    let finishes = Arc::new(AtomicUsize::new(0));
    let workers: Vec<_> = (0..8)
        .map(|k| {
            let (store, finishes) = (if k % 2 == 0 { a.clone() } else { b.clone() }, finishes.clone());
            tokio::spawn(async move {
                let mut outcomes = Vec::new();
                while let Some(batch) = store.claim_batch(&format!("w{k}"), 0.0, 1e12).await.unwrap() {
                    let rows: Vec<ImpactRow> = (batch.first_sample..batch.end_sample)
                        .map(|i| ImpactRow { sample: i, range_m: i as f64, drift_m: 0.0, time_s: 1.0 })
                        .collect();
                    let finishes = finishes.clone();
                    let finish = move |all: Vec<ImpactRow>| {
                        finishes.fetch_add(1, Ordering::SeqCst);
                        assert_eq!(all.len(), 600, "the last commit sees every impact");
                        assert!(all.windows(2).all(|w| w[0].sample + 1 == w[1].sample), "in sample order");
                        Ok("{}".to_string())
                    };
                    outcomes.push(store.commit_batch(&batch, &format!("w{k}"), &rows, finish).await.unwrap());
                }
                outcomes
            })
        })
        .collect();
    let mut outcomes = Vec::new();
    for w in workers {
        outcomes.extend(w.await.unwrap());
    }
    assert_eq!(outcomes.len(), 200, "200 batches, each claimed and committed once");
    assert_eq!(outcomes.iter().filter(|o| **o == Committed::Finished).count(), 1, "{outcomes:?}");
    assert!(outcomes.iter().all(|o| *o == Committed::Stored || *o == Committed::Finished), "{outcomes:?}");
    assert_eq!(finishes.load(Ordering::SeqCst), 1);
    let row = a.job(job).await.unwrap().unwrap();
    assert_eq!((row.state.as_str(), row.samples_done), ("done", samples));
}

/// The same request answered on SQLite and on PostgreSQL: the same impacts, byte for byte (the CSV),
/// and the same cost-table versioning, 412 and all.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs PostgreSQL: TOLPLAN_TEST_POSTGRES_URL (.ci/run starts one and runs these with --ignored)"]
async fn the_service_answers_the_same_on_both_backends() {
    let base = server();
    let http = reqwest::Client::new();
    let mut answers = Vec::new();
    for db in [common::temp_db("postgres-same", "sqlite"), fresh(&base, "same")] {
        let mut config = common::config("postgres-same", "unused", None);
        config.db = db;
        let url = common::start(config).await;
        let body = json!({"mix": {"warhead": "SQ", "warhead_chamber": "SQ", "propellant": "SQ", "nozzle": "LQ"}, "samples": 64, "seed": 7});
        let posted: Value = http.post(format!("{url}/api/evaluations")).json(&body).send().await.unwrap().json().await.unwrap();
        let id = posted["evaluation_id"].as_i64().or(posted["id"].as_i64()).unwrap();
        // (A running evaluation answers 200 too, with the impacts so far: wait for its state.)
        while common::get_json(&http, &format!("{url}/api/evaluations/{id}")).await["state"] != "done" {
            tokio::time::sleep(std::time::Duration::from_millis(100)).await;
        }
        let csv = http.get(format!("{url}/api/evaluations/{id}")).header("accept", "text/csv").send().await.unwrap().bytes().await.unwrap();
        assert_eq!(String::from_utf8_lossy(&csv).lines().count(), 65, "a header and 64 rockets");
        let table = common::post_table(&http, &url, "plant A").await;
        let tid = table["id"].as_i64().unwrap();
        let put = |nozzle: f64, if_match: &str| {
            http.put(format!("{url}/api/cost-tables/{tid}"))
                .header("if-match", if_match)
                .json(&json!({"table": common::table(nozzle)}))
                .send()
        };
        assert_eq!(put(99.0, "\"v1\"").await.unwrap().status(), 200);
        assert_eq!(put(98.0, "\"v1\"").await.unwrap().status(), 412, "a stale If-Match");
        let versions = common::get_json(&http, &format!("{url}/api/cost-tables/{tid}/versions")).await;
        answers.push((csv, versions["versions"].as_array().unwrap().len()));
    }
    assert_eq!(answers[0].0, answers[1].0, "the impacts differ between SQLite and PostgreSQL");
    assert_eq!(answers[0].1, 2);
    assert_eq!(answers[1].1, 2);
}

#[tokio::test]
async fn a_password_in_the_url_is_not_shown() {
    let shown = tolplan::store::describe(std::path::Path::new("postgres://planner:s3cret@db.example:5432/tolplan"));
    assert_eq!(shown, "postgres://planner:***@db.example:5432/tolplan");
    assert_eq!(tolplan::store::describe(std::path::Path::new("./data/tolplan.db")), "./data/tolplan.db");
}

/// `tolplan worker` on `db` with one thread and a 2 s lease; the child, once it says it works.
fn spawn_worker(db: &std::path::Path) -> std::process::Child {
    let (child, line) = common::spawn_tolplan(None, &["worker", "--db", db.to_str().unwrap(), "--lease-s", "2", "--threads", "1"], &[]);
    assert!(line.starts_with("working on postgres://"), "{line}");
    child
}

/// Waits for evaluation `eval` to be done on the server at `url`; its impacts as CSV.
async fn csv_when_done(client: &reqwest::Client, url: &str, eval: i64) -> Vec<u8> {
    use std::time::{Duration, Instant};
    let deadline = Instant::now() + Duration::from_secs(600);
    // (A running evaluation answers 200 too, with the impacts so far: wait for its state.)
    loop {
        let state = common::get_json(client, &format!("{url}/api/evaluations/{eval}")).await["state"].clone();
        if state == "done" {
            break;
        }
        assert!(state == "queued" || state == "running", "evaluation {eval} ended {state}");
        assert!(Instant::now() < deadline, "evaluation {eval} never finished");
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    client.get(format!("{url}/api/evaluations/{eval}")).header("accept", "text/csv").send().await.unwrap().bytes().await.unwrap().to_vec()
}

/// The process id that leads a lease owner's name (`worker_name`).
fn pid_of(owner: &str) -> u32 {
    owner.split('-').next().unwrap().parse().unwrap()
}

/// Three `tolplan worker` processes share one 20 000-rocket job that a `serve --workers 0` took:
/// one, frozen while it holds a batch, is killed with SIGKILL; its batch is flown again by another
/// after the lease; the impacts are byte for byte those of a single-process SQLite run of the same
/// request; every batch was committed once, by one of the workers.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs PostgreSQL: TOLPLAN_TEST_POSTGRES_URL (.ci/run starts one and runs these with --ignored)"]
async fn three_worker_processes_share_a_job_and_survive_a_kill() {
    use std::collections::BTreeSet;
    let base = server();
    let db = fresh(&base, "workers");
    let (http, url) = common::spawn_server(&db, &["--workers", "0", "--lease-s", "2"], &[]);
    let mut workers = vec![spawn_worker(&db), spawn_worker(&db), spawn_worker(&db)];
    let pids: Vec<u32> = workers.iter().map(|w| w.id()).collect();
    let client = reqwest::Client::new();
    let samples = 20_000;
    let body =
        json!({"mix": {"warhead": "LQ", "warhead_chamber": "SQ", "propellant": "HQ", "nozzle": "LQ"}, "samples": samples, "seed": 11});
    let posted: Value = client.post(format!("{url}/api/evaluations")).json(&body).send().await.unwrap().json().await.unwrap();
    let (eval, job) = (posted["evaluation_id"].as_i64().unwrap(), posted["job"]["id"].as_i64().unwrap());
    // Once a fifth of the batches are in, freeze one worker while it holds a batch, and kill it.
    let store = Store::open(&db).await.unwrap();
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(300);
    while store.job(job).await.unwrap().unwrap().samples_done < samples / 5 {
        assert!(std::time::Instant::now() < deadline, "the workers made no progress");
        tokio::time::sleep(std::time::Duration::from_millis(50)).await;
    }
    let victim = 1;
    let held = common::freeze_holding_a_batch(&store, job, pids[victim]).await;
    workers[victim].kill().unwrap(); // SIGKILL
    workers[victim].wait().unwrap();

    let shared = csv_when_done(&client, &url, eval).await;
    let after = common::get_json(&client, &format!("{url}/api/jobs/{job}")).await;
    assert_eq!(after["state"], "done");
    assert_eq!(after["samples_done"], samples, "progress counts each sample once: {after}");
    assert!(after["attempts"].as_i64().unwrap() >= 2, "no batch was taken over: {after}");
    let batches = store.batches_of_job(job).await.unwrap();
    assert_eq!(batches.len() as i64, samples / 50);
    // Every batch is committed, once (a commit checks its lease and marks the batch, so a second
    // commit of it is refused), by one of the three; together they tile [0, samples).
    let mut next = 0;
    let mut committers = BTreeSet::new();
    for b in &batches {
        assert_eq!(b.first_sample, next, "batches tile the samples");
        next = b.end_sample;
        let by = b.committed_by.as_deref().unwrap_or_else(|| panic!("batch {b:?} never committed"));
        assert!(pids.contains(&pid_of(by)), "{b:?} committed by a stranger");
        committers.insert(pid_of(by));
    }
    assert_eq!(next, samples);
    let retried = batches.iter().find(|b| b.first_sample == held.first_sample).unwrap();
    assert!(retried.attempts >= 2, "the batch in flight at the kill was claimed once only: {retried:?}");
    assert_ne!(pid_of(retried.committed_by.as_deref().unwrap()), pids[victim], "a dead worker committed");
    assert!(committers.len() >= 2, "one process did all the work: {committers:?}");
    // Before the kill all three took part.
    assert!(committers.contains(&pids[victim]), "the killed worker had committed nothing: {committers:?}");

    // The same request on SQLite, in one process.
    let (single, single_url) = common::spawn_server(&common::temp_db("postgres-workers", "single"), &[], &[]);
    let posted: Value = client.post(format!("{single_url}/api/evaluations")).json(&body).send().await.unwrap().json().await.unwrap();
    let alone = csv_when_done(&client, &single_url, posted["evaluation_id"].as_i64().unwrap()).await;
    assert_eq!(String::from_utf8_lossy(&shared).lines().count(), samples as usize + 1);
    assert!(shared == alone, "the impacts differ from a single-process run");
    for mut p in workers.into_iter().chain([http, single]) {
        let _ = p.kill();
        let _ = p.wait();
    }
}

/// A goal posted to an HTTP-only server is solved from a Monte Carlo surface whose runs the worker
/// processes flew, once: one solution version, whichever worker finished the last run.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs PostgreSQL: TOLPLAN_TEST_POSTGRES_URL (.ci/run starts one and runs these with --ignored)"]
async fn a_goal_is_solved_once_from_runs_the_workers_flew() {
    use std::time::{Duration, Instant};
    let base = server();
    let db = fresh(&base, "goal");
    let (http, url) = common::spawn_server(&db, &["--workers", "0", "--lease-s", "2", "--batch-samples", "10"], &[]);
    let workers = vec![spawn_worker(&db), spawn_worker(&db)];
    let pids: Vec<u32> = workers.iter().map(|w| w.id()).collect();
    let client = reqwest::Client::new();
    let table = common::post_table(&client, &url, "workers' table").await;
    let goal = json!({"cost_table_id": table["id"], "target_area_m2": 60000.0, "samples": 40, "seed": 9, "method": "monte_carlo"});
    let posted = client.post(format!("{url}/api/optimisations")).json(&goal).send().await.unwrap();
    assert_eq!(posted.status(), 202);
    let posted: Value = posted.json().await.unwrap();
    let id = posted["id"].as_i64().unwrap();
    let deadline = Instant::now() + Duration::from_secs(300);
    let solved = loop {
        let g = common::get_json(&client, &format!("{url}/api/optimisations/{id}")).await;
        if g["state"] == "solved" {
            break g;
        }
        assert!(Instant::now() < deadline, "never solved: {g}");
        tokio::time::sleep(Duration::from_millis(100)).await;
    };
    let runs = solved["surface"]["runs_total"].as_i64().unwrap();
    assert!(runs > 1, "{solved}");
    assert_eq!(solved["surface"]["runs_done"], runs);
    // Every run's every batch was flown by one of the worker processes (the server has none).
    let store = Store::open(&db).await.unwrap();
    let jobs = common::get_json(&client, &format!("{url}/api/jobs?limit=100")).await;
    // (The solution's confirming run may still be in flight: the finished jobs are the runs, and it
    // when it is done.)
    let done: Vec<&Value> = jobs["jobs"].as_array().unwrap().iter().filter(|j| j["state"] == "done").collect();
    assert!(done.len() as i64 >= runs, "{} jobs done for {runs} runs", done.len());
    let mut committers = std::collections::BTreeSet::new();
    for j in done {
        for b in store.batches_of_job(j["id"].as_i64().unwrap()).await.unwrap() {
            let by = b.committed_by.unwrap_or_else(|| panic!("job {j}: an open batch"));
            committers.insert(pid_of(&by));
        }
    }
    assert!(committers.iter().all(|p| pids.contains(p)), "{committers:?} are not the workers {pids:?}");
    assert_eq!(committers.len(), 2, "both workers flew runs: {committers:?}");
    // Solved once: the duty pass polls while the workers finish runs, and a second pass must not
    // make a second version. The only later versions are correction rounds, each once: the
    // confirming run is judged on its controlled estimate, precise enough at 40 rockets to show a
    // 40-rocket Monte Carlo surface's own sampling error as a miss.
    tokio::time::sleep(Duration::from_secs(5)).await;
    let history = common::get_json(&client, &format!("{url}/api/optimisations/{id}/history")).await;
    let versions = history["versions"].as_array().unwrap();
    assert_eq!(versions[0]["reason"], "created", "{history}");
    assert!(versions.len() <= 4, "at most three correction rounds: {history}");
    assert!(versions[1..].iter().all(|v| v["reason"] == "confirmation_missed"), "{history}");
    for mut p in workers.into_iter().chain([http]) {
        let _ = p.kill();
        let _ = p.wait();
    }
}
