//! The rocket: its design as data, parametric solids and mass properties, its characteristics and
//! their errors, and the imperfect rocket they make (paper §2, §4.2).

pub mod aero_geometry;
mod aero_table;
mod assembly;
pub mod calibration;
pub mod characteristic;
mod coefficient_tables;
mod design;
pub mod effect;
pub mod fill;
pub mod fit;
mod flyable;
mod imperfection;
pub mod import;
mod inertia;
mod reference;
pub mod schema;
mod solid;
mod thrust_curve;

pub use aero_table::{AeroCoefficients, AeroTable};
pub use assembly::{ImperfectRocket, MassState};
pub use characteristic::{Characteristic, Kind, Unit};
pub use coefficient_tables::{Aerodynamics, DragLaw};
pub use design::{AerodynamicsSpec, GeometryAerodynamics, Launcher, Motor, Part, PartRole, RocketDesign, ThrustProfile};
pub use effect::{Effect, FinGeometry};
pub use imperfection::{ErrorValue, Imperfections, Misalignment};
pub use inertia::{MassProperties, parallel_axis_kg_m2};
pub use reference::{reference_design, reference_design_from_geometry, reference_design_with, reference_geometry};
pub use solid::Solid;
pub use thrust_curve::ThrustCurve;

use crate::error::ValidationError;

/// Parts moved by the same characteristics, summed once: an imperfect rocket moves each group
/// rather than each part.
#[derive(Debug, Clone, PartialEq)]
pub struct PartGroup {
    /// Its parts' mass properties, in place.
    pub props: MassProperties,
    /// The case material of the fills' bores it carries (see [`fill`]): plus the bore in a case's
    /// group, minus it in the fill's, so that a bore moves with its fill. Added after a mass
    /// deviation scales `props`, so a case heavier by x kg is heavier by x kg. Zero for most groups.
    pub bores: MassProperties,
    /// Whether it is the propellant, which burns.
    pub burning: bool,
    /// The tilts and offsets that move it, by characteristic index, in the design's order (the order
    /// they are applied in: an inner tilt, such as the explosive's inside the warhead, comes first).
    pub moved_by: Vec<usize>,
    /// The characteristic that deviates its mass, if any (its own part only).
    pub mass_by: Option<usize>,
}

/// A validated design with everything derived from it once: its characteristics compiled, its parts
/// summed in groups by what moves them, the aerodynamic table on one Mach grid, and the thrust curve.
/// Cheap to share across threads; an imperfect rocket is assembled from it per sample.
#[derive(Debug, Clone)]
pub struct Rocket {
    pub design: RocketDesign,
    /// The characteristics in force (the design's, or the paper's four for an older design).
    pub characteristics: Vec<Characteristic>,
    pub effects: Vec<Effect>,
    pub groups: Vec<PartGroup>,
    /// The parts cast into another's bore (see [`fill`]).
    pub fills: Vec<fill::Fill>,
    pub fins: Option<FinGeometry>,
    /// The coefficient tables in force: the design's own, or those estimated from its geometry.
    pub aerodynamics: Aerodynamics,
    pub aero: AeroTable,
    pub thrust: ThrustCurve,
}

impl Part {
    /// The part's mass properties in place (front face at its station).
    pub fn mass_properties(&self) -> MassProperties {
        let unit = self.solid.unit_density();
        let density = match (self.mass_kg, self.density_kg_m3) {
            (Some(m), _) => m / unit.mass_kg,
            (None, Some(rho)) => rho,
            (None, None) => 0.0,
        };
        unit.scaled(density).translated(&nalgebra::Vector3::new(-self.station_m, 0.0, 0.0))
    }
}

/// The parts grouped by what moves them: parts moved by the same tilts and offsets, burning alike
/// and with no mass characteristic of their own, are summed once, in the order they first appear.
fn group_parts(design: &RocketDesign, effects: &[Effect], fills: &[fill::Fill]) -> Vec<PartGroup> {
    let mut groups: Vec<(PartGroup, Vec<MassProperties>, Vec<MassProperties>)> = Vec::new();
    for (i, part) in design.parts.iter().enumerate() {
        let moved_by: Vec<usize> = effects
            .iter()
            .enumerate()
            .filter(|(_, e)| match e {
                Effect::PartTilt { parts, .. } | Effect::PartOffset { parts } => parts.contains(&i),
                _ => false,
            })
            .map(|(k, _)| k)
            .collect();
        let mass_by = effects.iter().position(|e| matches!(e, Effect::PartMass { part, .. } if *part == i));
        let burning = part.role == PartRole::Propellant;
        let props = part.mass_properties();
        let bores = fills.iter().filter_map(|f| {
            if f.container == i {
                Some(f.bore)
            } else if f.fill == i {
                Some(f.bore.scaled(-1.0))
            } else {
                None
            }
        });
        match groups.iter_mut().find(|(g, ..)| mass_by.is_none() && g.mass_by.is_none() && g.burning == burning && g.moved_by == moved_by) {
            Some((_, members, group_bores)) => {
                members.push(props);
                group_bores.extend(bores);
            }
            None => {
                groups.push((PartGroup { props, bores: MassProperties::zero(), burning, moved_by, mass_by }, vec![props], bores.collect()))
            }
        }
    }
    groups
        .into_iter()
        .map(|(g, members, bores)| PartGroup { props: MassProperties::combine(&members), bores: MassProperties::combine(&bores), ..g })
        .collect()
}

