//! The retention of impacts: what is dropped, and how, so that the impacts (a row per batch,
//! 24 bytes a rocket: the bulk of the database) do not grow without end.
//!
//! Kept: the impacts of an evaluation a goal refers to — a run of its surface (`surface_runs` of
//! the goal's surface), or the confirming run of its latest solution version — and of every
//! evaluation used (submitted, or finished) in the last `--keep-days`. Dropped: the others' impacts.
//! The evaluation row stays with its result, the statistics, so that its JSON still answers them;
//! `impacts_pruned_at` marks it, its CSV answers 410, and a submission of the same request flies
//! them again (each sample depends only on the seed and its index: the same bytes) and clears the
//! mark when it finishes. The impacts of failed or cancelled runs go by the same clock.
//!
//! Safe against the jobs: an evaluation is marked, and each bounded part of its impacts deleted,
//! only in a write transaction ([`Store::begin_write`]) that finds no queued or running job of it.
//! Jobs are inserted only in write transactions, and a batch's commit stores impacts only for a
//! running job, so no job flies or commits an evaluation while its impacts go, and a job submitted
//! between two parts lays its batches over what is missing then (and the deletion stops). Each
//! transaction deletes the batch rows of at most [`PRUNE_IMPACTS_PER_TX`] impacts (one row at
//! least, in sample order), so that no write waits long for it.

use serde::Serialize;
use sqlx::{AnyConnection, Row};

use super::Store;

/// Days the impacts no goal refers to are kept after their evaluation's last use, by default.
pub const DEFAULT_KEEP_DAYS: u32 = 30;
/// Most days `--keep-days` takes (a hundred years: keep everything).
pub const MAX_KEEP_DAYS: u32 = 36_500;
/// Impacts deleted per transaction at most (unless one batch row holds more: a row is deleted
/// whole), which holds the store's write lock meanwhile: see `benches/impact_storage.rs` and the
/// README for its time here, so no write waits long for it.
pub const PRUNE_IMPACTS_PER_TX: i64 = 5000;

/// Whether evaluation `e` is one a goal refers to: a run of a goal's surface, or the confirming run
/// of a goal's latest solution version.
const GOAL_REFERS_TO_E: &str =
    "(EXISTS (SELECT 1 FROM surface_runs r JOIN goal_surfaces gs ON gs.surface_id = r.surface_id WHERE r.evaluation_id = e.id)
     OR EXISTS (SELECT 1 FROM solutions s WHERE s.confirm_evaluation_id = e.id
                AND s.version = (SELECT MAX(version) FROM solutions WHERE goal_id = s.goal_id)))";

/// Whether evaluation `e` has a queued or running job.
const E_HAS_OPEN_JOB: &str = "EXISTS (SELECT 1 FROM jobs j WHERE j.evaluation_id = e.id AND j.state IN ('queued', 'running'))";

/// What a prune dropped, or would drop (`dry_run`), and what it kept.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize)]
pub struct PruneReport {
    /// Evaluations used before this (ISO-8601 UTC) are past their days.
    pub unused_since: String,
    pub dry_run: bool,
    /// The evaluations whose impacts were (or would be) dropped, oldest first.
    pub evaluations: Vec<i64>,
    /// Impacts deleted (or that would be).
    pub impacts: i64,
    /// Evaluations with impacts kept because a goal refers to them.
    pub kept_for_goals: i64,
    /// Evaluations with impacts kept because they were used since `unused_since`, or run now.
    pub kept_recent: i64,
}

