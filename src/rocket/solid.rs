//! Parametric solids and their mass properties at unit density.
//!
//! Each solid lies along the body axis with its front face at the local origin and extends aft, so a
//! solid of length `L` occupies `x ∈ [−L, 0]` in G-CS axes (see [`super::inertia`]). The
//! axisymmetric solids are one family, the hollow conical frustum (a cylinder has equal end radii, a
//! solid one zero inner radii, a cone a zero front radius); its integrals are polynomials of degree 4
//! in the axial coordinate and are evaluated exactly by 3-point Gauss–Legendre quadrature.

use nalgebra::{Matrix3, Vector3};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::inertia::MassProperties;

/// A parametric solid. Lengths in metres; radii are measured from the body axis. The solid's front
/// face is at its part's `station_m`, and it extends aft.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Solid {
    /// A solid (`inner_radius_m = 0`) or hollow circular cylinder.
    Cylinder {
        /// Length along the axis, m.
        length_m: f64,
        /// Outer radius, m.
        outer_radius_m: f64,
        /// Radius of the bore, m (0: solid).
        #[serde(default)]
        inner_radius_m: f64,
    },
    /// A solid or hollow cone or conical frustum; radii at the front and aft faces.
    Cone {
        /// Length along the axis, m.
        length_m: f64,
        /// Outer radius at the front face, m (0: a pointed cone).
        front_radius_m: f64,
        /// Outer radius at the aft face, m.
        aft_radius_m: f64,
        /// Bore radius at the front face, m (0: solid).
        #[serde(default)]
        front_inner_radius_m: f64,
        /// Bore radius at the aft face, m (0: solid).
        #[serde(default)]
        aft_inner_radius_m: f64,
    },
    /// A thin-walled cylindrical or conical shell: outer radii at the faces, radial wall thickness.
    Shell {
        /// Length along the axis, m.
        length_m: f64,
        /// Outer radius at the front face, m.
        front_radius_m: f64,
        /// Outer radius at the aft face, m.
        aft_radius_m: f64,
        /// Radial thickness of the wall, m.
        wall_thickness_m: f64,
    },
    /// `count` flat rectangular fins, evenly spaced in roll from the +y_G axis, each spanning
    /// radially from `root_radius_m` to `root_radius_m + span_m`, with chord `chord_m` along the axis.
    Fins {
        /// Number of fins.
        count: u32,
        /// Radial span of one fin from its root, m.
        span_m: f64,
        /// Chord along the axis, m.
        chord_m: f64,
        /// Thickness of one fin, m.
        thickness_m: f64,
        /// Radius at which the fins' roots sit (the body's outer radius there), m.
        root_radius_m: f64,
    },
}

/// Radii of a hollow frustum: outer and inner at the front and aft faces.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Frustum {
    pub length_m: f64,
    pub outer: (f64, f64),
    pub inner: (f64, f64),
}

/// Gauss–Legendre nodes and weights on [0, 1], exact for polynomials of degree ≤ 5.
const GAUSS3: [(f64, f64); 3] = [(0.112_701_665_379_258_31, 5.0 / 18.0), (0.5, 8.0 / 18.0), (0.887_298_334_620_741_7, 5.0 / 18.0)];

impl Frustum {
    /// The outer radius at `t` of the length aft of the front face (0 front, 1 aft), m.
    pub fn outer_at(&self, t: f64) -> f64 {
        self.outer.0 + (self.outer.1 - self.outer.0) * t
    }

    /// The inner radius at `t` of the length aft of the front face, m.
    pub fn inner_at(&self, t: f64) -> f64 {
        self.inner.0 + (self.inner.1 - self.inner.0) * t
    }

    fn unit_density(&self) -> MassProperties {
        use std::f64::consts::PI;
        let l = self.length_m;
        let (mut vol, mut first, mut axial, mut transverse_face) = (0.0, 0.0, 0.0, 0.0);
        for (node, weight) in GAUSS3 {
            let xi = node * l; // distance aft of the front face
            let ro = self.outer.0 + (self.outer.1 - self.outer.0) * node;
            let ri = self.inner.0 + (self.inner.1 - self.inner.0) * node;
            let area = PI * (ro * ro - ri * ri);
            let r4 = PI * (ro.powi(4) - ri.powi(4));
            let w = weight * l;
            vol += w * area;
            first += w * xi * area;
            axial += w * r4 / 2.0;
            // A thin disc about a diameter: r⁴π/4; moved to the front face plane: + ξ² dA.
            transverse_face += w * (r4 / 4.0 + xi * xi * area);
        }
        if vol <= 0.0 {
            return MassProperties::zero();
        }
        let xi_c = first / vol;
        let transverse = transverse_face - vol * xi_c * xi_c;
        MassProperties {
            mass_kg: vol,
            cg_m: Vector3::new(-xi_c, 0.0, 0.0),
            inertia_kg_m2: Matrix3::from_diagonal(&Vector3::new(axial, transverse, transverse)),
        }
    }
}

