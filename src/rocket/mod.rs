//! The rocket: its design as data, parametric solids and mass properties, the four manufacturing
//! errors, and the imperfect rocket they make (paper §2, §4.2).

mod aero_table;
mod assembly;
pub mod calibration;
mod design;
mod imperfection;
mod inertia;
mod reference;
mod solid;
mod thrust_curve;

pub use aero_table::{AeroCoefficients, AeroTable};
pub use assembly::{ImperfectRocket, MassState};
pub use design::{Aerodynamics, DragLaw, Launcher, Motor, Part, PartRole, RocketDesign, ThrustProfile};
pub use imperfection::{Imperfections, Misalignment};
pub use inertia::{MassProperties, parallel_axis_kg_m2};
pub use reference::{reference_design, reference_design_with};
pub use solid::Solid;
pub use thrust_curve::ThrustCurve;

use crate::error::ValidationError;

/// The parts of a design summed by what moves them.
#[derive(Debug, Clone, Copy)]
pub struct PartGroups {
    pub warhead: MassProperties,
    pub explosive: MassProperties,
    pub body: MassProperties,
    pub propellant: MassProperties,
}

/// A validated design with everything derived from it once: the mass properties of each group of
/// parts, the aerodynamic table on one Mach grid, and the thrust curve. Cheap to share across
/// threads; an imperfect rocket is assembled from it per sample.
#[derive(Debug, Clone)]
pub struct Rocket {
    pub design: RocketDesign,
    pub groups: PartGroups,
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

impl Rocket {
    /// Validates the design and derives its tables.
    pub fn new(design: RocketDesign) -> Result<Self, ValidationError> {
        design.validate()?;
        let group = |role: PartRole| {
            let parts: Vec<MassProperties> = design.parts.iter().filter(|p| p.role == role).map(Part::mass_properties).collect();
            MassProperties::combine(&parts)
        };
        let groups = PartGroups {
            warhead: group(PartRole::Warhead),
            explosive: group(PartRole::Explosive),
            body: group(PartRole::Body),
            propellant: group(PartRole::Propellant),
        };
        let aero = AeroTable::new(&design.aerodynamics);
        let thrust = ThrustCurve::new(&design.motor, groups.propellant.mass_kg);
        Ok(Self { design, groups, aero, thrust })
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
        let g = &self.groups;
        MassProperties::combine([&g.warhead, &g.explosive, &g.body, &g.propellant])
    }

    /// Reference area S = πd²/4, m².
    pub fn reference_area_m2(&self) -> f64 {
        std::f64::consts::PI * self.design.reference_diameter_m.powi(2) / 4.0
    }
}
