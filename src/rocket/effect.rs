//! A design's characteristics compiled against it: parts by index, the paper's four for a design
//! that lists none, and the checks that need the design (the parts named, a pivot on the body, the
//! fins there are, no `part_offset` of the nozzle).

use std::borrow::Cow;

use super::characteristic::{Characteristic, Kind, Unit};
use super::design::{Part, PartRole, RocketDesign};
use crate::error::{Shown, ValidationError, invalid};

impl RocketDesign {
    /// The characteristics in force: the listed ones, or the paper's four for an older design.
    pub fn characteristics(&self) -> Cow<'_, [Characteristic]> {
        if self.characteristics.is_empty() { Cow::Owned(paper_characteristics(self)) } else { Cow::Borrowed(&self.characteristics) }
    }
}

/// A characteristic compiled against its design: the parts by index and the pivot as a point.
#[derive(Debug, Clone, PartialEq)]
pub enum Effect {
    PartTilt { parts: Vec<usize>, pivot_station_m: f64, nose_force: bool },
    ThrustTilt,
    PartOffset { parts: Vec<usize> },
    ThrustOffset,
    PartMass { part: usize, percent: bool },
    FinCant,
    FinTilt { fin: u32 },
    Impulse,
}

fn valid_name(name: &str) -> bool {
    !name.is_empty() && name.len() <= 64 && name.bytes().all(|b| b.is_ascii_lowercase() || b.is_ascii_digit() || b == b'_')
}

/// The paper's four characteristics with Table 2's limits, for a design that lists none: the
/// warhead error turns the explosive inside the warhead, the warhead-to-chamber error turns the
/// warhead group (with the explosive) about the joint, the propellant error tilts the grain about
/// `propellant_pivot_station_m`, the nozzle error tilts the thrust.
pub fn paper_characteristics(design: &RocketDesign) -> Vec<Characteristic> {
    let names =
        |roles: &[PartRole]| -> Vec<String> { design.parts.iter().filter(|p| roles.contains(&p.role)).map(|p| p.name.clone()).collect() };
    let tilt = |name: &str, label: &str, parts: Vec<String>, pivot: f64, nose_force: bool, half_width_deg: f64| Characteristic {
        name: name.into(),
        label: label.into(),
        kind: Kind::PartTilt,
        parts,
        part: None,
        pivot_station_m: Some(pivot),
        nose_force,
        fin: None,
        unit: Unit::Deg,
        lsl: -half_width_deg,
        usl: half_width_deg,
        nominal: None,
    };
    let joint = design.warhead_joint_station_m.unwrap_or(0.0);
    let grain_pivot = design.propellant_pivot_station_m.unwrap_or(0.0);
    vec![
        tilt("warhead", "Warhead: explosive against the warhead's outer surface (δ_H)", names(&[PartRole::Explosive]), joint, false, 0.5),
        tilt(
            "warhead_chamber",
            "Warhead against the engine chamber (δ_HC)",
            names(&[PartRole::Warhead, PartRole::Explosive]),
            joint,
            true,
            0.33,
        ),
        tilt("propellant", "Propellant grain in the chamber (δ_P)", names(&[PartRole::Propellant]), grain_pivot, false, 0.33),
        Characteristic {
            name: "nozzle".into(),
            label: "Nozzle: thrust axis (δ_N)".into(),
            kind: Kind::ThrustTilt,
            parts: vec![],
            part: None,
            pivot_station_m: None,
            nose_force: false,
            fin: None,
            unit: Unit::Deg,
            lsl: -0.1146,
            usl: 0.1146,
            nominal: None,
        },
    ]
}

