//! `tolplan`: the command-line entry point. Parsing and the commands live in `cli/`.

mod cli;

use clap::Parser;

/// Configures the fail points named in `FAILPOINTS` (`name=actions;...`, the `fail` crate's
/// syntax), which tests use to stop the server at a chosen place; a malformed entry is an error.
fn set_up_fail_points() -> Result<(), String> {
    let Ok(spec) = std::env::var("FAILPOINTS") else { return Ok(()) };
    for entry in spec.split(';').map(str::trim).filter(|e| !e.is_empty()) {
        let (name, actions) = entry.split_once('=').ok_or_else(|| format!("FAILPOINTS: {entry:?} is not of the form name=actions"))?;
        fail::cfg(name.trim(), actions.trim()).map_err(|e| format!("FAILPOINTS: {name}: {e}"))?;
    }
    Ok(())
}

fn main() -> std::process::ExitCode {
    let args = cli::Cli::parse();
    let result = set_up_fail_points().map_err(cli::CliError::Failed).and_then(|()| cli::run(args));
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::ExitCode::from(e.exit_code())
        }
    }
}
