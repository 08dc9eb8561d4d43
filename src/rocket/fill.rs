//! Fills: a part cast into the bore of the part around it, as an explosive fills its warhead case.
//!
//! The paper's warhead error δ_H is "the misalignment of the inner and outer warhead surface's axes"
//! (§2.3): the bore is machined askew, and the explosive, cast into it, lies along the bore. So the
//! bore and its fill move together, and the case's wall is thicker on one side than the other. An
//! explosive turning rigidly inside an unchanged case (what model 3 flew) would have to pass through
//! the case wall, since it fills its bore with no clearance.
//!
//! The case with an askew bore is modelled as what it is: the case as made in its ideal place, plus
//! the case's material in its ideal bore, less the same material in the bore as moved. The
//! material of the bore (at the case's own density, its mass over its solid's volume) therefore
//! joins the case's group with a plus sign and the fill's group with a minus sign: every tilt or
//! offset of the fill moves the bore with it, and with no error the two cancel. A fill heavier
//! than the case's material it displaces moves the centre of gravity towards its tilt; a lighter
//! one (the reference design's explosive, 6.4 kg against 8.1 kg of case material in its bore)
//! away from it.
//!
//! A part with role `explosive` is a fill. Its container is the part whose bore holds it: a solid of
//! revolution whose axial extent covers the fill's, and whose inner radius at the fill's faces is
//! within [`FILL_FIT_M`] of the fill's outer radius.

use super::design::{PartRole, RocketDesign};
use super::inertia::MassProperties;
use super::solid::Solid;
use crate::error::{Shown, ValidationError, invalid};

/// How much smaller than its bore a fill may be, m: a cast fill meets its bore; a part with more
/// room than this is a separate body with a clearance (and is checked as one, see `super::fit`).
pub const FILL_FIT_M: f64 = 1e-3;

/// Slack on stations, m, for a fill that ends exactly where its container does.
const STATION_SLACK_M: f64 = 1e-9;

/// One fill and the part whose bore it fills.
#[derive(Debug, Clone, PartialEq)]
pub struct Fill {
    /// Index of the fill in the design's parts.
    pub fill: usize,
    /// Index of the part whose bore it fills.
    pub container: usize,
    /// The container's material that its bore would hold: the bore as a solid, at the container's
    /// density, in its ideal place.
    pub bore: MassProperties,
}

/// The design's fills, each with its container; a fill that no part's bore holds is refused.
pub fn fills(design: &RocketDesign) -> Result<Vec<Fill>, ValidationError> {
    let mut out = Vec::new();
    for (i, part) in design.parts.iter().enumerate() {
        if part.role != PartRole::Explosive {
            continue;
        }
        let at = format!("parts[{i}].role");
        let Some(shape) = part.solid.frustum() else {
            return invalid(
                at,
                "an explosive is a fill, cast into the bore of the part around it: it must be a solid of revolution, not fins",
            );
        };
        let (front_m, aft_m) = (part.station_m, part.station_m + shape.length_m);
        let holds = |j: usize| -> Option<f64> {
            let c = &design.parts[j];
            let bore = c.solid.frustum()?;
            let (c_front, c_aft) = (c.station_m, c.station_m + bore.length_m);
            if j == i || c.role == PartRole::Explosive || c_front > front_m + STATION_SLACK_M || c_aft < aft_m - STATION_SLACK_M {
                return None;
            }
            let inner = |s: f64| bore.inner_at((s - c_front) / bore.length_m);
            let gaps = [inner(front_m) - shape.outer.0, inner(aft_m) - shape.outer.1];
            gaps.iter().all(|g| (-STATION_SLACK_M..=FILL_FIT_M).contains(g)).then(|| gaps[0].max(gaps[1]))
        };
        let Some((container, _)) = (0..design.parts.len()).filter_map(|j| holds(j).map(|gap| (j, gap))).min_by(|a, b| a.1.total_cmp(&b.1))
        else {
            return invalid(
                at,
                format!(
                    "an explosive is a fill, cast into the bore of the part around it, but no part's bore holds {:?} ({} to {} m aft of the nose, \
                     outer radius {} to {} m) within {} mm: give the case a bore of its size, or give the part another role",
                    part.name,
                    Shown(front_m),
                    Shown(aft_m),
                    Shown(shape.outer.0),
                    Shown(shape.outer.1),
                    FILL_FIT_M * 1e3
                ),
            );
        };
        let c = &design.parts[container];
        let case = c.solid.frustum().expect("a container is a solid of revolution");
        let bore_solid = Solid::Cone {
            length_m: case.length_m,
            front_radius_m: case.inner.0,
            aft_radius_m: case.inner.1,
            front_inner_radius_m: 0.0,
            aft_inner_radius_m: 0.0,
        };
        let own = c.mass_properties();
        let density_kg_m3 = own.mass_kg / c.solid.volume_m3();
        let bore = bore_solid.unit_density().scaled(density_kg_m3).translated(&nalgebra::Vector3::new(-c.station_m, 0.0, 0.0));
        out.push(Fill { fill: i, container, bore });
    }
    Ok(out)
}

/// Every tilt or offset that moves a fill's container moves the fill too: a bore cannot leave its
/// cast fill behind.
pub fn check_moved_together(fills: &[Fill], design: &RocketDesign, effects: &[super::Effect]) -> Result<(), ValidationError> {
    use super::Effect;
    for (k, e) in effects.iter().enumerate() {
        let (Effect::PartTilt { parts, .. } | Effect::PartOffset { parts }) = e else { continue };
        if let Some(f) = fills.iter().find(|f| parts.contains(&f.container) && !parts.contains(&f.fill)) {
            return invalid(
                format!("characteristics[{k}].parts"),
                format!(
                    "moves {:?} but not {:?}, which is cast into its bore: list the fill with its case",
                    design.parts[f.container].name, design.parts[f.fill].name
                ),
            );
        }
    }
    Ok(())
}
