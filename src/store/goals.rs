//! Optimisation goals and the versions of their solutions.

use sqlx::Row;

use super::Store;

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
    pub reason: String,
    pub cost_table_version: i64,
    pub solution_json: String,
    pub changes_json: String,
    pub confirm_evaluation_id: Option<i64>,
    pub created_at: String,
}

/// A solution to add.
pub struct NewSolution<'a> {
    pub reason: &'a str,
    pub cost_table_version: i64,
    pub solution_json: &'a str,
    pub changes_json: &'a str,
    pub confirm_evaluation_id: Option<i64>,
}

fn goal(r: sqlx::sqlite::SqliteRow) -> GoalRow {
    GoalRow {
        id: r.get("id"),
        name: r.get("name"),
        cost_table_id: r.get("cost_table_id"),
        surface_id: r.get("surface_id"),
        request_json: r.get("request_json"),
        created_at: r.get("created_at"),
    }
}

fn solution(r: sqlx::sqlite::SqliteRow) -> SolutionRow {
    SolutionRow {
        goal_id: r.get("goal_id"),
        version: r.get("version"),
        reason: r.get("reason"),
        cost_table_version: r.get("cost_table_version"),
        solution_json: r.get("solution_json"),
        changes_json: r.get("changes_json"),
        confirm_evaluation_id: r.get("confirm_evaluation_id"),
        created_at: r.get("created_at"),
    }
}

const GOAL_COLUMNS: &str = "id, name, cost_table_id, surface_id, request_json, created_at";
const SOLUTION_COLUMNS: &str =
    "goal_id, version, reason, cost_table_version, solution_json, changes_json, confirm_evaluation_id, created_at";

impl Store {
    pub async fn create_goal(&self, name: &str, cost_table_id: i64, surface_id: i64, request_json: &str) -> Result<GoalRow, sqlx::Error> {
        let id: i64 = sqlx::query("INSERT INTO goals (name, cost_table_id, surface_id, request_json) VALUES ($1, $2, $3, $4) RETURNING id")
            .bind(name)
            .bind(cost_table_id)
            .bind(surface_id)
            .bind(request_json)
            .fetch_one(&self.pool)
            .await?
            .get("id");
        self.goal(id).await?.ok_or(sqlx::Error::RowNotFound)
    }

    pub async fn goal(&self, id: i64) -> Result<Option<GoalRow>, sqlx::Error> {
        let sql = sqlx::AssertSqlSafe(format!("SELECT {GOAL_COLUMNS} FROM goals WHERE id = $1"));
        Ok(sqlx::query(sql).bind(id).fetch_optional(&self.pool).await?.map(goal))
    }

    pub async fn goals(&self) -> Result<Vec<GoalRow>, sqlx::Error> {
        let sql = sqlx::AssertSqlSafe(format!("SELECT {GOAL_COLUMNS} FROM goals ORDER BY id"));
        Ok(sqlx::query(sql).fetch_all(&self.pool).await?.into_iter().map(goal).collect())
    }

    pub async fn goals_of_cost_table(&self, cost_table_id: i64) -> Result<Vec<GoalRow>, sqlx::Error> {
        let sql = sqlx::AssertSqlSafe(format!("SELECT {GOAL_COLUMNS} FROM goals WHERE cost_table_id = $1 ORDER BY id"));
        Ok(sqlx::query(sql).bind(cost_table_id).fetch_all(&self.pool).await?.into_iter().map(goal).collect())
    }

    /// Adds the next version of a goal's solution (the number is taken in the same statement, so
    /// two solvers cannot write the same version).
    pub async fn add_solution(&self, goal_id: i64, s: &NewSolution<'_>) -> Result<SolutionRow, sqlx::Error> {
        let version: i64 = sqlx::query(
            "INSERT INTO solutions (goal_id, version, reason, cost_table_version, solution_json, changes_json, confirm_evaluation_id)
             SELECT $1, COALESCE(MAX(version), 0) + 1, $2, $3, $4, $5, $6 FROM solutions WHERE goal_id = $1
             RETURNING version",
        )
        .bind(goal_id)
        .bind(s.reason)
        .bind(s.cost_table_version)
        .bind(s.solution_json)
        .bind(s.changes_json)
        .bind(s.confirm_evaluation_id)
        .fetch_one(&self.pool)
        .await?
        .get("version");
        let sql = sqlx::AssertSqlSafe(format!("SELECT {SOLUTION_COLUMNS} FROM solutions WHERE goal_id = $1 AND version = $2"));
        Ok(solution(sqlx::query(sql).bind(goal_id).bind(version).fetch_one(&self.pool).await?))
    }

    pub async fn latest_solution(&self, goal_id: i64) -> Result<Option<SolutionRow>, sqlx::Error> {
        let sql = sqlx::AssertSqlSafe(format!("SELECT {SOLUTION_COLUMNS} FROM solutions WHERE goal_id = $1 ORDER BY version DESC LIMIT 1"));
        Ok(sqlx::query(sql).bind(goal_id).fetch_optional(&self.pool).await?.map(solution))
    }

    /// Every version, oldest first.
    pub async fn solutions(&self, goal_id: i64) -> Result<Vec<SolutionRow>, sqlx::Error> {
        let sql = sqlx::AssertSqlSafe(format!("SELECT {SOLUTION_COLUMNS} FROM solutions WHERE goal_id = $1 ORDER BY version"));
        Ok(sqlx::query(sql).bind(goal_id).fetch_all(&self.pool).await?.into_iter().map(solution).collect())
    }

    /// Sets the confirming evaluation of a solution that had none (its submission was refused).
    pub async fn set_confirmation(&self, goal_id: i64, version: i64, evaluation_id: i64) -> Result<(), sqlx::Error> {
        sqlx::query(
            "UPDATE solutions SET confirm_evaluation_id = $3 WHERE goal_id = $1 AND version = $2 AND confirm_evaluation_id IS NULL",
        )
        .bind(goal_id)
        .bind(version)
        .bind(evaluation_id)
        .execute(&self.pool)
        .await?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[tokio::test]
    async fn versions_count_up_per_goal() {
        let dir = std::env::temp_dir().join(format!("tolplan-goals-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let store = Store::open(&dir.join("t.db")).await.unwrap();
        let table = store.create_cost_table("t", "{}").await.unwrap();
        let surface = store.create_surface("k", "{}", &[]).await.unwrap();
        let g = store.create_goal("g", table.id, surface, "{}").await.unwrap();
        let new =
            |reason| NewSolution { reason, cost_table_version: 1, solution_json: "{}", changes_json: "{}", confirm_evaluation_id: None };
        assert_eq!(store.add_solution(g.id, &new("created")).await.unwrap().version, 1);
        assert_eq!(store.add_solution(g.id, &new("nightly")).await.unwrap().version, 2);
        assert_eq!(store.latest_solution(g.id).await.unwrap().unwrap().reason, "nightly");
        assert_eq!(store.solutions(g.id).await.unwrap().len(), 2);
        assert_eq!(store.goals_of_cost_table(table.id).await.unwrap().len(), 1);
        // The reason is checked by the schema.
        assert!(store.add_solution(g.id, &new("whim")).await.is_err());
    }
}