/// Checks a design's characteristics and compiles them (fields are JSON paths of the design).
pub fn compile(design: &RocketDesign, list: &[Characteristic]) -> Result<Vec<Effect>, ValidationError> {
    let part_index = |field: &str, name: &str| -> Result<usize, ValidationError> {
        design.parts.iter().position(|p: &Part| p.name == name).ok_or_else(|| {
            ValidationError::new(field, format!("names no part of the design ({name:?}; the parts are {})", part_names(design)))
        })
    };
    let mut effects = Vec::with_capacity(list.len());
    let (mut thrust_tilts, mut nose_forces) = (0, 0);
    for (i, c) in list.iter().enumerate() {
        let at = |f: &str| format!("characteristics[{i}].{f}");
        if !valid_name(&c.name) {
            return invalid(at("name"), "must be 1 to 64 characters of a-z, 0-9 and _");
        }
        if list[..i].iter().any(|o| o.name == c.name) {
            return invalid(at("name"), format!("{:?} is given twice", c.name));
        }
        if c.label.trim().is_empty() {
            return invalid(at("label"), "must not be empty");
        }
        if !c.kind.units().contains(&c.unit) {
            let allowed: Vec<&str> = c.kind.units().iter().map(|u| u.as_str()).collect();
            return invalid(
                at("unit"),
                format!("a {} characteristic's limits are in {} (got {})", c.kind.as_str(), allowed.join(" or "), c.unit.as_str()),
            );
        }
        for (f, v) in [("lsl", c.lsl), ("usl", c.usl)] {
            if !v.is_finite() {
                return invalid(at(f), format!("must be a finite number (got {})", Shown(v)));
            }
        }
        if c.usl <= c.lsl {
            return invalid(at("usl"), format!("must be above lsl = {} (got {})", Shown(c.lsl), Shown(c.usl)));
        }
        if let Some(n) = c.nominal
            && !(n.is_finite() && (c.lsl..=c.usl).contains(&n))
        {
            return invalid(at("nominal"), format!("must lie within the limits [{}, {}] (got {})", Shown(c.lsl), Shown(c.usl), Shown(n)));
        }
        if c.kind.is_vector() && c.nominal() != 0.0 {
            return invalid(at("nominal"), "a tilt or an offset is an error off the ideal: its nominal must be 0 (limits about 0)");
        }
        let expect = |needs_parts: bool, needs_part: bool, needs_pivot: bool, needs_fin: bool| -> Result<(), ValidationError> {
            for (given, needed, field) in [
                (!c.parts.is_empty(), needs_parts, "parts"),
                (c.part.is_some(), needs_part, "part"),
                (c.pivot_station_m.is_some(), needs_pivot, "pivot_station_m"),
                (c.fin.is_some(), needs_fin, "fin"),
            ] {
                if needed && !given {
                    return invalid(at(field), format!("a {} characteristic needs it", serde_json::to_value(c.kind).unwrap_or_default()));
                }
                if given && !needed {
                    return invalid(at(field), format!("a {} characteristic has none", serde_json::to_value(c.kind).unwrap_or_default()));
                }
            }
            if c.nose_force && c.kind != Kind::PartTilt {
                return invalid(at("nose_force"), "only a part_tilt can carry the nose");
            }
            Ok(())
        };
        let parts = |field: &str| -> Result<Vec<usize>, ValidationError> {
            let mut out = Vec::new();
            for (j, name) in c.parts.iter().enumerate() {
                let k = part_index(&format!("{field}[{j}]"), name)?;
                if out.contains(&k) {
                    return invalid(format!("{field}[{j}]"), format!("{name:?} is listed twice"));
                }
                out.push(k);
            }
            Ok(out)
        };
        let effect = match c.kind {
            Kind::PartTilt => {
                expect(true, false, true, false)?;
                let pivot = c.pivot_station_m.unwrap_or_default();
                if !(pivot.is_finite() && (0.0..=design.length_m).contains(&pivot)) {
                    return invalid(
                        at("pivot_station_m"),
                        format!("must lie on the body, 0 to {} m (got {})", design.length_m, Shown(pivot)),
                    );
                }
                nose_forces += usize::from(c.nose_force);
                Effect::PartTilt { parts: parts(&at("parts"))?, pivot_station_m: pivot, nose_force: c.nose_force }
            }
            Kind::ThrustTilt => {
                expect(false, false, false, false)?;
                thrust_tilts += 1;
                Effect::ThrustTilt
            }
            Kind::PartOffset => {
                expect(true, false, false, false)?;
                let parts = parts(&at("parts"))?;
                if let Some(&n) = parts.iter().find(|&&k| design.parts[k].role == PartRole::Nozzle) {
                    return invalid(
                        at("kind"),
                        format!(
                            "a part_offset of the nozzle ({:?}) would move its mass only, not the thrust line, which moves the impact \
                             over a hundred times as much: give the nozzle's offset as a thrust_offset characteristic",
                            design.parts[n].name
                        ),
                    );
                }
                Effect::PartOffset { parts }
            }
            Kind::ThrustOffset => {
                expect(false, false, false, false)?;
                Effect::ThrustOffset
            }
            Kind::PartMass => {
                expect(false, true, false, false)?;
                let part = part_index(&at("part"), c.part.as_deref().unwrap_or_default())?;
                if c.unit == Unit::Kg && c.lsl <= -design.parts[part].mass_properties().mass_kg {
                    return invalid(at("lsl"), "would take the part's whole mass away");
                }
                if c.unit == Unit::Percent && c.lsl <= -100.0 {
                    return invalid(at("lsl"), "would take the part's whole mass away (percent must stay above -100)");
                }
                Effect::PartMass { part, percent: c.unit == Unit::Percent }
            }
            Kind::FinCant => {
                expect(false, false, false, false)?;
                if fins(design).is_none() {
                    return invalid(at("kind"), "the design has no fins part");
                }
                Effect::FinCant
            }
            Kind::FinTilt => {
                expect(false, false, false, true)?;
                let count = fins(design).map_or(0, |f| f.count);
                let fin = c.fin.unwrap_or_default();
                if fin >= count {
                    return invalid(at("fin"), format!("must be a fin of the design, 0 to {} (got {fin})", count.saturating_sub(1)));
                }
                Effect::FinTilt { fin }
            }
            Kind::Impulse => {
                expect(false, false, false, false)?;
                if c.lsl <= -100.0 {
                    return invalid(at("lsl"), "would take the whole impulse away (percent must stay above -100)");
                }
                Effect::Impulse
            }
        };
        check_bound(design, i, c, &effect)?;
        effects.push(effect);
    }
    if thrust_tilts > 1 {
        return invalid("characteristics", "at most one thrust_tilt: the motor has one thrust axis");
    }
    if nose_forces > 1 {
        return invalid("characteristics", "at most one part_tilt may carry the nose (nose_force)");
    }
    Ok(effects)
}

