//! Waking idle workers on PostgreSQL: the transactions that make batches claimable (a job's
//! batches written, a batch given back) send a `NOTIFY` on [`CHANNEL`], delivered when they commit,
//! and a worker process `LISTEN`s for it (`runtime::wake`) instead of only polling. A claim that
//! lease expiry makes possible sends nothing (it happens by the clock): the workers' poll finds
//! those. SQLite has no such thing; its workers poll, and those of one process are woken by the
//! planner's own signal.

use std::fmt;
use std::sync::Arc;

use sqlx::AnyConnection;

use super::Store;

/// The channel of the notifications.
pub const CHANNEL: &str = "tolplan_claimable";

/// Tells the listening workers, on `conn`, that batches will be claimable when its transaction
/// commits (nothing on SQLite). PostgreSQL sends one notification per transaction however many
/// times it is called, and none for a transaction that rolls back.
pub(crate) async fn claimable(conn: &mut AnyConnection) -> Result<(), sqlx::Error> {
    if conn.backend_name() == "PostgreSQL" {
        sqlx::query("SELECT pg_notify($1, '')").bind(CHANNEL).execute(conn).await?;
    }
    Ok(())
}

/// The URL a listener connects to (with the password): never shown, its `Debug` is `***`.
#[derive(Clone)]
pub(crate) struct ListenUrl(pub(crate) Arc<str>);

impl fmt::Debug for ListenUrl {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("***")
    }
}

impl Store {
    /// A connection that listens on [`CHANNEL`], of its own (outside the pool, as `LISTEN` holds
    /// its session); `None` on SQLite. A dropped connection makes its `try_recv` answer `None`.
    pub async fn listen_claimable(&self) -> Result<Option<sqlx::postgres::PgListener>, sqlx::Error> {
        let Some(url) = &self.listen_url else {
            return Ok(None);
        };
        let mut listener = sqlx::postgres::PgListener::connect(&url.0).await?;
        // A dropped connection is reported at once (`try_recv` answers `None`), not reconnected
        // first behind the caller's back: the workers poll while it is down.
        listener.eager_reconnect(false);
        listener.listen(CHANNEL).await?;
        Ok(Some(listener))
    }
}
