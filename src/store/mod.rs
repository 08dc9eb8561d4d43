//! The store (sqlx): the pool, the migrations, and one module of queries per table, on SQLite (the
//! embedded default: one file, nothing to start) or PostgreSQL (past one machine).
//!
//! One set of queries serves both, through `sqlx::Any`: the SQL is parameterised everywhere and kept
//! portable (`$1` placeholders, which SQLite accepts too; integers, reals and text only; times
//! bound from Rust rather than taken from a dialect's clock function), and the schema is the same on
//! both (`migrations/sqlite`, `migrations/postgres`). Any over a trait with two implementations:
//! the queries are the bulk of the store and would be written twice, while the differences between
//! the two backends are a handful of statements — how a write transaction begins (below), a
//! claim's row lock (`batches::Store::claim_batch`) and the notification that wakes idle workers
//! (`notify`, PostgreSQL only) — each behind a `Backend` match with its reason beside it.
//! What Any gives up is compile-time-checked queries, which this store never used.
//!
//! SQLite in WAL mode with foreign keys on (set on each connection: see `open_sqlite`); the file is
//! created when missing.

pub mod batches;
pub mod connect;
pub mod cost_tables;
pub mod evaluations;
pub mod goals;
pub mod impacts;
pub mod jobs;
pub mod listing;
pub mod measurements;
pub mod notify;
pub mod retention;
pub mod rockets;
pub mod surfaces;

use std::path::Path;
use std::str::FromStr;
use std::time::Duration;

use sqlx::any::{AnyConnectOptions, AnyPoolOptions};
use sqlx::sqlite::SqliteConnectOptions;
use sqlx::{Any, AnyPool, ConnectOptions, Transaction};

pub use connect::{DbOptions, Password};

/// Which database a store is on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Backend {
    Sqlite,
    Postgres,
}

/// Whether `e` says the database is out of reach for now rather than that the statement is wrong:
/// the connection broke or could not be had (I/O, TLS, the pool's acquire timeout, PostgreSQL's
/// connection-exception class 08, an administrator's or a crash's shutdown 57P01–57P03, too many
/// connections 53300), or a transaction lost a race it may retry (serialization failure 40001,
/// deadlock 40P01; SQLite's busy and locked, 5 and 6, past the busy timeout). The same statement may
/// succeed later; any other error will not.
pub fn is_unavailable(e: &sqlx::Error) -> bool {
    match e {
        sqlx::Error::Io(_) | sqlx::Error::Tls(_) | sqlx::Error::PoolTimedOut | sqlx::Error::PoolClosed | sqlx::Error::WorkerCrashed => true,
        sqlx::Error::Protocol(_) | sqlx::Error::BeginFailed => true,
        sqlx::Error::Database(d) => d
            .code()
            .is_some_and(|c| c.starts_with("08") || ["57P01", "57P02", "57P03", "53300", "40001", "40P01", "5", "6"].contains(&c.as_ref())),
        _ => false,
    }
}

/// Whether `db` (the `--db` argument) names a PostgreSQL database (`postgres://` or
/// `postgresql://`) rather than a SQLite file.
pub fn is_postgres_url(db: &str) -> bool {
    db.starts_with("postgres://") || db.starts_with("postgresql://")
}

/// The migrations of a backend (applied by [`Store::open`], checked by [`Store::open_existing`]).
fn migrator(backend: Backend) -> sqlx::migrate::Migrator {
    match backend {
        Backend::Sqlite => sqlx::migrate!("./migrations/sqlite"),
        Backend::Postgres => sqlx::migrate!("./migrations/postgres"),
    }
}

