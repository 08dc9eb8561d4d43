//! `tolplan optimize --require … --condition … [--budget B --minimize M]`: a requirement sheet
//! from the command line (docs/requirements.md), set as a goal of the planner on a temporary store
//! ([`super::goal_run`]), as the service sets it: a surface per condition, the sheet solved on them
//! with proof, and the confirming run on the binding condition, its cells read off the rockets.
//!
//! The grammar:
//! - `--require KIND<=LIMIT[R]` for `paper_area`, `ellipse95_area` (m²), `sd_range`,
//!   `sd_deflection`, `pe_range`, `pe_deflection`, `cep` (m); a trailing `R` makes it a fraction of
//!   the condition's range (`pe_range<=0.005R`, σ and PE only);
//! - `--require box:LENGTHxWIDTH>=P` (a box about the aim point, m), `--require circle:RADIUS>=P`;
//! - any of them with `@NAME+NAME` to hold in the named conditions only;
//! - `--condition range=20000[,name=far][,altitude=500][,latitude=45][,propellant_temp=-30]` (the
//!   last needs the design's `motor.temperature` coefficients);
//! - `--minimize KIND` or `--minimize box:LxW` with `--budget B`: the best precision within B.

use tolplan::allocation::goal::{AreaKind, GoalSpec};
use tolplan::allocation::requirements::{BudgetSolution, Cell, Requirement, RequirementKind, SheetSolution};
use tolplan::cost::CostTable;
use tolplan::dispersion::surface::Method;
use tolplan::error::ValidationError;
use tolplan::flight::{Aim, Scenario};
use tolplan::planning::commands::{ConditionSpec, FitSurface, SetGoal, SheetAsk, SheetSpec};
use tolplan::planning::sheets::{GoalAnswer, SheetVerdict};
use tolplan::quality::QualityMix;
use tolplan::rocket::{Rocket, RocketDesign};

use super::goal_run::How;
use super::{CliError, mix_text};

/// A condition as given: its name and scenario.
#[derive(Debug, Clone)]
pub struct ConditionArg {
    pub name: String,
    pub range_m: f64,
    pub scenario: Scenario,
    /// The propellant's temperature, °C (the design's motor at it).
    pub propellant_temp_c: Option<f64>,
}

fn kind_named(name: &str, flag: &str) -> Result<RequirementKind, ValidationError> {
    serde_json::from_value(serde_json::Value::String(name.to_string())).map_err(|_| {
        ValidationError::new(
            flag,
            format!(
                "{name:?} is not a requirement kind (paper_area, ellipse95_area, sd_range, sd_deflection, pe_range, pe_deflection, cep, box, circle)"
            ),
        )
    })
}

fn number(text: &str, flag: &str, what: &str) -> Result<f64, ValidationError> {
    text.trim().parse::<f64>().map_err(|_| ValidationError::new(flag, format!("{what} {text:?} is not a number")))
}

/// The shape of a box (`box:400x200`) or a disk (`circle:300`) into `r`.
fn shape(r: &mut Requirement, spec: &str, flag: &str) -> Result<(), ValidationError> {
    match r.kind {
        RequirementKind::Box => {
            let (l, w) =
                spec.split_once('x').ok_or_else(|| ValidationError::new(flag, format!("a box is box:LENGTHxWIDTH in m (got {spec:?})")))?;
            r.length_m = Some(number(l, flag, "the box's length")?);
            r.width_m = Some(number(w, flag, "the box's width")?);
        }
        RequirementKind::Circle => r.radius_m = Some(number(spec, flag, "the circle's radius")?),
        _ => return Err(ValidationError::new(flag, "only box and circle take a shape after ':'")),
    }
    Ok(())
}

/// Parses one `--require`.
pub fn parse_requirement(text: &str) -> Result<Requirement, ValidationError> {
    let flag = format!("--require {text}");
    let (body, conditions) = match text.split_once('@') {
        Some((b, c)) => (b, c.split('+').map(|s| s.trim().to_string()).filter(|s| !s.is_empty()).collect()),
        None => (text, Vec::new()),
    };
    let (head, limit, at_least) = if let Some((h, l)) = body.split_once(">=") {
        (h, l, true)
    } else if let Some((h, l)) = body.split_once("<=") {
        (h, l, false)
    } else {
        return Err(ValidationError::new(flag, "write KIND<=LIMIT, or box:LxW>=P / circle:R>=P"));
    };
    let (name, shape_spec) = match head.split_once(':') {
        Some((n, s)) => (n.trim(), Some(s)),
        None => (head.trim(), None),
    };
    let mut r = Requirement::of(kind_named(name, &flag)?);
    r.conditions = conditions;
    if let Some(s) = shape_spec {
        shape(&mut r, s, &flag)?;
    }
    match (r.kind.is_probability(), at_least) {
        (true, true) => r.min_probability = Some(number(limit, &flag, "the probability")?),
        (false, false) => match limit.trim().strip_suffix(['R', 'r']) {
            Some(f) => r.max_fraction_of_range = Some(number(f, &flag, "the fraction of range")?),
            None => r.max = Some(number(limit, &flag, "the limit")?),
        },
        (true, false) => return Err(ValidationError::new(flag, "a probability is at least: write >=")),
        (false, true) => return Err(ValidationError::new(flag, "an area, σ, PE or CEP is at most: write <=")),
    }
    Ok(r)
}

