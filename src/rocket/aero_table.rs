//! Aerodynamic coefficients against Mach on one grid, for a single lookup per right-hand side.
//! Derived from the design once (it is part of [`super::Rocket`]); the flight only reads it.
//!
//! The design may give its drag law and its other coefficients on different Mach grids. Linear
//! interpolation of each column on the union of the grids is the same piecewise-linear function, so
//! merging them loses nothing and turns eight table searches into one.

use super::coefficient_tables::Aerodynamics;
use crate::math::interpolate;

/// Coefficients at one Mach number (reference area πd²/4, length d).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct AeroCoefficients {
    /// Zero-yaw drag Cx0 = i · cx_law, with the form factor applied.
    pub cx0: f64,
    pub cn_alpha_per_rad: f64,
    pub cm_alpha_per_rad: f64,
    pub cmq: f64,
    pub cm_alpha_dot: f64,
    pub clp: f64,
    /// Fin-cant roll moment C_l0 = C_lδ · cant.
    pub cl0: f64,
    pub cn_delta_warhead_per_rad: f64,
    /// Roll moment per radian of fin cant, C_lδ (for a rocket whose cant is off the design's).
    pub cl_delta_per_rad: f64,
}

const COLUMNS: usize = 9;

/// One interval of the merged table, with what its interpolation needs: the flight reads a cell a
/// few million times per Monte Carlo batch, so the differences it would form at each lookup are
/// formed once here. They are the same subtractions of the same numbers, so every coefficient is the
/// same to the bit as interpolating between the two rows.
#[derive(Debug, Clone, PartialEq)]
struct Interval {
    /// The Mach number at its start.
    mach: f64,
    /// The next Mach number less this one.
    width: f64,
    /// The coefficients at its start.
    start: [f64; COLUMNS],
    /// The coefficients at its end less those at its start.
    rise: [f64; COLUMNS],
}

/// The merged table.
#[derive(Debug, Clone, PartialEq)]
pub struct AeroTable {
    mach: Vec<f64>,
    rows: Vec<[f64; COLUMNS]>,
    /// `rows[i]` to `rows[i + 1]`.
    intervals: Vec<Interval>,
    /// 1/spacing when `mach` is a uniform grid, so that a lookup is an index computation rather than
    /// a binary search (whose mispredicted branches made the lookup an eighth of the right-hand side).
    uniform_inv_step: Option<f64>,
    /// The design's own table points, where the interpolated coefficients have kinks.
    kinks_mach: Vec<f64>,
}

/// Most rows a uniform resampling may have.
const MAX_UNIFORM_ROWS: usize = 4096;

/// A uniform grid through every point of `knots` (sorted, distinct), if one of at most
/// [`MAX_UNIFORM_ROWS`] points exists with the smallest gap as its spacing.
fn uniform_grid(knots: &[f64]) -> Option<Vec<f64>> {
    let step = knots.windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min);
    let span = knots[knots.len() - 1] - knots[0];
    let cells = (span / step).round();
    if !(cells.is_finite() && cells >= 1.0 && cells < MAX_UNIFORM_ROWS as f64) {
        return None;
    }
    let on_grid = |x: f64| {
        let u = (x - knots[0]) / step;
        (u - u.round()).abs() < 1e-9
    };
    if !knots.iter().all(|&x| on_grid(x)) {
        return None;
    }
    let step = span / cells;
    Some((0..=cells as usize).map(|i| knots[0] + i as f64 * step).collect())
}

impl AeroTable {
    /// Merges a validated design's tables.
    pub fn new(a: &Aerodynamics) -> Self {
        let mut mach: Vec<f64> = a.mach.iter().chain(&a.drag_law.mach).copied().collect();
        mach.sort_by(f64::total_cmp);
        mach.dedup();
        let kinks_mach = mach.clone();
        // Resampling a piecewise-linear column on a finer grid through all its knots is exact.
        let uniform = uniform_grid(&mach);
        let uniform_inv_step = uniform.as_ref().map(|g| 1.0 / (g[1] - g[0]));
        if let Some(grid) = uniform {
            mach = grid;
        }
        let cant_rad = a.fin_cant_deg.to_radians();
        let rows = mach
            .iter()
            .map(|&m| {
                let at = |col: &[f64]| interpolate(&a.mach, col, m);
                [
                    a.drag_form_factor * interpolate(&a.drag_law.mach, &a.drag_law.cx, m),
                    at(&a.cn_alpha_per_rad),
                    at(&a.cm_alpha_per_rad),
                    at(&a.cmq),
                    at(&a.cm_alpha_dot),
                    at(&a.clp),
                    at(&a.cl_delta_per_rad) * cant_rad,
                    at(&a.cn_delta_warhead_per_rad),
                    at(&a.cl_delta_per_rad),
                ]
            })
            .collect::<Vec<_>>();
        let intervals = (0..mach.len().saturating_sub(1))
            .map(|i| Interval {
                mach: mach[i],
                width: mach[i + 1] - mach[i],
                start: rows[i],
                rise: std::array::from_fn(|k| rows[i + 1][k] - rows[i][k]),
            })
            .collect();
        Self { mach, rows, intervals, uniform_inv_step, kinks_mach }
    }

