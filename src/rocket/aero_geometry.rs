//! Aerodynamic coefficients from the rocket's outer geometry, for a design with no wind-tunnel or
//! CFD tables: the nose, the transitions (boat-tails and shoulders) and the fin sets give C_Nα and
//! the centre of pressure against Mach (Barrowman's method), and from them C_mα, the damping
//! derivatives C_mq and C_lp, the fin-cant forcing C_lδ and the misaligned warhead's C_Nδ. The drag
//! stays the design's drag law times a form factor (calibrate it: `tolplan calibrate --design`).
//!
//! The method, its sources and its range of validity are in docs/model.md ("Aerodynamics from
//! geometry"). In short, per component i, on the reference area S = πd²/4 and length d:
//! - **nose** (slender-body theory): C_Nα = 2·(r_base/r_ref)², at x_cp = L·(1 − V/(A_base·L)),
//!   V the nose's volume: 2/3·L for a cone, 1/2·L for a von Kármán ogive. Slender-body theory has
//!   no Mach dependence, so the same holds supersonic.
//! - **transition** from radius r₁ to r₂ over length L: C_Nα = 2·((r₂/r_ref)² − (r₁/r_ref)²) (negative
//!   for a boat-tail), at L/3·(1 + 1/(1 + r₁/r₂)) aft of its front.
//! - **fins** (one panel, Diederich's planform correlation with the Prandtl–Glauert factor
//!   β = √(1 − M²), held at M = 0.8 above it, as Barrowman does): with panel area A_f, aspect ratio
//!   AR = 2s²/A_f and mid-chord sweep Γ_c, F = 2π·AR/(c_lα·cos Γ_c), c_lα = 2π/β,
//!   C_Nα1 = c_lα·F·(A_f/S)·cos Γ_c / (2 + F·√(1 + 4/F²)); the set gives
//!   C_Nα = K_N·(1 + r/(s + r))·C_Nα1 (K_N = N/2 for N ≤ 4; 2.37, 2.74, 2.99, 3.24 for 5–8, as
//!   OpenRocket tabulates), at the quarter chord of the mean aerodynamic chord.
//!   **Supersonic** (M ≥ M_s = max(1.2, √(1 + 1/AR²)), where the tip's Mach cone stays on the
//!   panel): Ackeret's flat plate with the tip correction for a Mach cone, c = 4/β·(1 − 1/(2β·AR)),
//!   β = √(M² − 1), at half the mean aerodynamic chord. Between M = 0.8 and M_s both the slope and
//!   the centre are linear in Mach, which is a bridge, not a transonic theory (said in the docs).
//! - the **cylindrical body** carries no normal force to first order in α: its crossflow lift
//!   grows as α², so it adds nothing to the slope C_Nα the flight model uses.
//!
//! Then, summed over the components, C_Nα = Σ C_Nα,i and x_cp = Σ C_Nα,i·x_i / C_Nα; C_mα about the
//! launch centre of gravity (the moment reference); C_mq = −2·Σ C_Nα,i·((x_i − x_cg)/d)² about the
//! burn-out centre of gravity, where the rocket spends nearly all its flight, with C_mα̇ folded
//! into it (C_mα̇ = 0), as the reference design's tables do; and per fin set, in strip theory with
//! Barrowman's body interference factors K_f and K_d, C_lδ = K_f·N·(ȳ + r)·C_Nα1/d and
//! C_lp = −2·K_d·N·C_Nα1·cos δ·G/(S·d²), G = ∫(y + r)²·c(y) dy / span-weighted area (the roll
//! geometrical constant). The misaligned warhead's normal force is the nose's, at its centre.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::coefficient_tables::{Aerodynamics, DragLaw};
use crate::error::{Shown, ValidationError, invalid as fail};

