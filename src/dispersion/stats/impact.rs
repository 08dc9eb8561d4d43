//! The statistics of a run's impacts that a requirement sheet states (issue 26), each about the
//! impacts' own mean point: the probable error in range and in deflection (the median of |x − x̄|),
//! the CEP (the median distance from the mean point), the share of impacts inside a circle or
//! a box (the box moved by its stated bias), and the area of the 95 % ellipse. With their plain estimates, and their control-variate
//! estimates from the run's linear predictions.
//!
//! **Plain** ([`ImpactStatistic::estimate`]): the statistic of the flown impacts, with the
//! distribution-free interval of a median ([`quantile_estimate`]) or of a share
//! ([`share_estimate`]); the 95 % ellipse's area with its interval as the run's summary states it.
//!
//! **Controlled** ([`controlled_statistics`]): with the flown impacts f of n rockets, the linear
//! prediction p of each of the same rockets ([`crate::dispersion::linear::LinearPredictor`]) and
//! the predictions q of M draws no rocket flew,
//!
//!   T̂ = T(f) − T(p) + T(q).
//!
//! The flown impact is its prediction plus what the response adds beyond linear, so T(f) and T(p)
//! move together from sample to sample and their difference has little sampling error; T(q) gives
//! T of the predictions' distribution to the precision of M rockets, without a flight. The
//! difference carries what the prediction misses (the nonlinear part, the tails), which the model
//! alone cannot: the all-LQ reference rocket's CEP, 1.7 % off by the model, is within 0.7 % this
//! way (tests/numerics/requirement_sheet.rs).
//!
//! **The interval** is normal about T̂ with the variance Var*(T(f*) − T(p*)) + Var*(T(p*))·n/M,
//! both from [`BOOTSTRAP_RESAMPLES`] paired bootstrap resamples of the n rockets (each rocket's
//! flown impact and prediction drawn together: their correlation is the point). The second term is
//! T(q)'s sampling variance, scaled from T(p*)'s, since a statistic's variance goes as one over the
//! sample's size. A bootstrap and not the jackknife: a median's delete-one jackknife is not
//! consistent. A share whose flown and predicted rockets fall on the same side of the boundary in
//! every resample would get a zero variance from the first term; it is floored at that of one rocket
//! in n changing sides, 1/n², since a run that saw no rocket change sides cannot tell the rate of
//! those that do from about one in n. Its coverage is measured by simulation below and against the
//! 100 000-rocket runs in tests/numerics/requirement_sheet.rs.
//!
//! **Never worse than plain**: where the controlled interval would be wider than the plain one of
//! the same rockets, the estimate is the plain one, flagged `control_used: false`.

use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::Z_975;
use super::contour::ellipse95_area;
use super::empirical::{Estimate, quantile_estimate, share_estimate};

/// The paired bootstrap's resamples: the interval's sd to about 1/√(2·400) ≈ 3.5 % of itself.
pub const BOOTSTRAP_RESAMPLES: usize = 400;

/// Fewest rockets for a controlled estimate: a median's bootstrap needs some tens of rockets.
pub const MIN_CONTROLLED_SAMPLES: usize = 50;

/// One statistic of a run's impacts (range, drift), m, about their mean point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "statistic", rename_all = "snake_case")]
pub enum ImpactStatistic {
    /// The median of |range − mean range|, m.
    PeRange,
    /// The median of |drift − mean drift|, m.
    PeDeflection,
    /// The median distance from the mean point, m.
    Cep,
    /// The share within `radius_m` of the mean point.
    Circle { radius_m: f64 },
    /// The share inside the box of half-sides `half_m` (range, drift) about the mean point moved by
    /// `bias_m`.
    Box { half_m: [f64; 2], bias_m: [f64; 2] },
    /// The area of the 95 % ellipse, m²: the ellipse of the impacts' covariance shape about their
    /// mean that holds 95 % of the rockets ([`super::contour`]).
    Ellipse95Area,
}

