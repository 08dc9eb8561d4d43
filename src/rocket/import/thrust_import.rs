//! What an imported thrust curve is, whatever its file format: the curve's burn time, its total
//! impulse and its shape as a design's [`ThrustProfile`], and how it replaces a design's motor.
//!
//! The total impulse is the trapezoid rule over the file's points: RocketPy and OpenRocket read a
//! thrust curve as piecewise linear between its points, and so does [`crate::rocket::ThrustCurve`],
//! which interpolates the profile linearly and rescales it to I_sp·m_P. With I_sp set to the file's
//! impulse over the design's propellant mass, the rocket's own curve is the file's, point for point,
//! and its integral the file's trapezoid sum (to rounding).

use serde::Serialize;

use crate::error::{Shown, ValidationError, invalid};
use crate::rocket::{PartRole, RocketDesign, ThrustProfile};

/// How far the file's propellant mass may lie from the design's propellant parts', percent. The
/// file's impulse was burnt by the file's grain: a design whose grain weighs more or less would burn
/// longer or shorter and push harder or softer, which a rescaled curve cannot say; 2 % covers the
/// rounding of masses in data sheets and a casting's tolerance.
pub const MAX_PROPELLANT_DIFFERENCE_PERCENT: f64 = 2.0;

/// One point of a file's curve: thrust at a time after ignition, and the file's line it is on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Point {
    pub line: usize,
    pub time_s: f64,
    pub thrust_n: f64,
}

/// A thrust curve read from a file, checked, and summed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ThrustImport {
    /// The motor's name (a `.eng` header's; for a CSV, the caller's).
    pub name: String,
    /// The last point's time, s: where the curve ends.
    pub burn_time_s: f64,
    /// ∫ F dt by the trapezoid rule over the points, N·s.
    pub total_impulse_n_s: f64,
    /// The propellant mass the file states (a `.eng` header's), kg; none for a CSV.
    pub propellant_mass_kg: Option<f64>,
    /// total_impulse_n_s / burn_time_s, N.
    pub average_thrust_n: f64,
    pub max_thrust_n: f64,
    /// The curve as a design's motor takes it: time / burn time against thrust / max thrust.
    pub profile: ThrustProfile,
    /// How many points the file gives.
    pub points: usize,
    /// Whether a (0 s, 0 N) point was put before the file's first, which came after ignition
    /// (RocketPy and OpenRocket add it too; the RASP format leaves it out).
    pub leading_zero_added: bool,
}

/// The number in a cell, or the rule it breaks (`field` names the line and the column).
pub(super) fn number(cell: &str, field: &str) -> Result<f64, ValidationError> {
    match cell.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => invalid(field, format!("must be a finite number (got {cell:?})")),
        Err(_) => invalid(field, format!("must be a number (got {cell:?})")),
    }
}

