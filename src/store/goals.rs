//! Optimisation goals, the versions of their solutions, and the duties to solve them again.
//!
//! A solution version is added only by [`Store::commit_solution`], which checks in its own write
//! transaction that the inputs it was solved on are still the latest and that no version was
//! solved on them already. So one change of inputs gives one version however many solvers race
//! (a PUT, a reader, the nightly pass, another process), and a solver that read an older table
//! version can never write after one that read a newer.

use std::fmt;
use std::str::FromStr;

use serde::Serialize;
use sqlx::{AnyConnection, Row};

use super::Store;
use super::evaluations::{NewEvaluation, QueueBudget, submit_if_room, submit_on};

/// Why a goal was solved (again). The strings are the `solutions.reason` column's.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Reason {
    Created,
    CostTableChanged,
    Nightly,
    Reoptimize,
    /// A version: the confirming run of the version before showed the target missed.
    ConfirmationMissed,
    /// A duty: a confirming run finished (whether it calls for a round is decided on solving).
    Confirmation,
}

impl Reason {
    pub fn as_str(self) -> &'static str {
        match self {
            Reason::Created => "created",
            Reason::CostTableChanged => "cost_table_changed",
            Reason::Nightly => "nightly",
            Reason::Reoptimize => "reoptimize",
            Reason::ConfirmationMissed => "confirmation_missed",
            Reason::Confirmation => "confirmation",
        }
    }
}

impl fmt::Display for Reason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for Reason {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        [Reason::Created, Reason::CostTableChanged, Reason::Nightly, Reason::Reoptimize, Reason::ConfirmationMissed, Reason::Confirmation]
            .into_iter()
            .find(|r| r.as_str() == s)
            .ok_or_else(|| format!("unknown solve reason {s:?}"))
    }
}

#[derive(Debug, Clone)]
pub struct GoalRow {
    pub id: i64,
    pub name: String,
    pub cost_table_id: i64,
    pub surface_id: i64,
    pub request_json: String,
    pub created_at: String,
}

#[derive(Debug, Clone)]
pub struct SolutionRow {
    pub goal_id: i64,
    pub version: i64,
    pub reason: Reason,
    pub cost_table_version: i64,
    pub solution_json: String,
    pub changes_json: String,
    pub confirm_evaluation_id: Option<i64>,
    pub created_at: String,
    /// 0 for a solve on new inputs, then 1, 2, … for each correction by a confirming run.
    pub round: i64,
}

/// A pending duty to solve a goal; `seq` counts the changes it stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Duty {
    pub goal_id: i64,
    pub reason: Reason,
    pub seq: i64,
}

/// A solution to add, with the inputs it was solved on.
pub struct NewSolution<'a> {
    pub reason: Reason,
    pub cost_table_version: i64,
    pub solution_json: &'a str,
    pub changes_json: &'a str,
    /// See [`SolutionRow::round`].
    pub round: i64,
}

/// What [`Store::commit_solution`] did.
#[derive(Debug, Clone)]
pub enum Committed {
    /// A new version.
    Added(SolutionRow),
    /// A version on these inputs (or newer ones) exists already: nothing was added.
    Unchanged,
    /// The cost table has a newer version than the one solved: nothing was added; solve again.
    Stale,
}

fn parse<T: FromStr<Err = String>>(text: String) -> Result<T, sqlx::Error> {
    text.parse().map_err(|e: String| sqlx::Error::Decode(e.into()))
}

pub(super) fn goal(r: sqlx::any::AnyRow) -> Result<GoalRow, sqlx::Error> {
    Ok(GoalRow {
        id: r.try_get("id")?,
        name: r.try_get("name")?,
        cost_table_id: r.try_get("cost_table_id")?,
        surface_id: r.try_get("surface_id")?,
        request_json: r.try_get("request_json")?,
        created_at: r.try_get("created_at")?,
    })
}

fn solution(r: sqlx::any::AnyRow) -> Result<SolutionRow, sqlx::Error> {
    solution_prefixed(&r, "")
}

