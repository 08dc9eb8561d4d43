//! What the tests that run the service in their own process share: a fresh database file, a
//! loopback configuration, and a started server.

#![allow(dead_code)] // each test binary uses its own part

use std::path::PathBuf;

use tolplan::service::{ServeConfig, serve};

pub mod bad_measurements;
pub mod large_evaluation;

/// A fresh database for the test `name` of `suite`: a file in a fresh directory, unique to this
/// test binary's process; or, when `.ci/run` asks for PostgreSQL (`TOLPLAN_TEST_BACKEND=postgres`
/// with `TOLPLAN_TEST_POSTGRES_URL`), the URL of a database of that name, which the store creates.
pub fn temp_db(suite: &str, name: &str) -> PathBuf {
    if let Some(base) = tolplan::store::test_postgres_base() {
        return PathBuf::from(tolplan::store::fresh_database_url(&base, &format!("{suite}_{name}")));
    }
    let dir = std::env::temp_dir().join(format!("tolplan-{suite}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir.join("test.db")
}

/// Port 0 on loopback, one worker, a fresh database, the page built into the binary.
pub fn config(suite: &str, name: &str, token: Option<&str>) -> ServeConfig {
    ServeConfig {
        bind: "127.0.0.1:0".parse().unwrap(),
        db: temp_db(suite, name),
        workers: 1,
        token: token.map(str::to_string),
        cors_origins: vec![],
        static_dir: None,
        max_queue: 100,
        lease_s: 30.0,
        batch_samples: tolplan::store::batches::DEFAULT_BATCH_SAMPLES as u64,
        nightly_at: None,
        max_connections: None,
        header_timeout_s: tolplan::service::listener::DEFAULT_HEADER_TIMEOUT_S,
        shutdown_grace_s: tolplan::service::listener::DEFAULT_SHUTDOWN_GRACE_S,
        db_timeout_s: tolplan::store::DEFAULT_DB_TIMEOUT.as_secs_f64(),
        db_pool: None,
        db_password: None,
        keep_days: tolplan::store::retention::DEFAULT_KEEP_DAYS,
        surface_scale: 1.0,
    }
}

/// Starts a server in this process; returns its base URL.
pub async fn start(config: ServeConfig) -> String {
    // The server's log (an internal error's detail, say) is shown with a failing test's output.
    let _ = tracing_subscriber::fmt().with_test_writer().try_init();
    let (tx, rx) = tokio::sync::oneshot::channel();
    tokio::spawn(async move {
        serve(config, move |addr| {
            let _ = tx.send(addr);
        })
        .await
        .unwrap();
    });
    format!("http://{}", rx.await.unwrap())
}

/// Starts the built `tolplan serve` on port 0 on `db`, with `args` added and `envs` set; returns
/// the child and its base URL (from its first line).
pub fn spawn_server(db: &std::path::Path, args: &[&str], envs: &[(&str, &str)]) -> (std::process::Child, String) {
    spawn_server_in(None, db, args, envs)
}

/// As [`spawn_server`], started in the directory `dir` when given (`db` then may be relative to it).
pub fn spawn_server_in(
    dir: Option<&std::path::Path>,
    db: &std::path::Path,
    args: &[&str],
    envs: &[(&str, &str)],
) -> (std::process::Child, String) {
    let serve = ["serve", "--bind", "127.0.0.1:0", "--db", db.to_str().unwrap()];
    let (child, line) = spawn_tolplan(dir, &[&serve[..], args].concat(), envs);
    let base = line.trim().strip_prefix("listening on ").expect("the first line names the address").to_string();
    (child, base)
}

/// Starts the built `tolplan` with `args` (in `dir` when given, `RUST_LOG=warn`, `envs` set, stderr
/// dropped); returns the child and the first line it printed on stdout.
pub fn spawn_tolplan(dir: Option<&std::path::Path>, args: &[&str], envs: &[(&str, &str)]) -> (std::process::Child, String) {
    use std::io::{BufRead, BufReader};
    use std::process::{Command, Stdio};
    let mut command = Command::new(env!("CARGO_BIN_EXE_tolplan"));
    if let Some(dir) = dir {
        command.current_dir(dir);
    }
    let mut child =
        command.args(args).env("RUST_LOG", "warn").envs(envs.iter().copied()).stdout(Stdio::piped()).stderr(Stdio::null()).spawn().unwrap();
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap()).read_line(&mut line).unwrap();
    (child, line)
}

/// Sends `signal` (`STOP`, `CONT`, `TERM`, …) to process `pid`.
pub fn signal(pid: u32, signal: &str) {
    let status = std::process::Command::new("kill").args([format!("-{signal}"), pid.to_string()]).status().unwrap();
    assert!(status.success(), "kill -{signal} {pid}");
}

/// Freezes process `pid` (SIGSTOP) at a moment when it holds an open batch of `job`, and returns
/// that batch: the caller can then kill it knowing the batch was in flight (a kill between a
/// commit and the next claim would interrupt nothing). `store` must be open before the freeze.
pub async fn freeze_holding_a_batch(store: &tolplan::store::Store, job: i64, pid: u32) -> tolplan::store::batches::BatchState {
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(120);
    let mine = format!("{pid}-");
    loop {
        assert!(std::time::Instant::now() < deadline, "process {pid} never held a batch of job {job}");
        signal(pid, "STOP");
        let held = store
            .batches_of_job(job)
            .await
            .unwrap()
            .into_iter()
            .find(|b| b.committed_by.is_none() && b.lease_owner.as_deref().is_some_and(|o| o.starts_with(&mine)));
        if let Some(batch) = held {
            return batch;
        }
        signal(pid, "CONT");
        tokio::time::sleep(std::time::Duration::from_millis(15)).await;
    }
}

/// A cost table of the four steps at LQ, SQ and HQ, with the nozzle's SQ at `nozzle_sq` EUR.
pub fn table(nozzle_sq: f64) -> serde_json::Value {
    let levels = |c: [f64; 3]| serde_json::json!([{"level": "LQ", "cp": 0.8335, "cost": c[0]}, {"level": "SQ", "cp": 1.165, "cost": c[1]}, {"level": "HQ", "cp": 1.835, "cost": c[2]}]);
    serde_json::json!({"currency": "EUR", "steps": [
        {"step": "warhead", "levels": levels([12.0, 18.0, 30.0])},
        {"step": "warhead_chamber", "levels": levels([8.0, 14.0, 26.0])},
        {"step": "propellant", "levels": levels([20.0, 32.0, 55.0])},
        {"step": "nozzle", "levels": levels([40.0, nozzle_sq, 260.0])},
    ]})
}

/// GET `url`, its body as JSON.
pub async fn get_json(c: &reqwest::Client, url: &str) -> serde_json::Value {
    c.get(url).send().await.unwrap().json().await.unwrap()
}

/// Stores [`table`]`(95.0)` under `name`; its record.
pub async fn post_table(c: &reqwest::Client, base: &str, name: &str) -> serde_json::Value {
    let body = serde_json::json!({"name": name, "table": table(95.0)});
    c.post(format!("{base}/api/cost-tables")).json(&body).send().await.unwrap().json().await.unwrap()
}

/// A server started in this process and a client for it: the HTTP helpers the API tests share
/// (the polling of a goal, its history, a stored cost table), written once.
#[derive(Clone)]
pub struct TestApp {
    pub base: String,
    pub client: reqwest::Client,
}

impl TestApp {
    /// Starts a server on `config` ([`start`]).
    pub async fn start(config: ServeConfig) -> TestApp {
        TestApp { base: start(config).await, client: reqwest::Client::new() }
    }

    /// GET `path` (from `/api/…`), its body as JSON.
    pub async fn get(&self, path: &str) -> serde_json::Value {
        get_json(&self.client, &format!("{}{path}", self.base)).await
    }

    /// Stores [`table`]`(95.0)` as "plant"; its id.
    pub async fn create_table(&self) -> i64 {
        let t = post_table(&self.client, &self.base, "plant").await;
        t["id"].as_i64().unwrap_or_else(|| panic!("a stored cost table: {t}"))
    }

    /// Goal `id` once `done` holds of it, polled every 25 ms for at most 120 s.
    pub async fn goal_when(&self, id: i64, what: &str, done: impl Fn(&serde_json::Value) -> bool) -> serde_json::Value {
        for _ in 0..4800 {
            let g = self.get(&format!("/api/optimisations/{id}")).await;
            if done(&g) {
                return g;
            }
            tokio::time::sleep(std::time::Duration::from_millis(25)).await;
        }
        panic!("goal {id} was not {what} within 120 s");
    }

    /// Waits for job `id` to be done, polled every 25 ms for at most 120 s.
    pub async fn job_done(&self, id: i64) {
        for _ in 0..4800 {
            if self.get(&format!("/api/jobs/{id}")).await["state"] == "done" {
                return;
            }
            tokio::time::sleep(std::time::Duration::from_millis(25)).await;
        }
        panic!("job {id} did not finish within 120 s");
    }

    /// Goal `id` once it is solved.
    pub async fn solved(&self, id: i64) -> serde_json::Value {
        self.goal_when(id, "solved", |g| g["state"] == "solved").await
    }

    /// Goal `id`'s solution versions, oldest first.
    pub async fn history(&self, id: i64) -> Vec<serde_json::Value> {
        let h = self.get(&format!("/api/optimisations/{id}/history")).await;
        h["versions"].as_array().unwrap_or_else(|| panic!("a history: {h}")).clone()
    }
}
