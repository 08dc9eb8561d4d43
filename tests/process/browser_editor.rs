//! The page's Design tab in a real headless browser (the server, chromium and helpers of
//! [`super::browser`]): the three-fin example designed from geometry is opened, a characteristic's
//! limit edited (refused beyond its kind's bound, beside its input, and accepted back within it),
//! the fins made larger (the CP marker moves aft, and with the fins solid's mass given by its
//! density so do both CG markers, each read off its `data-station-m` and checked against the
//! server's preview of the same design), a fin count the method refuses shown beside its input,
//! the design downloaded (the file equals the edited design) and saved (201), and the saved
//! design evaluated and solved for in the Plan and Costs tabs, whose answers name its id.
//!
//! The screenshot goes to `target/screenshots/editor.png`, and with `TOLPLAN_WRITE_SCREENSHOTS`
//! set over the README's copy (`docs/screenshots/editor.png`).
//!
//! `#[ignore]`d as the other browser tests are: `cargo test --release --test process browser_editor -- --ignored`.

use std::path::PathBuf;
use std::time::Duration;

use fantoccini::{Client, Locator};
use serde_json::{Value, json};

use super::browser::{Browser, browser, click, downloaded, get, js, screenshot, set_value, start_server, wait_for, wait_for_text};

/// The id of the editor's input for the design's value at `path` (`parts[8].solid.span_m`).
async fn id_of(c: &Client, path: &str) -> String {
    let v = js(c, &format!("const e = document.querySelector('#ed-form [data-path=\"{path}\"]'); return e ? e.id : null;")).await;
    v.as_str().unwrap_or_else(|| panic!("no input for {path}")).to_string()
}

/// Types `value` into the input for `path`, then waits until the preview that follows it has answered; returns its state (ok or error).
async fn edit(c: &Client, path: &str, value: &str) -> String {
    let before = js(c, "return Number(document.getElementById('design-view').dataset.previews ?? 0);").await.as_f64().unwrap();
    let id = id_of(c, path).await;
    set_value(c, &id, value).await;
    settle(c, before).await
}

