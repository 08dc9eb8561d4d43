//! The coverage of the capability intervals (src/capability/stats.rs), by seeded simulation.
//!
//! Each configuration draws [`SAMPLES`] samples of normal values (ChaCha8 on its own seed) from a
//! process whose indices and ppm are known exactly, computes the 95 % intervals and counts how often
//! they contain the truth. With 2000 samples the count's standard error is √(0.95·0.05/2000) = 0.49 %,
//! so a method of the right coverage stays inside 93.5–96.5 % with a margin of 3 standard errors.
//! The configurations: n = 30 and n = 125, as individuals (moving-range within σ with the derived
//! ν ≈ 0.605(n − 1)) and in subgroups of 5 (pooled within σ), for an off-centre process
//! (Cpk = Cpu) and a centred one (Cpk = Cpu = Cpl, where Bissell's interval of the minimum is at
//! its weakest); and the half-normal model's Cpu and ppm at n = 30 and 125.

use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use rand_distr::StandardNormal;
use statrs::distribution::{ChiSquared, ContinuousCDF};
use tolplan::capability::stats::{Estimate, Figures, Limits, half_normal_figures, normal_cdf, normal_figures};

const SAMPLES: usize = 2000;
const BAND: (f64, f64) = (0.935, 0.965);

/// A normal process and its limits, with the true figures.
#[derive(Clone, Copy)]
struct Process {
    name: &'static str,
    mean: f64,
    sigma: f64,
    lsl: f64,
    usl: f64,
}

impl Process {
    fn cp(&self) -> f64 {
        (self.usl - self.lsl) / (6.0 * self.sigma)
    }
    fn cpk(&self) -> f64 {
        ((self.usl - self.mean) / (3.0 * self.sigma)).min((self.mean - self.lsl) / (3.0 * self.sigma))
    }
    fn ppm(&self) -> f64 {
        1e6 * (normal_cdf((self.lsl - self.mean) / self.sigma) + normal_cdf((self.mean - self.usl) / self.sigma))
    }
}

/// Off-centre: Cp = 1.333, Cpk = Cpu = 1.233, Cpl = 1.433, 116 ppm (108 above, 8.5 below).
const OFF_CENTRE: Process = Process { name: "off-centre", mean: 10.3, sigma: 1.0, lsl: 6.0, usl: 14.0 };
/// Centred: Cp = Cpk = 1.0, 2700 ppm.
const CENTRED: Process = Process { name: "centred", mean: 10.0, sigma: 1.0, lsl: 7.0, usl: 13.0 };

fn covers(e: &Estimate, truth: f64) -> bool {
    e.interval.low <= truth && truth <= e.interval.high
}

/// The fraction of samples whose interval (chosen by `pick`) covers `truth`.
fn coverage(samples: &[Figures], pick: impl Fn(&Figures) -> &Estimate, truth: f64) -> f64 {
    samples.iter().filter(|f| covers(pick(f), truth)).count() as f64 / samples.len() as f64
}

/// [`SAMPLES`] figures of `n` values from `p`, as individuals or in subgroups of 5.
fn simulate(p: &Process, n: usize, subgroups: bool, seed: u64) -> Vec<Figures> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let sizes = vec![5; n / 5];
    let limits = || Limits { lsl: Some(p.lsl), usl: Some(p.usl) };
    (0..SAMPLES)
        .map(|_| {
            let x: Vec<f64> = (0..n).map(|_| p.mean + p.sigma * rng.sample::<f64, _>(StandardNormal)).collect();
            normal_figures(&x, subgroups.then_some(sizes.as_slice()), limits(), 0.95).unwrap()
        })
        .collect()
}

fn in_band(what: &str, c: f64) {
    eprintln!("coverage {what}: {:.2} %", 100.0 * c);
    assert!((BAND.0..=BAND.1).contains(&c), "{what}: coverage {:.2} % outside 93.5–96.5 %", 100.0 * c);
}

