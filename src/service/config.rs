//! The rules of [`ServeConfig`]: every `serve` setting is checked where it enters, by the CLI before
//! anything starts and by [`super::serve`] for configurations built in code.

use super::{ServeConfig, listener};
use crate::error::{ValidationError, invalid};

/// Most job workers. Their flights share one rayon pool, so more workers than jobs in flight buy
/// nothing, and each idle one polls the database with a write twice a second.
pub const MAX_WORKERS: usize = 32;
/// Most samples per batch: a batch is one transaction of its impacts, and one lost batch is that
/// much work again (100 000 rockets are some 2 minutes of one core).
pub const MAX_BATCH_SAMPLES: usize = 100_000;
/// Shortest batch lease, s. A live worker renews the lease of the batch it flies every third of
/// the lease (at most every 2 s); a lease shorter than the time between two renewals lets the other
/// workers take batches over and over (zero or a negative lease, when a lease was the job's: one
/// job claimed 53–61 times by two workers). 1 s leaves a wide margin for a loaded machine.
/// The shortest token a service bound beyond loopback takes (a one-character token was accepted).
pub const MIN_OPEN_TOKEN_CHARS: usize = 16;

/// What `--db-timeout-s` may be, s: long enough for a connection to be made, short enough that a
/// client is answered before it gives up.
pub const DB_TIMEOUT_RANGE_S: (f64, f64) = (0.1, 60.0);
pub const MIN_LEASE_S: f64 = 1.0;
/// Longest job lease, s: a killed worker's job waits this long before it resumes, and a live worker
/// needs no more than the shortest, so an hour is already generous (NaN or infinity: for ever).
pub const MAX_LEASE_S: f64 = 3600.0;
/// Header timeout bounds, s: under half a second a client on a slow link could not send its
/// headers; over five minutes an idle client keeps its connection longer than any browser does.
pub const HEADER_TIMEOUT_RANGE_S: (f64, f64) = (0.5, 300.0);
/// Longest shutdown grace, s (0 closes open connections at once).
pub const MAX_SHUTDOWN_GRACE_S: f64 = 300.0;

/// A flag's number of seconds within `[lo, hi]` (the rules `serve` and `worker` share).
pub fn check_seconds(flag: &str, v: f64, (lo, hi): (f64, f64)) -> Result<(), ValidationError> {
    if v.is_finite() && (lo..=hi).contains(&v) {
        Ok(())
    } else {
        invalid(flag, format!("must be a finite number of seconds from {lo} to {hi} (got {})", crate::error::Shown(v)))
    }
}

/// The connections `serve` needs at least: one for each worker (a worker holds one at a time, for a
/// claim, a renewal or a commit), one for the duty pass, and one for requests (the nightly and
/// retention passes, rare, take turns with the requests).
pub fn serve_db_pool_needed(workers: usize) -> usize {
    workers + 2
}

/// `serve`'s pool unless `--db-pool` says otherwise: its need and six more, so that requests at
/// once need not wait for each other's connection.
pub fn serve_db_pool_default(workers: usize) -> usize {
    serve_db_pool_needed(workers) + 6
}

/// `--db-pool` of a process that needs `needed` connections at once (`why` says for what).
pub fn check_db_pool(pool: usize, needed: usize, why: &str) -> Result<(), ValidationError> {
    let max = crate::planning::MAX_DB_POOL as usize;
    if (needed..=max).contains(&pool) {
        return Ok(());
    }
    invalid("--db-pool", format!("must be at least {needed} ({why}) and at most {max} (got {pool})"))
}

/// A flag's count within `[lo, hi]`.
pub fn check_count(flag: &str, v: usize, (lo, hi): (usize, usize)) -> Result<(), ValidationError> {
    match (lo..=hi).contains(&v) {
        true => Ok(()),
        false if hi == usize::MAX => invalid(flag, format!("must be an integer >= {lo} (got {})", v)),
        false => invalid(flag, format!("must be an integer from {lo} to {hi} (got {})", v)),
    }
}

/// An origin as browsers send it: `http` or `https`, a host, an optional port, nothing more.
fn is_origin(o: &str) -> bool {
    o.parse::<axum::http::Uri>().ok().is_some_and(|u| {
        matches!(u.scheme_str(), Some("http" | "https"))
            && u.authority().is_some_and(|a| !a.as_str().contains('@'))
            && o == format!("{}://{}", u.scheme_str().unwrap_or_default(), u.authority().map(|a| a.as_str()).unwrap_or_default())
    })
}

impl ServeConfig {
    /// Checks every setting against its rule; the field is named by its `serve` flag.
    pub fn validate(&self) -> Result<(), ValidationError> {
        // 0: HTTP only; the jobs run in `tolplan worker` processes on the same database.
        check_count("--workers", self.workers, (0, MAX_WORKERS))?;
        check_count("--max-queue", self.max_queue, (1, usize::MAX))?;
        check_seconds("--lease-s", self.lease_s, (MIN_LEASE_S, MAX_LEASE_S))?;
        check_count("--batch-samples", self.batch_samples as usize, (1, MAX_BATCH_SAMPLES))?;
        if let Some(n) = self.max_connections {
            check_count("--max-connections", n, (1, listener::MAX_CONNECTIONS_CEILING))?;
        }
        check_seconds("--header-timeout-s", self.header_timeout_s, HEADER_TIMEOUT_RANGE_S)?;
        check_seconds("--shutdown-grace-s", self.shutdown_grace_s, (0.0, MAX_SHUTDOWN_GRACE_S))?;
        check_seconds("--db-timeout-s", self.db_timeout_s, DB_TIMEOUT_RANGE_S)?;
        if let Some(pool) = self.db_pool {
            check_db_pool(
                pool,
                serve_db_pool_needed(self.workers),
                "one connection per worker, one for the duty pass, one for requests: --workers + 2",
            )?;
        }
        check_count("--keep-days", self.keep_days as usize, (0, crate::planning::MAX_KEEP_DAYS as usize))?;
        if let Some(token) = &self.token
            && (token.is_empty() || !token.bytes().all(|b| b.is_ascii_graphic()))
        {
            return invalid("--api-token", "must be printable ASCII without spaces (it is sent in the Authorization header)");
        }
        if let Some(token) = self.token.as_ref().filter(|t| !self.bind.ip().is_loopback() && t.len() < MIN_OPEN_TOKEN_CHARS) {
            return invalid(
                "--api-token",
                format!(
                    "must be at least {MIN_OPEN_TOKEN_CHARS} characters when the service listens beyond loopback (got {}): a short one is guessed",
                    token.len()
                ),
            );
        }
        if let Some(bad) = self.cors_origins.iter().find(|o| !is_origin(o)) {
            return invalid(
                "--cors-origin",
                format!("must be an origin such as https://example.com: scheme, host and port, no path (got {bad:?})"),
            );
        }
        Ok(())
    }
}
