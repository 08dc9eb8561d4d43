//! `tolplan optimize`: the cheapest tolerance mix for a target area, from the command line.
//!
//! The dispersion surface is fitted from four single-error Monte Carlo runs of the reference (or a
//! given) rocket; the goal is then solved exactly, and the chosen mix is flown once more to confirm.

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

use serde_json::json;
use tolplan::allocation::goal::{AreaKind, GoalSpec, Solution, Verdict, solve_goal};
use tolplan::cost::CostTable;
use tolplan::dispersion::linear::build_linear_complete;
use tolplan::dispersion::surface::build;
use tolplan::dispersion::{self, EvaluationRequest, MAX_SAMPLES, MIN_SAMPLES};
use tolplan::error::ValidationError;
use tolplan::flight::{Aim, FlightOptions, Scenario};
use tolplan::quality::QualityMix;
use tolplan::rocket::{Rocket, RocketDesign};

use super::{CliError, read_json};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The cost table: JSON, {"currency": "EUR", "steps": [{"step": "nozzle", "levels":
    /// [{"level": "LQ", "cp": 0.8335, "cost": 40.0}, ...]}, ...]}, or a .csv file with the columns
    /// characteristic,level,cp,cost and optionally cpk, currency.
    #[arg(long, value_name = "FILE")]
    cost_table: PathBuf,
    /// The currency of a CSV cost table that has no currency column.
    #[arg(long)]
    currency: Option<String>,
    /// The dispersion area the mix must meet, m².
    #[arg(long, allow_negative_numbers = true)]
    target_area_m2: f64,
    /// Which area the target is on: the paper's (the ellipse on the two 95 % intervals), or the 95 % ellipse (that holds 95 % of the rockets).
    #[arg(long, value_enum, default_value = "paper")]
    area_kind: Kind,
    /// Require the upper end of the area's one-sided interval at this confidence (0.5 to < 1) to
    /// meet the target, not only the prediction.
    #[arg(long, allow_negative_numbers = true)]
    confidence: Option<f64>,
    /// Rockets per Monte Carlo run of the surface and of the confirmation.
    #[arg(long, default_value_t = 1000)]
    samples: u64,
    /// Seed of the random errors.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Target range, m, for which the launcher is laid.
    #[arg(long, default_value_t = 13_700.0, allow_negative_numbers = true)]
    range_m: f64,
    /// A rocket design (JSON) instead of the reference rocket.
    #[arg(long, value_name = "FILE")]
    design: Option<PathBuf>,
    /// Qualities of the characteristics the cost table does not price, e.g. fin_cant=SQ,impulse=1.2.
    #[arg(long, value_name = "NAME=QUALITY,...", default_value = "")]
    held: String,
    /// How the dispersion surface is found: from the impact's derivatives (milliseconds, no sampling
    /// error; Monte Carlo runs only for a characteristic whose linearity check fails), or from one
    /// Monte Carlo run per characteristic (the paper's method).
    #[arg(long, value_enum, default_value = "linear")]
    method: MethodArg,
    /// Skip the confirming Monte Carlo run of the chosen mix.
    #[arg(long)]
    no_confirm: bool,
    /// Print one JSON object instead of the summary.
    #[arg(long)]
    json: bool,
}

#[derive(Debug, Clone, Copy, clap::ValueEnum)]
enum MethodArg {
    Linear,
    MonteCarlo,
}

#[derive(Debug, Clone, Copy, clap::ValueEnum)]
enum Kind {
    Paper,
    Ellipse95,
}

/// A surface's failure as the user sees it: the flag or the field of what is theirs to change (a
/// target out of reach, a limit the rocket cannot fly at), else the failure.
fn refusal(e: tolplan::dispersion::EvaluationError) -> CliError {
    e.as_validation().map_or_else(|| CliError::Failed(e.to_string()), |v| CliError::Invalid(flag(v)))
}

fn flag(e: ValidationError) -> ValidationError {
    match e.field.as_str() {
        "target_area_m2" => ValidationError::new("--target-area-m2", e.rule),
        "confidence" => ValidationError::new("--confidence", e.rule),
        "samples" => ValidationError::new("--samples", e.rule),
        "aim.range_m" => ValidationError::new("--range-m", e.rule),
        _ => e,
    }
}

pub fn run(args: &Args) -> Result<(), CliError> {
    let table = read_cost_table(&args.cost_table, args.currency.as_deref())?;
    let goal = GoalSpec {
        target_area_m2: args.target_area_m2,
        area_kind: match args.area_kind {
            Kind::Paper => AreaKind::Paper,
            Kind::Ellipse95 => AreaKind::Ellipse95,
        },
        confidence: args.confidence,
        held: args.held.parse::<QualityMix>().map_err(|e| ValidationError::new(e.field.replacen("mix", "--held", 1), e.rule))?,
    };
    goal.validate().map_err(flag)?;
    if !(MIN_SAMPLES..=MAX_SAMPLES).contains(&args.samples) {
        return Err(
            ValidationError::new("--samples", format!("must be between {MIN_SAMPLES} and {MAX_SAMPLES} (got {})", args.samples)).into()
        );
    }
    let design: RocketDesign = match &args.design {
        Some(path) => read_json(path)?,
        None => tolplan::rocket::reference_design(),
    };
    let rocket = Rocket::new(design)?;
    // Before any flight: the table and the held qualities must cover the design.
    tolplan::allocation::goal::check_coverage(&rocket.characteristics, &table, &goal).map_err(|e| cli_field(e, args))?;
    let scenario = Scenario { aim: Aim::RangeM(args.range_m), ..Default::default() };
    scenario.validate().map_err(flag)?;
    let opts = FlightOptions::default();
    let surface = match args.method {
        MethodArg::Linear => {
            let (_, surface) =
                build_linear_complete(std::sync::Arc::new(rocket.clone()), &scenario, args.samples, args.seed, &opts).map_err(refusal)?;
            if !args.json && !surface.monte_carlo_terms.is_empty() {
                eprintln!("surface: Monte Carlo terms for {} (linearity check > 5 %)", surface.monte_carlo_terms.join(", "));
            }
            surface
        }
        MethodArg::MonteCarlo => {
            build(&rocket, &scenario, args.samples, args.seed, &[], &opts, &|done, total| {
                if !args.json {
                    eprintln!("surface: run {done} of {total} done");
                }
            })
            .map_err(refusal)?
            .surface
        }
    };
    let mut solution = solve_goal(&surface, &table, &goal).map_err(|e| cli_field(e, args))?;
    // The confirming run judges the plan on the rockets; a run that shows the target missed at
    // one-sided 95 % corrects the surface (a scale per variance) for another solve, at most
    // MAX_ROUNDS times, and never for a goal no mix meets (Verdict::correction_due).
    let mut rounds: Vec<(Solution, Verdict)> = Vec::new();
    let confirmation = if args.no_confirm {
        None
    } else {
        loop {
            let req = EvaluationRequest { scenario: scenario.clone(), mix: solution.quality_mix(), samples: args.samples, seed: args.seed };
            let e = dispersion::evaluate(&rocket, &req, &opts, &|_| {}, &AtomicBool::new(false))
                .map_err(|e| CliError::Failed(e.to_string()))?;
            let v = Verdict::of(&e.dispersion, goal.area_kind, goal.target_area_m2);
            let Some(c) = v.correction_due(&solution) else { break Some(v) };
            rounds.push((solution, v));
            solution = solve_goal(&surface.scaled(c.range_variance_scale, c.drift_variance_scale), &table, &goal)
                .map_err(|e| cli_field(e, args))?;
            solution.correction = Some(c);
        }
    };
    if args.json {
        let mut v = serde_json::to_value(&solution).map_err(|e| CliError::Failed(e.to_string()))?;
        v["confirmation"] = match confirmation {
            Some(verdict) => {
                json!({ "state": "done", "area_m2": verdict.area_m2, "confirmed": verdict.meets_target, "samples": args.samples, "seed": args.seed, "verdict": verdict })
            }
            None => json!({ "state": "skipped" }),
        };
        v["rounds"] = json!(
            rounds
                .iter()
                .map(|(s, v)| json!({"mix": s.mix, "cost": s.cost, "predicted_area_m2": s.area_m2, "verdict": v}))
                .collect::<Vec<_>>()
        );
        v["surface"] = serde_json::to_value(&surface).map_err(|e| CliError::Failed(e.to_string()))?;
        println!("{}", serde_json::to_string_pretty(&v).map_err(|e| CliError::Failed(e.to_string()))?);
        return infeasible(&solution);
    }
    for (k, (s, v)) in rounds.iter().enumerate() {
        println!(
            "round {k}: {} at {:.2} {} predicted {:.0} m², but the confirming run gives {:.0} m² (one-sided 95 % from {:.0}): the surface is corrected",
            mix_text(&rocket, &s.mix),
            s.cost,
            s.currency,
            s.area_m2,
            v.area_m2,
            v.lower95_m2
        );
    }
    print_summary(&rocket, &solution, confirmation);
    print_drivers(&surface, &solution.quality_mix());
    infeasible(&solution)
}

/// The exit of a solved goal: an error (exit status 3) when no mix meets the target, after the
/// answer is printed.
fn infeasible(s: &Solution) -> Result<(), CliError> {
    if s.feasible {
        return Ok(());
    }
    Err(CliError::NoMixMeetsTarget { target_area_m2: s.target_area_m2, smallest_area_m2: s.smallest_area_m2 })
}

/// A goal's field as the command line names it.
fn cli_field(e: ValidationError, args: &Args) -> ValidationError {
    match e.field.strip_prefix("held.") {
        Some(name) => ValidationError::new(format!("--held {name}"), e.rule),
        None if e.field == "cost_table_id" => ValidationError::new(args.cost_table.display().to_string(), e.rule),
        None => e,
    }
}

/// A mix in the design's order of its characteristics: `warhead=SQ,nozzle=HQ`.
fn mix_text(rocket: &Rocket, m: &std::collections::BTreeMap<String, String>) -> String {
    rocket.characteristics.iter().filter_map(|c| m.get(&c.name).map(|l| format!("{}={l}", c.name))).collect::<Vec<_>>().join(",")
}

fn print_summary(rocket: &Rocket, s: &Solution, confirmation: Option<Verdict>) {
    let mix = |m: &std::collections::BTreeMap<String, String>| mix_text(rocket, m);
    let kind = match s.area_kind {
        AreaKind::Paper => "the paper's area",
        AreaKind::Ellipse95 => "the 95 % ellipse (holds 95 % of the rockets)",
    };
    if s.feasible {
        println!("cheapest mix meeting {:.0} m² ({kind}): {}", s.target_area_m2, mix(&s.mix));
    } else {
        println!(
            "no mix meets {:.0} m²: the smallest area is {:.0} m², cheapest with {}",
            s.target_area_m2,
            s.smallest_area_m2,
            mix(&s.mix)
        );
    }
    println!(
        "  cost {:.2} {}   predicted area {:.0} m² [95 % CI {:.0}, {:.0}]",
        s.cost, s.currency, s.area_m2, s.area_ci95_m2[0], s.area_ci95_m2[1]
    );
    println!(
        "  proof: {}, lower bound {:.2}, gap {:.1e}, {} nodes, {} relaxations",
        if s.proved_optimal { "optimal" } else { "not proved" },
        s.lower_bound,
        s.gap,
        s.certificate.nodes_explored,
        s.certificate.relaxations_solved
    );
    if let Some(r) = &s.runner_up {
        println!("  runner-up {} at {:.2} (+{:.2}), area {:.0} m²", mix(&r.named.mix), r.named.cost, r.margin, r.named.area_m2);
    }
    for m in &s.marginals {
        match (&m.to_level, m.cost_per_m2) {
            (Some(to), Some(c)) => println!("  {:<16} {} -> {}: {:.4} {} per m² saved", m.step, m.from_level, to, c, s.currency),
            (Some(to), None) => println!("  {:<16} {} -> {}: saves no area", m.step, m.from_level, to),
            (None, _) => println!("  {:<16} {} is the top level", m.step, m.from_level),
        }
    }
    if let (Some(c), Some(a)) = (s.continuous.cost, s.continuous.area_m2) {
        println!("  continuous optimum (fitted cost curves): cost {c:.2}, area {a:.0} m²");
    }
    println!(
        "  optimal for its {} surface{}; the confirming run judges it on the rockets",
        if s.surface_method == tolplan::dispersion::surface::Method::Linear { "linear" } else { "Monte Carlo" },
        if s.monte_carlo_terms.is_empty() {
            String::new()
        } else {
            format!(" (the prediction with the terms of {} from Monte Carlo runs)", s.monte_carlo_terms.join(", "))
        }
    );
    if let Some(r) = &s.sampling {
        println!(
            "  sampling error of the surface: {}",
            if r.runner_up_could_overtake {
                "the chosen mix may miss the target (the runner-up could overtake)"
            } else {
                "cannot change the choice"
            }
        );
    }
    match confirmation {
        Some(v) => println!(
            "  confirming Monte Carlo: {:.0} m² from {} rockets (one-sided 95 %: {:.0} … {:.0}): {}",
            v.area_m2,
            v.samples,
            v.lower95_m2,
            v.upper95_m2,
            if v.holds_at_95 {
                "the target holds at 95 %"
            } else if v.missed_at_95 && !s.feasible {
                "MISSES the target at 95 %, as the surface said: no mix meets it"
            } else if v.missed_at_95 {
                "MISSES the target at 95 % (no correction rounds left)"
            } else if v.meets_target {
                "meets the target (within the run's sampling error)"
            } else {
                "above the target, but within the run's sampling error"
            }
        ),
        None => println!("  confirming Monte Carlo: skipped"),
    }
}

/// What drives a mix's dispersion: each term's share of the surface's predicted range and drift
/// variances and of the area, largest area share first.
pub(super) fn print_drivers(surface: &tolplan::dispersion::surface::Surface, mix: &tolplan::quality::QualityMix) {
    println!("  what drives it (share of the predicted):             range    drift     area");
    for c in surface.contributions(mix) {
        println!("    {:<44} {:>6.1} % {:>6.1} % {:>6.1} %", c.name, 100.0 * c.range_share, 100.0 * c.drift_share, 100.0 * c.area_share);
    }
}

/// A cost table from a JSON or (by its `.csv` extension) CSV file, validated; a broken rule is
/// reported with the file and the field (or the CSV line).
fn read_cost_table(path: &std::path::Path, currency: Option<&str>) -> Result<CostTable, CliError> {
    let is_csv = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("csv"));
    let table: CostTable = if is_csv {
        let text = std::fs::read_to_string(path).map_err(|source| CliError::Read { path: path.to_owned(), source })?;
        tolplan::cost::from_csv(&text, currency).map_err(|e| CliError::Failed(format!("{}: {e}", path.display())))?
    } else {
        read_json(path)?
    };
    table.validate().map_err(|e| CliError::Failed(format!("{}: {e}", path.display())))?;
    Ok(table)
}