/// The rocket's outer shape, for aerodynamics from geometry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct AeroGeometry {
    /// The nose, from the tip (station 0) aft.
    pub nose: Nose,
    /// Radius of the cylindrical body, m; the reference radius r_ref of the body terms. Default: half
    /// the design's `reference_diameter_m`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(range(min = 0.0))]
    pub body_radius_m: Option<f64>,
    /// Boat-tails, flares and shoulders: the conical frusta where the outer radius changes.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub transitions: Vec<Transition>,
    /// The fin sets (at least one: a rocket without fins is not statically stable).
    pub fins: Vec<FinSet>,
    /// The drag law the form factor scales, a table against Mach. Default: the 1943 law (cx43) the
    /// reference design uses.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub drag_law: Option<DragLaw>,
    /// Form factor i of the drag law: Cx0(M) = i · cx_law(M). Not estimated from the shape: fit it to
    /// a firing table (`tolplan calibrate --design`), or start from the reference rocket's.
    #[schemars(range(min = 0.0))]
    pub drag_form_factor: f64,
    /// The Mach grid of the estimated coefficients (default
    /// [`DEFAULT_MACH`]); overrides' columns are on this grid.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mach: Option<Vec<f64>>,
}

/// The nose cone's profile.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum NoseShape {
    /// A straight cone: centre of pressure at 2/3 of the length.
    Conical,
    /// A tangent ogive (a circular arc tangent to the body).
    Ogive,
    /// The von Kármán (Haack series, C = 0) ogive: centre at 1/2 of the length.
    VonKarman,
    /// The LV-Haack series (C = 1/3): centre at 7/16 of the length.
    LvHaack,
    /// The parabolic series with K' = 1, r = R·(2u − u²), u = x/L: centre at 7/15 of the length.
    Parabolic,
    /// Half an ellipsoid: centre at 1/3 of the length.
    Elliptical,
}

/// The nose: from the tip at station 0 to its base.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Nose {
    /// The profile, which sets the centre of pressure.
    pub shape: NoseShape,
    /// Length from the tip to the base, m.
    #[schemars(range(min = 0.0))]
    pub length_m: f64,
    /// Radius at the base, m. Default: the body radius.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(range(min = 0.0))]
    pub base_radius_m: Option<f64>,
}

/// A conical change of the outer radius (a boat-tail when it narrows aft).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Transition {
    /// Station of its front, m aft of the nose tip.
    #[schemars(range(min = 0.0))]
    pub station_m: f64,
    /// Length along the axis, m.
    #[schemars(range(min = 0.0))]
    pub length_m: f64,
    /// Outer radius at its front, m.
    #[schemars(range(min = 0.0))]
    pub front_radius_m: f64,
    /// Outer radius at its aft end, m.
    #[schemars(range(min = 0.0))]
    pub aft_radius_m: f64,
}

/// A set of identical trapezoidal fins spaced evenly around the body.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct FinSet {
    /// Number of fins, 3 to 8.
    #[schemars(range(min = 3, max = 8))]
    pub count: u32,
    /// Station of the root chord's leading edge, m aft of the nose tip.
    #[schemars(range(min = 0.0))]
    pub station_m: f64,
    /// Chord at the root (on the body), m.
    #[schemars(range(min = 0.0))]
    pub root_chord_m: f64,
    /// Chord at the tip, m (0 for a delta fin).
    #[schemars(range(min = 0.0))]
    pub tip_chord_m: f64,
    /// Span of one fin from the body surface to the tip (the semispan s), m.
    #[schemars(range(min = 0.0))]
    pub span_m: f64,
    /// Axial distance from the root's leading edge to the tip's leading edge, m (0: unswept; > 0:
    /// swept back).
    #[serde(default)]
    pub sweep_length_m: f64,
    /// Thickness of the fin, m: it must be thinner than its root chord; drawn in the side view.
    #[schemars(range(min = 0.0))]
    pub thickness_m: f64,
    /// Cant of each fin about its span axis, degrees (drives the roll). Within ±10°.
    #[serde(default)]
    #[schemars(range(min = -10.0, max = 10.0))]
    pub cant_deg: f64,
}

