//! A firing table: the ranges an engineer observed at given quadrant elevations, and where they were
//! measured the times of flight and the speeds at the end of the burn, read from CSV or JSON and
//! checked where it enters. A bad value is refused with its place (`row 4, range_m` in a CSV, the
//! file's line with the header as row 1; `points[2].range_m` in JSON), so nothing half-read is fitted.
//!
//! # CSV
//! A header is required, with exactly these column names in any order: `elevation_deg` and
//! `range_m` (required), `time_of_flight_s` and `burnout_speed_m_s` (optional: the column may be
//! absent, or a row's cell empty). Blank rows are skipped; a byte-order mark is skipped.
//!
//! # The rules, and why
//! - an elevation within [0.5°, 85°], the launcher's own limits ([`MIN_QE_DEG`], [`MAX_QE_DEG`]),
//!   inside (0°, 90°): below 0.5° the rocket drops off the tube, and the attitude's Euler angles are
//!   singular at 90°;
//! - ranges, times and speeds finite and > 0;
//! - at least as many observations as the fit has parameters (2), and at least 2 distinct
//!   elevations: at one elevation a longer range can be had from less drag or from more impulse
//!   alike, so one elevation cannot separate the drag from the impulse;
//! - below 45° the range rises with the elevation (a rocket's maximum-range elevation is above
//!   that; tolplan's reference rocket's is 48–50°): a range that falls there is a mistyped row,
//!   and a fit through it would be nonsense. Repeated rounds at one elevation are compared by their
//!   mean;
//! - at most [`MAX_POINTS`] points: the fit flies each 12–15 times (a request's fit stays well
//!   within its time limit).

use serde::{Deserialize, Serialize};

use crate::error::{Shown, ValidationError, invalid};
use crate::flight::scenario::{MAX_QE_DEG, MIN_QE_DEG};

/// The columns of a firing table, in the order tolplan writes them.
pub const COLUMNS: [&str; 4] = ["elevation_deg", "range_m", "time_of_flight_s", "burnout_speed_m_s"];
/// Most points a table may have (each is flown by every evaluation of the fit).
pub const MAX_POINTS: usize = 100;
/// Below this elevation the range must rise with the elevation, degrees.
pub const RISING_BELOW_DEG: f64 = 45.0;
/// The number of parameters fitted (the drag form factor and the specific impulse).
pub const PARAMETER_COUNT: usize = 2;

/// One observed round (or the mean of rounds) at one elevation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FiringPoint {
    /// Quadrant elevation of the launcher, degrees.
    pub elevation_deg: f64,
    /// Range along the line of fire, m.
    pub range_m: f64,
    /// From ignition to the impact, s, if measured.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time_of_flight_s: Option<f64>,
    /// Speed at the end of the burn, m/s, if measured.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub burnout_speed_m_s: Option<f64>,
}

/// What a point may give: each is one observation of the fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    Range,
    TimeOfFlight,
    BurnoutSpeed,
}

impl Quantity {
    pub const ALL: [Quantity; 3] = [Quantity::Range, Quantity::TimeOfFlight, Quantity::BurnoutSpeed];

    /// Its column in a table.
    pub fn column(self) -> &'static str {
        match self {
            Quantity::Range => "range_m",
            Quantity::TimeOfFlight => "time_of_flight_s",
            Quantity::BurnoutSpeed => "burnout_speed_m_s",
        }
    }

    /// Its unit, for the messages and the printed answer.
    pub fn unit(self) -> &'static str {
        match self {
            Quantity::Range => "m",
            Quantity::TimeOfFlight => "s",
            Quantity::BurnoutSpeed => "m/s",
        }
    }
}

impl FiringPoint {
    /// The observed value of `q`, if the point gives it.
    pub fn observed(&self, q: Quantity) -> Option<f64> {
        match q {
            Quantity::Range => Some(self.range_m),
            Quantity::TimeOfFlight => self.time_of_flight_s,
            Quantity::BurnoutSpeed => self.burnout_speed_m_s,
        }
    }
}

/// Where the points came from, for the messages: CSV lines or a JSON array.
#[derive(Debug, Clone, PartialEq)]
enum Places {
    Csv(Vec<u64>),
    Json,
}

/// A checked firing table.
#[derive(Debug, Clone, PartialEq)]
pub struct FiringTable {
    points: Vec<FiringPoint>,
    places: Places,
}

impl FiringTable {
    /// The points of a JSON body (`{"points": [...]}`), checked (fields `points[i].<column>`).
    pub fn from_points(points: Vec<FiringPoint>) -> Result<Self, ValidationError> {
        let table = Self { points, places: Places::Json };
        table.check()?;
        Ok(table)
    }

