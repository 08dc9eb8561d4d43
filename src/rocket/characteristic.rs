//! The controlled characteristics of a product: what each manufacturing step makes, as data in the
//! design (paper §2 names four; any product has its own). A characteristic has a name (the key of
//! mixes, cost tables and results), a kind (what its error does to the rocket), what it acts on, its
//! specification limits in its own unit, and an optional nominal.
//!
//! Its error is drawn per rocket from the spread its step's quality allows (σ = (USL − LSL)/(6 Cp),
//! paper eq. (3)). Two families:
//! - vector kinds (`part_tilt`, `thrust_tilt`, `part_offset`, `thrust_offset`): a magnitude δ ~ N(μ, σ²)
//!   at a roll angle φ uniform on [0, 2π), as the paper's eq. (4)–(5) draw its four misalignments;
//! - scalar kinds (`part_mass`, `fin_cant`, `fin_tilt`, `impulse`): one signed deviation x ~ N(μ, σ²).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// What a characteristic's error does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Kind {
    /// A group of parts tilted about a pivot station by δ towards the roll angle φ (the warhead,
    /// warhead-to-chamber and propellant errors of paper §2.2–2.3, eq. (4)–(5)).
    PartTilt,
    /// The thrust axis tilted by δ towards φ (the nozzle error, eq. (1)).
    ThrustTilt,
    /// A group of parts moved off the axis by a distance at the roll angle φ: their mass only (a
    /// nozzle's offset is a [`Kind::ThrustOffset`], refused here).
    PartOffset,
    /// The thrust line moved off the axis, parallel to it, by a distance e towards φ: eq. (1)'s
    /// force unchanged, eq. (2)'s moment gains F × e (the thrust acts at the nozzle exit station,
    /// e off the axis). To first order a thrust tilt of e/l about the centre of gravity, l the
    /// distance from it to the nozzle exit. A sensible bound on its limits is ±5 mm: with the
    /// reference rocket's lever of about 1.44 m that is a 0.2° tilt, nearly twice Table 2's nozzle
    /// limit.
    ThrustOffset,
    /// A part's mass off its nominal (uniformly: its own centre and shape stay).
    PartMass,
    /// The fins' cant angle off its nominal: changes the roll-driving moment C_l0.
    FinCant,
    /// One fin's incidence off zero: a side force fixed in the body, and a roll moment.
    FinTilt,
    /// The motor's total impulse off its nominal (the thrust curve scaled, the burn time kept).
    Impulse,
}

/// The unit a characteristic's limits are given in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Unit {
    /// Degrees (tilts and cants).
    Deg,
    /// Millimetres (offsets).
    Mm,
    /// Kilograms (a part's mass).
    Kg,
    /// Percent (of a part's mass, or of the total impulse).
    Percent,
}

impl Unit {
    /// The factor from this unit to the SI value the model uses (rad, m, kg, fraction).
    pub fn to_si(self) -> f64 {
        match self {
            Unit::Deg => std::f64::consts::PI / 180.0,
            Unit::Mm => 1e-3,
            Unit::Kg => 1.0,
            Unit::Percent => 0.01,
        }
    }

    pub fn as_str(self) -> &'static str {
        match self {
            Unit::Deg => "deg",
            Unit::Mm => "mm",
            Unit::Kg => "kg",
            Unit::Percent => "percent",
        }
    }
}

