//! `tolplan reoptimize`: re-solve every stored goal whose inputs changed since its last solution
//! (for cron; `serve --nightly-at` does the same inside the service). Confirming runs are queued as
//! jobs in the same database, for the service's workers.

use std::path::PathBuf;
use std::sync::Arc;

use tolplan::service::AppState;
use tolplan::service::optimisations::{Reason, reoptimize_changed};
use tolplan::store::Store;

use super::CliError;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The service's SQLite database file.
    #[arg(long, default_value = "./data/tolplan.db")]
    db: PathBuf,
    /// Print one JSON object instead of a line per goal.
    #[arg(long)]
    json: bool,
}

pub fn run(args: &Args) -> Result<(), CliError> {
    if !args.db.exists() {
        return Err(CliError::Failed(format!("no database at {} (give --db, the file `serve` uses)", args.db.display())));
    }
    let runtime = tokio::runtime::Runtime::new().map_err(|e| CliError::Failed(format!("cannot start the runtime: {e}")))?;
    let resolved = runtime.block_on(async {
        let store = Store::open(&args.db).await.map_err(|e| CliError::Failed(format!("cannot open {}: {e}", args.db.display())))?;
        let state = AppState { store, done_evaluations: Arc::default(), wake: Arc::default(), max_queue: usize::MAX, token: None };
        reoptimize_changed(&state, Reason::Reoptimize).await.map_err(|e| CliError::Failed(format!("{e:?}")))
    })?;
    if args.json {
        println!("{}", serde_json::json!({ "resolved": resolved }));
    } else if resolved.is_empty() {
        println!("no goal has changed inputs");
    } else {
        for r in &resolved {
            match r.version {
                Some(v) => println!("goal {}: solved, version {v}", r.goal_id),
                None => println!("goal {}: its surface is still being computed", r.goal_id),
            }
        }
    }
    Ok(())
}