/// Each limit within [`Kind::max_abs_limit`] of the nominal (a `part_mass` in kg within that share
/// of its part's mass). The upper limit is checked first, so that limits ± the same name `usl`.
fn check_bound(design: &RocketDesign, i: usize, c: &Characteristic, effect: &Effect) -> Result<(), ValidationError> {
    let max = c.kind.max_abs_limit();
    let unit = c.unit.as_str();
    let (bound, of_part) = match (effect, c.unit) {
        (Effect::PartMass { part, .. }, Unit::Kg) => {
            let p = &design.parts[*part];
            let mass_kg = p.mass_properties().mass_kg;
            (max / 100.0 * mass_kg, format!(" ({max} % of {:?}'s {} kg)", p.name, Shown(mass_kg)))
        }
        _ => (max, String::new()),
    };
    let nominal = c.nominal();
    for (f, v) in [("usl", c.usl), ("lsl", c.lsl)] {
        if (v - nominal).abs() > bound {
            return invalid(
                format!("characteristics[{i}].{f}"),
                format!(
                    "must lie within ±{} {unit}{of_part} of the nominal ({} {unit}), the bound of a {}: no real process makes an error that large (got {} {unit})",
                    Shown(bound),
                    Shown(nominal),
                    c.kind.as_str(),
                    Shown(v)
                ),
            );
        }
    }
    Ok(())
}

fn part_names(design: &RocketDesign) -> String {
    design.parts.iter().map(|p| p.name.as_str()).collect::<Vec<_>>().join(", ")
}

