//! Input that can only fail later is refused up front, with the field and the rule, at the API
//! (422, no job queued) and at the CLI (exit 1, one line): characteristic names that are unknown,
//! missing or given twice, a unit the kind cannot have, and designs that cannot fly (parts outside
//! the body, a reference diameter that is not the body's, static instability, anti-damping, a tube
//! longer than the motor can push the rocket along, a target beyond the maximum range), a
//! `part_offset` of the nozzle, which would move its mass and not the thrust line (`thrust_offset`),
//! limits past their kind's bound (a ±1e6° thrust tilt, a ±99 % impulse, a ±10 000 mm offset), and a
//! limit within its bound that the rocket cannot fly at (issue 23, item 6: both at the API and the
//! CLI, and nothing queued or flown).

use std::process::Command;

use reqwest::{Client, StatusCode};
use serde_json::{Value, json};
use tolplan::rocket::reference_design;

use crate::common;

/// The reference design as JSON, changed by `edit`.
fn design(edit: impl Fn(&mut Value)) -> Value {
    let mut d = serde_json::to_value(reference_design()).unwrap();
    edit(&mut d);
    d
}

fn part<'a>(d: &'a mut Value, name: &str) -> &'a mut Value {
    d["parts"].as_array_mut().unwrap().iter_mut().find(|p| p["name"] == name).unwrap()
}

/// The reference design with `c` as a fifth characteristic.
fn with_fifth(c: Value) -> Value {
    design(|d| d["characteristics"].as_array_mut().unwrap().push(c.clone()))
}

fn impulse(half_width_percent: f64) -> Value {
    json!({ "name": "impulse", "label": "total impulse", "kind": "impulse", "unit": "percent", "lsl": -half_width_percent, "usl": half_width_percent })
}

/// Limits past their kind's bound: (what, design, the field, the bound as the refusal states it).
fn past_bounds() -> Vec<(&'static str, Value, &'static str, &'static str)> {
    vec![
        (
            "a thrust tilt of ±1e6°",
            design(|d| {
                d["characteristics"][3]["lsl"] = json!(-1e6);
                d["characteristics"][3]["usl"] = json!(1e6);
            }),
            "characteristics[3].usl",
            "±5 deg",
        ),
        ("an impulse of ±99 %", with_fifth(impulse(99.0)), "characteristics[4].usl", "±20 percent"),
        (
            "a part offset of ±10 000 mm",
            with_fifth(
                json!({ "name": "motor_offset", "label": "motor case off the axis", "kind": "part_offset", "parts": ["motor_case"], "unit": "mm", "lsl": -10000.0, "usl": 10000.0 }),
            ),
            "characteristics[4].usl",
            "±20 mm",
        ),
    ]
}

/// A limit within its bound that the rocket cannot fly at: a motor that lifts the rocket out of its
/// tube laid at 32° (its thrust is 0.8 of its weight at ignition), and not with 15 % less impulse
/// (the bound is 20 %). No such case was found for a launcher laid for a range: the aiming flies
/// the ideal rocket at 40°, and a motor that lifts it there lifts it with 20 % less at any elevation
/// below 31° (0.8·sin 40° = sin 31°), while a weak motor's range peaks near 22°, so a range is laid
/// low. The CLI's `evaluate --qe-deg 32` lays it as the API's `aim.qe_deg` does.
fn weak_motor() -> Value {
    let mut d = with_fifth(impulse(15.0));
    d["motor"]["specific_impulse_m_s"] = json!(40.0);
    d
}

const AT_32_DEG: &str = r#"{"aim": {"qe_deg": 32.0}}"#;

