//! `tolplan evaluate`: the dispersion of one quality mix.

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

use indicatif::{ProgressBar, ProgressStyle};
use tolplan::dispersion::linear::LinearPredictor;
use tolplan::dispersion::{Evaluation, EvaluationError, EvaluationRequest, MAX_SAMPLES, MIN_SAMPLES, Prepared};
use tolplan::error::ValidationError;
use tolplan::flight::{Aim, FlightOptions, Scenario};
use tolplan::quality::QualityMix;
use tolplan::rocket::{Rocket, RocketDesign};

use super::{CliError, read_json};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Quality per step, `name=QUALITY` joined by commas: QUALITY is a level (LQ, SQ, HQ), a Cp
    /// from 0.1 to 10, or none; an off-centre process adds `/cpk=K` (0 < K <= Cp; the mean is
    /// shifted towards the upper limit) or `/mean=M` (the process mean, in the characteristic's
    /// unit), e.g. warhead=SQ,warhead_chamber=HQ,propellant=1.4/cpk=1.2,nozzle=LQ/mean=0.01
    #[arg(long)]
    mix: String,
    /// Number of rockets.
    #[arg(long, default_value_t = 1000, allow_negative_numbers = true, help = format!("Number of rockets ({MIN_SAMPLES} to {MAX_SAMPLES})"))]
    samples: i64,
    /// Seed of the random errors (the same seed gives the same rockets at any thread count).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Target range, m, for which the launcher is laid (ideal rocket).
    #[arg(long, default_value_t = 13_700.0, allow_negative_numbers = true)]
    range_m: f64,
    /// Quadrant elevation of the launcher, degrees, instead of a target range (as a scenario's
    /// `aim.qe_deg`).
    #[arg(long, conflicts_with = "range_m", allow_negative_numbers = true)]
    qe_deg: Option<f64>,
    /// A rocket design (JSON) instead of the reference rocket.
    #[arg(long, value_name = "FILE")]
    design: Option<PathBuf>,
    /// Print one JSON object (with every impact) instead of the summary.
    #[arg(long)]
    json: bool,
    /// Also write every impact to this CSV file (sample,range_m,drift_m,time_s: the API's CSV).
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
}

/// Writes the impacts as the API's CSV answer does.
fn write_csv(path: &std::path::Path, impacts: &[tolplan::dispersion::ImpactSample]) -> Result<(), CliError> {
    use std::io::Write;
    let failed = |e: std::io::Error| CliError::Write { path: path.to_path_buf(), message: e.to_string() };
    let mut out = std::io::BufWriter::new(std::fs::File::create(path).map_err(failed)?);
    writeln!(out, "sample,range_m,drift_m,time_s").map_err(failed)?;
    for i in impacts {
        writeln!(out, "{},{},{},{}", i.sample, i.range_m, i.drift_m, i.time_s).map_err(failed)?;
    }
    out.flush().map_err(failed)
}

/// The request's field as the flag that set it.
fn flag(e: ValidationError) -> ValidationError {
    match e.field.as_str() {
        "samples" => ValidationError::new("--samples", e.rule),
        "aim.range_m" => ValidationError::new("--range-m", e.rule),
        "aim.qe_deg" => ValidationError::new("--qe-deg", e.rule),
        _ => e,
    }
}

