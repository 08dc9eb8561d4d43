//! `tolplan optimize`: the cheapest tolerance mix for a target area, from the command line.
//!
//! The goal is the service's: the planner's own procedure (surface, solve, confirm, correct) runs
//! on a temporary store with its own job worker and duty pass, so that the command line and the
//! service give the same answer to the same goal. The store is removed when the command ends.

use std::path::PathBuf;

use serde_json::json;
use tolplan::allocation::goal::{AreaKind, GoalSpec, Solution, Verdict};
use tolplan::cost::CostTable;
use tolplan::dispersion::{MAX_SAMPLES, MIN_SAMPLES};
use tolplan::error::ValidationError;
use tolplan::flight::{Aim, Scenario};
use tolplan::planning::PlanningError;
use tolplan::planning::commands::{FitSurface, SetGoal};
use tolplan::quality::QualityMix;
use tolplan::rocket::{Rocket, RocketDesign};

use super::goal_run::{self, Answer, How};
use super::{CliError, mix_text, read_json};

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
    /// The dispersion area the mix must meet, m² (or give --require).
    #[arg(long, allow_negative_numbers = true, required_unless_present_any = ["require", "minimize"])]
    target_area_m2: Option<f64>,
    /// A requirement of a sheet, repeatable: KIND<=LIMIT for paper_area, ellipse95_area (m²),
    /// sd_range, sd_deflection, pe_range, pe_deflection, cep (m; a trailing R makes σ or PE a
    /// fraction of the range, as pe_range<=0.005R); box:LENGTHxWIDTH>=P or circle:RADIUS>=P about
    /// the aim point; @NAME+NAME to hold in those conditions only.
    #[arg(long, value_name = "REQUIREMENT", conflicts_with_all = ["target_area_m2", "minimize"])]
    require: Vec<String>,
    /// A condition of a sheet, repeatable: range=METRES[,name=NAME][,altitude=M][,latitude=DEG].
    /// Without one, the sheet holds at --range-m.
    #[arg(long, value_name = "CONDITION")]
    condition: Vec<String>,
    /// The best precision within this budget per rocket, of the measure --minimize names.
    #[arg(long, allow_negative_numbers = true, requires = "minimize")]
    budget: Option<f64>,
    /// With --budget: the measure whose worst condition to minimise (a requirement kind, or
    /// box:LxW / circle:R whose probability to maximise).
    #[arg(long, value_name = "MEASURE", requires = "budget", conflicts_with = "target_area_m2")]
    minimize: Option<String>,
    /// Which area the target is on: the paper's (the ellipse on the two 95 % intervals), or the 95 % ellipse (that holds 95 % of the rockets).
    #[arg(long, value_enum, default_value = "paper")]
    area_kind: Kind,
    /// Require the upper end of the area's one-sided interval at this confidence (0.5 to < 1) to
    /// meet the target, not only the prediction.
    #[arg(long, allow_negative_numbers = true)]
    confidence: Option<f64>,
    /// Rockets per Monte Carlo run of the surface, and the most the confirmation flies.
    #[arg(long, default_value_t = 1000)]
    samples: u64,
    /// The confirming run stops once its 95 % interval of the paper's area is this narrow (the
    /// half-width over the area), checked at 100 rockets and then every quarter more; `all` flies
    /// every one of --samples. The default is the interval 1000 normal rockets would give. With
    /// --require or --minimize, any number lets the run stop once its controlled PEs, CEP and
    /// probabilities are as precise as all --samples plain rockets would make them.
    #[arg(long, value_name = "FRACTION|all", default_value = "0.062")]
    confirm_precision: String,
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
    /// Measured parts (CSV or JSON, as `tolplan capability --data` reads them) of the current
    /// processes that --measured names.
    #[arg(long, value_name = "FILE", requires = "measured")]
    measurements: Option<PathBuf>,
    /// Characteristics whose current process is the measured one, each with the cost table's level
    /// it prices as, e.g. nozzle=SQ,impulse=tested_lot: the plan keeps it (the target then holds at
    /// --confidence, 0.95 by default, given the data) or moves it to another level.
    #[arg(long, value_name = "NAME=LEVEL,...", requires = "measurements")]
    measured: Option<String>,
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

fn flag(e: ValidationError) -> ValidationError {
    let field = e.field.strip_prefix("scenario.").or_else(|| e.field.strip_prefix("design.")).unwrap_or(&e.field);
    match field {
        "target_area_m2" => ValidationError::new("--target-area-m2", e.rule),
        "confidence" => ValidationError::new("--confidence", e.rule),
        "samples" => ValidationError::new("--samples", e.rule),
        "aim.range_m" => ValidationError::new("--range-m", e.rule),
        _ => ValidationError::new(field, e.rule),
    }
}