    /// A CSV table (see the module's documentation), checked (fields `row N, <column>`).
    pub fn from_csv(text: &str) -> Result<Self, ValidationError> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let mut reader = csv::ReaderBuilder::new().trim(csv::Trim::All).flexible(true).from_reader(text.as_bytes());
        let header: Vec<String> = match reader.headers() {
            Ok(h) => h.iter().map(str::to_string).collect(),
            Err(e) => return invalid("row 1", format!("is not a CSV header: {e}")),
        };
        if header.iter().all(String::is_empty) {
            return invalid("row 1", format!("is empty: give a header ({})", COLUMNS.join(",")));
        }
        let mut index = [None; 4];
        for (i, h) in header.iter().enumerate() {
            let Some(k) = COLUMNS.iter().position(|c| c == h) else {
                return invalid(
                    format!("row 1, column {}", i + 1),
                    format!("{h:?} is not a column of a firing table (they are {}; the first two are required)", COLUMNS.join(", ")),
                );
            };
            if index[k].is_some() {
                return invalid(format!("row 1, column {}", i + 1), format!("{h:?} is given twice"));
            }
            index[k] = Some(i);
        }
        for k in 0..2 {
            if index[k].is_none() {
                return invalid(
                    "row 1",
                    format!("has no {:?} column (a firing table needs {} and {})", COLUMNS[k], COLUMNS[0], COLUMNS[1]),
                );
            }
        }
        // The file's line of a record, from its byte offset past any blank lines before it (the
        // reader's own count and offset include the blank lines it skipped).
        let bytes = text.as_bytes();
        let line_at = |p: Option<&csv::Position>| {
            let mut at = p.map_or(0, |p| p.byte() as usize).min(bytes.len());
            while at < bytes.len() && matches!(bytes[at], b'\n' | b'\r') {
                at += 1;
            }
            bytes[..at].iter().filter(|b| **b == b'\n').count() as u64 + 1
        };
        let (mut points, mut lines) = (Vec::new(), Vec::new());
        for record in reader.records() {
            let record = record.map_err(|e| {
                let line = line_at(e.position());
                ValidationError::new(format!("row {line}"), format!("is not a CSV row: {e}"))
            })?;
            let line = line_at(record.position());
            if record.iter().all(str::is_empty) {
                continue;
            }
            if record.len() != header.len() {
                let hint = if record.len() > header.len() { " (is a comma used as the decimal mark? Write 1234.5)" } else { "" };
                return invalid(format!("row {line}"), format!("has {} cells where the header has {}{hint}", record.len(), header.len()));
            }
            if points.len() == MAX_POINTS {
                return invalid(format!("row {line}"), format!("is past the {MAX_POINTS}th point: a table may have at most {MAX_POINTS}"));
            }
            let cell = |k: usize| -> Result<Option<f64>, ValidationError> {
                let Some(i) = index[k] else { return Ok(None) };
                let (raw, field) = (&record[i], format!("row {line}, {}", COLUMNS[k]));
                if raw.is_empty() {
                    return if k < 2 { invalid(field, "is empty: every row needs its elevation and its range") } else { Ok(None) };
                }
                match raw.parse::<f64>() {
                    Ok(v) if v.is_finite() => Ok(Some(v)),
                    Ok(v) => invalid(field, format!("must be a finite number (got {})", Shown(v))),
                    Err(_) => invalid(field, format!("must be a number (got {:?})", raw.chars().take(40).collect::<String>())),
                }
            };
            let (elevation_deg, range_m) = (cell(0)?.unwrap_or(f64::NAN), cell(1)?.unwrap_or(f64::NAN));
            points.push(FiringPoint { elevation_deg, range_m, time_of_flight_s: cell(2)?, burnout_speed_m_s: cell(3)? });
            lines.push(line);
        }
        let table = Self { points, places: Places::Csv(lines) };
        table.check()?;
        Ok(table)
    }

    pub fn points(&self) -> &[FiringPoint] {
        &self.points
    }

    /// Point `i`'s place: `row 4` in a CSV, `points[2]` in JSON.
    pub fn row(&self, i: usize) -> String {
        match &self.places {
            Places::Csv(lines) => format!("row {}", lines.get(i).copied().unwrap_or(0)),
            Places::Json => format!("points[{i}]"),
        }
    }

    /// The field of point `i`'s `column`: `row 4, range_m` or `points[2].range_m`.
    pub fn field(&self, i: usize, column: &str) -> String {
        match &self.places {
            Places::Csv(_) => format!("{}, {column}", self.row(i)),
            Places::Json => format!("points[{i}].{column}"),
        }
    }

    /// The field of the table as a whole: `firing_table` for a CSV, `points` in JSON.
    pub fn whole(&self) -> &'static str {
        match &self.places {
            Places::Csv(_) => "firing_table",
            Places::Json => "points",
        }
    }

    /// The number of observations: every range, time of flight and burn-out speed given.
    pub fn observations(&self) -> usize {
        self.points.iter().map(|p| Quantity::ALL.iter().filter(|q| p.observed(**q).is_some()).count()).sum()
    }

    /// The distinct elevations, ascending.
    pub fn elevations_deg(&self) -> Vec<f64> {
        let mut e: Vec<f64> = self.points.iter().map(|p| p.elevation_deg).collect();
        e.sort_by(f64::total_cmp);
        e.dedup();
        e
    }

    fn check(&self) -> Result<(), ValidationError> {
        for (i, p) in self.points.iter().enumerate() {
            let e = p.elevation_deg;
            if !(e.is_finite() && e > 0.0 && e < 90.0) {
                return invalid(self.field(i, COLUMNS[0]), format!("must be a quadrant elevation in (0, 90) degrees (got {})", Shown(e)));
            }
            if !(MIN_QE_DEG..=MAX_QE_DEG).contains(&e) {
                return invalid(
                    self.field(i, COLUMNS[0]),
                    format!(
                        "must be from {MIN_QE_DEG}° to {MAX_QE_DEG}°, the elevations tolplan lays a launcher at (got {}): below, the rocket drops off the tube; at 90° the attitude's angles are singular",
                        Shown(e)
                    ),
                );
            }
            for q in Quantity::ALL {
                if let Some(v) = p.observed(q).filter(|v| !(v.is_finite() && *v > 0.0)) {
                    return invalid(self.field(i, q.column()), format!("must be a finite number > 0 {} (got {})", q.unit(), Shown(v)));
                }
            }
        }
        if self.points.is_empty() {
            return invalid(self.whole(), "has no points: give ranges at 2 elevations or more");
        }
        if self.points.len() > MAX_POINTS {
            return invalid(self.whole(), format!("has {} points: a table may have at most {MAX_POINTS}", self.points.len()));
        }
        let n = self.observations();
        if n < PARAMETER_COUNT {
            return invalid(
                self.whole(),
                format!(
                    "has {n} observation for {PARAMETER_COUNT} parameters (the drag form factor and the specific impulse): more parameters than points cannot be fitted"
                ),
            );
        }
        let elevations = self.elevations_deg();
        if elevations.len() < 2 {
            return invalid(
                self.whole(),
                format!(
                    "every point is at {}°: one elevation cannot separate the drag from the impulse (less drag or more impulse lengthen its range alike); give ranges at 2 elevations or more",
                    Shown(elevations[0])
                ),
            );
        }
        self.check_rising()
    }

    /// Below [`RISING_BELOW_DEG`], the (mean) range at each elevation exceeds the one below it.
    fn check_rising(&self) -> Result<(), ValidationError> {
        let groups: Vec<(f64, Vec<usize>)> = self
            .elevations_deg()
            .into_iter()
            .filter(|e| *e < RISING_BELOW_DEG)
            .map(|e| (e, (0..self.points.len()).filter(|i| self.points[*i].elevation_deg == e).collect()))
            .collect();
        let mean = |rows: &[usize]| rows.iter().map(|i| self.points[*i].range_m).sum::<f64>() / rows.len() as f64;
        let named = |rows: &[usize]| rows.iter().map(|i| self.row(*i)).collect::<Vec<_>>().join(" and ");
        for w in groups.windows(2) {
            let ((e0, rows0), (e1, rows1)) = (&w[0], &w[1]);
            let (r0, r1) = (mean(rows0), mean(rows1));
            if r1 <= r0 {
                let what = if rows0.len() == 1 && rows1.len() == 1 { "the range" } else { "the mean range" };
                return invalid(
                    self.field(rows1[0], COLUMNS[1]),
                    format!(
                        "{what} falls from {} m at {} ({}°) to {} m at {} ({}°): below {RISING_BELOW_DEG}° a rocket's range rises with the elevation; is an elevation or a range mistyped?",
                        Shown(r0),
                        named(rows0),
                        Shown(*e0),
                        Shown(r1),
                        named(rows1),
                        Shown(*e1)
                    ),
                );
            }
        }
        Ok(())
    }
}