pub fn run(args: &Args) -> Result<(), CliError> {
    let mix: QualityMix = args.mix.parse()?;
    let samples = u64::try_from(args.samples).map_err(|_| {
        ValidationError::new("--samples", format!("must be between {MIN_SAMPLES} and {MAX_SAMPLES} (got {})", args.samples))
    })?;
    let design: RocketDesign = match &args.design {
        Some(path) => read_json(path)?,
        None => tolplan::rocket::reference_design(),
    };
    let rocket = Rocket::new(design)?;
    let aim = args.qe_deg.map_or(Aim::RangeM(args.range_m), Aim::QeDeg);
    let req = EvaluationRequest { scenario: Scenario { aim, ..Default::default() }, mix, samples, seed: args.seed };
    req.validate().map_err(flag)?;
    // A bar on the terminal for long runs; hidden when stderr is not a terminal.
    let bar = ProgressBar::new(samples);
    bar.set_style(ProgressStyle::with_template("{bar:40} {pos}/{len} rockets, {eta} left").map_err(|e| CliError::Failed(e.to_string()))?);
    let cancel = AtomicBool::new(false);
    let result = (|| {
        let prepared = Prepared::new(std::sync::Arc::new(rocket.clone()), req.clone(), FlightOptions::default())?;
        // Before the run: a limit the rocket cannot fly at is the design's to fix.
        prepared.fly_limits()?;
        let impacts = prepared.run(0..samples, &|done| bar.set_position(done), &cancel)?;
        let (range, drift): (Vec<f64>, Vec<f64>) = impacts.iter().map(|s| (s.range_m, s.drift_m)).unzip();
        let plain = prepared.result(&range, &drift)?;
        // The control-variate estimates beside the plain ones (4N + 1 more flights): a control
        // that cannot be flown leaves the plain result alone.
        let result = match LinearPredictor::for_run(&prepared) {
            Ok(control) => control.control(&prepared, plain, &range, &drift),
            Err(_) => plain,
        };
        Ok::<_, EvaluationError>(Evaluation { result, impacts })
    })();
    bar.finish_and_clear();
    // A target out of the rocket's reach, or a limit it cannot fly at, is the caller's mistake:
    // name the flag or the field.
    let e = result.map_err(|e| e.as_validation().map_or_else(|| CliError::Failed(e.to_string()), |v| CliError::Invalid(flag(v))))?;
    if let Some(path) = &args.csv {
        write_csv(path, &e.impacts)?;
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&e).map_err(|e| CliError::Failed(e.to_string()))?);
        return Ok(());
    }
    let d = &e.dispersion;
    // In the design's order of its characteristics, as the user thinks of them.
    let mix: Vec<String> = rocket.characteristics.iter().filter_map(|c| e.mix.get(&c.name).map(|q| format!("{}={q}", c.name))).collect();
    println!("mix {}  ({} rockets, seed {}, QE {:.4} deg)", mix.join(","), e.samples, e.seed, e.qe_deg);
    println!("                 mean        sd [95 % CI]                 95 % PI of one impact");
    for (name, a) in [("range", &d.range), ("drift", &d.drift)] {
        println!(
            "  {name} m  {:>11.1}  {:>7.1} [{:.1}, {:.1}]   [{:.1}, {:.1}]",
            a.mean_m, a.sd_m, a.sd_ci95_m[0], a.sd_ci95_m[1], a.pi95_m[0], a.pi95_m[1]
        );
    }
    let pct = |x: f64| 100.0 * x;
    println!(
        "  paper's area (π·a·b on the two 95 % PIs) {:>8.0} m²  [95 % CI {:.0}, {:.0}]  holds {:.1} % of these rockets [{:.1}, {:.1}]",
        d.area_m2,
        d.area_ci95_m2[0],
        d.area_ci95_m2[1],
        pct(d.area_share),
        pct(d.area_share_ci95[0]),
        pct(d.area_share_ci95[1])
    );
    println!(
        "  95 % ellipse (holds 95 % of rockets)     {:>8.0} m²  [95 % CI {:.0}, {:.0}]  share of further rockets inside [{:.1}, {:.1}] %, q = {:.2}",
        d.ellipse95_area_m2,
        d.ellipse95_area_ci95_m2[0],
        d.ellipse95_area_ci95_m2[1],
        pct(d.ellipse95_share_ci95[0]),
        pct(d.ellipse95_share_ci95[1]),
        d.ellipse95_radius2
    );
    println!("  range-drift correlation      {:>10.3}     (p = {:.3})", d.correlation, d.correlation_p);
    if let Some(c) = &e.controlled {
        print_controlled(c);
    }
    let sw = |a: &tolplan::dispersion::AxisStats| a.shapiro_p.map_or("n/a".to_string(), |p| format!("{p:.3}"));
    println!("  Shapiro-Wilk p  range {}  drift {}", sw(&d.range), sw(&d.drift));
    print_characteristics(&e.characteristics);
    // What drives it, from the linear surface of the same rocket and scenario (some 33 flights), with
    // the terms its check refuses taken from Monte Carlo runs (the surface a goal would use).
    let (lin, surface) = tolplan::dispersion::linear::build_linear_complete(
        std::sync::Arc::new(rocket.clone()),
        &req.scenario,
        1000,
        req.seed,
        &FlightOptions::default(),
    )
    .map_err(|e| CliError::Failed(e.to_string()))?;
    let (vr, vd, _) = surface.predict(&e.mix);
    if surface.monte_carlo_terms.is_empty() {
        println!("  linear surface predicts σ range {:.1} m, σ drift {:.1} m", vr.sqrt(), vd.sqrt());
    } else {
        println!(
            "  surface predicts σ range {:.1} m, σ drift {:.1} m (linear, but {} from Monte Carlo runs: the linear check found them not linear)",
            vr.sqrt(),
            vd.sqrt(),
            surface.monte_carlo_terms.join(", ")
        );
        print_fallback_terms(&lin);
    }
    super::optimize::print_drivers(&surface, &e.mix);
    Ok(())
}