/// Parses one `--minimize` (a kind, or a box's or a circle's shape).
pub fn parse_measure(text: &str) -> Result<Requirement, ValidationError> {
    let flag = format!("--minimize {text}");
    let (name, shape_spec) = match text.split_once(':') {
        Some((n, s)) => (n.trim(), Some(s)),
        None => (text.trim(), None),
    };
    let mut r = Requirement::of(kind_named(name, &flag)?);
    if let Some(s) = shape_spec {
        shape(&mut r, s, &flag)?;
    }
    Ok(r)
}

/// Parses one `--condition`.
pub fn parse_condition(text: &str) -> Result<ConditionArg, ValidationError> {
    let flag = format!("--condition {text}");
    let mut scenario = Scenario::default();
    let (mut name, mut range, mut propellant_temp_c) = (None, None, None);
    for part in text.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let (key, value) = part.split_once('=').ok_or_else(|| ValidationError::new(&flag, format!("{part:?} is not KEY=VALUE")))?;
        match key.trim() {
            "name" => name = Some(value.trim().to_string()),
            "range" | "range_m" => range = Some(number(value, &flag, "the range")?),
            "altitude" | "site_altitude_m" => scenario.site_altitude_m = number(value, &flag, "the altitude")?,
            "latitude" | "latitude_deg" => scenario.latitude_deg = number(value, &flag, "the latitude")?,
            "propellant_temp" | "propellant_temp_c" => propellant_temp_c = Some(number(value, &flag, "the propellant temperature")?),
            other => {
                return Err(ValidationError::new(
                    &flag,
                    format!("{other:?} is not a condition key (name, range, altitude, latitude, propellant_temp)"),
                ));
            }
        }
    }
    let range_m = range.ok_or_else(|| ValidationError::new(&flag, "needs range=METRES"))?;
    scenario.aim = Aim::RangeM(range_m);
    scenario.validate().map_err(|e| ValidationError::new(&flag, format!("{}: {}", e.field, e.rule)))?;
    Ok(ConditionArg { name: name.unwrap_or_else(|| format!("{} km", range_m / 1000.0)), range_m, scenario, propellant_temp_c })
}

/// What to solve: a sheet, or the best precision within a budget.
pub enum Ask {
    Sheet(Vec<Requirement>),
    Budget { measure: Requirement, budget: f64 },
}

/// A sheet from the command line: its conditions, what it asks, and the goal's other inputs.
pub struct Sheet {
    pub conditions: Vec<ConditionArg>,
    pub ask: Ask,
    pub held: QualityMix,
    pub design: Option<RocketDesign>,
    pub method: Method,
    pub samples: u64,
    pub seed: u64,
    /// `--confirm-precision`: `None` (`all`) flies every sample of the confirming run.
    pub confirm_precision: Option<f64>,
}

impl Sheet {
    /// The planner's goal of it.
    fn goal(self) -> (SetGoal, Option<RocketDesign>) {
        let conditions: Vec<ConditionSpec> = self
            .conditions
            .into_iter()
            .map(|c| ConditionSpec {
                name: c.name,
                range_m: c.range_m,
                scenario: c.scenario,
                propellant_temp_c: c.propellant_temp_c,
                rocket_id: None,
            })
            .collect();
        let ask = match self.ask {
            Ask::Sheet(requirements) => SheetAsk::Requirements(requirements),
            Ask::Budget { measure, budget } => SheetAsk::Budget { per_rocket: budget, minimize: measure },
        };
        let surface = FitSurface {
            rocket_id: None,
            method: self.method,
            scenario: conditions.first().map(|c| c.scenario.clone()).unwrap_or_default(),
            samples: self.samples,
            seed: self.seed,
        };
        // A sheet goal's target is its sheet: the spec carries the held qualities only.
        let spec = GoalSpec { target_area_m2: 0.0, area_kind: AreaKind::Paper, confidence: None, held: self.held };
        let goal = SetGoal {
            name: "optimize".into(),
            cost_table_id: 0,
            spec,
            surface,
            confirm_seed: None,
            confirm_precision: self.confirm_precision,
            sheet: Some(SheetSpec { conditions, ask }),
            measured: Default::default(),
        };
        (goal, self.design)
    }
}

