//! Stored documents outlive the API's shape (issue 24, item 3): a goal, its surface and its
//! confirming evaluation, written today, are rewritten in the database as a later version of
//! tolplan might have left them (a field that version has and this one does not, and this one's
//! fields that version had not: the record's `"v"`, and fields added with a default). Each still
//! reads, and reads as before.

use serde_json::{Value, json};
use tolplan::store::Store;

use crate::common;

/// `text` with `extra` set and `dropped` removed, at the top level.
fn rewrite(text: &str, extra: &str, dropped: &[&str]) -> String {
    let mut v: Value = serde_json::from_str(text).unwrap();
    let o = v.as_object_mut().unwrap();
    for d in dropped {
        assert!(o.remove(*d).is_some(), "{d} is in the stored document: {text}");
    }
    o.insert(extra.into(), json!({"a field": "this code never knew"}));
    v.to_string()
}

/// Rewrites the `request_json` of row `id` of `table`.
async fn tamper(store: &Store, table: &str, id: i64, extra: &str, dropped: &[&str]) {
    let sql = format!("SELECT request_json FROM {table} WHERE id = $1");
    let text: String = sqlx::query_scalar(sqlx::AssertSqlSafe(sql)).bind(id).fetch_one(&store.pool).await.unwrap();
    let sql = format!("UPDATE {table} SET request_json = $1 WHERE id = $2");
    let done = sqlx::query(sqlx::AssertSqlSafe(sql)).bind(rewrite(&text, extra, dropped)).bind(id).execute(&store.pool).await.unwrap();
    assert_eq!(done.rows_affected(), 1);
}

#[tokio::test]
async fn documents_with_a_removed_field_and_without_an_added_one_still_read() {
    let config = common::config("records", "compat", None);
    let db = config.db.clone();
    let app = common::TestApp::start(config).await;
    let table = app.create_table().await;
    let body = json!({"cost_table_id": table, "target_area_m2": 150_000.0, "samples": 200});
    let posted: Value = app.client.post(format!("{}/api/optimisations", app.base)).json(&body).send().await.unwrap().json().await.unwrap();
    let goal_id = posted["id"].as_i64().unwrap();
    let goal = app.goal_when(goal_id, "its confirmation is done", |g| g["solution"]["confirmation"]["state"] == "done").await;
    let surface_id = goal["surface"]["id"].as_i64().unwrap();
    let evaluation_id = goal["solution"]["confirmation"]["evaluation_id"].as_i64().unwrap();
    let paths = [
        format!("/api/optimisations/{goal_id}"),
        format!("/api/optimisations/{goal_id}/history"),
        format!("/api/surfaces/{surface_id}"),
        format!("/api/evaluations/{evaluation_id}"),
        "/api/optimisations".into(),
    ];
    let mut before = Vec::new();
    for p in &paths {
        before.push(app.get(p).await);
    }

    let store = Store::open(&db).await.unwrap();
    // Each drops fields whose absence means what this code writes: the version, and fields that
    // were added with a default (the goal's confirm seed and area kind, a surface's rocket).
    tamper(&store, "goals", goal_id, "priority", &["v", "confirm_seed", "area_kind", "confidence"]).await;
    tamper(&store, "surfaces", surface_id, "grid", &["v", "rocket_id"]).await;
    tamper(&store, "evaluations", evaluation_id, "batch_hint", &["v", "rocket_id"]).await;

    for (p, was) in paths.iter().zip(&before) {
        let response = app.client.get(format!("{}{p}", app.base)).send().await.unwrap();
        assert_eq!(response.status(), 200, "GET {p} after the rewrite");
        let now: Value = response.json().await.unwrap();
        assert_eq!(&now, was, "GET {p} reads as before");
    }
}
