//! RASP `.eng` thrust curves, the format RocketPy and OpenRocket read:
//!
//! ```text
//! ; comment lines start with a semicolon (and a semicolon starts a comment anywhere)
//! TP122 122 1700 0 20.5 46.2 tolplan
//! 0.02 9000
//! ...
//! 1.90 0
//! ```
//!
//! One header line, `name diameter_mm length_mm delays propellant_mass_kg total_mass_kg
//! manufacturer` (seven fields separated by white space; `delays` is free text such as `0`,
//! `3-5-7` or `P`), then one `time_s thrust_n` pair a line, the times increasing and the last point
//! at zero thrust. The format leaves out the ignition point (0 s, 0 N); RocketPy and OpenRocket add
//! it when the first time is after 0, and so does this reader ([`ThrustImport::leading_zero_added`]
//! says so). One motor a file: a second header is refused.

use super::thrust_import::{Point, ThrustImport, number};
use crate::error::{Shown, ValidationError, invalid};

/// The header's fields, in order.
pub const HEADER_FIELDS: [&str; 7] = ["name", "diameter_mm", "length_mm", "delays", "propellant_mass_kg", "total_mass_kg", "manufacturer"];

/// The rule a header breaks: its seven fields, named.
fn header_rule() -> String {
    format!("the header line gives seven fields separated by spaces: {}", HEADER_FIELDS.join(" "))
}

/// The header's propellant mass, kg, after checking every number of the header.
fn header(line: usize, fields: &[&str]) -> Result<f64, ValidationError> {
    if fields.len() == 2 && fields.iter().all(|f| f.parse::<f64>().is_ok()) {
        return invalid(format!("line {line}"), format!("is a thrust point, but the file has no header before it: {}", header_rule()));
    }
    if fields.len() != HEADER_FIELDS.len() {
        return invalid(format!("line {line}"), format!("{} (got {})", header_rule(), fields.len()));
    }
    let at = |i: usize| format!("line {line}, {}", HEADER_FIELDS[i]);
    let positive = |i: usize| {
        let v = number(fields[i], &at(i))?;
        if v > 0.0 { Ok(v) } else { invalid(at(i), format!("must be > 0 (got {})", Shown(v))) }
    };
    positive(1)?;
    positive(2)?;
    let propellant_kg = positive(4)?;
    let total_kg = positive(5)?;
    if total_kg < propellant_kg {
        return invalid(
            at(5),
            format!("the loaded motor ({} kg) cannot weigh less than its propellant ({} kg)", Shown(total_kg), Shown(propellant_kg)),
        );
    }
    Ok(propellant_kg)
}

