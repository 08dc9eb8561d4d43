//! `tolplan capability`: the capability report of a file of measured parts (CSV in either layout,
//! or JSON as the API's `measurements`), read and checked as the API reads it.

use std::path::PathBuf;

use std::collections::BTreeMap;

use tolplan::capability::data::WireSet;
use tolplan::capability::propagate::{AreaUncertainty, propagate};
use tolplan::capability::report::{CapabilityReport, CharacteristicCapability, report};
use tolplan::capability::stats::Estimate;
use tolplan::dispersion::linear::{LinearOptions, build_linear};
use tolplan::error::ValidationError;
use tolplan::flight::{Aim, FlightOptions, Scenario};
use tolplan::planning::measurements::MeasurementInput;
use tolplan::quality::{QualityMix, QualitySpec};
use tolplan::rocket::Rocket;
use tolplan::rocket::RocketDesign;

use super::{CliError, read_json};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The rocket design (JSON) whose characteristics were measured; the reference rocket's if
    /// absent.
    #[arg(long, value_name = "FILE")]
    design: Option<PathBuf>,
    /// The measurements: a CSV file (long `characteristic,value[,subgroup][,time][,unit]`, or one
    /// column per characteristic), or a JSON file ending in .json (the API's `measurements`
    /// object).
    #[arg(long, value_name = "FILE")]
    data: PathBuf,
    /// Print the report as one JSON object (the API's `capability`, and with --mix the
    /// prediction as `prediction`).
    #[arg(long)]
    json: bool,
    /// Also predict the area of a lot made with this mix, where `measured` takes a
    /// characteristic's quality from the data: `warhead=SQ,nozzle=measured,...`. The design's
    /// linear surface (a few dozen flights) carries the measurements' uncertainty to the area.
    #[arg(long, value_name = "MIX")]
    mix: Option<String>,
    /// With --mix: the target area, m², that the lot should meet.
    #[arg(long, value_name = "M2")]
    target_area_m2: Option<f64>,
    /// With --mix: the target range, m, for which the launcher is laid.
    #[arg(long, default_value_t = 13_700.0)]
    range_m: f64,
}

pub fn run(args: &Args) -> Result<(), CliError> {
    let design: RocketDesign = match &args.design {
        Some(path) => read_json(path)?,
        None => tolplan::rocket::reference_design(),
    };
    design.validate()?;
    let list = &design.characteristics;
    let set = measurement_input(&args.data)?.read(list)?;
    let r = report(&set, list);
    let prediction = match &args.mix {
        Some(text) => Some(predict(&design, &r, text, args.target_area_m2, args.range_m)?),
        None if args.target_area_m2.is_some() => {
            return Err(tolplan::error::ValidationError::new("--target-area-m2", "needs --mix: the plan whose area is judged").into());
        }
        None => None,
    };
    if args.json {
        let doc = serde_json::json!({ "capability": r, "prediction": prediction });
        println!("{}", serde_json::to_string_pretty(&doc).map_err(|e| CliError::Failed(e.to_string()))?);
    } else {
        print!("{}", text_report(&r));
        if let Some(p) = &prediction {
            print!("{}", prediction_text(p));
        }
    }
    Ok(())
}

/// The mix of `--mix`, its measured entries from the report, and the area's uncertainty on the
/// design's linear surface.
fn predict(
    design: &RocketDesign,
    r: &CapabilityReport,
    text: &str,
    target: Option<f64>,
    range_m: f64,
) -> Result<AreaUncertainty, CliError> {
    let list = &design.characteristics;
    let mut mix = QualityMix::new();
    let mut measured = BTreeMap::new();
    for part in text.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let (name, q) = part.split_once('=').ok_or_else(|| ValidationError::new("--mix", format!("{part:?} is not name=quality")))?;
        let (name, q) = (name.trim(), q.trim());
        let field = format!("--mix {name}");
        let c =
            list.iter().find(|c| c.name == name).ok_or_else(|| ValidationError::new(&field, "is not a characteristic of the design"))?;
        if q == "measured" {
            let m = r
                .characteristics
                .iter()
                .find(|m| m.characteristic == name)
                .ok_or_else(|| ValidationError::new(&field, "is not measured in the data: give it a level or a Cp"))?;
            mix.set(name, tolplan::capability::mix::measured_spec(&m.model, c, &field)?);
            measured.insert(name.to_string(), m.model);
        } else {
            mix.set(name, q.parse::<QualitySpec>().map_err(|rule| ValidationError::new(&field, rule))?);
        }
    }
    mix.error_models(list).map_err(|e| ValidationError::new(e.field.replacen("mix.", "--mix ", 1), e.rule))?;
    if let Some(t) = target
        && !(t.is_finite() && t > 0.0)
    {
        return Err(ValidationError::new("--target-area-m2", "must be a finite number > 0").into());
    }
    let scenario = Scenario { aim: Aim::RangeM(range_m), ..Default::default() };
    scenario.validate().map_err(|e| ValidationError::new("--range-m", e.rule))?;
    let rocket = std::sync::Arc::new(Rocket::new(design.clone())?);
    let lin = build_linear(rocket, &scenario, &FlightOptions::default(), LinearOptions::default())
        .map_err(|e| CliError::Failed(e.to_string()))?;
    Ok(propagate(&lin.surface, &mix, &measured, target))
}