/// A solution from columns named `prefix` + its column names.
pub(super) fn solution_prefixed(r: &sqlx::any::AnyRow, prefix: &str) -> Result<SolutionRow, sqlx::Error> {
    let c = |name: &str| format!("{prefix}{name}");
    Ok(SolutionRow {
        goal_id: r.try_get(c("goal_id").as_str())?,
        version: r.try_get(c("version").as_str())?,
        reason: parse(r.try_get(c("reason").as_str())?)?,
        cost_table_version: r.try_get(c("cost_table_version").as_str())?,
        solution_json: r.try_get(c("solution_json").as_str())?,
        changes_json: r.try_get(c("changes_json").as_str())?,
        confirm_evaluation_id: r.try_get(c("confirm_evaluation_id").as_str())?,
        created_at: r.try_get(c("created_at").as_str())?,
        round: r.try_get(c("round").as_str())?,
    })
}

fn duty(r: sqlx::any::AnyRow) -> Result<Duty, sqlx::Error> {
    Ok(Duty { goal_id: r.try_get("goal_id")?, reason: parse(r.try_get("reason")?)?, seq: r.try_get("seq")? })
}

pub(super) const GOAL_COLUMNS: &str = "id, name, cost_table_id, surface_id, request_json, created_at";
pub(super) const SOLUTION_COLUMNS: &str =
    "goal_id, version, reason, cost_table_version, solution_json, changes_json, confirm_evaluation_id, created_at, round";

/// Records the duty to solve `goal_id` on `conn`, or bumps the pending one (which keeps its first
/// reason: the change that made the goal stale first).
async fn add_duty_on(conn: &mut AnyConnection, goal_id: i64, reason: Reason) -> Result<(), sqlx::Error> {
    sqlx::query("INSERT INTO goal_duties (goal_id, reason) VALUES ($1, $2) ON CONFLICT (goal_id) DO UPDATE SET seq = goal_duties.seq + 1")
        .bind(goal_id)
        .bind(reason.as_str())
        .execute(conn)
        .await?;
    Ok(())
}

/// Deletes the duty of `goal_id` if it still stands for the changes counted by `seq`.
async fn discharge_on(conn: &mut AnyConnection, goal_id: i64, seq: i64) -> Result<(), sqlx::Error> {
    sqlx::query("DELETE FROM goal_duties WHERE goal_id = $1 AND seq = $2").bind(goal_id).bind(seq).execute(conn).await?;
    Ok(())
}

/// What [`Store::create_goal`] did.
#[derive(Debug)]
pub enum GoalCreated {
    New(GoalRow),
    /// The idempotency key came with the same request before: the goal it made.
    Replayed(GoalRow),
    /// The idempotency key came with another request before: nothing was written.
    KeyReused,
}

impl Store {
    /// A new goal and its duty to be solved, in one transaction.
    /// Creates a goal on its surfaces (`surface_ids`, the first its own) with the duty to solve it; with an idempotency key (the key, the request's
    /// hash), the key is looked up and written in the same write transaction, so two POSTs with
    /// one key make one goal whatever their timing.
    pub async fn create_goal(
        &self,
        name: &str,
        cost_table_id: i64,
        surface_ids: &[i64],
        request_json: &str,
        idempotency: Option<(&str, &str)>,
    ) -> Result<GoalCreated, sqlx::Error> {
        let surface_id = *surface_ids.first().ok_or_else(|| sqlx::Error::Protocol("a goal needs a surface".into()))?;
        let mut tx = self.begin_write().await?;
        if let Some((key, hash)) = idempotency
            && let Some(found) =
                sqlx::query("SELECT request_hash, goal_id FROM idempotency_keys WHERE key = $1").bind(key).fetch_optional(&mut *tx).await?
        {
            if found.try_get::<String, _>("request_hash")? != hash {
                return Ok(GoalCreated::KeyReused);
            }
            let sql = sqlx::AssertSqlSafe(format!("SELECT {GOAL_COLUMNS} FROM goals WHERE id = $1"));
            let id: i64 = found.try_get("goal_id")?;
            return Ok(GoalCreated::Replayed(goal(sqlx::query(sql).bind(id).fetch_one(&mut *tx).await?)?));
        }
        let sql = sqlx::AssertSqlSafe(format!(
            "INSERT INTO goals (name, cost_table_id, surface_id, request_json) VALUES ($1, $2, $3, $4) RETURNING {GOAL_COLUMNS}"
        ));
        let row = goal(sqlx::query(sql).bind(name).bind(cost_table_id).bind(surface_id).bind(request_json).fetch_one(&mut *tx).await?)?;
        // Every surface it is solved on (a sheet's conditions'), so that the last run of any of
        // them gives it the duty to be solved, and retention keeps their runs.
        for s in surface_ids {
            sqlx::query("INSERT INTO goal_surfaces (goal_id, surface_id) VALUES ($1, $2) ON CONFLICT DO NOTHING")
                .bind(row.id)
                .bind(s)
                .execute(&mut *tx)
                .await?;
        }
        add_duty_on(&mut tx, row.id, Reason::Created).await?;
        if let Some((key, hash)) = idempotency {
            sqlx::query("INSERT INTO idempotency_keys (key, request_hash, goal_id) VALUES ($1, $2, $3)")
                .bind(key)
                .bind(hash)
                .bind(row.id)
                .execute(&mut *tx)
                .await?;
        }
        tx.commit().await?;
        Ok(GoalCreated::New(row))
    }

