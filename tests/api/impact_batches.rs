//! A batch's impacts as one row (issue 29, item 5), through the API: an evaluation's JSON and CSV
//! are the same bytes, with the same tags, whether its impacts were stored a row per rocket (as
//! before migration 14, then moved by the server's start) or a row per batch, and the rows are one
//! per batch. On SQLite here, and on PostgreSQL in `.ci/run`'s second pass.

use std::path::Path;

use reqwest::StatusCode;
use serde_json::{Value, json};
use sqlx::Row;
use tolplan::store::Store;

use crate::common::{self, TestApp};

/// The bytes and the tag of evaluation `id`'s answer as `accept` asks, plain and gzipped.
async fn answer(app: &TestApp, id: i64, accept: &str, gzip: bool) -> (Vec<u8>, String) {
    let mut r = app.client.get(format!("{}/api/evaluations/{id}", app.base)).header("accept", accept);
    if gzip {
        r = r.header("accept-encoding", "gzip");
    }
    let r = r.send().await.unwrap();
    assert_eq!(r.status(), StatusCode::OK);
    let tag = r.headers().get("etag").and_then(|v| v.to_str().ok()).unwrap_or_default().to_string();
    (r.bytes().await.unwrap().to_vec(), tag)
}

/// Every answer of evaluation `id`: JSON and CSV, each plain and gzipped (the bytes of the gzip
/// are the service's own, made once, so they too must not change).
async fn answers(app: &TestApp, id: i64) -> Vec<(Vec<u8>, String)> {
    let mut all = Vec::new();
    for accept in ["application/json", "text/csv"] {
        for gzip in [false, true] {
            all.push(answer(app, id, accept, gzip).await);
        }
    }
    all
}

/// A pool on a fresh database `db` (as `--db` takes it) with the migrations up to 13 applied: a
/// database of the version before impacts were stored a batch per row.
async fn database_of_before(db: &Path) -> sqlx::AnyPool {
    use sqlx::migrate::MigrateDatabase;
    sqlx::any::install_default_drivers();
    let text = db.to_str().unwrap();
    let (url, dir) = if tolplan::store::is_postgres_url(text) {
        (text.to_string(), "postgres")
    } else {
        std::fs::create_dir_all(db.parent().unwrap()).unwrap();
        (format!("sqlite://{text}?mode=rwc"), "sqlite")
    };
    if !sqlx::Any::database_exists(&url).await.unwrap() {
        sqlx::Any::create_database(&url).await.unwrap();
    }
    let pool = sqlx::any::AnyPoolOptions::new().max_connections(1).connect(&url).await.unwrap();
    let mut before = sqlx::migrate::Migrator::new(Path::new(env!("CARGO_MANIFEST_DIR")).join("migrations").join(dir)).await.unwrap();
    before.migrations = std::borrow::Cow::Owned(before.migrations.iter().filter(|m| m.version <= 13).cloned().collect());
    assert_eq!(before.migrations.last().map(|m| m.version), Some(13));
    before.run(&pool).await.unwrap();
    pool
}

/// A column copied from one database to the other, by its kind.
enum Kind {
    Int,
    Real,
    Text,
}

/// Copies the rows of `table` that `filter` (with `$1` = `id`) selects from `from` to `to`, column
/// by column, as they are.
async fn copy_rows(from: &sqlx::AnyPool, to: &sqlx::AnyPool, table: &str, filter: &str, id: i64, columns: &[(&str, Kind)]) {
    let names: Vec<&str> = columns.iter().map(|(n, _)| *n).collect();
    let select = format!("SELECT {} FROM {table} WHERE {filter}", names.join(", "));
    let rows = sqlx::query(sqlx::AssertSqlSafe(select)).bind(id).fetch_all(from).await.unwrap();
    assert!(!rows.is_empty(), "{table} has rows to copy");
    let places: Vec<String> = (1..=columns.len()).map(|k| format!("${k}")).collect();
    let insert = format!("INSERT INTO {table} ({}) VALUES ({})", names.join(", "), places.join(", "));
    for r in rows {
        let mut q = sqlx::query(sqlx::AssertSqlSafe(insert.clone()));
        for (k, (_, kind)) in columns.iter().enumerate() {
            q = match kind {
                Kind::Int => q.bind(r.try_get::<Option<i64>, _>(k).unwrap()),
                Kind::Real => q.bind(r.try_get::<Option<f64>, _>(k).unwrap()),
                Kind::Text => q.bind(r.try_get::<Option<String>, _>(k).unwrap()),
            };
        }
        q.execute(to).await.unwrap();
    }
}

