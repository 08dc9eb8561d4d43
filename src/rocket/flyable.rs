//! Checks that a design can fly, made once when a [`super::Rocket`] is built, so that a design the
//! flight model can only fail on is refused at once, with the reason and the field, instead of
//! after seconds of integration ("more than 1000000 steps") or with a misleading message ("thrust
//! too low" for a tube longer than the motor can push the rocket along).
//!
//! Each check is a necessary condition, loose enough to accept any sensible rocket:
//! - **radial**: every part lies inside the body's radius (d/2 plus 1 mm of tolerance for rounding
//!   in the design), fins start on the body's surface, and the reference diameter is the body's
//!   (the widest part reaches at least 90 % of d/2; a reference diameter ten times the body's
//!   would multiply every aerodynamic force by a hundred);
//! - **static stability**: the pitch stiffness about the centre of gravity,
//!   C_mα,CG = C_mα,RP − C_Nα·(s_RP − s_CG)/d (the normal force at RP moved to CG, as the flight
//!   model does, paper §4.3), is not positive at any tabulated Mach number, with the centre of
//!   gravity at ignition and at burnout (between them it moves monotonically);
//! - **damping**: C_mq + C_mα̇ and C_lp are not positive at any Mach number (a positive value feeds
//!   the motion it should damp);
//! - **the tube**: the motor, without drag or gravity, pushes the rocket along at least the tube's
//!   travel before it burns out; otherwise it can never leave the tube with thrust.
//!
//! Zero stiffness and damping (a rocket with no aerodynamics, as the closed-form tests fly) pass.

use super::Rocket;
use super::solid::Solid;
use crate::error::{Shown, ValidationError, invalid};

/// Slack on the radial checks, m: designs round their radii to the millimetre.
const RADIAL_SLACK_M: f64 = 1e-3;
/// The widest part must reach this fraction of the reference radius.
const MIN_BODY_FRACTION: f64 = 0.9;

pub(super) fn check(rocket: &Rocket) -> Result<(), ValidationError> {
    radial(rocket)?;
    stability_and_damping(rocket)?;
    tube(rocket)
}

fn radial(rocket: &Rocket) -> Result<(), ValidationError> {
    let d = &rocket.design;
    let body_r = d.reference_diameter_m / 2.0;
    let mut widest: Option<(f64, &str)> = None;
    for (i, p) in d.parts.iter().enumerate() {
        let (field, r) = match p.solid {
            Solid::Cylinder { outer_radius_m, .. } => ("outer_radius_m", outer_radius_m),
            Solid::Cone { front_radius_m, aft_radius_m, .. } | Solid::Shell { front_radius_m, aft_radius_m, .. } => {
                if front_radius_m >= aft_radius_m { ("front_radius_m", front_radius_m) } else { ("aft_radius_m", aft_radius_m) }
            }
            Solid::Fins { root_radius_m, .. } => {
                if root_radius_m > body_r + RADIAL_SLACK_M {
                    return invalid(
                        format!("parts[{i}].solid.root_radius_m"),
                        format!(
                            "the fins of {:?} must start on the body (radius {} m, half the reference diameter; got {} m)",
                            p.name,
                            Shown(body_r),
                            Shown(root_radius_m)
                        ),
                    );
                }
                continue;
            }
        };
        if r > body_r + RADIAL_SLACK_M {
            return invalid(
                format!("parts[{i}].solid.{field}"),
                format!(
                    "{:?} reaches {} m from the axis, outside the body (radius {} m, half the reference diameter)",
                    p.name,
                    Shown(r),
                    Shown(body_r)
                ),
            );
        }
        if widest.is_none_or(|(w, _)| r > w) {
            widest = Some((r, &p.name));
        }
    }
    if let Some((r, name)) = widest
        && r < MIN_BODY_FRACTION * body_r
    {
        return invalid(
            "reference_diameter_m",
            format!(
                "must be the body's diameter: the widest part, {name:?}, has radius {} m, so about {} m (got {} m)",
                Shown(r),
                Shown(2.0 * r),
                Shown(d.reference_diameter_m)
            ),
        );
    }
    Ok(())
}