/// Each fallback run: its rockets, the stated precision of its variances and what it reached.
pub fn print_fallback_terms(lin: &tolplan::dispersion::linear::LinearSurface) {
    for t in &lin.fallback_terms {
        let pct = |x: f64| 100.0 * x;
        match (t.samples, t.achieved_precision) {
            (Some(n), Some([r, d])) => println!(
                "    {}: {} rockets (sized {} up front from the check's kurtosis {:.1}/{:.1}); 95 % interval of its variances ±{:.1} % range, ±{:.1} % drift, stated ±{:.1} %{}",
                t.role,
                n,
                t.planned_samples,
                t.model_kurtosis[0],
                t.model_kurtosis[1],
                pct(r),
                pct(d),
                pct(t.stated_precision),
                if t.precision_met == Some(false) { " (NOT met: at the most rockets a run may have)" } else { "" }
            ),
            _ => println!("    {}: {} rockets planned, stated ±{:.1} %", t.role, t.planned_samples, pct(t.stated_precision)),
        }
    }
}

/// Each characteristic as its process makes it: σ and mean in its unit, Cp, Cpk, parts per million
/// outside the specification limits.
pub fn print_characteristics(list: &[tolplan::quality::CharacteristicReport]) {
    println!("  characteristic        quality      unit      LSL      USL        σ     mean     Cp    Cpk  out of spec");
    let opt = |x: Option<f64>| x.map_or("-".to_string(), |v| format!("{v:.3}"));
    for c in list {
        println!(
            "  {:<20}  {:<11}  {:<7} {:>8} {:>8} {:>8.4} {:>8.4} {:>6} {:>6}  {:>8.1} ppm",
            c.name,
            c.quality,
            c.unit,
            c.lsl,
            c.usl,
            c.sigma,
            c.mean,
            opt(c.cp),
            opt(c.cpk),
            c.ppm_out_of_spec
        );
    }
}

/// The control-variate estimates, beside the plain ones above.
fn print_controlled(c: &tolplan::dispersion::stats::control::ControlledDispersion) {
    if !c.control_used {
        println!(
            "  controlled by the linear prediction: not used (ρ = {:.3}, {:.3}: it would not narrow the area's interval)",
            c.rho[0], c.rho[1]
        );
        return;
    }
    println!(
        "  controlled by each rocket's linear prediction (ρ = {:.4} range, {:.4} drift; as precise as {:.0} plain rockets):",
        c.rho[0], c.rho[1], c.equivalent_samples
    );
    println!(
        "    sd range {:.1} [{:.1}, {:.1}] m, drift {:.1} [{:.1}, {:.1}] m, correlation {:.3} [{:.3}, {:.3}]",
        c.range_sd_m,
        c.range_sd_ci95_m[0],
        c.range_sd_ci95_m[1],
        c.drift_sd_m,
        c.drift_sd_ci95_m[0],
        c.drift_sd_ci95_m[1],
        c.correlation,
        c.correlation_ci95[0],
        c.correlation_ci95[1]
    );
    println!("    paper's area {:.0} m²  [95 % CI {:.0}, {:.0}]", c.area_m2, c.area_ci95_m2[0], c.area_ci95_m2[1]);
}