impl Solid {
    /// Axial length, m.
    pub fn length_m(&self) -> f64 {
        match *self {
            Solid::Cylinder { length_m, .. } | Solid::Cone { length_m, .. } | Solid::Shell { length_m, .. } => length_m,
            Solid::Fins { chord_m, .. } => chord_m,
        }
    }

    /// Largest radius from the axis, m.
    pub fn max_radius_m(&self) -> f64 {
        match *self {
            Solid::Cylinder { outer_radius_m, .. } => outer_radius_m,
            Solid::Cone { front_radius_m, aft_radius_m, .. } | Solid::Shell { front_radius_m, aft_radius_m, .. } => {
                front_radius_m.max(aft_radius_m)
            }
            Solid::Fins { span_m, root_radius_m, .. } => root_radius_m + span_m,
        }
    }

    /// The solid as a hollow frustum; `None` for fins, the one solid not of revolution.
    pub(super) fn frustum(&self) -> Option<Frustum> {
        match *self {
            Solid::Cylinder { length_m, outer_radius_m, inner_radius_m } => {
                Some(Frustum { length_m, outer: (outer_radius_m, outer_radius_m), inner: (inner_radius_m, inner_radius_m) })
            }
            Solid::Cone { length_m, front_radius_m, aft_radius_m, front_inner_radius_m, aft_inner_radius_m } => {
                Some(Frustum { length_m, outer: (front_radius_m, aft_radius_m), inner: (front_inner_radius_m, aft_inner_radius_m) })
            }
            Solid::Shell { length_m, front_radius_m, aft_radius_m, wall_thickness_m } => Some(Frustum {
                length_m,
                outer: (front_radius_m, aft_radius_m),
                inner: (front_radius_m - wall_thickness_m, aft_radius_m - wall_thickness_m),
            }),
            Solid::Fins { .. } => None,
        }
    }

