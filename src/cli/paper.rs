//! `tolplan paper`: the paper's nine cases and its DOE with our model, beside the published figures.

use std::path::{Path, PathBuf};

use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;
use tolplan::dispersion::{MAX_SAMPLES, MIN_SAMPLES};
use tolplan::error::ValidationError;
use tolplan::flight::FlightOptions;
use tolplan::paper::svg;
use tolplan::paper::{CaseResult, Doe, doe, largest_factor, run_cases};
use tolplan::rocket::Rocket;

use super::CliError;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Rockets per case.
    #[arg(long, default_value_t = 1000, allow_negative_numbers = true)]
    samples: i64,
    /// Seed of the random errors.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Write summary.json, each case's impacts (CSV) and scatter (SVG, all nine on one scale) and
    /// index.html (the nine side by side with the summary table) into this directory.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// A rocket design (JSON) instead of the reference rocket: one with the paper's four
    /// characteristics by name (`warhead`, `warhead_chamber`, `propellant`, `nozzle`), as
    /// `tolplan design` prints them, to fly the nine cases on a variant of it.
    #[arg(long, value_name = "FILE")]
    design: Option<PathBuf>,
}

/// One case in `summary.json`.
#[derive(Debug, Serialize)]
struct CaseSummary {
    case: u32,
    label: &'static str,
    mix: String,
    sigma_range_m: f64,
    sigma_drift_m: f64,
    pi_range_m: [f64; 2],
    pi_drift_m: [f64; 2],
    area_m2: f64,
    area_ci95_m2: [f64; 2],
    ellipse95_area_m2: f64,
    area_ratio_to_case_1: f64,
    correlation: f64,
    correlation_p: f64,
    skewness_range: f64,
    skewness_drift: f64,
    excess_kurtosis_range: f64,
    excess_kurtosis_drift: f64,
    shapiro_range_w: Option<f64>,
    shapiro_range_p: Option<f64>,
    shapiro_drift_w: Option<f64>,
    shapiro_drift_p: Option<f64>,
    paper_sigma_range_m: f64,
    paper_sigma_drift_m: f64,
    paper_pi_range_m: [f64; 2],
    paper_pi_drift_m: [f64; 2],
    paper_area_m2: f64,
    paper_area_ratio_to_case_1: f64,
}

#[derive(Debug, Serialize)]
struct Summary<'a> {
    samples: u64,
    seed: u64,
    cases: Vec<CaseSummary>,
    doe: &'a Doe,
}

fn summarise(cases: &[CaseResult]) -> Vec<CaseSummary> {
    let (ours_1, paper_1) = (cases[0].dispersion.area_m2, cases[0].paper.area_m2);
    cases
        .iter()
        .map(|c| {
            let d = &c.dispersion;
            let (psr, psd) = c.paper.sigma_m();
            CaseSummary {
                case: c.paper.case,
                label: c.paper.label,
                mix: c.paper.mix.to_string(),
                sigma_range_m: d.range.sd_m,
                sigma_drift_m: d.drift.sd_m,
                pi_range_m: d.range.pi95_m,
                pi_drift_m: d.drift.pi95_m,
                area_m2: d.area_m2,
                area_ci95_m2: d.area_ci95_m2,
                ellipse95_area_m2: d.ellipse95_area_m2,
                area_ratio_to_case_1: d.area_m2 / ours_1,
                correlation: d.correlation,
                correlation_p: d.correlation_p,
                skewness_range: d.range.skewness,
                skewness_drift: d.drift.skewness,
                excess_kurtosis_range: d.range.excess_kurtosis,
                excess_kurtosis_drift: d.drift.excess_kurtosis,
                shapiro_range_w: d.range.shapiro_w,
                shapiro_range_p: d.range.shapiro_p,
                shapiro_drift_w: d.drift.shapiro_w,
                shapiro_drift_p: d.drift.shapiro_p,
                paper_sigma_range_m: psr,
                paper_sigma_drift_m: psd,
                paper_pi_range_m: c.paper.pi_range_m,
                paper_pi_drift_m: c.paper.pi_drift_m,
                paper_area_m2: c.paper.area_m2,
                paper_area_ratio_to_case_1: c.paper.area_m2 / paper_1,
            }
        })
        .collect()
}