/// The mean point of `points`.
fn mean_of(points: &[[f64; 2]]) -> [f64; 2] {
    let n = points.len() as f64;
    let s = points.iter().fold([0.0; 2], |a, p| [a[0] + p[0], a[1] + p[1]]);
    [s[0] / n, s[1] / n]
}

/// The lower median's rank, as [`quantile_estimate`] takes the 0.5 quantile.
fn median_rank(n: usize) -> usize {
    ((0.5 * n as f64).ceil() as usize).saturating_sub(1).min(n - 1)
}

impl ImpactStatistic {
    /// Whether the statistic is a probability (a share inside), not a length.
    pub fn is_share(&self) -> bool {
        matches!(self, ImpactStatistic::Circle { .. } | ImpactStatistic::Box { .. })
    }

    /// The quantity whose median (a length) or whose share of ones (an indicator) the statistic is,
    /// for a point `d` from the mean point (none for the ellipse, which is no statistic of one
    /// point at a time).
    fn of_offset(&self, d: [f64; 2]) -> f64 {
        let inside = |yes: bool| if yes { 1.0 } else { 0.0 };
        match *self {
            ImpactStatistic::PeRange => d[0].abs(),
            ImpactStatistic::PeDeflection => d[1].abs(),
            ImpactStatistic::Cep => d[0].hypot(d[1]),
            ImpactStatistic::Circle { radius_m } => inside(d[0].hypot(d[1]) <= radius_m),
            ImpactStatistic::Box { half_m, bias_m } => {
                inside((d[0] + bias_m[0]).abs() <= half_m[0] && (d[1] + bias_m[1]).abs() <= half_m[1])
            }
            ImpactStatistic::Ellipse95Area => f64::NAN,
        }
    }

    /// The per-point quantities of `points` about their mean point, into `out`.
    fn offsets_into(&self, points: &[[f64; 2]], out: &mut Vec<f64>) {
        let m = mean_of(points);
        out.clear();
        out.extend(points.iter().map(|p| self.of_offset([p[0] - m[0], p[1] - m[1]])));
    }

    /// The statistic of `points` (at least one), with `scratch` for its per-point values: equal to
    /// [`Self::estimate`]'s value, by selection instead of a sort.
    fn value_with(&self, points: &[[f64; 2]], scratch: &mut Vec<f64>) -> f64 {
        if *self == ImpactStatistic::Ellipse95Area {
            return ellipse95_area(points, Z_975).map_or(0.0, |e| e.value);
        }
        self.offsets_into(points, scratch);
        if self.is_share() {
            scratch.iter().sum::<f64>() / scratch.len() as f64
        } else {
            let k = median_rank(scratch.len());
            *scratch.select_nth_unstable_by(k, f64::total_cmp).1
        }
    }

    /// The statistic of `points`; `None` for no points.
    pub fn value(&self, points: &[[f64; 2]]) -> Option<f64> {
        (!points.is_empty()).then(|| self.value_with(points, &mut Vec::with_capacity(points.len())))
    }

    /// The statistic of `points` with its distribution-free 95 % interval; `None` for no points.
    pub fn estimate(&self, points: &[[f64; 2]]) -> Option<Estimate> {
        if points.is_empty() {
            return None;
        }
        if *self == ImpactStatistic::Ellipse95Area {
            return ellipse95_area(points, Z_975);
        }
        let mut v = Vec::with_capacity(points.len());
        self.offsets_into(points, &mut v);
        if self.is_share() { Some(share_estimate(v.iter().filter(|&&x| x > 0.5).count(), v.len())) } else { quantile_estimate(&mut v, 0.5) }
    }
}

/// A statistic's control-variate estimate from a run, beside its plain one.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ControlledStatistic {
    #[serde(flatten)]
    pub statistic: ImpactStatistic,
    /// The flown rockets, and the predictions of draws no rocket flew.
    pub n: usize,
    pub predictions: usize,
    /// T(f) − T(p) + T(q) (the plain value where `control_used` is false), with its 95 % interval.
    pub value: f64,
    pub ci95: [f64; 2],
    /// The flown rockets' own statistic and its distribution-free interval.
    pub plain: Estimate,
    /// False where the controlled interval would have been wider than the plain one.
    pub control_used: bool,
}

