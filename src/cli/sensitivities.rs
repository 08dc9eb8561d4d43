//! `tolplan sensitivities`: the impact's derivatives with respect to each characteristic (and the
//! scenario's other dispersions), the linear surface they give, and its linearity check.

use std::path::PathBuf;
use std::sync::Arc;

use std::sync::atomic::AtomicBool;

use tolplan::dispersion::EvaluationRequest;
use tolplan::dispersion::linear::{LinearOptions, build_linear};
use tolplan::dispersion::surface::{Surface, build};
use tolplan::flight::{Aim, FlightOptions, Scenario};
use tolplan::rocket::{Rocket, RocketDesign};

use super::{CliError, read_json};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// A rocket design (JSON) instead of the reference rocket.
    #[arg(long, value_name = "FILE")]
    design: Option<PathBuf>,
    /// Target range, m, for which the launcher is laid.
    #[arg(long, default_value_t = 13_700.0, allow_negative_numbers = true)]
    range_m: f64,
    /// Print one JSON object (sensitivities, surface, check) instead of the tables.
    #[arg(long)]
    json: bool,
    /// Also judge the linear surface, and the Monte Carlo surface (1000 rockets per run, seed 1),
    /// against direct Monte Carlo runs of this many rockets of the check plans (the paper's ten for
    /// the reference rocket), with `--judge-seed`.
    #[arg(long, value_name = "ROCKETS")]
    judge: Option<u64>,
    /// The seed of the judging runs (one neither surface used).
    #[arg(long, default_value_t = 7)]
    judge_seed: u64,
}

pub fn run(args: &Args) -> Result<(), CliError> {
    let design: RocketDesign = match &args.design {
        Some(path) => read_json(path)?,
        None => tolplan::rocket::reference_design(),
    };
    let rocket = Arc::new(Rocket::new(design)?);
    if let Some(samples) = args.judge
        && !(tolplan::dispersion::MIN_SAMPLES..=tolplan::dispersion::MAX_SAMPLES).contains(&samples)
    {
        return Err(tolplan::error::ValidationError::new(
            "--judge",
            format!("must be between {} and {} (got {samples})", tolplan::dispersion::MIN_SAMPLES, tolplan::dispersion::MAX_SAMPLES),
        )
        .into());
    }
    let scenario = Scenario { aim: Aim::RangeM(args.range_m), ..Default::default() };
    scenario.validate().map_err(|e| tolplan::error::ValidationError::new("--range-m", e.rule))?;
    let started = std::time::Instant::now();
    // A target out of reach, or a limit the rocket cannot fly at, names its flag or field.
    let lin = build_linear(rocket.clone(), &scenario, &FlightOptions::default(), LinearOptions::default()).map_err(|e| {
        e.as_validation().map_or_else(
            || CliError::Failed(e.to_string()),
            |v| match v.field.as_str() {
                "aim.range_m" => CliError::Invalid(tolplan::error::ValidationError::new("--range-m", v.rule)),
                _ => CliError::Invalid(v),
            },
        )
    })?;
    let elapsed = started.elapsed();
    if let Some(samples) = args.judge {
        return judge(&rocket, &scenario, &lin.surface, samples, args.judge_seed);
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&lin).map_err(|e| CliError::Failed(e.to_string()))?);
        return Ok(());
    }
    println!(
        "impact derivatives, m per unit (central differences at ±σ of low quality; {} flights, {} more for the check, {:.0} ms)",
        lin.flights_sensitivities,
        lin.flights_check,
        elapsed.as_secs_f64() * 1e3
    );
    println!("  {:<24} {:>8} {:>10}   {:>11} {:>11}   {:>11} {:>11}", "input", "unit", "step", "c range", "c drift", "s range", "s drift");
    for s in &lin.sensitivities {
        let [cr, cd] = s.c_m_per_unit;
        let (sr, sd) = s.s_m_per_unit.map_or((String::new(), String::new()), |[r, d]| (format!("{r:>11.1}"), format!("{d:>11.1}")));
        println!("  {:<24} {:>8} {:>10.5}   {cr:>11.1} {cd:>11.1}   {sr:>11} {sd:>11}", s.name, s.unit, s.step);
    }
    println!("linearity check: shifts off linear (rms, at σ and 3σ) and the variance error of the linear terms per level");
    println!(
        "  {:<24} {:>7} {:>7}   {:>15} {:>15} {:>15}  terms from",
        "input", "at σ", "at 3σ", "LQ range/drift", "SQ range/drift", "HQ range/drift"
    );
    let mut negligible = false;
    for c in &lin.checks {
        // A term under NEGLIGIBLE_SHARE of a variance shows its error as a share of the total
        // variance (marked T): its own relative error can be −96 % of almost nothing.
        let cell = |own: f64, of_total: f64, share: f64| {
            if share < tolplan::dispersion::linear::NEGLIGIBLE_SHARE {
                format!("{:>+5.2}T", 100.0 * of_total)
            } else {
                format!("{:>+6.1}", 100.0 * own)
            }
        };
        negligible |= c.share_at_worst.iter().any(|s| *s < tolplan::dispersion::linear::NEGLIGIBLE_SHARE);
        let levels: Vec<String> = c
            .levels
            .iter()
            .map(|l| {
                format!(
                    "{}/{} %",
                    cell(l.range_variance_error, l.error_of_total[0], c.share_at_worst[0]),
                    cell(l.drift_variance_error, l.error_of_total[1], c.share_at_worst[1])
                )
            })
            .collect();
        println!(
            "  {:<24} {:>5.1} % {:>5.1} %   {:>15}  {}",
            c.name,
            100.0 * c.shift_deviation[0],
            100.0 * c.shift_deviation[1],
            levels.join(" "),
            if c.falls_back {
                match lin.fallback_terms.iter().find(|t| t.role == tolplan::dispersion::surface::RunRole::Single(c.name.clone())) {
                    Some(t) => format!(
                        "Monte Carlo (not linear; {} rockets for its variances to ±{:.0} % at 95 %)",
                        t.planned_samples,
                        100.0 * t.stated_precision
                    ),
                    None => "Monte Carlo (not linear)".to_string(),
                }
            } else {
                "linear".to_string()
            }
        );
    }
    if negligible {
        println!(
            "  T: a term under {:.0} % of that variance (every input at its worst level): its error as a share of the total variance, not of its own",
            100.0 * tolplan::dispersion::linear::NEGLIGIBLE_SHARE
        );
    }
    println!("  largest area error with every characteristic at LQ: {:.2} %", 100.0 * lin.surface.model_area_error);
    Ok(())
}

