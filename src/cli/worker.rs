//! `tolplan worker`: runs jobs and nothing else, on any machine that reaches the database, beside
//! a `tolplan serve --workers 0` that answers HTTP. Each worker claims one batch of a job at a time
//! (on PostgreSQL with `FOR UPDATE SKIP LOCKED`, so two processes never take the same one), from
//! the running jobs in turns; it commits the batch with the job's progress, and gives the
//! batch back at SIGTERM; a worker killed outright loses that batch to another after the lease.
//! Whichever worker commits a job's last batch stores its result. The server's job views and event
//! streams read the progress from the rows, and its duty pass (every 2 s at the latest) solves the
//! goals whose runs a worker finished. A worker that has nothing to do looks for work every 0.5 s.

use std::path::PathBuf;

use tokio_util::sync::CancellationToken;
use tolplan::planning::Planner;
use tolplan::runtime::worker;

use super::CliError;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The service's database: a PostgreSQL URL (`postgres://…`), or the SQLite file of a server on
    /// this machine.
    #[arg(long, default_value = "./data/tolplan.db")]
    db: PathBuf,
    /// Batches flown at once by this process, 1 to 32.
    #[arg(long, default_value_t = 1, allow_negative_numbers = true)]
    workers: usize,
    /// Threads that fly the rockets [default: one per core].
    #[arg(long, value_name = "N", allow_negative_numbers = true)]
    threads: Option<usize>,
    /// How long a batch stays claimed without renewal before another worker may take it over, s
    /// (1 to 3600); as the server's `--lease-s`.
    #[arg(long, default_value_t = worker::DEFAULT_LEASE_S, allow_negative_numbers = true)]
    lease_s: f64,
    #[command(flatten)]
    db_flags: super::db_flags::DbFlags,
}

pub fn run(args: &Args) -> Result<(), CliError> {
    use tolplan::service::config::{MAX_LEASE_S, MAX_WORKERS, MIN_LEASE_S, check_count, check_seconds};
    check_count("--workers", args.workers, (1, MAX_WORKERS))?;
    if let Some(n) = args.threads {
        check_count("--threads", n, (1, 1024))?;
    }
    check_seconds("--lease-s", args.lease_s, (MIN_LEASE_S, MAX_LEASE_S))?;
    // Each worker holds one connection at a time (a claim, a renewal, a commit), and nothing else
    // in the process uses one.
    let options = args.db_flags.options(&args.db, "worker", args.workers, "one connection per worker: --workers")?;
    super::init_log();
    if let Some(n) = args.threads {
        rayon::ThreadPoolBuilder::new().num_threads(n).build_global().map_err(|e| CliError::Failed(format!("--threads: {e}")))?;
    }
    let runtime = tokio::runtime::Runtime::new().map_err(|e| CliError::Failed(format!("cannot start the runtime: {e}")))?;
    runtime.block_on(async {
        // (The queue limit is the server's business: a worker submits nothing.)
        // It neither creates nor migrates: a mistyped --db is an error, not a new empty database.
        let planner = Planner::open_existing(&args.db, 100, &options).await.map_err(|e| CliError::Failed(e.to_string()))?;
        let shutdown = CancellationToken::new();
        let workers: Vec<_> = (0..args.workers)
            .map(|k| tokio::spawn(worker::worker(planner.clone(), worker::worker_name(k), args.lease_s, shutdown.clone())))
            .collect();
        // The first line on stdout, for scripts and tests: the process is claiming jobs.
        println!("working on {} with {} worker(s)", Planner::describe_db(&args.db), args.workers);
        tolplan::service::shutdown_signal().await;
        // Each worker stops its flight and gives its batch back (the committed batches stay).
        shutdown.cancel();
        for w in workers {
            let _ = w.await;
        }
        Ok(())
    })
}
