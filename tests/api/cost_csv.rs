//! Cost tables as CSV through the API and the CLI: posted as CSV, read back as JSON and as CSV with
//! the same numbers; a bad row refused with its line and column.

use reqwest::{Client, StatusCode};
use serde_json::Value;

use crate::common;

const CSV: &str = "characteristic,level,cp,cost,cpk\n\
    warhead,LQ,0.8335,10,\n\
    warhead,HQ,1.835,30,\n\
    warhead_chamber,SQ,1.165,5,\n\
    propellant,SQ,1.165,5,\n\
    nozzle,LQ,0.8335,40,\n\
    nozzle,SQ,1.165,95,1.05\n\
    nozzle,HQ,1.835,200,\n";

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_csv_table_round_trips_through_the_api() {
    let base = common::start(common::config("cost_csv", "api", None)).await;
    let c = Client::new();
    let res = c
        .post(format!("{base}/api/cost-tables?name=plant&currency=EUR"))
        .header("content-type", "text/csv")
        .body(CSV)
        .send()
        .await
        .unwrap();
    assert_eq!(res.status(), StatusCode::CREATED);
    let created: Value = res.json().await.unwrap();
    let id = created["id"].as_i64().unwrap();
    assert_eq!(created["name"], "plant");

    // As JSON: every row's numbers, in the file's order.
    let json: Value = c.get(format!("{base}/api/cost-tables/{id}")).send().await.unwrap().json().await.unwrap();
    let table = &json["table"];
    assert_eq!(table["currency"], "EUR");
    let mut rows = Vec::new();
    for s in table["steps"].as_array().unwrap() {
        for l in s["levels"].as_array().unwrap() {
            let cpk = l.get("cpk").map(|k| k.as_f64().unwrap().to_string()).unwrap_or_default();
            rows.push(format!("{},{},{},{},{cpk}", s["step"].as_str().unwrap(), l["level"].as_str().unwrap(), l["cp"], l["cost"]));
        }
    }
    let expected: Vec<String> = CSV
        .lines()
        .skip(1)
        .map(|l| {
            l.replace(",10,", ",10.0,")
                .replace(",30,", ",30.0,")
                .replace(",5,", ",5.0,")
                .replace(",40,", ",40.0,")
                .replace(",95,", ",95.0,")
                .replace(",200,", ",200.0,")
        })
        .collect();
    assert_eq!(rows, expected);

    // As CSV: the same table, parsed back.
    let res = c.get(format!("{base}/api/cost-tables/{id}")).header("accept", "text/csv").send().await.unwrap();
    assert_eq!(res.status(), StatusCode::OK);
    assert!(res.headers()["content-type"].to_str().unwrap().starts_with("text/csv"));
    let text = res.text().await.unwrap();
    let back = tolplan::cost::from_csv(&text, None).unwrap();
    assert_eq!(serde_json::to_value(&back).unwrap(), *table, "{text}");
    assert_eq!(back, tolplan::cost::from_csv(CSV, Some("EUR")).unwrap());

    // A new version as CSV, with the currency as a column.
    let v2 = "characteristic,level,cp,cost,currency\nwarhead,LQ,0.8335,11,EUR\nwarhead_chamber,SQ,1.165,5,EUR\npropellant,SQ,1.165,5,EUR\nnozzle,LQ,0.8335,40,EUR\n";
    let res =
        c.put(format!("{base}/api/cost-tables/{id}")).header("content-type", "text/csv; charset=utf-8").body(v2).send().await.unwrap();
    assert_eq!(res.status(), StatusCode::OK);
    let put: Value = res.json().await.unwrap();
    assert_eq!((put["version"].as_i64(), put["table"]["steps"][0]["levels"][0]["cost"].as_f64()), (Some(2), Some(11.0)));

    // Refusals name the line and the column, or the missing name; nothing is stored.
    for (url, body, field) in [
        ("/api/cost-tables?name=x&currency=EUR", "characteristic,level,cp,cost\nnozzle,LQ,0.01,4\n", "line 2, cp"),
        ("/api/cost-tables?name=x&currency=EUR", "characteristic,level,cp,cost\nnozzle,LQ,1,4\nnozzle,LQ,2,5\n", "line 3, level"),
        ("/api/cost-tables?name=x", "characteristic,level,cp,cost\nnozzle,LQ,1,4\n", "currency"),
        ("/api/cost-tables?currency=EUR", "characteristic,level,cp,cost\nnozzle,LQ,1,4\n", "name"),
        ("/api/cost-tables?name=x&currency=EUR", "characteristic,level,cost\nnozzle,LQ,4\n", "line 1"),
    ] {
        let res = c.post(format!("{base}{url}")).header("content-type", "text/csv").body(body).send().await.unwrap();
        assert_eq!(res.status(), StatusCode::UNPROCESSABLE_ENTITY, "{body}");
        let v: Value = res.json().await.unwrap();
        assert_eq!(v["field"], field, "{v}");
    }
    let list: Value = c.get(format!("{base}/api/cost-tables")).send().await.unwrap().json().await.unwrap();
    assert_eq!(list["cost_tables"].as_array().unwrap().len(), 1);
}

#[test]
fn the_cli_reads_a_csv_table() {
    // A directory of its own for the file (not a database: the CLI reads only the CSV).
    let dir = &std::env::temp_dir().join(format!("tolplan-cost_csv-{}-cli", std::process::id()));
    std::fs::create_dir_all(dir).unwrap();
    let path = dir.join("costs.csv");
    std::fs::write(&path, CSV).unwrap();
    let run = |extra: &[&str]| {
        let mut args =
            vec!["optimize", "--cost-table", path.to_str().unwrap(), "--target-area-m2", "80000", "--samples", "40", "--no-confirm"];
        args.extend_from_slice(extra);
        std::process::Command::new(env!("CARGO_BIN_EXE_tolplan")).args(&args).output().unwrap()
    };
    let out = run(&["--currency", "EUR", "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let solution = if v.get("solution").is_some() { &v["solution"] } else { &v };
    assert_eq!(solution["currency"], "EUR", "{v}");
    // Without a currency the file cannot be read: one line, exit 1.
    let out = run(&[]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("costs.csv") && err.contains("currency") && err.trim_end().lines().count() == 1, "{err}");
}
