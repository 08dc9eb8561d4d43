//! Parts that fit: every tilted or offset part checked, at its characteristic's specification
//! limits, against the parts around it. A design in which a part would pass through another is
//! refused when the rocket is made, naming the characteristic, the parts and the clearance.
//!
//! The parts are solids of revolution on the body axis (fins, the one other solid, are neither
//! moved nor checked here). A part tilted by δ about a pivot station turns each circle of its
//! surface: a point at axial distance a from the pivot and radius R reaches |a|·sin δ + R·cos δ
//! from the axis, and moves along it by at most R·sin δ + |a|·(1 − cos δ). A part offset by e moves
//! every point e sideways. Three relations are checked, each where it is tightest (the gaps are
//! concave along a part, so at the ends of the common extent):
//! - **in a bore**: a part inside another's bore over a common extent (the grain in the motor case)
//!   must keep its outer surface inside that bore; a part around another (a moved case about a
//!   fixed core) its bore outside the core;
//! - **faces**: a part's end face must not reach the facing face of an axial neighbour within the
//!   annulus they share. A face at the pivot station is the joint the tilt is made at (the
//!   warhead's aft face on the motor), not a gap, and is not checked;
//! - **a fill's bore** (see [`super::fill`]): a fill moves its container's bore with it, so its
//!   check is that the moved bore keeps inside the container's outer surface (the wall, at its
//!   thinnest, stays thicker than zero). Its end faces are the bore's own.
//!
//! Parts whose material overlaps with no error (lumped parts of a design) are not a question of
//! fit and are passed over; so are parts moved by the same characteristic, which move as one.

use super::Rocket;
use super::characteristic::Characteristic;
use super::design::Part;
use super::effect::Effect;
use super::solid::Frustum;
use crate::error::{Shown, ValidationError};

/// Slack on radii and stations, m: a part that meets its neighbour exactly (a grain's bore against
/// a core, a closure against its case) touches without passing through.
const SLACK_M: f64 = 1e-9;

/// How a moved part meets its neighbour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Relation {
    /// The part inside the neighbour's bore (or around it, the neighbour in the part's bore).
    Bore,
    /// An end face of the part against the facing face of the neighbour.
    Face,
    /// A fill's bore against its container's outer surface.
    Wall,
}

/// One moved part's nearest approach to one neighbour, at its characteristic's limit.
#[derive(Debug, Clone, PartialEq)]
pub struct Clearance {
    /// Index of the characteristic in the rocket's list.
    pub characteristic: usize,
    pub part: usize,
    pub neighbour: usize,
    pub relation: Relation,
    /// Where the gap is smallest, m aft of the nose.
    pub station_m: f64,
    /// The gap with no error, m.
    pub ideal_m: f64,
    /// The gap at the characteristic's limit, m (negative: the part passes into the neighbour).
    pub at_limit_m: f64,
    /// The largest error magnitude at which the gap stays open, in the characteristic's unit (the
    /// limit itself when it fits).
    pub fits_up_to: f64,
}

/// A moved part's axial extent and radii.
#[derive(Clone, Copy)]
struct Shape {
    front_m: f64,
    aft_m: f64,
    frustum: Frustum,
}

impl Shape {
    fn of(part: &Part) -> Option<Self> {
        let frustum = part.solid.frustum()?;
        Some(Self { front_m: part.station_m, aft_m: part.station_m + frustum.length_m, frustum })
    }

    fn t(&self, s: f64) -> f64 {
        ((s - self.front_m) / self.frustum.length_m).clamp(0.0, 1.0)
    }

    fn outer(&self, s: f64) -> f64 {
        self.frustum.outer_at(self.t(s))
    }

    fn inner(&self, s: f64) -> f64 {
        self.frustum.inner_at(self.t(s))
    }
}

/// A move at one magnitude: a tilt (δ rad about a pivot station) or an offset (e m).
#[derive(Clone, Copy)]
enum Move {
    Tilt { pivot_m: f64, delta_rad: f64 },
    Offset { e_m: f64 },
}

impl Move {
    fn scaled(self, f: f64) -> Self {
        match self {
            Move::Tilt { pivot_m, delta_rad } => Move::Tilt { pivot_m, delta_rad: delta_rad * f },
            Move::Offset { e_m } => Move::Offset { e_m: e_m * f },
        }
    }

    /// How far from the axis a circle of radius `r` at station `s` reaches once moved.
    fn reach_out(self, s: f64, r: f64) -> f64 {
        match self {
            Move::Tilt { pivot_m, delta_rad } => r * delta_rad.cos() + (s - pivot_m).abs() * delta_rad.sin(),
            Move::Offset { e_m } => r + e_m,
        }
    }