fn stability_and_damping(rocket: &Rocket) -> Result<(), ValidationError> {
    let d = &rocket.design;
    let a = &rocket.aerodynamics;
    let ideal = rocket.assemble(&super::Imperfections::none());
    let cg_stations = [("ignition", -ideal.mass_state(0.0).cg_m.x), ("burnout", -ideal.mass_state(f64::INFINITY).cg_m.x)];
    for (i, &mach) in a.mach.iter().enumerate() {
        for (when, s_cg) in cg_stations {
            let lever = (a.moment_reference_station_m - s_cg) / d.reference_diameter_m;
            let stiffness = a.cm_alpha_per_rad[i] - a.cn_alpha_per_rad[i] * lever;
            if stiffness > 0.0 {
                return invalid(
                    format!("aerodynamics.cm_alpha_per_rad[{i}]"),
                    format!(
                        "the rocket is statically unstable at Mach {}: about its centre of gravity at {when} ({:.3} m from the nose) C_mα is +{:.2} per rad, and must be at most 0",
                        Shown(mach),
                        s_cg,
                        stiffness
                    ),
                );
            }
        }
        let pitch_damping = a.cmq[i] + a.cm_alpha_dot[i];
        if pitch_damping > 0.0 {
            return invalid(
                format!("aerodynamics.cmq[{i}]"),
                format!(
                    "C_mq + C_mα̇ is +{} at Mach {}: the pitch motion would grow, not damp; it must be at most 0",
                    Shown(pitch_damping),
                    Shown(mach)
                ),
            );
        }
        if a.clp[i] > 0.0 {
            return invalid(
                format!("aerodynamics.clp[{i}]"),
                format!("C_lp is +{} at Mach {}: the spin would run away, not settle; it must be at most 0", Shown(a.clp[i]), Shown(mach)),
            );
        }
    }
    Ok(())
}

/// The distance the motor pushes the rocket in the burn with no drag and no gravity, m: the double
/// integral of F(t)/m(t), by the trapezoid rule on 4000 steps (the thrust curve is piecewise
/// linear; the bound is compared with a tube a few metres long, so 0.1 % is ample).
fn free_push_m(rocket: &Rocket) -> f64 {
    let ideal = rocket.assemble(&super::Imperfections::none());
    let t_b = rocket.design.motor.burn_time_s;
    let n = 4000;
    let h = t_b / f64::from(n);
    let accel = |t: f64| rocket.thrust.thrust_n(t) / ideal.mass_kg(t);
    let (mut v, mut s) = (0.0, 0.0);
    for k in 0..n {
        let t = f64::from(k) * h;
        let v_next = v + 0.5 * h * (accel(t) + accel(t + h));
        s += 0.5 * h * (v + v_next);
        v = v_next;
    }
    s
}

fn tube(rocket: &Rocket) -> Result<(), ValidationError> {
    let travel = rocket.design.launcher.tube_travel_m;
    let push = free_push_m(rocket);
    if travel > push {
        return invalid(
            "launcher.tube_travel_m",
            format!(
                "the motor pushes the rocket at most {:.0} m before it burns out (with no drag or gravity), so it cannot leave a {} m tube",
                push,
                Shown(travel)
            ),
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_reference_rocket_passes_with_room_to_spare() {
        let r = Rocket::reference();
        assert!(check(&r).is_ok());
        // The 3 m tube is a small part of what the motor can push it along.
        assert!(free_push_m(&r) > 100.0, "{}", free_push_m(&r));
    }

    #[test]
    fn the_free_push_of_a_constant_thrust_is_the_closed_form() {
        // Constant thrust F, mass m0 − ṁt: s(t_b) = c·t_b − c·(m_b/ṁ)·ln(m0/m_b), c = F/ṁ.
        let mut d = crate::rocket::reference_design();
        d.motor.thrust_profile.time_fraction = vec![0.0, 1.0];
        d.motor.thrust_profile.relative_thrust = vec![1.0, 1.0];
        let r = Rocket::new(d).unwrap();
        let ideal = r.assemble(&crate::rocket::Imperfections::none());
        let t_b = r.design.motor.burn_time_s;
        let (m0, mb) = (ideal.mass_kg(0.0), ideal.mass_kg(t_b));
        let mdot = (m0 - mb) / t_b;
        let c = r.thrust.thrust_n(0.5 * t_b) / mdot;
        let exact = c * t_b - c * (mb / mdot) * (m0 / mb).ln();
        assert!((free_push_m(&r) - exact).abs() < 1e-6 * exact, "{} vs {exact}", free_push_m(&r));
    }
}