/// Coefficients of an `aerodynamics.from_geometry` design that replace the estimate's. The columns
/// are on the estimate's Mach grid (`from_geometry.mach`).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct AeroOverrides {
    /// C_Nα per rad.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cn_alpha_per_rad: Option<Vec<f64>>,
    /// C_mα per rad about `moment_reference_station_m` (give both together).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cm_alpha_per_rad: Option<Vec<f64>>,
    /// C_mq per unit q·d/(2V).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cmq: Option<Vec<f64>>,
    /// C_mα̇ per unit α̇·d/(2V).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cm_alpha_dot: Option<Vec<f64>>,
    /// C_lp per unit p·d/(2V).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub clp: Option<Vec<f64>>,
    /// C_lδ per rad of fin cant.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cl_delta_per_rad: Option<Vec<f64>>,
    /// The misaligned warhead's normal force C_Nδ per rad of δ_HC.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cn_delta_warhead_per_rad: Option<Vec<f64>>,
    /// Reference point of `cm_alpha_per_rad`, m aft of the nose (give with it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub moment_reference_station_m: Option<f64>,
    /// Point of application of the warhead's normal force, m aft of the nose.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub warhead_force_station_m: Option<f64>,
    /// Fin cant, degrees (replaces the fin sets' `cant_deg` in the roll forcing).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fin_cant_deg: Option<f64>,
}

/// The default Mach grid of estimated coefficients: dense through the transonic bridge, and on
/// the drag law's 0.1 steps so that the merged table stays uniform (a cheaper look-up).
pub const DEFAULT_MACH: [f64; 15] = [0.0, 0.3, 0.5, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3, 1.5, 1.8, 2.0, 2.5, 3.0, 3.6];

/// Mach number below which the subsonic (Prandtl–Glauert) factor is used, and at which it is held.
const SUBSONIC_LIMIT_MACH: f64 = 0.8;
/// The lowest Mach number of the supersonic fin theory.
const SUPERSONIC_FROM_MACH: f64 = 1.2;

/// The centres of gravity the estimate needs, m aft of the nose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CgStations {
    pub launch_m: f64,
    pub burnout_m: f64,
}

/// One component's normal-force slope (on S) and its centre of pressure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Component {
    pub cn_alpha_per_rad: f64,
    pub cp_station_m: f64,
}

/// What the estimate finds at one Mach number, component by component (for docs and tests).
#[derive(Debug, Clone, PartialEq)]
pub struct Breakdown {
    pub nose: Component,
    pub transitions: Vec<Component>,
    pub fins: Vec<Component>,
}

impl Breakdown {
    fn all(&self) -> impl Iterator<Item = &Component> {
        std::iter::once(&self.nose).chain(&self.transitions).chain(&self.fins)
    }

    /// The whole rocket's C_Nα, per rad.
    pub fn cn_alpha_per_rad(&self) -> f64 {
        self.all().map(|c| c.cn_alpha_per_rad).sum()
    }

    /// The whole rocket's centre of pressure, m aft of the nose.
    pub fn cp_station_m(&self) -> f64 {
        self.all().map(|c| c.cn_alpha_per_rad * c.cp_station_m).sum::<f64>() / self.cn_alpha_per_rad()
    }
}

/// A fin set's planform quantities.
struct Planform {
    area_m2: f64,
    aspect_ratio: f64,
    mid_chord_sweep_rad: f64,
    /// Mean aerodynamic chord, and its leading edge aft of the root's.
    mac_m: f64,
    mac_le_m: f64,
    /// Spanwise station of the mean aerodynamic chord from the root, m.
    mac_span_m: f64,
}

impl FinSet {
    fn planform(&self) -> Planform {
        let (cr, ct, s) = (self.root_chord_m, self.tip_chord_m, self.span_m);
        let area_m2 = (cr + ct) * s / 2.0;
        Planform {
            area_m2,
            aspect_ratio: 2.0 * s * s / area_m2,
            mid_chord_sweep_rad: ((self.sweep_length_m + 0.5 * ct - 0.5 * cr) / s).atan(),
            mac_m: 2.0 / 3.0 * (cr + ct - cr * ct / (cr + ct)),
            mac_le_m: self.sweep_length_m / 3.0 * (cr + 2.0 * ct) / (cr + ct),
            mac_span_m: s / 3.0 * (cr + 2.0 * ct) / (cr + ct),
        }
    }

    /// The lift-slope multiplier for N fins in the plane of the incidence (OpenRocket's table).
    fn count_factor(&self) -> f64 {
        match self.count {
            5 => 2.37,
            6 => 2.74,
            7 => 2.99,
            8 => 3.24,
            n => n as f64 / 2.0,
        }
    }