/// The linear and the Monte Carlo surface's σ against direct runs of the check plans: each σ with
/// the run's 95 % interval, and whether the prediction lies inside it.
fn judge(rocket: &Arc<Rocket>, scenario: &Scenario, linear: &Surface, samples: u64, seed: u64) -> Result<(), CliError> {
    let opts = FlightOptions::default();
    let plans = tolplan::planning::check_plans(&rocket.characteristics);
    let failed = |e: tolplan::dispersion::EvaluationError| CliError::Failed(e.to_string());
    eprintln!("Monte Carlo surface: 1000 rockets per run, seed 1 ...");
    let mc = build(rocket, scenario, 1000, 1, &[], &opts, &|_, _| {}).map_err(failed)?.surface;
    println!(
        "check plans against direct runs of {samples} rockets (seed {seed}): σ, m, with the run's 95 % interval; L = linear surface, MC = Monte Carlo surface"
    );
    println!("  {:<34} {:>22} {:>8} {:>8}   {:>20} {:>8} {:>8}", "plan", "range σ [95 % CI]", "L", "MC", "drift σ [95 % CI]", "L", "MC");
    let mut misses = [0usize; 4];
    for (k, mix) in plans.iter().enumerate() {
        eprintln!("plan {} of {} ...", k + 1, plans.len());
        let req = EvaluationRequest { scenario: scenario.clone(), mix: mix.clone(), samples, seed };
        let d = tolplan::dispersion::evaluate(rocket, &req, &opts, &|_| {}, &AtomicBool::new(false)).map_err(failed)?.dispersion;
        let (lr, ld, _) = linear.predict(mix);
        let (mr, md, _) = mc.predict(mix);
        let mark = |v: f64, ci: [f64; 2], slot: &mut usize| {
            let inside = (ci[0]..=ci[1]).contains(&v);
            if !inside {
                *slot += 1;
            }
            format!("{v:>7.1}{}", if inside { " " } else { "*" })
        };
        let (r, dr) = (d.range, d.drift);
        let cells = [
            mark(lr.sqrt(), r.sd_ci95_m, &mut misses[0]),
            mark(mr.sqrt(), r.sd_ci95_m, &mut misses[1]),
            mark(ld.sqrt(), dr.sd_ci95_m, &mut misses[2]),
            mark(md.sqrt(), dr.sd_ci95_m, &mut misses[3]),
        ];
        println!(
            "  {:<34} {:>7.1} [{:>6.1}, {:>6.1}] {} {}   {:>6.1} [{:>5.1}, {:>5.1}] {} {}",
            mix.to_string(),
            r.sd_m,
            r.sd_ci95_m[0],
            r.sd_ci95_m[1],
            cells[0],
            cells[1],
            dr.sd_m,
            dr.sd_ci95_m[0],
            dr.sd_ci95_m[1],
            cells[2],
            cells[3]
        );
    }
    println!(
        "  outside the interval (*): linear {} range, {} drift; Monte Carlo surface {} range, {} drift (of {} plans)",
        misses[0],
        misses[2],
        misses[1],
        misses[3],
        plans.len()
    );
    Ok(())
}