/// The migrations the database on `pool` has applied, with their checksums; none for a database
/// no `serve` migrated, which has no table of migrations.
async fn applied_migrations(pool: &AnyPool) -> Result<Vec<(i64, Vec<u8>)>, sqlx::Error> {
    match sqlx::query_as("SELECT version, checksum FROM _sqlx_migrations WHERE success").fetch_all(pool).await {
        Ok(v) => Ok(v),
        // PostgreSQL's undefined_table; SQLite says it in words.
        Err(sqlx::Error::Database(d)) if d.code().as_deref() == Some("42P01") || d.message().contains("no such table") => Ok(Vec::new()),
        Err(e) => Err(e),
    }
}

/// The first of `migrator`'s migrations the database on `pool` has not applied (its version and
/// description); all of them for a database no `serve` migrated.
async fn missing_migration(pool: &AnyPool, migrator: &sqlx::migrate::Migrator) -> Result<Option<(i64, String)>, sqlx::Error> {
    let applied = applied_migrations(pool).await?;
    Ok(migrator.iter().find(|m| !applied.iter().any(|(v, _)| *v == m.version)).map(|m| (m.version, m.description.to_string())))
}

/// Runs sqlx's migrator on the database only when it lacks one of `migrator`'s migrations or holds
/// one with another checksum (which the migrator then refuses): the migrator takes a session-level
/// advisory lock on PostgreSQL (`pg_advisory_lock`), which every start of every `serve` would
/// otherwise take and wait for, and which a transaction-pooling proxy cannot keep (the unlock may
/// reach another server session).
async fn migrate(pool: &AnyPool, migrator: &sqlx::migrate::Migrator) -> Result<(), sqlx::Error> {
    let applied = applied_migrations(pool).await?;
    let current = migrator.iter().all(|m| applied.iter().any(|(v, sum)| *v == m.version && sum.as_slice() == &*m.checksum));
    if !current {
        migrator.run(pool).await?;
    }
    Ok(())
}

/// The longest wait for a database connection by default: past it, a request that needs the
/// database answers 503 and a worker backs off (`--db-timeout-s`). Before, 10 s (PostgreSQL) and
/// 30 s (SQLite, sqlx's default), which a client saw as a hang and then a 500.
pub const DEFAULT_DB_TIMEOUT: Duration = Duration::from_secs(2);

/// Why [`Store::open_existing`] refused a database.
#[derive(Debug, thiserror::Error)]
pub enum OpenError {
    #[error("no database at {0}: start `tolplan serve` on it, or run `tolplan migrate --db` on it, first")]
    Missing(String),
    #[error(
        "the database at {db} lacks migration {version} ({description}): start this version's `tolplan serve` on it, or run `tolplan migrate --db` on it, first"
    )]
    NotMigrated { db: String, version: i64, description: String },
    /// `db` as [`describe`] shows it.
    #[error("cannot open the database {db}: {source}")]
    Database { db: String, source: sqlx::Error },
}

/// The database.
#[derive(Debug, Clone)]
pub struct Store {
    pub pool: AnyPool,
    pub backend: Backend,
    /// Samples per batch of the jobs this store writes (`batches::DEFAULT_BATCH_SAMPLES` unless
    /// set with [`Store::with_batch_samples`]).
    batch_samples: i64,
    /// Where a listener for claimable batches connects (PostgreSQL; see [`notify`]).
    listen_url: Option<notify::ListenUrl>,
}

/// A key for PostgreSQL's transaction-scoped advisory lock that serialises the store's writes
/// ("tolp" in ASCII).
const WRITE_LOCK_KEY: i64 = 0x746f_6c70;

/// The longest a health check waits for the database.
const PING_TIMEOUT: Duration = Duration::from_secs(1);

impl Store {
    /// Opens the database `db` names and applies its backend's migrations: a `postgres://` URL, or
    /// else a SQLite file (created, with its directory, when missing). For `serve` and
    /// `tolplan migrate`, which own the schema.
    pub async fn open(db: &Path) -> Result<Self, sqlx::Error> {
        Self::open_with(db, &DbOptions::default()).await
    }

