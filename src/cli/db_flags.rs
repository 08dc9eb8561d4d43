//! The flags of every command that opens the service's database, beside its `--db`: the wait for
//! a connection, the pool's size, and the password's file. See the README's "Connections".

use std::path::{Path, PathBuf};
use std::time::Duration;

use tolplan::service::config::{DB_TIMEOUT_RANGE_S, check_db_pool, check_seconds};
use tolplan::store::{DbOptions, Password};

use super::CliError;

#[derive(Debug, clap::Args)]
pub struct DbFlags {
    /// Longest wait for a database connection, s (0.1 to 60): past it, a request that needs the
    /// database answers 503 with Retry-After, and a worker waits and retries (a job never fails
    /// for it).
    #[arg(long, value_name = "S", default_value_t = tolplan::store::DEFAULT_DB_TIMEOUT.as_secs_f64(), allow_negative_numbers = true)]
    pub db_timeout_s: f64,
    /// Most database connections this process opens, at most 200 [default: serve --workers + 8;
    /// worker --workers; the other commands 1].
    #[arg(long, value_name = "N", allow_negative_numbers = true)]
    pub db_pool: Option<usize>,
    /// A file holding the database password (PostgreSQL), read once at start, one trailing
    /// newline dropped: unlike a password in the --db URL, it does not show in `ps`. PGPASSWORD
    /// works too.
    #[arg(long, value_name = "FILE")]
    pub db_password_file: Option<PathBuf>,
}

impl DbFlags {
    /// The password of `--db-password-file`, read once: refused, naming the flag, when the file
    /// cannot be read or is empty, when `db` is a SQLite file, or when its URL has a password too.
    pub fn password(&self, db: &Path) -> Result<Option<Password>, CliError> {
        let Some(path) = &self.db_password_file else { return Ok(None) };
        let refused = |rule: String| CliError::Invalid(tolplan::error::ValidationError::new("--db-password-file", rule));
        let url = db.to_str().filter(|d| tolplan::store::is_postgres_url(d));
        match url {
            None => return Err(refused("only a PostgreSQL --db (postgres://…) takes a password".into())),
            Some(u) if tolplan::store::connect::url_has_password(u) => {
                return Err(refused("the --db URL has a password already: give it in one place".into()));
            }
            Some(_) => {}
        }
        let text = std::fs::read_to_string(path).map_err(|e| refused(format!("cannot read {}: {e}", path.display())))?;
        let password = Password::from_file_text(&text);
        if password.is_empty() {
            return Err(refused(format!("{} holds no password", path.display())));
        }
        Ok(Some(password))
    }

    /// The options of a command that needs `needed` connections at once (`why` says for what) and
    /// opens that many unless `--db-pool` says otherwise; its sessions are named after `command`.
    pub fn options(&self, db: &Path, command: &str, needed: usize, why: &str) -> Result<DbOptions, CliError> {
        check_seconds("--db-timeout-s", self.db_timeout_s, DB_TIMEOUT_RANGE_S)?;
        let pool = self.db_pool.unwrap_or(needed);
        check_db_pool(pool, needed, why)?;
        Ok(DbOptions {
            timeout: Duration::from_secs_f64(self.db_timeout_s),
            pool: Some(pool as u32),
            password: self.password(db)?,
            application_name: None,
        }
        .named(command))
    }
}