impl Kind {
    /// The kind's name as designs write it (`part_tilt`, ...).
    pub fn as_str(self) -> &'static str {
        match self {
            Kind::PartTilt => "part_tilt",
            Kind::ThrustTilt => "thrust_tilt",
            Kind::PartOffset => "part_offset",
            Kind::ThrustOffset => "thrust_offset",
            Kind::PartMass => "part_mass",
            Kind::FinCant => "fin_cant",
            Kind::FinTilt => "fin_tilt",
            Kind::Impulse => "impulse",
        }
    }

    /// Whether the error is a magnitude at a uniform roll angle (else a signed scalar).
    pub fn is_vector(self) -> bool {
        matches!(self, Kind::PartTilt | Kind::ThrustTilt | Kind::PartOffset | Kind::ThrustOffset)
    }

    /// The units the kind's limits may be given in.
    pub fn units(self) -> &'static [Unit] {
        match self {
            Kind::PartTilt | Kind::ThrustTilt | Kind::FinCant | Kind::FinTilt => &[Unit::Deg],
            Kind::PartOffset | Kind::ThrustOffset => &[Unit::Mm],
            Kind::PartMass => &[Unit::Kg, Unit::Percent],
            Kind::Impulse => &[Unit::Percent],
        }
    }

    /// The largest error at a specification limit, |limit − nominal|, that the kind accepts, in its
    /// first unit (`part_mass`: in percent of the part's own mass, whichever unit its limits are
    /// in). No real process comes near these, so a limit beyond one is a slip (a unit mistaken, a
    /// digit too many) and is refused where the design enters, with the bound; since the nominal
    /// lies within the limits, the limits' width is then at most twice the bound. Each is ten times
    /// or more the widest limit of the reference design and of `static/examples/eight-characteristics.json`:
    /// - `part_tilt` 5°: the reference's widest is 0.5° (the warhead, Table 2); 5° across the 122 mm
    ///   joint is an 11 mm gap on one side, a part that does not assemble;
    /// - `thrust_tilt` 5°: the reference's nozzle is 0.1146° (2 mrad, Table 2); 2° already turns 3.5 %
    ///   of the thrust sideways, a nozzle no inspection would pass, but the linear check's test flies
    ///   the nozzle at 30 times its limits (3.4°, `tests/numerics/linear_check.rs`), so the bound is 5°;
    /// - `thrust_offset` 5 mm: about 0.2° of equivalent tilt at the reference's lever (1.44 m), nearly
    ///   twice the paper's nozzle limit; machined nozzles sit within tenths of a millimetre;
    /// - `part_offset` 20 mm: fits between a part and its case are tenths of a millimetre; 20 mm is a
    ///   third of the reference body's radius (the physics tests use 1 mm);
    /// - `part_mass` 50 % of the part: castings and fills vary by a few percent (the example's
    ///   warhead case ±0.25 kg of 9 kg, 2.8 %; the physics tests ±3 kg, 33 %); half a part more or
    ///   less is another part;
    /// - `fin_cant`, `fin_tilt` 3°: set by a jig or a weld; the example's are 0.15° and 0.3°, and 3°
    ///   is three times the reference's whole cant (1°);
    /// - `impulse` 20 %: lot-to-lot spreads are 1–3 % (the example's ±1.5 %); a motor 20 % off its
    ///   impulse fails its acceptance firing.
    ///
    /// A new kind adds its line here (the match is exhaustive, so it cannot be forgotten).
    pub fn max_abs_limit(self) -> f64 {
        match self {
            Kind::PartTilt => 5.0,
            Kind::ThrustTilt => 5.0,
            Kind::ThrustOffset => 5.0,
            Kind::PartOffset => 20.0,
            Kind::PartMass => 50.0,
            Kind::FinCant | Kind::FinTilt => 3.0,
            Kind::Impulse => 20.0,
        }
    }
}

/// One characteristic as a design lists it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Characteristic {
    /// The key of mixes, cost tables and results: lower-case letters, digits and `_`.
    pub name: String,
    /// For people: what it is and where.
    pub label: String,
    /// What the error does (see the kinds).
    pub kind: Kind,
    /// `part_tilt`, `part_offset`: the parts that move together (by name).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub parts: Vec<String>,
    /// `part_mass`: the part whose mass deviates.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub part: Option<String>,
    /// `part_tilt`: the station the parts turn about, m aft of the nose.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pivot_station_m: Option<f64>,
    /// `part_tilt`: the group carries the nose, so its tilt adds the warhead's normal force N_H of
    /// paper eq. (22) at `aerodynamics.warhead_force_station_m` (at most one characteristic).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub nose_force: bool,
    /// `fin_tilt`: which fin (0 is the one on +y_G, the others follow in roll).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fin: Option<u32>,
    /// The unit of `lsl`, `usl` and `nominal`; each kind allows its own (tilts `deg`, offsets
    /// `mm`, masses `kg` or `percent`, the impulse `percent`).
    pub unit: Unit,
    /// Lower specification limit, in `unit` (a vector kind's is its magnitude's: usually 0, or
    /// −usl).
    pub lsl: f64,
    /// Upper specification limit, in `unit`.
    pub usl: f64,
    /// The target value, in `unit`; the middle of the limits when absent. The error is the made
    /// value less this.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub nominal: Option<f64>,
}

impl Characteristic {
    /// (USL − LSL)/6, in `unit`: σ at Cp 1 (eq. (3)).
    pub fn spec_sixth(&self) -> f64 {
        (self.usl - self.lsl) / 6.0
    }

    pub fn nominal(&self) -> f64 {
        self.nominal.unwrap_or(0.5 * (self.lsl + self.usl))
    }

    /// The middle of the specification, in `unit`.
    pub fn centre(&self) -> f64 {
        0.5 * (self.lsl + self.usl)
    }
}