fn check_normal(p: &Process, n: usize, subgroups: bool, seed: u64) {
    let samples = simulate(p, n, subgroups, seed);
    let label = format!("{} n = {n} {}", p.name, if subgroups { "subgroups of 5" } else { "individuals" });
    in_band(&format!("{label} Cp"), coverage(&samples, |f| f.cp.as_ref().unwrap(), p.cp()));
    in_band(&format!("{label} Cpk"), coverage(&samples, |f| f.cpk.as_ref().unwrap(), p.cpk()));
    in_band(&format!("{label} Pp"), coverage(&samples, |f| f.pp.as_ref().unwrap(), p.cp()));
    in_band(&format!("{label} Ppk"), coverage(&samples, |f| f.ppk.as_ref().unwrap(), p.cpk()));
    in_band(&format!("{label} ppm within"), coverage(&samples, |f| &f.ppm_within, p.ppm()));
    in_band(&format!("{label} ppm overall"), coverage(&samples, |f| &f.ppm_overall, p.ppm()));
}

#[test]
fn individuals_n30() {
    check_normal(&OFF_CENTRE, 30, false, 101);
    check_normal(&CENTRED, 30, false, 102);
}

#[test]
fn individuals_n125() {
    check_normal(&OFF_CENTRE, 125, false, 103);
    check_normal(&CENTRED, 125, false, 104);
}

#[test]
fn subgroups_of_5_n30() {
    check_normal(&OFF_CENTRE, 30, true, 105);
    check_normal(&CENTRED, 30, true, 106);
}

#[test]
fn subgroups_of_5_n125() {
    check_normal(&OFF_CENTRE, 125, true, 107);
    check_normal(&CENTRED, 125, true, 108);
}

#[test]
fn minitabs_moving_range_df_would_not_cover() {
    // The same samples with Minitab's ν = n − 1 for MR̄/d₂ (its documented value) instead of the
    // derived ν ≈ 0.605(n − 1): the Cp interval is too narrow by √(0.605) and covers about 87.5 %,
    // far outside the band, so the band does tell a wrong ν from the right one.
    let n = 125;
    let samples = simulate(&OFF_CENTRE, n, false, 103);
    let df = (n - 1) as f64;
    let chi = ChiSquared::new(df).unwrap();
    let (lo, hi) = ((chi.inverse_cdf(0.025) / df).sqrt(), (chi.inverse_cdf(0.975) / df).sqrt());
    let truth = OFF_CENTRE.cp();
    let covered = samples.iter().filter(|f| {
        let cp = f.cp.as_ref().unwrap().value;
        cp * lo <= truth && truth <= cp * hi
    });
    let c = covered.count() as f64 / SAMPLES as f64;
    eprintln!("coverage Cp with Minitab's ν = n − 1: {:.2} %", 100.0 * c);
    assert!(c < 0.90, "{c}");
    assert!(samples.iter().all(|f| (f.within_df / df - 0.605).abs() < 0.01));
}

#[test]
fn half_normal_cpu_and_ppm() {
    // Runout magnitudes |δ|, δ ~ N(0, 0.02²), USL 0.07: Cpu = 0.07/0.06 = 1.167, ppm = 2e6·Φ(−3.5)
    // = 465. The intervals are exact χ²(n), so the coverage is 95 % up to the simulation's error.
    let (sigma, usl) = (0.02, 0.07);
    for (n, seed) in [(30, 201), (125, 202)] {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let samples: Vec<Figures> = (0..SAMPLES)
            .map(|_| {
                let r: Vec<f64> = (0..n).map(|_| sigma * rng.sample::<f64, _>(StandardNormal).abs()).collect();
                half_normal_figures(&r, usl, 0.95).unwrap()
            })
            .collect();
        in_band(&format!("half-normal n = {n} Cpu"), coverage(&samples, |f| f.cpu.as_ref().unwrap(), usl / (3.0 * sigma)));
        in_band(&format!("half-normal n = {n} ppm"), coverage(&samples, |f| &f.ppm_within, 2e6 * normal_cdf(-usl / sigma)));
    }
}
