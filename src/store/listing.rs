//! Pages of each resource list, by keyset: the rows after (or before) the last id a client saw, so
//! a page never skips or repeats a row when rows are added between pages (an offset would).
//!
//! Each page is one query that reads its rows with everything their list item shows (an
//! evaluation's newest job, a goal's latest solution, a surface's run counts). Before, a page read
//! its ids and then each row again by id: 51 queries for a page of 50, which under a mixed load
//! queued behind the writers for a pooled connection 51 times (issue 25 measured `GET /api/jobs`
//! at 10 requests/s, p99 5.0 s, with 180 connections of reads and writes).

use sqlx::Row;
use sqlx::any::AnyRow;

use super::Store;
use super::cost_tables::CostTableRow;
use super::evaluations::EvaluationRow;
use super::goals::{GoalRow, SolutionRow};
use super::jobs::{JobRow, JobState};
use super::rockets::RocketRow;
use super::surfaces::SurfaceRow;

/// What to list, with its filter.
#[derive(Debug, Clone, Copy)]
pub enum Listing {
    Rockets,
    CostTables,
    MeasurementSets,
    Evaluations,
    Surfaces,
    Goals {
        cost_table_id: Option<i64>,
    },
    /// Newest first (the others oldest first, as their lists always were).
    Jobs {
        state: Option<JobState>,
    },
}

impl Listing {
    /// The table listed (also what a page cursor names, see `service::pages`).
    pub fn table(self) -> &'static str {
        match self {
            Listing::Rockets => "rockets",
            Listing::CostTables => "cost_tables",
            Listing::MeasurementSets => "measurement_sets",
            Listing::Evaluations => "evaluations",
            Listing::Surfaces => "surfaces",
            Listing::Goals { .. } => "goals",
            Listing::Jobs { .. } => "jobs",
        }
    }

    pub fn newest_first(self) -> bool {
        matches!(self, Listing::Jobs { .. })
    }
}

/// Where a page starts and how many rows it reads.
#[derive(Debug, Clone, Copy)]
pub struct PageAt {
    /// The last id of the page before, none for the first page.
    pub after: Option<i64>,
    pub limit: i64,
}

/// How many of a surface's runs there are and how many have a result.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunCounts {
    pub done: i64,
    pub total: i64,
}

/// `columns` ("a, b") of table alias `alias`, each named with `prefix` ("x.a AS p_a, x.b AS p_b"),
/// for a join whose tables have columns of the same names; the rows' `*_prefixed` readers take
/// them back. With no prefix, the columns keep their names.
fn columns_as(columns: &str, alias: &str, prefix: &str) -> String {
    columns.split(", ").map(|c| format!("{alias}.{c} AS {prefix}{c}")).collect::<Vec<_>>().join(", ")
}

