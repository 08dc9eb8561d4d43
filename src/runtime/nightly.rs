//! The nightly re-optimisation inside `serve` (`--nightly-at HH:MM`, UTC): once a day it re-solves
//! every goal whose inputs changed since its last solution. The clock is a trait, so that a test can
//! drive the schedule.

use std::future::Future;
use std::pin::Pin;
use std::str::FromStr;
use std::sync::Arc;
use std::time::Duration;

use tokio_util::sync::CancellationToken;

use crate::error::ValidationError;
use crate::planning::Planner;
use crate::store::goals::Reason;

/// A time of day, UTC.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DayTime {
    pub hour: u32,
    pub minute: u32,
}

impl FromStr for DayTime {
    type Err = ValidationError;
    fn from_str(s: &str) -> Result<Self, ValidationError> {
        let bad = || ValidationError::new("--nightly-at", format!("must be a UTC time of day HH:MM, 00:00 to 23:59 (got {s:?})"));
        let (h, m) = s.split_once(':').ok_or_else(bad)?;
        let (hour, minute) = (h.parse::<u32>().map_err(|_| bad())?, m.parse::<u32>().map_err(|_| bad())?);
        if hour > 23 || minute > 59 || h.len() != 2 || m.len() != 2 {
            return Err(bad());
        }
        Ok(DayTime { hour, minute })
    }
}

/// The first instant at `at` strictly after `now` (Unix seconds).
pub fn next_after(now_unix_s: i64, at: DayTime) -> i64 {
    let day = now_unix_s.div_euclid(86_400) * 86_400;
    let today = day + i64::from(at.hour * 3600 + at.minute * 60);
    if today > now_unix_s { today } else { today + 86_400 }
}

/// Where the time of day comes from.
pub trait Clock: Send + Sync + 'static {
    fn now_unix_s(&self) -> i64;
    /// Resolves once the clock reads `unix_s` or later.
    fn sleep_until(&self, unix_s: i64) -> Pin<Box<dyn Future<Output = ()> + Send + '_>>;
}

/// The system clock.
pub struct SystemClock;

impl Clock for SystemClock {
    fn now_unix_s(&self) -> i64 {
        crate::store::now_s() as i64
    }

    fn sleep_until(&self, unix_s: i64) -> Pin<Box<dyn Future<Output = ()> + Send + '_>> {
        Box::pin(async move {
            // In steps of at most a minute, so that a suspended machine or a changed clock is noticed.
            loop {
                let left = unix_s - self.now_unix_s();
                if left <= 0 {
                    return;
                }
                tokio::time::sleep(Duration::from_secs(left.min(60) as u64)).await;
            }
        })
    }
}

/// A clock set by hand (tests).
pub struct ManualClock {
    now: tokio::sync::watch::Sender<i64>,
}

impl ManualClock {
    pub fn new(unix_s: i64) -> Self {
        ManualClock { now: tokio::sync::watch::Sender::new(unix_s) }
    }

    pub fn set(&self, unix_s: i64) {
        self.now.send_replace(unix_s);
    }
}

impl Clock for ManualClock {
    fn now_unix_s(&self) -> i64 {
        *self.now.borrow()
    }

    fn sleep_until(&self, unix_s: i64) -> Pin<Box<dyn Future<Output = ()> + Send + '_>> {
        let mut rx = self.now.subscribe();
        Box::pin(async move {
            let _ = rx.wait_for(|&now| now >= unix_s).await;
        })
    }
}

/// Runs the nightly re-optimisation at `at` every day until `shutdown`.
pub async fn run(planner: Planner, at: DayTime, clock: Arc<dyn Clock>, shutdown: CancellationToken) {
    loop {
        let next = next_after(clock.now_unix_s(), at);
        tokio::select! {
            _ = shutdown.cancelled() => return,
            _ = clock.sleep_until(next) => {}
        }
        match planner.reoptimize_changed(Reason::Nightly).await {
            Ok(done) => tracing::info!(goals = done.len(), "nightly re-optimisation done"),
            Err(e) => tracing::warn!(error = ?e, "nightly re-optimisation failed"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn next_run_is_today_or_tomorrow() {
        let at: DayTime = "02:00".parse().unwrap();
        let day = 20_435 * 86_400; // 2025-12-13 00:00 UTC
        assert_eq!(next_after(day + 3600, at), day + 7200);
        assert_eq!(next_after(day + 7200, at), day + 7200 + 86_400);
        assert_eq!(next_after(day + 23 * 3600, at), day + 86_400 + 7200);
        for bad in ["2:00", "24:00", "12:60", "noon", "12-00"] {
            assert_eq!(bad.parse::<DayTime>().unwrap_err().field, "--nightly-at");
        }
    }
}