    /// One panel's normal-force slope on the reference area `s_ref_m2`, and the centre of pressure
    /// aft of the root leading edge, at Mach `mach`.
    fn panel(&self, mach: f64, s_ref_m2: f64) -> (f64, f64) {
        let p = self.planform();
        let quarter = p.mac_le_m + 0.25 * p.mac_m;
        let half = p.mac_le_m + 0.5 * p.mac_m;
        let subsonic = |m: f64| {
            let beta = (1.0 - m.min(SUBSONIC_LIMIT_MACH).powi(2)).sqrt();
            let cl_alpha = 2.0 * std::f64::consts::PI / beta;
            let cos_g = p.mid_chord_sweep_rad.cos();
            let f = 2.0 * std::f64::consts::PI * p.aspect_ratio / (cl_alpha * cos_g);
            cl_alpha * f * (p.area_m2 / s_ref_m2) * cos_g / (2.0 + f * (1.0 + 4.0 / (f * f)).sqrt())
        };
        let m_s = SUPERSONIC_FROM_MACH.max((1.0 + 1.0 / p.aspect_ratio.powi(2)).sqrt());
        let supersonic = |m: f64| {
            let beta = (m * m - 1.0).sqrt();
            4.0 / beta * (1.0 - 1.0 / (2.0 * beta * p.aspect_ratio)) * (p.area_m2 / s_ref_m2)
        };
        if mach <= SUBSONIC_LIMIT_MACH {
            (subsonic(mach), quarter)
        } else if mach >= m_s {
            (supersonic(mach), half)
        } else {
            let w = (mach - SUBSONIC_LIMIT_MACH) / (m_s - SUBSONIC_LIMIT_MACH);
            let lerp = |a: f64, b: f64| a + w * (b - a);
            (lerp(subsonic(SUBSONIC_LIMIT_MACH), supersonic(m_s)), lerp(quarter, half))
        }
    }

    /// τ = (s + r)/r, the span over the body radius, in Barrowman's interference factors.
    fn tau(&self, r: f64) -> f64 {
        (self.span_m + r) / r
    }

    /// The roll geometrical constant G = ∫ c(y)·(y + r)² dy over the span (m⁴).
    fn roll_constant(&self, r: f64) -> f64 {
        let (cr, ct, s) = (self.root_chord_m, self.tip_chord_m, self.span_m);
        ((cr + 3.0 * ct) * s.powi(3) + 4.0 * (cr + 2.0 * ct) * r * s * s + 6.0 * (cr + ct) * s * r * r) / 12.0
    }

    /// Barrowman's roll-damping interference factor K_d.
    fn damping_interference(&self, r: f64) -> f64 {
        let tau = self.tau(r);
        let lambda = self.tip_chord_m / self.root_chord_m;
        1.0 + ((tau - lambda) / tau - (1.0 - lambda) / (tau - 1.0) * tau.ln())
            / ((tau + 1.0) * (tau - lambda) / 2.0 - (1.0 - lambda) * (tau.powi(3) - 1.0) / (3.0 * (tau - 1.0)))
    }

    /// Barrowman's roll-forcing interference factor K_f.
    fn forcing_interference(&self, r: f64) -> f64 {
        use std::f64::consts::PI;
        let t = self.tau(r);
        let a = ((t * t - 1.0) / (t * t + 1.0)).asin();
        let q = (t * t + 1.0).powi(2) / (t * t * (t - 1.0).powi(2));
        (PI * PI / 4.0 * (t + 1.0).powi(2) / (t * t) + PI * q * a - 2.0 * PI * (t + 1.0) / (t * (t - 1.0)) + q * a * a
            - 4.0 * (t + 1.0) / (t * (t - 1.0)) * a
            + 8.0 / (t - 1.0).powi(2) * ((t * t + 1.0) / (2.0 * t)).ln())
            / (PI * PI)
    }
}