impl Store {
    /// Runs a page's query: `select` (rows of table alias `alias`), the keyset (`$1` the id after,
    /// `$2` the limit) and the list's filter (a condition on `$3` and its value). Every piece of the
    /// text is a constant of this module or of the rows' own modules; the values are bound.
    async fn page(
        &self,
        select: &str,
        alias: &str,
        listing: Listing,
        filter: Option<(&str, Filter<'_>)>,
        at: PageAt,
    ) -> Result<Vec<AnyRow>, sqlx::Error> {
        let (op, order) = if listing.newest_first() { ("<", "DESC") } else { (">", "ASC") };
        let condition = filter.as_ref().map_or("", |(c, _)| c);
        let sql = sqlx::AssertSqlSafe(format!(
            "{select} WHERE ($1 IS NULL OR {alias}.id {op} $1) {condition} ORDER BY {alias}.id {order} LIMIT $2"
        ));
        let q = sqlx::query(sql).bind(at.after).bind(at.limit);
        let q = match filter {
            None => q,
            Some((_, Filter::Id(v))) => q.bind(v),
            Some((_, Filter::Text(v))) => q.bind(v),
        };
        q.fetch_all(&self.pool).await
    }

    pub async fn list_rockets(&self, at: PageAt) -> Result<Vec<RocketRow>, sqlx::Error> {
        let rows = self.page("SELECT r.id, r.name, r.design_json, r.created_at FROM rockets r", "r", Listing::Rockets, None, at).await?;
        Ok(rows.into_iter().map(super::rockets::row).collect())
    }

    /// Each table with its latest version.
    pub async fn list_cost_tables(&self, at: PageAt) -> Result<Vec<CostTableRow>, sqlx::Error> {
        let select = "SELECT t.id, t.name, v.version, v.table_json, v.created_at FROM cost_tables t
             JOIN cost_table_versions v ON v.cost_table_id = t.id
              AND v.version = (SELECT MAX(w.version) FROM cost_table_versions w WHERE w.cost_table_id = t.id)";
        let rows = self.page(select, "t", Listing::CostTables, None, at).await?;
        Ok(rows.into_iter().map(super::cost_tables::row).collect())
    }

    /// Each measurement set with its latest version.
    pub async fn list_measurement_sets(&self, at: PageAt) -> Result<Vec<super::measurements::MeasurementSetRow>, sqlx::Error> {
        let select = format!(
            "{} AND v.version = (SELECT MAX(w.version) FROM measurement_set_versions w WHERE w.measurement_set_id = m.id)",
            super::measurements::SELECT
        );
        let rows = self.page(&select, "m", Listing::MeasurementSets, None, at).await?;
        Ok(rows.into_iter().map(super::measurements::row).collect())
    }

    /// Each evaluation with its newest job.
    pub async fn list_evaluations(&self, at: PageAt) -> Result<Vec<(EvaluationRow, Option<JobRow>)>, sqlx::Error> {
        let select = format!(
            "SELECT {}, {} FROM evaluations e
             LEFT JOIN jobs j ON j.id = (SELECT MAX(k.id) FROM jobs k WHERE k.evaluation_id = e.id)",
            super::evaluations::columns("e"),
            columns_as(super::jobs::COLUMNS, "j", "j_")
        );
        let rows = self.page(&select, "e", Listing::Evaluations, None, at).await?;
        rows.into_iter()
            .map(|r| {
                let job = match r.try_get::<Option<i64>, _>("j_id")? {
                    Some(_) => Some(super::jobs::row_prefixed(&r, "j_")?),
                    None => None,
                };
                Ok((super::evaluations::row(r)?, job))
            })
            .collect()
    }

    /// Each surface with the counts of its runs.
    pub async fn list_surfaces(&self, at: PageAt) -> Result<Vec<(SurfaceRow, RunCounts)>, sqlx::Error> {
        let select = "SELECT s.id, s.request_json, s.result_json, s.linear_json, s.created_at,
             (SELECT COUNT(*) FROM surface_runs r WHERE r.surface_id = s.id) AS runs_total,
             (SELECT COUNT(*) FROM surface_runs r JOIN evaluations e ON e.id = r.evaluation_id
               WHERE r.surface_id = s.id AND e.result_json IS NOT NULL) AS runs_done
             FROM surfaces s";
        let rows = self.page(select, "s", Listing::Surfaces, None, at).await?;
        rows.into_iter()
            .map(|r| {
                let counts = RunCounts { done: r.try_get("runs_done")?, total: r.try_get("runs_total")? };
                Ok((super::surfaces::row(r)?, counts))
            })
            .collect()
    }

    /// Each goal (of one cost table, when given) with its latest solution.
    pub async fn list_goals(&self, cost_table_id: Option<i64>, at: PageAt) -> Result<Vec<(GoalRow, Option<SolutionRow>)>, sqlx::Error> {
        let select = format!(
            "SELECT {}, {} FROM goals g
             LEFT JOIN solutions s ON s.goal_id = g.id AND s.version = (SELECT MAX(v.version) FROM solutions v WHERE v.goal_id = g.id)",
            columns_as(super::goals::GOAL_COLUMNS, "g", ""),
            columns_as(super::goals::SOLUTION_COLUMNS, "s", "s_")
        );
        let filter = ("AND ($3 IS NULL OR g.cost_table_id = $3)", Filter::Id(cost_table_id));
        let rows = self.page(&select, "g", Listing::Goals { cost_table_id }, Some(filter), at).await?;
        rows.into_iter()
            .map(|r| {
                let latest = match r.try_get::<Option<i64>, _>("s_version")? {
                    Some(_) => Some(super::goals::solution_prefixed(&r, "s_")?),
                    None => None,
                };
                Ok((super::goals::goal(r)?, latest))
            })
            .collect()
    }

    /// The jobs (of one state, when given), newest first.
    pub async fn list_jobs(&self, state: Option<JobState>, at: PageAt) -> Result<Vec<JobRow>, sqlx::Error> {
        let select = format!("SELECT {} FROM jobs j", columns_as(super::jobs::COLUMNS, "j", ""));
        let filter = ("AND ($3 IS NULL OR j.state = $3)", Filter::Text(state.map(JobState::as_str)));
        let rows = self.page(&select, "j", Listing::Jobs { state }, Some(filter), at).await?;
        rows.into_iter().map(super::jobs::row).collect()
    }
}

/// The value of a list's filter (`$3`).
enum Filter<'a> {
    Id(Option<i64>),
    Text(Option<&'a str>),
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dispersion::surface::RunRole;
    use crate::store::evaluations::{NewEvaluation, Submitted};
    use crate::store::goals::{Committed, GoalCreated, NewSolution, Reason};

    /// Every page of `list` (pages of `limit`), concatenated.
    async fn all<T, F, Fut>(limit: i64, list: F, id: impl Fn(&T) -> i64) -> Vec<T>
    where
        F: Fn(PageAt) -> Fut,
        Fut: std::future::Future<Output = Result<Vec<T>, sqlx::Error>>,
    {
        let (mut out, mut after) = (Vec::new(), None);
        loop {
            let page = list(PageAt { after, limit }).await.unwrap();
            assert!(page.len() as i64 <= limit);
            let full = page.len() as i64 == limit;
            after = page.last().map(&id);
            out.extend(page);
            if !full {
                return out;
            }
        }
    }

    /// Debug text, for rows that do not implement PartialEq.
    fn text<T: std::fmt::Debug>(v: &T) -> String {
        format!("{v:?}")
    }

    #[tokio::test]
    async fn each_list_reads_in_one_query_what_the_reads_by_id_read() {
        let store = crate::store::test_store("listing", "one-query").await;
        for i in 0..3 {
            store.insert_rocket(&format!("r{i}"), "{}", &format!("hash-{i}")).await.unwrap();
        }
        // Tables with several versions: the list shows the latest, as a read by id does.
        let t1 = store.create_cost_table("t1", "{\"v\":1}").await.unwrap();
        let t2 = store.create_cost_table("t2", "{\"v\":1}").await.unwrap();
        for v in 2..=3 {
            store.add_cost_table_version(t1.id, &format!("{{\"v\":{v}}}"), None).await.unwrap();
        }
        // An evaluation with two jobs (the first cancelled, then resubmitted) shows the newer.
        let eval = |key: &'static str| NewEvaluation { key, request_json: "{}", samples: 10, batch_samples: None };
        let Some(Submitted::Pending { job: first, .. }) = store.submit_evaluation(eval("e1"), 100).await.unwrap() else { panic!("queued") };
        store.cancel_job(first.id).await.unwrap();
        store.submit_evaluation(eval("e1"), 100).await.unwrap();
        for key in ["e2", "e3", "e4"] {
            store.submit_evaluation(eval(key), 100).await.unwrap();
        }
        // A surface with one run of two done, and one with none.
        let runs = [(RunRole::Baseline, eval("s1-base")), (RunRole::Single("x".into()), eval("s1-x"))];
        let s1 = store.ensure_surface("s1", "{}", None, &runs, 100).await.unwrap().unwrap();
        let s2 = store.ensure_surface("s2", "{}", None, &[], 100).await.unwrap().unwrap();
        let done = store.evaluation_by_key("s1-base").await.unwrap().unwrap().id;
        sqlx::query("UPDATE evaluations SET result_json = '{}' WHERE id = $1").bind(done).execute(&store.pool).await.unwrap();
        // Goals with no solution, one, and two versions, on two tables.
        let goal = |name: &'static str, table: i64, surface: i64| {
            let store = &store;
            async move {
                match store.create_goal(name, table, &[surface], "{}", None).await.unwrap() {
                    GoalCreated::New(g) => g,
                    other => panic!("a new goal, not {other:?}"),
                }
            }
        };
        let g1 = goal("g1", t1.id, s1).await;
        let g2 = goal("g2", t2.id, s2).await;
        goal("g3", t1.id, s2).await;
        // g1 gets one version (on t1's version 3), g2 two (on t2's version 1), g3 none.
        for (g, table_version, versions) in [(g1.id, 3, 1), (g2.id, 1, 2)] {
            let d = store.duty(g).await.unwrap();
            for round in 0..versions {
                let reason = if round == 0 { Reason::Created } else { Reason::ConfirmationMissed };
                let new = NewSolution { reason, cost_table_version: table_version, solution_json: "{}", changes_json: "{}", round };
                let confirm = eval(if round == 0 { "c" } else { "c2" });
                let committed = store.commit_solution(g, &new, confirm, if round == 0 { d } else { None }, 100).await.unwrap();
                assert!(matches!(committed, Committed::Added(_)), "{committed:?}");
            }
        }
        for limit in [1, 2, 100] {
            let rockets = all(limit, |at| store.list_rockets(at), |r| r.id).await;
            assert_eq!(rockets.len(), 3);
            for r in &rockets {
                assert_eq!(text(r), text(&store.rocket(r.id).await.unwrap().unwrap()));
            }
            let tables = all(limit, |at| store.list_cost_tables(at), |t| t.id).await;
            assert_eq!(tables.iter().map(|t| (t.id, t.version)).collect::<Vec<_>>(), [(t1.id, 3), (t2.id, 1)]);
            for t in &tables {
                assert_eq!(text(t), text(&store.cost_table(t.id).await.unwrap().unwrap()));
            }
            let evaluations = all(limit, |at| store.list_evaluations(at), |(e, _)| e.id).await;
            assert!(evaluations.len() >= 7, "four evaluations, two surface runs and the confirming runs");
            for (e, job) in &evaluations {
                assert_eq!(text(e), text(&store.evaluation(e.id).await.unwrap().unwrap()));
                assert_eq!(text(job), text(&store.job_of_evaluation(e.id).await.unwrap()));
            }
            assert!(
                evaluations.iter().any(|(_, j)| j.as_ref().is_some_and(|j| j.id != first.id && j.evaluation_id == first.evaluation_id))
            );
            let surfaces = all(limit, |at| store.list_surfaces(at), |(s, _)| s.id).await;
            assert_eq!(
                surfaces.iter().map(|(s, c)| (s.id, *c)).collect::<Vec<_>>(),
                [(s1, RunCounts { done: 1, total: 2 }), (s2, RunCounts { done: 0, total: 0 })]
            );
            for (s, _) in &surfaces {
                assert_eq!(text(s), text(&store.surface(s.id).await.unwrap().unwrap()));
            }
            for filter in [None, Some(t1.id), Some(t2.id)] {
                let goals = all(limit, |at| store.list_goals(filter, at), |(g, _)| g.id).await;
                assert_eq!(
                    goals.len(),
                    match filter {
                        None => 3,
                        Some(t) if t == t1.id => 2,
                        _ => 1,
                    }
                );
                for (g, latest) in &goals {
                    assert_eq!(text(g), text(&store.goal(g.id).await.unwrap().unwrap()));
                    assert_eq!(text(latest), text(&store.latest_solution(g.id).await.unwrap()));
                }
            }
            let g2_latest = store.latest_solution(g2.id).await.unwrap().unwrap();
            assert_eq!(g2_latest.version, 2, "the second version is the latest");
            for state in [None, Some(JobState::Queued), Some(JobState::Cancelled), Some(JobState::Done)] {
                let jobs = all(limit, |at| store.list_jobs(state, at), |j| j.id).await;
                assert!(jobs.windows(2).all(|w| w[0].id > w[1].id), "newest first");
                assert!(jobs.iter().all(|j| state.is_none_or(|s| j.state == s)));
                for j in &jobs {
                    assert_eq!(text(j), text(&store.job(j.id).await.unwrap().unwrap()));
                }
                if state == Some(JobState::Cancelled) {
                    assert_eq!(jobs.iter().map(|j| j.id).collect::<Vec<_>>(), [first.id]);
                }
            }
        }
    }
}
