//! Bytes a stored impact takes, on SQLite and on PostgreSQL: the database before and after the
//! commits of 200 000 synthetic impacts in batches of 50 (the default), as a job's batches commit
//! them. Reported per impact for the `impacts` table with its primary-key index, and for the whole
//! database (with the batch rows, one per 50 impacts, and the rest); then the time a transaction of
//! the retention policy's deletion takes.
//!
//! `cargo bench --bench impact_storage` measures SQLite;
//! `TOLPLAN_BENCH_POSTGRES_URL=$(.ci/postgres) cargo bench --bench impact_storage` both.

use std::path::Path;

use tolplan::store::Store;
use tolplan::store::evaluations::{ImpactRow, NewEvaluation};

const IMPACTS: i64 = 200_000;

/// Commits `IMPACTS` impacts of one evaluation, batch by batch, as workers do.
async fn fill(store: &Store) {
    let new = NewEvaluation { key: "storage", request_json: "{}", samples: IMPACTS };
    store.submit_evaluation(new, 10).await.unwrap().unwrap();
    while let Some(b) = store.claim_batch("bench", 0.0, f64::MAX).await.unwrap() {
        // Numbers like a real run's: ranges near 13.7 km, drifts of tens of metres, times near 48 s.
        let rows: Vec<ImpactRow> = (b.first_sample..b.end_sample)
            .map(|i| {
                let u = (i as f64 * 0.618_033_988_749).fract();
                ImpactRow { sample: i, range_m: 13_700.0 + 250.0 * (u - 0.5), drift_m: 15.0 + 80.0 * (0.5 - u), time_s: 47.9 + u }
            })
            .collect();
        store.commit_batch(&b, "bench", &rows, |_| Ok("{}".into())).await.unwrap();
    }
}

/// One integer the database answers `sql` with.
async fn scalar(store: &Store, sql: &'static str) -> Result<i64, sqlx::Error> {
    sqlx::query_scalar::<_, i64>(sql).fetch_one(&store.pool).await
}

/// Drops the impacts again (as `tolplan prune --keep-days 0` would) and prints the time each part
/// of [`tolplan::store::retention::PRUNE_ROWS_PER_TX`] took, which is how long it holds the store's
/// write lock.
async fn prune(store: &Store, backend: &str) {
    sqlx::query("UPDATE evaluations SET used_at = '2000-01-01T00:00:00.000Z'").execute(&store.pool).await.unwrap();
    let started = std::time::Instant::now();
    let report = store.prune_impacts(&tolplan::store::now_iso(), false).await.unwrap();
    assert_eq!(report.impacts, IMPACTS);
    let per_part = tolplan::store::retention::PRUNE_ROWS_PER_TX;
    let parts = (IMPACTS + per_part - 1) / per_part;
    println!(
        "{backend}: pruned {IMPACTS} impacts in {parts} transactions, {:.1} ms each",
        started.elapsed().as_secs_f64() * 1e3 / parts as f64
    );
}

fn per_impact(before: i64, after: i64) -> f64 {
    (after - before) as f64 / IMPACTS as f64
}

/// SQLite: pages in use (page_count − freelist_count) before and after, and the `impacts` table and
/// its index from the `dbstat` table of pages.
async fn sqlite() {
    let dir = std::env::temp_dir().join(format!("tolplan-bench-storage-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let store = Store::open(&dir.join("t.db")).await.unwrap().with_batch_samples(50);
    async fn used(store: &Store) -> i64 {
        let pages = scalar(store, "PRAGMA page_count").await.unwrap() - scalar(store, "PRAGMA freelist_count").await.unwrap();
        pages * scalar(store, "PRAGMA page_size").await.unwrap()
    }
    let table = "SELECT COALESCE(SUM(pgsize), 0) FROM dbstat WHERE name IN ('impacts', 'sqlite_autoindex_impacts_1')";
    let (before, table_before) = (used(&store).await, scalar(&store, table).await);
    fill(&store).await;
    sqlx::query("PRAGMA wal_checkpoint(TRUNCATE)").execute(&store.pool).await.unwrap();
    let (after, table_after) = (used(&store).await, scalar(&store, table).await);
    match (table_before, table_after) {
        (Ok(b), Ok(a)) => println!("sqlite: impacts table and index {:.1} bytes/impact", per_impact(b, a)),
        _ => println!("sqlite: no dbstat table in this build; the whole database only"),
    }
    println!("sqlite: whole database {:.1} bytes/impact ({IMPACTS} impacts in batches of 50)", per_impact(before, after));
    prune(&store, "sqlite").await;
    std::fs::remove_dir_all(&dir).ok();
}

/// PostgreSQL: `pg_total_relation_size` of `impacts` (heap, index, TOAST) and `pg_database_size`,
/// before and after.
async fn postgres(base: &str) {
    let db = tolplan::store::fresh_database_url(base, "bench_storage");
    let store = Store::open(Path::new(&db)).await.unwrap().with_batch_samples(50);
    let table = "SELECT pg_total_relation_size('impacts')::BIGINT";
    let whole = "SELECT pg_database_size(current_database())::BIGINT";
    let (t0, d0) = (scalar(&store, table).await.unwrap(), scalar(&store, whole).await.unwrap());
    fill(&store).await;
    let (t1, d1) = (scalar(&store, table).await.unwrap(), scalar(&store, whole).await.unwrap());
    println!("postgres: impacts table and index {:.1} bytes/impact", per_impact(t0, t1));
    println!("postgres: whole database {:.1} bytes/impact ({IMPACTS} impacts in batches of 50)", per_impact(d0, d1));
    prune(&store, "postgres").await;
}

fn main() {
    // `cargo bench` passes `--bench`; `cargo test --benches` would pass nothing: run only for the former.
    if !std::env::args().any(|a| a == "--bench") {
        return;
    }
    let runtime = tokio::runtime::Runtime::new().unwrap();
    runtime.block_on(sqlite());
    match std::env::var("TOLPLAN_BENCH_POSTGRES_URL") {
        Ok(base) => runtime.block_on(postgres(&base)),
        Err(_) => eprintln!(
            "impact_storage: TOLPLAN_BENCH_POSTGRES_URL is not set (.ci/postgres starts a server and prints one); PostgreSQL not measured"
        ),
    }
}