    /// The Mach numbers where some coefficient's slope may change (every point of the design's
    /// tables, sorted): the flight ends integration segments where it crosses them.
    pub fn kinks_mach(&self) -> &[f64] {
        &self.kinks_mach
    }

    /// All coefficients at Mach `mach`. Inlined into the right-hand side, which reads it at every
    /// evaluation, so that the coefficients are not returned through memory.
    #[inline(always)]
    pub fn at(&self, mach: f64) -> AeroCoefficients {
        let n = self.mach.len();
        let row = if mach <= self.mach[0] {
            self.rows[0]
        } else if mach >= self.mach[n - 1] {
            self.rows[n - 1]
        } else {
            let i = match self.uniform_inv_step {
                Some(inv) => (((mach - self.mach[0]) * inv) as usize).min(n - 2),
                None => self.mach.partition_point(|&v| v <= mach) - 1,
            };
            let cell = &self.intervals[i];
            let w = (mach - cell.mach) / cell.width;
            std::array::from_fn(|k| cell.start[k] + w * cell.rise[k])
        };
        AeroCoefficients {
            cx0: row[0],
            cn_alpha_per_rad: row[1],
            cm_alpha_per_rad: row[2],
            cmq: row[3],
            cm_alpha_dot: row[4],
            clp: row[5],
            cl0: row[6],
            cn_delta_warhead_per_rad: row[7],
            cl_delta_per_rad: row[8],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rocket::reference_design;

    #[test]
    fn merged_table_equals_separate_interpolation() {
        let a = reference_design().aerodynamics.tables().unwrap().clone();
        let table = AeroTable::new(&a);
        assert!(table.uniform_inv_step.is_some(), "the reference grid is uniform in steps of 0.1");
        let mut irregular = a.clone();
        irregular.mach[1] = 0.83;
        check_against_columns(&irregular);
        check_against_columns(&a);
    }

    fn check_against_columns(a: &Aerodynamics) {
        let table = AeroTable::new(a);
        for k in 0..400 {
            let m = k as f64 * 0.01;
            let c = table.at(m);
            let cx = a.drag_form_factor * interpolate(&a.drag_law.mach, &a.drag_law.cx, m);
            assert!((c.cx0 - cx).abs() < 1e-14, "cx0 at M {m}");
            assert!((c.cm_alpha_per_rad - interpolate(&a.mach, &a.cm_alpha_per_rad, m)).abs() < 1e-12);
            assert!((c.clp - interpolate(&a.mach, &a.clp, m)).abs() < 1e-13);
        }
    }

    #[test]
    fn an_interval_gives_the_two_rows_interpolation_to_the_bit() {
        let a = reference_design().aerodynamics.tables().unwrap().clone();
        let mut irregular = a.clone();
        irregular.mach[1] = 0.83;
        for table in [AeroTable::new(&a), AeroTable::new(&irregular)] {
            for k in 0..4000 {
                let m = k as f64 * 0.001 + 1e-4;
                let got = table.at(m);
                let n = table.mach.len();
                let row = if m <= table.mach[0] {
                    table.rows[0]
                } else if m >= table.mach[n - 1] {
                    table.rows[n - 1]
                } else {
                    let i = table.mach.partition_point(|&v| v <= m) - 1;
                    let w = (m - table.mach[i]) / (table.mach[i + 1] - table.mach[i]);
                    let (lo, hi) = (&table.rows[i], &table.rows[i + 1]);
                    std::array::from_fn(|c| lo[c] + w * (hi[c] - lo[c]))
                };
                let bits = [
                    got.cx0,
                    got.cn_alpha_per_rad,
                    got.cm_alpha_per_rad,
                    got.cmq,
                    got.cm_alpha_dot,
                    got.clp,
                    got.cl0,
                    got.cn_delta_warhead_per_rad,
                    got.cl_delta_per_rad,
                ]
                .map(f64::to_bits);
                assert_eq!(bits, row.map(f64::to_bits), "M {m}");
            }
        }
    }

    #[test]
    fn uniform_grid_only_when_every_knot_is_on_it() {
        assert_eq!(uniform_grid(&[0.0, 0.4, 0.6]).unwrap().len(), 4);
        assert!(uniform_grid(&[0.0, 0.4, 0.65]).is_none());
    }
}