fn print_report(s: &[CaseSummary], doe: &Doe) {
    println!("case  sigma range m (paper, ratio)   sigma drift m (paper, ratio)   area m² (paper)         area/case 1 (paper, ours/paper)");
    for c in s {
        println!(
            "{:>4}  {:>7.1} ({:>6.1}, {:>5.2})        {:>6.1} ({:>5.1}, {:>5.2})         {:>8.0} ({:>8.0})    {:>6.3} ({:>6.3}, {:>5.2})",
            c.case,
            c.sigma_range_m,
            c.paper_sigma_range_m,
            c.sigma_range_m / c.paper_sigma_range_m,
            c.sigma_drift_m,
            c.paper_sigma_drift_m,
            c.sigma_drift_m / c.paper_sigma_drift_m,
            c.area_m2,
            c.paper_area_m2,
            c.area_ratio_to_case_1,
            c.paper_area_ratio_to_case_1,
            c.area_ratio_to_case_1 / c.paper_area_ratio_to_case_1
        );
    }
    println!();
    println!("case  PI range m                PI drift m           correlation (p)   skew r/d      ex. kurtosis r/d   Shapiro-Wilk p r/d");
    let p = |v: Option<f64>| v.map_or("n/a".into(), |x| format!("{x:.3}"));
    for c in s {
        println!(
            "{:>4}  [{:>8.1}, {:>8.1}]  [{:>6.1}, {:>6.1}]   {:>6.3} ({:.3})    {:>5.2} {:>5.2}   {:>6.2} {:>6.2}       {} {}",
            c.case,
            c.pi_range_m[0],
            c.pi_range_m[1],
            c.pi_drift_m[0],
            c.pi_drift_m[1],
            c.correlation,
            c.correlation_p,
            c.skewness_range,
            c.skewness_drift,
            c.excess_kurtosis_range,
            c.excess_kurtosis_drift,
            p(c.shapiro_range_p),
            p(c.shapiro_drift_p)
        );
    }
    println!();
    println!("DOE ({})", doe.levels);
    println!("  factor            range: coef   SE    95 % CI            drift: coef   SE    95 % CI");
    for (r, d) in doe.range.iter().zip(&doe.drift) {
        println!(
            "  {:<16} {:>10.2} {:>5.2} [{:>8.2}, {:>8.2}]   {:>10.2} {:>5.2} [{:>7.2}, {:>7.2}]",
            r.factor, r.coefficient, r.standard_error, r.ci95[0], r.ci95[1], d.coefficient, d.standard_error, d.ci95[0], d.ci95[1]
        );
    }
    let name = |e: Option<&tolplan::dispersion::doe::Effect>| e.map_or("none".to_string(), |e| e.factor.clone());
    println!("  largest effect: range {}, drift {}", name(largest_factor(&doe.range)), name(largest_factor(&doe.drift)));
}

fn write_out(dir: &Path, cases: &[CaseResult], summary: &Summary) -> Result<(), CliError> {
    let fail = |path: &Path, e: &dyn std::fmt::Display| CliError::Write { path: path.to_owned(), message: e.to_string() };
    std::fs::create_dir_all(dir).map_err(|e| fail(dir, &e))?;
    let path = dir.join("summary.json");
    let json = serde_json::to_string_pretty(summary).map_err(|e| fail(&path, &e))?;
    std::fs::write(&path, json + "\n").map_err(|e| fail(&path, &e))?;
    let points: Vec<Vec<(f64, f64)>> = cases.iter().map(|c| c.impacts.iter().map(|s| (s.range_m, s.drift_m)).collect()).collect();
    // One scale for all nine, so that the scatters compare by eye.
    let extents: Vec<svg::Extent> = cases.iter().zip(&points).map(|(c, p)| svg::Extent::of(p, &c.dispersion)).collect();
    let scale = svg::Scale::shared(&extents);
    for (c, points) in cases.iter().zip(&points) {
        let path = dir.join(format!("case_{}.csv", c.paper.case));
        let mut w = csv::Writer::from_path(&path).map_err(|e| fail(&path, &e))?;
        for s in &c.impacts {
            w.serialize(s).map_err(|e| fail(&path, &e))?;
        }
        w.flush().map_err(|e| fail(&path, &e))?;
        let path = dir.join(format!("case_{}.svg", c.paper.case));
        let title = format!("Case {}: {}", c.paper.case, c.paper.label);
        std::fs::write(&path, svg::scatter(&title, points, &c.dispersion, &scale)).map_err(|e| fail(&path, &e))?;
    }
    let path = dir.join("index.html");
    std::fs::write(&path, index_html(summary, &scale)).map_err(|e| fail(&path, &e))?;
    Ok(())
}

