//! The Capability view end to end in a real headless browser (the helpers, server and chromium of
//! [`super::browser`]): a CSV of measured parts for the eight-characteristic example, loaded from
//! its file and analysed; each characteristic's histogram with its specification limits and fitted
//! curve, its control charts with the points that break a rule marked, its indices with their
//! intervals and its verdicts in words, all checked against the API's answer; a bad CSV refused with
//! its row and column beside the box; the view on a 360 px phone; and a measured characteristic used
//! in Plan a mix, flown and predicted with its uncertainty, and reported. The screenshot goes to
//! `target/screenshots/capability.png` (docs/screenshots/ holds the README's copies).
//!
//! `#[ignore]`d as the other browser tests are: `cargo test --release --test process browser_capability -- --ignored`.

use std::time::Duration;

use fantoccini::Locator;
use serde_json::{Value, json};

use super::browser::{Browser, browser, click, error_beside, fmt, get, js, screenshot, set_value, start_server, wait_for, wait_for_text};

const EXAMPLE_DESIGN: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/static/examples/eight-characteristics.json");
const EXAMPLE_CSV: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/static/examples/eight-characteristics-measurements.csv");

/// An index's interval as the page writes it: "[0.80, 1.35]".
fn interval(x: &Value) -> String {
    format!("[{}, {}]", fmt(x["interval"]["low"].as_f64().unwrap(), 2), fmt(x["interval"]["high"].as_f64().unwrap(), 2))
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs /usr/bin/chromium and /usr/bin/chromedriver (Debian's chromium, chromium-driver; .ci/run installs them and runs this with --ignored)"]
async fn measured_parts_are_analysed_in_the_capability_view_and_used_in_a_plan() {
    let base = start_server("capability", None).await;
    let http = reqwest::Client::new();
    let design: Value = serde_json::from_str(&std::fs::read_to_string(EXAMPLE_DESIGN).unwrap()).unwrap();
    let rocket: Value =
        http.post(format!("{base}/api/rockets")).json(&json!({ "design": design })).send().await.unwrap().json().await.unwrap();
    let rocket_id = rocket["id"].as_i64().unwrap();
    let names: Vec<String> =
        design["characteristics"].as_array().unwrap().iter().map(|c| c["name"].as_str().unwrap().to_string()).collect();

    let Browser { c, _driver, .. } = browser("capability").await;
    c.goto(&base).await.unwrap();
    wait_for(&c, "body[data-ready='true']", 20).await;
    // The third of the four ARIA tabs: Left from the first wraps to the last (the design editor),
    // Left again is this one, Home goes back; then a click.
    js(&c, "document.getElementById('tab-plan').focus(); return null;").await;
    let key = |k: fantoccini::key::Key| char::from(k).to_string();
    c.active_element().await.unwrap().send_keys(&key(fantoccini::key::Key::Left)).await.unwrap();
    c.active_element().await.unwrap().send_keys(&key(fantoccini::key::Key::Left)).await.unwrap();
    let state = js(&c, "return [document.activeElement.id, document.getElementById('capability').hidden, document.getElementById('plan-view').hidden, document.getElementById('tab-capability').tabIndex, document.getElementById('capability').getAttribute('aria-labelledby')];").await;
    assert_eq!(state, json!(["tab-capability", false, true, 0, "tab-capability"]));
    c.active_element().await.unwrap().send_keys(&key(fantoccini::key::Key::Home)).await.unwrap();
    assert_eq!(
        js(&c, "return [document.activeElement.id, document.getElementById('capability').hidden];").await,
        json!(["tab-plan", true])
    );
    click(&c, "#tab-capability").await;
    wait_for(&c, "#capability:not([hidden])", 5).await;
    assert_eq!(js(&c, "return document.getElementById('tab-capability').getAttribute('aria-selected');").await, json!("true"));
    // Every control of the view has a label.
    let unlabelled = js(
        &c,
        "return [...document.querySelectorAll('#capability input, #capability select, #capability textarea')].filter(e => !e.getAttribute('aria-label') && !document.querySelector(`label[for=\"${e.id}\"]`)).map(e => e.id)",
    )
    .await;
    assert_eq!(unlabelled, json!([]), "controls without a label");
    // The stored design is offered (the built-in reference rocket cannot hold a set).
    assert_eq!(c.find(Locator::Id("capability-rocket")).await.unwrap().prop("value").await.unwrap(), Some(rocket_id.to_string()));

    // A bad CSV, pasted: a word where a number goes. Its row and column are said beside the box,
    // and nothing typed is lost.
    let good = std::fs::read_to_string(EXAMPLE_CSV).unwrap();
    let mut lines: Vec<String> = good.lines().map(str::to_string).collect();
    let header: Vec<&str> = lines[0].split(',').collect();
    let nozzle_col = header.iter().position(|h| h.starts_with("nozzle")).unwrap();
    let mut cells: Vec<String> = lines[13].split(',').map(str::to_string).collect();
    cells[nozzle_col] = "abc".into();
    lines[13] = cells.join(",");
    let bad = lines.join("\n");
    js(&c, &format!("document.getElementById('capability-csv').value = {}; return null;", json!(bad))).await;
    set_value(&c, "capability-name", "lot with a typo").await;
    click(&c, "#capability-analyse").await;
    wait_for(&c, "#capability-csv-error", 20).await;
    let said = error_beside(&c, "capability-csv").await;
    assert!(said.starts_with("Row 14, nozzle [deg]: must be a number"), "{said}");
    assert!(said.contains("abc"), "{said}");
    let news = c.find(Locator::Id("capability-news")).await.unwrap().text().await.unwrap();
    assert!(news.contains("row 14, nozzle [deg]"), "{news}");
    assert_eq!(js(&c, "return document.getElementById('capability-csv').value;").await, json!(bad), "the CSV typed was changed");
    // The row named is selected in the box.
    let selected =
        js(&c, "const t = document.getElementById('capability-csv'); return t.value.slice(t.selectionStart, t.selectionEnd);").await;
    assert_eq!(selected, json!(lines[13]));
    assert!(c.find(Locator::Css("#message[hidden]")).await.is_ok(), "the error went to the banner");
    assert_eq!(get(&format!("{base}/api/measurement-sets")).await["measurement_sets"], json!([]), "a bad set was stored");

    // The example's measurements from their file: read into the box, named after the file, analysed.
    c.find(Locator::Id("capability-file")).await.unwrap().send_keys(EXAMPLE_CSV).await.unwrap();
    wait_for_text(&c, "capability-news", "Read eight-characteristics-measurements.csv", 10).await;
    assert!(c.find(Locator::Id("capability-csv-error")).await.is_err(), "the old error stayed");
    let value = js(&c, "return document.getElementById('capability-csv').value;").await;
    assert_eq!(value.as_str().unwrap(), good);
    // (The name typed is kept; a blank one would be the file's.)
    assert_eq!(c.find(Locator::Id("capability-name")).await.unwrap().prop("value").await.unwrap().as_deref(), Some("lot with a typo"));
    set_value(&c, "capability-name", "lot A").await;
    click(&c, "#capability-analyse").await;
    wait_for_text(&c, "capability-news", "Stored as set", 30).await;
    let sets = get(&format!("{base}/api/measurement-sets")).await;
    let set_id = sets["measurement_sets"][0]["id"].as_i64().unwrap();
    let set = get(&format!("{base}/api/measurement-sets/{set_id}")).await;
    assert_eq!(set["name"], "lot A");
    assert_eq!(set["rocket_id"], rocket_id);
    let chars = set["capability"]["characteristics"].as_array().unwrap();
    assert_eq!(chars.len(), 8);
    let cards = c.find_all(Locator::Css("#capability .capability-characteristic")).await.unwrap();
    assert_eq!(cards.len(), 8, "one card per characteristic");
    // The stored set can be opened again from the list.
    let listed = js(&c, "return [...document.getElementById('capability-set').options].map(o => o.value);").await;
    assert!(listed.as_array().unwrap().contains(&json!(set_id.to_string())), "{listed}");

    // Every characteristic, as the API has it.
    for (ch, name) in chars.iter().zip(&names) {
        assert_eq!(ch["characteristic"].as_str().unwrap(), name);
        let card = format!(".capability-characteristic[data-name='{name}']");
        let shown = js(
            &c,
            &format!(
                "const k = document.querySelector(\"{card}\");
                 const h = k.querySelector('svg.histogram');
                 const attr = (sel, a) => {{ const e = h.querySelector(sel); return e ? e.getAttribute(a) : null; }};
                 return {{
                   lsl: attr('line.spec-limit.lsl', 'data-value'), usl: attr('line.spec-limit.usl', 'data-value'),
                   curve: (attr('polyline.fit-curve', 'points') || '').trim().split(/\\s+/).length,
                   bars: h.querySelectorAll('rect.bar').length,
                   charts: [...k.querySelectorAll('svg.control-chart')].map(s => [s.dataset.chart, s.querySelectorAll('circle.point').length,
                     s.querySelectorAll('.control-limit.ucl').length, s.querySelectorAll('.center-line').length]),
                   violations: [...k.querySelectorAll('svg.control-chart')].map(s => [...s.querySelectorAll('circle.violation')].map(v => [Number(v.dataset.index), v.querySelector('title').textContent])),
                   indices: Object.fromEntries([...k.querySelectorAll('table.indices tbody tr')].map(r => [r.dataset.index, r.textContent])),
                   verdicts: [...k.querySelectorAll('.verdict')].map(v => [v.dataset.kind, v.dataset.verdict, v.querySelector('.badge').textContent, v.textContent]),
                   text: k.textContent, button: !!k.querySelector('button.use-in-plan') }};"
            ),
        )
        .await;
        // The histogram: both limits where the API puts them (signed values), a curve, bars.
        assert_eq!(ch["form"], "signed", "{name}");
        assert_eq!(shown["lsl"].as_str().unwrap().parse::<f64>().unwrap(), ch["lsl"].as_f64().unwrap(), "{name}: {shown}");
        assert_eq!(shown["usl"].as_str().unwrap().parse::<f64>().unwrap(), ch["usl"].as_f64().unwrap(), "{name}: {shown}");
        assert!(shown["curve"].as_u64().unwrap() > 50, "{name}: no fitted curve: {shown}");
        assert!(shown["bars"].as_u64().unwrap() >= 3, "{name}: {shown}");
        // The control charts: I and MR, every point, their limits and centre lines.
        let api_charts = ch["charts"].as_array().unwrap();
        let charts = shown["charts"].as_array().unwrap();
        assert_eq!(charts.len(), api_charts.len(), "{name}");
        for (s, a) in charts.iter().zip(api_charts) {
            assert_eq!(s[0], a["name"], "{name}");
            assert_eq!(s[1].as_u64().unwrap() as usize, a["points"].as_array().unwrap().len(), "{name} {}", a["name"]);
            assert_eq!((s[2].as_u64(), s[3].as_u64()), (Some(1), Some(1)), "{name} {}: no UCL or centre line", a["name"]);
        }
        // The points that break a rule, and only they, marked, each naming its rule(s).
        for (marked, a) in shown["violations"].as_array().unwrap().iter().zip(api_charts) {
            let violations = a["violations"].as_array().unwrap();
            let mut want: Vec<i64> = violations.iter().map(|v| v["index"].as_i64().unwrap()).collect();
            want.sort();
            want.dedup();
            let got: Vec<i64> = marked.as_array().unwrap().iter().map(|m| m[0].as_i64().unwrap()).collect();
            assert_eq!(got, want, "{name} {}", a["name"]);
            for m in marked.as_array().unwrap() {
                for v in violations.iter().filter(|v| v["index"] == m[0]) {
                    let said = format!("Rule {}: {}", v["rule"], v["text"].as_str().unwrap());
                    assert!(m[1].as_str().unwrap().contains(&said), "{name}: {m} lacks {said:?}");
                }
            }
        }
        // The indices with their intervals.
        let f = &ch["figures"];
        for (key, index) in [("cp", "cp"), ("cpk", "cpk"), ("pp", "pp"), ("ppk", "ppk")] {
            let row = shown["indices"][key].as_str().unwrap_or_else(|| panic!("{name}: no {key} row: {shown}"));
            let want = format!("{}{}", fmt(f[index]["value"].as_f64().unwrap(), 2), interval(&f[index]));
            assert!(row.contains(&want), "{name}: {row:?} lacks {want:?}");
        }
        assert!(shown["indices"]["ppm-out-overall"].is_string(), "{name}: no ppm: {shown}");
        // The verdicts in words, each with its badge, and what the figures are trusted for.
        let verdicts = shown["verdicts"].as_array().unwrap();
        assert_eq!(verdicts.len(), 3, "{name}");
        for (v, k) in verdicts.iter().zip(ch["checks"].as_array().unwrap()) {
            assert_eq!((&v[0], &v[1], &v[2]), (&k["kind"], &k["verdict"], &k["verdict"]), "{name}");
            assert!(v[3].as_str().unwrap().contains(k["sentence"].as_str().unwrap()), "{name}: {v}");
        }
        assert!(shown["text"].as_str().unwrap().contains(ch["trusted_for"].as_str().unwrap()), "{name}");
        assert_eq!(shown["button"], true, "{name}");
    }
    // The propellant's mean shifts halfway: its I chart shows it, marked.
    let propellant =
        c.find_all(Locator::Css(".capability-characteristic[data-name='propellant'] .control-chart .violation")).await.unwrap();
    assert!(!propellant.is_empty(), "no violation marked on the propellant's chart");
    let p = chars.iter().find(|c| c["characteristic"] == "propellant").unwrap();
    assert_eq!(p["checks"].as_array().unwrap().iter().find(|k| k["kind"] == "stability").unwrap()["verdict"], "fail");
    assert!(
        c.find(Locator::Css(".capability-characteristic[data-name='propellant'] .verdict[data-kind='stability'] .badge.fail"))
            .await
            .is_ok(),
        "the propellant's stability is not shown failed"
    );
    let caption = js(&c, "return document.querySelector(\".capability-characteristic[data-name='propellant'] .control-chart\").closest('figure').querySelector('figcaption').textContent;").await;
    assert!(caption.as_str().unwrap().contains("I chart rule 1 at 23"), "{caption}");

    js(&c, "window.scrollTo(0, 0); return null;").await;
    let shot = screenshot(&c, "capability.png").await;
    assert!(std::fs::metadata(&shot).unwrap().len() > 10_000, "{}", shot.display());

    // On a phone: no sideways scroll, and the charts' text at 10 px or more.
    c.set_window_size(360, 800).await.unwrap();
    let fit = js(
        &c,
        "const w = document.documentElement.clientWidth;
         const texts = [...document.querySelectorAll('#capability svg text')].map(t => {
           const svg = t.ownerSVGElement, scale = svg.getBoundingClientRect().width / svg.viewBox.baseVal.width;
           return parseFloat(getComputedStyle(t).fontSize) * scale; });
         const wide = [...document.querySelectorAll('#capability *')].filter(e => e.getBoundingClientRect().right > w + 0.5 && !e.closest('.table-wrap')).map(e => e.tagName + '.' + (e.className.baseVal ?? e.className)).slice(0, 8);
         return { scroll: document.documentElement.scrollWidth, client: w, inner: window.innerWidth, smallest: Math.min(...texts), texts: texts.length, wide };",
    )
    .await;
    assert_eq!(fit["inner"], json!(360), "{fit}");
    assert!(fit["scroll"].as_f64().unwrap() <= fit["client"].as_f64().unwrap(), "the capability view scrolls sideways at 360 px: {fit}");
    assert!(fit["texts"].as_u64().unwrap() > 100, "{fit}");
    assert!(fit["smallest"].as_f64().unwrap() >= 10.0, "chart text below 10 px at 360 px: {fit}");
    js(&c, "document.querySelector(\".capability-characteristic[data-name='propellant']\").scrollIntoView(); return null;").await;
    screenshot(&c, "capability-phone.png").await;
    c.set_window_size(1280, 1700).await.unwrap();

    // A size measured (runout, |δ|): only the upper limit, and the half-normal of scale σ overall,
    // highest at zero; Cpu with its interval. Opened from the list of stored sets.
    let mut runout = String::from("part,nozzle:magnitude [deg]\n");
    for (k, line) in good.lines().skip(1).enumerate() {
        let v: f64 = line.split(',').nth(nozzle_col).unwrap().parse().unwrap();
        runout.push_str(&format!("{},{}\n", k + 1, v.abs()));
    }
    let res = http
        .post(format!("{base}/api/measurement-sets?name=runout&rocket_id={rocket_id}"))
        .header("content-type", "text/csv")
        .body(runout)
        .send()
        .await
        .unwrap();
    assert_eq!(res.status(), 201);
    let runout: Value = res.json().await.unwrap();
    let r = &runout["capability"]["characteristics"][0];
    assert_eq!((r["form"].as_str(), r["lsl"].is_null()), (Some("magnitude"), true), "{r}");
    c.refresh().await.unwrap();
    wait_for(&c, "body[data-ready='true']", 20).await;
    click(&c, "#tab-capability").await;
    click(&c, &format!("#capability-set option[value='{}']", runout["id"])).await;
    wait_for_text(&c, "capability-title", "“runout”", 10).await;
    let shown = js(
        &c,
        "const k = document.querySelector(\".capability-characteristic[data-name='nozzle']\"), h = k.querySelector('svg.histogram');
         const ys = h.querySelector('polyline.fit-curve').getAttribute('points').trim().split(/\\s+/).map(p => Number(p.split(',')[1]));
         return { cards: document.querySelectorAll('.capability-characteristic').length, lsl: h.querySelectorAll('.lsl').length,
                  usl: h.querySelector('line.usl').getAttribute('data-value'), highest_first: ys[0] === Math.min(...ys),
                  cpu: k.querySelector(\"table.indices tr[data-index='cpu']\").textContent, cp: !!k.querySelector(\"table.indices tr[data-index='cp']\") };",
    )
    .await;
    assert_eq!(shown["cards"], 1, "{shown}");
    assert_eq!(shown["lsl"], 0, "a size has no lower limit: {shown}");
    assert_eq!(shown["usl"].as_str().unwrap().parse::<f64>().unwrap(), r["usl"].as_f64().unwrap());
    assert_eq!(shown["highest_first"], true, "not a half-normal: {shown}");
    let cpu = &r["figures"]["cpu"];
    assert!(shown["cpu"].as_str().unwrap().contains(&format!("{}{}", fmt(cpu["value"].as_f64().unwrap(), 2), interval(cpu))), "{shown}");
    assert_eq!(shown["cp"], false, "a size has no Cp: {shown}");
    // Back to the example's set.
    click(&c, &format!("#capability-set option[value='{set_id}']")).await;
    wait_for_text(&c, "capability-title", "“lot A”", 10).await;
    assert_eq!(c.find_all(Locator::Css(".capability-characteristic")).await.unwrap().len(), 8);

    // "Use in plan" on the nozzle: Plan a mix, on the set's design, with the measured entry shown.
    let nozzle = chars.iter().find(|c| c["characteristic"] == "nozzle").unwrap();
    let model = &nozzle["model"];
    click(&c, ".capability-characteristic[data-name='nozzle'] .use-in-plan").await;
    wait_for(&c, "#plan-view:not([hidden])", 20).await;
    wait_for(&c, "#q-nozzle option[value='measured']", 20).await;
    assert_eq!(c.find(Locator::Id("rocket")).await.unwrap().prop("value").await.unwrap(), Some(rocket_id.to_string()));
    let editor = js(&c, "const s = document.getElementById('q-nozzle'); return [s.value, s.selectedOptions[0].textContent, document.getElementById('cpk-nozzle').hidden, document.getElementById('tab-plan').getAttribute('aria-selected')];").await;
    let entry = format!("measured (set {set_id}, Cp {})", fmt(model["cp"].as_f64().unwrap(), 2));
    assert_eq!(editor, json!(["measured", entry, true, "true"]));
    // Flown: the evaluation reads the set (the mix it flew has the data's Cp and mean).
    set_value(&c, "samples", "40").await;
    click(&c, "#evaluate").await;
    wait_for(&c, "tr[data-testid='plan-row']", 120).await;
    wait_for_text(&c, "plan-news", "Plan 1 is in the chart", 20).await;
    let row = c.find(Locator::Css("tr[data-testid='plan-row']")).await.unwrap();
    let eid: i64 = row.attr("data-evaluation").await.unwrap().unwrap().parse().unwrap();
    let e = get(&format!("{base}/api/evaluations/{eid}")).await;
    assert_eq!(e["request"]["rocket_id"], rocket_id);
    let flown = &e["request"]["mix"]["nozzle"];
    assert!((flown["cp"].as_f64().unwrap() - model["cp"].as_f64().unwrap()).abs() < 1e-12, "{flown} vs {model}");
    assert!((flown["mean"].as_f64().unwrap() - model["mean"].as_f64().unwrap()).abs() < 1e-12, "{flown} vs {model}");
    assert_eq!(e["request"]["mix"]["impulse"], "LQ");
    let mix_text = c.find(Locator::Css("[data-testid='plan-mix']")).await.unwrap().text().await.unwrap();
    assert!(mix_text.contains(&entry), "{mix_text}");
    // Predicted on the linear surface with the measurements' uncertainty: the interval the API gives.
    let shown = wait_for(&c, "#prediction:not([hidden]) [data-testid='prediction-interval']", 30).await;
    let low: f64 = shown.attr("data-low").await.unwrap().unwrap().parse().unwrap();
    let high: f64 = shown.attr("data-high").await.unwrap().unwrap().parse().unwrap();
    let surface: Value = http
        .post(format!("{base}/api/surfaces"))
        .json(&json!({ "rocket_id": rocket_id, "method": "linear", "scenario": e["request"]["scenario"] }))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    let mut mix = serde_json::Map::new();
    for n in &names {
        mix.insert(n.clone(), if n == "nozzle" { json!({ "measured": set_id }) } else { json!("LQ") });
    }
    let t: Value = http
        .post(format!("{base}/api/surfaces/{}/contributions", surface["id"]))
        .json(&json!({ "mix": mix }))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    let u = &t["uncertainty"]["interval"];
    assert!(
        (low - u["low"].as_f64().unwrap()).abs() <= 1e-9 * low && (high - u["high"].as_f64().unwrap()).abs() <= 1e-9 * high,
        "{low} {high} vs {u}"
    );
    assert_eq!(t["measured"]["nozzle"]["set_id"], set_id);
    let said = c.find(Locator::Id("prediction")).await.unwrap().text().await.unwrap();
    assert!(said.contains(&format!("95 % interval [{}, {}] m²", fmt(low, 0), fmt(high, 0))), "{said}");
    assert!(said.contains("50 parts"), "{said}");
    js(&c, "window.scrollTo(0, 0); return null;").await;
    screenshot(&c, "capability-plan.png").await;
    // The measured entry shows whole in the editor, and the plan view still fits a phone.
    c.set_window_size(360, 800).await.unwrap();
    let fit = js(
        &c,
        "const s = document.getElementById('q-nozzle'), ctx = document.createElement('canvas').getContext('2d');
         ctx.font = getComputedStyle(s).font;
         const text = ctx.measureText(s.selectedOptions[0].textContent).width;
         return [document.documentElement.scrollWidth <= document.documentElement.clientWidth, text < s.clientWidth, text, s.clientWidth];",
    )
    .await;
    assert_eq!((&fit[0], &fit[1]), (&json!(true), &json!(true)), "at 360 px: {fit}");
    c.set_window_size(1280, 1700).await.unwrap();

    // The plan's printable report: the measured nozzle's set, parts, Cp and Cpk with intervals, verdicts.
    let before = c.windows().await.unwrap();
    click(&c, "tr[data-testid='plan-row'] [data-testid='plan-report']").await;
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
    let row =
        c.find(Locator::Css("#report-capability:not([hidden]) [data-testid='report-capability-row'][data-step='nozzle']")).await.unwrap();
    let text = row.text().await.unwrap();
    let f = &nozzle["figures"];
    for want in [
        format!("“lot A” (set {set_id}, version 1)"),
        format!("{} {}", fmt(f["cp"]["value"].as_f64().unwrap(), 2), interval(&f["cp"])),
        format!("{} {}", fmt(f["cpk"]["value"].as_f64().unwrap(), 2), interval(&f["cpk"])),
        nozzle["checks"][1]["sentence"].as_str().unwrap().to_string(),
    ] {
        assert!(text.contains(&want), "{text:?} lacks {want:?}");
    }
    assert_eq!(c.find_all(Locator::Css("#report-capability [data-testid='report-capability-row']")).await.unwrap().len(), 1);
    assert_eq!(row.find_all(Locator::Css(".verdict")).await.unwrap().len(), 3);
    let level = c.find(Locator::Css("tr[data-step='nozzle'] [data-testid='report-level']")).await.unwrap().text().await.unwrap();
    assert!(level.starts_with("measured: “lot A”"), "{level}");
    screenshot(&c, "capability-report.png").await;
    c.close().await.unwrap();
}
