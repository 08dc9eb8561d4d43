//! `tolplan migrate`: creates the database if missing and applies this version's migrations, as
//! `serve` does at start. Workers and `reoptimize` never do (a mistyped `--db` must not become a new
//! empty database), so a deployment whose workers may start first runs this once.

use std::path::PathBuf;

use tolplan::store::Store;

use super::CliError;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The database: a SQLite file (created, with its directory, when missing), or a PostgreSQL URL.
    #[arg(long, default_value = "./data/tolplan.db")]
    db: PathBuf,
    #[command(flatten)]
    db_flags: super::db_flags::DbFlags,
}

pub fn run(args: &Args) -> Result<(), CliError> {
    // sqlx's migrator runs on one connection.
    let options = args.db_flags.options(&args.db, "migrate", 1, "the migrations run on one")?;
    let runtime = tokio::runtime::Runtime::new().map_err(|e| CliError::Failed(format!("cannot start the runtime: {e}")))?;
    let shown = tolplan::store::describe(&args.db);
    runtime.block_on(Store::open_with(&args.db, &options)).map_err(|e| CliError::Failed(format!("cannot migrate {shown}: {e}")))?;
    println!("{shown} is migrated");
    Ok(())
}