    pub async fn goal(&self, id: i64) -> Result<Option<GoalRow>, sqlx::Error> {
        let sql = sqlx::AssertSqlSafe(format!("SELECT {GOAL_COLUMNS} FROM goals WHERE id = $1"));
        sqlx::query(sql).bind(id).fetch_optional(&self.pool).await?.map(goal).transpose()
    }

    pub async fn goals(&self) -> Result<Vec<GoalRow>, sqlx::Error> {
        let sql = sqlx::AssertSqlSafe(format!("SELECT {GOAL_COLUMNS} FROM goals ORDER BY id"));
        sqlx::query(sql).fetch_all(&self.pool).await?.into_iter().map(goal).collect()
    }

    pub async fn goals_of_cost_table(&self, cost_table_id: i64) -> Result<Vec<GoalRow>, sqlx::Error> {
        let sql = sqlx::AssertSqlSafe(format!("SELECT {GOAL_COLUMNS} FROM goals WHERE cost_table_id = $1 ORDER BY id"));
        sqlx::query(sql).bind(cost_table_id).fetch_all(&self.pool).await?.into_iter().map(goal).collect()
    }

    /// Records the duty to solve `goal_id` (or bumps the pending one).
    pub async fn add_duty(&self, goal_id: i64, reason: Reason) -> Result<(), sqlx::Error> {
        let mut tx = self.begin_write().await?;
        add_duty_on(&mut tx, goal_id, reason).await?;
        tx.commit().await
    }

    /// The pending duty of a goal.
    pub async fn duty(&self, goal_id: i64) -> Result<Option<Duty>, sqlx::Error> {
        sqlx::query("SELECT goal_id, reason, seq FROM goal_duties WHERE goal_id = $1")
            .bind(goal_id)
            .fetch_optional(&self.pool)
            .await?
            .map(duty)
            .transpose()
    }

    /// Every pending duty, oldest goal first.
    pub async fn duties(&self) -> Result<Vec<Duty>, sqlx::Error> {
        sqlx::query("SELECT goal_id, reason, seq FROM goal_duties ORDER BY goal_id")
            .fetch_all(&self.pool)
            .await?
            .into_iter()
            .map(duty)
            .collect()
    }

    /// Deletes a duty that needs no solve (its goal is current, or waits for its surface), if no
    /// change came after it was read.
    pub async fn discharge_duty(&self, d: Duty) -> Result<(), sqlx::Error> {
        let mut tx = self.begin_write().await?;
        discharge_on(&mut tx, d.goal_id, d.seq).await?;
        tx.commit().await
    }