/// One evaluation of 2300 rockets flown by the service in batches of 70 (33 batches, the last of
/// 60; its impacts are read in two pages of 2000 and 300), stored as this version stores it: 33
/// impact rows. The same evaluation (its row, its job's and each impact's value) written into a
/// database of migration 13, a row per rocket as that version wrote it (2300 rows), and served
/// by this version, which moves them at its start: its JSON and CSV, plain and gzipped, are
/// byte-identical to the first's, with the same tags, and its impacts take 3 rows (1000, 1000
/// and 300), none left in the old table.
#[tokio::test]
async fn the_answers_are_the_same_bytes_from_rows_per_rocket_or_per_batch() {
    let mut config = common::config("impact_batches", "per_batch", None);
    config.batch_samples = 70;
    let db = config.db.clone();
    let app = TestApp::start(config).await;
    let body = json!({"mix": {"warhead": "LQ", "warhead_chamber": "LQ", "propellant": "HQ", "nozzle": "LQ"}, "samples": 2300, "seed": 7});
    let r = app.client.post(format!("{}/api/evaluations", app.base)).json(&body).send().await.unwrap();
    assert_eq!(r.status(), StatusCode::ACCEPTED);
    let v: Value = r.json().await.unwrap();
    let (id, job) = (v["evaluation_id"].as_i64().unwrap(), v["job"]["id"].as_i64().unwrap());
    app.job_done(job).await;
    let per_batch = answers(&app, id).await;
    let csv = String::from_utf8(per_batch[2].0.clone()).unwrap();
    assert_eq!(csv.lines().count(), 2301, "a head and 2300 impacts");
    let store = Store::open(&db).await.unwrap();
    assert_eq!(store.impact_rows(id).await.unwrap(), 33, "a row per batch");
    let impacts = store.impacts(id).await.unwrap();
    assert_eq!(impacts.len(), 2300);

    // The same evaluation in a database of before, a row per rocket.
    let old_db = common::temp_db("impact_batches", "per_rocket");
    let old = database_of_before(&old_db).await;
    use Kind::{Int, Real, Text};
    let evaluation_columns = [
        ("id", Int),
        ("request_key", Text),
        ("request_json", Text),
        ("samples", Int),
        ("result_json", Text),
        ("created_at", Text),
        ("impacts_pruned_at", Text),
        ("used_at", Text),
    ];
    copy_rows(&store.pool, &old, "evaluations", "id = $1", id, &evaluation_columns).await;
    let job_columns = [
        ("id", Int),
        ("evaluation_id", Int),
        ("state", Text),
        ("samples_total", Int),
        ("samples_done", Int),
        ("attempts", Int),
        ("error", Text),
        ("created_at", Text),
        ("started_at", Text),
        ("started_at_s", Real),
        ("finished_at", Text),
        ("last_claim_s", Real),
    ];
    copy_rows(&store.pool, &old, "jobs", "evaluation_id = $1", id, &job_columns).await;
    for chunk in impacts.chunks(500) {
        let places: Vec<String> =
            (0..chunk.len()).map(|k| format!("(${}, ${}, ${}, ${}, ${})", 5 * k + 1, 5 * k + 2, 5 * k + 3, 5 * k + 4, 5 * k + 5)).collect();
        let sql = format!("INSERT INTO impacts (evaluation_id, sample, range_m, drift_m, time_s) VALUES {}", places.join(", "));
        let mut q = sqlx::query(sqlx::AssertSqlSafe(sql));
        for i in chunk {
            q = q.bind(id).bind(i.sample).bind(i.range_m).bind(i.drift_m).bind(i.time_s);
        }
        q.execute(&old).await.unwrap();
    }
    let count = |pool: sqlx::AnyPool, sql: &'static str| async move { sqlx::query_scalar::<_, i64>(sql).fetch_one(&pool).await.unwrap() };
    assert_eq!(count(old.clone(), "SELECT COUNT(*) FROM impacts").await, 2300, "a row per rocket");
    old.close().await;

    let mut config = common::config("impact_batches", "moved", None);
    config.db = old_db.clone();
    let moved_app = TestApp::start(config).await;
    let moved = answers(&moved_app, id).await;
    for (k, what) in ["JSON", "JSON gzipped", "CSV", "CSV gzipped"].iter().enumerate() {
        assert_eq!(moved[k].1, per_batch[k].1, "the {what}'s tag");
        assert!(moved[k].0 == per_batch[k].0, "the {what}'s bytes ({} and {})", moved[k].0.len(), per_batch[k].0.len());
    }
    let moved_store = Store::open(&old_db).await.unwrap();
    assert_eq!(moved_store.impact_rows(id).await.unwrap(), 3, "moved into rows of at most 1000");
    assert_eq!(count(moved_store.pool.clone(), "SELECT COUNT(*) FROM impacts").await, 0, "none left a row per rocket");
}