    /// How near the axis a circle of radius `r` at station `s` comes once moved.
    fn reach_in(self, s: f64, r: f64) -> f64 {
        match self {
            Move::Tilt { pivot_m, delta_rad } => r * delta_rad.cos() - (s - pivot_m).abs() * delta_rad.sin(),
            Move::Offset { e_m } => r - e_m,
        }
    }

    /// How far along the axis a face at station `s` with points out to radius `r` moves.
    fn axial(self, s: f64, r: f64) -> f64 {
        match self {
            Move::Tilt { pivot_m, delta_rad } => r * delta_rad.sin() + (s - pivot_m).abs() * (1.0 - delta_rad.cos()),
            Move::Offset { .. } => 0.0,
        }
    }

    /// The sideways shift of the axis at station `s`.
    fn shift(self, s: f64) -> f64 {
        match self {
            Move::Tilt { pivot_m, delta_rad } => (s - pivot_m).abs() * delta_rad.sin(),
            Move::Offset { e_m } => e_m,
        }
    }

    fn at_pivot(self, s: f64) -> bool {
        matches!(self, Move::Tilt { pivot_m, .. } if (s - pivot_m).abs() <= 1e-6)
    }
}

/// The gap's smallest value over the relation, and where, for one move.
type Gap = Box<dyn Fn(Move) -> (f64, f64)>;

/// The relations of a moved part (in the characteristic's group) with one neighbour.
fn relations(part: &Shape, other: &Shape, is_fill_of: bool) -> Vec<(Relation, Gap)> {
    let mut out: Vec<(Relation, Gap)> = Vec::new();
    let (p, q) = (*part, *other);
    if is_fill_of {
        // The moved bore (the container's inner surface) against the container's outer surface.
        let ends = [q.front_m, q.aft_m];
        out.push((
            Relation::Wall,
            Box::new(move |m: Move| ends.iter().map(|&s| (q.outer(s) - m.reach_out(s, q.inner(s)), s)).fold((f64::INFINITY, 0.0), min_gap)),
        ));
        return out;
    }
    let (lo, hi) = (p.front_m.max(q.front_m), p.aft_m.min(q.aft_m));
    if hi - lo > SLACK_M {
        let ends = [lo, hi];
        let inside = ends.iter().all(|&s| q.inner(s) >= p.outer(s) - SLACK_M);
        let around = ends.iter().all(|&s| p.inner(s) >= q.outer(s) - SLACK_M);
        if inside {
            out.push((
                Relation::Bore,
                Box::new(move |m: Move| {
                    ends.iter().map(|&s| (q.inner(s) - m.reach_out(s, p.outer(s)), s)).fold((f64::INFINITY, 0.0), min_gap)
                }),
            ));
        } else if around {
            out.push((
                Relation::Bore,
                Box::new(move |m: Move| {
                    ends.iter().map(|&s| (m.reach_in(s, p.inner(s)) - q.outer(s), s)).fold((f64::INFINITY, 0.0), min_gap)
                }),
            ));
        }
        // Otherwise their material overlaps with no error: lumped parts, not a question of fit.
        return out;
    }
    // Axial neighbours: the part's face that looks at the other.
    let (face, facing) = if q.aft_m <= p.front_m + SLACK_M { (p.front_m, q.aft_m) } else { (p.aft_m, q.front_m) };
    let (p_in, p_out, q_in, q_out) = (p.inner(face), p.outer(face), q.inner(facing), q.outer(facing));
    out.push((
        Relation::Face,
        Box::new(move |m: Move| {
            if m.at_pivot(face) {
                return (f64::INFINITY, face);
            }
            let shift = m.shift(face);
            // The annuli can meet only where the moved face's radii overlap the other's.
            if p_in - shift >= q_out || p_out + shift <= q_in {
                return (f64::INFINITY, face);
            }
            let r = (p_out + shift).min(q_out);
            ((facing - face).abs() - m.axial(face, r), face)
        }),
    ));
    out
}

fn min_gap(best: (f64, f64), next: (f64, f64)) -> (f64, f64) {
    if next.0 < best.0 { next } else { best }
}

/// The characteristic's move at its widest limit, and the limit's field (`usl` unless `lsl` is wider).
fn limit_move(c: &Characteristic, effect: &Effect) -> Option<(Move, &'static str, f64)> {
    let (field, limit) = if c.usl.abs() >= c.lsl.abs() { ("usl", c.usl.abs()) } else { ("lsl", c.lsl.abs()) };
    let si = limit * c.unit.to_si();
    match effect {
        Effect::PartTilt { pivot_station_m, .. } => Some((Move::Tilt { pivot_m: *pivot_station_m, delta_rad: si }, field, limit)),
        Effect::PartOffset { .. } => Some((Move::Offset { e_m: si }, field, limit)),
        _ => None,
    }
}

impl Rocket {
    /// Every moved part's clearance to every neighbour it could meet, at its characteristic's
    /// limits (none is negative: [`Rocket::new`] refuses such a design).
    pub fn clearances(&self) -> Vec<Clearance> {
        clearances(self)
    }
}

