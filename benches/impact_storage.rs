//! Bytes a stored impact takes, on SQLite and on PostgreSQL: the database before and after the
//! commits of 200 000 synthetic impacts in batches of 50 (the default), 500 and 5000, as a job's
//! batches commit them (a row of `impact_batches` per batch). Reported per impact for the
//! `impact_batches` table with its primary-key index (and its TOAST on PostgreSQL), and for the
//! whole database (with the `job_batches` rows, one per batch, and the rest); then the time a
//! transaction of the retention policy's deletion takes.
//!
//! `cargo bench --bench impact_storage` measures SQLite;
//! `TOLPLAN_BENCH_POSTGRES_URL=$(.ci/postgres) cargo bench --bench impact_storage` both.

use std::path::Path;

use tolplan::store::Store;
use tolplan::store::evaluations::{ImpactRow, NewEvaluation};

const IMPACTS: i64 = 200_000;

/// The batch sizes measured.
const BATCHES: [u64; 3] = [50, 500, 5000];

/// Commits `IMPACTS` impacts of one evaluation, batch by batch, as workers do.
async fn fill(store: &Store) {
    let new = NewEvaluation { key: "storage", request_json: "{}", samples: IMPACTS, batch_samples: None };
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
/// of [`tolplan::store::retention::PRUNE_IMPACTS_PER_TX`] took, which is how long it holds the
/// store's write lock.
async fn prune(store: &Store, backend: &str) {
    sqlx::query("UPDATE evaluations SET used_at = '2000-01-01T00:00:00.000Z'").execute(&store.pool).await.unwrap();
    let started = std::time::Instant::now();
    let report = store.prune_impacts(&tolplan::store::now_iso(), false).await.unwrap();
    assert_eq!(report.impacts, IMPACTS);
    let per_part = tolplan::store::retention::PRUNE_IMPACTS_PER_TX;
    let parts = (IMPACTS + per_part - 1) / per_part;
    println!(
        "{backend}: pruned {IMPACTS} impacts in {parts} transactions, {:.1} ms each",
        started.elapsed().as_secs_f64() * 1e3 / parts as f64
    );
}

fn per_impact(before: i64, after: i64) -> f64 {
    (after - before) as f64 / IMPACTS as f64
}

/// SQLite: pages in use (page_count − freelist_count) before and after, and the `impact_batches`
/// table and its index from the `dbstat` table of pages.
async fn sqlite(batch: u64) {
    let dir = std::env::temp_dir().join(format!("tolplan-bench-storage-{}-{batch}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let store = Store::open(&dir.join("t.db")).await.unwrap().with_batch_samples(batch);
    async fn used(store: &Store) -> i64 {
        let pages = scalar(store, "PRAGMA page_count").await.unwrap() - scalar(store, "PRAGMA freelist_count").await.unwrap();
        pages * scalar(store, "PRAGMA page_size").await.unwrap()
    }
    let table = "SELECT COALESCE(SUM(pgsize), 0) FROM dbstat WHERE name IN ('impact_batches', 'sqlite_autoindex_impact_batches_1')";
    let (before, table_before) = (used(&store).await, scalar(&store, table).await);
    fill(&store).await;
    sqlx::query("PRAGMA wal_checkpoint(TRUNCATE)").execute(&store.pool).await.unwrap();
    let (after, table_after) = (used(&store).await, scalar(&store, table).await);
    let rows = store.impact_rows(1).await.unwrap();
    match (table_before, table_after) {
        (Ok(b), Ok(a)) => {
            println!("sqlite, batches of {batch}: impact_batches table and index {:.1} bytes/impact, {rows} rows", per_impact(b, a))
        }
        _ => println!("sqlite: no dbstat table in this build; the whole database only"),
    }
    println!("sqlite, batches of {batch}: whole database {:.1} bytes/impact ({IMPACTS} impacts)", per_impact(before, after));
    prune(&store, &format!("sqlite, batches of {batch}")).await;
    std::fs::remove_dir_all(&dir).ok();
}

/// PostgreSQL: `pg_total_relation_size` of `impact_batches` (heap, index, TOAST) and
/// `pg_database_size`, before and after.
async fn postgres(base: &str, batch: u64) {
    let db = tolplan::store::fresh_database_url(base, &format!("bench_storage_{batch}"));
    let store = Store::open(Path::new(&db)).await.unwrap().with_batch_samples(batch);
    let table = "SELECT pg_total_relation_size('impact_batches')::BIGINT";
    let whole = "SELECT pg_database_size(current_database())::BIGINT";
    let (t0, d0) = (scalar(&store, table).await.unwrap(), scalar(&store, whole).await.unwrap());
    fill(&store).await;
    let (t1, d1) = (scalar(&store, table).await.unwrap(), scalar(&store, whole).await.unwrap());
    let rows = store.impact_rows(1).await.unwrap();
    println!("postgres, batches of {batch}: impact_batches table, index and TOAST {:.1} bytes/impact, {rows} rows", per_impact(t0, t1));
    println!("postgres, batches of {batch}: whole database {:.1} bytes/impact ({IMPACTS} impacts)", per_impact(d0, d1));
    prune(&store, &format!("postgres, batches of {batch}")).await;
}

fn main() {
    // `cargo bench` passes `--bench`; `cargo test --benches` would pass nothing: run only for the former.
    if !std::env::args().any(|a| a == "--bench") {
        return;
    }
    let runtime = tokio::runtime::Runtime::new().unwrap();
    for batch in BATCHES {
        runtime.block_on(sqlite(batch));
    }
    match std::env::var("TOLPLAN_BENCH_POSTGRES_URL") {
        Ok(base) => {
            for batch in BATCHES {
                runtime.block_on(postgres(&base, batch));
            }
        }
        Err(_) => eprintln!(
            "impact_storage: TOLPLAN_BENCH_POSTGRES_URL is not set (.ci/postgres starts a server and prints one); PostgreSQL not measured"
        ),
    }
}