impl Store {
    /// Drops the impacts of every evaluation past its days (see the module doc): unused since
    /// `unused_since` (ISO-8601 UTC, as [`super::now_iso`] writes), no goal referring to it (or
    /// marked already, a prune cut short), and no job open; or, with `dry_run`, counts them only.
    pub async fn prune_impacts(&self, unused_since: &str, dry_run: bool) -> Result<PruneReport, sqlx::Error> {
        let candidates = sqlx::query(sqlx::AssertSqlSafe(format!(
            "SELECT e.id, (SELECT CAST(COALESCE(SUM(i.end_sample - i.first_sample), 0) AS BIGINT) FROM impact_batches i WHERE i.evaluation_id = e.id) AS n
             FROM evaluations e
             WHERE {} AND EXISTS (SELECT 1 FROM impact_batches i WHERE i.evaluation_id = e.id) ORDER BY e.id",
            past_its_days()
        )))
        .bind(unused_since)
        .fetch_all(&self.pool)
        .await?;
        let recent = format!("NOT {GOAL_REFERS_TO_E} AND (COALESCE(e.used_at, e.created_at) >= $1 OR {E_HAS_OPEN_JOB})");
        let mut report = PruneReport {
            unused_since: unused_since.to_string(),
            dry_run,
            kept_for_goals: self.count_kept(GOAL_REFERS_TO_E, None).await?,
            kept_recent: self.count_kept(&recent, Some(unused_since)).await?,
            ..PruneReport::default()
        };
        for c in candidates {
            let (id, n): (i64, i64) = (c.try_get("id")?, c.try_get("n")?);
            let dropped = if dry_run { n } else { self.prune_evaluation(id, unused_since).await? };
            if dropped > 0 {
                report.evaluations.push(id);
                report.impacts += dropped;
            }
        }
        Ok(report)
    }

    /// The unmarked evaluations with impacts that `kept` (a condition on `e`) holds of; `since` is
    /// bound as `$1` when the condition reads it (PostgreSQL refuses a parameter with no place).
    async fn count_kept(&self, kept: &str, since: Option<&str>) -> Result<i64, sqlx::Error> {
        let sql = sqlx::AssertSqlSafe(format!(
            "SELECT COUNT(*) AS n FROM evaluations e WHERE e.impacts_pruned_at IS NULL AND {kept}
             AND EXISTS (SELECT 1 FROM impact_batches i WHERE i.evaluation_id = e.id)"
        ));
        let query = match since {
            Some(s) => sqlx::query(sql).bind(s.to_string()),
            None => sqlx::query(sql),
        };
        query.fetch_one(&self.pool).await?.try_get("n")
    }

    /// Marks evaluation `id` pruned, if it is still past its days, and deletes its impacts a part
    /// per transaction while it has no open job; the impacts deleted.
    async fn prune_evaluation(&self, id: i64, unused_since: &str) -> Result<i64, sqlx::Error> {
        let mut deleted = 0;
        let mut marked = false;
        while let Some(n) = self.prune_part(id, unused_since, marked).await? {
            if n == 0 {
                break;
            }
            deleted += n;
            marked = true;
        }
        Ok(deleted)
    }

    /// One transaction of [`Store::prune_evaluation`]: marks `id` (the first, unless `marked`) if it
    /// is past its days, or checks it is still marked with no open job, and deletes up to
    /// [`PRUNE_IMPACTS_PER_TX`] of its impacts (the first rows, whole); `None`, with nothing done,
    /// when it may not.
    async fn prune_part(&self, id: i64, unused_since: &str, marked: bool) -> Result<Option<i64>, sqlx::Error> {
        let mut tx = self.begin_write().await?;
        let go = if marked { still_pruning(&mut tx, id).await? } else { mark_pruned(&mut tx, id, unused_since).await? };
        if !go {
            return Ok(None); // dropped: rolled back
        }
        // As many of the first rows as hold the part at the size of the first one (reading the first
        // PRUNE_IMPACTS_PER_TX rows, as many as the part could need, read the whole table of a
        // 200 000-impact evaluation in batches of 50 at every part: 22 ms a part on SQLite).
        let ranges = "SELECT first_sample, end_sample FROM impact_batches WHERE evaluation_id = $1 ORDER BY first_sample LIMIT $2";
        let first = sqlx::query(ranges).bind(id).bind(1_i64).fetch_optional(&mut *tx).await?;
        let rows_wanted = match &first {
            Some(r) => PRUNE_IMPACTS_PER_TX / (r.try_get::<i64, _>("end_sample")? - r.try_get::<i64, _>("first_sample")?).max(1) + 1,
            None => 0,
        };
        let rows = sqlx::query(ranges).bind(id).bind(rows_wanted).fetch_all(&mut *tx).await?;
        let (mut n, mut last) = (0, None);
        for r in &rows {
            let (first, end): (i64, i64) = (r.try_get("first_sample")?, r.try_get("end_sample")?);
            if last.is_some() && n + end - first > PRUNE_IMPACTS_PER_TX {
                break;
            }
            n += end - first;
            last = Some(first);
        }
        if let Some(last) = last {
            sqlx::query("DELETE FROM impact_batches WHERE evaluation_id = $1 AND first_sample <= $2")
                .bind(id)
                .bind(last)
                .execute(&mut *tx)
                .await?;
        }
        tx.commit().await?;
        Ok(Some(n))
    }
}

