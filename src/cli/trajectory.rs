//! `tolplan trajectory`: fly the ideal rocket and report its trajectory.

use std::path::PathBuf;

use serde::Serialize;
use tolplan::error::ValidationError;
use tolplan::flight::{self, Aim, EarthModel, Environment, FlightOptions, Scenario, Wind};
use tolplan::rocket::calibration;
use tolplan::rocket::{Imperfections, Rocket, RocketDesign};

use super::{CliError, read_json};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Target range, m: the elevation is solved so that the ideal rocket lands there
    /// [default: 13700, or the scenario file's aim].
    #[arg(long, conflicts_with = "qe_deg", allow_negative_numbers = true)]
    range_m: Option<f64>,
    /// Quadrant elevation of the launcher, degrees, instead of a target range.
    #[arg(long, allow_negative_numbers = true)]
    qe_deg: Option<f64>,
    /// Also search the elevation for the maximum range.
    #[arg(long)]
    max_range: bool,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    json: bool,
    /// Write the time history to this CSV file: a row at each integration step and every
    /// `--csv-interval-s` between them.
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    /// Spacing of the CSV's time grid, s (0: the integration steps alone).
    #[arg(long, default_value_t = 0.01, allow_negative_numbers = true)]
    csv_interval_s: f64,
    /// A rocket design (JSON, see `tolplan design`) instead of the reference rocket.
    #[arg(long, value_name = "FILE")]
    design: Option<PathBuf>,
    /// A scenario (JSON: latitude_deg, longitude_deg, azimuth_deg, site_altitude_m, aim, wind, earth).
    #[arg(long, value_name = "FILE")]
    scenario: Option<PathBuf>,
    /// Fly over a flat, non-rotating Earth with constant gravity.
    #[arg(long)]
    flat_earth: bool,
    /// Wind speed, m/s (constant with height).
    #[arg(long, allow_negative_numbers = true)]
    wind_speed_m_s: Option<f64>,
    /// Direction the wind blows from, degrees clockwise from north.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    wind_from_deg: f64,
    /// Relative tolerance of the integrator.
    #[arg(long, default_value_t = FlightOptions::default().rtol, allow_negative_numbers = true)]
    rtol: f64,
    /// Absolute tolerance of the integrator (SI units, positions in metres).
    #[arg(long, default_value_t = FlightOptions::default().atol, allow_negative_numbers = true)]
    atol: f64,
}

/// The JSON answer of `tolplan trajectory --json`.
#[derive(Debug, Serialize)]
struct Report {
    qe_deg: f64,
    target_range_m: Option<f64>,
    flight_time_s: f64,
    apex_m: f64,
    max_speed_m_s: f64,
    impact_speed_m_s: f64,
    range_m: f64,
    drift_m: f64,
    tube_exit_time_s: f64,
    tube_exit_speed_m_s: f64,
    tube_exit_spin_rev_s: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    max_range_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    max_range_qe_deg: Option<f64>,
    integration_steps: usize,
}

fn check_tolerance(flag: &str, v: f64) -> Result<(), ValidationError> {
    if v.is_finite() && v > 0.0 && v < 1.0 {
        Ok(())
    } else {
        Err(ValidationError::new(flag, format!("must be a number in (0, 1) (got {})", tolplan::error::Shown(v))))
    }
}

fn scenario_from(args: &Args) -> Result<Scenario, CliError> {
    let mut s: Scenario = match &args.scenario {
        Some(path) => read_json(path)?,
        None => Scenario::default(),
    };
    if let Some(r) = args.range_m {
        s.aim = Aim::RangeM(r);
    }
    if let Some(q) = args.qe_deg {
        s.aim = Aim::QeDeg(q);
    }
    if args.flat_earth {
        s.earth = EarthModel::FlatNonRotating;
    }
    if let Some(speed_m_s) = args.wind_speed_m_s {
        s.wind = Wind { speed_m_s, from_deg: args.wind_from_deg };
    }
    // Name CLI flags rather than JSON fields where the value came from a flag.
    s.validate().map_err(|e| match (e.field.as_str(), args.range_m, args.qe_deg) {
        ("aim.range_m", Some(_), _) => ValidationError::new("--range-m", e.rule),
        ("aim.qe_deg", _, Some(_)) => ValidationError::new("--qe-deg", e.rule),
        ("wind.speed_m_s", _, _) if args.wind_speed_m_s.is_some() => ValidationError::new("--wind-speed-m-s", e.rule),
        ("wind.from_deg", _, _) if args.wind_speed_m_s.is_some() => ValidationError::new("--wind-from-deg", e.rule),
        _ => e,
    })?;
    Ok(s)
}

