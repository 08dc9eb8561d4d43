//! Mass properties of rigid parts: mass, centre of gravity and inertia tensor, with the
//! parallel-axis theorem and rotation of a part about a pivot (paper eq. (17)).
//!
//! Frame: all vectors and tensors are in G-CS axes (x forward along the chamber axis, y and z fixed to
//! the fins), with the origin at the nose tip, so a point at station `s` metres aft of the nose on the
//! axis is `(-s, 0, 0)`. Tensors are about the part's own centre of gravity unless a name says
//! otherwise, with products of inertia in the tensor convention (`I_xy = -∫ x y dm`).

use nalgebra::{Matrix3, Vector3};

/// Mass, centre of gravity and inertia tensor of a rigid body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassProperties {
    pub mass_kg: f64,
    /// Centre of gravity, m, from the nose tip in G-CS axes.
    pub cg_m: Vector3<f64>,
    /// Inertia tensor about `cg_m`, kg·m², G-CS axes.
    pub inertia_kg_m2: Matrix3<f64>,
}

/// The parallel-axis term `m (|d|² E − d dᵀ)`: add it to a tensor about the centre of gravity to get
/// the tensor about a point displaced by `d` from it (paper eq. (17), the `ρ̃ ρ̃ m` term with the sign
/// of the tensor convention).
pub fn parallel_axis_kg_m2(mass_kg: f64, d_m: &Vector3<f64>) -> Matrix3<f64> {
    (Matrix3::identity() * d_m.norm_squared() - d_m * d_m.transpose()) * mass_kg
}

impl MassProperties {
    pub fn zero() -> Self {
        Self { mass_kg: 0.0, cg_m: Vector3::zeros(), inertia_kg_m2: Matrix3::zeros() }
    }

    /// The inertia tensor about `point_m` instead of the centre of gravity.
    pub fn inertia_about_kg_m2(&self, point_m: &Vector3<f64>) -> Matrix3<f64> {
        self.inertia_kg_m2 + parallel_axis_kg_m2(self.mass_kg, &(self.cg_m - point_m))
    }

    /// The same body moved rigidly by `offset_m`.
    pub fn translated(&self, offset_m: &Vector3<f64>) -> Self {
        Self { cg_m: self.cg_m + offset_m, ..*self }
    }

    /// The same body with its density scaled by `factor` (mass and tensor scale, the centre stays).
    pub fn scaled(&self, factor: f64) -> Self {
        Self { mass_kg: self.mass_kg * factor, cg_m: self.cg_m, inertia_kg_m2: self.inertia_kg_m2 * factor }
    }

    /// The body rotated rigidly by `rotation` about `pivot_m`: the centre moves to
    /// `pivot + R (cg − pivot)` and the tensor becomes `R I Rᵀ` (paper eq. (17), `L_GP I L_PG`).
    pub fn rotated_about(&self, pivot_m: &Vector3<f64>, rotation: &Matrix3<f64>) -> Self {
        Self {
            mass_kg: self.mass_kg,
            cg_m: pivot_m + rotation * (self.cg_m - pivot_m),
            inertia_kg_m2: rotation * self.inertia_kg_m2 * rotation.transpose(),
        }
    }

    /// Several bodies as one: total mass, mass-weighted centre, and each tensor moved to the common
    /// centre by the parallel-axis theorem. A body may have a negative mass (material taken away,
    /// as a bore's, see `super::fill`); the sum must not be zero unless every body is, or it has
    /// no centre (then the result is [`Self::zero`]).
    pub fn combine<'a>(parts: impl IntoIterator<Item = &'a MassProperties> + Clone) -> Self {
        let mass_kg: f64 = parts.clone().into_iter().map(|p| p.mass_kg).sum();
        if mass_kg == 0.0 {
            return Self::zero();
        }
        let cg_m = parts.clone().into_iter().map(|p| p.cg_m * p.mass_kg).sum::<Vector3<f64>>() / mass_kg;
        let inertia_kg_m2 = parts.into_iter().map(|p| p.inertia_about_kg_m2(&cg_m)).sum();
        Self { mass_kg, cg_m, inertia_kg_m2 }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rod(mass_kg: f64, length_m: f64, cg_x_m: f64) -> MassProperties {
        // Thin rod along x: I_yy = I_zz = m L²/12 about its centre.
        let i = mass_kg * length_m * length_m / 12.0;
        MassProperties { mass_kg, cg_m: Vector3::new(cg_x_m, 0.0, 0.0), inertia_kg_m2: Matrix3::from_diagonal(&Vector3::new(0.0, i, i)) }
    }

    #[test]
    fn parallel_axis_matches_rod_about_its_end() {
        // Closed form: a thin rod about its end has I = m L²/3.
        let r = rod(2.0, 3.0, -1.5);
        let about_end = r.inertia_about_kg_m2(&Vector3::zeros());
        assert!((about_end[(1, 1)] - 2.0 * 9.0 / 3.0).abs() < 1e-12);
        assert!((about_end[(2, 2)] - 6.0).abs() < 1e-12);
        assert_eq!(about_end[(0, 0)], 0.0);
    }

    #[test]
    fn two_halves_combine_into_the_whole() {
        let whole = rod(2.0, 2.0, -1.0);
        let front = rod(1.0, 1.0, -0.5);
        let aft = rod(1.0, 1.0, -1.5);
        let sum = MassProperties::combine([&front, &aft]);
        assert!((sum.mass_kg - whole.mass_kg).abs() < 1e-15);
        assert!((sum.cg_m - whole.cg_m).norm() < 1e-15);
        assert!((sum.inertia_kg_m2 - whole.inertia_kg_m2).norm() < 1e-14);
    }

    #[test]
    fn off_axis_mass_creates_products_of_inertia() {
        // A point mass m at (x, y, 0) about the origin: I_xy = -m x y.
        let p = MassProperties { mass_kg: 3.0, cg_m: Vector3::new(2.0, 0.5, 0.0), inertia_kg_m2: Matrix3::zeros() };
        let i = p.inertia_about_kg_m2(&Vector3::zeros());
        assert!((i[(0, 1)] + 3.0 * 2.0 * 0.5).abs() < 1e-12);
        assert!((i[(0, 1)] - i[(1, 0)]).abs() < 1e-15);
        assert!((i[(2, 2)] - 3.0 * (4.0 + 0.25)).abs() < 1e-12);
    }
}