    /// Adds the next version of a goal's solution, if its inputs are still current and new, with its
    /// confirming evaluation submitted in the same transaction (none when the queue is full: it is
    /// submitted again when the solution is read), and discharges `duty`. See the module doc.
    pub async fn commit_solution(
        &self,
        goal_id: i64,
        new: &NewSolution<'_>,
        confirm: NewEvaluation<'_>,
        duty: Option<Duty>,
        max_queue: i64,
    ) -> Result<Committed, sqlx::Error> {
        let mut tx = self.begin_write().await?;
        let current: Option<i64> = sqlx::query(
            "SELECT MAX(v.version) AS v FROM cost_table_versions v JOIN goals g ON g.cost_table_id = v.cost_table_id WHERE g.id = $1",
        )
        .bind(goal_id)
        .fetch_one(&mut *tx)
        .await?
        .try_get("v")?;
        if current != Some(new.cost_table_version) {
            return Ok(Committed::Stale);
        }
        // Solved already on these inputs: a later table version, or this one at this round or later.
        // (A count, not EXISTS: a boolean column reads as an integer on SQLite and a bool on PostgreSQL.)
        let solved: i64 = sqlx::query(
            "SELECT COUNT(*) AS e FROM solutions WHERE goal_id = $1
             AND (cost_table_version > $2 OR (cost_table_version = $2 AND round >= $3))",
        )
        .bind(goal_id)
        .bind(new.cost_table_version)
        .bind(new.round)
        .fetch_one(&mut *tx)
        .await?
        .try_get("e")?;
        if solved > 0 {
            if let Some(d) = duty {
                discharge_on(&mut tx, d.goal_id, d.seq).await?;
            }
            tx.commit().await?;
            return Ok(Committed::Unchanged);
        }
        let mut budget = QueueBudget::load(self, &mut tx, max_queue).await?;
        let confirm_id = submit_if_room(&mut tx, confirm, &mut budget).await?;
        let sql = sqlx::AssertSqlSafe(format!(
            "INSERT INTO solutions (goal_id, version, reason, cost_table_version, solution_json, changes_json, confirm_evaluation_id, round)
             SELECT $1, COALESCE(MAX(version), 0) + 1, $2, $3, $4, $5, $6, $7 FROM solutions WHERE goal_id = $1
             RETURNING {SOLUTION_COLUMNS}"
        ));
        let added = solution(
            sqlx::query(sql)
                .bind(goal_id)
                .bind(new.reason.as_str())
                .bind(new.cost_table_version)
                .bind(new.solution_json)
                .bind(new.changes_json)
                .bind(confirm_id)
                .bind(new.round)
                .fetch_one(&mut *tx)
                .await?,
        )?;
        if let Some(d) = duty {
            discharge_on(&mut tx, d.goal_id, d.seq).await?;
        }
        // A confirming run that was done already (an identical one was cached) gets the duty its
        // finish would have written: to read its verdict (the next round, if it calls for one).
        if let Some(e) = confirm_id {
            let done: i64 = sqlx::query("SELECT COUNT(*) AS d FROM evaluations WHERE id = $1 AND result_json IS NOT NULL")
                .bind(e)
                .fetch_one(&mut *tx)
                .await?
                .try_get("d")?;
            if done > 0 {
                add_duty_on(&mut tx, goal_id, Reason::Confirmation).await?;
            }
        }
        tx.commit().await?;
        Ok(Committed::Added(added))
    }

    pub async fn latest_solution(&self, goal_id: i64) -> Result<Option<SolutionRow>, sqlx::Error> {
        let sql = sqlx::AssertSqlSafe(format!("SELECT {SOLUTION_COLUMNS} FROM solutions WHERE goal_id = $1 ORDER BY version DESC LIMIT 1"));
        sqlx::query(sql).bind(goal_id).fetch_optional(&self.pool).await?.map(solution).transpose()
    }

    /// Every version, oldest first.
    pub async fn solutions(&self, goal_id: i64) -> Result<Vec<SolutionRow>, sqlx::Error> {
        let sql = sqlx::AssertSqlSafe(format!("SELECT {SOLUTION_COLUMNS} FROM solutions WHERE goal_id = $1 ORDER BY version"));
        sqlx::query(sql).bind(goal_id).fetch_all(&self.pool).await?.into_iter().map(solution).collect()
    }

    /// The goals whose latest solution has no confirming run linked (the queue was full).
    pub async fn goals_awaiting_confirmation(&self) -> Result<Vec<i64>, sqlx::Error> {
        sqlx::query(
            "SELECT s.goal_id FROM solutions s WHERE s.confirm_evaluation_id IS NULL
               AND s.version = (SELECT MAX(version) FROM solutions WHERE goal_id = s.goal_id) ORDER BY s.goal_id",
        )
        .fetch_all(&self.pool)
        .await?
        .into_iter()
        .map(|r| r.try_get("goal_id"))
        .collect()
    }

