//! The SQLite store (sqlx): the pool, the migrations, and one module of queries per table.
//!
//! SQLite in WAL mode with foreign keys on; the file is created when missing. SQL is parameterised
//! everywhere and kept portable ($1 placeholders, no SQLite-only types) so that the same queries can
//! move to PostgreSQL.

pub mod cost_tables;
pub mod evaluations;
pub mod goals;
pub mod jobs;
pub mod listing;
pub mod rockets;
pub mod surfaces;

use std::path::Path;
use std::str::FromStr;
use std::time::Duration;

use sqlx::sqlite::{SqliteConnectOptions, SqliteJournalMode, SqlitePool, SqlitePoolOptions, SqliteSynchronous};
use sqlx::{Sqlite, Transaction};

/// The database.
#[derive(Debug, Clone)]
pub struct Store {
    pub pool: SqlitePool,
}

impl Store {
    /// Opens (creating if needed) the database file at `path` and applies the migrations.
    pub async fn open(path: &Path) -> Result<Self, sqlx::Error> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(sqlx::Error::Io)?;
        }
        let options = SqliteConnectOptions::from_str("sqlite://")?
            .filename(path)
            .create_if_missing(true)
            .journal_mode(SqliteJournalMode::Wal)
            .synchronous(SqliteSynchronous::Normal)
            .foreign_keys(true)
            .busy_timeout(Duration::from_secs(5));
        let pool = SqlitePoolOptions::new().max_connections(8).connect_with(options).await?;
        sqlx::migrate!("./migrations").run(&pool).await?;
        Ok(Self { pool })
    }

    /// Begins a write transaction with `BEGIN IMMEDIATE`, which takes the write lock at once and
    /// waits for it up to the busy timeout. A plain (deferred) `BEGIN` that reads first and writes
    /// later cannot wait when another connection writes in between: SQLite fails it at once with
    /// SQLITE_BUSY ("database is locked") to avoid a deadlock, which the service would answer with a
    /// 500. Seen in `tests/openapi.rs` (5 runs in 40); the service test
    /// `concurrent_writes_wait_for_each_other_instead_of_failing` failed 10 runs in 10 without this.
    pub(crate) async fn begin_write(&self) -> Result<Transaction<'static, Sqlite>, sqlx::Error> {
        self.pool.begin_with("BEGIN IMMEDIATE").await
    }

    /// Whether the database answers.
    pub async fn ping(&self) -> bool {
        sqlx::query("SELECT 1").execute(&self.pool).await.is_ok()
    }
}

/// Seconds since the Unix epoch, for leases.
pub fn now_s() -> f64 {
    std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0.0, |d| d.as_secs_f64())
}