/// Sets the sheet as a goal of the planner on a temporary store (the goal workflow the service
/// runs: a surface per condition, the solve, the confirming run on the binding condition) and
/// prints the answer. Exit status 3 when no mix meets the sheet.
pub fn run(sheet: Sheet, table: &CostTable, how: How<'_>, json: bool) -> Result<(), CliError> {
    let rocket = Rocket::new(sheet.design.clone().unwrap_or_else(tolplan::rocket::reference_design))?;
    let (goal, design) = sheet.goal();
    let runtime = tokio::runtime::Runtime::new().map_err(|e| CliError::Failed(format!("cannot start the runtime: {e}")))?;
    let answer = runtime.block_on(super::goal_run::solve(goal, design, table.clone(), how))?;
    let last = answer.versions.last().ok_or_else(|| CliError::Failed("the goal has no solution".into()))?;
    let GoalAnswer::Sheet(a) = &last.record.result else { return Err(CliError::Failed("the goal's answer is not a sheet's".into())) };
    let verdict = last.confirmation.sheet_verdict.as_ref();
    if json {
        let mut v = match (&a.sheet, &a.budget) {
            (Some(s), _) => serde_json::to_value(s),
            (None, Some(b)) => serde_json::to_value(b),
            (None, None) => Ok(serde_json::Value::Null),
        }
        .map_err(|e| CliError::Failed(e.to_string()))?;
        v["confirmation"] = match verdict {
            Some(verdict) => serde_json::json!({ "state": "done", "condition": verdict.condition, "verdict": verdict }),
            None => serde_json::json!({ "state": "skipped" }),
        };
        println!("{}", serde_json::to_string_pretty(&v).map_err(|e| CliError::Failed(e.to_string()))?);
    } else {
        match (&a.sheet, &a.budget) {
            (Some(s), _) => print_sheet(&rocket, s),
            (None, Some(b)) => print_budget(&rocket, b),
            (None, None) => {}
        }
        print_verdict(verdict);
    }
    match (&a.sheet, &a.budget) {
        (Some(s), _) if !s.feasible => Err(CliError::NoMixMeetsSheet { worst_ratio: s.cells.iter().map(|c| c.ratio).fold(0.0, f64::max) }),
        (None, Some(b)) if b.best.is_none() => Err(CliError::Failed(format!("no mix costs at most {} {}", b.budget, b.currency))),
        _ => Ok(()),
    }
}

/// The confirming run's reading of the binding condition, cell by cell.
fn print_verdict(verdict: Option<&SheetVerdict>) {
    let Some(v) = verdict else {
        println!("  no confirming run (--no-confirm)");
        return;
    };
    println!(
        "confirming run in {} ({} rockets): {}{}",
        v.condition,
        v.samples,
        if v.meets { "every requirement holds on the flown rockets" } else { "a requirement is missed on the flown rockets" },
        if v.model_differs { "; the model and the rockets differ beyond the run's interval" } else { "" }
    );
    for c in &v.cells {
        let shown = |value: f64, ci: [f64; 2]| {
            if c.unit == "probability" {
                format!("{value:.3} [{:.3}, {:.3}]", ci[0], ci[1])
            } else {
                format!("{value:.1} {} [{:.1}, {:.1}]", c.unit, ci[0], ci[1])
            }
        };
        // The controlled estimate first where there is one: the verdict is judged on it.
        let controlled = c.controlled.map_or(String::new(), |e| format!("controlled {}, ", shown(e.value, e.ci95)));
        let model = if c.unit == "probability" { format!("{:.3}", c.model) } else { format!("{:.1}", c.model) };
        let flag = if c.model_differs { "  differs" } else { "" };
        println!("  {:<15} {controlled}flown {}, model {model}{flag}", c.kind.as_str(), shown(c.flown, c.flown_ci95));
    }
}

fn print_cells(cells: &[Cell]) {
    println!("  {:<15} {:<10} {:>12} {:>28} {:>10}", "requirement", "condition", "limit", "predicted [95 %]", "margin");
    for c in cells {
        let probability = c.unit == "probability";
        let limit = match c.limit {
            Some(l) if probability => format!("≥ {l:.3}"),
            Some(l) => format!("≤ {l:.1} {}", c.unit),
            None => "-".into(),
        };
        let pred = if probability {
            format!("{:.3} [{:.3}, {:.3}]", c.predicted, c.predicted_ci95[0], c.predicted_ci95[1])
        } else {
            format!("{:.1} [{:.1}, {:.1}] {}", c.predicted, c.predicted_ci95[0], c.predicted_ci95[1], c.unit)
        };
        let margin = c.margin.map_or("-".into(), |m| format!("{m:.3}"));
        let mark = match (c.binds, c.limit) {
            (true, Some(_)) => "  binds",
            (true, None) => "  worst",
            _ => "",
        };
        println!("  {:<15} {:<10} {limit:>12} {pred:>28} {margin:>10}{mark}", c.kind.as_str(), c.condition);
    }
}