/// A requirement sheet or a budget plan (`--require`, `--minimize`): see [`super::sheet`].
fn run_sheet(args: &Args, table: &CostTable) -> Result<(), CliError> {
    use super::sheet::{Ask, parse_condition, parse_measure, parse_requirement};
    let held = args.held.parse::<QualityMix>().map_err(|e| ValidationError::new(e.field.replacen("mix", "--held", 1), e.rule))?;
    let mut conditions = args.condition.iter().map(|c| parse_condition(c)).collect::<Result<Vec<_>, _>>()?;
    if conditions.is_empty() {
        conditions.push(parse_condition(&format!("range={}", args.range_m)).map_err(|e| ValidationError::new("--range-m", e.rule))?);
    }
    let ask = match (&args.minimize, args.budget) {
        (Some(m), Some(budget)) => Ask::Budget { measure: parse_measure(m)?, budget },
        _ => Ask::Sheet(args.require.iter().map(|r| parse_requirement(r)).collect::<Result<Vec<_>, _>>()?),
    };
    let design: Option<RocketDesign> = args.design.as_deref().map(read_json).transpose()?;
    let method = match args.method {
        MethodArg::Linear => tolplan::dispersion::surface::Method::Linear,
        MethodArg::MonteCarlo => tolplan::dispersion::surface::Method::MonteCarlo,
    };
    let fail = |e: PlanningError| match e {
        PlanningError::Invalid(v) => CliError::Invalid(sheet_field(cli_field(v, args), args)),
        other => CliError::Failed(other.to_string()),
    };
    let how = How { quiet: args.json, no_confirm: args.no_confirm, fail: &fail };
    let confirm_precision = confirm_precision(&args.confirm_precision)?;
    let sheet = super::sheet::Sheet { conditions, ask, held, design, method, samples: args.samples, seed: args.seed, confirm_precision };
    super::sheet::run(sheet, table, how, args.json)
}

/// A sheet's field as the command line gave it: `requirements[1].max` is the second --require,
/// `conditions[0]` the first --condition (or --range-m without one).
fn sheet_field(e: ValidationError, args: &Args) -> ValidationError {
    let indexed =
        |prefix: &str| e.field.strip_prefix(prefix).and_then(|rest| rest.split_once(']')).and_then(|(i, _)| i.parse::<usize>().ok());
    let given = if let Some(i) = indexed("requirements[") {
        args.require.get(i).map(|r| format!("--require {r}"))
    } else {
        indexed("conditions[").map(|i| args.condition.get(i).map_or_else(|| "--range-m".to_string(), |c| format!("--condition {c}")))
    };
    let given = given.or_else(|| {
        if e.field == "budget.per_rocket" {
            Some("--budget".to_string())
        } else {
            e.field.strip_prefix("budget.minimize").map(|_| format!("--minimize {}", args.minimize.as_deref().unwrap_or_default()))
        }
    });
    // The part of the flag's text a field inside it names (`length_m` of a box).
    let inner = e.field.rsplit_once('.').map(|(_, f)| f).filter(|f| !f.ends_with(']') && e.field.starts_with("budget.minimize."));
    match (given, inner) {
        (Some(flag), Some(f)) => ValidationError::new(flag, format!("{f} {}", e.rule)),
        (Some(flag), None) => ValidationError::new(flag, e.rule),
        (None, _) => e,
    }
}

