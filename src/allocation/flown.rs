//! A requirement sheet read off flown rockets: the confirming Monte Carlo run's value of each
//! requirement in the condition it flew, with a 95 % interval, beside the model's (issue 26, item
//! 6). The estimates are those the model's own cells use ([`super::requirements`]), taken on the
//! impacts instead of the model's draws, so the two are the same statistic of two samples:
//! - σ and both areas: the run's summary (Bonett's interval of σ; the areas' log intervals);
//! - PE: the median of |x − x̄| in that axis (half the central 50 % for a symmetric spread, 0.6745 σ
//!   when normal); CEP: the median distance from the mean point of impact; a box or a disk: the
//!   share of impacts inside (about the mean point, moved by the box's stated bias, as the model
//!   puts it). Each is an [`ImpactStatistic`](crate::dispersion::stats::impact::ImpactStatistic),
//!   with the distribution-free interval of a median or the Clopper–Pearson interval of a share;
//!   so is the 95 % ellipse, whose plain value is the summary's.
//!
//! A run flown with these statistics named (a sheet's confirming run) also carries their
//! control-variate estimates, the flown statistic corrected by the same rockets' linear
//! predictions ([`crate::dispersion::stats::impact`]); the cell states it beside the plain one
//! and is judged on it, as an area goal's verdict is on its controlled area.
//!
//! Where the model's value lies outside the interval judged, the cell says so (`model_differs`):
//! the surface's model and the rockets disagree by more than the run's sampling error.

use serde::{Deserialize, Serialize};

use super::goal::AreaKind;
use super::requirements::{Cell, Requirement, RequirementKind};
use crate::dispersion::Dispersion;
use crate::dispersion::stats::Z_975;
use crate::dispersion::stats::empirical::Estimate;
use crate::dispersion::stats::impact::ControlledStatistic;

/// One requirement in the flown condition.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FlownCell {
    pub requirement: usize,
    pub kind: RequirementKind,
    pub condition: String,
    pub unit: String,
    /// The limit as written (m², m, or the least probability); none for a budget's measure.
    pub limit: Option<f64>,
    /// The run's value and its 95 % interval, plain: the flown rockets' own statistic.
    pub flown: f64,
    pub flown_ci95: [f64; 2],
    /// The run's control-variate estimate and its 95 % interval, where the run has one (a PE, the
    /// CEP, a disk, a box or the 95 % ellipse: [`crate::dispersion::stats::impact`]); `meets` and
    /// `model_differs` are then judged on it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub controlled: Option<Estimate>,
    /// Whether the run's value meets the limit (none without one).
    pub meets: Option<bool>,
    /// The model's value in this cell, as the solution predicted it.
    pub model: f64,
    /// The model's value lies outside the run's interval.
    pub model_differs: bool,
}