/// A table as CSV with every column, one row per point, numbers as Rust writes them shortest
/// (they read back exactly); an absent value is an empty cell.
pub fn to_csv(points: &[FiringPoint]) -> String {
    let mut out = COLUMNS.join(",") + "\n";
    let cell = |v: Option<f64>| v.map(|v| v.to_string()).unwrap_or_default();
    for p in points {
        let row = [Some(p.elevation_deg), Some(p.range_m), p.time_of_flight_s, p.burnout_speed_m_s].map(cell);
        out += &row.join(",");
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(e: f64, r: f64) -> FiringPoint {
        FiringPoint { elevation_deg: e, range_m: r, time_of_flight_s: None, burnout_speed_m_s: None }
    }

    #[test]
    fn columns_come_in_any_order_and_optional_cells_may_be_empty() {
        let t = FiringTable::from_csv("\u{feff}range_m, burnout_speed_m_s ,elevation_deg\n9000,650,15\n\n12000,,25\n").unwrap();
        assert_eq!(t.points()[0], FiringPoint { burnout_speed_m_s: Some(650.0), ..p(15.0, 9000.0) });
        assert_eq!(t.points()[1], p(25.0, 12000.0));
        assert_eq!((t.observations(), t.row(1), t.field(1, "range_m")), (3, "row 4".to_string(), "row 4, range_m".to_string()));
        let back = FiringTable::from_csv(&to_csv(t.points())).unwrap();
        assert_eq!(back.points(), t.points());
    }

    #[test]
    fn bad_cells_are_refused_with_their_row_and_column() {
        let refused = |text: &str| FiringTable::from_csv(text).unwrap_err();
        let e = refused("elevation_deg,range_m\n10,8000\n20,abc\n");
        assert_eq!(e.field, "row 3, range_m");
        assert!(e.rule.contains("must be a number"), "{e}");
        assert_eq!(refused("elevation_deg,range_m\n10,8000\n20,inf\n").field, "row 3, range_m");
        assert_eq!(refused("elevation_deg,range_m\n10,8000\n95,9000\n").field, "row 3, elevation_deg");
        assert_eq!(refused("elevation_deg,range_m\n0,8000\n20,9000\n").field, "row 2, elevation_deg");
        assert_eq!(refused("elevation_deg,range_m\n10,-8000\n20,9000\n").field, "row 2, range_m");
        assert_eq!(refused("elevation_deg,range_m,time_of_flight_s\n10,8000,0\n20,9000,\n").field, "row 2, time_of_flight_s");
        assert_eq!(refused("elevation_deg,range_m,spin\n10,8000,1\n").field, "row 1, column 3");
        assert_eq!(refused("elevation_deg,range_m,range_m\n10,8000,1\n").field, "row 1, column 3");
        assert_eq!(refused("elevation_deg,time_of_flight_s\n10,30\n").field, "row 1");
        assert_eq!(refused("elevation_deg,range_m\n10,8000,3\n").field, "row 2");
        assert_eq!(refused("elevation_deg,range_m\n,8000\n").field, "row 2, elevation_deg");
    }

    #[test]
    fn one_elevation_or_too_few_observations_cannot_be_fitted() {
        let e = FiringTable::from_points(vec![p(30.0, 15000.0), p(30.0, 15100.0)]).unwrap_err();
        assert_eq!(e.field, "points");
        assert!(e.rule.contains("one elevation cannot separate the drag from the impulse"), "{e}");
        let e = FiringTable::from_points(vec![p(30.0, 15000.0)]).unwrap_err();
        assert!(e.rule.contains("more parameters than points"), "{e}");
        assert!(FiringTable::from_points(vec![]).unwrap_err().rule.contains("no points"));
    }

    #[test]
    fn a_range_that_falls_below_45_degrees_names_both_rows() {
        let e = FiringTable::from_csv("elevation_deg,range_m\n10,8000\n30,16000\n20,17000\n50,20000\n").unwrap_err();
        assert_eq!(e.field, "row 3, range_m");
        assert!(e.rule.contains("row 4 (20°)") && e.rule.contains("row 3 (30°)"), "{e}");
        // Above 45° it may fall (past the maximum range); repeated rounds are compared by their mean.
        FiringTable::from_points(vec![p(10.0, 8000.0), p(10.0, 8300.0), p(20.0, 8200.0), p(50.0, 20000.0), p(60.0, 19000.0)]).unwrap();
        let e = FiringTable::from_points(vec![p(10.0, 8000.0), p(10.0, 8500.0), p(20.0, 8200.0)]).unwrap_err();
        assert!(e.rule.contains("the mean range") && e.rule.contains("points[0] and points[1]"), "{e}");
    }
}