/// (what, design, the field the refusal names).
fn bad_designs() -> Vec<(&'static str, Value, &'static str)> {
    let neg = |d: &mut Value, key: &str| {
        for x in d["aerodynamics"][key].as_array_mut().unwrap() {
            *x = json!(x.as_f64().unwrap().abs());
        }
    };
    let mut bad = vec![
        ("a unit the kind cannot have", design(|d| d["characteristics"][0]["unit"] = json!("kg")), "characteristics[0].unit"),
        ("a characteristic named twice", design(|d| d["characteristics"][1]["name"] = json!("warhead")), "characteristics[1].name"),
        (
            "a 0.5 m-radius motor case",
            design(|d| {
                let s = &mut part(d, "motor_case")["solid"];
                s["front_radius_m"] = json!(0.5);
                s["aft_radius_m"] = json!(0.5);
            }),
            "parts[4].solid.front_radius_m",
        ),
        ("fins 0.5 m off the axis", design(|d| part(d, "fins")["solid"]["root_radius_m"] = json!(0.5)), "parts[7].solid.root_radius_m"),
        ("a 10 m reference diameter", design(|d| d["reference_diameter_m"] = json!(10.0)), "reference_diameter_m"),
        ("a statically unstable rocket", design(|d| neg(d, "cm_alpha_per_rad")), "aerodynamics.cm_alpha_per_rad[0]"),
        ("anti-damped pitch", design(|d| neg(d, "cmq")), "aerodynamics.cmq[0]"),
        ("anti-damped roll", design(|d| neg(d, "clp")), "aerodynamics.clp[0]"),
        ("a 1000 m tube", design(|d| d["launcher"]["tube_travel_m"] = json!(1000.0)), "launcher.tube_travel_m"),
        (
            "a part_offset of the nozzle (it moves the mass, not the thrust line: thrust_offset does)",
            design(|d| {
                let offset = json!({ "name": "nozzle_offset", "label": "nozzle off the axis", "kind": "part_offset", "parts": ["tail_housing", "nozzle"], "unit": "mm", "lsl": -0.5, "usl": 0.5 });
                d["characteristics"].as_array_mut().unwrap().push(offset);
            }),
            "characteristics[4].kind",
        ),
        // Parts that fit (issue 23, item 4): the grain fits its case up to ±0.353°, the explosive
        // sits in the warhead case's bore, whose nose end is 0.25 m ahead of the pivot.
        (
            "a grain tilted through its case at ±0.4°",
            design(|d| {
                d["characteristics"][2]["lsl"] = json!(-0.4);
                d["characteristics"][2]["usl"] = json!(0.4);
            }),
            "characteristics[2].usl",
        ),
        (
            "a warhead tilted through the case at ±3°",
            design(|d| {
                d["characteristics"][0]["lsl"] = json!(-3.0);
                d["characteristics"][0]["usl"] = json!(3.0);
            }),
            "characteristics[0].usl",
        ),
        ("an explosive no bore holds", design(|d| part(d, "explosive")["solid"]["outer_radius_m"] = json!(0.03)), "parts[2].role"),
    ];
    bad.extend(past_bounds().into_iter().map(|(what, d, field, _)| (what, d, field)));
    bad
}

const MIX: &str = "warhead=SQ,warhead_chamber=HQ,propellant=1.4,nozzle=LQ";

