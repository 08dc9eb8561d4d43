//! A goal's printable report read as a manager reads it, and the page's layout, in a real headless
//! browser (the server, chromium and helpers of [`super::browser`]). A goal solved over HTTP, its
//! cost table with the propellant's levels off centre (a Cpk below each Cp); its report opens with
//! the verdict in words, the Pareto of the area, each characteristic's next better level (checked
//! against the surface's own prediction for that mix), the confirming run's impacts with both
//! contours and the share inside each (counted here again from the impacts), and each
//! characteristic's σ, Cp, Cpk and ppm (checked against the service's figures for the confirming
//! run's characteristics); its dates are local with their zone, it has lines to sign, and it
//! prints to a PDF with its pages numbered. At 360 px neither the report nor the page scrolls
//! sideways and every chart's text is drawn at 11 px or more; at 1280 px the plans table shows its
//! areas and cost; an exported chart carries its title lines and a name of its own.
//!
//! Like the other browser tests, the screenshots and the PDF go to `target/screenshots/`; with
//! `TOLPLAN_WRITE_SCREENSHOTS` set they are also written over the README's copies
//! (`docs/screenshots/report.png`, `docs/screenshots/report.pdf`).
//!
//! `#[ignore]`d as the other browser tests are: `cargo test --release --test process browser_report -- --ignored`.

use std::collections::BTreeSet;
use std::path::PathBuf;
use std::time::Duration;

use fantoccini::{Client, Locator};
use serde_json::{Value, json};

use super::browser::{Browser, browser, click, downloaded, get, js, screenshot, set_value, start_server, wait_for};
use crate::common;

/// The reference rocket's name as the page writes it, in a file name.
const DESIGN_SLUG: &str = "tolplan-122-mm-reference-rocket-trzun-vrdoljak";

/// A time as the server stores it (ISO 8601): none must show raw.
const ISO_TIME: &str = r"/\d{4}-\d{2}-\d{2}T\d{2}:\d{2}/";