    /// As [`Store::open`], connecting as `options` says: a database that is out of reach is an
    /// error ([`is_unavailable`]) after its timeout, not a hang.
    pub async fn open_with(db: &Path, options: &DbOptions) -> Result<Self, sqlx::Error> {
        sqlx::any::install_default_drivers();
        let store = match db.to_str().filter(|s| is_postgres_url(s)) {
            Some(url) => Self::open_postgres(&connect::connect_url(url, options)?, true, options).await?,
            None => Self::open_sqlite(db, true, options).await?,
        };
        migrate(&store.pool, &migrator(store.backend)).await?;
        let moved = impacts::move_legacy_impacts(&store).await?;
        if moved > 0 {
            tracing::info!(impacts = moved, "moved the impacts of before migration 14 into batch rows");
        }
        Ok(store)
    }

    /// Opens a database that `serve` or `tolplan migrate` made, creating and migrating nothing
    /// (a worker's, so that a mistyped `--db` is an error, not a new empty database): refused when
    /// it is missing or lacks one of this version's migrations.
    pub async fn open_existing(db: &Path, options: &DbOptions) -> Result<Self, OpenError> {
        sqlx::any::install_default_drivers();
        let shown = describe(db);
        let not_migrated = |(version, description)| OpenError::NotMigrated { db: shown.clone(), version, description };
        let failed = |source| OpenError::Database { db: shown.clone(), source };
        match db.to_str().filter(|s| is_postgres_url(s)) {
            Some(url) => {
                use sqlx::migrate::MigrateDatabase;
                let url = connect::connect_url(url, options).map_err(failed)?;
                if !Any::database_exists(&url).await.map_err(failed)? {
                    return Err(OpenError::Missing(shown.clone()));
                }
                let store = Self::open_postgres(&url, false, options).await.map_err(failed)?;
                match missing_migration(&store.pool, &migrator(Backend::Postgres)).await.map_err(failed)? {
                    Some(m) => Err(not_migrated(m)),
                    None => store.refuse_legacy_impacts().await.map_err(failed)?.map_or(Ok(store), |m| Err(not_migrated(m))),
                }
            }
            None if !db.is_file() => Err(OpenError::Missing(shown.clone())),
            None => {
                // Checked read-only first: opening it as the store does sets WAL, which writes.
                let options_ro = SqliteConnectOptions::from_str("sqlite://").map_err(failed)?.filename(db).read_only(true);
                let reader = AnyPoolOptions::new().max_connections(1).connect(options_ro.to_url_lossy().as_str()).await.map_err(failed)?;
                let missing = missing_migration(&reader, &migrator(Backend::Sqlite)).await;
                reader.close().await;
                match missing.map_err(failed)? {
                    Some(m) => Err(not_migrated(m)),
                    None => {
                        let store = Self::open_sqlite(db, false, options).await.map_err(failed)?;
                        store.refuse_legacy_impacts().await.map_err(failed)?.map_or(Ok(store), |m| Err(not_migrated(m)))
                    }
                }
            }
        }
    }

    /// The migration a database whose migrations are all applied still lacks in effect: 14's, when
    /// impacts of before it are left to move (a `serve` that was stopped while moving them), which
    /// a worker would not see.
    async fn refuse_legacy_impacts(&self) -> Result<Option<(i64, String)>, sqlx::Error> {
        let mut conn = self.pool.acquire().await?;
        Ok(impacts::legacy_impacts_left(&mut conn)
            .await?
            .then(|| (14, "impact batches: impacts of before it are left to move".to_string())))
    }