fn mix_json() -> Value {
    json!({ "warhead": "SQ", "warhead_chamber": "HQ", "propellant": 1.4, "nozzle": "LQ" })
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_api_refuses_each_with_422_and_the_field_and_queues_nothing() {
    let base = common::start(common::config("refusals", "api", None)).await;
    let c = Client::new();
    let post = |path: &str, body: String| {
        let (c, url) = (c.clone(), format!("{base}{path}"));
        async move {
            let res = c.post(url).header("content-type", "application/json").body(body).send().await.unwrap();
            let status = res.status();
            (status, res.json::<Value>().await.unwrap())
        }
    };
    let expect = |what: &str, (status, v): (StatusCode, Value), field: &str| {
        assert_eq!(status, StatusCode::UNPROCESSABLE_ENTITY, "{what}: {v}");
        assert_eq!(v["field"], field, "{what}: {v}");
        let message = v["detail"].as_str().unwrap();
        assert!(message.len() > field.len() + 10 && !message.contains('\n'), "{what}: {message}");
    };

    // Names in a mix.
    let ok = r#""warhead": "SQ", "warhead_chamber": "HQ", "propellant": 1.4"#;
    for (what, body, field) in [
        ("an unknown name", format!(r#"{{"mix": {{{ok}, "nozzle": "LQ", "fin_alignment": "SQ"}}}}"#), "mix.fin_alignment"),
        ("a missing name", format!(r#"{{"mix": {{{ok}}}}}"#), "mix.nozzle"),
        ("a name given twice", format!(r#"{{"mix": {{{ok}, "nozzle": "LQ", "nozzle": "HQ"}}}}"#), "mix.nozzle"),
        ("a Cpk above its Cp", format!(r#"{{"mix": {{{ok}, "nozzle": {{"cp": 1.2, "cpk": 1.5}}}}}}"#), "mix.nozzle"),
    ] {
        expect(what, post("/api/evaluations", body).await, field);
    }
    // Names in a cost table: twice in one table; unknown to the design when a goal uses it; and a
    // characteristic the table leaves out that the goal does not hold.
    let mut twice = common::table(1.165);
    let first = twice["steps"][0].clone();
    twice["steps"].as_array_mut().unwrap().push(first);
    expect("a step given twice", post("/api/cost-tables", json!({ "name": "t", "table": twice }).to_string()).await, "table.steps[4].step");
    let mut unknown = common::table(1.165);
    unknown["steps"][0]["step"] = json!("fin_alignment");
    let (status, t) = post("/api/cost-tables", json!({ "name": "u", "table": unknown }).to_string()).await;
    assert_eq!(status, StatusCode::CREATED, "a table is not tied to one design: {t}");
    let goal = json!({ "cost_table_id": t["id"], "target_area_m2": 6e4, "held": { "warhead": "SQ" } }).to_string();
    expect("a table step that is no characteristic of the design", post("/api/optimisations", goal).await, "cost_table_id");
    let mut partial = common::table(1.165);
    partial["steps"].as_array_mut().unwrap().remove(0);
    let (_, p) = post("/api/cost-tables", json!({ "name": "p", "table": partial }).to_string()).await;
    let goal = json!({ "cost_table_id": p["id"], "target_area_m2": 6e4 }).to_string();
    let (status, v) = post("/api/optimisations", goal).await;
    assert_eq!(status, StatusCode::UNPROCESSABLE_ENTITY, "{v}");
    assert!(v["detail"].as_str().unwrap().contains("warhead"), "{v}");

    // Designs that cannot fly, as stored rockets.
    for (what, d, field) in bad_designs() {
        expect(what, post("/api/rockets", json!({ "design": d }).to_string()).await, &format!("design.{field}"));
    }
    let nozzle_offset = bad_designs().into_iter().find(|b| b.0.starts_with("a part_offset of the nozzle")).unwrap().1;
    let (_, v) = post("/api/rockets", json!({ "design": nozzle_offset }).to_string()).await;
    assert!(v["detail"].as_str().unwrap().contains("thrust_offset"), "the refusal points to the kind to use: {v}");
    // A limit past its bound says the bound.
    for (what, d, field, bound) in past_bounds() {
        let (_, v) = post("/api/rockets", json!({ "design": d }).to_string()).await;
        assert_eq!(v["field"], format!("design.{field}"), "{what}: {v}");
        assert!(v["detail"].as_str().unwrap().contains(bound), "{what}: {v}");
    }
    // A target beyond the maximum range.
    let body = json!({ "mix": mix_json(), "scenario": { "aim": { "range_m": 30000.0 } } }).to_string();
    expect("a range beyond the maximum", post("/api/evaluations", body).await, "scenario.aim.range_m");

    let jobs: Value = c.get(format!("{base}/api/jobs")).send().await.unwrap().json().await.unwrap();
    assert_eq!(jobs["jobs"].as_array().unwrap().len(), 0, "nothing was queued: {jobs}");
    let rockets = common::get_json(&c, &format!("{base}/api/rockets")).await;
    assert_eq!(rockets["rockets"].as_array().unwrap().len(), 0, "no design was stored: {rockets}");
}

/// The rocket of [`weak_motor`] is a valid design (stored, 201), but an evaluation, a surface of
/// either method and a goal on it at 32° are refused naming the impulse's lower limit, and nothing
/// is queued or stored.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_api_refuses_a_limit_the_rocket_cannot_fly_at_and_stores_nothing() {
    let base = common::start(common::config("refusals", "limits", None)).await;
    let c = Client::new();
    let post = |path: &str, body: Value| {
        let (c, url) = (c.clone(), format!("{base}{path}"));
        async move {
            let res = c.post(url).json(&body).send().await.unwrap();
            let status = res.status();
            (status, res.json::<Value>().await.unwrap())
        }
    };
    let (status, rocket) = post("/api/rockets", json!({ "design": weak_motor() })).await;
    assert_eq!(status, StatusCode::CREATED, "the design itself is valid: {rocket}");
    let (_, table) = post("/api/cost-tables", json!({ "name": "t", "table": common::table(1.165) })).await;
    let scenario: Value = serde_json::from_str(AT_32_DEG).unwrap();
    let mut mix = mix_json();
    mix["impulse"] = json!("SQ");
    let id = rocket["id"].clone();
    for (what, path, body) in [
        ("an evaluation", "/api/evaluations", json!({ "rocket_id": id, "scenario": scenario, "mix": mix })),
        ("a linear surface", "/api/surfaces", json!({ "rocket_id": id, "scenario": scenario })),
        ("a Monte Carlo surface", "/api/surfaces", json!({ "rocket_id": id, "scenario": scenario, "method": "monte_carlo" })),
        (
            "a goal",
            "/api/optimisations",
            json!({ "rocket_id": id, "scenario": scenario, "cost_table_id": table["id"], "target_area_m2": 6e4, "held": { "impulse": "SQ" } }),
        ),
    ] {
        let (status, v) = post(path, body).await;
        assert_eq!(status, StatusCode::UNPROCESSABLE_ENTITY, "{what}: {v}");
        assert_eq!(v["field"], "design.characteristics[4].lsl", "{what}: {v}");
        let detail = v["detail"].as_str().unwrap();
        assert!(
            detail.contains("lower limit (-15 percent)") && detail.contains("launch tube") && !detail.contains('\n'),
            "{what}: {detail}"
        );
    }
    // The same rocket at 20°, where it flies at both limits, is taken: the refusal was the limit's.
    let (status, v) =
        post("/api/evaluations", json!({ "rocket_id": id, "scenario": { "aim": { "qe_deg": 20.0 } }, "mix": mix, "samples": 8 })).await;
    assert!(status.is_success(), "{v}");
    let jobs = common::get_json(&c, &format!("{base}/api/jobs")).await;
    assert_eq!(jobs["jobs"].as_array().unwrap().len(), 1, "only the taken evaluation's job: {jobs}");
    for (path, key, n) in
        [("/api/evaluations", "evaluations", 1), ("/api/surfaces", "surfaces", 0), ("/api/optimisations", "optimisations", 0)]
    {
        let list = common::get_json(&c, &format!("{base}{path}")).await;
        assert_eq!(list[key].as_array().map(Vec::len), Some(n), "{path}: {list}");
    }
}

fn tolplan(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_tolplan")).args(args).output().expect("the binary runs")
}

/// Exit 1 and one line on stderr that names `field`.
fn refused(what: &str, out: std::process::Output, field: &str) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{what}: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{what}: one line, got {err:?}");
    assert!(err.contains(field), "{what}: {field} not in {err:?}");
}

#[test]
fn the_cli_refuses_each_with_exit_1_and_one_line() {
    // A directory of its own for the files (not a database: the CLI reads only them).
    let dir = &std::env::temp_dir().join(format!("tolplan-refusals-{}-cli", std::process::id()));
    std::fs::create_dir_all(dir).unwrap();
    for (what, mix, field) in [
        ("an unknown name", format!("{MIX},fin_alignment=SQ"), "mix.fin_alignment"),
        ("a missing name", "warhead=SQ,warhead_chamber=HQ,propellant=1.4".to_string(), "mix.nozzle"),
        ("a name given twice", format!("{MIX},nozzle=HQ"), "mix.nozzle"),
    ] {
        refused(what, tolplan(&["evaluate", "--mix", &mix, "--samples", "8"]), field);
    }
    for (i, (what, d, field)) in bad_designs().into_iter().enumerate() {
        let path = dir.join(format!("design{i}.json"));
        std::fs::write(&path, d.to_string()).unwrap();
        let out = tolplan(&["evaluate", "--design", path.to_str().unwrap(), "--mix", MIX, "--samples", "8"]);
        if field == "characteristics[4].kind" {
            assert!(String::from_utf8_lossy(&out.stderr).contains("thrust_offset"), "{what}: {}", String::from_utf8_lossy(&out.stderr));
        }
        refused(what, out, field);
    }
    // A limit past its bound, from each command that takes a design, says the bound.
    for (i, (what, d, field, bound)) in past_bounds().into_iter().enumerate() {
        let path = dir.join(format!("bound{i}.json"));
        std::fs::write(&path, d.to_string()).unwrap();
        let design = path.to_str().unwrap();
        let table = dir.join("four.json");
        std::fs::write(&table, common::table(1.165).to_string()).unwrap();
        for args in [
            vec!["sensitivities", "--design", design],
            vec!["trajectory", "--design", design],
            vec!["optimize", "--design", design, "--cost-table", table.to_str().unwrap(), "--target-area-m2", "60000", "--samples", "8"],
        ] {
            let out = tolplan(&args);
            assert!(String::from_utf8_lossy(&out.stderr).contains(bound), "{what}: {} {:?}", args[0], out);
            refused(what, out, field);
        }
    }
    refused("a range beyond the maximum", tolplan(&["evaluate", "--mix", MIX, "--samples", "8", "--range-m", "30000"]), "range");
    // A cost table with a step twice, and one with a step the design does not have.
    let mut twice = common::table(1.165);
    let first = twice["steps"][0].clone();
    twice["steps"].as_array_mut().unwrap().push(first);
    let mut unknown = common::table(1.165);
    unknown["steps"][0]["step"] = json!("fin_alignment");
    for (what, table, field) in [("a step given twice", twice, "steps[4].step"), ("an unknown step", unknown, "fin_alignment")] {
        let path = dir.join("table.json");
        std::fs::write(&path, table.to_string()).unwrap();
        refused(what, tolplan(&["optimize", "--cost-table", path.to_str().unwrap(), "--target-area-m2", "60000", "--samples", "8"]), field);
    }
}

/// Issue 23, item 6 at the CLI: a limit past its kind's bound (each of [`past_bounds`], from
/// `evaluate` too) and a limit within its bound at which the rocket cannot fly ([`weak_motor`] laid
/// at 32°) are refused with exit 1, one line naming `characteristics[i].usl` or `lsl` and the
/// reason, and nothing on stdout (no rocket was flown: the refusal comes before the run). The same
/// rocket at 20°, where it flies at both limits, is evaluated: the refusal was the limit's.
#[test]
fn the_cli_refuses_absurd_limits_before_any_run() {
    let dir = &std::env::temp_dir().join(format!("tolplan-refusals-{}-limits", std::process::id()));
    std::fs::create_dir_all(dir).unwrap();
    let nothing_flown = |what: &str, out: &std::process::Output| {
        assert!(out.stdout.is_empty(), "{what}: nothing is printed, nothing flown: {}", String::from_utf8_lossy(&out.stdout));
    };
    let mix4 = format!("{MIX},impulse=SQ");
    for (i, (what, d, field, bound)) in past_bounds().into_iter().enumerate() {
        let path = dir.join(format!("bound{i}.json"));
        std::fs::write(&path, d.to_string()).unwrap();
        let mix = if i == 0 { MIX.to_string() } else { format!("{MIX},{}=SQ", d["characteristics"][4]["name"].as_str().unwrap()) };
        let out = tolplan(&["evaluate", "--design", path.to_str().unwrap(), "--mix", &mix, "--samples", "8"]);
        let err = String::from_utf8_lossy(&out.stderr).to_string();
        assert!(err.contains(bound) && err.contains("no real process"), "{what}: the bound and the reason: {err}");
        nothing_flown(what, &out);
        refused(what, out, field);
    }
    let path = dir.join("weak.json");
    std::fs::write(&path, weak_motor().to_string()).unwrap();
    let design = path.to_str().unwrap();
    let out = tolplan(&["evaluate", "--design", design, "--qe-deg", "32", "--mix", &mix4, "--samples", "8"]);
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(err.contains("lower limit (-15 percent)") && err.contains("launch tube"), "the limit and the reason: {err}");
    nothing_flown("a limit the rocket cannot fly at", &out);
    refused("a limit the rocket cannot fly at", out, "characteristics[4].lsl");
    let out = tolplan(&["evaluate", "--design", design, "--qe-deg", "20", "--mix", &mix4, "--samples", "8"]);
    assert!(out.status.success(), "at 20° it flies at both limits: {}", String::from_utf8_lossy(&out.stderr));
}
