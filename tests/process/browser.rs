//! The planning page end to end in a real headless browser (Debian's chromium, driven through
//! chromedriver with fantoccini): a fresh server and database per test; plans evaluated, priced,
//! exported and kept over a reload; errors beside their fields; a cost table saved and goals solved
//! with their news under Solve; a requirement sheet written in its editor, its table of
//! requirements by condition with the binding cell marked, in the page and the report; the
//! printable report; the token dialog; the ARIA tabs; the layout at 360 px. What the page shows is checked against the API's answers; screenshots go to
//! `target/screenshots/` (the README's are copies of them).
//!
//! The server serves the page from the checkout's `static/` (`--static-dir`), the same files the
//! binary embeds (tests/api/http_conventions.rs starts the built binary and gets its embedded page), so
//! a page edit is tested without rebuilding the library.
//!
//! Needs `/usr/bin/chromium` and `/usr/bin/chromedriver`, so the tests are `#[ignore]`d and a plain
//! `cargo test` lists them as ignored; `.ci/run` installs both and runs them with `-- --ignored`,
//! when a missing browser fails them.

use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use fantoccini::{Client, ClientBuilder, Locator};
use serde_json::{Value, json};

const CHROMIUM: &str = "/usr/bin/chromium";
const CHROMEDRIVER: &str = "/usr/bin/chromedriver";