impl Nose {
    /// x_cp / L = 1 − V/(A_base·L), the slender-body centre of the shape.
    fn cp_fraction(&self, base_radius_m: f64) -> f64 {
        match self.shape {
            NoseShape::Conical => 2.0 / 3.0,
            NoseShape::VonKarman => 0.5,
            NoseShape::LvHaack => 7.0 / 16.0,
            NoseShape::Parabolic => 7.0 / 15.0,
            NoseShape::Elliptical => 1.0 / 3.0,
            NoseShape::Ogive => {
                let (r, l) = (base_radius_m, self.length_m);
                let rho = (r * r + l * l) / (2.0 * r);
                let volume_over_pi = l * rho * rho - l.powi(3) / 3.0 - (rho - r) * rho * rho * (l / rho).asin();
                1.0 - volume_over_pi / (r * r * l)
            }
        }
    }
}

fn check_positive(field: String, v: f64) -> Result<(), ValidationError> {
    if v.is_finite() && v > 0.0 { Ok(()) } else { fail(field, format!("must be a finite number > 0 (got {})", Shown(v))) }
}

impl AeroGeometry {
    /// The body radius (the reference radius of the body terms), m.
    pub fn body_radius(&self, reference_diameter_m: f64) -> f64 {
        self.body_radius_m.unwrap_or(reference_diameter_m / 2.0)
    }

    /// The Mach grid of the estimate.
    pub fn mach_grid(&self) -> Vec<f64> {
        self.mach.clone().unwrap_or_else(|| DEFAULT_MACH.to_vec())
    }

    /// Checks the shape against the rocket's length and diameter; `at` is the field's path
    /// (`aerodynamics.from_geometry`).
    pub fn validate(&self, at: &str, length_m: f64) -> Result<(), ValidationError> {
        let f = |s: &str| format!("{at}.{s}");
        if let Some(r) = self.body_radius_m {
            check_positive(f("body_radius_m"), r)?;
        }
        check_positive(f("nose.length_m"), self.nose.length_m)?;
        if self.nose.length_m >= length_m {
            return fail(f("nose.length_m"), format!("must be shorter than the rocket's length_m = {length_m}"));
        }
        if let Some(rb) = self.nose.base_radius_m {
            check_positive(f("nose.base_radius_m"), rb)?;
        }
        for (i, t) in self.transitions.iter().enumerate() {
            let g = |s: &str| f(&format!("transitions[{i}].{s}"));
            check_positive(g("length_m"), t.length_m)?;
            check_positive(g("front_radius_m"), t.front_radius_m)?;
            check_positive(g("aft_radius_m"), t.aft_radius_m)?;
            if !(t.station_m.is_finite() && t.station_m >= self.nose.length_m && t.station_m + t.length_m <= length_m * (1.0 + 1e-9)) {
                return fail(
                    g("station_m"),
                    format!(
                        "must lie between the nose's base ({} m) and the tail, ending by length_m = {length_m}",
                        Shown(self.nose.length_m)
                    ),
                );
            }
        }
        if self.fins.is_empty() {
            return fail(f("fins"), "list at least one fin set (a rocket with no fins is not statically stable)");
        }
        for (i, fin) in self.fins.iter().enumerate() {
            let g = |s: &str| f(&format!("fins[{i}].{s}"));
            if !(3..=8).contains(&fin.count) {
                return fail(g("count"), format!("must be 3 to 8 fins (got {}): Barrowman's method needs at least 3", fin.count));
            }
            check_positive(g("root_chord_m"), fin.root_chord_m)?;
            check_positive(g("span_m"), fin.span_m)?;
            check_positive(g("thickness_m"), fin.thickness_m)?;
            if !(fin.tip_chord_m.is_finite() && fin.tip_chord_m >= 0.0) {
                return fail(g("tip_chord_m"), "must be a finite number >= 0");
            }
            if !fin.sweep_length_m.is_finite() {
                return fail(g("sweep_length_m"), "must be finite");
            }
            if fin.thickness_m >= fin.root_chord_m {
                return fail(g("thickness_m"), format!("must be less than the root chord ({} m)", Shown(fin.root_chord_m)));
            }
            if !(fin.cant_deg.is_finite() && fin.cant_deg.abs() <= 10.0) {
                return fail(g("cant_deg"), "must be finite and within ±10° (the linear theory's range)");
            }
            let root_end = fin.station_m + fin.root_chord_m;
            let tip_end = fin.station_m + fin.sweep_length_m + fin.tip_chord_m;
            if !(fin.station_m.is_finite() && fin.station_m >= 0.0 && root_end <= length_m * (1.0 + 1e-9)) {
                return fail(g("station_m"), format!("the root chord must lie on the body, 0 to length_m = {length_m}"));
            }
            if fin.station_m + fin.sweep_length_m < 0.0 || !tip_end.is_finite() {
                return fail(g("sweep_length_m"), "puts the tip ahead of the nose");
            }
        }
        if let Some(law) = &self.drag_law {
            super::coefficient_tables::check_drag_law(&f("drag_law"), law)?;
        }
        check_positive(f("drag_form_factor"), self.drag_form_factor)?;
        if let Some(m) = &self.mach {
            super::coefficient_tables::check_grid(&f("mach"), m)?;
            if m[0] < 0.0 {
                return fail(f("mach[0]"), "must be >= 0");
            }
        }
        Ok(())
    }