/// Evaluation `e` is past its days: unused since `$1`, no job open, and no goal referring to it
/// unless it is marked already (a prune cut short finishes whatever refers to it since).
fn past_its_days() -> String {
    format!(
        "COALESCE(e.used_at, e.created_at) < $1 AND NOT {E_HAS_OPEN_JOB} AND (e.impacts_pruned_at IS NOT NULL OR NOT {GOAL_REFERS_TO_E})"
    )
}

/// Marks `id` pruned on `conn` (a write transaction) if it is past its days now; whether it is.
async fn mark_pruned(conn: &mut AnyConnection, id: i64, unused_since: &str) -> Result<bool, sqlx::Error> {
    let sql = sqlx::AssertSqlSafe(format!(
        "UPDATE evaluations SET impacts_pruned_at = COALESCE(impacts_pruned_at, $2)
         WHERE id = $3 AND id IN (SELECT e.id FROM evaluations e WHERE e.id = $3 AND {})",
        past_its_days()
    ));
    Ok(sqlx::query(sql).bind(unused_since).bind(super::now_iso()).bind(id).execute(conn).await?.rows_affected() == 1)
}

/// Whether `id`, marked, still has no open job (a submission between two parts stops the deletion:
/// its job was laid over the impacts missing then).
async fn still_pruning(conn: &mut AnyConnection, id: i64) -> Result<bool, sqlx::Error> {
    let sql = sqlx::AssertSqlSafe(format!(
        "SELECT COUNT(*) AS n FROM evaluations e WHERE e.id = $1 AND e.impacts_pruned_at IS NOT NULL AND NOT {E_HAS_OPEN_JOB}"
    ));
    Ok(sqlx::query(sql).bind(id).fetch_one(conn).await?.try_get::<i64, _>("n")? == 1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dispersion::surface::RunRole;
    use crate::store::batches::Committed;
    use crate::store::evaluations::{ImpactRow, NewEvaluation, Submitted};
    use crate::store::goals::{GoalCreated, NewSolution, Reason};

    /// When the evaluations a test ages were last used, and a bound between that and now.
    const LONG_AGO: &str = "2000-01-01T00:00:00.000Z";
    const SINCE: &str = "2010-01-01T00:00:00.000Z";

    fn new(key: &str, samples: i64) -> NewEvaluation<'_> {
        NewEvaluation { key, request_json: "{}", samples, batch_samples: None }
    }

    fn impact(i: i64) -> ImpactRow {
        ImpactRow { sample: i, range_m: 13_700.0 + i as f64 / 7.0, drift_m: -(i as f64) / 3.0, time_s: 48.0 }
    }

    fn summary(all: Vec<ImpactRow>) -> Result<String, String> {
        Ok(format!("{{\"n\": {}}}", all.len()))
    }

    /// Claims and commits every open batch (one claim each), committing at most `limit`.
    async fn fly(store: &Store, limit: usize) -> Vec<Committed> {
        let mut outcomes = Vec::new();
        while outcomes.len() < limit
            && let Some(b) = store.claim_batch("w", 0.0, 1e12).await.unwrap()
        {
            let rows: Vec<ImpactRow> = (b.first_sample..b.end_sample).map(impact).collect();
            outcomes.push(store.commit_batch(&b, "w", &rows, summary).await.unwrap());
        }
        outcomes
    }

    /// An evaluation submitted and flown whole; its id.
    async fn done(store: &Store, key: &str, samples: i64) -> i64 {
        let id = store.submit_evaluation(new(key, samples), 100).await.unwrap().unwrap().evaluation_id();
        assert_eq!(fly(store, usize::MAX).await.last(), Some(&Committed::Finished), "{key}");
        id
    }

    async fn impacts(store: &Store, id: i64) -> Vec<ImpactRow> {
        store.impacts(id).await.unwrap()
    }

    /// Makes evaluations unused since long ago.
    async fn age(store: &Store, ids: &[i64]) {
        for id in ids {
            sqlx::query("UPDATE evaluations SET used_at = $1 WHERE id = $2").bind(LONG_AGO).bind(id).execute(&store.pool).await.unwrap();
        }
    }

    /// What goes and what stays: of six evaluations unused for long, the run of a goal's surface,
    /// the confirming run of a goal's latest version and one whose job is open keep their impacts,
    /// and so does one used recently; the confirming run of an older version and one nothing
    /// refers to lose theirs, their results kept. A dry run counts the same and drops nothing; a
    /// resubmission flies the dropped impacts again, the same ones, and clears the mark.
    #[tokio::test]
    async fn a_prune_keeps_what_goals_refer_to_the_recent_and_the_running() {
        let store = crate::store::test_store("retention", "policy").await.with_batch_samples(40);
        let table = store.create_cost_table("t", "{}").await.unwrap();
        let surface = store.ensure_surface("s", "{}", None, &[(RunRole::Baseline, new("run", 100))], 100).await.unwrap().unwrap();
        let run = store.evaluation_by_key("run").await.unwrap().unwrap().id;
        fly(&store, usize::MAX).await;
        let GoalCreated::New(goal) = store.create_goal("g", table.id, &[surface], "{}", None).await.unwrap() else { panic!("a goal") };
        let solution =
            |v| NewSolution { reason: Reason::Created, cost_table_version: v, solution_json: "{}", changes_json: "{}", round: 0 };
        store.commit_solution(goal.id, &solution(1), new("old-confirm", 80), None, 100).await.unwrap();
        let old_confirm = store.evaluation_by_key("old-confirm").await.unwrap().unwrap().id;
        fly(&store, usize::MAX).await;
        store.add_cost_table_version(table.id, "{\"v\":2}", None).await.unwrap();
        store.commit_solution(goal.id, &solution(2), new("confirm", 80), None, 100).await.unwrap();
        let confirm = store.evaluation_by_key("confirm").await.unwrap().unwrap().id;
        fly(&store, usize::MAX).await;
        let unused = done(&store, "unused", 120).await;
        let recent = done(&store, "recent", 60).await;
        // Open: one batch of three committed.
        let open = store.submit_evaluation(new("open", 120), 100).await.unwrap().unwrap().evaluation_id();
        assert_eq!(fly(&store, 1).await, [Committed::Stored]);
        age(&store, &[run, old_confirm, confirm, unused, open]).await;
        let before = store.evaluation(unused).await.unwrap().unwrap();

        let dry = store.prune_impacts(SINCE, true).await.unwrap();
        let expected = PruneReport {
            unused_since: dry.unused_since.clone(),
            dry_run: true,
            evaluations: vec![old_confirm, unused],
            impacts: 80 + 120,
            kept_for_goals: 2,
            kept_recent: 2,
        };
        assert_eq!(dry, expected);
        assert_eq!(impacts(&store, unused).await.len(), 120, "a dry run drops nothing");
        let report = store.prune_impacts(SINCE, false).await.unwrap();
        assert_eq!(report, PruneReport { dry_run: false, unused_since: report.unused_since.clone(), ..expected });
        for (id, left) in [(run, 100), (old_confirm, 0), (confirm, 80), (unused, 0), (recent, 60), (open, 40)] {
            assert_eq!(impacts(&store, id).await.len(), left, "evaluation {id}");
        }
        let pruned = store.evaluation(unused).await.unwrap().unwrap();
        assert_eq!(pruned.result_json, before.result_json, "the statistics stay");
        assert!(pruned.impacts_pruned_at.is_some());
        assert_eq!(store.prune_impacts(SINCE, false).await.unwrap().evaluations, Vec::<i64>::new(), "nothing left to drop");

        // The open job finishes with every impact; the dropped ones fly again when resubmitted.
        assert_eq!(fly(&store, usize::MAX).await.last(), Some(&Committed::Finished));
        assert_eq!(impacts(&store, open).await.len(), 120);
        let Some(Submitted::Pending { job, .. }) = store.submit_evaluation(new("unused", 120), 100).await.unwrap() else {
            panic!("a pruned evaluation is flown again, not answered from its empty impacts")
        };
        assert_eq!((job.samples_done, job.samples_total), (0, 120));
        assert_eq!(fly(&store, usize::MAX).await.last(), Some(&Committed::Finished));
        let again = store.evaluation(unused).await.unwrap().unwrap();
        assert_eq!((again.result_json, again.impacts_pruned_at), (before.result_json, None));
        assert_eq!(impacts(&store, unused).await, (0..120).map(impact).collect::<Vec<_>>());
        assert!(matches!(store.submit_evaluation(new("unused", 120), 100).await.unwrap(), Some(Submitted::Done { .. })));
    }

    /// A submission between two parts of a prune stops it: the job is laid over the impacts gone
    /// by then, the rest stay, and the job ends with all of them. An evaluation used since the
    /// candidates were read is not marked at all.
    #[tokio::test]
    async fn a_submission_between_two_parts_stops_the_prune() {
        // Batch rows of 1000: a part is the first five.
        let store = crate::store::test_store("retention", "parts").await.with_batch_samples(1000);
        let samples = 2 * PRUNE_IMPACTS_PER_TX + 2000;
        let id = done(&store, "big", samples).await;
        age(&store, &[id]).await;
        assert_eq!(store.prune_part(id, SINCE, false).await.unwrap(), Some(PRUNE_IMPACTS_PER_TX));
        let Some(Submitted::Pending { job, .. }) = store.submit_evaluation(new("big", samples), 100).await.unwrap() else {
            panic!("marked: flown again")
        };
        assert_eq!(job.samples_done, samples - PRUNE_IMPACTS_PER_TX);
        assert_eq!(store.prune_part(id, SINCE, true).await.unwrap(), None, "a job is open: the deletion stops");
        assert_eq!(impacts(&store, id).await.len() as i64, samples - PRUNE_IMPACTS_PER_TX);
        let flown = fly(&store, usize::MAX).await;
        assert_eq!((flown.len(), flown.last()), (5, Some(&Committed::Finished)), "the 5000 missing, in batches of 1000");
        assert_eq!(impacts(&store, id).await, (0..samples).map(impact).collect::<Vec<_>>());
        assert_eq!(store.evaluation(id).await.unwrap().unwrap().impacts_pruned_at, None);
        // Used (just now, by that submission): not past its days any more.
        assert_eq!(store.prune_part(id, SINCE, false).await.unwrap(), None);
        assert_eq!(store.prune_impacts(SINCE, false).await.unwrap().impacts, 0);
    }
}