pub fn run(args: &Args) -> Result<(), CliError> {
    let table = read_cost_table(&args.cost_table, args.currency.as_deref())?;
    let Some(target_area_m2) = args.target_area_m2 else { return run_sheet(args, &table) };
    if !args.condition.is_empty() {
        return Err(ValidationError::new("--condition", "is for a sheet (--require or --budget); a target area holds at --range-m").into());
    }
    let spec = GoalSpec {
        target_area_m2,
        area_kind: match args.area_kind {
            Kind::Paper => AreaKind::Paper,
            Kind::Ellipse95 => AreaKind::Ellipse95,
        },
        confidence: args.confidence,
        held: args.held.parse::<QualityMix>().map_err(|e| ValidationError::new(e.field.replacen("mix", "--held", 1), e.rule))?,
    };
    spec.validate().map_err(flag)?;
    if !(MIN_SAMPLES..=MAX_SAMPLES).contains(&args.samples) {
        return Err(
            ValidationError::new("--samples", format!("must be between {MIN_SAMPLES} and {MAX_SAMPLES} (got {})", args.samples)).into()
        );
    }
    let design: Option<RocketDesign> = args.design.as_deref().map(read_json).transpose()?;
    let rocket = Rocket::new(design.clone().unwrap_or_else(tolplan::rocket::reference_design))?;
    // Before any flight: the table and the held qualities must cover the design.
    tolplan::allocation::goal::check_coverage(&rocket.characteristics, &table, &spec).map_err(|e| cli_field(e, args))?;
    let scenario = Scenario { aim: Aim::RangeM(args.range_m), ..Default::default() };
    scenario.validate().map_err(flag)?;
    let method = match args.method {
        MethodArg::Linear => tolplan::dispersion::surface::Method::Linear,
        MethodArg::MonteCarlo => tolplan::dispersion::surface::Method::MonteCarlo,
    };
    let surface = FitSurface { rocket_id: None, method, scenario, samples: args.samples, seed: args.seed };
    let confirm_precision = confirm_precision(&args.confirm_precision)?;
    let goal = SetGoal {
        name: "optimize".into(),
        cost_table_id: 0,
        spec,
        surface,
        confirm_seed: None,
        confirm_precision,
        sheet: None,
        measured: Default::default(),
    };

    let measured = match (&args.measurements, &args.measured) {
        (Some(path), Some(levels)) => Some((super::capability::measurement_input(path)?, measured_levels(levels)?)),
        _ => None,
    };
    let runtime = tokio::runtime::Runtime::new().map_err(|e| CliError::Failed(format!("cannot start the runtime: {e}")))?;
    let how = How { quiet: args.json, no_confirm: args.no_confirm, fail: &|e| planning_error(e, args) };
    let Answer { surface, versions } = runtime.block_on(goal_run::solve_measured(goal, design, table, measured, how))?;
    let (last, earlier) = versions.split_last().ok_or_else(|| CliError::Failed("the goal has no solution".into()))?;
    // An area goal's versions are all area answers.
    let solution = last.record.result.as_area().ok_or_else(|| CliError::Failed("the goal's answer is not an area's".into()))?;
    let confirmation = if args.no_confirm { None } else { last.confirmation.verdict };
    let rounds: Vec<(&Solution, Verdict)> = if args.no_confirm {
        Vec::new()
    } else {
        earlier.iter().filter_map(|v| Some((v.record.result.as_area()?, v.confirmation.verdict?))).collect()
    };
    if args.json {
        let mut v = serde_json::to_value(solution).map_err(|e| CliError::Failed(e.to_string()))?;
        v["confirmation"] = match confirmation {
            Some(verdict) => {
                json!({ "state": "done", "area_m2": verdict.area_m2, "confirmed": verdict.meets_target, "samples": verdict.samples, "seed": args.seed, "verdict": verdict })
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
        return infeasible(solution);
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
    print_summary(&rocket, solution, confirmation);
    print_drivers(&surface, &solution.quality_mix());
    infeasible(solution)
}

/// `--confirm-precision`: a fraction in (0, 1), or `all`.
fn confirm_precision(text: &str) -> Result<Option<f64>, CliError> {
    if text.trim() == "all" {
        return Ok(None);
    }
    let p = text
        .trim()
        .parse::<f64>()
        .map_err(|_| ValidationError::new("--confirm-precision", format!("{text:?} is neither a number nor `all`")))?;
    tolplan::planning::commands::validate_precision(Some(p), "--confirm-precision")
        .map_err(|e| ValidationError::new(e.field, format!("{}, or `all` to fly every sample", e.rule)))?;
    Ok(Some(p))
}

/// `--measured nozzle=SQ,impulse=tested_lot`: each characteristic and the level it prices as.
fn measured_levels(text: &str) -> Result<std::collections::BTreeMap<String, String>, CliError> {
    let mut out = std::collections::BTreeMap::new();
    for part in text.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let (name, level) =
            part.split_once('=').ok_or_else(|| ValidationError::new("--measured", format!("{part:?} is not name=level")))?;
        if out.insert(name.trim().to_string(), level.trim().to_string()).is_some() {
            return Err(ValidationError::new("--measured", format!("{} is given twice", name.trim())).into());
        }
    }
    if out.is_empty() {
        return Err(ValidationError::new("--measured", "name at least one characteristic=level").into());
    }
    Ok(out)
}

/// A planner's refusal as the command line names it, or its failure.
fn planning_error(e: PlanningError, args: &Args) -> CliError {
    match e {
        PlanningError::Invalid(v) => CliError::Invalid(cli_field(flag(v), args)),
        other => CliError::Failed(other.to_string()),
    }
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
