//! Thrust curves as CSV, as RocketPy reads them: two comma-separated columns, time in seconds and
//! thrust in newtons, one point a row, with an optional header row (a first row whose cells are not
//! numbers, such as `time_s,thrust_n`). Blank lines are skipped. The times increase; unlike a
//! `.eng` file the last point need not be at zero thrust (the curve then stops at its last time, as
//! RocketPy's does), and a (0 s, 0 N) point is put first when the file starts after ignition.

use super::thrust_import::{Point, ThrustImport, number};
use crate::error::{ValidationError, invalid};

/// A cell without its spaces and, for a header written by a spreadsheet, its quotes.
fn cell(raw: &str) -> &str {
    let t = raw.trim();
    t.strip_prefix('"').and_then(|c| c.strip_suffix('"')).unwrap_or(t)
}

/// The file's curve, named `name` (a CSV carries no name), checked and summed. Refused with the line
/// (`line 4, thrust_n`) and the rule: a row without exactly two cells, a cell that is not a finite
/// number, fewer than two points, times that do not increase, a negative thrust.
pub fn parse(text: &str, name: &str) -> Result<ThrustImport, ValidationError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut points = Vec::new();
    let mut last_line = 1;
    let mut first_row = true;
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        last_line = line;
        if raw.trim().is_empty() {
            continue;
        }
        let cells: Vec<&str> = raw.split(',').map(cell).collect();
        let header = first_row && cells.iter().all(|c| c.parse::<f64>().is_err());
        first_row = false;
        if cells.len() != 2 {
            let what = if header { "the header names two columns, time and thrust" } else { "a row holds two cells, time_s,thrust_n" };
            return invalid(format!("line {line}"), format!("{what}, separated by a comma (got {} cells)", cells.len()));
        }
        if header {
            continue;
        }
        points.push(Point {
            line,
            time_s: number(cells[0], &format!("line {line}, time_s"))?,
            thrust_n: number(cells[1], &format!("line {line}, thrust_n"))?,
        });
    }
    ThrustImport::from_points(name.to_string(), &points, None, false, last_line)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_with_or_without_its_header_gives_the_same_curve() {
        let with = parse("\u{feff}\"Time (s)\", \"Thrust (N)\"\r\n0.1,100\r\n\r\n0.5, 80\r\n1.0,0\r\n", "m").unwrap();
        let without = parse("0.1,100\n0.5,80\n1.0,0\n", "m").unwrap();
        assert_eq!(with, without);
        assert_eq!((with.points, with.leading_zero_added, with.propellant_mass_kg), (3, true, None));
        assert!((with.total_impulse_n_s - 61.0).abs() < 1e-12, "{with:?}");
        // It may end at full thrust.
        assert_eq!(parse("0,10\n2,10\n", "flat").unwrap().total_impulse_n_s, 20.0);
    }

    #[test]
    fn each_refusal_names_its_line_and_rule() {
        let cases = [
            ("", "line 1", "at least 2 points"),
            ("time_s,thrust_n\n", "line 1", "at least 2 points"),
            ("time_s,thrust_n\n0.1,100\n", "line 2", "at least 2 points"),
            ("time;thrust\n0.1;100\n1;0\n", "line 1", "the header names two columns"),
            ("time_s,thrust_n,extra\n0.1,100\n1,0\n", "line 1", "(got 3 cells)"),
            ("0.1,100\n0.5;80\n1,0\n", "line 2", "two cells"),
            ("0.1,100\n0.5,eighty\n1,0\n", "line 2, thrust_n", "must be a number (got \"eighty\")"),
            ("0.1,100\ninf,80\n1,0\n", "line 2, time_s", "finite"),
            ("0.1,abc\n1,0\n", "line 1, thrust_n", "must be a number"),
            ("0.1,100\n0.05,80\n1,0\n", "line 2, time_s", "must increase"),
            ("0.1,100\n0.5,-1\n1,0\n", "line 2, thrust_n", ">= 0"),
            ("t,F\n-1,100\n1,0\n", "line 2, time_s", ">= 0"),
        ];
        for (text, field, rule) in cases {
            let e = parse(text, "m").unwrap_err();
            assert_eq!(e.field, field, "{text:?}: {e}");
            assert!(e.rule.contains(rule), "{text:?}: {e}");
        }
    }
}