    /// Submits the confirming evaluation of a solution that has none (its first submission found
    /// the queue full) and links it, in one transaction; the linked id (an earlier reader's, if one
    /// won), or `None` while the queue is still full.
    pub async fn confirm_solution(
        &self,
        goal_id: i64,
        version: i64,
        confirm: NewEvaluation<'_>,
        max_queue: i64,
    ) -> Result<Option<i64>, sqlx::Error> {
        let mut tx = self.begin_write().await?;
        let linked: Option<i64> = sqlx::query("SELECT confirm_evaluation_id FROM solutions WHERE goal_id = $1 AND version = $2")
            .bind(goal_id)
            .bind(version)
            .fetch_optional(&mut *tx)
            .await?
            .and_then(|r| r.try_get("confirm_evaluation_id").ok().flatten());
        if linked.is_some() {
            return Ok(linked);
        }
        let mut budget = QueueBudget::load(self, &mut tx, max_queue).await?;
        let Some(submitted) = submit_on(&mut tx, confirm, &mut budget).await? else {
            return Ok(None);
        };
        sqlx::query("UPDATE solutions SET confirm_evaluation_id = $3 WHERE goal_id = $1 AND version = $2")
            .bind(goal_id)
            .bind(version)
            .bind(submitted.evaluation_id())
            .execute(&mut *tx)
            .await?;
        tx.commit().await?;
        Ok(Some(submitted.evaluation_id()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    async fn store(name: &str) -> Store {
        crate::store::test_store("goals", name).await
    }

    fn confirm(key: &str) -> NewEvaluation<'_> {
        NewEvaluation { key, request_json: "{}", samples: 10, batch_samples: None }
    }

    fn new(reason: Reason, cost_table_version: i64) -> NewSolution<'static> {
        NewSolution { reason, cost_table_version, solution_json: "{}", changes_json: "{}", round: 0 }
    }

    fn created(c: GoalCreated) -> GoalRow {
        match c {
            GoalCreated::New(g) => g,
            other => panic!("a new goal, not {other:?}"),
        }
    }

    #[tokio::test]
    async fn an_idempotency_key_makes_one_goal_and_refuses_another_request() {
        let store = store("idempotency").await;
        let table = store.create_cost_table("t", "{}").await.unwrap();
        let surface = store.ensure_surface("k", "{}", None, &[], 10).await.unwrap().unwrap();
        let first = created(store.create_goal("g", table.id, &[surface], "{}", Some(("key-1", "hash-a"))).await.unwrap());
        let GoalCreated::Replayed(again) = store.create_goal("g", table.id, &[surface], "{}", Some(("key-1", "hash-a"))).await.unwrap()
        else {
            panic!("the same key and request find the goal")
        };
        assert_eq!(again.id, first.id);
        assert!(matches!(
            store.create_goal("g", table.id, &[surface], "{}", Some(("key-1", "hash-b"))).await.unwrap(),
            GoalCreated::KeyReused
        ));
        // Another key, or none, is another goal.
        let other = created(store.create_goal("g", table.id, &[surface], "{}", Some(("key-2", "hash-a"))).await.unwrap());
        let plain = created(store.create_goal("g", table.id, &[surface], "{}", None).await.unwrap());
        assert!(other.id != first.id && plain.id != other.id);
        assert_eq!(store.goals().await.unwrap().len(), 3);
    }

    #[tokio::test]
    async fn one_version_per_change_of_inputs_and_never_an_older_one() {
        let store = store("versions").await;
        let table = store.create_cost_table("t", "{}").await.unwrap();
        let surface = store.ensure_surface("k", "{}", None, &[], 10).await.unwrap().unwrap();
        let g = created(store.create_goal("g", table.id, &[surface], "{}", None).await.unwrap());
        let d = store.duty(g.id).await.unwrap().unwrap();
        assert_eq!(d.reason, Reason::Created);
        let Committed::Added(v1) = store.commit_solution(g.id, &new(Reason::Created, 1), confirm("a"), Some(d), 10).await.unwrap() else {
            panic!("the first solve adds a version")
        };
        assert_eq!((v1.version, v1.reason), (1, Reason::Created));
        assert!(v1.confirm_evaluation_id.is_some());
        assert_eq!(store.duty(g.id).await.unwrap(), None, "the duty is discharged with the version");
        // The same inputs again (a second reader, a re-solve of an unchanged goal): nothing.
        assert!(matches!(
            store.commit_solution(g.id, &new(Reason::Nightly, 1), confirm("a"), None, 10).await.unwrap(),
            Committed::Unchanged
        ));
        // A new table version: the duty is recorded with it; a solver on the old version is stale.
        let crate::store::cost_tables::VersionWrite::Written(v2) = store.add_cost_table_version(table.id, "{\"v\":2}", None).await.unwrap()
        else {
            panic!("a new table is a new version")
        };
        assert_eq!(v2.version, 2);
        let d = store.duty(g.id).await.unwrap().unwrap();
        assert_eq!(d.reason, Reason::CostTableChanged);
        assert!(matches!(
            store.commit_solution(g.id, &new(Reason::CostTableChanged, 1), confirm("a"), Some(d), 10).await.unwrap(),
            Committed::Stale
        ));
        // A change after the duty was read bumps it: discharging the old reading leaves it.
        store.add_duty(g.id, Reason::Nightly).await.unwrap();
        store.discharge_duty(d).await.unwrap();
        let bumped = store.duty(g.id).await.unwrap().unwrap();
        assert_eq!(bumped.seq, d.seq + 1);
        let Committed::Added(v) =
            store.commit_solution(g.id, &new(Reason::CostTableChanged, 2), confirm("b"), Some(bumped), 10).await.unwrap()
        else {
            panic!("the new version is solved")
        };
        assert_eq!((v.version, v.cost_table_version), (2, 2));
        assert_eq!(store.solutions(g.id).await.unwrap().len(), 2);
        assert_eq!(store.duties().await.unwrap(), vec![]);
    }

    #[tokio::test]
    async fn a_confirming_run_done_already_leaves_the_duty_to_read_its_verdict() {
        let store = store("cached-confirm").await;
        let table = store.create_cost_table("t", "{}").await.unwrap();
        let surface = store.ensure_surface("k", "{}", None, &[], 10).await.unwrap().unwrap();
        let g = created(store.create_goal("g", table.id, &[surface], "{}", None).await.unwrap());
        let d = store.duty(g.id).await.unwrap();
        let Committed::Added(v1) = store.commit_solution(g.id, &new(Reason::Created, 1), confirm("a"), d, 10).await.unwrap() else {
            panic!("the first solve adds a version")
        };
        assert_eq!(store.duty(g.id).await.unwrap(), None, "a run still to fly writes its duty when it finishes");
        // The run finishes; the next round's solve links the same run, done already.
        sqlx::query("UPDATE evaluations SET result_json = '{}' WHERE id = $1")
            .bind(v1.confirm_evaluation_id)
            .execute(&store.pool)
            .await
            .unwrap();
        let round = NewSolution { round: 1, ..new(Reason::ConfirmationMissed, 1) };
        let Committed::Added(v2) = store.commit_solution(g.id, &round, confirm("a"), None, 10).await.unwrap() else {
            panic!("a correction round adds a version")
        };
        assert_eq!(v2.confirm_evaluation_id, v1.confirm_evaluation_id);
        assert_eq!(store.duty(g.id).await.unwrap().map(|d| d.reason), Some(Reason::Confirmation), "its verdict is read by the duty pass");
    }

    #[tokio::test]
    async fn a_full_queue_leaves_the_confirmation_to_the_duty_pass() {
        let store = store("confirm").await;
        let table = store.create_cost_table("t", "{}").await.unwrap();
        let surface = store.ensure_surface("k", "{}", None, &[], 10).await.unwrap().unwrap();
        let g = created(store.create_goal("g", table.id, &[surface], "{}", None).await.unwrap());
        let Committed::Added(v1) = store.commit_solution(g.id, &new(Reason::Created, 1), confirm("a"), None, 0).await.unwrap() else {
            panic!("a solution is stored even when its confirmation cannot be queued")
        };
        assert_eq!(v1.confirm_evaluation_id, None);
        assert_eq!(store.confirm_solution(g.id, 1, confirm("a"), 0).await.unwrap(), None);
        let id = store.confirm_solution(g.id, 1, confirm("a"), 10).await.unwrap();
        assert!(id.is_some());
        assert_eq!(store.confirm_solution(g.id, 1, confirm("a"), 10).await.unwrap(), id, "linked once");
        assert_eq!(store.queue_depth().await.unwrap(), 1);
    }
}