/// The file's motor, checked and summed. Refused with the line (`line 7, time_s`) and the rule: no
/// header, a header without its seven fields or with a number that is not one, fewer than two
/// points, a point that is not two finite numbers, times that do not increase, a negative thrust, a
/// last point above zero thrust, a second motor.
pub fn parse(text: &str) -> Result<ThrustImport, ValidationError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut name_and_mass: Option<(String, f64)> = None;
    let mut points = Vec::new();
    let mut last_line = 1;
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        last_line = line;
        let content = raw.split(';').next().unwrap_or_default().trim();
        if content.is_empty() {
            continue;
        }
        let fields: Vec<&str> = content.split_whitespace().collect();
        if name_and_mass.is_none() {
            name_and_mass = Some((fields[0].to_string(), header(line, &fields)?));
            continue;
        }
        if fields.len() == HEADER_FIELDS.len() && fields[0].parse::<f64>().is_err() {
            return invalid(format!("line {line}"), "starts a second motor: this import reads one motor a file");
        }
        if fields.len() != 2 {
            return invalid(
                format!("line {line}"),
                format!("a thrust point is two numbers, time_s thrust_n (got {} fields)", fields.len()),
            );
        }
        points.push(Point {
            line,
            time_s: number(fields[0], &format!("line {line}, time_s"))?,
            thrust_n: number(fields[1], &format!("line {line}, thrust_n"))?,
        });
    }
    let Some((name, propellant_kg)) = name_and_mass else {
        return invalid(format!("line {last_line}"), format!("the file holds no motor (it is empty or all comments): {}", header_rule()));
    };
    ThrustImport::from_points(name, &points, Some(propellant_kg), true, last_line)
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = "; a made-up motor\n; second comment\nT1 122 1700 0-3 2.0 4.5 maker\n0.1 100 ; rise\n0.5 80\n1.0 0\n";

    #[test]
    fn a_good_file_is_read_with_its_header_and_its_leading_zero() {
        let imp = parse(GOOD).unwrap();
        assert_eq!((imp.name.as_str(), imp.propellant_mass_kg, imp.points, imp.leading_zero_added), ("T1", Some(2.0), 3, true));
        assert_eq!(imp.burn_time_s, 1.0);
        // 0.1·100/2 + 0.4·180/2 + 0.5·80/2 = 5 + 36 + 20.
        assert!((imp.total_impulse_n_s - 61.0).abs() < 1e-12, "{imp:?}");
        assert_eq!(imp.profile.time_fraction, vec![0.0, 0.1, 0.5, 1.0]);
        assert_eq!(imp.profile.relative_thrust, vec![0.0, 1.0, 0.8, 0.0]);
        // A file that starts at (0, 0) itself gets nothing added; a BOM and CRLF line ends are read.
        let own = parse("\u{feff}T1 122 1700 P 2 4.5 maker\r\n0 0\r\n0.1 100\r\n1 0\r\n").unwrap();
        assert!(!own.leading_zero_added);
        assert_eq!(own.points, 3);
    }

    #[test]
    fn each_refusal_names_its_line_and_rule() {
        let cases = [
            ("", "line 1", "holds no motor"),
            ("; only a comment\n\n", "line 2", "holds no motor"),
            ("0.1 100\n1.0 0\n", "line 1", "no header"),
            ("T1 122 1700 0 2.0 maker\n0.1 100\n1 0\n", "line 1", "seven fields"),
            ("T1 122 1700 0 2.0 4.5 maker extra\n0.1 100\n1 0\n", "line 1", "(got 8)"),
            ("T1 wide 1700 0 2.0 4.5 maker\n0.1 100\n1 0\n", "line 1, diameter_mm", "must be a number"),
            ("T1 122 1700 0 -2 4.5 maker\n0.1 100\n1 0\n", "line 1, propellant_mass_kg", "> 0"),
            ("T1 122 1700 0 2 1.5 maker\n0.1 100\n1 0\n", "line 1, total_mass_kg", "less than its propellant"),
            ("T1 122 1700 0 2 4.5 maker\n1 0\n", "line 2", "at least 2 points"),
            ("T1 122 1700 0 2 4.5 maker\n", "line 1", "at least 2 points"),
            ("T1 122 1700 0 2 4.5 maker\n0.1 100\n0.5 x\n1 0\n", "line 3, thrust_n", "must be a number (got \"x\")"),
            ("T1 122 1700 0 2 4.5 maker\n0.1 100\nNaN 5\n1 0\n", "line 3, time_s", "finite"),
            ("T1 122 1700 0 2 4.5 maker\n0.1 100\n0.5 80 3\n1 0\n", "line 3", "two numbers"),
            ("T1 122 1700 0 2 4.5 maker\n0.5 100\n0.4 80\n1 0\n", "line 3, time_s", "must increase"),
            ("T1 122 1700 0 2 4.5 maker\n0.5 100\n0.5 80\n1 0\n", "line 3, time_s", "must increase"),
            ("T1 122 1700 0 2 4.5 maker\n0.1 100\n0.5 -80\n1 0\n", "line 3, thrust_n", ">= 0"),
            ("T1 122 1700 0 2 4.5 maker\n0.1 100\n1 20\n", "line 3, thrust_n", "zero thrust"),
            ("T1 122 1700 0 2 4.5 maker\n0.1 100\n1 0\nT2 122 1700 0 2 4.5 maker\n0.1 100\n1 0\n", "line 4", "second motor"),
        ];
        for (text, field, rule) in cases {
            let e = parse(text).unwrap_err();
            assert_eq!(e.field, field, "{text:?}: {e}");
            assert!(e.rule.contains(rule), "{text:?}: {e}");
        }
    }
}