impl ThrustImport {
    /// The import of `points`, checked: at least two, times from 0 and strictly increasing, thrusts
    /// ≥ 0 and not all zero, and, when `ends_at_zero`, the last at zero thrust. `last_line` is the
    /// file's last line, named when the points are too few.
    pub(super) fn from_points(
        name: String,
        points: &[Point],
        propellant_mass_kg: Option<f64>,
        ends_at_zero: bool,
        last_line: usize,
    ) -> Result<Self, ValidationError> {
        if points.len() < 2 {
            return invalid(
                format!("line {last_line}"),
                format!("a thrust curve needs at least 2 points (time_s thrust_n), and the file gives {}", points.len()),
            );
        }
        let first = points[0];
        if first.time_s < 0.0 {
            return invalid(
                format!("line {}, time_s", first.line),
                format!("must be >= 0: time runs from ignition (got {})", Shown(first.time_s)),
            );
        }
        for w in points.windows(2) {
            if w[1].time_s <= w[0].time_s {
                return invalid(
                    format!("line {}, time_s", w[1].line),
                    format!(
                        "must be greater than the time before ({} s on line {}): the times must increase",
                        Shown(w[0].time_s),
                        w[0].line
                    ),
                );
            }
        }
        if let Some(p) = points.iter().find(|p| p.thrust_n < 0.0) {
            return invalid(format!("line {}, thrust_n", p.line), format!("must be >= 0 (got {} N)", Shown(p.thrust_n)));
        }
        let last = points[points.len() - 1];
        if ends_at_zero && last.thrust_n != 0.0 {
            return invalid(
                format!("line {}, thrust_n", last.line),
                format!("the last point must be at zero thrust, burnout, as the RASP format requires (got {} N)", Shown(last.thrust_n)),
            );
        }
        if points.iter().all(|p| p.thrust_n == 0.0) {
            return invalid(format!("line {}, thrust_n", first.line), "the thrust is zero at every point: the curve gives no impulse");
        }
        let leading_zero_added = first.time_s > 0.0;
        let mut curve: Vec<(f64, f64)> = Vec::with_capacity(points.len() + 1);
        if leading_zero_added {
            curve.push((0.0, 0.0));
        }
        curve.extend(points.iter().map(|p| (p.time_s, p.thrust_n)));
        let burn_time_s = last.time_s;
        let total_impulse_n_s: f64 = curve.windows(2).map(|w| (w[1].0 - w[0].0) * (w[0].1 + w[1].1) / 2.0).sum();
        if !(total_impulse_n_s.is_finite() && (total_impulse_n_s / burn_time_s).is_finite()) {
            return invalid(
                format!("line {}", last.line),
                "the curve's impulse or mean thrust is too large for a number (past 1e308): check the units, s and N",
            );
        }
        let max_thrust_n = curve.iter().map(|p| p.1).fold(0.0, f64::max);
        let time_fraction: Vec<f64> = curve.iter().map(|p| p.0 / burn_time_s).collect();
        // Two times a few ulps apart may divide to the same fraction; the profile must still rise.
        let offset = usize::from(leading_zero_added);
        if let Some(i) = time_fraction.windows(2).position(|w| w[1] <= w[0]) {
            let p = points[i + 1 - offset];
            return invalid(
                format!("line {}, time_s", p.line),
                "lies too close to the time before to be told apart as a fraction of the burn time",
            );
        }
        Ok(Self {
            name,
            burn_time_s,
            total_impulse_n_s,
            propellant_mass_kg,
            average_thrust_n: total_impulse_n_s / burn_time_s,
            max_thrust_n,
            profile: ThrustProfile { time_fraction, relative_thrust: curve.iter().map(|p| p.1 / max_thrust_n).collect() },
            points: points.len(),
            leading_zero_added,
        })
    }
}

/// The file's propellant mass beside the design's.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PropellantMasses {
    /// The file's (a `.eng` header's), kg; none for a CSV.
    pub file_kg: Option<f64>,
    /// The design's propellant parts', kg.
    pub design_kg: f64,
    /// (file − design) / design, percent; none without the file's.
    pub difference_percent: Option<f64>,
    /// [`MAX_PROPELLANT_DIFFERENCE_PERCENT`].
    pub max_difference_percent: f64,
}

/// The masses compared. The design must be valid (its parts' masses come from their solids).
pub fn propellant_masses(design: &RocketDesign, import: &ThrustImport) -> PropellantMasses {
    let design_kg: f64 = design.parts.iter().filter(|p| p.role == PartRole::Propellant).map(|p| p.mass_properties().mass_kg).sum();
    PropellantMasses {
        file_kg: import.propellant_mass_kg,
        design_kg,
        difference_percent: import.propellant_mass_kg.map(|m| (m - design_kg) / design_kg * 100.0),
        max_difference_percent: MAX_PROPELLANT_DIFFERENCE_PERCENT,
    }
}

