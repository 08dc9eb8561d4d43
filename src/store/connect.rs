//! How a process connects to its database: the most connections its pool opens (`--db-pool`), the
//! longest wait for one (`--db-timeout-s`), the password when it is kept out of the URL
//! (`--db-password-file`), and the name its PostgreSQL sessions show in `pg_stat_activity`.
//!
//! The password: from `--db-password-file` when given, else the one in the `--db` URL
//! (percent-encoded), else PostgreSQL's `PGPASSWORD`, else `~/.pgpass` (sqlx reads both, as libpq
//! does). A URL's password shows in `ps` for every process given it; a file's or the environment's
//! does not. It is never logged: [`Password`] prints as `***`, and [`super::describe`] masks a URL's.

use std::fmt;
use std::time::Duration;

use percent_encoding::{NON_ALPHANUMERIC, utf8_percent_encode};

use super::Backend;

/// A process's pool on SQLite unless `--db-pool` says otherwise: SQLite has one writer, so more
/// connections only wait for each other.
pub const DEFAULT_SQLITE_POOL: u32 = 8;
/// A process's pool on PostgreSQL unless `--db-pool` says otherwise.
pub const DEFAULT_POSTGRES_POOL: u32 = 16;
/// Most connections one process may ask for (`--db-pool`): a PostgreSQL connection is a server
/// process of some megabytes, and no process here keeps more than its tasks busy.
pub const MAX_DB_POOL: u32 = 200;

/// A database password. Its `Debug` is `***`, so that a configuration holding one can be printed.
#[derive(Clone, PartialEq, Eq)]
pub struct Password(String);

impl Password {
    /// The password a `--db-password-file` holds: its text less one trailing newline (`\n` or
    /// `\r\n`, as an editor or `echo` leaves it); any other character is the password's.
    pub fn from_file_text(text: &str) -> Self {
        let line = text.strip_suffix('\n').map_or(text, |t| t.strip_suffix('\r').unwrap_or(t));
        Password(line.to_string())
    }

    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
}

impl fmt::Debug for Password {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("***")
    }
}

/// How to connect (see the module doc).
#[derive(Debug, Clone)]
pub struct DbOptions {
    /// The longest wait for a connection: past it a store call fails with
    /// [`sqlx::Error::PoolTimedOut`], an outage to its caller ([`super::is_unavailable`]).
    pub timeout: Duration,
    /// Most connections open at once; `None` for the backend's default ([`DEFAULT_SQLITE_POOL`],
    /// [`DEFAULT_POSTGRES_POOL`]).
    pub pool: Option<u32>,
    /// The password, in place of the URL's (PostgreSQL).
    pub password: Option<Password>,
    /// What the sessions show as `application_name` in `pg_stat_activity` (PostgreSQL), unless
    /// the URL names one: `tolplan worker 1234` counts one process's connections.
    pub application_name: Option<String>,
}

impl Default for DbOptions {
    fn default() -> Self {
        Self { timeout: super::DEFAULT_DB_TIMEOUT, pool: None, password: None, application_name: None }
    }
}

impl DbOptions {
    /// The pool size on `backend`.
    pub fn pool_on(&self, backend: Backend) -> u32 {
        self.pool.unwrap_or(match backend {
            Backend::Sqlite => DEFAULT_SQLITE_POOL,
            Backend::Postgres => DEFAULT_POSTGRES_POOL,
        })
    }

    /// The name of this process's sessions: the command and the process id.
    pub fn named(mut self, command: &str) -> Self {
        self.application_name = Some(format!("tolplan {command} {}", std::process::id()));
        self
    }
}

/// Whether the PostgreSQL URL `db` carries a password.
pub fn url_has_password(db: &str) -> bool {
    url::Url::parse(db).is_ok_and(|u| u.password().is_some())
}

/// The URL sqlx connects to: `url` with the password of `options` percent-encoded into it (every
/// byte but ASCII letters and digits: sqlx decodes the URL's password so, and the `url` crate
/// alone would leave a `%` as it is), and its `application_name` unless the URL has one. Never
/// shown: [`super::describe`] is what logs and errors print.
pub(crate) fn connect_url(url: &str, options: &DbOptions) -> Result<String, sqlx::Error> {
    let mut u = url::Url::parse(url).map_err(|e| sqlx::Error::Configuration(format!("the --db URL does not parse: {e}").into()))?;
    if let Some(Password(p)) = &options.password {
        let encoded = utf8_percent_encode(p, NON_ALPHANUMERIC).to_string();
        u.set_password(Some(&encoded)).map_err(|()| sqlx::Error::Configuration("the --db URL cannot carry a password".into()))?;
    }
    if let Some(name) = &options.application_name
        && !u.query_pairs().any(|(k, _)| k == "application_name")
    {
        u.query_pairs_mut().append_pair("application_name", name);
    }
    Ok(u.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_password_file_loses_one_trailing_newline_only() {
        assert_eq!(Password::from_file_text("s3cret\n"), Password("s3cret".into()));
        assert_eq!(Password::from_file_text("s3cret\r\n"), Password("s3cret".into()));
        assert_eq!(Password::from_file_text("s3cret"), Password("s3cret".into()));
        assert_eq!(Password::from_file_text(" s3 cret \n\n"), Password(" s3 cret \n".into()));
        assert_eq!(format!("{:?}", Password::from_file_text("s3cret")), "***");
    }

    /// A password of URL delimiters goes into the URL percent-encoded and comes out of sqlx's
    /// parse as it was; the application name is added unless the URL names one.
    #[test]
    fn the_password_is_percent_encoded_into_the_url_sqlx_reads() {
        use std::str::FromStr;
        let password = "p@ss:w/rd%41#?& é";
        let options = DbOptions { password: Some(Password(password.into())), ..DbOptions::default() }.named("worker");
        let url = connect_url("postgres://planner@127.0.0.1:5432/tolplan", &options).unwrap();
        assert!(url.starts_with("postgres://planner:p%40ss%3Aw%2Frd%2541%23%3F%26%20%C3%A9@127.0.0.1:5432/tolplan?"), "{url}");
        let parsed = sqlx::postgres::PgConnectOptions::from_str(&url).unwrap();
        assert_eq!(parsed.get_username(), "planner");
        assert_eq!(parsed.get_application_name(), Some(format!("tolplan worker {}", std::process::id()).as_str()));
        // The password itself is not readable from the options: a URL built from it shows it.
        let shown = sqlx::ConnectOptions::to_url_lossy(&parsed);
        assert_eq!(percent_encoding::percent_decode_str(shown.password().unwrap()).decode_utf8().unwrap(), password);
        let named = connect_url("postgres://planner@h/db?application_name=mine", &options).unwrap();
        assert!(named.ends_with("?application_name=mine"), "{named}");
        assert!(url_has_password("postgres://planner:x@h/db") && !url_has_password("postgres://planner@h/db"));
    }
}
