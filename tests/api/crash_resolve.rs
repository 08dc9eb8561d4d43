//! Durability of the duty to re-solve: a server killed with SIGKILL after a new cost-table version
//! has committed, but before its goals were solved again, solves them on restart.
//!
//! Measured before: a kill -9 in that gap left the goal on the old version in 12 of 12 trials, and
//! nothing repaired it but another PUT or the nightly run. The gap is held open here by a fail point
//! (`FAILPOINTS=before-duty=sleep(..)`, in the duty pass that re-solves after the `PUT` has answered)
//! so that the kill lands in it every time.

use std::time::{Duration, Instant};

use serde_json::{Value, json};

use crate::common;

fn runtime() -> tokio::runtime::Runtime {
    tokio::runtime::Builder::new_current_thread().enable_all().build().unwrap()
}

fn get(base: &str, path: &str) -> Value {
    runtime().block_on(async { reqwest::get(format!("{base}{path}")).await.unwrap().json().await.unwrap() })
}

fn send(method: reqwest::Method, base: &str, path: &str, body: &Value) -> Value {
    runtime().block_on(async {
        reqwest::Client::new().request(method, format!("{base}{path}")).json(body).send().await.unwrap().json().await.unwrap()
    })
}

fn wait(what: &str, timeout: Duration, mut done: impl FnMut() -> bool) {
    let start = Instant::now();
    while !done() {
        assert!(start.elapsed() < timeout, "timed out waiting until {what}");
        std::thread::sleep(Duration::from_millis(25));
    }
}

fn history(base: &str, goal: i64) -> Vec<Value> {
    get(base, &format!("/api/optimisations/{goal}/history"))["versions"].as_array().unwrap().clone()
}

#[test]
fn a_kill_between_a_table_version_and_its_re_solve_is_repaired_on_restart() {
    let db = common::temp_db("crash-resolve", "t");
    let (mut server, base) = common::spawn_server(&db, &[], &[]);
    let t = send(reqwest::Method::POST, &base, "/api/cost-tables", &json!({"name": "plant", "table": common::table(95.0)}));
    let tid = t["id"].as_i64().unwrap();
    let g =
        send(reqwest::Method::POST, &base, "/api/optimisations", &json!({"cost_table_id": tid, "target_area_m2": 60000.0, "samples": 12}));
    let goal = g["id"].as_i64().unwrap();
    wait("the goal is solved", Duration::from_secs(120), || get(&base, &format!("/api/optimisations/{goal}"))["state"] == "solved");
    server.kill().unwrap();
    server.wait().unwrap();

    for trial in 1..=3 {
        let version = trial + 1;
        // The PUT commits its version and its goal's duty; the duty pass sleeps at the fail point
        // before the re-solve, and is killed there.
        let (mut server, base) = common::spawn_server(&db, &[], &[("FAILPOINTS", "before-duty=sleep(20000)")]);
        let put = {
            let (base, body) = (base.clone(), json!({"table": common::table(95.0 - 10.0 * trial as f64)}));
            std::thread::spawn(move || {
                runtime().block_on(async {
                    let _ = reqwest::Client::new().put(format!("{base}/api/cost-tables/{tid}")).json(&body).send().await;
                })
            })
        };
        // (Up to 60 s: the fail point's sleep blocks one of the server's runtime threads, and on
        // PostgreSQL a read may wait on that thread until the sleep ends, 20 s.)
        wait("the new version is committed", Duration::from_secs(60), || {
            get(&base, &format!("/api/cost-tables/{tid}"))["version"] == version
        });
        assert_eq!(history(&base, goal).len() as i64, version - 1, "trial {trial}: not solved again before the kill");
        server.kill().unwrap(); // SIGKILL
        server.wait().unwrap();
        let _ = put.join();

        // Restarted without the fail point: the duty that committed with the version is carried out.
        let (mut server, base) = common::spawn_server(&db, &[], &[]);
        let mut h = Vec::new();
        wait("the goal is solved on the new version", Duration::from_secs(30), || {
            h = history(&base, goal);
            h.last().is_some_and(|v| v["cost_table_version"] == version)
        });
        assert_eq!(h.len() as i64, version, "trial {trial}: exactly one new solution version: {h:?}");
        assert_eq!(h.last().unwrap()["reason"], "cost_table_changed");
        // And it stays one: later passes find nothing to do.
        std::thread::sleep(Duration::from_millis(300));
        assert_eq!(history(&base, goal).len() as i64, version);
        server.kill().unwrap();
        server.wait().unwrap();
    }
}