/// `index.html`: the nine scatters side by side (all on `scale`) and the summary beside the
/// paper's figures. Self-contained: the style is inline and the images are the files beside it.
fn index_html(summary: &Summary, scale: &svg::Scale) -> String {
    use std::fmt::Write;
    let e = svg::escape;
    let mut h = String::new();
    let _ = write!(
        h,
        r#"<!doctype html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>tolplan paper: the nine cases</title>
<style>
body {{ font-family: sans-serif; margin: 1.5rem; color: #222; }}
.cases {{ display: grid; grid-template-columns: repeat(auto-fill, minmax(300px, 1fr)); gap: 1rem; }}
figure {{ margin: 0; }}
figure img {{ width: 100%; height: auto; border: 1px solid #ddd; }}
figcaption {{ font-size: 0.9rem; margin-top: 0.25rem; overflow-wrap: anywhere; }}
.table {{ overflow-x: auto; }}
table {{ border-collapse: collapse; margin-top: 1rem; font-size: 0.9rem; }}
th, td {{ border: 1px solid #ccc; padding: 0.25rem 0.5rem; }}
td {{ white-space: nowrap; }}
td {{ text-align: right; font-variant-numeric: tabular-nums; }}
td.text {{ text-align: left; }}
.paper {{ color: #666; }}
</style>
</head>
<body>
<h1>The paper's nine cases</h1>
<p>{} rockets per case, seed {}. Every scatter is drawn on one scale ({:.3} m per pixel, range {} to {} m,
drift {} to {} m, grid every {} m), so their sizes compare directly.</p>
<div class="cases">
"#,
        summary.samples,
        summary.seed,
        1.0 / scale.px_per_m,
        scale.range.label(scale.range.lo),
        scale.range.label(scale.range.hi),
        scale.drift.label(scale.drift.lo),
        scale.drift.label(scale.drift.hi),
        scale.range.label(scale.range.step),
    );
    for c in &summary.cases {
        let _ = writeln!(
            h,
            r#"<figure><img src="case_{0}.svg" alt="Case {0}: impacts and ellipses"><figcaption>Case {0}: {1} ({2})</figcaption></figure>"#,
            c.case,
            e(c.label),
            e(&c.mix.replace(',', ", "))
        );
    }
    h.push_str(
        r#"</div>
<h2>Ours beside the paper's</h2>
<div class="table">
<table>
<thead>
<tr><th rowspan="2">case</th><th rowspan="2">label</th><th colspan="2">σ range, m</th><th colspan="2">σ drift, m</th><th colspan="2">95 % PI range, m</th><th colspan="2">95 % PI drift, m</th><th colspan="2">area, m²</th><th colspan="2">area / case 1</th><th rowspan="2">area 95 % CI, m²</th><th rowspan="2">95 % ellipse, m²</th><th rowspan="2">correlation (p)</th></tr>
<tr><th>ours</th><th class="paper">paper</th><th>ours</th><th class="paper">paper</th><th>ours</th><th class="paper">paper</th><th>ours</th><th class="paper">paper</th><th>ours</th><th class="paper">paper</th><th>ours</th><th class="paper">paper</th></tr>
</thead>
<tbody>
"#,
    );
    let pi = |v: [f64; 2]| format!("{:.1} – {:.1}", v[0], v[1]);
    for c in &summary.cases {
        let _ = writeln!(
            h,
            r#"<tr><td>{}</td><td class="text">{}</td><td>{:.1}</td><td class="paper">{:.1}</td><td>{:.1}</td><td class="paper">{:.1}</td><td>{}</td><td class="paper">{}</td><td>{}</td><td class="paper">{}</td><td>{:.0}</td><td class="paper">{:.0}</td><td>{:.3}</td><td class="paper">{:.3}</td><td>{:.0} – {:.0}</td><td>{:.0}</td><td>{:.3} ({:.3})</td></tr>"#,
            c.case,
            e(c.label),
            c.sigma_range_m,
            c.paper_sigma_range_m,
            c.sigma_drift_m,
            c.paper_sigma_drift_m,
            pi(c.pi_range_m),
            pi(c.paper_pi_range_m),
            pi(c.pi_drift_m),
            pi(c.paper_pi_drift_m),
            c.area_m2,
            c.paper_area_m2,
            c.area_ratio_to_case_1,
            c.paper_area_ratio_to_case_1,
            c.area_ci95_m2[0],
            c.area_ci95_m2[1],
            c.ellipse95_area_m2,
            c.correlation,
            c.correlation_p,
        );
    }
    h.push_str(
        "</tbody>\n</table>\n</div>\n<p>The paper's area is the ellipse on the two 95 % prediction intervals, π/4 × the two widths; the calibrated ellipse holds 95 % of impacts of a normal cloud. The paper's σ are its prediction-interval half-widths / 1.9633. The full figures, with the DOE, are in summary.json.</p>\n</body>\n</html>\n",
    );
    h
}

pub fn run(args: &Args) -> Result<(), CliError> {
    let samples = u64::try_from(args.samples).ok().filter(|n| (MIN_SAMPLES..=MAX_SAMPLES).contains(n)).ok_or_else(|| {
        ValidationError::new("--samples", format!("must be between {MIN_SAMPLES} and {MAX_SAMPLES} (got {})", args.samples))
    })?;
    let rocket = match &args.design {
        Some(path) => {
            let rocket = Rocket::new(super::read_json(path)?)?;
            let names: Vec<&str> = rocket.characteristics.iter().map(|c| c.name.as_str()).collect();
            let (mut have, mut want) = (names.clone(), tolplan::paper::PAPER_CHARACTERISTICS.to_vec());
            have.sort_unstable();
            want.sort_unstable();
            if have != want {
                return Err(ValidationError::new(
                    "--design",
                    format!(
                        "the paper's nine cases set the paper's four characteristics, so the design must list exactly {} (it lists {})",
                        tolplan::paper::PAPER_CHARACTERISTICS.join(", "),
                        names.join(", ")
                    ),
                )
                .into());
            }
            rocket
        }
        None => Rocket::reference(),
    };
    let opts = FlightOptions::default();
    let bar = ProgressBar::new(9 * samples);
    bar.set_style(
        ProgressStyle::with_template("case {msg} {bar:40} {pos}/{len} rockets, {eta} left").map_err(|e| CliError::Failed(e.to_string()))?,
    );
    let fail = |e: &dyn std::fmt::Display| CliError::Failed(e.to_string());
    let cases = run_cases(&rocket, samples, args.seed, &opts, &|case, done| {
        bar.set_message(case.to_string());
        bar.set_position((case as u64 - 1) * samples + done);
    });
    bar.finish_and_clear();
    let cases = cases.map_err(|e| fail(&e))?;
    let doe = doe(&rocket, &opts).map_err(|e| fail(&e))?;
    let summary = Summary { samples, seed: args.seed, cases: summarise(&cases), doe: &doe };
    print_report(&summary.cases, &doe);
    if let Some(dir) = &args.out {
        write_out(dir, &cases, &summary)?;
    }
    Ok(())
}