/// The controlled estimates of `statistics` of a run: its flown impacts `flown` (range, drift),
/// m, the linear predictions `predicted` of the same rockets (shifts from the ideal impact, in the
/// same order) and `unflown`, the predictions of draws no rocket flew. `seed` seeds the bootstrap.
/// Empty with fewer than [`MIN_CONTROLLED_SAMPLES`] rockets or no unflown predictions.
pub fn controlled_statistics(
    statistics: &[ImpactStatistic],
    flown: &[[f64; 2]],
    predicted: &[[f64; 2]],
    unflown: &[[f64; 2]],
    seed: u64,
) -> Vec<ControlledStatistic> {
    let n = flown.len();
    assert_eq!(n, predicted.len(), "one prediction per flown rocket");
    if n < MIN_CONTROLLED_SAMPLES || unflown.is_empty() || statistics.is_empty() {
        return Vec::new();
    }
    let mut scratch = Vec::with_capacity(unflown.len());
    let point: Vec<[f64; 3]> = statistics
        .iter()
        .map(|s| [s.value_with(flown, &mut scratch), s.value_with(predicted, &mut scratch), s.value_with(unflown, &mut scratch)])
        .collect();
    // Paired resamples, each from its own stream of `seed` (the same at any thread count): per
    // statistic, T(f*) − T(p*) and T(p*).
    let replicates: Vec<Vec<[f64; 2]>> = (0..BOOTSTRAP_RESAMPLES as u64)
        .into_par_iter()
        .map(|b| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            rng.set_stream(b);
            let (mut f_star, mut p_star) = (Vec::with_capacity(n), Vec::with_capacity(n));
            for _ in 0..n {
                let i = rng.random_range(0..n);
                f_star.push(flown[i]);
                p_star.push(predicted[i]);
            }
            let mut scratch = Vec::with_capacity(n);
            statistics
                .iter()
                .map(|s| {
                    let tp = s.value_with(&p_star, &mut scratch);
                    [s.value_with(&f_star, &mut scratch) - tp, tp]
                })
                .collect()
        })
        .collect();
    let mut sums = vec![[0.0f64; 4]; statistics.len()];
    for r in &replicates {
        for (acc, [d, tp]) in sums.iter_mut().zip(r) {
            *acc = [acc[0] + d, acc[1] + d * d, acc[2] + tp, acc[3] + tp * tp];
        }
    }
    let b = BOOTSTRAP_RESAMPLES as f64;
    let variance = |sum: f64, squares: f64| ((squares - sum * sum / b) / (b - 1.0)).max(0.0);
    statistics
        .iter()
        .zip(point)
        .zip(sums)
        .map(|((s, [tf, tp, tq]), acc)| {
            let plain = s.estimate(flown).expect("a run of rockets");
            let mut var_d = variance(acc[0], acc[1]);
            if s.is_share() {
                var_d = var_d.max(1.0 / (n * n) as f64);
            }
            let var = var_d + variance(acc[2], acc[3]) * n as f64 / unflown.len() as f64;
            let value = tf - tp + tq;
            let half = Z_975 * var.sqrt();
            let mut ci95 = [value - half, value + half];
            if s.is_share() {
                ci95 = [ci95[0].max(0.0), ci95[1].min(1.0)];
            } else {
                ci95[0] = ci95[0].max(0.0);
            }
            let control_used = ci95[1] - ci95[0] <= plain.ci95[1] - plain.ci95[0];
            let (value, ci95) = if control_used { (value, ci95) } else { (plain.value, plain.ci95) };
            ControlledStatistic { statistic: *s, n, predictions: unflown.len(), value, ci95, plain, control_used }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use rand_distr::{Distribution, StandardNormal, StudentT};

    use super::*;

    /// The statistics this module states.
    fn all() -> [ImpactStatistic; 6] {
        [
            ImpactStatistic::PeRange,
            ImpactStatistic::PeDeflection,
            ImpactStatistic::Cep,
            ImpactStatistic::Circle { radius_m: 40.0 },
            ImpactStatistic::Box { half_m: [50.0, 30.0], bias_m: [5.0, -3.0] },
            ImpactStatistic::Ellipse95Area,
        ]
    }

    /// A synthetic rocket: its prediction is linear in two normal draws and a tilt at a uniform
    /// angle; its impact adds a quadratic and a heavy-tailed term the prediction does not know of,
    /// scaled by `nonlinear` (0: the impact is its prediction).
    fn rocket(rng: &mut ChaCha8Rng, nonlinear: f64) -> ([f64; 2], [f64; 2]) {
        let t = StudentT::new(4.0).unwrap();
        let (a, b, z): (f64, f64, f64) = (StandardNormal.sample(rng), StandardNormal.sample(rng), StandardNormal.sample(rng));
        let phi = std::f64::consts::TAU * rng.random::<f64>();
        let p = [30.0 * a + 12.0 * z * phi.cos(), 18.0 * b + 12.0 * z * phi.sin()];
        let (e, h): (f64, f64) = (t.sample(rng), t.sample(rng));
        let f = [p[0] + nonlinear * (0.04 * a * a * 30.0 + 3.0 * e), p[1] + nonlinear * (0.03 * a * b * 18.0 + 2.0 * h)];
        (f, p)
    }

    /// The value is the plain estimate's, by selection instead of a sort, and is about the mean
    /// point: moving every point moves nothing.
    #[test]
    fn the_value_is_the_estimates_and_does_not_move_with_the_points() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let points: Vec<[f64; 2]> = (0..999).map(|_| rocket(&mut rng, 1.0).0).collect();
        let moved: Vec<[f64; 2]> = points.iter().map(|p| [p[0] + 1234.5, p[1] - 77.0]).collect();
        for s in all() {
            let v = s.value(&points).unwrap();
            assert_eq!(v, s.estimate(&points).unwrap().value, "{s:?}");
            assert!((v - s.value(&moved).unwrap()).abs() <= 1e-9 * v.abs().max(1.0), "{s:?}: {v} moved");
        }
        assert_eq!(ImpactStatistic::Cep.value(&[]), None);
    }

    /// The estimate is T(f) − T(p) + T(q) exactly, where the control narrows the interval; with no
    /// nonlinearity (the impact is its prediction) it is T(q) and its interval that of M rockets.
    #[test]
    fn the_estimate_is_the_flown_less_the_predicted_plus_the_unflown() {
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let (f, p): (Vec<_>, Vec<_>) = (0..1000).map(|_| rocket(&mut rng, 1.0)).unzip();
        let q: Vec<[f64; 2]> = (0..100_000).map(|_| rocket(&mut rng, 1.0).1).collect();
        for c in controlled_statistics(&all(), &f, &p, &q, 7) {
            let s = c.statistic;
            let expected = s.value(&f).unwrap() - s.value(&p).unwrap() + s.value(&q).unwrap();
            assert!(c.control_used, "{c:?}");
            assert!((c.value - expected).abs() < 1e-12, "{c:?}: {expected}");
            assert_eq!(c.plain, s.estimate(&f).unwrap());
            let (width, plain) = (c.ci95[1] - c.ci95[0], c.plain.ci95[1] - c.plain.ci95[0]);
            // A median's gain is first order in the part the prediction misses (it counts the
            // rockets whose impact and prediction straddle it), not second as a variance's.
            assert!(width < 0.85 * plain, "{s:?}: controlled ±{width} against plain ±{plain}");
        }
        let linear = controlled_statistics(&all(), &p, &p, &q, 7);
        for c in &linear {
            assert!((c.value - c.statistic.value(&q).unwrap()).abs() < 1e-12, "{c:?}");
        }
        // Too few rockets, or no unflown predictions: none.
        assert!(controlled_statistics(&all(), &f[..49], &p[..49], &q, 7).is_empty());
        assert!(controlled_statistics(&all(), &f, &p, &[], 7).is_empty());
    }

    /// Where the prediction knows nothing of the impact (an independent rocket's), the estimate is
    /// the plain one: never worse than plain.
    #[test]
    fn a_control_that_explains_nothing_gives_the_plain_estimate() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let f: Vec<[f64; 2]> = (0..1000).map(|_| rocket(&mut rng, 1.0).0).collect();
        let p: Vec<[f64; 2]> = (0..1000).map(|_| rocket(&mut rng, 1.0).1).collect();
        let q: Vec<[f64; 2]> = (0..20_000).map(|_| rocket(&mut rng, 1.0).1).collect();
        for c in controlled_statistics(&all(), &f, &p, &q, 7) {
            assert!(!c.control_used, "{c:?}");
            assert_eq!((c.value, c.ci95), (c.plain.value, c.plain.ci95));
        }
    }

    /// Coverage by simulation: over 400 runs of 1000 rockets, and 400 of 100 (a sized run's first
    /// check), with 20 000 unflown predictions each (all independent), the controlled 95 % interval
    /// of each statistic holds its truth (the statistic of 4 000 000 synthetic rockets' impacts,
    /// whose own error, about 0.07 % of a median, is small beside the intervals' 1–3 %) in at least
    /// 93 % of them, at the nonlinearity of the reference rocket's low quality (ρ about 0.99) and at
    /// a tenth of it (ρ about 0.9999, where a share's rockets seldom change sides). The intervals
    /// are conservative: measured 96.3–98.3 % at 1000 and 95.8–99.0 % at 100 (2026-12-25, this
    /// test as it is, 20 000 unflown predictions), since a bootstrap's variance of a difference of two medians of nearly
    /// the same rockets runs high (the medians move by whole order statistics), and a share's floor
    /// of one rocket in n holds its interval open where no rocket changed sides. The 95 % ellipse's
    /// area, a tail quantile, covers 97.3 % and 97.0 % at 1000, 98.3 % and 95.8 % at 100 (five
    /// rockets beyond its radius there). So the band is 93–99.5 %: a lower coverage fails, and so
    /// does an interval so wide that it always covers. 400 runs give a binomial sd of 1.1 % at 95 %.
    /// The runs take 20 000 unflown predictions, not the service's 200 000, for the test's time:
    /// the interval's second term carries their number.
    #[test]
    fn the_controlled_intervals_cover_at_95_percent() {
        let mut failures = Vec::new();
        for (nonlinear, n) in [(1.0, 1000), (0.1, 1000), (1.0, 100), (0.1, 100)] {
            let mut rng = ChaCha8Rng::seed_from_u64(26);
            let big: Vec<[f64; 2]> = (0..4_000_000).map(|_| rocket(&mut rng, nonlinear).0).collect();
            let truth: Vec<f64> = all().iter().map(|s| s.value(&big).unwrap()).collect();
            drop(big);
            let runs = 400u64;
            let mut covered = [0usize; 6];
            let mut used = [0usize; 6];
            for run in 0..runs {
                let (f, p): (Vec<_>, Vec<_>) = (0..n).map(|_| rocket(&mut rng, nonlinear)).unzip();
                let q: Vec<[f64; 2]> = (0..20_000).map(|_| rocket(&mut rng, nonlinear).1).collect();
                for (k, c) in controlled_statistics(&all(), &f, &p, &q, run).iter().enumerate() {
                    covered[k] += usize::from(c.ci95[0] <= truth[k] && truth[k] <= c.ci95[1]);
                    used[k] += usize::from(c.control_used);
                }
            }
            for (k, s) in all().iter().enumerate() {
                let rate = covered[k] as f64 / runs as f64;
                eprintln!("nonlinear {nonlinear}, n {n}, {s:?}: coverage {rate:.3}, control used in {} of {runs}", used[k]);
                if !(0.93..=0.995).contains(&rate) || (used[k] as u64) < runs * 9 / 10 {
                    failures.push(format!("nonlinear {nonlinear}, n {n}, {s:?}: coverage {rate}, control used in {} runs", used[k]));
                }
            }
        }
        assert!(failures.is_empty(), "{}", failures.join("\n"));
    }
}