/// Stores the four-step cost table with every propellant level off centre (Cpk 0.85 of its Cp),
/// solves a 60 000 m² goal on a linear surface of 1000 rockets, and returns the goal once its
/// confirming run is done and calls for no correction round.
async fn solved_goal(base: &str) -> Value {
    let http = reqwest::Client::new();
    let mut table = common::table(95.0);
    assert_eq!(table["steps"][2]["step"], "propellant");
    for l in table["steps"][2]["levels"].as_array_mut().unwrap() {
        let cp = l["cp"].as_f64().unwrap();
        l["cpk"] = json!((850.0 * cp).round() / 1000.0);
    }
    let t: Value = http
        .post(format!("{base}/api/cost-tables"))
        .json(&json!({ "name": "plant A", "table": table }))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    let body = json!({ "cost_table_id": t["id"], "target_area_m2": 60000.0, "samples": 1000, "name": "report" });
    let g: Value = http.post(format!("{base}/api/optimisations")).json(&body).send().await.unwrap().json().await.unwrap();
    let id = g["id"].as_i64().unwrap_or_else(|| panic!("a goal: {g}"));
    for _ in 0..1200 {
        let g = get(&format!("{base}/api/optimisations/{id}")).await;
        let s = &g["solution"];
        let done = s["confirmation"]["state"] == "done";
        if g["state"] == "solved" && done && (s["confirmation"]["verdict"]["missed_at_95"] == false || s["round"] == 3) {
            return g;
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    panic!("goal {id} did not settle");
}

/// Opens goal `gid`'s report in this window and waits until it is made.
async fn open_report(c: &Client, base: &str, gid: i64) {
    c.goto(&format!("{base}/report.html?goal={gid}")).await.unwrap();
    wait_for(c, "body[data-ready='true']", 20).await;
    assert!(c.find(Locator::Css("#report:not([hidden])")).await.is_ok(), "the report was not made");
}

/// The data attribute `name` of each element `css` matches, as numbers.
async fn numbers(c: &Client, css: &str, name: &str) -> Vec<f64> {
    let v = js(c, &format!("return [...document.querySelectorAll(\"{css}\")].map(e => e.getAttribute('{name}'));")).await;
    v.as_array().unwrap().iter().map(|x| x.as_str().unwrap_or("").parse().unwrap_or(f64::NAN)).collect()
}

fn close(a: f64, b: f64, rel: f64, what: &str) {
    assert!((a - b).abs() <= rel * b.abs().max(1e-300), "{what}: {a} against {b}");
}

/// The page's number format for whole numbers: thin-space thousands.
fn whole(x: f64) -> String {
    super::browser::fmt(x, 0)
}

/// The words of the SVG group that opens with `marker`, its lines (wrapped between words) joined by
/// a space, as XML (an `&` stays `&amp;`).
fn words_of(svg: &str, marker: &str) -> String {
    let start = svg.find(marker).unwrap_or_else(|| panic!("no {marker} in the SVG"));
    let group = &svg[start..start + svg[start..].find("</g>").unwrap()];
    let (mut out, mut inside) = (String::new(), true);
    for ch in group.chars() {
        match ch {
            '<' => {
                inside = true;
                out.push(' ');
            }
            '>' => inside = false,
            _ if !inside => out.push(ch),
            _ => {}
        }
    }
    // (Split at ASCII spaces only: a number's thin spaces are the page's own.)
    out.split(|c: char| c.is_ascii_whitespace()).filter(|w| !w.is_empty()).collect::<Vec<_>>().join(" ")
}

/// Pages of a PDF as Chromium writes it (one `/Type /Page` object a page).
fn pages(pdf: &[u8]) -> usize {
    let text = String::from_utf8_lossy(pdf);
    text.matches("/Type /Page\n").count() + text.matches("/Type /Page/").count()
}

/// Writes `bytes` to target/screenshots/`name`, and over docs/screenshots/`readme_name` when
/// TOLPLAN_WRITE_SCREENSHOTS is set.
fn keep(bytes: &[u8], name: &str, readme_name: &str) {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    std::fs::create_dir_all(root.join("target/screenshots")).unwrap();
    std::fs::write(root.join("target/screenshots").join(name), bytes).unwrap();
    if std::env::var_os("TOLPLAN_WRITE_SCREENSHOTS").is_some() {
        std::fs::write(root.join("docs/screenshots").join(readme_name), bytes).unwrap();
    }
}

/// The time zone's short name as the browser writes it (the report's dates must carry it).
async fn zone(c: &Client) -> String {
    let z = js(c, "return new Intl.DateTimeFormat(undefined, { timeZoneName: 'short' }).formatToParts(new Date()).find(p => p.type === 'timeZoneName').value;").await;
    z.as_str().unwrap().to_string()
}

/// The share of `run`'s impacts inside its paper's ellipse and inside its 95 % ellipse, counted
/// here from the evaluation's JSON (the same contours as the page draws: the half-widths of the
/// 95 % intervals about the mean; the squared Mahalanobis radius q by σ and ρ).
fn shares(run: &Value) -> (usize, usize, usize) {
    let d = &run["result"]["dispersion"];
    let f = |v: &Value| v.as_f64().unwrap();
    let (mx, my) = (f(&d["drift"]["mean_m"]), f(&d["range"]["mean_m"]));
    let a = (f(&d["drift"]["pi95_m"][1]) - f(&d["drift"]["pi95_m"][0])) / 2.0;
    let b = (f(&d["range"]["pi95_m"][1]) - f(&d["range"]["pi95_m"][0])) / 2.0;
    let (sx, sy, rho, q) = (f(&d["drift"]["sd_m"]), f(&d["range"]["sd_m"]), f(&d["correlation"]), f(&d["ellipse95_radius2"]));
    let c = rho * sx * sy;
    let det = sx * sx * sy * sy - c * c;
    let impacts = run["impacts"].as_array().unwrap();
    let (mut paper, mut inner) = (0, 0);
    for i in impacts {
        let (dx, dy) = (f(&i["drift_m"]) - mx, f(&i["range_m"]) - my);
        if (dx / a).powi(2) + (dy / b).powi(2) <= 1.0 {
            paper += 1;
        }
        if (sy * sy * dx * dx - 2.0 * c * dx * dy + sx * sx * dy * dy) / det <= q {
            inner += 1;
        }
    }
    (impacts.len(), paper, inner)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs /usr/bin/chromium and /usr/bin/chromedriver (Debian's chromium, chromium-driver; .ci/run installs them and runs this with --ignored)"]
async fn a_goals_report_opens_with_its_verdict_pareto_next_levels_impacts_and_figures_and_prints_numbered() {
    let base = start_server("report-summary", None).await;
    let g = solved_goal(&base).await;
    let gid = g["id"].as_i64().unwrap();
    let v = &g["solution"];
    let r = &v["result"];
    assert_eq!((r["feasible"].as_bool(), r["proved_optimal"].as_bool()), (Some(true), Some(true)), "{r}");
    let run = get(&format!("{base}/api/evaluations/{}", v["confirmation"]["evaluation_id"])).await;
    let Browser { c, _driver, .. } = browser("report-summary").await;
    open_report(&c, &base, gid).await;
    let text = |id: &'static str| {
        let c = c.clone();
        async move { c.find(Locator::Id(id)).await.unwrap_or_else(|e| panic!("#{id}: {e}")).text().await.unwrap() }
    };

    // The verdict, first, in words: the target, the cost, the proof, the confirming run.
    let verdict = text("report-verdict").await;
    // The rockets it flew: at the goal's default precision it stops at its first check.
    let samples = run["result"]["samples"].as_f64().unwrap();
    assert!(samples < run["request"]["samples"].as_f64().unwrap(), "{}", run["result"]["samples"]);
    for want in [
        format!("meets the {} m² target at {} EUR a rocket", whole(60000.0), super::browser::fmt(r["cost"].as_f64().unwrap(), 2)),
        format!("proved cheapest (gap {} %)", super::browser::fmt(100.0 * r["gap"].as_f64().unwrap().max(0.0), 1)),
        format!(
            "a {}-rocket confirming run measured {} m²",
            whole(samples),
            whole(v["confirmation"]["verdict"]["area_m2"].as_f64().unwrap())
        ),
    ] {
        assert!(verdict.contains(&want), "{verdict:?} lacks {want:?}");
    }
    let top = js(&c, "return ['report-verdict', 'report-pareto-section', 'report-mix-title'].map(id => document.getElementById(id).getBoundingClientRect().top);").await;
    let top: Vec<f64> = top.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    assert!(top[0] < top[1] && top[1] < top[2], "the summary is not before the details: {top:?}");

    // The Pareto: a bar per characteristic in the solution's order, the cumulative line rising to 1.
    let terms = r["contributions"].as_array().unwrap();
    let names =
        js(&c, "return [...document.querySelectorAll(\"#report-pareto rect[data-testid='driver-bar']\")].map(b => b.dataset.name);").await;
    let want: Vec<&Value> = terms.iter().map(|t| &t["name"]).collect();
    assert_eq!(names.as_array().unwrap().iter().collect::<Vec<_>>(), want);
    let cumulative = numbers(&c, "#report-pareto .cumulative-point", "data-cumulative").await;
    assert_eq!(cumulative.len(), terms.len());
    let mut sum = 0.0;
    for (k, t) in terms.iter().enumerate() {
        sum += t["area_share"].as_f64().unwrap();
        close(cumulative[k], sum, 1e-12, "cumulative share");
    }
    close(*cumulative.last().unwrap(), 1.0, 1e-9, "the shares add up");
    assert!(c.find(Locator::Css("#report-pareto polyline.cumulative-line")).await.is_ok());

    // The next levels: a row per characteristic with the solution's figures, each area saved the
    // surface's own prediction for the chosen mix with that one characteristic moved up.
    let marginals = r["marginals"].as_array().unwrap();
    let rows = c.find_all(Locator::Css("#report-marginals tr[data-testid='report-marginal-row']")).await.unwrap();
    assert_eq!(rows.len(), marginals.len());
    let table = get(&format!("{base}/api/cost-tables/{}", g["cost_table_id"])).await;
    let quality = |step: &str, level: &str| -> Value {
        let s = table["table"]["steps"].as_array().unwrap().iter().find(|s| s["step"] == step).unwrap();
        let l = s["levels"].as_array().unwrap().iter().find(|l| l["level"] == level).unwrap();
        if l["cpk"].is_number() { json!({ "cp": l["cp"], "cpk": l["cpk"] }) } else { l["cp"].clone() }
    };
    let mix_of = |moved: Option<(&str, &str)>| -> Value {
        let mut mix = serde_json::Map::new();
        for (step, level) in r["mix"].as_object().unwrap() {
            let level = moved.filter(|(s, _)| s == step).map_or(level.as_str().unwrap(), |(_, l)| l);
            mix.insert(step.clone(), quality(step, level));
        }
        json!({ "mix": mix })
    };
    let http = reqwest::Client::new();
    let surface = g["surface"]["id"].as_i64().unwrap();
    let predict = |body: Value| {
        let http = http.clone();
        let url = format!("{base}/api/surfaces/{surface}/contributions");
        async move { http.post(url).json(&body).send().await.unwrap().json::<Value>().await.unwrap()["paper_area_m2"].as_f64().unwrap() }
    };
    let chosen = predict(mix_of(None)).await;
    close(chosen, r["area_m2"].as_f64().unwrap(), 1e-9, "the chosen mix's area on the surface");
    let mut checked = 0;
    for row in &rows {
        let step = row.attr("data-step").await.unwrap().unwrap();
        let m = marginals.iter().find(|m| m["step"] == step.as_str()).unwrap();
        let row_text = row.text().await.unwrap();
        let Some(to) = m["to_level"].as_str() else { continue };
        let [extra, saved, per] = ["data-extra-cost", "data-area-saved", "data-cost-per-m2"];
        let shown = |name: &'static str| {
            let row = row.clone();
            async move { row.attr(name).await.unwrap().unwrap().parse::<f64>().unwrap() }
        };
        close(shown(extra).await, m["extra_cost"].as_f64().unwrap(), 1e-12, "extra cost");
        close(shown(saved).await, m["area_saved_m2"].as_f64().unwrap(), 1e-12, "area saved");
        close(shown(per).await, m["cost_per_m2"].as_f64().unwrap(), 1e-12, "cost per m²");
        let up = predict(mix_of(Some((&step, to)))).await;
        close(chosen - up, m["area_saved_m2"].as_f64().unwrap(), 1e-6, &format!("{step} to {to}: the area it saves"));
        for want in [
            to.to_string(),
            whole(m["area_saved_m2"].as_f64().unwrap()),
            format!("{} EUR", super::browser::fmt(m["extra_cost"].as_f64().unwrap(), 2)),
        ] {
            assert!(row_text.contains(&want), "{row_text:?} lacks {want:?}");
        }
        checked += 1;
    }
    assert!(checked >= 3, "only {checked} characteristics have a next level");

    // The confirming run's impacts: every rocket, both contours, and the share inside each as
    // counted here from the run's impacts (the paper's is the service's own share, too).
    let n = c.find_all(Locator::Css("#report-impacts circle.impact")).await.unwrap().len();
    assert_eq!(n as f64, samples);
    assert_eq!(c.find_all(Locator::Css("#report-impacts ellipse.paper-ellipse")).await.unwrap().len(), 1);
    assert_eq!(c.find_all(Locator::Css("#report-impacts ellipse.ellipse95")).await.unwrap().len(), 1);
    let (total, paper, inner) = shares(&run);
    let counts = numbers(&c, "#report-impacts-says [data-count]", "data-count").await;
    assert_eq!(counts, [paper as f64, inner as f64], "the shares inside the paper's ellipse and the 95 % ellipse");
    close(paper as f64 / total as f64, run["result"]["dispersion"]["area_share"].as_f64().unwrap(), 1e-12, "the paper's share");
    assert!(inner as f64 / total as f64 >= 0.94, "{inner} of {total} inside the 95 % ellipse");
    let legend = js(&c, "return [...document.querySelectorAll('#report-impacts .legend-entry text')].map(t => t.textContent);").await;
    let pct = |k: usize| format!("{} %", super::browser::fmt(100.0 * k as f64 / total as f64, 1));
    assert_eq!(legend[1], json!(format!("paper's ellipse: {} inside", pct(paper))), "{legend}");
    assert_eq!(legend[2], json!(format!("95 % ellipse: {} inside", pct(inner))), "{legend}");

    // Each characteristic at its level: σ, Cp, Cpk and ppm, worked out by the page from the limits
    // and the levels, as the service works them out for the confirming run's characteristics.
    let flown = run["result"]["characteristics"].as_array().unwrap();
    let shown = numbers(&c, "#report-quality tr[data-testid='report-quality-row']", "data-sigma").await;
    assert_eq!(shown.len(), flown.len());
    let mut off_centre = 0;
    for ch in flown {
        let css = format!("#report-quality tr[data-step='{}']", ch["name"].as_str().unwrap());
        let row = c.find(Locator::Css(&css)).await.unwrap_or_else(|_| panic!("no row {css}"));
        let at = |name: &'static str| {
            let row = row.clone();
            async move { row.attr(name).await.unwrap().unwrap().parse::<f64>().unwrap() }
        };
        let what = ch["name"].as_str().unwrap();
        close(at("data-sigma").await, ch["sigma"].as_f64().unwrap(), 1e-12, &format!("{what}: σ"));
        close(at("data-cp").await, ch["cp"].as_f64().unwrap(), 1e-12, &format!("{what}: Cp"));
        close(at("data-cpk").await, ch["cpk"].as_f64().unwrap(), 1e-9, &format!("{what}: Cpk"));
        close(at("data-ppm").await, ch["ppm_out_of_spec"].as_f64().unwrap(), 1e-5, &format!("{what}: ppm"));
        if ch["cpk"].as_f64().unwrap() < ch["cp"].as_f64().unwrap() - 1e-6 {
            off_centre += 1;
        }
        assert!(
            row.text().await.unwrap().contains(&whole(ch["ppm_out_of_spec"].as_f64().unwrap()))
                || ch["ppm_out_of_spec"].as_f64().unwrap() < 100.0
        );
    }
    assert_eq!(off_centre, 1, "the propellant's level is off centre");

    // Lines to sign; dates in the reader's form with their zone, none raw.
    let signoff = text("report-signoff").await;
    for want in ["Prepared by", "Approved by", "Name", "Date", "Signature"] {
        assert!(signoff.contains(want), "{signoff:?} lacks {want:?}");
    }
    assert_eq!(c.find_all(Locator::Css("#report-signoff tr[data-testid='signoff-row'] td")).await.unwrap().len(), 6);
    let raw = js(&c, &format!("return {ISO_TIME}.test(document.body.innerText);")).await;
    assert_eq!(raw, json!(false), "a raw ISO time in the report");
    let zone = zone(&c).await;
    for id in ["report-lead", "report-table", "report-footer"] {
        let said = text(id).await;
        assert!(said.contains(&zone), "#{id} {said:?} lacks the time zone {zone:?}");
    }

    // The top of the report, as the README shows it.
    js(&c, "window.scrollTo(0, 0); return null;").await;
    let shot = screenshot(&c, "report-top.png").await;
    keep(&std::fs::read(shot).unwrap(), "report-top.png", "report.png");
    // Printed: a PDF of a few pages, numbered at their foot by the print style's page margin box.
    let page_rule = js(&c, "return [...document.styleSheets].flatMap(s => [...s.cssRules]).flatMap(r => r.cssRules ? [...r.cssRules] : [r]).filter(r => r instanceof CSSPageRule).map(r => r.cssText).join(' ');").await;
    let page_rule = page_rule.as_str().unwrap();
    assert!(page_rule.contains("bottom-right") && page_rule.contains("counter(page)"), "no page numbers: {page_rule}");
    let pdf = c.print(fantoccini::wd::PrintConfiguration::default()).await.unwrap();
    assert!(pdf.starts_with(b"%PDF"), "not a PDF");
    let printed = pages(&pdf);
    assert!((1..=6).contains(&printed), "the report printed to {printed} pages");
    keep(&pdf, "report.pdf", "report.pdf");
    c.close().await.unwrap();
}

/// Every text of every chart shown: the chart, its layout, and the text's drawn size two ways (its
/// font size times the chart's scale, and its box's height), in px.
async fn chart_texts(c: &Client) -> Vec<Value> {
    js(
        c,
        "return [...document.querySelectorAll('svg')].filter(s => s.getClientRects().length && s.viewBox.baseVal && s.viewBox.baseVal.width)
           .flatMap(s => { const scale = s.getBoundingClientRect().width / s.viewBox.baseVal.width;
             return [...s.querySelectorAll('text')].filter(t => t.getClientRects().length && t.textContent.trim())
               .map(t => ({ chart: s.id, layout: s.dataset.layout ?? '', text: t.textContent, px: parseFloat(getComputedStyle(t).fontSize) * scale, box: t.getBoundingClientRect().height })); });",
    )
    .await
    .as_array()
    .unwrap()
    .clone()
}

/// No sideways scroll, and every chart text drawn at 11 px or more in the charts `expected`.
async fn fits_a_phone(c: &Client, what: &str, expected: &[&str]) {
    let sizes = js(c, "return [document.documentElement.scrollWidth, window.innerWidth];").await;
    assert!(sizes[0].as_f64().unwrap() <= sizes[1].as_f64().unwrap(), "{what} scrolls sideways at 360 px: {sizes}");
    let texts = chart_texts(c).await;
    let charts: BTreeSet<&str> = texts.iter().map(|t| t["chart"].as_str().unwrap()).collect();
    for id in expected {
        assert!(charts.contains(id), "{what}: no chart #{id} shown ({charts:?})");
    }
    for t in &texts {
        if expected.contains(&t["chart"].as_str().unwrap()) {
            assert_eq!(t["layout"], "phone", "{what}: {t}");
        }
        let (px, bx) = (t["px"].as_f64().unwrap(), t["box"].as_f64().unwrap());
        assert!(px >= 11.0 && bx >= 11.0, "{what}: text drawn at {px:.1} px (box {bx:.1} px): {t}");
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs /usr/bin/chromium and /usr/bin/chromedriver (Debian's chromium, chromium-driver; .ci/run installs them and runs this with --ignored)"]
async fn at_360_px_the_report_and_the_page_fit_and_their_charts_text_is_drawn_at_11_px_or_more() {
    let base = start_server("report-phone", None).await;
    let g = solved_goal(&base).await;
    let gid = g["id"].as_i64().unwrap();
    let Browser { c, _driver, .. } = browser("report-phone").await;
    c.goto(&base).await.unwrap();
    wait_for(&c, "body[data-ready='true']", 20).await;
    set_value(&c, "samples", "60").await;
    click(&c, "#evaluate").await;
    wait_for(&c, "#drivers rect[data-testid='driver-bar']", 120).await;
    click(&c, "#tab-cost").await;
    click(&c, &format!("#goal option[value='{gid}']")).await;
    wait_for(&c, "#solution:not([hidden]) #tradeoff .tradeoff-point", 60).await;

    c.set_window_size(360, 800).await.unwrap();
    assert_eq!(js(&c, "return window.innerWidth;").await, json!(360), "the window is not 360 px wide");
    // The charts are drawn again in their phone layout once their box has narrowed.
    tokio::time::sleep(Duration::from_millis(500)).await;
    click(&c, "#tab-plan").await;
    fits_a_phone(&c, "the plan view", &["scatter", "drivers"]).await;
    click(&c, "#tab-cost").await;
    fits_a_phone(&c, "the cost view", &["solution-drivers", "tradeoff"]).await;
    // And back at 1280 px, in their wide layout again.
    c.set_window_size(1280, 1700).await.unwrap();
    tokio::time::sleep(Duration::from_millis(500)).await;
    assert_eq!(js(&c, "return document.getElementById('tradeoff').dataset.layout;").await, json!("wide"));

    c.set_window_size(360, 800).await.unwrap();
    open_report(&c, &base, gid).await;
    tokio::time::sleep(Duration::from_millis(300)).await;
    fits_a_phone(&c, "the report", &["report-pareto", "report-impacts", "tradeoff"]).await;
    js(&c, "document.getElementById('report-impacts-section').scrollIntoView(); return null;").await;
    screenshot(&c, "report-phone.png").await;
    c.close().await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs /usr/bin/chromium and /usr/bin/chromedriver (Debian's chromium, chromium-driver; .ci/run installs them and runs this with --ignored)"]
async fn at_1280_px_the_plans_show_their_areas_and_cost_and_each_exported_chart_has_its_title_and_own_name() {
    let base = start_server("report-export", None).await;
    let g = solved_goal(&base).await;
    let (gid, version) = (g["id"].as_i64().unwrap(), g["solution"]["version"].as_i64().unwrap());
    let Browser { c, downloads, _driver } = browser("report-export").await;
    c.goto(&base).await.unwrap();
    wait_for(&c, "body[data-ready='true']", 20).await;
    // Two plans, priced by the stored table (the page opens it).
    set_value(&c, "samples", "60").await;
    click(&c, "#evaluate").await;
    wait_for(&c, "tr[data-testid='plan-row']", 120).await;
    click(&c, "#q-nozzle option[value='HQ']").await;
    click(&c, "#evaluate").await;
    wait_for(&c, "tr[data-testid='plan-row']:nth-child(2)", 120).await;
    wait_for(&c, "#drivers rect[data-testid='driver-bar']", 30).await;
    let ids = js(&c, "return [...document.querySelectorAll('tr[data-testid=plan-row]')].map(r => Number(r.dataset.evaluation));").await;
    let ids: Vec<i64> = ids.as_array().unwrap().iter().map(|x| x.as_i64().unwrap()).collect();

    // At 1280 px the areas and the cost are in view in the table's box, without scrolling it.
    assert_eq!(js(&c, "return window.innerWidth;").await, json!(1280));
    let seen = js(
        &c,
        "const box = document.getElementById('plans').closest('.table-wrap'), b = box.getBoundingClientRect();
         const cells = [...document.querySelectorAll(\"#plans [data-testid='plan-area'], #plans [data-testid='plan-ellipse'], #plans [data-testid='plan-cost']\")];
         const heads = [...document.querySelectorAll('#plans thead th')].filter(th => /area|ellipse|Cost/.test(th.textContent));
         return { scroll: box.scrollLeft, cells: cells.length, heads: heads.length, priced: cells.filter(c => c.dataset.testid === 'plan-cost' && c.dataset.value !== '').length,
                  out: [...cells, ...heads].filter(e => { const r = e.getBoundingClientRect(); return r.left < b.left - 0.5 || r.right > b.right + 0.5; }).map(e => e.textContent) };",
    )
    .await;
    assert_eq!((&seen["scroll"], &seen["cells"], &seen["heads"], &seen["priced"]), (&json!(0), &json!(6), &json!(3), &json!(2)), "{seen}");
    assert_eq!(seen["out"], json!([]), "columns out of view at 1280 px: {seen}");

    // Each export: a title naming the design, what it shows (mix, rockets, seed, date), and a file
    // name of its own made of the design, the ids, the chart and the day.
    let zone = zone(&c).await;
    let design = "122 mm reference rocket (Trzun, Vrdoljak &amp; Cajner)";
    let mut names = BTreeSet::new();
    let plans = format!("eval-{}-{}", ids[0], ids[1]);
    let goal = format!("goal-{gid}-v{version}");
    let mut export = async |button: &str, whose: &str, chart: &str, says: &[String]| {
        click(&c, button).await;
        let name = c.find(Locator::Css(button)).await.unwrap().attr("data-file").await.unwrap().expect("no file name on the button");
        let day = name.rsplit('-').take(3).collect::<Vec<_>>();
        assert!(name.starts_with(&format!("{DESIGN_SLUG}-{whose}-{chart}-")), "{name}");
        assert!(day.iter().all(|p| p.split('.').next().unwrap().chars().all(|c| c.is_ascii_digit())), "no day at the end of {name}");
        let bytes = downloaded(&downloads, &name).await;
        if name.ends_with(".svg") {
            let svg = String::from_utf8(bytes).unwrap();
            let title = words_of(&svg, "class=\"export-title\"");
            for want in says.iter().map(String::as_str).chain([design, zone.as_str()]) {
                assert!(title.contains(want), "{name}: the title lacks {want:?}: {title:?}");
            }
        } else {
            assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{name}: not a PNG");
        }
        assert!(names.insert(name.clone()), "{name} twice");
    };
    let plan_says = |k: usize| vec![format!("(evaluation {}):", ids[k]), "60 rockets, seed 1".to_string(), "flown".to_string()];
    let both = [plan_says(0), plan_says(1)].concat();
    export(
        "[data-export-svg='scatter']",
        &plans,
        "scatter",
        &[vec!["impact points".to_string(), "LQ / LQ / LQ / HQ".into()], both].concat(),
    )
    .await;
    export("[data-export-png='scatter']", &plans, "scatter", &[]).await;
    export(
        "[data-export-svg='drivers']",
        &format!("eval-{}", ids[1]),
        "drivers",
        &[vec!["what drives the latest plan".to_string()], plan_says(1)].concat(),
    )
    .await;
    click(&c, "#tab-cost").await;
    click(&c, &format!("#goal option[value='{gid}']")).await;
    wait_for(&c, "#solution:not([hidden]) #tradeoff .tradeoff-point", 60).await;
    let r = &g["solution"]["result"];
    let goal_says = vec![
        format!("Goal {gid} “report”, solution version {version}"),
        format!("{} EUR per rocket", super::browser::fmt(r["cost"].as_f64().unwrap(), 2)),
        format!("nozzle={}", r["mix"]["nozzle"].as_str().unwrap()),
        format!("linear surface, {} rockets per run, seed 1; solved", whole(1000.0)),
    ];
    export("[data-export-svg='tradeoff']", &goal, "tradeoff", &[vec!["cost against area".to_string()], goal_says.clone()].concat()).await;
    export("[data-export-png='tradeoff']", &goal, "tradeoff", &[]).await;
    export(
        "[data-export-svg='solution-drivers']",
        &goal,
        "solution-drivers",
        &[vec!["what drives the chosen mix".to_string()], goal_says].concat(),
    )
    .await;
    assert_eq!(names.len(), 6);
    // The page shows no raw ISO time either (the table's versions and the goal's history).
    let raw = js(&c, &format!("return {ISO_TIME}.test(document.body.innerText);")).await;
    assert_eq!(raw, json!(false), "a raw ISO time on the page");
    c.close().await.unwrap();
}