/// chromedriver in a process group of its own, with the chromium it starts: a test that fails
/// before it closes its session still leaves no browser behind (the whole group is killed).
pub(super) struct Driver(Child);
impl Drop for Driver {
    fn drop(&mut self) {
        let _ = Command::new("kill").args(["-KILL", "--", &format!("-{}", self.0.id())]).status();
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port()
}

use crate::common;

pub(super) async fn start_server(name: &str, token: Option<&str>) -> String {
    let mut config = common::config("browser", name, token);
    config.static_dir = Some(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("static"));
    common::start(config).await
}

/// A headless chromium with its own profile, downloading into `downloads` without asking.
/// (Bind `_driver` by name where it is destructured: a `..` would drop, and so stop, chromedriver.)
pub(super) struct Browser {
    pub(super) _driver: Driver,
    pub(super) c: Client,
    pub(super) downloads: PathBuf,
}

pub(super) async fn browser(name: &str) -> Browser {
    assert!(
        Path::new(CHROMIUM).exists() && Path::new(CHROMEDRIVER).exists(),
        "{CHROMIUM} or {CHROMEDRIVER} is missing (apt-get install chromium chromium-driver)"
    );
    let port = free_port();
    let driver = Driver(
        Command::new(CHROMEDRIVER)
            .arg(format!("--port={port}"))
            .process_group(0)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap(),
    );
    let profile = std::env::temp_dir().join(format!("tolplan-chromium-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&profile);
    let downloads = profile.join("downloads");
    std::fs::create_dir_all(&downloads).unwrap();
    let caps = json!({ "goog:chromeOptions": {
        "binary": CHROMIUM,
        "args": [
            "--headless=new", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
            "--disable-background-networking", "--disable-component-update", "--disable-sync",
            "--window-size=1280,1700", format!("--user-data-dir={}", profile.join("profile").display()),
        ],
        "prefs": {
            "download.default_directory": downloads.display().to_string(),
            "download.prompt_for_download": false,
            "download.directory_upgrade": true,
            "profile.default_content_setting_values.automatic_downloads": 1,
        },
    }});
    let deadline = Instant::now() + Duration::from_secs(20);
    loop {
        let builder = ClientBuilder::new(hyper_util::client::legacy::connect::HttpConnector::new())
            .capabilities(caps.as_object().unwrap().clone())
            .connect(&format!("http://127.0.0.1:{port}"))
            .await;
        match builder {
            Ok(c) => return Browser { _driver: driver, c, downloads },
            Err(e) if Instant::now() > deadline => panic!("chromedriver did not answer: {e}"),
            Err(_) => tokio::time::sleep(Duration::from_millis(200)).await,
        }
    }
}

/// Waits until `css` matches something, up to `secs`.
pub(super) async fn wait_for(c: &Client, css: &str, secs: u64) -> fantoccini::elements::Element {
    c.wait().at_most(Duration::from_secs(secs)).for_element(Locator::Css(css)).await.unwrap_or_else(|e| panic!("{css}: {e}"))
}

/// Waits until the element `id` holds `text`, up to `secs`; returns its whole text.
pub(super) async fn wait_for_text(c: &Client, id: &str, text: &str, secs: u64) -> String {
    let xpath = format!("//*[@id='{id}' and contains(., \"{text}\")]");
    c.wait()
        .at_most(Duration::from_secs(secs))
        .for_element(Locator::XPath(&xpath))
        .await
        .unwrap_or_else(|e| panic!("#{id} never said {text:?}: {e}"))
        .text()
        .await
        .unwrap()
}

pub(super) async fn set_value(c: &Client, id: &str, value: &str) {
    let e = c.find(Locator::Id(id)).await.unwrap();
    e.clear().await.unwrap();
    e.send_keys(value).await.unwrap();
}

pub(super) async fn click(c: &Client, css: &str) {
    c.find(Locator::Css(css)).await.unwrap_or_else(|e| panic!("{css}: {e}")).click().await.unwrap();
}

pub(super) async fn js(c: &Client, script: &str) -> Value {
    c.execute(script, vec![]).await.unwrap_or_else(|e| panic!("{script}: {e}"))
}

pub(super) async fn screenshot(c: &Client, name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/screenshots");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, c.screenshot().await.unwrap()).unwrap();
    path
}

/// The bytes of a finished download named `name` (chromium writes `name.crdownload` until done).
pub(super) async fn downloaded(dir: &Path, name: &str) -> Vec<u8> {
    let path = dir.join(name);
    for _ in 0..200 {
        if path.exists() && !dir.join(format!("{name}.crdownload")).exists() {
            let bytes = std::fs::read(&path).unwrap();
            if !bytes.is_empty() {
                return bytes;
            }
        }
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    let seen: Vec<_> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name()).collect();
    panic!("no download {name} in {}: {seen:?}", dir.display());
}

/// Saves the cost table on the page as a new table and waits until the page says so.
async fn save_new_table(c: &Client) {
    click(c, "#save-table").await;
    wait_for_text(c, "table-status", "Saved as version 1", 10).await;
}

async fn attr_f64(e: &fantoccini::elements::Element, name: &str) -> f64 {
    e.attr(name).await.unwrap().unwrap().parse().unwrap()
}

pub(super) async fn get(url: &str) -> Value {
    reqwest::get(url).await.unwrap().json().await.unwrap()
}

/// The page's own number format: thin-space thousands, `digits` decimals.
pub(super) fn fmt(x: f64, digits: usize) -> String {
    let s = format!("{:.*}", digits, x.abs());
    let (int, frac) = s.split_once('.').map_or((s.as_str(), None), |(i, f)| (i, Some(f)));
    let mut grouped = String::new();
    for (k, ch) in int.chars().enumerate() {
        if k > 0 && (int.len() - k) % 3 == 0 {
            grouped.push('\u{202f}');
        }
        grouped.push(ch);
    }
    format!("{}{grouped}{}", if x < 0.0 { "−" } else { "" }, frac.map(|f| format!(".{f}")).unwrap_or_default())
}

/// Where an element is on screen: [top, bottom, left, right] of its box, in CSS pixels.
async fn rect(c: &Client, id: &str) -> [f64; 4] {
    let r =
        js(c, &format!("const r = document.getElementById('{id}').getBoundingClientRect(); return [r.top, r.bottom, r.left, r.right];"))
            .await;
    let v: Vec<f64> = r.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    [v[0], v[1], v[2], v[3]]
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
            let texts = js(
                c,
                "const f = document.querySelector(\"[data-testid='fact-confirming-monte-carlo']\");
                 return [document.getElementById('solution-version').textContent, f ? f.textContent : ''];",
            )
            .await;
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

/// The error note beside the input `id`: in the input's own field, right under it, and what it says.
pub(super) async fn error_beside(c: &Client, id: &str) -> String {
    let found = js(
        c,
        &format!(
            "const i = document.getElementById('{id}'), e = document.getElementById('{id}-error');
             if (!e) return null;
             const ri = i.getBoundingClientRect(), re = e.getBoundingClientRect();
             return {{ text: e.textContent, same_field: i.closest('.field') === e.closest('.field'),
                      gap_px: re.top - ri.bottom, described: i.getAttribute('aria-describedby'),
                      invalid: i.getAttribute('aria-invalid'), visible: re.height > 0 }};"
        ),
    )
    .await;
    assert!(!found.is_null(), "no error note beside #{id}");
    assert_eq!(found["same_field"], true, "#{id}'s error is not in its field: {found}");
    let gap = found["gap_px"].as_f64().unwrap();
    assert!((-1.0..=40.0).contains(&gap), "#{id}'s error is {gap} px from it: {found}");
    assert_eq!(found["described"], format!("{id}-error"), "{found}");
    assert_eq!(found["invalid"], "true", "{found}");
    assert_eq!(found["visible"], true, "{found}");
    found["text"].as_str().unwrap().to_string()
}

/// No sideways scroll on either view at the window's current width.
async fn fits_width(c: &Client, what: &str) {
    for tab in ["tab-plan", "tab-cost"] {
        click(c, &format!("#{tab}")).await;
        let sizes = js(c, "return [document.documentElement.scrollWidth, document.documentElement.clientWidth, window.innerWidth];").await;
        let (scroll, client) = (sizes[0].as_f64().unwrap(), sizes[1].as_f64().unwrap());
        if scroll > client {
            // The outermost elements that run past the window, to say what to fix.
            let wide = js(
                c,
                "const w = document.documentElement.clientWidth;
                 const clipped = (e) => { for (let p = e.parentElement; p; p = p.parentElement) if (['auto', 'hidden', 'scroll'].includes(getComputedStyle(p).overflowX)) return true; return false; };
                 return [...document.querySelectorAll('body *')].filter(e => e.getBoundingClientRect().right > w + 0.5 && e.getClientRects().length)
                   .filter(e => !(e.parentElement && e.parentElement.getBoundingClientRect().right > w + 0.5 && !clipped(e)))
                   .map(e => `${e.tagName.toLowerCase()}#${e.id}.${e.className.baseVal ?? e.className} right ${Math.round(e.getBoundingClientRect().right)}${clipped(e) ? ' (inside a scroll box)' : ''}`).slice(0, 12);",
            )
            .await;
            panic!("{tab} scrolls sideways at {what}: {sizes}; past the edge: {wide}");
        }
    }
    click(c, "#tab-plan").await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs /usr/bin/chromium and /usr/bin/chromedriver (Debian's chromium, chromium-driver; .ci/run installs them and runs this with --ignored)"]
async fn plan_and_optimise_through_the_page() {
    let base = start_server("page", None).await;
    let Browser { c, downloads, _driver } = browser("page").await;
    c.goto(&base).await.unwrap();
    wait_for(&c, "body[data-ready='true']", 20).await;
    // Each area in one plain sentence, beside the chart: what it is, and whether it holds 95 %; no
    // table saved yet, so no prices.
    let areas = c.find(Locator::Css("[data-testid='areas-explained']")).await.unwrap().text().await.unwrap();
    assert!(areas.contains("the ellipse on the 95 % interval of range and the 95 % interval of drift"), "{areas}");
    assert!(areas.contains("holds fewer than 95 % of the rockets"), "{areas}");
    assert!(areas.contains("the ellipse of the impacts' spread that holds 95 % of the rockets"), "{areas}");
    assert!(!areas.contains("rectangle") && !areas.contains("times the 95 %"), "{areas}");
    let pricing = c.find(Locator::Id("plans-pricing")).await.unwrap().text().await.unwrap();
    assert!(pricing.contains("No cost table is saved"), "{pricing}");

    // Plan a mix: 60 rockets, nozzle SQ, the rest LQ; the news is under Evaluate.
    set_value(&c, "samples", "60").await;
    click(&c, "#q-nozzle option[value='SQ']").await;
    click(&c, "#evaluate").await;
    wait_for(&c, "tr[data-testid='plan-row']", 120).await;
    let news = wait_for_text(&c, "plan-news", "Plan 1 is in the chart", 10).await;
    let row = c.find(Locator::Css("tr[data-testid='plan-row']")).await.unwrap();
    let id: i64 = row.attr("data-evaluation").await.unwrap().unwrap().parse().unwrap();
    let api = get(&format!("{base}/api/evaluations/{id}")).await;
    assert_eq!(api["request"]["mix"]["nozzle"], "SQ");
    assert_eq!(api["request"]["samples"], 60);
    let d = &api["result"]["dispersion"];
    assert!(news.contains(&fmt(d["area_m2"].as_f64().unwrap(), 0)), "{news}");
    let pa = c.find(Locator::Css("[data-testid='plan-area']")).await.unwrap();
    let shown = attr_f64(&pa, "data-value").await;
    assert!((shown - d["area_m2"].as_f64().unwrap()).abs() <= 1e-9 * shown, "area {shown} vs {}", d["area_m2"]);
    let shown = attr_f64(&c.find(Locator::Css("[data-testid='plan-ellipse']")).await.unwrap(), "data-value").await;
    assert!((shown - d["ellipse95_area_m2"].as_f64().unwrap()).abs() <= 1e-9 * shown);
    let text = c.find(Locator::Css("[data-testid='plan-area']")).await.unwrap().text().await.unwrap();
    let rounded = format!("{:.0}", d["area_m2"].as_f64().unwrap());
    assert!(text.replace('\u{202f}', "").starts_with(&rounded), "{text} vs {rounded}");
    let cost = c.find(Locator::Css("[data-testid='plan-cost']")).await.unwrap().text().await.unwrap();
    assert_eq!(cost, "—", "priced without a saved table");
    assert_eq!(c.find_all(Locator::Css("#scatter circle.impact")).await.unwrap().len(), 60, "one point per rocket");
    assert_eq!(c.find_all(Locator::Css("#scatter ellipse.paper-ellipse")).await.unwrap().len(), 1);
    assert_eq!(c.find_all(Locator::Css("#scatter ellipse.ellipse95")).await.unwrap().len(), 1);
    // The sentences on the two areas now give this plan's numbers: each area and the share of its
    // rockets inside (the paper's area fewer than 95 %, with its interval; the 95 % ellipse 95 %).
    let pct = |x: f64| format!("{} %", fmt(100.0 * x, 1));
    let paper_says = c.find(Locator::Css("[data-testid='paper-area-says']")).await.unwrap().text().await.unwrap();
    let share = d["area_share"].as_f64().unwrap();
    let [lo, hi] = [0, 1].map(|k| d["area_share_ci95"][k].as_f64().unwrap());
    assert!(share < 0.95 && lo < share && share < hi, "{d}");
    for want in [
        "the ellipse on the 95 % interval of range and the 95 % interval of drift".to_string(),
        format!("it is {} m²", fmt(d["area_m2"].as_f64().unwrap(), 0)),
        format!("holds {} of its rockets [95 % CI {}, {}]", pct(share), pct(lo), pct(hi)),
    ] {
        assert!(paper_says.contains(&want), "{paper_says:?} lacks {want:?}");
    }
    let ellipse_says = c.find(Locator::Css("[data-testid='ellipse95-says']")).await.unwrap().text().await.unwrap();
    let [lo, hi] = [0, 1].map(|k| d["ellipse95_share_ci95"][k].as_f64().unwrap());
    for want in [
        "the ellipse of the impacts' spread that holds 95 % of the rockets".to_string(),
        format!("it is {} m²", fmt(d["ellipse95_area_m2"].as_f64().unwrap(), 0)),
        format!("of further rockets it would hold {} to {}", pct(lo), pct(hi)),
    ] {
        assert!(ellipse_says.contains(&want), "{ellipse_says:?} lacks {want:?}");
    }
    // The aim point, at the requested range on the line of fire, and a legend inside the chart.
    let aim = c.find(Locator::Css("#scatter path.aim-point")).await.unwrap();
    assert_eq!(aim.attr("data-range-m").await.unwrap().as_deref(), Some("13700"));
    let entries = js(&c, "return [...document.querySelectorAll('#scatter .legend .legend-entry text')].map(t => t.textContent);").await;
    assert_eq!(entries, json!(["Plan 1", "paper's ellipse (on the 95 % intervals)", "95 % ellipse (holds 95 %)", "aim point"]));

    // A second plan overlays the first, submitted from the keyboard (Enter in a field).
    click(&c, "#q-nozzle option[value='HQ']").await;
    c.find(Locator::Id("seed")).await.unwrap().send_keys(&char::from(fantoccini::key::Key::Enter).to_string()).await.unwrap();
    c.wait().at_most(Duration::from_secs(120)).for_element(Locator::Css("tr[data-testid='plan-row']:nth-child(2)")).await.unwrap();
    // Beside the scatter, what drives the latest plan (from the design's linear surface).
    wait_for(&c, "#drivers rect[data-testid='driver-bar']", 30).await;
    assert_eq!(c.find_all(Locator::Css("#drivers rect[data-testid='driver-bar']")).await.unwrap().len(), 4);
    assert_eq!(c.find_all(Locator::Css("#scatter circle.impact")).await.unwrap().len(), 120);
    assert_eq!(c.find_all(Locator::Css("#scatter .legend-entry")).await.unwrap().len(), 5);
    let ids: Vec<String> = js(&c, "return [...document.querySelectorAll('tr[data-testid=plan-row]')].map(r => r.dataset.evaluation);")
        .await
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap().to_string())
        .collect();
    screenshot(&c, "plan.png").await;

    // Export: the first plan's impacts as CSV (the API's CSV, byte for byte), the scatter as SVG
    // (a standalone document with every point and the legend) and as PNG.
    click(&c, "tr[data-testid='plan-row'] [data-testid='impacts-csv']").await;
    let csv = downloaded(&downloads, &format!("impacts-evaluation-{id}.csv")).await;
    let api_csv = reqwest::Client::new()
        .get(format!("{base}/api/evaluations/{id}"))
        .header("accept", "text/csv")
        .send()
        .await
        .unwrap()
        .bytes()
        .await
        .unwrap();
    assert_eq!(csv, api_csv.to_vec(), "the downloaded CSV is not the API's");
    assert_eq!(String::from_utf8_lossy(&csv).lines().count(), 61, "a header and one line per rocket");
    // (Each export is named by what it shows: the name is on its button once made.)
    let file = async |button: &str| c.find(Locator::Css(button)).await.unwrap().attr("data-file").await.unwrap().expect("no file name");
    click(&c, "[data-export-svg='scatter']").await;
    let svg = String::from_utf8(downloaded(&downloads, &file("[data-export-svg='scatter']").await).await).unwrap();
    assert!(svg.starts_with("<?xml") && svg.contains("xmlns=\"http://www.w3.org/2000/svg\""), "{}", &svg[..200.min(svg.len())]);
    assert_eq!(svg.matches("class=\"impact\"").count(), 120);
    assert!(svg.contains("class=\"legend\"") && svg.contains("aim point") && svg.contains("<style>"));
    click(&c, "[data-export-png='scatter']").await;
    let png = downloaded(&downloads, &file("[data-export-png='scatter']").await).await;
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "not a PNG");
    // Twice the chart's 640 × 480 and its title lines above it (the SVG document's height): width
    // and height in the IHDR chunk.
    let root = &svg[svg.find("<svg").unwrap()..];
    let root = &root[..root.find('>').unwrap()];
    let height: u32 = root.split(" height=\"").nth(1).and_then(|h| h.split('"').next()).unwrap().parse().unwrap();
    assert!(height > 480, "no title above the chart: {root}");
    assert_eq!(u32::from_be_bytes(png[16..20].try_into().unwrap()), 1280);
    assert_eq!(u32::from_be_bytes(png[20..24].try_into().unwrap()), 2 * height);

    // Compared plans survive a reload: the same evaluations, read again.
    c.refresh().await.unwrap();
    wait_for(&c, "body[data-ready='true']", 20).await;
    wait_for_text(&c, "plan-news", "2 plan(s) kept from your last visit", 20).await;
    let after: Vec<String> = js(&c, "return [...document.querySelectorAll('tr[data-testid=plan-row]')].map(r => r.dataset.evaluation);")
        .await
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap().to_string())
        .collect();
    assert_eq!(after, ids);
    assert_eq!(c.find_all(Locator::Css("#scatter circle.impact")).await.unwrap().len(), 120);
    wait_for(&c, "#drivers rect[data-testid='driver-bar']", 30).await;

    // Bad values: the note sits under the field, in plain words, and what was typed stays.
    set_value(&c, "samples", "").await;
    click(&c, "#evaluate").await;
    let said = error_beside(&c, "samples").await;
    assert_eq!(said, "Enter how many rockets to fly, a whole number.");
    set_value(&c, "samples", "2").await;
    click(&c, "#evaluate").await;
    wait_for(&c, "#samples-error", 10).await;
    let said = error_beside(&c, "samples").await;
    assert!(said.contains("between 4 and 100\u{202f}000"), "{said}");
    assert!(!said.contains("invalid type") && !said.contains("line 1"), "{said}");
    assert_eq!(c.find(Locator::Id("samples")).await.unwrap().prop("value").await.unwrap().as_deref(), Some("2"));
    assert!(c.find(Locator::Css("#message[hidden]")).await.is_ok(), "the error went to the banner");
    // A word where a number goes, in the range field: refused before anything is sent.
    set_value(&c, "samples", "60").await;
    js(&c, "document.getElementById('range-m').value = ''; return null;").await;
    click(&c, "#evaluate").await;
    assert_eq!(error_beside(&c, "range-m").await, "Enter the target range in metres.");
    assert!(c.find(Locator::Id("samples-error")).await.is_err(), "a corrected field keeps its error");
    set_value(&c, "range-m", "13700").await;

    // Costs and the optimum: save the example table; the plans are priced by it, with its version.
    click(&c, "#tab-cost").await;
    wait_for(&c, "#lvl-3-2-cost", 10).await;
    save_new_table(&c).await;
    let table = get(&format!("{base}/api/cost-tables")).await["cost_tables"][0].clone();
    let level_cost = |step: &str, level: &str| -> f64 {
        let s = table["table"]["steps"].as_array().unwrap().iter().find(|s| s["step"] == step).unwrap();
        s["levels"].as_array().unwrap().iter().find(|l| l["level"] == level).unwrap()["cost"].as_f64().unwrap()
    };
    let plan1_cost =
        ["warhead", "warhead_chamber", "propellant"].iter().map(|s| level_cost(s, "LQ")).sum::<f64>() + level_cost("nozzle", "SQ");
    click(&c, "#tab-plan").await;
    let pricing = c.find(Locator::Id("plans-pricing")).await.unwrap().text().await.unwrap();
    assert!(pricing.contains("“plant A”, version 1"), "{pricing}");
    let cell = c.find(Locator::Css("[data-testid='plan-cost']")).await.unwrap();
    assert_eq!(attr_f64(&cell, "data-value").await, plan1_cost);
    assert_eq!(cell.attr("data-table-version").await.unwrap().as_deref(), Some("1"));
    click(&c, "#tab-cost").await;

    set_value(&c, "target-area", "-5").await;
    click(&c, "#solve").await;
    wait_for(&c, "#target-area-error", 10).await;
    let said = error_beside(&c, "target-area").await;
    assert!(said.starts_with("Must be a finite number > 0"), "{said}");
    assert_eq!(c.find(Locator::Id("target-area")).await.unwrap().prop("value").await.unwrap().as_deref(), Some("-5"));
    // The area select says which area a target is on.
    let says = c.find(Locator::Id("area-kind-says")).await.unwrap().text().await.unwrap();
    assert!(says.starts_with("The paper's area: the ellipse on the 95 % interval of range and"), "{says}");
    assert!(says.contains("it holds fewer than 95 % of the rockets"), "{says}");
    click(&c, "#area-kind option[value='ellipse95']").await;
    let says = c.find(Locator::Id("area-kind-says")).await.unwrap().text().await.unwrap();
    assert!(says.contains("the ellipse of the impacts' spread that holds 95 % of the rockets"), "{says}");
    click(&c, "#area-kind option[value='paper']").await;

    set_value(&c, "target-area", "60000").await;
    set_value(&c, "goal-samples", "60").await;
    click(&c, "#solve").await;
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
    // The news is under Solve, in view.
    let news = wait_for_text(&c, "solve-news", "Solved (version", 10).await;
    assert!(news.contains(&format!("{} EUR per rocket", fmt(r["cost"].as_f64().unwrap(), 2))), "{news}");
    let (button, said) = (rect(&c, "solve").await, rect(&c, "solve-news").await);
    assert!(said[0] >= button[1] && said[0] - button[1] < 120.0, "the news is {} px below Solve", said[0] - button[1]);
    // What drives the chosen mix: one bar per characteristic, the nozzle first.
    let bars = c.find_all(Locator::Css("#solution-drivers rect[data-testid='driver-bar']")).await.unwrap();
    assert_eq!(bars.len(), 4);
    assert_eq!(bars[0].attr("data-name").await.unwrap().as_deref(), Some("nozzle"));
    let shown_cost = attr_f64(&c.find(Locator::Css("[data-testid='solution-cost']")).await.unwrap(), "data-value").await;
    assert_eq!(shown_cost, r["cost"].as_f64().unwrap());
    let levels = c.find_all(Locator::Css("td[data-testid='mix-level']")).await.unwrap();
    for (cell, step) in levels.iter().zip(["warhead", "warhead_chamber", "propellant", "nozzle"]) {
        assert_eq!(cell.text().await.unwrap(), r["mix"][step].as_str().unwrap(), "{step}");
    }
    // "Optimal" in one line; the proof's figures folded away until asked for.
    let optimal = c.find(Locator::Id("solution-optimal")).await.unwrap().text().await.unwrap();
    assert!(optimal.starts_with("Proved optimal: no other mix of the levels in cost table “plant A” version 1 costs less"), "{optimal}");
    assert_eq!(js(&c, "return document.getElementById('proof-details').open;").await, json!(false));
    click(&c, "#proof-details summary").await;
    let bound = c.find(Locator::Css("[data-testid='proof-lower-bound']")).await.unwrap().text().await.unwrap();
    assert!(bound.starts_with(&fmt(r["lower_bound"].as_f64().unwrap(), 2)), "{bound}");
    // The trade-off: every point, the target, and the chosen mix and runner-up labelled, with a legend.
    let points = c.find_all(Locator::Css("#tradeoff .tradeoff-point")).await.unwrap();
    assert_eq!(points.len(), r["tradeoff"].as_array().unwrap().len());
    assert_eq!(c.find_all(Locator::Css("#tradeoff circle.chosen")).await.unwrap().len(), 1);
    assert_eq!(c.find_all(Locator::Css("#tradeoff line.target-line")).await.unwrap().len(), 1);
    let chosen = c.find(Locator::Css("#tradeoff text.point-label[data-kind='chosen']")).await.unwrap().text().await.unwrap();
    assert_eq!(chosen, format!("chosen: {}", fmt(r["cost"].as_f64().unwrap(), 2)));
    if !r["runner_up"].is_null() {
        let label = c.find(Locator::Css("#tradeoff text.point-label[data-kind='runner-up']")).await.unwrap().text().await.unwrap();
        assert_eq!(label, format!("runner-up: {}", fmt(r["runner_up"]["cost"].as_f64().unwrap(), 2)));
        assert_eq!(c.find_all(Locator::Css("#tradeoff .runner-up")).await.unwrap().len(), 1);
    }
    assert!(c.find(Locator::Css("#tradeoff .legend")).await.is_ok());
    // The trade-off chart as SVG.
    click(&c, "[data-export-svg='tradeoff']").await;
    let svg = String::from_utf8(downloaded(&downloads, &file("[data-export-svg='tradeoff']").await).await).unwrap();
    assert_eq!(svg.matches("tradeoff-point").count(), points.len());

    // A new version of the table through the page re-solves the goal; the history shows both,
    // and the plans are priced by the new version.
    set_value(&c, "lvl-3-2-cost", "90").await;
    click(&c, "#save-table").await;
    c.wait().at_most(Duration::from_secs(30)).for_element(Locator::XPath("//li[@data-testid='history-entry'][2]")).await.unwrap();
    let h = get(&format!("{base}/api/optimisations/{gid}/history")).await;
    assert_eq!(h["versions"].as_array().unwrap().len(), 2);
    c.wait()
        .at_most(Duration::from_secs(60))
        .for_element(Locator::XPath("//dd[@data-testid='fact-confirming-monte-carlo' and contains(., 'm²')]"))
        .await
        .unwrap();
    js(&c, "window.scrollTo(0, 0); return null;").await;
    screenshot(&c, "optimum.png").await;
    click(&c, "#tab-plan").await;
    let cells = c.find_all(Locator::Css("[data-testid='plan-cost']")).await.unwrap();
    assert_eq!(cells[0].attr("data-table-version").await.unwrap().as_deref(), Some("2"));
    assert_eq!(attr_f64(&cells[0], "data-value").await, plan1_cost, "plan 1 has no nozzle HQ: its cost is unchanged");
    let plan2_cost = ["warhead", "warhead_chamber", "propellant"].iter().map(|s| level_cost(s, "LQ")).sum::<f64>() + 90.0;
    assert_eq!(attr_f64(&cells[1], "data-value").await, plan2_cost, "plan 2's nozzle HQ at the new cost");
    c.close().await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs /usr/bin/chromium and /usr/bin/chromedriver (Debian's chromium, chromium-driver; .ci/run installs them and runs this with --ignored)"]
async fn the_page_asks_for_the_token_says_when_it_is_wrong_and_follows_the_tabs_pattern() {
    let base = start_server("token", Some("s3cret")).await;
    let Browser { c, _driver, .. } = browser("token").await;
    c.goto(&base).await.unwrap();
    // A wrong token: the dialog stays, and says so.
    let input = wait_for(&c, "dialog[open] #token-input", 20).await;
    input.send_keys("wrong").await.unwrap();
    click(&c, "#token-ok").await;
    let said = wait_for_text(&c, "token-error", "refused that token", 10).await;
    assert!(said.contains("Check it"), "{said}");
    assert!(c.find(Locator::Css("dialog[open]")).await.is_ok());
    assert_eq!(c.find(Locator::Id("token-input")).await.unwrap().attr("aria-invalid").await.unwrap().as_deref(), Some("true"));
    set_value(&c, "token-input", "s3cret").await;
    click(&c, "#token-ok").await;
    wait_for(&c, "body[data-ready='true']", 20).await;
    // The lists loaded with the token, and no error is shown.
    assert!(c.find(Locator::Css("#message[hidden]")).await.is_ok());
    let stored = js(&c, "return sessionStorage.getItem('tolplan-token')").await;
    assert_eq!(stored, json!("s3cret"));
    // A reload keeps it for the session: no second prompt.
    c.refresh().await.unwrap();
    wait_for(&c, "body[data-ready='true']", 20).await;
    assert!(c.find(Locator::Css("dialog[open]")).await.is_err());

    // The views are ARIA tabs: roles, one tab in the tab order, arrows, Home and End move between them.
    let roles = js(
        &c,
        "const t = [...document.querySelectorAll('[role=tablist] [role=tab]')];
         return t.map(e => [e.id, e.getAttribute('aria-selected'), e.tabIndex, document.getElementById(e.getAttribute('aria-controls')).getAttribute('role'),
                            document.getElementById(e.getAttribute('aria-controls')).getAttribute('aria-labelledby')]);",
    )
    .await;
    assert_eq!(
        roles,
        json!([
            ["tab-plan", "true", 0, "tabpanel", "tab-plan"],
            ["tab-cost", "false", -1, "tabpanel", "tab-cost"],
            ["tab-capability", "false", -1, "tabpanel", "tab-capability"],
            ["tab-design", "false", -1, "tabpanel", "tab-design"]
        ])
    );
    js(&c, "document.getElementById('tab-plan').focus(); return null;").await;
    let key = |k: fantoccini::key::Key| char::from(k).to_string();
    c.active_element().await.unwrap().send_keys(&key(fantoccini::key::Key::Right)).await.unwrap();
    let state = js(&c, "return [document.activeElement.id, document.getElementById('tab-cost').getAttribute('aria-selected'), document.getElementById('cost-view').hidden, document.getElementById('plan-view').hidden, document.getElementById('tab-cost').tabIndex];").await;
    assert_eq!(state, json!(["tab-cost", "true", false, true, 0]));
    c.active_element().await.unwrap().send_keys(&key(fantoccini::key::Key::Home)).await.unwrap();
    let state = js(&c, "return [document.activeElement.id, document.getElementById('plan-view').hidden];").await;
    assert_eq!(state, json!(["tab-plan", false]));
    c.active_element().await.unwrap().send_keys(&key(fantoccini::key::Key::Left)).await.unwrap();
    let state =
        js(&c, "return [document.activeElement.id, document.getElementById(document.activeElement.getAttribute('aria-controls')).hidden];")
            .await;
    assert_eq!(state, json!(["tab-design", false]), "Left wraps from the first tab to the last");

    // At a tablet's size the two columns stack and nothing runs off the side.
    c.set_window_size(820, 1180).await.unwrap();
    fits_width(&c, "820 px").await;
    // Every control has a label (a <label for>, or an aria-label).
    let unlabelled = js(
        &c,
        "return [...document.querySelectorAll('input, select')].filter(e => !e.getAttribute('aria-label') && !document.querySelector(`label[for=\"${e.id}\"]`)).map(e => e.id)",
    )
    .await;
    assert_eq!(unlabelled, json!([]), "controls without a label");
    c.close().await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs /usr/bin/chromium and /usr/bin/chromedriver (Debian's chromium, chromium-driver; .ci/run installs them and runs this with --ignored)"]
async fn a_monte_carlo_goal_shows_its_progress_under_solve_fits_a_phone_and_prints_its_report() {
    let base = start_server("report", None).await;
    let Browser { c, _driver, .. } = browser("report").await;
    c.goto(&base).await.unwrap();
    wait_for(&c, "body[data-ready='true']", 20).await;
    // A plan, so that the phone layout is checked with its table and chart.
    set_value(&c, "samples", "40").await;
    click(&c, "#evaluate").await;
    wait_for(&c, "tr[data-testid='plan-row']", 120).await;

    click(&c, "#tab-cost").await;
    wait_for(&c, "#lvl-3-2-cost", 10).await;
    save_new_table(&c).await;
    click(&c, "#surface-method option[value='monte_carlo']").await;
    set_value(&c, "goal-samples", "200").await;
    // Record what the status under Solve shows while the surface is built.
    js(
        &c,
        "window.seen = [];
         const box = document.getElementById('solve-status');
         // (+1 px: scrolled just into view, its box may end a fraction of a pixel past the window.)
         new MutationObserver(() => window.seen.push({ progress: !document.getElementById('goal-progress').hidden,
             text: box.textContent.replace(/\\s+/g, ' ').trim(), top: box.getBoundingClientRect().top,
             in_view: box.getBoundingClientRect().bottom <= window.innerHeight + 1, bottom: box.getBoundingClientRect().bottom, height: window.innerHeight, scroll: window.scrollY }))
           .observe(box, { subtree: true, childList: true, characterData: true, attributes: true });
         return null;",
    )
    .await;
    assert_eq!(c.find(Locator::Id("solve-status")).await.unwrap().attr("aria-live").await.unwrap().as_deref(), Some("polite"));
    click(&c, "#solve").await;
    wait_for_text(&c, "solve-news", "Solved (version", 240).await;
    let seen = js(&c, "return window.seen;").await;
    let with_progress: Vec<&Value> =
        seen.as_array().unwrap().iter().filter(|s| s["progress"] == true && s["text"].as_str().unwrap().contains(" runs")).collect();
    assert!(!with_progress.is_empty(), "no progress was shown under Solve: {seen}");
    let solve = rect(&c, "solve").await;
    for s in &with_progress {
        assert_eq!(s["in_view"], true, "the progress was off screen: {s} of {seen}");
        let below = s["top"].as_f64().unwrap() - solve[1];
        assert!((0.0..120.0).contains(&below), "the progress was {below} px below Solve: {s}");
    }
    let goals = get(&format!("{base}/api/optimisations")).await;
    let gid = goals["optimisations"][0]["id"].as_i64().unwrap();
    let g = settled(&c, &base, gid).await;
    let v = &g["solution"];
    let r = &v["result"];
    assert_eq!(g["surface"]["runs_total"].as_i64().unwrap(), g["surface"]["runs_done"].as_i64().unwrap());

    // A phone: 360 px wide, both views, with a plan, a solution and their tables.
    c.set_window_size(360, 800).await.unwrap();
    let width = js(&c, "return window.innerWidth;").await;
    assert_eq!(width, json!(360), "the window is not 360 px wide");
    fits_width(&c, "360 px").await;
    js(&c, "document.getElementById('scatter-figure').scrollIntoView(); return null;").await;
    screenshot(&c, "phone.png").await;
    click(&c, "#tab-cost").await;
    c.set_window_size(1280, 1700).await.unwrap();

    // The printable report opens in a new window from the solution.
    let before = c.windows().await.unwrap();
    click(&c, "#open-report").await;
    let mut report = None;
    for _ in 0..100 {
        report = c.windows().await.unwrap().into_iter().find(|w| !before.contains(w));
        if report.is_some() {
            break;
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    c.switch_to_window(report.expect("no report window")).await.unwrap();
    wait_for(&c, "body[data-ready='true']", 20).await;
    let url = c.current_url().await.unwrap();
    assert!(url.as_str().ends_with(&format!("report.html?goal={gid}&version={}", v["version"])), "{url}");
    let text = |id: &'static str| {
        let c = c.clone();
        async move { c.find(Locator::Id(id)).await.unwrap_or_else(|e| panic!("#{id}: {e}")).text().await.unwrap() }
    };
    let run = get(&format!("{base}/api/evaluations/{}", v["confirmation"]["evaluation_id"])).await;
    let cur = r["currency"].as_str().unwrap();
    let lead = text("report-lead").await;
    assert!(lead.contains(&format!("costs {} {cur} per rocket", fmt(r["cost"].as_f64().unwrap(), 2))), "{lead}");
    assert!(text("report-optimal").await.starts_with("Proved optimal"));
    // The mix, level by level, as the solution has it.
    let levels = c.find_all(Locator::Css("td[data-testid='report-level']")).await.unwrap();
    assert_eq!(levels.len(), 4);
    for (cell, step) in levels.iter().zip(["warhead", "warhead_chamber", "propellant", "nozzle"]) {
        assert_eq!(cell.text().await.unwrap(), r["mix"][step].as_str().unwrap(), "{step}");
    }
    // Both areas with their intervals, predicted and confirmed.
    let p = &r["predicted"];
    let areas = text("report-areas").await;
    for (area, ci) in [("paper_area_m2", "paper_area_ci95_m2"), ("ellipse95_area_m2", "ellipse95_area_ci95_m2")] {
        let want = format!(
            "{} m² [95 % CI {}, {}]",
            fmt(p[area].as_f64().unwrap(), 0),
            fmt(p[ci][0].as_f64().unwrap(), 0),
            fmt(p[ci][1].as_f64().unwrap(), 0)
        );
        assert!(areas.contains(&want), "{want} not in {areas}");
    }
    let d = &run["result"]["dispersion"];
    let confirmation = text("report-confirmation").await;
    // The rockets it flew: at most the goal's 200, stopping at its precision (the first check, 100).
    let flown = run["result"]["samples"].as_u64().unwrap();
    let said = if flown < 200 { format!("{flown} rockets (of at most 200: it stopped at its precision)") } else { "200 rockets".into() };
    assert!(confirmation.contains(&format!("{said}, seed {}", run["request"]["seed"])), "{confirmation}");
    let ci = &d["area_ci95_m2"];
    let want = format!(
        "{} m² [95 % CI {}, {}]",
        fmt(d["area_m2"].as_f64().unwrap(), 0),
        fmt(ci[0].as_f64().unwrap(), 0),
        fmt(ci[1].as_f64().unwrap(), 0)
    );
    assert!(confirmation.contains(&want), "{want} not in {confirmation}");
    assert!(confirmation.contains("one-sided 95 %"), "{confirmation}");
    // The runner-up, the inputs with the model version and seeds, the design, the table's version.
    let runner_up = text("report-runner-up").await;
    if r["runner_up"].is_null() {
        assert!(runner_up.starts_with("None"), "{runner_up}");
    } else {
        assert!(runner_up.contains(&format!("{} {cur} per rocket", fmt(r["runner_up"]["cost"].as_f64().unwrap(), 2))), "{runner_up}");
    }
    let model = c.find(Locator::Css("[data-testid='report-inputs-model-version']")).await.unwrap().text().await.unwrap();
    assert_eq!(model, run["request"]["model_version"].as_str().unwrap());
    assert_eq!(model, "tolplan-model-4");
    let seed = c.find(Locator::Css("[data-testid='report-inputs-seed']")).await.unwrap().text().await.unwrap();
    assert_eq!(seed, format!("{} (surface); confirming run the surface's", g["request"]["seed"]));
    let inputs = text("report-inputs").await;
    assert!(inputs.contains("Monte Carlo, one run per characteristic, 200 rockets per run"), "{inputs}");
    assert!(inputs.contains(&format!("{} m² (paper's area)", fmt(60000.0, 0))), "{inputs}");
    let reference = get(&format!("{base}/api/rockets/reference")).await;
    let design = text("report-design").await;
    assert_eq!(design, format!("{} (the built-in reference rocket): 4 characteristics.", reference["design"]["name"].as_str().unwrap()));
    assert_eq!(c.find_all(Locator::Css("#report-characteristics tbody tr")).await.unwrap().len(), 4);
    let table = text("report-table").await;
    assert!(table.starts_with(&format!("“plant A”, version {}", v["cost_table_version"])), "{table}");
    assert_eq!(
        c.find_all(Locator::Css("#tradeoff .tradeoff-point")).await.unwrap().len(),
        r["tradeoff"].as_array().unwrap().len(),
        "the trade-off chart"
    );
    screenshot(&c, "report.png").await;
    // It prints: a PDF of a few pages, without the page's buttons (hidden in print).
    let pdf = c.print(fantoccini::wd::PrintConfiguration::default()).await.unwrap();
    assert!(pdf.starts_with(b"%PDF-"), "not a PDF");
    let pages =
        String::from_utf8_lossy(&pdf).matches("/Type /Page\n").count() + String::from_utf8_lossy(&pdf).matches("/Type /Page/").count();
    let hidden = js(&c, "return [...document.styleSheets].flatMap(s => [...s.cssRules]).filter(r => r.media && r.media.mediaText === 'print').map(r => r.cssText).join(' ');").await;
    assert!(hidden.as_str().unwrap().contains(".no-print"), "print styles: {hidden}");
    assert!((1..=6).contains(&pages), "the report printed to {pages} pages");
    c.close().await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs /usr/bin/chromium and /usr/bin/chromedriver (Debian's chromium, chromium-driver; .ci/run installs them and runs this with --ignored)"]
async fn the_eight_characteristic_example_is_planned_and_solved_through_the_page() {
    let base = start_server("eight", None).await;
    let Browser { c, _driver, .. } = browser("eight").await;
    c.goto(&base).await.unwrap();
    wait_for(&c, "body[data-ready='true']", 20).await;
    // The reference design: four rows, with their limits.
    assert_eq!(c.find_all(Locator::Css("#quality-grid select")).await.unwrap().len(), 4);
    let nozzle_spec = c.find(Locator::Css("#q-nozzle ~ [data-testid='spec-limits']")).await.unwrap().text().await.unwrap();
    assert_eq!(nozzle_spec, "±0.1146 °");

    // Pick the example: it is stored as a rocket, and every form is rebuilt from its characteristics.
    click(&c, "#rocket option[value='example']").await;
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
    click(&c, "#q-impulse option[value='HQ']").await;
    set_value(&c, "cpk-nozzle", "0.7").await;
    click(&c, "#evaluate").await;
    wait_for(&c, "tr[data-testid='plan-row']", 120).await;
    let id: i64 =
        c.find(Locator::Css("tr[data-testid='plan-row']")).await.unwrap().attr("data-evaluation").await.unwrap().unwrap().parse().unwrap();
    let e = get(&format!("{base}/api/evaluations/{id}")).await;
    assert_eq!(e["request"]["rocket_id"], rocket_id);
    assert_eq!(e["request"]["mix"]["impulse"], "HQ");
    assert_eq!(e["request"]["mix"]["nozzle"], json!({ "level": "LQ", "cpk": 0.7 }));
    assert_eq!(e["result"]["characteristics"].as_array().unwrap().len(), 8);
    // The design and its plan are kept over a reload.
    c.refresh().await.unwrap();
    wait_for(&c, "body[data-ready='true']", 20).await;
    assert_eq!(c.find(Locator::Id("rocket")).await.unwrap().prop("value").await.unwrap(), Some(rocket_id.to_string()));
    wait_for(&c, &format!("tr[data-testid='plan-row'][data-evaluation='{id}']"), 20).await;

    // Costs: the example's table (eight characteristics, 3–5 levels each) is offered; save, solve.
    click(&c, "#tab-cost").await;
    wait_for(&c, ".step-levels[data-step='impulse'] .level-row:nth-of-type(5)", 20).await;
    assert_eq!(c.find_all(Locator::Css(".step-levels")).await.unwrap().len(), 8);
    set_value(&c, "table-name", "eight").await;
    save_new_table(&c).await;
    set_value(&c, "target-area", "90000").await;
    set_value(&c, "goal-samples", "60").await;
    click(&c, "#solve").await;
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

/// A sheet goal once its confirming run is done, with the page showing that version and the run's
/// reading of the flown condition (the page stops following the goal then).
async fn sheet_settled(c: &Client, base: &str, gid: i64) -> Value {
    for _ in 0..2400 {
        let g = get(&format!("{base}/api/optimisations/{gid}")).await;
        let s = &g["solution"];
        if s["confirmation"]["state"] == "done" && s["confirmation"]["sheet_verdict"].is_object() {
            let version = format!("version {} ", s["version"]);
            let texts = js(
                c,
                "const f = document.querySelector(\"[data-testid='fact-confirming-monte-carlo']\");
                 return [document.getElementById('solution-version').textContent, f ? f.textContent : '', document.getElementById('sheet-verdict-box').hidden];",
            )
            .await;
            let (shown, run) = (texts[0].as_str().unwrap_or(""), texts[1].as_str().unwrap_or(""));
            if shown.starts_with(&version) && run.contains(" rockets at ") && texts[2] == false {
                tokio::time::sleep(Duration::from_millis(600)).await;
                return g;
            }
        }
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    panic!("sheet goal {gid} did not settle on the page");
}

/// What the page (or the report) shows in each cell of a requirement × condition table.
async fn sheet_cells(c: &Client, css: &str) -> Vec<Value> {
    js(
        c,
        &format!(
            "return [...document.querySelectorAll(\"{css}\")].map(td => ({{ requirement: Number(td.dataset.requirement),
                condition: td.dataset.condition, binding: td.classList.contains('binding'),
                marked: td.querySelector('.binds-mark') !== null && td.textContent.includes('binds'), text: td.textContent }}));"
        ),
    )
    .await
    .as_array()
    .unwrap()
    .clone()
}

/// The binding cell of `cells` (the page's or the report's), which must be the only one marked.
fn the_binding_cell<'a>(cells: &'a [Value], what: &str) -> &'a Value {
    let binding: Vec<&Value> = cells.iter().filter(|s| s["binding"] == true).collect();
    assert_eq!(binding.len(), 1, "{what}: not exactly one binding cell: {cells:?}");
    assert_eq!(cells.iter().filter(|s| s["marked"] == true).count(), 1, "{what}: the word \"binds\" is not in exactly one cell: {cells:?}");
    assert_eq!(binding[0]["marked"], true, "{what}: the binding cell does not say so in words: {:?}", binding[0]);
    binding[0]
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs /usr/bin/chromium and /usr/bin/chromedriver (Debian's chromium, chromium-driver; .ci/run installs them and runs this with --ignored)"]
async fn a_requirement_sheet_is_written_in_the_editor_and_its_binding_cell_shown_on_the_page_and_in_the_report() {
    let base = start_server("sheet", None).await;
    let Browser { c, _driver, .. } = browser("sheet").await;
    c.goto(&base).await.unwrap();
    wait_for(&c, "body[data-ready='true']", 20).await;
    click(&c, "#tab-cost").await;
    wait_for(&c, "#lvl-3-2-cost", 10).await;
    save_new_table(&c).await;

    // A target area is the default; the sheet's editor shows once chosen, in place of the area's fields.
    assert_eq!(c.find(Locator::Id("goal-kind")).await.unwrap().prop("value").await.unwrap().as_deref(), Some("area"));
    assert!(c.find(Locator::Css("#sheet-fields[hidden]")).await.is_ok());
    click(&c, "#goal-kind option[value='sheet']").await;
    wait_for(&c, "#sheet-fields:not([hidden])", 5).await;
    assert!(c.find(Locator::Css("#area-fields[hidden]")).await.is_ok());

    // Two conditions (the row offered, and one added) and two requirements, both per range.
    set_value(&c, "cond-0-name", "13.7 km").await;
    set_value(&c, "cond-0-range", "13700").await;
    click(&c, "#add-condition").await;
    set_value(&c, "cond-1-name", "20 km").await;
    set_value(&c, "cond-1-range", "20000").await;
    click(&c, "#req-0-kind option[value='cep']").await;
    wait_for(&c, "#req-0-limit", 5).await;
    assert!(c.find(Locator::Id("req-0-per")).await.is_err(), "a CEP is in metres only");
    click(&c, "#req-0-kind option[value='pe_range']").await;
    click(&c, "#req-0-per option[value='range']").await;
    set_value(&c, "req-0-limit", "0.0055").await;
    click(&c, "#add-requirement").await;
    click(&c, "#req-1-kind option[value='pe_deflection']").await;
    click(&c, "#req-1-per option[value='m']").await;
    click(&c, "#req-1-per option[value='range']").await;
    assert_eq!(c.find_all(Locator::Css("[data-testid='condition-row']")).await.unwrap().len(), 2);
    assert_eq!(c.find_all(Locator::Css("[data-testid='requirement-row']")).await.unwrap().len(), 2);
    js(&c, "document.getElementById('goal-form').scrollIntoView(); return null;").await;
    screenshot(&c, "sheet-editor.png").await;
    // A limit the server refuses: its words under that field, nothing typed cleared.
    set_value(&c, "req-1-limit", "-0.003").await;
    click(&c, "#solve").await;
    wait_for(&c, "#req-1-limit-error", 20).await;
    let said = error_beside(&c, "req-1-limit").await;
    assert!(said.starts_with("Must be a finite number > 0"), "{said}");
    assert!(c.find(Locator::Css("#message[hidden]")).await.is_ok(), "the error went to the banner");
    assert_eq!(c.find(Locator::Id("cond-1-range")).await.unwrap().prop("value").await.unwrap().as_deref(), Some("20000"));
    set_value(&c, "req-1-limit", "0.003").await;
    click(&c, "#solve").await;
    wait_for(&c, "#sheet-answer:not([hidden]) td[data-testid='sheet-cell']", 120).await;
    wait_for_text(&c, "solve-news", "Solved (version", 60).await;
    let goals = get(&format!("{base}/api/optimisations")).await;
    let gid = goals["optimisations"][0]["id"].as_i64().unwrap();
    let g = sheet_settled(&c, &base, gid).await;

    // The goal the page posted.
    assert_eq!(
        g["request"]["requirements"],
        json!([{ "kind": "pe_range", "max_fraction_of_range": 0.0055 }, { "kind": "pe_deflection", "max_fraction_of_range": 0.003 }])
    );
    let conditions: Vec<(String, f64)> = g["request"]["conditions"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| (c["name"].as_str().unwrap().to_string(), c["range_m"].as_f64().unwrap()))
        .collect();
    assert_eq!(conditions, [("13.7 km".to_string(), 13700.0), ("20 km".to_string(), 20000.0)]);
    let r = &g["solution"]["result"];
    assert_eq!(
        (r["plan"].as_str(), r["feasible"].as_bool(), r["proved_optimal"].as_bool()),
        (Some("requirements"), Some(true), Some(true)),
        "{r}"
    );

    // The table: a row per requirement, a column per condition, every cell the API's, one binding.
    let cells = r["sheet"]["cells"].as_array().unwrap();
    assert_eq!(cells.len(), 4, "two requirements in two conditions");
    assert_eq!(c.find_all(Locator::Css("#sheet-table tbody tr")).await.unwrap().len(), 2);
    let heads: Vec<String> = js(
        &c,
        "return [...document.querySelectorAll(\"#sheet-table th[data-testid='sheet-condition']\")].map(th => th.firstChild.textContent);",
    )
    .await
    .as_array()
    .unwrap()
    .iter()
    .map(|v| v.as_str().unwrap().to_string())
    .collect();
    assert_eq!(heads, ["13.7 km", "20 km"]);
    let shown = sheet_cells(&c, "#sheet-table td[data-testid='sheet-cell']").await;
    assert_eq!(shown.len(), cells.len());
    for cell in cells {
        let at = |s: &&Value| s["requirement"] == cell["requirement"] && s["condition"] == cell["condition"];
        let s = shown.iter().find(at).unwrap_or_else(|| panic!("no cell on the page for {cell}"));
        let text = s["text"].as_str().unwrap();
        let m = |k: &str| format!("{} m", fmt(cell[k].as_f64().unwrap(), 1));
        for want in [m("predicted"), format!("limit {}", m("limit")), format!("margin {}", m("margin"))] {
            assert!(text.contains(&want), "{text:?} lacks {want:?} ({cell})");
        }
    }
    let api_binds: Vec<&Value> = cells.iter().filter(|c| c["binds"] == true).collect();
    assert_eq!(api_binds.len(), 1, "{cells:?}");
    let binding = the_binding_cell(&shown, "the page");
    assert_eq!((&binding["requirement"], &binding["condition"]), (&api_binds[0]["requirement"], &api_binds[0]["condition"]));
    // The mix, its cost and "proved optimal".
    let levels = c.find_all(Locator::Css("td[data-testid='sheet-mix-level']")).await.unwrap();
    assert_eq!(levels.len(), 4);
    for (cell, step) in levels.iter().zip(["warhead", "warhead_chamber", "propellant", "nozzle"]) {
        assert_eq!(cell.text().await.unwrap(), r["mix"][step].as_str().unwrap(), "{step}");
    }
    assert_eq!(
        attr_f64(&c.find(Locator::Css("[data-testid='solution-cost']")).await.unwrap(), "data-value").await,
        r["cost"].as_f64().unwrap()
    );
    let optimal = c.find(Locator::Id("solution-optimal")).await.unwrap().text().await.unwrap();
    assert!(
        optimal.starts_with(
            "Proved optimal: no other mix of the levels in cost table “plant A” version 1 costs less and meets every requirement"
        ),
        "{optimal}"
    );
    // The confirming run flew the binding condition: each of its cells, flown against the model.
    let sv = &g["solution"]["confirmation"]["sheet_verdict"];
    assert_eq!(sv["condition"], api_binds[0]["condition"]);
    assert_eq!(r["confirm_condition"], api_binds[0]["condition"]);
    let rows = c.find_all(Locator::Css("#sheet-verdict tr[data-testid='verdict-row']")).await.unwrap();
    assert_eq!(rows.len(), sv["cells"].as_array().unwrap().len());
    let differs = sv["cells"].as_array().unwrap().iter().filter(|c| c["model_differs"] == true).count();
    assert_eq!(c.find_all(Locator::Css("#sheet-verdict [data-testid='model-differs']")).await.unwrap().len(), differs);
    let caption = c.find(Locator::Id("sheet-verdict-caption")).await.unwrap().text().await.unwrap();
    assert!(caption.contains(sv["condition"].as_str().unwrap()), "{caption}");
    for (row, cell) in rows.iter().zip(sv["cells"].as_array().unwrap()) {
        let text = row.text().await.unwrap();
        let shown = |value: &Value, ci: &Value| {
            let m = |v: &Value| fmt(v.as_f64().unwrap(), 1);
            format!("{} m [{} m, {} m]", m(value), m(&ci[0]), m(&ci[1]))
        };
        let want = shown(&cell["flown"], &cell["flown_ci95"]);
        assert!(text.contains(&want), "{text:?} lacks {want:?}");
        // The controlled estimate the verdict is judged on, first.
        let want = format!("{} controlled", shown(&cell["controlled"]["value"], &cell["controlled"]["ci95"]));
        assert!(text.contains(&want), "{text:?} lacks {want:?}");
    }
    // Neither the area's marginals nor its charts are shown for a sheet.
    assert!(c.find(Locator::Css("#tradeoff-figure[hidden]")).await.is_ok());
    assert!(c.find(Locator::Css("#solution-drivers-figure[hidden]")).await.is_ok());
    js(&c, "document.getElementById('solution').scrollIntoView(); return null;").await;
    screenshot(&c, "sheet.png").await;

    // On a phone, the editor and the table fit (the table scrolls in its own box).
    c.set_window_size(360, 800).await.unwrap();
    fits_width(&c, "360 px, a sheet").await;
    click(&c, "#tab-cost").await;
    c.set_window_size(1280, 1700).await.unwrap();

    // The printable report carries the same table.
    let before = c.windows().await.unwrap();
    click(&c, "#open-report").await;
    let mut report = None;
    for _ in 0..100 {
        report = c.windows().await.unwrap().into_iter().find(|w| !before.contains(w));
        if report.is_some() {
            break;
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    c.switch_to_window(report.expect("no report window")).await.unwrap();
    wait_for(&c, "body[data-ready='true']", 20).await;
    assert!(c.find(Locator::Css("#report:not([hidden])")).await.is_ok(), "the report was not made");
    let in_report = sheet_cells(&c, "#report-sheet td[data-testid='report-sheet-cell']").await;
    assert_eq!(in_report.len(), cells.len());
    let binding = the_binding_cell(&in_report, "the report");
    assert_eq!((&binding["requirement"], &binding["condition"]), (&api_binds[0]["requirement"], &api_binds[0]["condition"]));
    assert_eq!(c.find_all(Locator::Css("#report-flown tr[data-testid='report-flown-row']")).await.unwrap().len(), rows.len());
    let lead = c.find(Locator::Id("report-lead")).await.unwrap().text().await.unwrap();
    assert!(lead.contains(&format!("costs {} EUR per rocket", fmt(r["cost"].as_f64().unwrap(), 2))), "{lead}");
    assert!(c.find(Locator::Css("#report-tradeoff[hidden]")).await.is_ok(), "an area's trade-off chart in a sheet's report");
    screenshot(&c, "sheet-report.png").await;
    c.close().await.unwrap();
}