/// Waits until a preview after the `before`-th has answered and no edit is pending.
async fn settle(c: &Client, before: f64) -> String {
    for _ in 0..200 {
        let s = js(
            c,
            "const v = document.getElementById('design-view'); return [Number(v.dataset.previews ?? 0), v.dataset.previewState ?? ''];",
        )
        .await;
        let state = s[1].as_str().unwrap().to_string();
        if s[0].as_f64().unwrap() > before && state != "pending" {
            return state;
        }
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    panic!("no preview answered");
}

/// The stations of the side view's markers: CG at launch, CG at burn-out, CP.
async fn markers(c: &Client) -> [f64; 3] {
    let v = js(c, "return ['cg-launch', 'cg-burnout', 'cp'].map(n => document.getElementById('ed-marker-' + n)?.getAttribute('data-station-m') ?? null);").await;
    let s: Vec<f64> = v.as_array().unwrap().iter().map(|x| x.as_str().expect("a marker is missing").parse().unwrap()).collect();
    [s[0], s[1], s[2]]
}

/// The error note beside the input for `path`: in the input's own field, under it, and what it says.
async fn error_beside(c: &Client, path: &str) -> String {
    let id = id_of(c, path).await;
    let found = js(
        c,
        &format!(
            "const i = document.getElementById('{id}'), e = document.getElementById('{id}-error');
             if (!e) return null;
             const ri = i.getBoundingClientRect(), re = e.getBoundingClientRect();
             return {{ text: e.textContent, same_field: i.closest('.field') === e.closest('.field'), gap_px: re.top - ri.bottom,
                      described: i.getAttribute('aria-describedby'), invalid: i.getAttribute('aria-invalid'), visible: re.height > 0 }};"
        ),
    )
    .await;
    assert!(!found.is_null(), "no error note beside {path}");
    assert_eq!(found["same_field"], true, "{path}'s error is not in its field: {found}");
    let gap = found["gap_px"].as_f64().unwrap();
    assert!((-1.0..=20.0).contains(&gap), "{path}'s error is {gap} px from it: {found}");
    assert!(found["described"].as_str().unwrap().split(' ').any(|d| d == format!("{id}-error")), "{found}");
    assert_eq!(found["invalid"], "true", "{found}");
    assert_eq!(found["visible"], true, "{found}");
    found["text"].as_str().unwrap().to_string()
}

/// The notes beside inputs the editor shows now.
async fn error_count(c: &Client) -> u64 {
    js(c, "return document.querySelectorAll('#ed-form .field-error').length;").await.as_u64().unwrap()
}

/// Waits until the news `id` says `text`, failing at once with what it says when it turns to a warning.
async fn news_says(c: &Client, id: &str, text: &str, secs: u64) {
    for _ in 0..secs * 10 {
        let v = js(c, &format!("const n = document.getElementById('{id}'); return [n.textContent + ' ' + [...n.closest('form').querySelectorAll('.field-error')].map(e => e.dataset.for + ': ' + e.textContent).join('; '), n.className];")).await;
        let said = v[0].as_str().unwrap();
        assert!(v[1] != "bad", "#{id} says: {said}");
        if said.contains(text) {
            return;
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    panic!("#{id} never said {text:?}");
}

async fn preview(base: &str, design: &Value) -> Value {
    let res = reqwest::Client::new().post(format!("{base}/api/rockets/preview")).json(&json!({ "design": design })).send().await.unwrap();
    assert_eq!(res.status(), 200);
    res.json().await.unwrap()
}

#[tokio::test]
#[ignore = "needs chromium and chromedriver"]
async fn a_design_edited_checked_drawn_saved_and_planned_on_the_page() {
    let base = start_server("editor", None).await;
    let Browser { _driver, c, downloads } = browser("editor").await;
    c.goto(&base).await.unwrap();
    wait_for(&c, "body[data-ready='true']", 20).await;
    wait_for(&c, "#design-view[data-editor-ready='true']", 20).await;
    click(&c, "#tab-design").await;
    assert!(c.find(Locator::Css("#design-view:not([hidden])")).await.is_ok(), "the Design tab did not open");

    // It starts from the three-fin example, designed from geometry, which builds.
    let draft = js(&c, "return editor.draft;").await;
    let fins = &draft["aerodynamics"]["from_geometry"]["fins"];
    assert_eq!(fins[0]["count"], 3, "{draft}");
    assert_eq!(settle(&c, 0.0).await, "ok");
    assert_eq!(error_count(&c).await, 0);
    // Every input is labelled with its unit and captioned with the schema's description.
    let span_id = id_of(&c, "aerodynamics.from_geometry.fins[0].span_m").await;
    let labelled = js(&c, &format!("const i = document.getElementById('{span_id}'); return [document.querySelector('label[for={span_id}]').textContent, document.getElementById('{span_id}-says').textContent];")).await;
    assert_eq!(labelled[0], "span, m");
    assert!(labelled[1].as_str().unwrap().starts_with("Span of one fin from the body surface to the tip"), "{labelled}");
    let uncaptioned = js(&c, "return [...document.querySelectorAll('#ed-form input[data-path], #ed-form select[data-path]')].filter(i => !i.title || !document.querySelector('label[for=\"' + i.id + '\"]') && !i.getAttribute('aria-label')).map(i => i.dataset.path);").await;
    assert_eq!(uncaptioned, json!([]), "inputs without a description or a label");

    // A characteristic's limits: the nozzle's USL widened alone puts its nominal off 0, which a tilt
    // refuses (beside the nominal's input); the LSL widened to match passes, and the note goes.
    let nozzle = draft["characteristics"].as_array().unwrap().iter().position(|ch| ch["name"] == "nozzle").unwrap();
    assert_eq!(edit(&c, &format!("characteristics[{nozzle}].usl"), "0.2").await, "error");
    let said = error_beside(&c, &format!("characteristics[{nozzle}].nominal")).await;
    assert!(said.contains("nominal must be 0"), "{said}");
    assert_eq!(edit(&c, &format!("characteristics[{nozzle}].lsl"), "-0.2").await, "ok");
    assert_eq!(error_count(&c).await, 0, "the note stayed after the preview passed");
    assert_eq!(
        js(&c, &format!("return [editor.draft.characteristics[{nozzle}].lsl, editor.draft.characteristics[{nozzle}].usl];")).await,
        json!([-0.2, 0.2])
    );

    // The motor's I_sp up 5 %, so that the rocket reaches the planning scenario's 13.7 km (the example reaches 13.4 km).
    assert_eq!(edit(&c, "motor.specific_impulse_m_s", "2100").await, "ok");

    // The fins solid's mass from its density, so that larger fins weigh more.
    let fins_part = draft["parts"].as_array().unwrap().iter().position(|p| p["solid"]["kind"] == "fins").unwrap();
    click(&c, &format!("#ed-part-{fins_part}-mass-way option[value='density_kg_m3']")).await;
    assert_eq!(edit(&c, &format!("parts[{fins_part}].density_kg_m3"), "2700").await, "ok");
    let before = markers(&c).await;
    // The page's markers are the server's preview of the design as drafted.
    let served = preview(&base, &js(&c, "return editor.draft;").await).await;
    assert_eq!(before[0], served["launch"]["cg_from_nose_m"].as_f64().unwrap());
    assert_eq!(before[2], served["centre_of_pressure"][0]["cp_from_nose_m"].as_f64().unwrap());

    // Fin set 1's span from 0.12 m to 0.18 m: the parts' fins solid follows it (tied), the CP and both CGs move aft.
    assert_eq!(edit(&c, "aerodynamics.from_geometry.fins[0].span_m", "0.18").await, "ok");
    let after = markers(&c).await;
    let part_span = js(&c, &format!("return [editor.draft.parts[{fins_part}].solid.span_m, document.querySelector('[data-path=\"parts[{fins_part}].solid.span_m\"]').value];")).await;
    assert_eq!(part_span, json!([0.18, "0.18"]));
    println!("markers before {before:?}, after {after:?}");
    assert!(after[2] > before[2] + 0.005, "the CP did not move aft: {before:?} → {after:?}");
    assert!(after[0] > before[0] && after[1] > before[1], "the CGs did not move aft: {before:?} → {after:?}");
    let drawn = js(&c, "return [...document.querySelectorAll('#ed-side .ed-fin')].map(f => Number(f.dataset.spanM));").await;
    assert_eq!(drawn, json!([0.18, 0.18]), "the fins drawn are not the edited ones");

    // Two fins: Barrowman's method is refused beside the count; three again clears it.
    let count = "aerodynamics.from_geometry.fins[0].count";
    assert_eq!(edit(&c, count, "2").await, "error");
    let said = error_beside(&c, count).await;
    assert!(said.contains("3 to 8"), "{said}");
    assert!(c.find(Locator::Css("#ed-marker-cp")).await.is_err(), "a design that does not build still shows its markers");
    assert_eq!(edit(&c, count, "3").await, "ok");
    assert_eq!(error_count(&c).await, 0);
    assert_eq!(markers(&c).await, after);

    let shot = std::fs::read(screenshot(&c, "editor.png").await).unwrap();
    if std::env::var_os("TOLPLAN_WRITE_SCREENSHOTS").is_some() {
        std::fs::write(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("docs/screenshots/editor.png"), shot).unwrap();
    }

    // Downloaded: the file is the edited design.
    let edited = js(&c, "return editor.draft;").await;
    let name = format!("{}.json", js(&c, "return slug(editor.draft.name);").await.as_str().unwrap());
    click(&c, "#ed-download").await;
    let file: Value = serde_json::from_slice(&downloaded(&downloads, &name).await).expect("the download is not JSON");
    assert_eq!(file, edited);
    assert_eq!(file["aerodynamics"]["from_geometry"]["fins"][0]["span_m"], 0.18);

    // Saved: 201, stored as edited, and the Plan tab's design.
    click(&c, "#ed-save").await;
    let said = wait_for_text(&c, "ed-save-news", "Saved as rocket", 20).await;
    assert!(said.contains("HTTP 201"), "{said}");
    let id: i64 = js(&c, "return document.getElementById('design-view').dataset.savedId;").await.as_str().unwrap().parse().unwrap();
    let stored = get(&format!("{base}/api/rockets/{id}")).await;
    assert_eq!(stored["design"]["name"], edited["name"]);
    assert_eq!(stored["design"]["aerodynamics"]["from_geometry"]["fins"][0]["span_m"], 0.18);
    assert_eq!(stored["design"]["characteristics"][nozzle]["usl"], 0.2);
    assert_eq!(js(&c, "return document.getElementById('rocket').value;").await, id.to_string());

    // Evaluated in the Plan tab: the evaluation is of the new rocket.
    click(&c, "#tab-plan").await;
    set_value(&c, "samples", "200").await;
    click(&c, "#evaluate").await;
    news_says(&c, "plan-news", "Plan 1 is in the chart", 300).await;
    let eid = js(&c, "return plans[0].id;").await.as_i64().unwrap();
    let e = get(&format!("{base}/api/evaluations/{eid}")).await;
    assert_eq!(e["request"]["rocket_id"], id, "{}", e["request"]);

    // Solved for in the Costs tab, on the example table saved for it: the goal is the new rocket's.
    click(&c, "#tab-cost").await;
    click(&c, "#save-table").await;
    wait_for_text(&c, "table-status", "Saved as version 1", 20).await;
    set_value(&c, "goal-samples", "200").await;
    click(&c, "#solve").await;
    news_says(&c, "solve-news", "Solved (version", 300).await;
    let gid = js(&c, "return currentGoal;").await.as_i64().unwrap();
    let g = get(&format!("{base}/api/optimisations/{gid}")).await;
    assert_eq!(g["request"]["rocket_id"], id, "{}", g["request"]);
    assert!(g["solution"]["result"]["mix"].is_object(), "no solution: {g}");
    c.close().await.unwrap();
}