    /// The components' slopes and centres at Mach `mach`.
    pub fn breakdown(&self, mach: f64, reference_diameter_m: f64) -> Breakdown {
        let r_ref = reference_diameter_m / 2.0;
        let s_ref = std::f64::consts::PI * r_ref * r_ref;
        let r_body = self.body_radius(reference_diameter_m);
        let r_base = self.nose.base_radius_m.unwrap_or(r_body);
        let nose = Component {
            cn_alpha_per_rad: 2.0 * (r_base / r_ref).powi(2),
            cp_station_m: self.nose.cp_fraction(r_base) * self.nose.length_m,
        };
        let transitions = self
            .transitions
            .iter()
            .filter(|t| t.front_radius_m != t.aft_radius_m)
            .map(|t| Component {
                cn_alpha_per_rad: 2.0 * ((t.aft_radius_m / r_ref).powi(2) - (t.front_radius_m / r_ref).powi(2)),
                cp_station_m: t.station_m + t.length_m / 3.0 * (1.0 + 1.0 / (1.0 + t.front_radius_m / t.aft_radius_m)),
            })
            .collect();
        let fins = self
            .fins
            .iter()
            .map(|fin| {
                let (panel, cp_m) = fin.panel(mach, s_ref);
                Component {
                    cn_alpha_per_rad: fin.count_factor() * (1.0 + 1.0 / fin.tau(r_body)) * panel,
                    cp_station_m: fin.station_m + cp_m,
                }
            })
            .collect();
        Breakdown { nose, transitions, fins }
    }

    /// The coefficient tables this shape gives, with the overrides applied. `design_at` is the path
    /// of the `aerodynamics` field for messages.
    pub fn estimate(
        &self,
        overrides: &AeroOverrides,
        reference_diameter_m: f64,
        cg: CgStations,
        design_at: &str,
    ) -> Result<Aerodynamics, ValidationError> {
        let d = reference_diameter_m;
        let s_ref = std::f64::consts::PI * d * d / 4.0;
        let r_body = self.body_radius(d);
        let mach = self.mach_grid();
        let mut est = Aerodynamics {
            drag_law: self.drag_law.clone().unwrap_or_else(super::coefficient_tables::drag_law_1943),
            drag_form_factor: self.drag_form_factor,
            mach: mach.clone(),
            cn_alpha_per_rad: Vec::new(),
            cm_alpha_per_rad: Vec::new(),
            cmq: Vec::new(),
            cm_alpha_dot: vec![0.0; mach.len()],
            clp: Vec::new(),
            cl_delta_per_rad: Vec::new(),
            cn_delta_warhead_per_rad: Vec::new(),
            moment_reference_station_m: cg.launch_m,
            warhead_force_station_m: 0.0,
            fin_cant_deg: 0.0,
        };
        let mut cant_weight = (0.0, 0.0);
        for &m in &mach {
            let b = self.breakdown(m, d);
            let cn = b.cn_alpha_per_rad();
            est.cn_alpha_per_rad.push(cn);
            est.cm_alpha_per_rad.push(-cn * (b.cp_station_m() - cg.launch_m) / d);
            est.cmq.push(-2.0 * b.all().map(|c| c.cn_alpha_per_rad * ((c.cp_station_m - cg.burnout_m) / d).powi(2)).sum::<f64>());
            est.cn_delta_warhead_per_rad.push(b.nose.cn_alpha_per_rad);
            est.warhead_force_station_m = b.nose.cp_station_m;
            let (mut cl_delta, mut clp) = (0.0, 0.0);
            for fin in &self.fins {
                let (panel, _) = fin.panel(m, s_ref);
                let n = fin.count as f64;
                let forcing = fin.forcing_interference(r_body) * n * (fin.planform().mac_span_m + r_body) * panel / d;
                cl_delta += forcing;
                clp -= 2.0 * fin.damping_interference(r_body) * n * panel * fin.cant_deg.to_radians().cos() * fin.roll_constant(r_body)
                    / (s_ref * d * d);
                if m == mach[0] {
                    cant_weight.0 += forcing * fin.cant_deg;
                    cant_weight.1 += forcing;
                }
            }
            est.cl_delta_per_rad.push(cl_delta);
            est.clp.push(clp);
        }
        // One cant for the rocket: the forcing-weighted mean, so that C_lδ·cant is the sets' sum.
        est.fin_cant_deg = if cant_weight.1 > 0.0 { cant_weight.0 / cant_weight.1 } else { 0.0 };
        overrides.apply(&mut est, &format!("{design_at}.overrides"))?;
        Ok(est)
    }
}

