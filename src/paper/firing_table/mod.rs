//! Calibration of any design to the engineer's own firing table: the drag form factor and the
//! effective specific impulse that make the design's ideal rocket fly the table's ranges (and its
//! times of flight and burn-out speeds, where given), with each value's 95 % interval and each
//! point's residual (docs/model.md, "Calibration to your firing table").
//!
//! The built-in reference is calibrated to two published figures by root searches
//! ([`super::calibration`]); a firing table has many points, so here the two are fitted by
//! least squares over all of them ([`fit`]). The table is read and checked in [`table`], each
//! point flown in [`observe`].
//!
//! The spin (groove lead, fin cant) is not fitted: a table of ranges carries no information on it
//! ([`fit::SPIN_NOT_FITTED`]).

pub mod fit;
pub mod observe;
pub mod table;

pub use fit::{FiringTableFit, FittedParameter, PARAMETERS, PointResidual, Residual, Rms, SPIN_NOT_FITTED};
pub use observe::predict_table;
pub use table::{COLUMNS, FiringPoint, FiringTable, Quantity, to_csv};

use crate::error::ValidationError;
use crate::rocket::{Rocket, RocketDesign};

/// A design calibrated to a table: the fit, and the design with the fitted values.
#[derive(Debug, Clone)]
pub struct Calibrated {
    pub fit: FiringTableFit,
    pub design: RocketDesign,
}

/// What a calibrated design is called: `<name> (calibrated)`, once (a design calibrated again keeps
/// its name), so that a list of stored rockets tells it from the design it came from.
pub fn calibrated_name(name: &str) -> String {
    const SUFFIX: &str = " (calibrated)";
    if name.ends_with(SUFFIX) { name.to_string() } else { format!("{name}{SUFFIX}") }
}

/// Fits `design` to `table` ([`fit::fit`]) and returns the calibrated design, named by
/// [`calibrated_name`] and checked as any design is.
pub fn calibrate(design: &RocketDesign, table: &FiringTable) -> Result<Calibrated, ValidationError> {
    Rocket::new(design.clone())?;
    let fit = fit::fit(design, table)?;
    let mut calibrated = fit::with_parameters(design, fit::values(&fit));
    calibrated.name = calibrated_name(&design.name);
    Rocket::new(calibrated.clone())?;
    Ok(Calibrated { fit, design: calibrated })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_calibrated_design_is_named_once() {
        assert_eq!(calibrated_name("my rocket"), "my rocket (calibrated)");
        assert_eq!(calibrated_name("my rocket (calibrated)"), "my rocket (calibrated)");
    }

    /// The reference's own table gives back the reference's values (a fit that starts at the
    /// answer stays there), with the residuals zero to the flights' precision.
    #[test]
    fn the_reference_fits_its_own_table() {
        let design = crate::rocket::reference_design();
        let points = predict_table(&design, &[15.0, 30.0, 45.0]).unwrap();
        let table = FiringTable::from_points(points).unwrap();
        let c = calibrate(&design, &table).unwrap();
        for (p, start) in c.fit.parameters.iter().zip([design.aerodynamics.drag_form_factor(), design.motor.specific_impulse_m_s]) {
            assert!((p.value / start - 1.0).abs() < 1e-6, "{p:?}");
        }
        assert!(c.fit.rms.range_m < 0.01, "{:?}", c.fit.rms);
        assert_eq!((c.fit.observations, c.fit.degrees_of_freedom), (9, 7));
        assert_eq!(c.design.name, calibrated_name(&design.name));
    }

    /// A table in kilometres is refused at once, with its row, before any fit.
    #[test]
    fn a_table_in_other_units_is_refused_with_its_row() {
        let design = crate::rocket::reference_design();
        let km = FiringTable::from_csv("elevation_deg,range_m\n10,9.073\n30,17.689\n50,20.365\n").unwrap();
        let e = calibrate(&design, &km).unwrap_err();
        assert_eq!(e.field, "row 2, range_m");
        assert!(e.rule.contains("other units"), "{e}");
    }
}