fn clearances(rocket: &Rocket) -> Vec<Clearance> {
    let (parts, fills) = (&rocket.design.parts, &rocket.fills);
    let mut out = Vec::new();
    for (k, (c, effect)) in rocket.characteristics.iter().zip(&rocket.effects).enumerate() {
        let (Effect::PartTilt { parts: group, .. } | Effect::PartOffset { parts: group }) = effect else { continue };
        let Some((at_limit, _, limit)) = limit_move(c, effect) else { continue };
        for &i in group {
            let Some(p) = Shape::of(&parts[i]) else { continue };
            // A fill whose case stays put moves the case's bore: only the wall is its question.
            let bore_of = fills.iter().find(|f| f.fill == i && !group.contains(&f.container)).map(|f| f.container);
            let neighbours: Vec<usize> = match bore_of {
                Some(container) => vec![container],
                None => (0..parts.len()).filter(|j| !group.contains(j)).collect(),
            };
            for j in neighbours {
                let Some(q) = Shape::of(&parts[j]) else { continue };
                for (relation, gap) in relations(&p, &q, bore_of == Some(j)) {
                    let (ideal_m, _) = gap(at_limit.scaled(0.0));
                    let (at_limit_m, station_m) = gap(at_limit);
                    if !at_limit_m.is_finite() {
                        continue;
                    }
                    let fits_up_to = if at_limit_m >= 0.0 { limit } else { limit * largest_fraction(&gap, at_limit) };
                    out.push(Clearance { characteristic: k, part: i, neighbour: j, relation, station_m, ideal_m, at_limit_m, fits_up_to });
                }
            }
        }
    }
    out
}

/// The largest fraction of the move at which the gap stays open (bisection; the gap shrinks as the
/// move grows over the range of real limits).
fn largest_fraction(gap: &Gap, full: Move) -> f64 {
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if gap(full.scaled(mid)).0 >= 0.0 { lo = mid } else { hi = mid }
    }
    lo
}

/// Refuses a design in which a part would pass into another at its characteristic's limit.
pub(super) fn check(rocket: &Rocket) -> Result<(), ValidationError> {
    let parts = &rocket.design.parts;
    let Some(worst) = clearances(rocket).into_iter().filter(|c| c.at_limit_m < 0.0).min_by(|a, b| a.at_limit_m.total_cmp(&b.at_limit_m))
    else {
        return Ok(());
    };
    let c = &rocket.characteristics[worst.characteristic];
    let (_, field, limit) = limit_move(c, &rocket.effects[worst.characteristic]).expect("only moves have clearances");
    let unit = c.unit.as_str();
    let (part, other) = (&parts[worst.part].name, &parts[worst.neighbour].name);
    let how = match &rocket.effects[worst.characteristic] {
        Effect::PartTilt { pivot_station_m, .. } => format!("tilted about {} m", Shown(*pivot_station_m)),
        _ => "offset".into(),
    };
    let what = match worst.relation {
        Relation::Bore => format!("{part:?} ({how}) would pass {:.2} mm into {other:?}", -worst.at_limit_m * 1e3),
        Relation::Face => format!("the face of {part:?} ({how}) would pass {:.2} mm into {other:?}", -worst.at_limit_m * 1e3),
        Relation::Wall => {
            format!("the bore that {part:?} fills ({how}) would cut {:.2} mm through the wall of {other:?}", -worst.at_limit_m * 1e3)
        }
    };
    let field = format!("characteristics[{}].{field}", worst.characteristic);
    let at = format!("at its limit of {} {unit}, {what} at {} m aft of the nose", Shown(limit), short(worst.station_m));
    if worst.ideal_m < TOUCHING_M {
        return Err(ValidationError::new(
            field,
            format!(
                "{at}: the two touch with no error, so any error moves one into the other; move them together (list both in its parts) or give the part room"
            ),
        ));
    }
    Err(ValidationError::new(
        field,
        format!(
            "{at}: the clearance there is {:.2} mm with no error, and the parts fit up to ±{} {unit}; tighten the limits, move the pivot, or give \
             the part room",
            worst.ideal_m * 1e3,
            Shown(round_down(worst.fits_up_to))
        ),
    ))
}

/// A clearance with no error below this is contact (the design's radii equal to rounding): 1 µm,
/// far below any machined gap.
const TOUCHING_M: f64 = 1e-6;

/// Three significant figures, rounded towards zero (a limit quoted as fitting must fit; the
/// bisection's last bit is not a reason to quote 10.4 for 10.5).
fn round_down(x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    let x = x * (1.0 + 1e-9);
    let scale = 10f64.powi(2 - x.log10().floor() as i32);
    (x * scale).floor() / scale
}

/// A station to the millimetre, without trailing zeros.
fn short(x: f64) -> String {
    let s = format!("{x:.3}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}
