//! Reads are pure: a `GET` of every route writes nothing to the store, even where the work a read
//! used to do is waiting (issue 24). Before, a `GET` of a surface whose runs were all done fitted and
//! stored it, and a `GET` of a goal whose confirming run the full queue had refused submitted it.
//!
//! The store is filled by a server process, which is then killed. The reads go to the router over a
//! second store on the same database, with no workers and no duty pass, and every table gets
//! triggers (SQLite's or PostgreSQL's) that count each row inserted, updated or deleted: the counter of store writes,
//! whatever the path a write takes. The duty pass is then run by hand, and the same counter shows it
//! doing the work the reads left (so the counter can see writes).

use std::collections::BTreeSet;
use std::sync::Arc;
use std::time::Duration;

use serde_json::{Value, json};
use tolplan::planning::Planner;
use tolplan::service::{AppState, app};
use tolplan::store::{Backend, Store};

use crate::common;

/// Adds the write counter: a table of one row and, on every other table, triggers that add one for
/// each row inserted, updated or deleted (SQLite's or PostgreSQL's).
async fn count_writes(store: &Store) {
    let pool = &store.pool;
    sqlx::query("CREATE TABLE test_writes (n BIGINT NOT NULL)").execute(pool).await.unwrap();
    sqlx::query("INSERT INTO test_writes (n) VALUES (0)").execute(pool).await.unwrap();
    let postgres = matches!(store.backend, Backend::Postgres);
    let tables: Vec<String> = sqlx::query_scalar(if postgres {
        "SELECT tablename::text FROM pg_tables WHERE schemaname = current_schema() AND tablename NOT IN ('test_writes', '_sqlx_migrations')"
    } else {
        "SELECT name FROM sqlite_master WHERE type = 'table' AND name NOT LIKE 'sqlite_%' AND name NOT IN ('test_writes', '_sqlx_migrations')"
    })
    .fetch_all(pool)
    .await
    .unwrap();
    assert!(tables.len() >= 8, "the store's tables: {tables:?}");
    if postgres {
        let f = "CREATE FUNCTION test_count() RETURNS trigger AS $$ BEGIN UPDATE test_writes SET n = n + 1; RETURN NULL; END $$ LANGUAGE plpgsql";
        sqlx::query(f).execute(pool).await.unwrap();
    }
    for t in &tables {
        let sql = if postgres {
            format!("CREATE TRIGGER test_count AFTER INSERT OR UPDATE OR DELETE ON {t} FOR EACH ROW EXECUTE FUNCTION test_count()")
        } else {
            ["INSERT", "UPDATE", "DELETE"]
                .map(|op| format!("CREATE TRIGGER test_count_{t}_{op} AFTER {op} ON {t} BEGIN UPDATE test_writes SET n = n + 1; END;"))
                .join(" ")
        };
        sqlx::raw_sql(sqlx::AssertSqlSafe(sql)).execute(pool).await.unwrap();
    }
}

async fn writes(store: &Store) -> i64 {
    sqlx::query_scalar("SELECT n FROM test_writes").fetch_one(&store.pool).await.unwrap()
}

