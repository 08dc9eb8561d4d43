//! `tolplan reoptimize`: re-solve every stored goal whose inputs changed since its last solution
//! (for cron; `serve --nightly-at` does the same inside the service), and carry out any duty a
//! crash left. Confirming runs are queued as jobs in the same database, for the service's workers.

use std::path::PathBuf;

use tolplan::planning::{Outcome, Planner};
use tolplan::store::Store;
use tolplan::store::goals::Reason;

use super::CliError;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The service's database: its SQLite file, or its PostgreSQL URL.
    #[arg(long, default_value = "./data/tolplan.db")]
    db: PathBuf,
    /// Print one JSON object instead of a line per goal.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    db_flags: super::db_flags::DbFlags,
}

pub fn run(args: &Args) -> Result<(), CliError> {
    // One goal at a time, each store call on one connection.
    let options = args.db_flags.options(&args.db, "reoptimize", 1, "it solves one goal at a time")?;
    let runtime = tokio::runtime::Runtime::new().map_err(|e| CliError::Failed(format!("cannot start the runtime: {e}")))?;
    let resolved = runtime.block_on(async {
        // The server's database as it is: nothing is created or migrated here.
        let store = Store::open_existing(&args.db, &options).await.map_err(|e| match e {
            e @ tolplan::store::OpenError::Database { .. } => CliError::Failed(e.to_string()),
            refused => CliError::Failed(format!("{refused} (give --db, the database `serve` uses)")),
        })?;
        // The service's queue limit is its own: confirming runs from here are queued regardless.
        let planner = Planner::new(store, usize::MAX);
        let mut resolved = planner.discharge_duties().await.map_err(|e| CliError::Failed(e.to_string()))?;
        resolved.extend(planner.reoptimize_changed(Reason::Reoptimize).await.map_err(|e| CliError::Failed(e.to_string()))?);
        Ok::<_, CliError>(resolved)
    })?;
    if args.json {
        println!("{}", serde_json::json!({ "resolved": resolved }));
    } else if resolved.is_empty() {
        println!("no goal has changed inputs");
    } else {
        for r in &resolved {
            match (r.outcome, r.version) {
                (Outcome::Solved, Some(v)) => println!("goal {}: solved, version {v}", r.goal_id),
                (Outcome::WaitingForSurface, _) => println!("goal {}: its surface is still being computed", r.goal_id),
                (_, _) => println!("goal {}: its cost table kept changing; the service's duty pass will solve it", r.goal_id),
            }
        }
    }
    Ok(())
}