fn print_sheet(rocket: &Rocket, s: &SheetSolution) {
    if s.feasible {
        println!("cheapest mix meeting every requirement: {}", mix_text(rocket, &s.mix));
    } else {
        println!("no mix meets every requirement; the cheapest of the smallest worst ratio: {}", mix_text(rocket, &s.mix));
    }
    println!(
        "  cost {:.2} {}   proof: {}, lower bound {:.2}, {} nodes{}",
        s.cost,
        s.currency,
        if s.proved_optimal { "optimal" } else { "not proved" },
        s.certificate.lower_bound,
        s.certificate.nodes_explored,
        if s.settled { "" } else { " (the shape factors did not settle: solved at the largest met)" }
    );
    print_cells(&s.cells);
    if let Some(r) = &s.runner_up {
        println!("  runner-up {} at {:.2} (worst ratio {:.3})", mix_text(rocket, &r.mix), r.cost, r.worst_ratio);
    }
    println!("  {}", s.proof);
}

fn print_budget(rocket: &Rocket, b: &BudgetSolution) {
    let Some(best) = &b.best else {
        println!("no mix costs at most {:.2} {}", b.budget, b.currency);
        return;
    };
    println!(
        "best precision within {:.2} {}: {} at {:.2} ({})",
        b.budget,
        b.currency,
        mix_text(rocket, &best.mix),
        best.cost,
        if b.proved_optimal { "proved" } else { "not proved" }
    );
    print_cells(&b.cells);
    if let Some(r) = &b.runner_up {
        println!("  runner-up {} at {:.2} (worst {:.4})", mix_text(rocket, &r.mix), r.cost, r.worst_ratio);
    }
    for m in &b.more_budget {
        match (&m.best, m.worst_value) {
            (Some(p), Some(v)) => println!("  at {:.2}: {} at {:.2}, worst {:.4}", m.budget, mix_text(rocket, &p.mix), p.cost, v),
            _ => println!("  at {:.2}: nothing better", m.budget),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn requirements_parse_as_written() {
        let r = parse_requirement("pe_range<=0.005R").unwrap();
        assert_eq!((r.kind, r.max_fraction_of_range, r.max), (RequirementKind::PeRange, Some(0.005), None));
        let r = parse_requirement("cep<=150@far+near").unwrap();
        assert_eq!((r.kind, r.max, r.conditions.clone()), (RequirementKind::Cep, Some(150.0), vec!["far".to_string(), "near".into()]));
        let r = parse_requirement("box:400x200>=0.9").unwrap();
        assert_eq!((r.length_m, r.width_m, r.min_probability), (Some(400.0), Some(200.0), Some(0.9)));
        let r = parse_requirement("circle:300>=0.5").unwrap();
        assert_eq!((r.radius_m, r.min_probability), (Some(300.0), Some(0.5)));
        // Almost right: each refused with the flag and the rule.
        for (text, rule) in [
            ("cep>=150", "at most"),
            ("box:400x200<=0.9", "at least"),
            ("box:400>=0.9", "LENGTHxWIDTH"),
            ("pe_rnage<=0.005R", "not a requirement kind"),
            ("cep=150", "KIND<=LIMIT"),
            ("cep<=abc", "not a number"),
        ] {
            let e = parse_requirement(text).unwrap_err();
            assert!(e.field.contains(text) && e.rule.contains(rule), "{text}: {e:?}");
        }
    }

    #[test]
    fn conditions_parse_and_refuse_what_cannot_be_flown() {
        let c = parse_condition("range=20000,name=far,altitude=500").unwrap();
        assert_eq!((c.name.as_str(), c.range_m, c.scenario.site_altitude_m), ("far", 20_000.0, 500.0));
        assert_eq!(parse_condition("range=6000").unwrap().name, "6 km");
        assert_eq!(parse_condition("range=9000,propellant_temp=-30").unwrap().propellant_temp_c, Some(-30.0));
        for (text, rule) in
            [("altitude=5", "needs range"), ("range=9000,propellant_temp=hot", "temperature"), ("range=9000,wind=3", "not a condition key")]
        {
            let e = parse_condition(text).unwrap_err();
            assert!(e.rule.contains(rule), "{text}: {e:?}");
        }
    }
}