pub fn run(args: &Args) -> Result<(), CliError> {
    check_tolerance("--rtol", args.rtol)?;
    check_tolerance("--atol", args.atol)?;
    if !(args.csv_interval_s.is_finite() && args.csv_interval_s >= 0.0) {
        return Err(ValidationError::new(
            "--csv-interval-s",
            format!("must be a finite number >= 0 (got {})", tolplan::error::Shown(args.csv_interval_s)),
        )
        .into());
    }
    let design: RocketDesign = match &args.design {
        Some(path) => read_json(path)?,
        None => tolplan::rocket::reference_design(),
    };
    let rocket = Rocket::new(design)?;
    let scenario = scenario_from(args)?;
    let env = Environment::new(&scenario)?;
    let opts = FlightOptions { rtol: args.rtol, atol: args.atol, ..Default::default() };
    let recorded = FlightOptions { record_history: args.csv.is_some(), history_interval_s: Some(args.csv_interval_s), ..opts };
    let fail = |e: &dyn std::fmt::Display| CliError::Failed(e.to_string());

    let (qe_rad, target_range_m) = match scenario.aim {
        Aim::QeDeg(q) => (q.to_radians(), None),
        Aim::RangeM(r) => (flight::qe_for_range(&rocket, &env, r, &opts).map_err(|e| fail(&e))?, Some(r)),
    };
    let f = flight::fly(&rocket, &Imperfections::none(), &env, qe_rad, &recorded).map_err(|e| fail(&e))?;
    let max = if args.max_range { Some(flight::max_range(&rocket, &env, &opts).map_err(|e| fail(&e))?) } else { None };

    if let Some(path) = &args.csv {
        let write_err = |e: &dyn std::fmt::Display| CliError::Write { path: path.clone(), message: e.to_string() };
        let mut w = csv::Writer::from_path(path).map_err(|e| write_err(&e))?;
        for p in &f.history {
            w.serialize(p).map_err(|e| write_err(&e))?;
        }
        w.flush().map_err(|e| write_err(&e))?;
    }

    let report = Report {
        qe_deg: qe_rad.to_degrees(),
        target_range_m,
        flight_time_s: f.impact.time_s,
        apex_m: f.apex_m,
        max_speed_m_s: f.max_speed_m_s,
        impact_speed_m_s: f.impact.speed_m_s,
        range_m: f.impact.range_m,
        drift_m: f.impact.drift_m,
        tube_exit_time_s: f.tube_exit.time_s,
        tube_exit_speed_m_s: f.tube_exit.speed_m_s,
        tube_exit_spin_rev_s: f.tube_exit.spin_rad_s / std::f64::consts::TAU,
        max_range_m: max.map(|m| m.1),
        max_range_qe_deg: max.map(|m| m.0.to_degrees()),
        integration_steps: f.work.steps_accepted,
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report).map_err(|e| fail(&e))?);
    } else {
        print_table(&rocket, &report, args.design.is_none());
    }
    Ok(())
}

/// `reference`: the rocket is the built-in reference, whose published figures are shown beside ours.
fn print_table(rocket: &Rocket, r: &Report, reference: bool) {
    // The paper's figures belong to its rocket's 13.7 km trajectory only.
    let at_paper_range = reference && r.target_range_m == Some(calibration::REFERENCE_RANGE_M);
    let paper = |text: &str| if at_paper_range { format!("(paper: {text})") } else { String::new() };
    println!("{}", rocket.design.name);
    println!("  quadrant elevation   {:>10.4} deg", r.qe_deg);
    println!(
        "  tube exit            {:>10.3} s  {:.1} m/s  {:.1} rev/s",
        r.tube_exit_time_s, r.tube_exit_speed_m_s, r.tube_exit_spin_rev_s
    );
    println!("{}", format!("  flight time          {:>10.2} s      {}", r.flight_time_s, paper("34 s")).trim_end());
    println!("{}", format!("  apex                 {:>10.1} m      {}", r.apex_m, paper("1367 m")).trim_end());
    println!("{}", format!("  maximum speed        {:>10.1} m/s    {}", r.max_speed_m_s, paper("702 m/s")).trim_end());
    println!("{}", format!("  impact speed         {:>10.1} m/s    {}", r.impact_speed_m_s, paper("307 m/s")).trim_end());
    println!("  range                {:>10.2} m", r.range_m);
    println!("  drift                {:>10.2} m      (positive: right of the line of fire)", r.drift_m);
    if let (Some(m), Some(q)) = (r.max_range_m, r.max_range_qe_deg) {
        let published = if reference { " (firing tables: 20 400 m)" } else { "" };
        println!("  maximum range        {:>10.1} m      at {q:.2} deg{published}", m);
    }
}