/// The flown values of the model's `cells` of one condition, from the run's summary `d`, its
/// impacts `(range, drift)`, m, and the controlled estimates of its impact statistics
/// (`controlled`, from the run's result; none for a run stored before them). `None` for a cell
/// whose estimate needs the impacts when there are none (dropped by the retention policy): σ and
/// the areas come from the summary alone, and so does a controlled statistic.
pub fn flown_cells(
    requirements: &[Requirement],
    cells: &[&Cell],
    d: &Dispersion,
    impacts: &[[f64; 2]],
    controlled: &[ControlledStatistic],
) -> Vec<FlownCell> {
    let area = |kind: AreaKind| Estimate { value: kind.of(d), ci95: kind.bounds_of(d, Z_975) };
    cells
        .iter()
        .filter_map(|cell| {
            let r = &requirements[cell.requirement];
            let statistic = r.impact_statistic();
            let control = statistic.and_then(|s| controlled.iter().find(|c| c.statistic == s));
            let e = match (r.kind, statistic) {
                (RequirementKind::PaperArea, _) => Some(area(AreaKind::Paper)),
                (RequirementKind::Ellipse95Area, _) => Some(area(AreaKind::Ellipse95)),
                (RequirementKind::SdRange, _) => Some(Estimate { value: d.range.sd_m, ci95: d.range.sd_ci95_m }),
                (RequirementKind::SdDeflection, _) => Some(Estimate { value: d.drift.sd_m, ci95: d.drift.sd_ci95_m }),
                (_, Some(s)) => s.estimate(impacts).or(control.map(|c| c.plain)),
                (_, None) => None,
            }?;
            // Judged on the controlled estimate where there is one, as an area goal's verdict is.
            let judged = control.map_or(e, |c| Estimate { value: c.value, ci95: c.ci95 });
            let meets = cell.limit.map(|l| if r.kind.is_probability() { judged.value >= l } else { judged.value <= l });
            Some(FlownCell {
                requirement: cell.requirement,
                kind: r.kind,
                condition: cell.condition.clone(),
                unit: cell.unit.clone(),
                limit: cell.limit,
                flown: e.value,
                flown_ci95: e.ci95,
                controlled: control.map(|c| Estimate { value: c.value, ci95: c.ci95 }),
                meets,
                model: cell.predicted,
                model_differs: !(judged.ci95[0] <= cell.predicted && cell.predicted <= judged.ci95[1]),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use rand::SeedableRng;
    use rand_distr::{Distribution, StandardNormal, StudentT};

    use super::*;
    use crate::dispersion::stats::empirical::quantile_estimate;
    use crate::dispersion::stats::normal2d::{PE_PER_SD, cep};

    fn cell(requirement: usize, kind: RequirementKind, predicted: f64, limit: Option<f64>) -> Cell {
        Cell {
            requirement,
            kind,
            condition: "c".into(),
            unit: kind.unit().into(),
            limit,
            predicted,
            predicted_ci95: [predicted; 2],
            optimised_value: predicted,
            shape_factor: 1.0,
            margin: None,
            ratio: 0.0,
            binds: false,
        }
    }

    /// Coverage of the flown PE, CEP and box intervals by simulation, for normal impacts and for
    /// heavy-tailed ones (Student's t with 4 degrees of freedom, scaled): each interval holds the
    /// true value in about 95 % of 2000 runs of 1000 rockets. The true values of the t case are a
    /// 2 000 000-point sample's (their own error, about 0.1 %, is far inside the intervals' width).
    /// A run of 2000 has a binomial sd of 0.5 %: 93 %–97.5 % is about four of them either side.
    #[test]
    fn the_flown_intervals_cover_at_95_percent() {
        let (sr, sd) = (40.0, 25.0);
        let mut rng = rand::rngs::StdRng::seed_from_u64(26);
        let t4 = StudentT::new(4.0).unwrap();
        let box_req =
            Requirement { length_m: Some(100.0), width_m: Some(60.0), min_probability: Some(0.9), ..Requirement::of(RequirementKind::Box) };
        let reqs = [Requirement::of(RequirementKind::PeRange), Requirement::of(RequirementKind::Cep), box_req];
        for heavy in [false, true] {
            let draw = |rng: &mut rand::rngs::StdRng| -> [f64; 2] {
                if heavy {
                    [sr * t4.sample(rng), sd * t4.sample(rng)]
                } else {
                    let (a, b): (f64, f64) = (StandardNormal.sample(rng), StandardNormal.sample(rng));
                    [sr * a, sd * b]
                }
            };
            let truth: [f64; 3] = if heavy {
                let big: Vec<[f64; 2]> = (0..2_000_000).map(|_| draw(&mut rng)).collect();
                let mut pe: Vec<f64> = big.iter().map(|p| p[0].abs()).collect();
                let mut c: Vec<f64> = big.iter().map(|p| p[0].hypot(p[1])).collect();
                let inside = big.iter().filter(|p| p[0].abs() <= 50.0 && p[1].abs() <= 30.0).count();
                [
                    quantile_estimate(&mut pe, 0.5).unwrap().value,
                    quantile_estimate(&mut c, 0.5).unwrap().value,
                    inside as f64 / big.len() as f64,
                ]
            } else {
                let axis = |h: f64, s: f64| crate::dispersion::stats::normal2d::axis_probability(h, 0.0, s);
                [PE_PER_SD * sr, cep(sr, sd), axis(50.0, sr) * axis(30.0, sd)]
            };
            let cells = [
                cell(0, RequirementKind::PeRange, 0.0, None),
                cell(1, RequirementKind::Cep, 0.0, None),
                cell(2, RequirementKind::Box, 0.0, None),
            ];
            let refs: Vec<&Cell> = cells.iter().collect();
            let d = summary();
            let mut covered = [0usize; 3];
            let runs = 2000;
            for _ in 0..runs {
                let impacts: Vec<[f64; 2]> = (0..1000).map(|_| draw(&mut rng)).collect();
                for (k, f) in flown_cells(&reqs, &refs, &d, &impacts, &[]).iter().enumerate() {
                    if f.flown_ci95[0] <= truth[k] && truth[k] <= f.flown_ci95[1] {
                        covered[k] += 1;
                    }
                }
            }
            for (k, c) in covered.iter().enumerate() {
                let rate = *c as f64 / runs as f64;
                assert!((0.93..=0.975).contains(&rate), "heavy {heavy}, {:?}: coverage {rate}", reqs[k].kind);
            }
        }
    }

    /// A summary for the cells that need none (σ and the areas are not in this test).
    fn summary() -> Dispersion {
        let range: Vec<f64> = (0..20).map(f64::from).collect();
        let drift: Vec<f64> = (0..20).map(|i| f64::from(i * 7 % 20)).collect();
        crate::dispersion::stats::dispersion(&range, &drift).unwrap()
    }

    #[test]
    fn a_model_outside_the_flown_interval_is_flagged_and_limits_are_judged() {
        let impacts: Vec<[f64; 2]> =
            (0..1000).map(|i| [((i * 37) % 1000) as f64 - 499.5, ((i * 91) % 1000) as f64 * 0.5 - 249.75]).collect();
        let d = summary();
        let reqs = [Requirement { max: Some(300.0), ..Requirement::of(RequirementKind::PeRange) }];
        // |x − x̄| is uniform on [0, 500]: its median is 250.
        let near = cell(0, RequirementKind::PeRange, 252.0, Some(300.0));
        let far = cell(0, RequirementKind::PeRange, 200.0, Some(240.0));
        let out = flown_cells(&reqs, &[&near, &far], &d, &impacts, &[]);
        assert!((out[0].flown - 250.0).abs() < 1.0, "{:?}", out[0]);
        assert_eq!((out[0].model_differs, out[0].meets), (false, Some(true)));
        assert_eq!((out[1].model_differs, out[1].meets), (true, Some(false)));
        // Without impacts only what the summary carries is read.
        let sd = cell(0, RequirementKind::SdRange, 5.0, None);
        let reqs = [Requirement::of(RequirementKind::SdRange)];
        assert_eq!(flown_cells(&reqs, &[&sd], &d, &[], &[]).len(), 1);
        let reqs = [Requirement::of(RequirementKind::Cep)];
        assert!(flown_cells(&reqs, &[&cell(0, RequirementKind::Cep, 5.0, None)], &d, &[], &[]).is_empty());
    }
}
