//! Cost tables as CSV, the form plants keep them in: one row per quality level,
//! `characteristic,level,cp,cost`, with optional `cpk` (empty for a centred process) and `currency`
//! columns, in any order. Rows of one characteristic may be anywhere; the table lists the
//! characteristics in the order they first appear and their levels in row order.

use super::{CostLevel, CostTable, StepCosts};
use crate::error::{ValidationError, invalid};

const REQUIRED: [&str; 4] = ["characteristic", "level", "cp", "cost"];
const OPTIONAL: [&str; 2] = ["cpk", "currency"];

/// Parses a CSV table; `currency` is used when the file has no `currency` column. A bad row is
/// refused with its line and column (`line 3, cp`); the table is then validated as any other, and a
/// rule it breaks is reported at the line of the level that breaks it.
pub fn from_csv(text: &str, currency: Option<&str>) -> Result<CostTable, ValidationError> {
    let mut reader = csv::ReaderBuilder::new().trim(csv::Trim::All).from_reader(text.as_bytes());
    let header: Vec<String> = match reader.headers() {
        Ok(h) => h.iter().map(str::to_ascii_lowercase).collect(),
        Err(e) => return invalid("line 1", format!("is not a CSV header: {e}")),
    };
    let column = |name: &str| header.iter().position(|h| h == name);
    for (i, h) in header.iter().enumerate() {
        if !REQUIRED.contains(&h.as_str()) && !OPTIONAL.contains(&h.as_str()) {
            return invalid(
                format!("line 1, column {}", i + 1),
                format!("{h:?} is not a column of a cost table (characteristic, level, cp, cost, and optionally cpk, currency)"),
            );
        }
        if header[..i].contains(h) {
            return invalid(format!("line 1, column {}", i + 1), format!("{h:?} is given twice"));
        }
    }
    let mut at = [0usize; 4];
    for (slot, name) in at.iter_mut().zip(REQUIRED) {
        *slot = column(name).ok_or_else(|| {
            ValidationError::new(
                "line 1",
                format!("has no {name:?} column (a cost table has characteristic, level, cp, cost, and optionally cpk, currency)"),
            )
        })?;
    }
    let (cpk_at, currency_at) = (column("cpk"), column("currency"));

    let mut steps: Vec<StepCosts> = Vec::new();
    let mut lines: Vec<Vec<u64>> = Vec::new();
    let mut found_currency: Option<String> = None;
    for row in reader.records() {
        let row = row.map_err(|e| {
            let line = e.position().map_or(0, |p| p.line());
            ValidationError::new(format!("line {line}"), format!("is not a CSV row: {e}"))
        })?;
        let line = row.position().map_or(0, |p| p.line());
        if row.iter().all(str::is_empty) {
            continue;
        }
        // A NUL or another control character is no part of a name, a level or a number: it would be
        // stored and shown as it is.
        if let Some(col) = row.iter().position(|cell| cell.chars().any(char::is_control)) {
            let name = header.get(col).map_or("a cell", String::as_str);
            return invalid(format!("line {line}, {name}"), "must not hold control characters (NUL, tabs, line breaks inside a cell)");
        }
        let field = |col: usize| row.get(col).unwrap_or("");
        let number = |col: usize, name: &str| -> Result<f64, ValidationError> {
            let s = field(col);
            s.parse::<f64>().map_err(|_| ValidationError::new(format!("line {line}, {name}"), format!("must be a number (got {s:?})")))
        };
        let cpk = match cpk_at.map(field) {
            None | Some("") => None,
            Some(_) => Some(number(cpk_at.unwrap(), "cpk")?),
        };
        if let Some(c) = currency_at.map(field) {
            match &found_currency {
                Some(f) if f != c => {
                    return invalid(format!("line {line}, currency"), format!("must be the same on every row ({f} above, {c} here)"));
                }
                _ => found_currency = Some(c.to_string()),
            }
        }
        let level = CostLevel { level: field(at[1]).to_string(), cp: number(at[2], "cp")?, cpk, cost: number(at[3], "cost")? };
        let name = field(at[0]);
        match steps.iter().position(|s| s.step == name) {
            Some(i) => {
                steps[i].levels.push(level);
                lines[i].push(line);
            }
            None => {
                steps.push(StepCosts { step: name.to_string(), levels: vec![level] });
                lines.push(vec![line]);
            }
        }
    }
    let currency = match (found_currency, currency) {
        (Some(c), _) => c,
        (None, Some(c)) => c.to_string(),
        (None, None) => return invalid("currency", "give a currency column, or the currency beside the file"),
    };
    let table = CostTable { currency, steps };
    table.validate().map_err(|e| at_line(e, &lines))?;
    Ok(table)
}