/// The design with its motor's curve replaced by the import: the burn time the last point's time,
/// the profile the file's shape, and the specific impulse the file's total impulse over the design's
/// propellant mass (so that the rocket's curve integrates to the file's impulse). The nozzle, and
/// any temperature coefficients, are the design's. Refused, field `propellant_mass_kg`, when the
/// file states a propellant mass more than [`MAX_PROPELLANT_DIFFERENCE_PERCENT`] from the design's.
pub fn apply_to(design: &RocketDesign, import: &ThrustImport) -> Result<RocketDesign, ValidationError> {
    design.validate()?;
    let masses = propellant_masses(design, import);
    if let (Some(file_kg), Some(diff)) = (masses.file_kg, masses.difference_percent)
        && diff.abs() > MAX_PROPELLANT_DIFFERENCE_PERCENT
    {
        return invalid(
            "propellant_mass_kg",
            format!(
                "the file's {} kg of propellant is {diff:+.1} % off the design's propellant parts' {} kg, more than \
                 {MAX_PROPELLANT_DIFFERENCE_PERCENT} %: the file's impulse belongs to its own propellant, and a different \
                 grain would need a different curve",
                Shown(file_kg),
                Shown(masses.design_kg)
            ),
        );
    }
    let mut d = design.clone();
    d.motor.burn_time_s = import.burn_time_s;
    d.motor.thrust_profile = import.profile.clone();
    d.motor.specific_impulse_m_s = import.total_impulse_n_s / masses.design_kg;
    d.validate()?;
    Ok(d)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn points(pairs: &[(f64, f64)]) -> Vec<Point> {
        pairs.iter().enumerate().map(|(i, &(time_s, thrust_n))| Point { line: i + 2, time_s, thrust_n }).collect()
    }

    #[test]
    fn a_triangle_sums_by_the_trapezoid_rule_and_gets_its_leading_zero() {
        let imp = ThrustImport::from_points("t".into(), &points(&[(0.5, 100.0), (1.0, 0.0)]), None, true, 3).unwrap();
        assert!(imp.leading_zero_added);
        // (0,0) → (0.5,100) → (1,0): a triangle of 50 N·s.
        assert!((imp.total_impulse_n_s - 50.0).abs() < 1e-12, "{imp:?}");
        assert_eq!(imp.profile.time_fraction, vec![0.0, 0.5, 1.0]);
        assert_eq!(imp.profile.relative_thrust, vec![0.0, 1.0, 0.0]);
        assert_eq!((imp.burn_time_s, imp.max_thrust_n, imp.average_thrust_n, imp.points), (1.0, 100.0, 50.0, 2));
    }

    /// Points, whether they must end at zero thrust, the field and a word of the rule.
    type Case<'a> = (&'a [(f64, f64)], bool, &'a str, &'a str);

    #[test]
    fn each_rule_of_the_points_names_its_line() {
        let cases: [Case; 6] = [
            (&[(0.0, 1.0)], true, "line 9", "at least 2 points"),
            (&[(-0.1, 1.0), (1.0, 0.0)], true, "line 2, time_s", ">= 0"),
            (&[(0.0, 1.0), (0.5, 2.0), (0.5, 0.0)], true, "line 4, time_s", "must increase"),
            (&[(0.0, 1.0), (0.5, -2.0), (1.0, 0.0)], true, "line 3, thrust_n", ">= 0"),
            (&[(0.0, 1.0), (1.0, 3.0)], true, "line 3, thrust_n", "zero thrust"),
            (&[(0.0, 0.0), (1.0, 0.0)], true, "line 2, thrust_n", "no impulse"),
        ];
        for (pairs, ends_at_zero, field, rule) in cases {
            let e = ThrustImport::from_points("t".into(), &points(pairs), None, ends_at_zero, 9).unwrap_err();
            assert_eq!(e.field, field, "{pairs:?}: {e}");
            assert!(e.rule.contains(rule), "{pairs:?}: {e}");
        }
        // Without the RASP rule a curve may stop at full thrust.
        assert!(ThrustImport::from_points("t".into(), &points(&[(0.0, 1.0), (1.0, 3.0)]), None, false, 9).is_ok());
    }

    #[test]
    fn the_design_takes_the_curve_and_the_impulse_over_its_own_propellant() {
        let design = crate::rocket::reference_design();
        let imp = ThrustImport::from_points(
            "t".into(),
            &points(&[(0.0, 0.0), (0.1, 24_000.0), (1.8, 20_000.0), (1.9, 0.0)]),
            Some(20.5),
            true,
            5,
        )
        .unwrap();
        let d = apply_to(&design, &imp).unwrap();
        assert!((d.motor.specific_impulse_m_s * 20.5 - imp.total_impulse_n_s).abs() < 1e-9 * imp.total_impulse_n_s);
        assert_eq!((d.motor.burn_time_s, &d.motor.thrust_profile), (1.9, &imp.profile));
        assert_eq!(d.motor.nozzle_station_m, design.motor.nozzle_station_m);
        // 2 % either way is accepted; beyond, refused with both masses.
        for (m, ok) in [(20.5 * 1.0199, true), (20.5 * 0.9801, true), (20.5 * 1.021, false), (18.0, false)] {
            let imp = ThrustImport { propellant_mass_kg: Some(m), ..imp.clone() };
            match apply_to(&design, &imp) {
                Ok(_) => assert!(ok, "{m} kg accepted"),
                Err(e) => {
                    assert!(!ok, "{m} kg refused: {e}");
                    assert_eq!(e.field, "propellant_mass_kg");
                    assert!(e.rule.contains(&format!("{} kg", Shown(m))) && e.rule.contains("20.5 kg") && e.rule.contains("2 %"), "{e}");
                }
            }
        }
        // A CSV states no mass: nothing to compare, the design's mass is used.
        let masses = propellant_masses(&design, &ThrustImport { propellant_mass_kg: None, ..imp.clone() });
        assert_eq!((masses.file_kg, masses.design_kg, masses.difference_percent), (None, 20.5, None));
    }
}
