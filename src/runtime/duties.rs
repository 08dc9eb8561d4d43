//! The duty pass inside `serve`: at start it carries out the duties a crash left, then again
//! whenever duties are added (a surface's last run finished) and every [`DUTY_POLL`] as a backstop
//! for duties written by another process on the same database.

use std::time::Duration;

use tokio_util::sync::CancellationToken;

use crate::planning::Planner;

/// How often the pass looks for duties it was not told about.
pub const DUTY_POLL: Duration = Duration::from_secs(2);

/// Runs the duty pass until `shutdown`.
pub async fn run(planner: Planner, shutdown: CancellationToken) {
    let added = planner.duties_added();
    loop {
        match planner.discharge_duties().await {
            Ok(done) if !done.is_empty() => tracing::info!(goals = done.len(), "goal duties carried out"),
            Ok(_) => {}
            Err(e) => tracing::warn!(error = %e, "cannot read the goal duties"),
        }
        tokio::select! {
            _ = shutdown.cancelled() => return,
            // `notify_one` keeps a permit when nobody waits: a duty added during the pass wakes the next.
            _ = added.notified() => {}
            _ = tokio::time::sleep(DUTY_POLL) => {}
        }
    }
}