/// A rule broken at `steps[i].levels[j].f` (or `steps[i].step`), told at its CSV line.
fn at_line(e: ValidationError, lines: &[Vec<u64>]) -> ValidationError {
    let parse = |f: &str| -> Option<(u64, String)> {
        let rest = f.strip_prefix("steps[")?;
        let (i, rest) = rest.split_once(']')?;
        let i: usize = i.parse().ok()?;
        if rest == ".step" {
            return Some((*lines.get(i)?.first()?, "characteristic".into()));
        }
        let rest = rest.strip_prefix(".levels[")?;
        let (j, rest) = rest.split_once(']')?;
        let column = rest.strip_prefix('.')?;
        Some((*lines.get(i)?.get(j.parse::<usize>().ok()?)?, column.to_string()))
    };
    match parse(&e.field) {
        Some((line, column)) => ValidationError::new(format!("line {line}, {column}"), e.rule),
        None => e,
    }
}

/// The table as CSV, with the `cpk` column only when a level has one; the currency on every row.
pub fn to_csv(table: &CostTable) -> String {
    let with_cpk = table.steps.iter().flat_map(|s| &s.levels).any(|l| l.cpk.is_some());
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header = vec!["characteristic", "level", "cp", "cost"];
    if with_cpk {
        header.push("cpk");
    }
    header.push("currency");
    w.write_record(&header).expect("writing to memory");
    for s in &table.steps {
        for l in &s.levels {
            let mut row = vec![s.step.clone(), l.level.clone(), l.cp.to_string(), l.cost.to_string()];
            if with_cpk {
                row.push(l.cpk.map(|k| k.to_string()).unwrap_or_default());
            }
            row.push(table.currency.clone());
            w.write_record(&row).expect("writing to memory");
        }
    }
    String::from_utf8(w.into_inner().expect("writing to memory")).expect("CSV of UTF-8 fields")
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = "characteristic,level,cp,cost,cpk\n\
        nozzle,LQ,0.8335,40,\n\
        warhead,LQ,0.8335,10,\n\
        nozzle,SQ,1.165,95,1.0\n";

    #[test]
    fn a_control_character_in_a_cell_is_refused_with_its_line_and_column() {
        for (text, field) in [
            ("characteristic,level,cp,cost\nnoz\0zle,LQ,0.8335,40\n", "line 2, characteristic"),
            ("characteristic,level,cp,cost\nnozzle,L\u{7}Q,0.8335,40\n", "line 2, level"),
            ("characteristic,level,cp,cost\nnozzle,LQ,0.8335,40\nnozzle,\"S\nQ\",1.165,95\n", "line 3, level"),
        ] {
            let e = from_csv(text, Some("EUR")).unwrap_err();
            assert_eq!(e.field, field, "{text:?}: {e}");
            assert!(e.rule.contains("control characters"), "{e}");
        }
    }

    #[test]
    fn round_trips_through_csv() {
        let t = from_csv(TEXT, Some("EUR")).unwrap();
        assert_eq!(t.currency, "EUR");
        assert_eq!(t.steps.iter().map(|s| s.step.as_str()).collect::<Vec<_>>(), ["nozzle", "warhead"]);
        assert_eq!(t.levels("nozzle").unwrap()[1], CostLevel { level: "SQ".into(), cp: 1.165, cpk: Some(1.0), cost: 95.0 });
        assert_eq!(from_csv(&to_csv(&t), None).unwrap(), t);
        // Column order and case do not matter; the currency may be a column.
        let other = "Cost,CP,Level,Characteristic,Currency\n40,0.8335,LQ,nozzle,EUR\n";
        assert_eq!(from_csv(other, None).unwrap().levels("nozzle").unwrap()[0].cost, 40.0);
    }

    #[test]
    fn refusals_name_the_line_and_the_column() {
        let field = |text: &str| from_csv(text, Some("EUR")).unwrap_err().field;
        assert_eq!(field("characteristic,level,cp\nnozzle,LQ,1\n"), "line 1");
        assert_eq!(field("characteristic,level,cp,cost,colour\n"), "line 1, column 5");
        assert_eq!(field("characteristic,level,cp,cost\nnozzle,LQ,high,4\n"), "line 2, cp");
        assert_eq!(field("characteristic,level,cp,cost\nnozzle,LQ,1,4\nnozzle,SQ,0.01,4\n"), "line 3, cp");
        assert_eq!(field("characteristic,level,cp,cost\nnozzle,LQ,1,4\nnozzle,LQ,2,4\n"), "line 3, level");
        assert_eq!(field("characteristic,level,cp,cost\nNozzle,LQ,1,4\n"), "line 2, characteristic");
        assert_eq!(field("characteristic,level,cp,cost,cpk\nnozzle,LQ,1,4,1.5\n"), "line 2, cpk");
        assert_eq!(field("characteristic,level,cp,cost,currency\nnozzle,LQ,1,4,EUR\nwarhead,LQ,1,4,USD\n"), "line 3, currency");
        assert_eq!(from_csv("characteristic,level,cp,cost\nnozzle,LQ,1,4\n", None).unwrap_err().field, "currency");
    }
}
