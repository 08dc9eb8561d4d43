//! `tolplan serve`: the planning service.

use std::net::SocketAddr;
use std::path::PathBuf;

use tolplan::service::{ServeConfig, listener, serve};

use super::CliError;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Address to listen on (port 0 picks a free port). A non-loopback address needs a token.
    #[arg(long, default_value = "127.0.0.1:8080")]
    bind: SocketAddr,
    /// The database: a SQLite file (created, with its directory, when missing), or a PostgreSQL
    /// URL, `postgres://user@host:5432/name` (the database is created when missing); a password
    /// in it is percent-encoded (`p@ss` as `p%40ss`), or kept out with --db-password-file.
    #[arg(long, default_value = "./data/tolplan.db")]
    db: PathBuf,
    /// Job workers (each runs its batches on the shared rayon pool), 0 to 32; 0 serves HTTP only,
    /// for jobs run by `tolplan worker` processes on the same database.
    #[arg(long, default_value_t = 1, allow_negative_numbers = true)]
    workers: usize,
    /// Require `Authorization: Bearer <token>` on every /api route but health.
    #[arg(long, env = "TOLPLAN_API_TOKEN", hide_env_values = true)]
    api_token: Option<String>,
    /// Allow cross-origin requests from this origin (repeatable); none by default.
    #[arg(long = "cors-origin", value_name = "ORIGIN")]
    cors_origins: Vec<String>,
    /// Serve the planning page from this directory, read at each request (for page development),
    /// instead of the page built into the binary.
    #[arg(long, value_name = "DIR")]
    static_dir: Option<PathBuf>,
    /// Most jobs waiting or running before new ones get 429 (at least 1).
    #[arg(long, default_value_t = 100, allow_negative_numbers = true)]
    max_queue: usize,
    /// How long a batch stays claimed without renewal before another worker may take it over, s
    /// (1 to 3600).
    #[arg(long, default_value_t = tolplan::runtime::worker::DEFAULT_LEASE_S, allow_negative_numbers = true)]
    lease_s: f64,
    /// Samples per batch of the jobs this server submits (1 to 100000): the unit a worker claims,
    /// flies and commits. Larger batches mean fewer commits; see the README's sizing.
    #[arg(long, value_name = "N", default_value_t = tolplan::store::batches::DEFAULT_BATCH_SAMPLES as u64)]
    batch_samples: u64,
    /// Re-solve every goal whose inputs changed, daily at this UTC time (HH:MM).
    #[arg(long, value_name = "HH:MM")]
    nightly_at: Option<String>,
    /// Most connections open at once; further ones wait in the kernel's backlog [default: half of
    /// the open-file limit left after 64 kept for the database and the runtime, at most 8192].
    #[arg(long, value_name = "N", allow_negative_numbers = true)]
    max_connections: Option<usize>,
    /// Longest wait for a request's head, and longest idle time of a kept-alive connection, s
    /// (0.5 to 300).
    #[arg(long, value_name = "S", default_value_t = listener::DEFAULT_HEADER_TIMEOUT_S, allow_negative_numbers = true)]
    header_timeout_s: f64,
    /// Longest wait at shutdown for open connections (event streams never end by themselves), s
    /// (0 to 300).
    #[arg(long, value_name = "S", default_value_t = listener::DEFAULT_SHUTDOWN_GRACE_S, allow_negative_numbers = true)]
    shutdown_grace_s: f64,
    #[command(flatten)]
    db_flags: super::db_flags::DbFlags,
    /// Days to keep the impacts of an evaluation no goal refers to after its last submission or
    /// run (0 to 36500): older ones are dropped, hourly, their statistics kept; a new submission
    /// flies them again. See `tolplan prune`.
    #[arg(long, value_name = "N", default_value_t = tolplan::store::retention::DEFAULT_KEEP_DAYS, allow_negative_numbers = true)]
    keep_days: u32,
}

pub fn run(args: &Args) -> Result<(), CliError> {
    let token = args.api_token.clone().filter(|t| !t.is_empty());
    let nightly_at = args.nightly_at.as_deref().map(str::parse).transpose()?;
    let config = ServeConfig {
        bind: args.bind,
        db: args.db.clone(),
        workers: args.workers,
        token,
        cors_origins: args.cors_origins.clone(),
        static_dir: args.static_dir.clone(),
        max_queue: args.max_queue,
        lease_s: args.lease_s,
        batch_samples: args.batch_samples,
        nightly_at,
        max_connections: args.max_connections,
        header_timeout_s: args.header_timeout_s,
        shutdown_grace_s: args.shutdown_grace_s,
        db_timeout_s: args.db_flags.db_timeout_s,
        db_pool: args.db_flags.db_pool,
        db_password: None,
        keep_days: args.keep_days,
        surface_scale: 1.0,
    };
    // Refused here, before the log starts, so that a bad flag is one line on stderr.
    config.validate()?;
    let config = ServeConfig { db_password: args.db_flags.password(&args.db)?, ..config };
    super::init_log();
    let runtime = tokio::runtime::Runtime::new().map_err(|e| CliError::Failed(format!("cannot start the runtime: {e}")))?;
    runtime
        .block_on(serve(config, |addr| {
            // The first line on stdout, for scripts and tests that bind port 0.
            println!("listening on http://{addr}");
        }))
        .map_err(|e| CliError::Failed(e.to_string()))
}