    async fn open_sqlite(path: &Path, create: bool, options: &DbOptions) -> Result<Self, sqlx::Error> {
        if let Some(dir) = path.parent().filter(|d| create && !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(sqlx::Error::Io)?;
        }
        let file = SqliteConnectOptions::from_str("sqlite://")?.filename(path).create_if_missing(create);
        // Any connects from a URL, and a SQLite URL carries only the file and its open mode: the
        // driver's defaults give foreign keys on and a 5 s busy timeout, and each connection sets
        // WAL and NORMAL itself (WAL is kept by the file; NORMAL is per connection). Without this a
        // new database was in rollback-journal mode, where a writer blocks every reader.
        let any = AnyConnectOptions::from_str(file.to_url_lossy().as_str())?;
        let pool = AnyPoolOptions::new()
            .max_connections(options.pool_on(Backend::Sqlite))
            .acquire_timeout(options.timeout)
            .after_connect(|conn, _meta| {
                Box::pin(async move {
                    for pragma in [
                        "PRAGMA journal_mode = WAL",
                        "PRAGMA synchronous = NORMAL",
                        "PRAGMA foreign_keys = ON",
                        "PRAGMA busy_timeout = 5000",
                    ] {
                        sqlx::query(pragma).execute(&mut *conn).await?;
                    }
                    Ok(())
                })
            })
            .connect_with(any)
            .await?;
        Ok(Self { pool, backend: Backend::Sqlite, batch_samples: batches::DEFAULT_BATCH_SAMPLES, listen_url: None })
    }

    /// A PostgreSQL database on the server the URL (with its password, see
    /// [`connect::connect_url`]) names, created when missing if `create` (as a SQLite file is).
    async fn open_postgres(url: &str, create: bool, options: &DbOptions) -> Result<Self, sqlx::Error> {
        use sqlx::migrate::MigrateDatabase;
        if create && !Any::database_exists(url).await? {
            // Two processes starting at once may both find it missing: the loser's "already exists"
            // is no error, as long as the database is there afterwards.
            if let Err(e) = Any::create_database(url).await
                && !Any::database_exists(url).await?
            {
                return Err(e);
            }
        }
        let pool =
            AnyPoolOptions::new().max_connections(options.pool_on(Backend::Postgres)).acquire_timeout(options.timeout).connect(url).await?;
        let listen_url = Some(notify::ListenUrl(url.into()));
        Ok(Self { pool, backend: Backend::Postgres, batch_samples: batches::DEFAULT_BATCH_SAMPLES, listen_url })
    }

    /// Begins a write transaction that holds the store's one write lock until it ends, as SQLite's
    /// single writer does, so that every read-then-write in a transaction sees no other writer in
    /// between (a version number read and incremented, a queue slot counted and taken).
    ///
    /// SQLite: `BEGIN IMMEDIATE`, which takes the write lock at once and waits for it up to the busy
    /// timeout. A plain (deferred) `BEGIN` that reads first and writes later cannot wait when another
    /// connection writes in between: SQLite fails it at once with SQLITE_BUSY ("database is locked")
    /// to avoid a deadlock, which the service would answer with a 500. Seen in `tests/api/openapi.rs` (5
    /// runs in 40); the service test `concurrent_writes_wait_for_each_other_instead_of_failing`
    /// failed 10 runs in 10 without this.
    ///
    /// PostgreSQL: `BEGIN` and a transaction-scoped advisory lock on one key, released at commit or
    /// rollback. Readers are not blocked. The queries were written for one writer at a time; finer
    /// locks (per row) are for when the write rate needs them.
    pub(crate) async fn begin_write(&self) -> Result<Transaction<'static, Any>, sqlx::Error> {
        match self.backend {
            Backend::Sqlite => self.pool.begin_with("BEGIN IMMEDIATE").await,
            Backend::Postgres => {
                let mut tx = self.pool.begin().await?;
                self.take_write_lock(&mut tx).await?;
                Ok(tx)
            }
        }
    }

    /// The same store, cutting the jobs it writes from now on into batches of `samples` (at least 1).
    pub fn with_batch_samples(mut self, samples: u64) -> Self {
        self.batch_samples = i64::try_from(samples.max(1)).unwrap_or(i64::MAX);
        self
    }

    /// Begins a transaction that locks only the rows it writes (a batch's claim, commit or release):
    /// on PostgreSQL a plain `BEGIN`, so that workers committing batches of different jobs, or
    /// different batches of one job up to the job's row, do not wait for each other; on SQLite
    /// `BEGIN IMMEDIATE`, as for every write (its one writer; see [`Store::begin_write`]).
    pub(crate) async fn begin_rows(&self) -> Result<Transaction<'static, Any>, sqlx::Error> {
        match self.backend {
            Backend::Sqlite => self.pool.begin_with("BEGIN IMMEDIATE").await,
            Backend::Postgres => self.pool.begin().await,
        }
    }

    /// Takes the store's write lock inside a [`Store::begin_rows`] transaction, for a part that reads
    /// and writes what other write transactions do (a job's result and its goals' duties). SQLite's
    /// transaction holds it already.
    pub(crate) async fn take_write_lock(&self, tx: &mut Transaction<'static, Any>) -> Result<(), sqlx::Error> {
        if self.backend == Backend::Postgres {
            sqlx::query("SELECT pg_advisory_xact_lock($1)").bind(WRITE_LOCK_KEY).execute(&mut **tx).await?;
        }
        Ok(())
    }

    /// Whether the database answers within [`PING_TIMEOUT`] (health says so at once).
    pub async fn ping(&self) -> bool {
        matches!(tokio::time::timeout(PING_TIMEOUT, sqlx::query("SELECT 1").execute(&self.pool)).await, Ok(Ok(_)))
    }
}

