//! The planning page end to end in a real headless browser (Debian's chromium, driven through
//! chromedriver with fantoccini): a fresh server and database; a plan evaluated through the page
//! until its scatter shows; a cost table saved and a goal solved through the page; what the page
//! shows checked against the API's answers; screenshots under `target/screenshots/`.
//!
//! Needs `/usr/bin/chromium` and `/usr/bin/chromedriver` (`.ci/run` installs them). Without them
//! the test says so and passes, unless `TOLPLAN_REQUIRE_BROWSER` is set (as in CI), when it fails.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use fantoccini::{Client, ClientBuilder, Locator};
use serde_json::{Value, json};

const CHROMIUM: &str = "/usr/bin/chromium";
const CHROMEDRIVER: &str = "/usr/bin/chromedriver";

struct Driver(Child);
impl Drop for Driver {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port()
}

mod common;

async fn start_server(name: &str, token: Option<&str>) -> String {
    common::start(common::config("browser", name, token)).await
}

async fn browser(name: &str) -> Option<(Driver, Client)> {
    if !Path::new(CHROMIUM).exists() || !Path::new(CHROMEDRIVER).exists() {
        assert!(
            std::env::var_os("TOLPLAN_REQUIRE_BROWSER").is_none(),
            "{CHROMIUM} or {CHROMEDRIVER} is missing (apt-get install chromium chromium-driver)"
        );
        eprintln!(
            "SKIPPED: {CHROMIUM} or {CHROMEDRIVER} is missing; install Debian's chromium and chromium-driver to run the page's end-to-end test"
        );
        return None;
    }
    let port = free_port();
    let driver =
        Driver(Command::new(CHROMEDRIVER).arg(format!("--port={port}")).stdout(Stdio::null()).stderr(Stdio::null()).spawn().unwrap());
    let profile = std::env::temp_dir().join(format!("tolplan-chromium-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&profile);
    let caps = json!({ "goog:chromeOptions": { "binary": CHROMIUM, "args": [
        "--headless=new", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync",
        "--window-size=1280,1700", format!("--user-data-dir={}", profile.display()),
    ]}});
    let deadline = Instant::now() + Duration::from_secs(20);
    loop {
        let builder = ClientBuilder::new(hyper_util::client::legacy::connect::HttpConnector::new())
            .capabilities(caps.as_object().unwrap().clone())
            .connect(&format!("http://127.0.0.1:{port}"))
            .await;
        match builder {
            Ok(c) => return Some((driver, c)),
            Err(e) if Instant::now() > deadline => panic!("chromedriver did not answer: {e}"),
            Err(_) => tokio::time::sleep(Duration::from_millis(200)).await,
        }
    }
}

/// Waits until `css` matches something, up to `secs`.
async fn wait_for(c: &Client, css: &str, secs: u64) -> fantoccini::elements::Element {
    c.wait().at_most(Duration::from_secs(secs)).for_element(Locator::Css(css)).await.unwrap_or_else(|e| panic!("{css}: {e}"))
}

async fn set_value(c: &Client, id: &str, value: &str) {
    let e = c.find(Locator::Id(id)).await.unwrap();
    e.clear().await.unwrap();
    e.send_keys(value).await.unwrap();
}

async fn screenshot(c: &Client, name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/screenshots");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, c.screenshot().await.unwrap()).unwrap();
    path
}

/// Saves the cost table on the page as a new table and waits until the page says so.
async fn save_new_table(c: &Client) {
    c.find(Locator::Id("save-table")).await.unwrap().click().await.unwrap();
    c.wait()
        .at_most(Duration::from_secs(10))
        .for_element(Locator::XPath("//span[@id='table-status' and contains(., 'Saved as version 1')]"))
        .await
        .unwrap();
}

async fn attr_f64(e: &fantoccini::elements::Element, name: &str) -> f64 {
    e.attr(name).await.unwrap().unwrap().parse().unwrap()
}

async fn get(url: &str) -> Value {
    reqwest::get(url).await.unwrap().json().await.unwrap()
}

/// The goal once its latest confirming run is done and calls for no correction round, with the
/// page showing that version (a round makes a new version after the run: the page follows it).
async fn settled(c: &Client, base: &str, gid: i64) -> Value {
    for _ in 0..2400 {
        let g = get(&format!("{base}/api/optimisations/{gid}")).await;
        let s = &g["solution"];
        let v = &s["confirmation"]["verdict"];
        if s["confirmation"]["state"] == "done" && (v["missed_at_95"] == false || s["round"] == 3) {
            let version = format!("version {} ", s["version"]);
            // Read in one script: the page may redraw between a find and a read.
            let texts = c
                .execute(
                    "const f = document.querySelector(\"[data-testid='fact-confirming-monte-carlo']\");
                     return [document.getElementById('solution-version').textContent, f ? f.textContent : ''];",
                    vec![],
                )
                .await
                .unwrap();
            let (shown, run) = (texts[0].as_str().unwrap_or(""), texts[1].as_str().unwrap_or(""));
            // The page stops redrawing once it has shown the run done (its text names the rockets).
            if shown.starts_with(&version) && run.contains(" rockets") {
                // Its last poll may still be drawing: give it one interval.
                tokio::time::sleep(Duration::from_millis(600)).await;
                return g;
            }
        }
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    panic!("goal {gid} did not settle on the page");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn plan_and_optimise_through_the_page() {
    let base = start_server("page", None).await;
    let Some((_driver, c)) = browser("page").await else { return };
    c.goto(&base).await.unwrap();
    wait_for(&c, "body[data-ready='true']", 20).await;

    // Plan a mix: 60 rockets, nozzle SQ, the rest LQ.
    set_value(&c, "samples", "60").await;
    c.find(Locator::Css("#q-nozzle option[value='SQ']")).await.unwrap().click().await.unwrap();
    c.find(Locator::Id("evaluate")).await.unwrap().click().await.unwrap();
    wait_for(&c, "tr[data-testid='plan-row']", 120).await;
    let row = c.find(Locator::Css("tr[data-testid='plan-row']")).await.unwrap();
    let id: i64 = row.attr("data-evaluation").await.unwrap().unwrap().parse().unwrap();
    let api = get(&format!("{base}/api/evaluations/{id}")).await;
    assert_eq!(api["request"]["mix"]["nozzle"], "SQ");
    assert_eq!(api["request"]["samples"], 60);
    let d = &api["result"]["dispersion"];
    let pa = c.find(Locator::Css("[data-testid='plan-area']")).await.unwrap();
    let shown = attr_f64(&pa, "data-value").await;
    assert!((shown - d["area_m2"].as_f64().unwrap()).abs() <= 1e-9 * shown, "area {shown} vs {}", d["area_m2"]);
    let shown = attr_f64(&c.find(Locator::Css("[data-testid='plan-ellipse']")).await.unwrap(), "data-value").await;
    assert!((shown - d["ellipse95_area_m2"].as_f64().unwrap()).abs() <= 1e-9 * shown);
    let text = c.find(Locator::Css("[data-testid='plan-area']")).await.unwrap().text().await.unwrap();
    let rounded = format!("{:.0}", d["area_m2"].as_f64().unwrap());
    assert!(text.replace('\u{202f}', "").starts_with(&rounded), "{text} vs {rounded}");
    assert_eq!(c.find_all(Locator::Css("#scatter circle.impact")).await.unwrap().len(), 60, "one point per rocket");
    assert_eq!(c.find_all(Locator::Css("#scatter ellipse.paper-ellipse")).await.unwrap().len(), 1);
    assert_eq!(c.find_all(Locator::Css("#scatter ellipse.calibrated-ellipse")).await.unwrap().len(), 1);
    // A second plan overlays the first, submitted from the keyboard (Enter in a field).
    c.find(Locator::Css("#q-nozzle option[value='HQ']")).await.unwrap().click().await.unwrap();
    c.find(Locator::Id("seed")).await.unwrap().send_keys(&char::from(fantoccini::key::Key::Enter).to_string()).await.unwrap();
    c.wait().at_most(Duration::from_secs(120)).for_element(Locator::Css("tr[data-testid='plan-row']:nth-child(2)")).await.unwrap();
    // Beside the scatter, what drives the latest plan (from the design's linear surface).
    wait_for(&c, "#drivers rect[data-testid='driver-bar']", 30).await;
    assert_eq!(c.find_all(Locator::Css("#drivers rect[data-testid='driver-bar']")).await.unwrap().len(), 4);
    assert_eq!(c.find_all(Locator::Css("#scatter circle.impact")).await.unwrap().len(), 120);
    screenshot(&c, "plan.png").await;

    // A bad value: the message names the field, the input is marked, and what was typed stays.
    set_value(&c, "samples", "2").await;
    c.find(Locator::Id("evaluate")).await.unwrap().click().await.unwrap();
    let msg = wait_for(&c, "#message:not([hidden])", 10).await.text().await.unwrap();
    assert!(msg.contains("Rockets") && msg.contains("between 4 and 100000"), "{msg}");
    let samples = c.find(Locator::Id("samples")).await.unwrap();
    assert_eq!(samples.attr("aria-invalid").await.unwrap().as_deref(), Some("true"));
    assert_eq!(samples.prop("value").await.unwrap().as_deref(), Some("2"));

    // Costs and the optimum: save the example table, solve for 60 000 m² at 60 rockets a run.
    c.find(Locator::Id("tab-cost")).await.unwrap().click().await.unwrap();
    wait_for(&c, "#lvl-3-2-cost", 10).await;
    save_new_table(&c).await;
    set_value(&c, "target-area", "-5").await;
    c.find(Locator::Id("solve")).await.unwrap().click().await.unwrap();
    let msg = c
        .wait()
        .at_most(Duration::from_secs(10))
        .for_element(Locator::XPath("//div[@id='message' and contains(., 'Target area')]"))
        .await
        .unwrap()
        .text()
        .await
        .unwrap();
    assert!(msg.contains("must be a finite number > 0"), "{msg}");
    assert_eq!(c.find(Locator::Id("target-area")).await.unwrap().prop("value").await.unwrap().as_deref(), Some("-5"));
    set_value(&c, "target-area", "60000").await;
    set_value(&c, "goal-samples", "60").await;
    c.find(Locator::Id("solve")).await.unwrap().click().await.unwrap();
    wait_for(&c, "#solution:not([hidden]) [data-testid='solution-cost']", 180).await;
    c.wait()
        .at_most(Duration::from_secs(60))
        .for_element(Locator::XPath("//dd[@data-testid='fact-confirming-monte-carlo' and contains(., 'm²')]"))
        .await
        .unwrap();
    let goals = get(&format!("{base}/api/optimisations")).await;
    let gid = goals["optimisations"][0]["id"].as_i64().unwrap();
    let g = settled(&c, &base, gid).await;
    let r = &g["solution"]["result"];
    assert_eq!(r["proved_optimal"], true);
    // What drives the chosen mix: one bar per characteristic, the nozzle first.
    let bars = c.find_all(Locator::Css("#solution-drivers rect[data-testid='driver-bar']")).await.unwrap();
    assert_eq!(bars.len(), 4);
    assert_eq!(bars[0].attr("data-name").await.unwrap().as_deref(), Some("nozzle"));
    // The solution is drawn again while its confirming run goes on: read it once that is done.
    let shown_cost = attr_f64(&c.find(Locator::Css("[data-testid='solution-cost']")).await.unwrap(), "data-value").await;
    assert_eq!(shown_cost, r["cost"].as_f64().unwrap());
    let levels = c.find_all(Locator::Css("td[data-testid='mix-level']")).await.unwrap();
    for (cell, step) in levels.iter().zip(["warhead", "warhead_chamber", "propellant", "nozzle"]) {
        assert_eq!(cell.text().await.unwrap(), r["mix"][step].as_str().unwrap(), "{step}");
    }
    let points = c.find_all(Locator::Css("#tradeoff circle.tradeoff-point")).await.unwrap();
    assert_eq!(points.len(), r["tradeoff"].as_array().unwrap().len());
    assert_eq!(c.find_all(Locator::Css("#tradeoff circle.chosen")).await.unwrap().len(), 1);
    assert_eq!(c.find_all(Locator::Css("#tradeoff line.target-line")).await.unwrap().len(), 1);
    let proof = c.find(Locator::Css("[data-testid='fact-proof']")).await.unwrap().text().await.unwrap();
    assert!(proof.starts_with("proved optimal"), "{proof}");

    // A new version of the table through the page re-solves the goal; the history shows both.
    set_value(&c, "lvl-3-2-cost", "90").await;
    c.find(Locator::Id("save-table")).await.unwrap().click().await.unwrap();
    c.wait().at_most(Duration::from_secs(30)).for_element(Locator::XPath("//li[@data-testid='history-entry'][2]")).await.unwrap();
    let h = get(&format!("{base}/api/optimisations/{gid}/history")).await;
    assert_eq!(h["versions"].as_array().unwrap().len(), 2);
    c.wait()
        .at_most(Duration::from_secs(60))
        .for_element(Locator::XPath("//dd[@data-testid='fact-confirming-monte-carlo' and contains(., 'm²')]"))
        .await
        .unwrap();
    screenshot(&c, "optimum.png").await;
    c.close().await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_page_asks_for_the_token_once() {
    let base = start_server("token", Some("s3cret")).await;
    let Some((_driver, c)) = browser("token").await else { return };
    c.goto(&base).await.unwrap();
    let input = wait_for(&c, "dialog[open] #token-input", 20).await;
    input.send_keys("s3cret").await.unwrap();
    c.find(Locator::Id("token-ok")).await.unwrap().click().await.unwrap();
    wait_for(&c, "body[data-ready='true']", 20).await;
    // The lists loaded with the token, and no error is shown.
    assert!(c.find(Locator::Css("#message[hidden]")).await.is_ok());
    let stored = c.execute("return sessionStorage.getItem('tolplan-token')", vec![]).await.unwrap();
    assert_eq!(stored, json!("s3cret"));
    // A reload keeps it for the session: no second prompt.
    c.refresh().await.unwrap();
    wait_for(&c, "body[data-ready='true']", 20).await;
    assert!(c.find(Locator::Css("dialog[open]")).await.is_err());
    // At a tablet's size the two columns stack and nothing runs off the side.
    c.set_window_size(820, 1180).await.unwrap();
    for tab in ["tab-plan", "tab-cost"] {
        c.find(Locator::Id(tab)).await.unwrap().click().await.unwrap();
        let fits = c.execute("return document.documentElement.scrollWidth <= document.documentElement.clientWidth", vec![]).await.unwrap();
        assert_eq!(fits, json!(true), "{tab} runs off the side at 820 px");
    }
    // Every control has a label (a <label for>, or an aria-label).
    let unlabelled = c
        .execute("return [...document.querySelectorAll('input, select')].filter(e => !e.getAttribute('aria-label') && !document.querySelector(`label[for=\"${e.id}\"]`)).map(e => e.id)", vec![])
        .await
        .unwrap();
    assert_eq!(unlabelled, json!([]), "controls without a label");
    c.close().await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_eight_characteristic_example_is_planned_and_solved_through_the_page() {
    let base = start_server("eight", None).await;
    let Some((_driver, c)) = browser("eight").await else { return };
    c.goto(&base).await.unwrap();
    wait_for(&c, "body[data-ready='true']", 20).await;
    // The reference design: four rows, with their limits.
    assert_eq!(c.find_all(Locator::Css("#quality-grid select")).await.unwrap().len(), 4);
    let nozzle_spec = c.find(Locator::Css("#q-nozzle ~ [data-testid='spec-limits']")).await.unwrap().text().await.unwrap();
    assert_eq!(nozzle_spec, "±0.1146 °");

    // Pick the example: it is stored as a rocket, and every form is rebuilt from its characteristics.
    c.find(Locator::Css("#rocket option[value='example']")).await.unwrap().click().await.unwrap();
    wait_for(&c, "#q-impulse", 20).await;
    let design: Value = serde_json::from_str(
        &std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/static/examples/eight-characteristics.json")).unwrap(),
    )
    .unwrap();
    let names: Vec<&str> = design["characteristics"].as_array().unwrap().iter().map(|c| c["name"].as_str().unwrap()).collect();
    assert_eq!(names.len(), 8);
    for n in &names {
        c.find(Locator::Id(&format!("q-{n}"))).await.unwrap_or_else(|_| panic!("no quality row for {n}"));
    }
    let impulse_spec = c.find(Locator::Css("#q-impulse ~ [data-testid='spec-limits']")).await.unwrap().text().await.unwrap();
    assert_eq!(impulse_spec, "±1.5 %");
    let rockets = get(&format!("{base}/api/rockets")).await;
    let rocket_id = rockets["rockets"][0]["id"].as_i64().unwrap();

    // Evaluate a plan of 40 rockets with the impulse at its high level and a Cpk on the nozzle.
    set_value(&c, "samples", "40").await;
    c.find(Locator::Css("#q-impulse option[value='HQ']")).await.unwrap().click().await.unwrap();
    set_value(&c, "cpk-nozzle", "0.7").await;
    c.find(Locator::Id("evaluate")).await.unwrap().click().await.unwrap();
    wait_for(&c, "tr[data-testid='plan-row']", 120).await;
    let id: i64 =
        c.find(Locator::Css("tr[data-testid='plan-row']")).await.unwrap().attr("data-evaluation").await.unwrap().unwrap().parse().unwrap();
    let e = get(&format!("{base}/api/evaluations/{id}")).await;
    assert_eq!(e["request"]["rocket_id"], rocket_id);
    assert_eq!(e["request"]["mix"]["impulse"], "HQ");
    assert_eq!(e["request"]["mix"]["nozzle"], json!({ "level": "LQ", "cpk": 0.7 }));
    assert_eq!(e["result"]["characteristics"].as_array().unwrap().len(), 8);

    // Costs: the example's table (eight characteristics, 3–5 levels each) is offered; save, solve.
    c.find(Locator::Id("tab-cost")).await.unwrap().click().await.unwrap();
    wait_for(&c, ".step-levels[data-step='impulse'] .level-row:nth-of-type(5)", 20).await;
    assert_eq!(c.find_all(Locator::Css(".step-levels")).await.unwrap().len(), 8);
    set_value(&c, "table-name", "eight").await;
    save_new_table(&c).await;
    set_value(&c, "target-area", "90000").await;
    set_value(&c, "goal-samples", "60").await;
    c.find(Locator::Id("solve")).await.unwrap().click().await.unwrap();
    wait_for(&c, "#solution:not([hidden]) [data-testid='solution-cost']", 240).await;
    let goals = get(&format!("{base}/api/optimisations")).await;
    let gid = goals["optimisations"][0]["id"].as_i64().unwrap();
    let g = settled(&c, &base, gid).await;
    assert_eq!(g["request"]["rocket_id"], rocket_id);
    let r = &g["solution"]["result"];
    assert_eq!(r["proved_optimal"], true, "{r}");
    let levels = c.find_all(Locator::Css("td[data-testid='mix-level']")).await.unwrap();
    assert_eq!(levels.len(), 8);
    for (cell, name) in levels.iter().zip(&names) {
        assert_eq!(cell.text().await.unwrap(), r["mix"][name].as_str().unwrap(), "{name}");
    }
    screenshot(&c, "eight-characteristics.png").await;
    c.close().await.unwrap();
}
