//! Synthetic measurement sets for the examples: parts drawn from stated processes, so that the
//! capability view and the plans from measured quality can be tried without a plant's data.
//! They are made up; the files say so in their name and in docs/capability.md.
//!
//! Each characteristic gets one of four processes, so that the example shows every verdict:
//! - `centred`: normal about the middle of the limits, at a stated Cp;
//! - `off_centre`: normal with its mean a stated fraction of the half-width above the middle;
//! - `skewed`: a lognormal (σ_log 0.6) shifted and scaled to the stated Cp's σ, so its mean is
//!   the middle (not normal: Anderson–Darling refuses it at this n);
//! - `shifted`: normal whose mean jumps by 3 σ halfway through the lot (not stable: the I chart's
//!   rules catch it).

use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::rocket::Characteristic;

/// A made-up process for one characteristic.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Process {
    Centred { cp: f64 },
    OffCentre { cp: f64, shift_of_half_width: f64 },
    Skewed { cp: f64 },
    Shifted { cp: f64, jump_sigmas: f64 },
}

/// The processes of the eight-characteristic example's measurements, by name. A characteristic
/// not listed is left out of the set.
pub const EIGHT_CHARACTERISTICS: [(&str, Process); 8] = [
    ("warhead", Process::OffCentre { cp: 1.1, shift_of_half_width: 0.25 }),
    ("warhead_chamber", Process::Centred { cp: 1.33 }),
    ("propellant", Process::Shifted { cp: 1.2, jump_sigmas: 3.0 }),
    ("nozzle", Process::Centred { cp: 1.0 }),
    ("fin_cant", Process::Skewed { cp: 1.25 }),
    ("fin_alignment", Process::Centred { cp: 1.5 }),
    ("warhead_mass", Process::Centred { cp: 1.1 }),
    ("impulse", Process::Centred { cp: 0.9 }),
];

/// `parts` parts of each listed characteristic, seeded, as a wide CSV (`part` and one column per
/// characteristic, with its unit in the header); values to 6 significant digits, as a gauge
/// would print them.
pub fn wide_csv(list: &[Characteristic], processes: &[(&str, Process)], parts: usize, seed: u64) -> String {
    let mut columns: Vec<(&Characteristic, Vec<f64>)> = Vec::new();
    for (k, c) in list.iter().enumerate() {
        let Some((_, p)) = processes.iter().find(|(n, _)| *n == c.name) else { continue };
        // One stream per characteristic, so adding one leaves the others' values unchanged.
        let mut rng = ChaCha8Rng::seed_from_u64(seed.wrapping_mul(1000).wrapping_add(k as u64));
        columns.push((c, (0..parts).map(|i| draw(c, *p, i, parts, &mut rng)).collect()));
    }
    let mut out = String::from("part");
    for (c, _) in &columns {
        out += &format!(",{} [{}]", c.name, c.unit.as_str());
    }
    out.push('\n');
    for i in 0..parts {
        out += &format!("{}", i + 1);
        for (_, values) in &columns {
            out += &format!(",{}", six_digits(values[i]));
        }
        out.push('\n');
    }
    out
}

fn six_digits(v: f64) -> String {
    let text = format!("{v:.5e}");
    // Back to plain notation, as a spreadsheet shows it.
    text.parse::<f64>().map_or(text, |x| format!("{x}"))
}

fn draw(c: &Characteristic, p: Process, i: usize, parts: usize, rng: &mut ChaCha8Rng) -> f64 {
    let half = 0.5 * (c.usl - c.lsl);
    let z: f64 = StandardNormal.sample(rng);
    match p {
        Process::Centred { cp } => c.centre() + z * c.spec_sixth() / cp,
        Process::OffCentre { cp, shift_of_half_width } => c.centre() + shift_of_half_width * half + z * c.spec_sixth() / cp,
        Process::Skewed { cp } => {
            // A lognormal with σ_log = 0.6: mean e^{0.18}, variance (e^{0.36} − 1)e^{0.36}.
            let s: f64 = 0.6;
            let mean = (s * s / 2.0).exp();
            let sd = ((s * s).exp_m1() * (s * s).exp()).sqrt();
            c.centre() + ((s * z).exp() - mean) / sd * c.spec_sixth() / cp
        }
        Process::Shifted { cp, jump_sigmas } => {
            let sigma = c.spec_sixth() / cp;
            let jump = if i >= parts / 2 { jump_sigmas * sigma } else { 0.0 };
            c.centre() - 0.5 * jump_sigmas * sigma + jump + z * sigma
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_regenerated_example_is_the_committed_file() {
        // `tolplan synthesize-measurements --design static/examples/eight-characteristics.json --seed 5`.
        let design: crate::rocket::RocketDesign =
            serde_json::from_str(include_str!("../../static/examples/eight-characteristics.json")).unwrap();
        let made = wide_csv(&design.characteristics, &EIGHT_CHARACTERISTICS, 50, 5);
        assert_eq!(made, include_str!("../../static/examples/eight-characteristics-measurements.csv"));
    }
}
