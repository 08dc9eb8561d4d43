//! `tolplan prune`: drops the impacts of the evaluations no goal refers to and unused (submitted or
//! finished) for `--keep-days`, their statistics kept, as `serve`'s hourly pass does
//! (`store::retention`); `--dry-run` only reports what would go. It creates and migrates nothing.

use std::path::PathBuf;

use tolplan::planning::Planner;
use tolplan::store::retention::{DEFAULT_KEEP_DAYS, MAX_KEEP_DAYS};

use super::CliError;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The service's database: its SQLite file, or its PostgreSQL URL.
    #[arg(long, default_value = "./data/tolplan.db")]
    db: PathBuf,
    /// Days to keep the impacts of an evaluation no goal refers to after its last use, 0 to 36500.
    #[arg(long, value_name = "N", default_value_t = DEFAULT_KEEP_DAYS, allow_negative_numbers = true)]
    keep_days: u32,
    /// Report what would be dropped, and drop nothing.
    #[arg(long)]
    dry_run: bool,
    /// Print one JSON object (the evaluations, the impacts, what was kept) instead of lines.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    db_flags: super::db_flags::DbFlags,
}

pub fn run(args: &Args) -> Result<(), CliError> {
    tolplan::service::config::check_count("--keep-days", args.keep_days as usize, (0, MAX_KEEP_DAYS as usize))?;
    // One evaluation at a time, each part of it in one transaction.
    let options = args.db_flags.options(&args.db, "prune", 1, "it prunes one evaluation at a time")?;
    let runtime = tokio::runtime::Runtime::new().map_err(|e| CliError::Failed(format!("cannot start the runtime: {e}")))?;
    let report = runtime.block_on(async {
        let planner = Planner::open_existing(&args.db, 1, &options).await.map_err(|e| CliError::Failed(e.to_string()))?;
        planner.prune_impacts(args.keep_days, args.dry_run).await.map_err(|e| CliError::Failed(e.to_string()))
    })?;
    if args.json {
        println!("{}", serde_json::to_string(&report).map_err(|e| CliError::Failed(e.to_string()))?);
        return Ok(());
    }
    let verb = if args.dry_run { "would drop" } else { "dropped" };
    println!(
        "{verb} the impacts of {} evaluation(s) unused since {}: {} impacts",
        report.evaluations.len(),
        report.unused_since,
        report.impacts
    );
    println!(
        "kept the impacts of {} evaluation(s) a goal refers to and {} used since then or running",
        report.kept_for_goals, report.kept_recent
    );
    Ok(())
}