    /// Checks the dimensions; the message names the rule that failed.
    pub fn validate(&self) -> Result<(), String> {
        let positive = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(format!("{name} must be a finite number > 0 (got {})", crate::error::Shown(v)))
            }
        };
        let non_negative = |name: &str, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(format!("{name} must be a finite number >= 0 (got {})", crate::error::Shown(v)))
            }
        };
        match *self {
            Solid::Cylinder { length_m, outer_radius_m, inner_radius_m } => {
                positive("length_m", length_m)?;
                positive("outer_radius_m", outer_radius_m)?;
                non_negative("inner_radius_m", inner_radius_m)?;
                if inner_radius_m >= outer_radius_m {
                    return Err(format!("inner_radius_m ({inner_radius_m}) must be smaller than outer_radius_m ({outer_radius_m})"));
                }
            }
            Solid::Cone { length_m, front_radius_m, aft_radius_m, front_inner_radius_m, aft_inner_radius_m } => {
                positive("length_m", length_m)?;
                non_negative("front_radius_m", front_radius_m)?;
                non_negative("aft_radius_m", aft_radius_m)?;
                non_negative("front_inner_radius_m", front_inner_radius_m)?;
                non_negative("aft_inner_radius_m", aft_inner_radius_m)?;
                if front_radius_m + aft_radius_m <= 0.0 {
                    return Err("front_radius_m and aft_radius_m cannot both be 0".into());
                }
                if front_inner_radius_m > front_radius_m || aft_inner_radius_m > aft_radius_m {
                    return Err("inner radii must not exceed the outer radii at the same face".into());
                }
            }
            Solid::Shell { length_m, front_radius_m, aft_radius_m, wall_thickness_m } => {
                positive("length_m", length_m)?;
                positive("front_radius_m", front_radius_m)?;
                positive("aft_radius_m", aft_radius_m)?;
                positive("wall_thickness_m", wall_thickness_m)?;
                if wall_thickness_m > front_radius_m.min(aft_radius_m) {
                    return Err(format!("wall_thickness_m ({wall_thickness_m}) must not exceed the smaller face radius"));
                }
            }
            Solid::Fins { count, span_m, chord_m, thickness_m, root_radius_m } => {
                if count == 0 {
                    return Err("count must be at least 1".into());
                }
                positive("span_m", span_m)?;
                positive("chord_m", chord_m)?;
                positive("thickness_m", thickness_m)?;
                non_negative("root_radius_m", root_radius_m)?;
            }
        }
        Ok(())
    }

    /// Volume, m³ (the mass at unit density).
    pub fn volume_m3(&self) -> f64 {
        self.unit_density().mass_kg
    }

    /// Mass properties at a density of 1 kg/m³, front face at the origin.
    pub fn unit_density(&self) -> MassProperties {
        if let Some(f) = self.frustum() {
            return f.unit_density();
        }
        let Solid::Fins { count, span_m, chord_m, thickness_m, root_radius_m } = *self else {
            unreachable!("every non-fin solid is a frustum")
        };
        let vol = span_m * chord_m * thickness_m;
        // One plate about its own centre, axes (x, radial, tangential).
        let own = Matrix3::from_diagonal(&Vector3::new(
            vol * (span_m * span_m + thickness_m * thickness_m) / 12.0,
            vol * (chord_m * chord_m + thickness_m * thickness_m) / 12.0,
            vol * (chord_m * chord_m + span_m * span_m) / 12.0,
        ));
        let fins: Vec<MassProperties> = (0..count)
            .map(|k| {
                let roll = std::f64::consts::TAU * k as f64 / count as f64;
                let (s, c) = roll.sin_cos();
                let radial = Vector3::new(0.0, c, s);
                let rotation = Matrix3::from_columns(&[Vector3::x(), radial, Vector3::new(0.0, -s, c)]);
                MassProperties {
                    mass_kg: vol,
                    cg_m: Vector3::new(-chord_m / 2.0, 0.0, 0.0) + radial * (root_radius_m + span_m / 2.0),
                    inertia_kg_m2: rotation * own * rotation.transpose(),
                }
            })
            .collect();
        MassProperties::combine(&fins)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Rotation3;

    const TOL: f64 = 1e-12; // the quadrature is exact; only rounding remains

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= TOL * b.abs().max(1.0)
    }

    #[test]
    fn solid_cylinder_matches_closed_form() {
        let (l, r) = (0.7, 0.06);
        let p = Solid::Cylinder { length_m: l, outer_radius_m: r, inner_radius_m: 0.0 }.unit_density();
        let m = std::f64::consts::PI * r * r * l;
        assert!(close(p.mass_kg, m));
        assert!(close(p.cg_m.x, -l / 2.0));
        assert!(close(p.inertia_kg_m2[(0, 0)], m * r * r / 2.0));
        assert!(close(p.inertia_kg_m2[(1, 1)], m * (3.0 * r * r + l * l) / 12.0));
        assert!(close(p.inertia_kg_m2[(2, 2)], p.inertia_kg_m2[(1, 1)]));
    }

    #[test]
    fn hollow_cylinder_matches_closed_form() {
        let (l, ro, ri) = (1.7, 0.05, 0.01);
        let p = Solid::Cylinder { length_m: l, outer_radius_m: ro, inner_radius_m: ri }.unit_density();
        let m = std::f64::consts::PI * (ro * ro - ri * ri) * l;
        assert!(close(p.mass_kg, m));
        assert!(close(p.inertia_kg_m2[(0, 0)], m * (ro * ro + ri * ri) / 2.0));
        assert!(close(p.inertia_kg_m2[(1, 1)], m * (3.0 * (ro * ro + ri * ri) + l * l) / 12.0));
    }

    #[test]
    fn solid_cone_matches_closed_form() {
        // Apex at the front: centroid 3h/4 from the apex; I_axial = 3mr²/10;
        // I_transverse about the centroid = 3m(r²/20 + h²/80).
        let (h, r) = (0.4, 0.061);
        let p = Solid::Cone { length_m: h, front_radius_m: 0.0, aft_radius_m: r, front_inner_radius_m: 0.0, aft_inner_radius_m: 0.0 }
            .unit_density();
        let m = std::f64::consts::PI * r * r * h / 3.0;
        assert!(close(p.mass_kg, m));
        assert!(close(p.cg_m.x, -0.75 * h));
        assert!(close(p.inertia_kg_m2[(0, 0)], 0.3 * m * r * r));
        assert!(close(p.inertia_kg_m2[(1, 1)], 3.0 * m * (r * r / 20.0 + h * h / 80.0)));
    }

    #[test]
    fn frustum_is_difference_of_cones() {
        // A frustum of radii (r1, r2) is a big cone minus the small cone cut off its tip.
        let (r1, r2, l) = (0.03, 0.06, 0.3);
        let frustum = Solid::Cone { length_m: l, front_radius_m: r1, aft_radius_m: r2, front_inner_radius_m: 0.0, aft_inner_radius_m: 0.0 }
            .unit_density();
        let tip = l * r1 / (r2 - r1);
        let big =
            Solid::Cone { length_m: l + tip, front_radius_m: 0.0, aft_radius_m: r2, front_inner_radius_m: 0.0, aft_inner_radius_m: 0.0 }
                .unit_density();
        let small =
            Solid::Cone { length_m: tip, front_radius_m: 0.0, aft_radius_m: r1, front_inner_radius_m: 0.0, aft_inner_radius_m: 0.0 }
                .unit_density();
        // Place the frustum so that its front face is at the small cone's base (x = -tip).
        let frustum = frustum.translated(&Vector3::new(-tip, 0.0, 0.0));
        let minus_small = small.scaled(-1.0);
        let mass = big.mass_kg - small.mass_kg;
        let cg = (big.cg_m * big.mass_kg - small.cg_m * small.mass_kg) / mass;
        let inertia = big.inertia_about_kg_m2(&cg) + minus_small.inertia_about_kg_m2(&cg);
        assert!((frustum.mass_kg - mass).abs() < 1e-15);
        assert!((frustum.cg_m - cg).norm() < 1e-13);
        assert!((frustum.inertia_kg_m2 - inertia).norm() < 1e-14 * inertia.norm().max(1e-6) + 1e-18);
    }

    #[test]
    fn thin_shell_approaches_thin_wall_formula() {
        // A thin cylindrical wall: I_axial → m r_mean², within O(t²/r²).
        let (l, r, t) = (1.9, 0.061, 0.0005);
        let p = Solid::Shell { length_m: l, front_radius_m: r, aft_radius_m: r, wall_thickness_m: t }.unit_density();
        let r_mean = r - t / 2.0;
        let rel = (p.inertia_kg_m2[(0, 0)] / (p.mass_kg * r_mean * r_mean) - 1.0).abs();
        assert!(rel < (t / r).powi(2), "relative difference {rel}");
    }

    #[test]
    fn fins_match_plate_closed_form_and_are_axisymmetric() {
        // Four plates: I_axial = Σ m_f ((s² + t²)/12 + d²) with d the radial distance of each centre.
        let (n, s, c, t, r0) = (4u32, 0.08, 0.15, 0.003, 0.061);
        let p = Solid::Fins { count: n, span_m: s, chord_m: c, thickness_m: t, root_radius_m: r0 }.unit_density();
        let mf = s * c * t;
        let d = r0 + s / 2.0;
        assert!(close(p.mass_kg, n as f64 * mf));
        assert!(close(p.inertia_kg_m2[(0, 0)], n as f64 * mf * ((s * s + t * t) / 12.0 + d * d)));
        assert!(close(p.inertia_kg_m2[(1, 1)], p.inertia_kg_m2[(2, 2)]));
        assert!(p.inertia_kg_m2[(1, 2)].abs() < 1e-15 && p.cg_m.y.abs() < 1e-15);
    }

    #[test]
    fn spinning_a_part_about_its_axis_leaves_its_tensor_unchanged() {
        let solids = [
            Solid::Cylinder { length_m: 0.5, outer_radius_m: 0.06, inner_radius_m: 0.02 },
            Solid::Cone { length_m: 0.4, front_radius_m: 0.0, aft_radius_m: 0.06, front_inner_radius_m: 0.0, aft_inner_radius_m: 0.04 },
            Solid::Fins { count: 4, span_m: 0.08, chord_m: 0.15, thickness_m: 0.003, root_radius_m: 0.061 },
        ];
        for solid in solids {
            let p = solid.unit_density();
            for angle in [0.3, 1.0, std::f64::consts::FRAC_PI_2, 2.5] {
                let spin = Rotation3::from_axis_angle(&Vector3::x_axis(), angle).into_inner();
                let q = p.rotated_about(&Vector3::zeros(), &spin);
                assert!((q.inertia_kg_m2 - p.inertia_kg_m2).norm() < 1e-13 * p.inertia_kg_m2.norm(), "{solid:?} at {angle}");
                assert!((q.cg_m - p.cg_m).norm() < 1e-15);
            }
        }
    }

    #[test]
    fn rejects_impossible_dimensions() {
        let bad = Solid::Cylinder { length_m: 1.0, outer_radius_m: 0.05, inner_radius_m: 0.06 };
        assert!(bad.validate().unwrap_err().contains("inner_radius_m"));
        let neg = Solid::Cylinder { length_m: -1.0, outer_radius_m: 0.05, inner_radius_m: 0.0 };
        assert!(neg.validate().unwrap_err().contains("length_m must be a finite number > 0"));
    }
}
