//! The Earth's rotation and the wind act as they should on the ideal rocket.

use tolplan::flight::earth::EARTH_RATE_RAD_S;
use tolplan::flight::{EarthModel, Environment, FlightOptions, Impact, Scenario, Wind, fly};
use tolplan::rocket::{Imperfections, Rocket};

fn impact(scenario: Scenario) -> Impact {
    let rocket = Rocket::reference();
    let env = Environment::new(&scenario).unwrap();
    fly(&rocket, &Imperfections::none(), &env, 18.45f64.to_radians(), &FlightOptions::default()).unwrap().impact
}

fn flat() -> Scenario {
    Scenario { earth: EarthModel::FlatNonRotating, ..Default::default() }
}

#[test]
fn coriolis_deflects_right_in_the_north_and_left_in_the_south() {
    // Against the flat, non-rotating Earth, the rotating Earth adds a lateral deflection of about
    // Ω sin φ · X · T (the horizontal Coriolis acceleration 2 Ω sin φ · V integrated twice along a
    // flat trajectory), to the right in the northern hemisphere. The Ω cos φ term and the curvature
    // make the two hemispheres differ by a few metres, hence the factor-of-two band.
    let base = impact(flat());
    for (latitude_deg, sign) in [(45.0f64, 1.0), (-45.0, -1.0)] {
        let i = impact(Scenario { latitude_deg, ..Default::default() });
        let deflection = i.drift_m - base.drift_m;
        let estimate = EARTH_RATE_RAD_S * latitude_deg.to_radians().sin().abs() * i.range_m * i.time_s;
        assert!(deflection * sign > 0.0, "at {latitude_deg}°: deflection {deflection} m");
        assert!((0.5..2.0).contains(&(deflection.abs() / estimate)), "at {latitude_deg}°: {deflection} m against about {estimate} m");
    }
}

#[test]
fn firing_east_on_the_equator_carries_further_than_firing_west() {
    // The Eötvös effect: eastward flight feels less gravity (2 Ω × V points up), westward more.
    let east = impact(Scenario { latitude_deg: 0.0, azimuth_deg: 90.0, ..Default::default() });
    let west = impact(Scenario { latitude_deg: 0.0, azimuth_deg: 270.0, ..Default::default() });
    assert!(east.range_m - west.range_m > 50.0, "east {} m, west {} m", east.range_m, west.range_m);
}

#[test]
fn a_crosswind_turns_the_finned_rocket_upwind_in_proportion_to_its_speed() {
    // A fin-stabilised rocket weathercocks into a crosswind while its motor burns, so it lands
    // upwind: a wind from the west (blowing to the right of a northward shot) moves it left. For a
    // small wind the deflection is linear in the speed and antisymmetric in the direction.
    let base = impact(flat()).drift_m;
    let drift = |speed_m_s: f64, from_deg: f64| impact(Scenario { wind: Wind { speed_m_s, from_deg }, ..flat() }).drift_m - base;
    let (w5, w10, e10) = (drift(5.0, 270.0), drift(10.0, 270.0), drift(10.0, 90.0));
    assert!(w10 < -100.0, "wind from the west: drift {w10} m");
    assert!((w10 / w5 - 2.0).abs() < 0.1, "not linear: {w5} m at 5 m/s, {w10} m at 10 m/s");
    assert!((w10 + e10).abs() < 0.05 * w10.abs(), "not antisymmetric: {w10} m and {e10} m");
}

#[test]
fn head_and_tail_winds_change_the_range_in_opposite_directions() {
    let base = impact(flat()).range_m;
    let head = impact(Scenario { wind: Wind { speed_m_s: 10.0, from_deg: 0.0 }, ..flat() }).range_m;
    let tail = impact(Scenario { wind: Wind { speed_m_s: 10.0, from_deg: 180.0 }, ..flat() }).range_m;
    assert!(head < base - 100.0 && tail > base + 100.0, "head {head}, none {base}, tail {tail}");
}