impl AeroOverrides {
    fn apply(&self, est: &mut Aerodynamics, at: &str) -> Result<(), ValidationError> {
        let n = est.mach.len();
        if self.cm_alpha_per_rad.is_some() != self.moment_reference_station_m.is_some() {
            return fail(
                format!("{at}.cm_alpha_per_rad"),
                "give cm_alpha_per_rad and moment_reference_station_m together (a pitch moment is about a point)",
            );
        }
        for (name, given, column) in [
            ("cn_alpha_per_rad", &self.cn_alpha_per_rad, &mut est.cn_alpha_per_rad),
            ("cm_alpha_per_rad", &self.cm_alpha_per_rad, &mut est.cm_alpha_per_rad),
            ("cmq", &self.cmq, &mut est.cmq),
            ("cm_alpha_dot", &self.cm_alpha_dot, &mut est.cm_alpha_dot),
            ("clp", &self.clp, &mut est.clp),
            ("cl_delta_per_rad", &self.cl_delta_per_rad, &mut est.cl_delta_per_rad),
            ("cn_delta_warhead_per_rad", &self.cn_delta_warhead_per_rad, &mut est.cn_delta_warhead_per_rad),
        ] {
            if let Some(values) = given {
                if values.len() != n {
                    return fail(
                        format!("{at}.{name}"),
                        format!("must have one value per Mach point of from_geometry.mach ({n}), got {}", values.len()),
                    );
                }
                column.clone_from(values);
            }
        }
        if let Some(x) = self.moment_reference_station_m {
            est.moment_reference_station_m = x;
        }
        if let Some(x) = self.warhead_force_station_m {
            est.warhead_force_station_m = x;
        }
        if let Some(x) = self.fin_cant_deg {
            est.fin_cant_deg = x;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fins(count: u32) -> FinSet {
        FinSet {
            count,
            station_m: 2.0,
            root_chord_m: 0.2,
            tip_chord_m: 0.1,
            span_m: 0.1,
            sweep_length_m: 0.1,
            thickness_m: 0.004,
            cant_deg: 0.0,
        }
    }

    fn shape(nose: NoseShape) -> AeroGeometry {
        AeroGeometry {
            nose: Nose { shape: nose, length_m: 0.4, base_radius_m: None },
            body_radius_m: None,
            transitions: vec![],
            fins: vec![fins(4)],
            drag_law: None,
            drag_form_factor: 1.0,
            mach: None,
        }
    }

    /// Slender-body closed forms: a nose of any shape has C_Nα = 2 on its own base area, and a
    /// cone's centre is at 2/3 of its length; the tangent ogive's closed-form centre agrees with
    /// 1 − V/(A·L) from its volume by quadrature.
    #[test]
    fn the_nose_follows_slender_body_theory() {
        let b = shape(NoseShape::Conical).breakdown(0.3, 0.1);
        assert!((b.nose.cn_alpha_per_rad - 2.0).abs() < 1e-15);
        assert!((b.nose.cp_station_m - 0.4 * 2.0 / 3.0).abs() < 1e-15);
        // The tangent ogive's centre from its volume by quadrature (Simpson, 2000 panels).
        let (r, l) = (0.05, 0.4);
        let rho = (r * r + l * l) / (2.0 * r);
        let y = |x: f64| (rho * rho - (l - x).powi(2)).sqrt() + r - rho;
        let n = 2000;
        let h = l / n as f64;
        let vol: f64 = (0..=n)
            .map(|i| {
                let w = if i == 0 || i == n {
                    1.0
                } else if i % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
                w * y(i as f64 * h).powi(2)
            })
            .sum::<f64>()
            * h
            / 3.0;
        let k = 1.0 - vol / (r * r * l);
        let nose = Nose { shape: NoseShape::Ogive, length_m: l, base_radius_m: None };
        assert!((nose.cp_fraction(r) - k).abs() < 1e-9, "{} vs {k}", nose.cp_fraction(r));
    }

    /// A boat-tail loses lift (negative C_Nα) and a transition of equal radii has none; a fin set's
    /// slope grows with the number of fins in proportion N/2 up to four.
    #[test]
    fn transitions_and_fin_counts_scale_as_the_theory_says() {
        let mut g = shape(NoseShape::Conical);
        g.transitions.push(Transition { station_m: 2.3, length_m: 0.1, front_radius_m: 0.05, aft_radius_m: 0.04 });
        let b = g.breakdown(0.3, 0.1);
        assert!((b.transitions[0].cn_alpha_per_rad - 2.0 * (0.64 - 1.0)).abs() < 1e-12);
        let three = shape(NoseShape::Conical).breakdown(0.3, 0.1).fins[0].cn_alpha_per_rad;
        let mut g4 = shape(NoseShape::Conical);
        g4.fins[0].count = 3;
        let four_over_three = three / g4.breakdown(0.3, 0.1).fins[0].cn_alpha_per_rad;
        assert!((four_over_three - 4.0 / 3.0).abs() < 1e-12);
    }

    /// The Prandtl–Glauert factor raises the fin slope subsonic; the supersonic theory falls with
    /// Mach as 1/β; the bridge between them is continuous at both ends.
    #[test]
    fn the_fin_slope_is_continuous_across_the_mach_regimes() {
        let f = fins(4);
        let s = std::f64::consts::PI * 0.05 * 0.05;
        let at = |m: f64| f.panel(m, s).0;
        assert!(at(0.5) > at(0.0));
        assert!((at(0.8) - at(0.8 - 1e-9)).abs() < 1e-6);
        let m_s = SUPERSONIC_FROM_MACH.max((1.0 + 1.0 / f.planform().aspect_ratio.powi(2)).sqrt());
        assert!((at(m_s) - at(m_s - 1e-9)).abs() < 1e-6);
        assert!(at(3.0) < at(2.0));
    }

    #[test]
    fn bad_shapes_are_refused_naming_the_field() {
        let mut g = shape(NoseShape::Conical);
        g.fins[0].count = 2;
        assert_eq!(g.validate("a", 2.5).unwrap_err().field, "a.fins[0].count");
        let mut g = shape(NoseShape::Conical);
        g.fins[0].station_m = 2.4;
        assert_eq!(g.validate("a", 2.5).unwrap_err().field, "a.fins[0].station_m");
        let mut g = shape(NoseShape::Conical);
        g.fins.clear();
        assert_eq!(g.validate("a", 2.5).unwrap_err().field, "a.fins");
        let mut g = shape(NoseShape::Conical);
        g.fins[0].thickness_m = 0.3;
        assert_eq!(g.validate("a", 2.5).unwrap_err().field, "a.fins[0].thickness_m");
        assert!(shape(NoseShape::Ogive).validate("a", 2.5).is_ok());
    }
}