/// `db` as it may be shown in a log or an error: a PostgreSQL URL without its password.
pub fn describe(db: &Path) -> String {
    let text = db.display().to_string();
    if !is_postgres_url(&text) {
        return text;
    }
    match url::Url::parse(&text) {
        Ok(mut u) if u.password().is_some() => {
            let _ = u.set_password(Some("***"));
            u.to_string()
        }
        Ok(u) => u.to_string(),
        Err(_) => "a postgres:// URL that does not parse".into(),
    }
}

/// A store for a test named `name`: a fresh SQLite file, or, when `TOLPLAN_TEST_POSTGRES_URL` is set
/// and `TOLPLAN_TEST_BACKEND=postgres`, a fresh database on that server.
#[cfg(test)]
pub(crate) async fn test_store(suite: &str, name: &str) -> Store {
    let db = test_db(suite, name);
    Store::open(&db).await.unwrap_or_else(|e| panic!("cannot open the test store {}: {e}", describe(&db)))
}

/// Where [`test_store`] puts the store of test `name` (nothing is made yet).
#[cfg(test)]
fn test_db(suite: &str, name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("tolplan-{suite}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    match test_postgres_base() {
        Some(base) => std::path::PathBuf::from(fresh_database_url(&base, &format!("{suite}_{name}"))),
        None => dir.join("t.db"),
    }
}

/// The PostgreSQL server the tests run against, when they are asked to (`TOLPLAN_TEST_BACKEND=postgres`
/// and `TOLPLAN_TEST_POSTGRES_URL`); `None` for SQLite.
pub fn test_postgres_base() -> Option<String> {
    if std::env::var("TOLPLAN_TEST_BACKEND").ok().as_deref() != Some("postgres") {
        return None;
    }
    Some(std::env::var("TOLPLAN_TEST_POSTGRES_URL").expect("TOLPLAN_TEST_BACKEND=postgres needs TOLPLAN_TEST_POSTGRES_URL"))
}

/// The URL of a database named after `name` and this process on the server of `base` (a URL of any
/// database there); it does not exist yet, and [`Store::open`] creates it.
pub fn fresh_database_url(base: &str, name: &str) -> String {
    let clean: String = name.chars().map(|c| if c.is_ascii_alphanumeric() { c.to_ascii_lowercase() } else { '_' }).collect();
    // PostgreSQL names are at most 63 bytes: a long name is cut, and a hash of it keeps it unique.
    let hash = {
        use std::hash::{Hash, Hasher};
        let mut h = std::collections::hash_map::DefaultHasher::new();
        name.hash(&mut h);
        h.finish() as u32
    };
    let db = format!("t{}_{:.40}_{hash:08x}", std::process::id(), clean);
    let mut u = url::Url::parse(base).expect("TOLPLAN_TEST_POSTGRES_URL is a URL");
    u.set_path(&format!("/{db}"));
    u.to_string()
}