/// The design's fins: count, span, root radius and station of their chord's middle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FinGeometry {
    pub count: u32,
    pub root_radius_m: f64,
    pub span_m: f64,
    /// Station of the fins' mid-chord, m aft of the nose.
    pub mid_chord_station_m: f64,
}

/// The first `fins` solid of the design, if any.
pub fn fins(design: &RocketDesign) -> Option<FinGeometry> {
    design.parts.iter().find_map(|p| match p.solid {
        super::Solid::Fins { count, span_m, chord_m, root_radius_m, .. } => {
            Some(FinGeometry { count, root_radius_m, span_m, mid_chord_station_m: p.station_m + chord_m / 2.0 })
        }
        _ => None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rocket::reference_design;

    fn eight() -> RocketDesign {
        let text = include_str!("../../static/examples/eight-characteristics.json");
        serde_json::from_str(text).unwrap()
    }

    /// `c`'s bound in its unit (a mass in kg: the share of its part's mass).
    fn bound(design: &RocketDesign, c: &Characteristic) -> f64 {
        match (c.kind, c.unit, &c.part) {
            (Kind::PartMass, Unit::Kg, Some(part)) => {
                let p = design.parts.iter().find(|p| &p.name == part).unwrap();
                c.kind.max_abs_limit() / 100.0 * p.mass_properties().mass_kg
            }
            _ => c.kind.max_abs_limit(),
        }
    }

    /// The widest error at a limit of `c`, as a share of its kind's bound.
    fn share_of_bound(design: &RocketDesign, c: &Characteristic) -> f64 {
        let widest = (c.usl - c.nominal()).abs().max((c.lsl - c.nominal()).abs());
        widest / bound(design, c)
    }

    #[test]
    fn the_reference_and_the_example_are_a_tenth_of_the_bounds_or_less() {
        for design in [reference_design(), eight()] {
            assert!(compile(&design, &design.characteristics).is_ok());
            for c in &design.characteristics {
                let share = share_of_bound(&design, c);
                assert!(share <= 0.1 + 1e-12, "{}: {share}", c.name);
            }
        }
    }

    /// Each kind at its bound is accepted, and just past it refused with the field and the bound,
    /// on either side and about an off-centre nominal.
    #[test]
    fn a_limit_past_its_kinds_bound_is_refused_with_the_bound() {
        let base = eight();
        for (k, c) in base.characteristics.iter().enumerate() {
            let bound = bound(&base, c);
            let with = |lsl: f64, usl: f64| {
                let mut d = base.clone();
                let c = &mut d.characteristics[k];
                (c.lsl, c.usl, c.nominal) = (lsl, usl, Some(0.0));
                compile(&d, &d.characteristics)
            };
            assert!(with(-bound, bound).is_ok(), "{} at its bound", c.name);
            let past = bound * (1.0 + 1e-9);
            let e = with(-bound, past).unwrap_err();
            assert_eq!(e.field, format!("characteristics[{k}].usl"), "{e}");
            assert!(e.rule.contains(&format!("±{}", Shown(bound))) && e.rule.contains(c.kind.as_str()), "{e}");
            assert_eq!(with(-past, bound).unwrap_err().field, format!("characteristics[{k}].lsl"));
            // ± the same: the upper limit is named.
            assert_eq!(with(-1.5 * bound, 1.5 * bound).unwrap_err().field, format!("characteristics[{k}].usl"));
        }
        // The bound is on the error, the limit less the nominal: a cant of 40° ± 0.15° is within it,
        // and limits -0.1° to 2.95° (each under 3°) about a nominal of -0.1° are not.
        let mut d = base.clone();
        let cant = d.characteristics.iter().position(|c| c.kind == Kind::FinCant).unwrap();
        let mut set = |lsl: f64, usl: f64, nominal: f64| {
            let c = &mut d.characteristics[cant];
            (c.lsl, c.usl, c.nominal) = (lsl, usl, Some(nominal));
            compile(&d, &d.characteristics)
        };
        assert!(set(39.85, 40.15, 40.0).is_ok());
        assert_eq!(set(-0.1, 2.95, -0.1).unwrap_err().field, format!("characteristics[{cant}].usl"));
    }
}