/// The design's coefficient tables, or those its geometry gives about its centres of gravity at
/// launch and at burn-out (the estimate is then checked as a table would be).
fn resolve_aerodynamics(design: &RocketDesign, groups: &[PartGroup]) -> Result<Aerodynamics, ValidationError> {
    match &design.aerodynamics {
        AerodynamicsSpec::Tables(t) => Ok(t.clone()),
        AerodynamicsSpec::FromGeometry(g) => {
            let cg = |burnt: bool| {
                let bodies: Vec<MassProperties> =
                    groups.iter().filter(|p| !(burnt && p.burning)).flat_map(PartGroup::bodies).copied().collect();
                -MassProperties::combine(&bodies).cg_m.x
            };
            let stations = aero_geometry::CgStations { launch_m: cg(false), burnout_m: cg(true) };
            let tables = g.from_geometry.estimate(&g.overrides, design.reference_diameter_m, stations, "aerodynamics")?;
            design.validate_tables(&tables)?;
            Ok(tables)
        }
    }
}

impl PartGroup {
    /// The bodies the group adds to the rocket as built with no error: its parts, and the bores it
    /// carries if any.
    pub fn bodies(&self) -> impl Iterator<Item = &MassProperties> {
        std::iter::once(&self.props).chain((self.bores.mass_kg != 0.0).then_some(&self.bores))
    }
}

impl Rocket {
    /// Validates the design and derives its tables.
    pub fn new(design: RocketDesign) -> Result<Self, ValidationError> {
        let rocket = Self::compile(design)?;
        fit::check(&rocket)?;
        flyable::check(&rocket)?;
        Ok(rocket)
    }

    /// The rocket without the check that its parts fit at their limits: for tests of flight at
    /// limits no real part could have room for (a 1.7 m grain tilted 5°).
    #[cfg(test)]
    pub(crate) fn without_fit_check(design: RocketDesign) -> Result<Self, ValidationError> {
        let rocket = Self::compile(design)?;
        flyable::check(&rocket)?;
        Ok(rocket)
    }

    /// The design validated and compiled into its groups, tables and effects.
    fn compile(design: RocketDesign) -> Result<Self, ValidationError> {
        design.validate()?;
        let characteristics = design.characteristics().into_owned();
        let effects = effect::compile(&design, &characteristics)?;
        let fills = fill::fills(&design)?;
        fill::check_moved_together(&fills, &design, &effects)?;
        let groups = group_parts(&design, &effects, &fills);
        let propellant = MassProperties::combine(groups.iter().filter(|g| g.burning).map(|g| &g.props));
        let aerodynamics = resolve_aerodynamics(&design, &groups)?;
        let aero = AeroTable::new(&aerodynamics);
        let thrust = ThrustCurve::new(&design.motor, propellant.mass_kg);
        let fins = effect::fins(&design);
        Ok(Self { design, characteristics, effects, groups, fills, fins, aerodynamics, aero, thrust })
    }

    /// The index of characteristic `name`.
    pub fn characteristic(&self, name: &str) -> Option<usize> {
        self.characteristics.iter().position(|c| c.name == name)
    }

    /// The paper's 122 mm reference rocket, with the calibrated values of [`calibration::REFERENCE`].
    pub fn reference() -> Self {
        Self::new(reference_design()).expect("the built-in reference design is valid")
    }

    /// The rocket with the given manufacturing errors.
    pub fn assemble(&self, imperfections: &Imperfections) -> ImperfectRocket {
        ImperfectRocket::new(self, imperfections)
    }

    /// Mass properties of the whole ideal rocket at ignition.
    pub fn ideal_at_ignition(&self) -> MassProperties {
        let bodies: Vec<MassProperties> = self.groups.iter().flat_map(PartGroup::bodies).copied().collect();
        MassProperties::combine(&bodies)
    }

    /// Reference area S = πd²/4, m².
    pub fn reference_area_m2(&self) -> f64 {
        std::f64::consts::PI * self.design.reference_diameter_m.powi(2) / 4.0
    }
}