/// Now as the store writes times: ISO-8601 UTC with milliseconds, `2026-12-18T14:05:09.123Z` (the
/// format of the schema's column defaults), bound into the statements that stamp a time so that
/// both backends write the same text.
pub fn now_iso() -> String {
    humantime::format_rfc3339_millis(std::time::SystemTime::now()).to_string()
}

/// Seconds since the Unix epoch, for leases.
pub fn now_s() -> f64 {
    std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0.0, |d| d.as_secs_f64())
}

#[cfg(test)]
mod time_tests {
    #[test]
    fn now_has_the_schema_format() {
        let now = super::now_iso();
        assert_eq!(now.len(), 24, "{now}");
        assert!(now.ends_with('Z') && &now[4..5] == "-" && &now[10..11] == "T" && &now[19..20] == ".", "{now}");
    }
}

#[cfg(test)]
mod pool_tests {
    use std::time::Duration;

    use super::*;

    /// A pool at its `--db-pool` limit makes a call wait `--db-timeout-s` and then fail as an outage
    /// (the pool's timeout, [`is_unavailable`]), which a worker waits out and a request answers
    /// with 503, never a failed job or a 500; a connection given back ends it. (The database's own
    /// limit, PostgreSQL's "too many clients" at `max_connections`, sqlx's pool retries until the
    /// same timeout: `tests/api/faults.rs`.)
    #[tokio::test]
    async fn a_pool_at_its_limit_is_an_outage() {
        let db = test_db("store", "pool_limit");
        Store::open(&db).await.unwrap();
        let options = DbOptions { pool: Some(1), timeout: Duration::from_millis(200), ..DbOptions::default() };
        let small = Store::open_existing(&db, &options).await.unwrap();
        let held = small.pool.acquire().await.unwrap();
        let started = std::time::Instant::now();
        let e = small.claim_batch("w", 0.0, 1.0).await.unwrap_err();
        assert!(matches!(e, sqlx::Error::PoolTimedOut) && is_unavailable(&e), "{e:?}");
        assert!(started.elapsed() >= Duration::from_millis(200), "{:?}", started.elapsed());
        drop(held);
        assert_eq!(small.claim_batch("w", 0.0, 1.0).await.unwrap(), None);
    }
}

#[cfg(test)]
mod sqlite_tests {
    use std::path::PathBuf;

    /// The settings the service relies on hold on every connection of a SQLite store (they are set
    /// by hand, as sqlx's Any connects from a URL that cannot carry them).
    #[tokio::test]
    async fn every_sqlite_connection_is_in_wal_mode_with_foreign_keys() {
        let dir = std::env::temp_dir().join(format!("tolplan-store-pragmas-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let store = super::Store::open(&PathBuf::from(&dir).join("t.db")).await.unwrap();
        let mut conns = Vec::new();
        for _ in 0..3 {
            conns.push(store.pool.acquire().await.unwrap());
        }
        for conn in &mut conns {
            let one = |sql: &'static str| sqlx::query_scalar::<_, String>(sql);
            assert_eq!(one("PRAGMA journal_mode").fetch_one(&mut **conn).await.unwrap(), "wal");
            let int = |sql: &'static str| sqlx::query_scalar::<_, i64>(sql);
            assert_eq!(int("PRAGMA synchronous").fetch_one(&mut **conn).await.unwrap(), 1, "NORMAL");
            assert_eq!(int("PRAGMA foreign_keys").fetch_one(&mut **conn).await.unwrap(), 1);
            assert_eq!(int("PRAGMA busy_timeout").fetch_one(&mut **conn).await.unwrap(), 5000);
        }
    }
}
