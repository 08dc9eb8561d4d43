//! `tolplan capability`: the capability report of a file of measured parts (CSV in either layout,
//! or JSON as the API's `measurements`), read and checked as the API reads it.

use std::path::PathBuf;

use tolplan::capability::data::{self, WireSet};
use tolplan::capability::report::{CapabilityReport, CharacteristicCapability, report};
use tolplan::capability::stats::Estimate;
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
    /// Print the report as one JSON object (the API's `capability`).
    #[arg(long)]
    json: bool,
}

pub fn run(args: &Args) -> Result<(), CliError> {
    let design: RocketDesign = match &args.design {
        Some(path) => read_json(path)?,
        None => tolplan::rocket::reference_design(),
    };
    design.validate()?;
    let bytes = std::fs::read(&args.data).map_err(|source| CliError::Read { path: args.data.clone(), source })?;
    let limit = tolplan::service::BODY_LIMIT_BYTES;
    if bytes.len() > limit {
        return Err(CliError::Failed(format!(
            "{}: {} bytes is over the limit of {limit} bytes (the API's body limit)",
            args.data.display(),
            bytes.len()
        )));
    }
    let text = String::from_utf8(bytes).map_err(|_| CliError::Failed(format!("{}: the file must be UTF-8", args.data.display())))?;
    let list = &design.characteristics;
    let set = if args.data.extension().is_some_and(|e| e.eq_ignore_ascii_case("json")) {
        let wire: WireSet = serde_json::from_str(&text).map_err(|source| CliError::Parse { path: args.data.clone(), source })?;
        wire.into_set(list)?
    } else {
        data::from_csv(&text, list)?
    };
    let r = report(&set, list);
    if args.json {
        println!("{}", serde_json::to_string_pretty(&r).map_err(|e| CliError::Failed(e.to_string()))?);
    } else {
        print!("{}", text_report(&r));
    }
    Ok(())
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
    let mut out = format!("capability of {} measured characteristic(s), {:.0} % intervals\n", r.characteristics.len(), 100.0 * r.confidence);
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