/// Every `GET` path of the served spec.
fn spec_get_paths() -> BTreeSet<String> {
    let text = std::fs::read_to_string(format!("{}/openapi.yaml", env!("CARGO_MANIFEST_DIR"))).unwrap();
    let spec: Value = yaml_serde::from_str(&text).unwrap();
    spec["paths"].as_object().unwrap().iter().filter(|(_, ops)| ops.get("get").is_some()).map(|(p, _)| p.clone()).collect()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_get_of_every_route_writes_nothing() {
    // Fill a store: a rocket, a cost table, an evaluation, a Monte Carlo surface and a goal, all done.
    let db = common::temp_db("pure-reads", "t");
    let (mut server, base) = common::spawn_server(&db, &[], &[]);
    let c = reqwest::Client::new();
    let post = |path: &str, body: Value| {
        let (c, url) = (c.clone(), format!("{base}{path}"));
        async move { c.post(url).json(&body).send().await.unwrap().json::<Value>().await.unwrap() }
    };
    let get = |path: String| {
        let (c, url) = (c.clone(), format!("{base}{path}"));
        async move { c.get(url).send().await.unwrap().json::<Value>().await.unwrap() }
    };
    let design = get("/api/rockets/reference".into()).await["design"].clone();
    let rocket = post("/api/rockets", json!({ "design": design })).await["id"].as_i64().unwrap();
    let table = post("/api/cost-tables", json!({"name": "plant", "table": common::table(95.0)})).await["id"].as_i64().unwrap();
    let set =
        post("/api/measurement-sets", json!({"name": "line", "rocket_id": rocket, "measurements": {"nozzle": [0.01, -0.02, 0.03, 0.0]}}))
            .await["id"]
            .as_i64()
            .unwrap();
    let evaluation = post(
        "/api/evaluations",
        json!({"mix": {"warhead": "SQ", "warhead_chamber": "SQ", "propellant": "SQ", "nozzle": "LQ"}, "samples": 20}),
    )
    .await["evaluation_id"]
        .as_i64()
        .unwrap();
    let surface = post("/api/surfaces", json!({"method": "monte_carlo", "samples": 8, "seed": 3})).await["id"].as_i64().unwrap();
    let goal =
        post("/api/optimisations", json!({"cost_table_id": table, "target_area_m2": 60000.0, "samples": 12})).await["id"].as_i64().unwrap();
    let done = |what: &'static str, path: String, ok: fn(&Value) -> bool| async move {
        for _ in 0..2400 {
            if ok(&get(path.clone()).await) {
                return;
            }
            tokio::time::sleep(Duration::from_millis(25)).await;
        }
        panic!("{what} did not finish");
    };
    done("the evaluation", format!("/api/evaluations/{evaluation}"), |v| v["state"] == "done").await;
    done("the surface", format!("/api/surfaces/{surface}"), |v| v["state"] == "done").await;
    done("the goal", format!("/api/optimisations/{goal}"), |v| v["solution"]["confirmation"]["state"] == "done").await;
    let job = get("/api/jobs".into()).await["jobs"][0]["id"].as_i64().unwrap();
    server.kill().unwrap();
    server.wait().unwrap();

    // The work a read used to do, left waiting: the surface's runs are done but its fit is not
    // stored, and the goal's latest version has no confirming run (as when the queue was full).
    let store = Store::open(&db).await.unwrap();
    sqlx::query("UPDATE surfaces SET result_json = NULL WHERE id = $1").bind(surface).execute(&store.pool).await.unwrap();
    sqlx::query("UPDATE solutions SET confirm_evaluation_id = NULL WHERE goal_id = $1").bind(goal).execute(&store.pool).await.unwrap();
    count_writes(&store).await;

    // The router alone on that store: no workers, no duty pass.
    let planner = Planner::new(store.clone(), 100);
    let router = app(AppState { planner: planner.clone(), answers: Arc::default(), token: None }, None, &[]);
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
    let local = format!("http://{}", listener.local_addr().unwrap());
    tokio::spawn(async move { axum::serve(listener, router).await.unwrap() });

    let paths = [
        "/api/health".to_string(),
        "/api/openapi.yaml".into(),
        "/api/docs".into(),
        "/api/schemas/design.json".into(),
        "/api/rockets".into(),
        "/api/rockets/reference".into(),
        format!("/api/rockets/{rocket}"),
        "/api/cost-tables".into(),
        format!("/api/cost-tables/{table}"),
        format!("/api/cost-tables/{table}/versions"),
        format!("/api/cost-tables/{table}/tradeoff?surface_id={surface}"),
        "/api/measurement-sets".into(),
        format!("/api/measurement-sets/{set}"),
        format!("/api/measurement-sets/{set}/versions"),
        "/api/evaluations".into(),
        format!("/api/evaluations/{evaluation}"),
        "/api/surfaces".into(),
        format!("/api/surfaces/{surface}"),
        "/api/optimisations".into(),
        format!("/api/optimisations/{goal}"),
        format!("/api/optimisations/{goal}/history"),
        "/api/jobs".into(),
        format!("/api/jobs/{job}"),
        format!("/api/jobs/{job}/events"),
        "/".into(),
    ];
    // Every GET of the spec is among them (a new route must join this test).
    let templates: BTreeSet<String> = paths
        .iter()
        .filter(|p| p.starts_with("/api"))
        .map(|p| {
            let p = p.split('?').next().unwrap();
            p.split('/').map(|seg| if seg.parse::<i64>().is_ok() { "{id}" } else { seg }).collect::<Vec<_>>().join("/")
        })
        .collect();
    assert_eq!(templates, spec_get_paths(), "the GET routes read here against the spec's");
    for path in &paths {
        for accept in ["application/json", "text/csv"] {
            let res = c.get(format!("{local}{path}")).header("accept", accept).send().await.unwrap();
            assert!(res.status().is_success() || res.status().as_u16() == 409, "{path} ({accept}): {}", res.status());
            let _ = res.bytes().await.unwrap();
        }
    }
    assert_eq!(writes(&store).await, 0, "GETs of every route wrote to the store");
    // And what they read is the stored state, not the work done on the way.
    let s: Value = c.get(format!("{local}/api/surfaces/{surface}")).send().await.unwrap().json().await.unwrap();
    assert_eq!((s["state"].as_str(), s["runs_done"] == s["runs_total"]), (Some("computing"), true), "{s}");
    let g: Value = c.get(format!("{local}/api/optimisations/{goal}")).send().await.unwrap().json().await.unwrap();
    assert_eq!(g["solution"]["confirmation"]["state"], "not_submitted", "{g}");

    // The duty pass does that work, and the counter sees it.
    planner.discharge_duties().await.unwrap();
    assert!(writes(&store).await > 0, "the duty pass fitted the surface and submitted the confirming run");
    let s: Value = c.get(format!("{local}/api/surfaces/{surface}")).send().await.unwrap().json().await.unwrap();
    assert_eq!(s["state"], "done");
    let g: Value = c.get(format!("{local}/api/optimisations/{goal}")).send().await.unwrap().json().await.unwrap();
    assert_ne!(g["solution"]["confirmation"]["state"], "not_submitted", "{g}");
}
