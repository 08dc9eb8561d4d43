//! Aerodynamic coefficient tables against Mach, as a design gives them or as its geometry's
//! estimate makes them (paper eq. (18)–(24)), the drag law, and the checks of a table. A leaf
//! module: the design and the geometry's estimate both build on it.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::error::{ValidationError, invalid as fail};

/// A coefficient table against Mach number, linearly interpolated and held constant outside.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DragLaw {
    /// The law's name (for people).
    pub name: String,
    /// Mach numbers, strictly increasing.
    pub mach: Vec<f64>,
    /// The law's drag coefficient at each Mach number (reference area πd²/4), ≥ 0.
    pub cx: Vec<f64>,
}

/// Aerodynamic coefficients (reference area πd²/4, reference length d), as in paper eq. (18)–(24).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Aerodynamics {
    /// The drag law (an etalon such as the 1943 or 1958 law) as a table.
    pub drag_law: DragLaw,
    /// Form factor i: Cx0(M) = i · cx_law(M). Calibrated for the reference rocket.
    pub drag_form_factor: f64,
    /// The Mach grid of every coefficient column below.
    pub mach: Vec<f64>,
    /// Normal-force slope C_Nα = C_zα, per rad (> 0); also the induced-drag C_xσ², as in the paper.
    pub cn_alpha_per_rad: Vec<f64>,
    /// Pitch-moment slope C_mα about `moment_reference_station_m`, per rad (< 0 when stable).
    pub cm_alpha_per_rad: Vec<f64>,
    /// Pitch damping C_mq, per unit q·d/(2V).
    pub cmq: Vec<f64>,
    /// C_mα̇, per unit α̇·d/(2V).
    pub cm_alpha_dot: Vec<f64>,
    /// Roll damping C_lp, per unit p·d/(2V).
    pub clp: Vec<f64>,
    /// Roll moment per radian of fin cant, C_lδ: C_l0 = C_lδ · fin cant.
    pub cl_delta_per_rad: Vec<f64>,
    /// Normal force of the misaligned warhead per radian of δ_HC, C_Nδ (paper eq. (22)).
    pub cn_delta_warhead_per_rad: Vec<f64>,
    /// Reference point RP of C_mα, m aft of the nose (paper eq. (19)).
    pub moment_reference_station_m: f64,
    /// Point of application x_Hn of the warhead normal force, m aft of the nose (paper eq. (23)).
    pub warhead_force_station_m: f64,
    /// Fin cant, degrees; sets the roll-driving moment. Calibrated against Case 6 (issue 3).
    pub fin_cant_deg: f64,
}

/// The 1943 drag law cx43(M), `docs/rocket-data.md` §5.2 (standard table; the paper's 1958 law was not found).
/// M = 0 repeats the subsonic plateau.
pub fn drag_law_1943() -> DragLaw {
    let table = [
        (0.0, 0.157),
        (0.4, 0.157),
        (0.6, 0.158),
        (0.7, 0.158),
        (0.8, 0.160),
        (0.9, 0.190),
        (1.0, 0.325),
        (1.1, 0.378),
        (1.2, 0.385),
        (1.3, 0.381),
        (1.4, 0.371),
        (1.5, 0.361),
        (1.6, 0.351),
        (1.7, 0.342),
        (1.8, 0.332),
        (1.9, 0.324),
        (2.0, 0.316),
        (2.1, 0.309),
        (2.2, 0.303),
        (2.3, 0.297),
        (2.4, 0.292),
        (2.5, 0.287),
        (2.6, 0.283),
        (2.7, 0.279),
        (2.8, 0.277),
        (2.9, 0.273),
        (3.0, 0.270),
        (3.2, 0.265),
        (3.6, 0.260),
    ];
    DragLaw { name: "1943 law (cx43)".into(), mach: table.iter().map(|r| r.0).collect(), cx: table.iter().map(|r| r.1).collect() }
}

pub(super) fn check_grid(field: &str, xs: &[f64]) -> Result<(), ValidationError> {
    if xs.len() < 2 {
        return fail(field, "needs at least 2 points");
    }
    if let Some(i) = xs.iter().position(|x| !x.is_finite()) {
        return fail(format!("{field}[{i}]"), "must be finite");
    }
    if let Some(i) = xs.windows(2).position(|w| w[1] <= w[0]) {
        return fail(format!("{field}[{}]", i + 1), "must be strictly greater than the point before (the table must be sorted)");
    }
    Ok(())
}

pub(super) fn check_column(field: &str, ys: &[f64], n: usize) -> Result<(), ValidationError> {
    if ys.len() != n {
        return fail(field, format!("must have one value per Mach point ({n}), got {}", ys.len()));
    }
    if let Some(i) = ys.iter().position(|y| !y.is_finite()) {
        return fail(format!("{field}[{i}]"), "must be finite");
    }
    Ok(())
}

/// Checks a drag law's table; `at` is its field.
pub(super) fn check_drag_law(at: &str, law: &DragLaw) -> Result<(), ValidationError> {
    check_grid(&format!("{at}.mach"), &law.mach)?;
    check_column(&format!("{at}.cx"), &law.cx, law.mach.len())?;
    if let Some(i) = law.cx.iter().position(|&c| c < 0.0) {
        return fail(format!("{at}.cx[{i}]"), "drag must be >= 0");
    }
    Ok(())
}