fn prediction_text(u: &AreaUncertainty) -> String {
    let mut out = format!("predicted paper area {:.0} m² (linear surface)\n", u.area_m2);
    out += &format!("  95 % interval, the surface's own: {:.0} to {:.0} m²\n", u.surface_interval.low, u.surface_interval.high);
    out += &format!("  95 % interval with the measurements' uncertainty: {:.0} to {:.0} m²\n", u.interval.low, u.interval.high);
    for t in &u.terms {
        out += &format!("    {:<18} {:>5.1} % of it ({} parts)\n", t.characteristic, 100.0 * t.share, t.n);
    }
    if let Some(t) = &u.target {
        out += &format!("  P(the lot meets {:.0} m²) = {:.3}", t.target_area_m2, t.probability_meets);
        out += if t.settled { " (settled at 95 %)\n" } else { " (not settled at 95 %)\n" };
        if let Some(m) = &t.more_parts {
            match m.parts {
                Some(p) => out += &format!("  about {p} more {} parts would settle it\n", m.characteristic),
                None => out += &format!("  no number of {} parts alone would settle it\n", m.characteristic),
            }
        }
    }
    out
}

/// A measurements file as the API would take it: JSON (a `.json` file, the API's `measurements`)
/// or CSV, UTF-8 and within the API's body limit.
pub fn measurement_input(path: &std::path::Path) -> Result<MeasurementInput, CliError> {
    let bytes = std::fs::read(path).map_err(|source| CliError::Read { path: path.to_owned(), source })?;
    let limit = tolplan::service::BODY_LIMIT_BYTES;
    if bytes.len() > limit {
        return Err(CliError::Failed(format!(
            "{}: {} bytes is over the limit of {limit} bytes (the API's body limit)",
            path.display(),
            bytes.len()
        )));
    }
    let text = String::from_utf8(bytes).map_err(|_| CliError::Failed(format!("{}: the file must be UTF-8", path.display())))?;
    if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("json")) {
        let wire: WireSet = serde_json::from_str(&text).map_err(|source| CliError::Parse { path: path.to_owned(), source })?;
        Ok(MeasurementInput::Json(wire))
    } else {
        Ok(MeasurementInput::Csv(text))
    }
}

fn estimate(e: &Option<Estimate>) -> String {
    match e {
        Some(e) => format!("{:.3} [{:.3}, {:.3}]", e.value, e.interval.low, e.interval.high),
        None => "-".into(),
    }
}

fn one(c: &CharacteristicCapability) -> String {
    let f = &c.figures;
    let mut out = format!("{} ({}, {}, {:?}): n {}\n", c.characteristic, c.label, c.unit, c.form, f.n);
    let limits = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v}"));
    out += &format!("  limits LSL {} USL {}; mean {:.6}\n", limits(c.lsl), limits(c.usl), f.mean);
    out += &format!("  σ within {:.6} ({:?}, ν {:.1}); σ overall {:.6}\n", f.sigma_within, f.within_method, f.within_df, f.sigma_overall);
    out += &format!("  Cp  {}   Cpk {}\n", estimate(&f.cp), estimate(&f.cpk));
    if c.lsl.is_none() {
        out += &format!("  Cpu {}\n", estimate(&f.cpu));
    }
    out += &format!("  Pp  {}   Ppk {}\n", estimate(&f.pp), estimate(&f.ppk));
    let ppm = |e: &Estimate| format!("{:.1} [{:.1}, {:.1}]", e.value, e.interval.low, e.interval.high);
    out += &format!("  ppm out of specification: within {}, overall {}\n", ppm(&f.ppm_within), ppm(&f.ppm_overall));
    for check in &c.checks {
        out += &format!("  {} {:?}: {}\n", check.kind, check.verdict, check.sentence);
    }
    out += &format!("  {}\n", c.trusted_for);
    out += &format!("  plans take Cp {:.4} (σ {:.6}, mean {:.6})\n", c.model.cp, c.model.sigma, c.model.mean);
    out
}

fn text_report(r: &CapabilityReport) -> String {
    let mut out =
        format!("capability of {} measured characteristic(s), {:.0} % intervals\n", r.characteristics.len(), 100.0 * r.confidence);
    for c in &r.characteristics {
        out += &one(c);
    }
    for n in &r.not_computed {
        out += &format!("{}: not computed: {}\n", n.characteristic, n.reason);
    }
    out
}

#[derive(Debug, clap::Args)]
pub struct SynthesizeArgs {
    /// The eight-characteristic example design, or another with some of its characteristic names.
    #[arg(long, value_name = "FILE")]
    design: PathBuf,
    /// Parts per characteristic.
    #[arg(long, default_value_t = 50)]
    parts: usize,
    /// The seed (5: the first from 1 whose stable, normal processes pass both checks, see docs/capability.md).
    #[arg(long, default_value_t = 5)]
    seed: u64,
}

/// Prints a synthetic wide CSV of the example's processes (see `capability::synthetic`).
pub fn synthesize(args: &SynthesizeArgs) -> Result<(), CliError> {
    let design: RocketDesign = read_json(&args.design)?;
    design.validate()?;
    if !(2..=100_000).contains(&args.parts) {
        return Err(tolplan::error::ValidationError::new("--parts", format!("must be between 2 and 100000 (got {})", args.parts)).into());
    }
    let processes = tolplan::capability::synthetic::EIGHT_CHARACTERISTICS;
    print!("{}", tolplan::capability::synthetic::wide_csv(&design.characteristics, &processes, args.parts, args.seed));
    Ok(())
}
