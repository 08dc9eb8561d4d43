//! Measurement sets: the engineer's measured parts, one series per characteristic, read from CSV or
//! JSON and checked where they enter. A bad value is refused with its row and column (`row 14,
//! nozzle`), so nothing half-read is ever stored.
//!
//! # CSV
//! Two layouts, told apart by the header:
//! - **long**: `characteristic,value` and optionally `subgroup`, `time`, `unit`, `part`, in any
//!   order. One row per measured value.
//! - **wide**: one column per characteristic (optionally `subgroup`, `time` and `part` columns),
//!   one row per part. A header may carry the unit in brackets, `nozzle [deg]`, which is checked.
//!
//! A `part` column (a serial number) is allowed in both and not read.
//!
//! A characteristic's name says how a tilt or offset was measured (see [`Form`]): `nozzle` is the
//! signed value δ, `nozzle:magnitude` its size (runout), and `nozzle:x` with `nozzle:y` its two
//! components in a pair of perpendicular planes (in the long layout the k-th `:x` row pairs with the
//! k-th `:y` row).
//!
//! Rows are in production order (the control chart's order). A byte-order mark is skipped. A file
//! whose header is separated by semicolons is read as the European spreadsheet export: `;` between
//! cells and a decimal comma (`0,05`). In a comma-separated file a decimal comma splits its cell,
//! and the row is refused for having more cells than the header, with that reason.

use std::collections::BTreeMap;

use serde::de::{self, Deserializer, MapAccess, Visitor};
use serde::{Deserialize, Serialize};

use crate::error::{Shown, ValidationError, invalid};
use crate::rocket::Characteristic;

/// How a characteristic was measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Form {
    /// The signed value per part, in the characteristic's unit: for a tilt, δ in the plane of its
    /// largest reading, which is the model's δ directly.
    Signed,
    /// The size of a tilt or offset only (runout, against a one-sided upper limit): |δ|, which is
    /// half-normal under the model.
    Magnitude,
    /// Two perpendicular components of a tilt or offset: the magnitude is √(x² + y²).
    Components,
}

impl Form {
    /// The column-name suffix of the CSV layouts.
    fn suffix(self) -> &'static str {
        match self {
            Form::Signed => "",
            Form::Magnitude => ":magnitude",
            Form::Components => ":x/:y",
        }
    }
}

/// One characteristic's measured values, in production order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Series {
    pub form: Form,
    /// The signed values or the magnitudes; for [`Form::Components`], the x components.
    pub values: Vec<f64>,
    /// [`Form::Components`]: the y components, one per x.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub y: Option<Vec<f64>>,
    /// A subgroup label per value, if the parts were measured in subgroups.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub subgroups: Option<Vec<String>>,
    /// A time (as written) per value, if the file gave one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub times: Option<Vec<String>>,
}

impl Series {
    /// The values the statistics read: the signed values, or the magnitudes (components combined).
    pub fn sample(&self) -> Vec<f64> {
        match (&self.form, &self.y) {
            (Form::Components, Some(y)) => self.values.iter().zip(y).map(|(x, y)| x.hypot(*y)).collect(),
            _ => self.values.clone(),
        }
    }

    /// The sizes of consecutive subgroups, in the order the labels first appear (values regrouped
    /// by label, keeping row order within each), or `None` without subgroups.
    pub fn subgroup_order(&self) -> Option<(Vec<usize>, Vec<usize>)> {
        let labels = self.subgroups.as_ref()?;
        let mut groups: Vec<(&str, Vec<usize>)> = Vec::new();
        for (i, l) in labels.iter().enumerate() {
            match groups.iter_mut().find(|(g, _)| *g == l) {
                Some((_, idx)) => idx.push(i),
                None => groups.push((l, vec![i])),
            }
        }
        let sizes = groups.iter().map(|(_, idx)| idx.len()).collect();
        let order = groups.into_iter().flat_map(|(_, idx)| idx).collect();
        Some((sizes, order))
    }
}

/// The measured series of a design's characteristics, by name. Not every characteristic need be
/// measured; a mix says which ones it takes from a set. This is also the stored form (serde), which
/// is not the request body's ([`WireSet`]).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct MeasurementSet(pub BTreeMap<String, Series>);

impl MeasurementSet {
    /// Checks the set against the design's characteristics: every name known, the form allowed
    /// for the kind, at least two values, not all equal, subgroups of one not mixed with larger
    /// ones. `at(name, i)` names the place of value `i` of `name` in the input (a CSV row or a JSON
    /// path), for the messages.
    pub fn check(&self, list: &[Characteristic], at: &dyn Fn(&str, usize) -> String) -> Result<(), ValidationError> {
        if self.0.is_empty() {
            return invalid("measurements", "give at least one characteristic's measured values");
        }
        for (name, s) in &self.0 {
            let field = at(name, usize::MAX);
            let Some(c) = list.iter().find(|c| &c.name == name) else {
                let names: Vec<&str> = list.iter().map(|c| c.name.as_str()).collect();
                return invalid(field, format!("{name:?} is not a characteristic of the design (they are {})", names.join(", ")));
            };
            if s.form != Form::Signed && !c.kind.is_vector() {
                return invalid(
                    field,
                    format!(
                        "{name} is a {} characteristic, a signed value; only tilts and offsets may be given as {} ({name}{})",
                        c.kind.as_str(),
                        if s.form == Form::Magnitude { "a magnitude" } else { "two components" },
                        s.form.suffix()
                    ),
                );
            }
            let columns: &[(&str, &[f64])] = match &s.y {
                Some(y) => &[(":x", &s.values), (":y", y)],
                None => &[("", &s.values)],
            };
            for (suffix, values) in columns {
                if let Some(i) = values.iter().position(|v| !v.is_finite()) {
                    return invalid(at(name, i), format!("{name}{suffix} must be a finite number (got {})", Shown(values[i])));
                }
            }
            if s.form == Form::Magnitude
                && let Some(i) = s.values.iter().position(|v| *v < 0.0)
            {
                return invalid(at(name, i), format!("{name}:magnitude must be ≥ 0 (got {})", Shown(s.values[i])));
            }
            if s.form == Form::Components && s.y.is_none() {
                return invalid(field, format!("{name}:x has no {name}:y: give both components of every part"));
            }
            if let Some(y) = &s.y
                && y.len() != s.values.len()
            {
                return invalid(
                    field,
                    format!("{name}:x has {} values and {name}:y {}: give both components of every part", s.values.len(), y.len()),
                );
            }
            for (what, len) in [("subgroups", s.subgroups.as_ref().map(Vec::len)), ("times", s.times.as_ref().map(Vec::len))] {
                if let Some(len) = len.filter(|l| *l != s.values.len()) {
                    return invalid(field.clone(), format!("{name} has {} values but {len} {what}: give one per value", s.values.len()));
                }
            }
            let sample = s.sample();
            if sample.iter().map(|v| v * v).sum::<f64>().is_infinite() {
                return invalid(field, format!("{name}'s values are too large to square and sum in a double: no part measures that"));
            }
            if sample.len() < 2 {
                return invalid(field, format!("{name} has {} value; a spread needs at least 2", sample.len()));
            }
            if sample.iter().all(|v| *v == sample[0]) {
                return invalid(
                    field,
                    format!(
                        "every {name} value is {}: the spread is 0, so no Cp can be computed (is the gauge's resolution too coarse?)",
                        Shown(sample[0])
                    ),
                );
            }
            if let Some((sizes, order)) = s.subgroup_order()
                && sizes.contains(&1)
                && sizes.iter().any(|n| *n > 1)
            {
                let mut start = 0;
                for n in &sizes {
                    if *n == 1 {
                        let i = order[start];
                        let label = &s.subgroups.as_ref().expect("subgroups")[i];
                        return invalid(
                            at(name, i),
                            format!(
                                "subgroup {label:?} of {name} has 1 value among larger subgroups: give it its partners, or give no subgroups"
                            ),
                        );
                    }
                    start += n;
                }
            }
        }
        Ok(())
    }
}

/// A set as a request body gives it, by characteristic: `{"nozzle": [0.01, -0.02, ...]}` for
/// signed values, or an object `{"values" | "magnitudes" | "components": [...], "subgroups"?:
/// [...], "times"?: [...]}` where `components` is `[[x, y], ...]`. A name given twice is refused.
/// [`WireSet::into_set`] checks it against the design.
#[derive(Debug, Default)]
pub struct WireSet(BTreeMap<String, SeriesJson>);

impl<'de> Deserialize<'de> for WireSet {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct SetVisitor;
        impl<'de> Visitor<'de> for SetVisitor {
            type Value = WireSet;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("an object of measured series by characteristic")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<WireSet, A::Error> {
                let mut out = BTreeMap::new();
                while let Some(name) = map.next_key::<String>()? {
                    if out.contains_key(&name) {
                        return Err(de::Error::custom(format!("\"{name}\" {}", crate::error::GIVEN_TWICE)));
                    }
                    out.insert(name, map.next_value()?);
                }
                Ok(WireSet(out))
            }
        }
        d.deserialize_map(SetVisitor)
    }
}

#[derive(Debug, Deserialize)]
#[serde(untagged, expecting = "an array of numbers, or an object with one of values, magnitudes or components")]
enum SeriesJson {
    Plain(Vec<f64>),
    Full(FullSeries),
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FullSeries {
    #[serde(default)]
    values: Option<Vec<f64>>,
    #[serde(default)]
    magnitudes: Option<Vec<f64>>,
    #[serde(default)]
    components: Option<Vec<[f64; 2]>>,
    #[serde(default)]
    subgroups: Option<Vec<Label>>,
    #[serde(default)]
    times: Option<Vec<String>>,
}

/// A subgroup label: a string or a whole number.
#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum Label {
    Text(String),
    Number(i64),
}

impl WireSet {
    /// The set, checked against the design's characteristics (fields `measurements.<name>` and
    /// `measurements.<name>[i]`).
    pub fn into_set(self, list: &[Characteristic]) -> Result<MeasurementSet, ValidationError> {
        let mut set = MeasurementSet::default();
        for (name, s) in self.0 {
            let series = match s {
                SeriesJson::Plain(values) => Series { form: Form::Signed, values, y: None, subgroups: None, times: None },
                SeriesJson::Full(f) => {
                    let subgroups = f.subgroups.map(|l| {
                        l.into_iter()
                            .map(|l| match l {
                                Label::Text(t) => t,
                                Label::Number(n) => n.to_string(),
                            })
                            .collect()
                    });
                    let (form, values, y) = match (f.values, f.magnitudes, f.components) {
                        (Some(v), None, None) => (Form::Signed, v, None),
                        (None, Some(m), None) => (Form::Magnitude, m, None),
                        (None, None, Some(c)) => {
                            (Form::Components, c.iter().map(|p| p[0]).collect(), Some(c.iter().map(|p| p[1]).collect()))
                        }
                        _ => return invalid(format!("measurements.{name}"), "give exactly one of values, magnitudes and components"),
                    };
                    Series { form, values, y, subgroups, times: f.times }
                }
            };
            set.0.insert(name, series);
        }
        let at = |name: &str, i: usize| {
            if i == usize::MAX { format!("measurements.{name}") } else { format!("measurements.{name}[{i}]") }
        };
        set.check(list, &at)?;
        Ok(set)
    }
}

/// One column's meaning in a CSV header.
#[derive(Debug, Clone, PartialEq)]
enum Column {
    Characteristic,
    Value,
    Subgroup,
    Time,
    Unit,
    /// A part's number or serial, kept by the file only (not read).
    Part,
    /// Wide layout: a characteristic's series (name, form, `:y` for the second component), with
    /// the unit given in its header, if any.
    Series {
        name: String,
        form: Form,
        second: bool,
        unit: Option<String>,
    },
}

/// A characteristic cell or wide header, `nozzle`, `nozzle:magnitude`, `nozzle:x`, `nozzle:y`: the
/// name, the form, and whether it is the y component.
fn series_name(cell: &str) -> Result<(String, Form, bool), String> {
    let (name, suffix) = match cell.split_once(':') {
        None => return Ok((cell.to_string(), Form::Signed, false)),
        Some(split) => split,
    };
    match suffix {
        "magnitude" => Ok((name.to_string(), Form::Magnitude, false)),
        "x" => Ok((name.to_string(), Form::Components, false)),
        "y" => Ok((name.to_string(), Form::Components, true)),
        other => Err(format!("{cell:?}: {other:?} is not a form (give name, name:magnitude, or name:x with name:y)")),
    }
}

/// A number as a cell writes it (with a decimal comma in a semicolon-separated file).
fn number(cell: &str, decimal_comma: bool) -> Option<f64> {
    let text = if decimal_comma { cell.replace(',', ".") } else { cell.to_string() };
    text.parse::<f64>().ok()
}

/// Where each value came from: (characteristic, value index) → CSV row.
type Rows = BTreeMap<String, Vec<u64>>;

/// Reads a CSV set in either layout (see the module's documentation) and checks it against the
/// design's characteristics. Every message names the row (the file's line, the header being
/// row 1) and the column.
pub fn from_csv(text: &str, list: &[Characteristic]) -> Result<MeasurementSet, ValidationError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let header_line = text.lines().next().unwrap_or("");
    let semicolons = header_line.contains(';') && !header_line.contains(',');
    let delimiter = if semicolons { b';' } else { b',' };
    let mut reader = csv::ReaderBuilder::new().delimiter(delimiter).trim(csv::Trim::All).flexible(true).from_reader(text.as_bytes());
    let header: Vec<String> = match reader.headers() {
        Ok(h) => h.iter().map(str::to_string).collect(),
        Err(e) => return invalid("row 1", format!("is not a CSV header: {e}")),
    };
    if header.iter().all(String::is_empty) {
        return invalid("row 1", "is empty: give a header (characteristic,value,... or one column per characteristic)");
    }
    let columns = header.iter().enumerate().map(|(i, h)| header_column(h, i)).collect::<Result<Vec<_>, _>>()?;
    // The same series twice, whatever units its headers give.
    let same = |a: &Column, b: &Column| match (a, b) {
        (Column::Series { name: n, form: f, second: s, .. }, Column::Series { name: m, form: g, second: t, .. }) => (n, f, s) == (m, g, t),
        _ => a == b,
    };
    for (i, c) in columns.iter().enumerate() {
        if columns[..i].iter().any(|o| same(o, c)) {
            return invalid(format!("row 1, column {}", i + 1), format!("{:?} is given twice", header[i]));
        }
    }
    let long = columns.contains(&Column::Characteristic) || columns.contains(&Column::Value);
    if long {
        for (name, what) in [(Column::Characteristic, "characteristic"), (Column::Value, "value")] {
            if !columns.contains(&name) {
                return invalid(
                    "row 1",
                    format!("has no {what:?} column (the long layout is characteristic,value[,subgroup][,time][,unit])"),
                );
            }
        }
        if let Some(i) = columns.iter().position(|c| matches!(c, Column::Series { .. })) {
            return invalid(
                format!("row 1, {}", header[i]),
                "is not a column of the long layout (characteristic, value, subgroup, time, unit, part)",
            );
        }
    } else {
        if let Some(i) = columns.iter().position(|c| *c == Column::Unit) {
            return invalid(
                format!("row 1, column {}", i + 1),
                "a wide file gives units in its headers (nozzle [deg]), not in a unit column",
            );
        }
        if !columns.iter().any(|c| matches!(c, Column::Series { .. })) {
            return invalid("row 1", "names no characteristic (give characteristic,value,... or one column per characteristic)");
        }
        for (i, col) in columns.iter().enumerate() {
            if let Column::Series { name, unit, .. } = col {
                let c = known(list, name, &format!("row 1, {}", header[i]))?;
                if let Some(unit) = unit {
                    check_unit(c, unit, &format!("row 1, {}", header[i]))?;
                }
            }
        }
    }
    let mut set = MeasurementSet::default();
    let mut rows: Rows = BTreeMap::new();
    // The y components of the long layout, until they are paired with their x.
    let mut pending_y: BTreeMap<String, (Vec<f64>, Vec<u64>)> = BTreeMap::new();
    for record in reader.records() {
        let record = record.map_err(|e| {
            let line = e.position().map_or(0, |p| p.line());
            ValidationError::new(format!("row {line}"), format!("is not a CSV row: {e}"))
        })?;
        let line = record.position().map_or(0, |p| p.line());
        if record.iter().all(str::is_empty) {
            continue;
        }
        if record.len() != header.len() {
            let hint = if !semicolons && record.len() > header.len() {
                " (is a comma used as the decimal mark? Write 0.05, or separate the cells with semicolons)"
            } else {
                ""
            };
            return invalid(format!("row {line}"), format!("has {} cells where the header has {}{hint}", record.len(), header.len()));
        }
        if let Some(col) = record.iter().position(|cell| cell.chars().any(char::is_control)) {
            return invalid(
                format!("row {line}, {}", header[col]),
                "must not hold control characters (NUL, tabs, line breaks inside a cell)",
            );
        }
        let cell = |c: &Column| columns.iter().position(|x| x == c).map(|i| &record[i]);
        // An empty subgroup or time: none for this value (the long layout's other series may have
        // them); a series must then have none at all, which `push` checks.
        let subgroup = cell(&Column::Subgroup).filter(|c| !c.is_empty()).map(str::to_string);
        let time = cell(&Column::Time).filter(|c| !c.is_empty()).map(str::to_string);
        if !long && columns.contains(&Column::Subgroup) && subgroup.is_none() {
            return invalid(format!("row {line}, subgroup"), "is empty: give every row its subgroup, or leave out the column");
        }
        if long {
            let name_cell = cell(&Column::Characteristic).unwrap_or_default();
            if name_cell.is_empty() {
                return invalid(format!("row {line}, characteristic"), "is empty: name the characteristic measured");
            }
            let (name, form, second) =
                series_name(name_cell).map_err(|r| ValidationError::new(format!("row {line}, characteristic"), r))?;
            let c = known(list, &name, &format!("row {line}, characteristic"))?;
            if let Some(unit) = cell(&Column::Unit).filter(|u| !u.is_empty()) {
                check_unit(c, unit, &format!("row {line}, unit"))?;
            }
            let raw = cell(&Column::Value).unwrap_or_default();
            let v = value(raw, semicolons, &format!("row {line}, value"))?;
            if second {
                let (ys, lines) = pending_y.entry(name).or_default();
                ys.push(v);
                lines.push(line);
                continue;
            }
            push(&mut set, &mut rows, &name, form, v, subgroup, time, line, &format!("row {line}, characteristic"))?;
        } else {
            for (i, col) in columns.iter().enumerate() {
                let Column::Series { name, form, second, .. } = col else { continue };
                let v = value(&record[i], semicolons, &format!("row {line}, {}", header[i]))?;
                if *second {
                    let (ys, lines) = pending_y.entry(name.clone()).or_default();
                    ys.push(v);
                    lines.push(line);
                } else {
                    push(&mut set, &mut rows, name, *form, v, subgroup.clone(), time.clone(), line, &format!("row 1, {}", header[i]))?;
                }
            }
        }
    }
    for (name, (ys, lines)) in pending_y {
        match set.0.get_mut(&name) {
            Some(s) if s.form == Form::Components => {
                if ys.len() != s.values.len() {
                    let line = lines.get(s.values.len()).or(lines.last()).copied().unwrap_or(1);
                    return invalid(
                        format!("row {line}, {name}:y"),
                        format!("{name}:x has {} values and {name}:y {}: give both components of every part", s.values.len(), ys.len()),
                    );
                }
                s.y = Some(ys);
            }
            _ => {
                return invalid(format!("row {}, {name}:y", lines[0]), format!("{name}:y has no {name}:x: give both components"));
            }
        }
    }
    let place = |name: &str, i: usize| -> String {
        match rows.get(name).and_then(|r| if i == usize::MAX { r.first() } else { r.get(i) }) {
            Some(_) if i == usize::MAX && !long => format!("column {name}"),
            Some(line) => format!("row {line}, {name}"),
            None => format!("column {name}"),
        }
    };
    set.check(list, &place)?;
    Ok(set)
}

fn header_column(h: &str, i: usize) -> Result<Column, ValidationError> {
    let field = || format!("row 1, column {}", i + 1);
    Ok(match h.to_ascii_lowercase().as_str() {
        "characteristic" => Column::Characteristic,
        "value" => Column::Value,
        "subgroup" => Column::Subgroup,
        "time" => Column::Time,
        "unit" => Column::Unit,
        "part" => Column::Part,
        "" => return invalid(field(), "is an empty column name"),
        _ => {
            let (name, unit) = match h.split_once('[') {
                Some((n, u)) => (n.trim(), Some(u.trim_end_matches(']').trim().to_string())),
                None => (h.trim(), None),
            };
            let (name, form, second) = series_name(name).map_err(|r| ValidationError::new(field(), r))?;
            Column::Series { name, form, second, unit }
        }
    })
}

fn known<'a>(list: &'a [Characteristic], name: &str, field: &str) -> Result<&'a Characteristic, ValidationError> {
    list.iter().find(|c| c.name == name).ok_or_else(|| {
        let names: Vec<&str> = list.iter().map(|c| c.name.as_str()).collect();
        ValidationError::new(field, format!("{name:?} is not a characteristic of the design (they are {})", names.join(", ")))
    })
}

fn check_unit(c: &Characteristic, unit: &str, field: &str) -> Result<(), ValidationError> {
    let expected = c.unit.as_str();
    let same = unit.eq_ignore_ascii_case(expected) || (expected == "percent" && unit == "%");
    if same { Ok(()) } else { invalid(field, format!("{unit:?} is not the unit of {} ({expected}): give values in {expected}", c.name)) }
}

fn value(raw: &str, decimal_comma: bool, field: &str) -> Result<f64, ValidationError> {
    if raw.is_empty() {
        return invalid(field, "is empty: every part needs a value (leave out the row, or the column, of what was not measured)");
    }
    match number(raw, decimal_comma) {
        Some(v) if v.is_finite() => Ok(v),
        Some(v) => invalid(field, format!("must be a finite number (got {})", Shown(v))),
        None => invalid(field, format!("must be a number (got {raw:?})")),
    }
}

/// Appends a value to its series, refusing a second form for the same characteristic.
#[allow(clippy::too_many_arguments)]
fn push(
    set: &mut MeasurementSet,
    rows: &mut Rows,
    name: &str,
    form: Form,
    v: f64,
    subgroup: Option<String>,
    time: Option<String>,
    line: u64,
    field: &str,
) -> Result<(), ValidationError> {
    let s = set.0.entry(name.to_string()).or_insert_with(|| Series {
        form,
        values: Vec::new(),
        y: None,
        subgroups: subgroup.as_ref().map(|_| Vec::new()),
        times: time.as_ref().map(|_| Vec::new()),
    });
    if s.form != form {
        return invalid(
            field,
            format!("{name} is given both as {} and as {}: give one form per set", s.form.suffix_name(), form.suffix_name()),
        );
    }
    if s.subgroups.is_some() != subgroup.is_some() || s.times.is_some() != time.is_some() {
        let what = if s.subgroups.is_some() != subgroup.is_some() { "subgroup" } else { "time" };
        let row = field.split(',').next().unwrap_or(field);
        return invalid(format!("{row}, {what}"), format!("give every value of {name} a {what}, or none"));
    }
    s.values.push(v);
    if let (Some(all), Some(g)) = (s.subgroups.as_mut(), subgroup) {
        all.push(g);
    }
    if let (Some(all), Some(t)) = (s.times.as_mut(), time) {
        all.push(t);
    }
    rows.entry(name.to_string()).or_default().push(line);
    Ok(())
}

impl Form {
    fn suffix_name(self) -> &'static str {
        match self {
            Form::Signed => "signed values",
            Form::Magnitude => "magnitudes",
            Form::Components => "components",
        }
    }
}

/// The set in the long CSV layout, with a unit column: [`from_csv`] reads it back to the same set.
pub fn to_csv(set: &MeasurementSet, list: &[Characteristic]) -> String {
    let subgroups = set.0.values().any(|s| s.subgroups.is_some());
    let times = set.0.values().any(|s| s.times.is_some());
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header = vec!["characteristic", "value"];
    header.extend(subgroups.then_some("subgroup"));
    header.extend(times.then_some("time"));
    header.push("unit");
    // Writing to memory cannot fail; a cell the writer refuses would be a bug, shown as an empty file.
    let _ = w.write_record(&header);
    for (name, s) in &set.0 {
        let unit = list.iter().find(|c| &c.name == name).map_or("", |c| c.unit.as_str());
        let columns: Vec<(String, &Vec<f64>)> = match (&s.form, &s.y) {
            (Form::Components, Some(y)) => vec![(format!("{name}:x"), &s.values), (format!("{name}:y"), y)],
            (Form::Magnitude, _) => vec![(format!("{name}:magnitude"), &s.values)],
            _ => vec![(name.clone(), &s.values)],
        };
        for (label, values) in columns {
            for (i, v) in values.iter().enumerate() {
                let mut row = vec![label.clone(), format!("{v}")];
                if subgroups {
                    row.push(s.subgroups.as_ref().map_or(String::new(), |g| g[i].clone()));
                }
                if times {
                    row.push(s.times.as_ref().map_or(String::new(), |t| t[i].clone()));
                }
                row.push(unit.to_string());
                let _ = w.write_record(&row);
            }
        }
    }
    String::from_utf8(w.into_inner().unwrap_or_default()).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rocket::reference_design;

    fn list() -> Vec<Characteristic> {
        reference_design().characteristics
    }

    fn refused(text: &str) -> ValidationError {
        from_csv(text, &list()).unwrap_err()
    }

    #[test]
    fn long_and_wide_layouts_read_the_same_set() {
        let long = "characteristic,value,subgroup,unit\nnozzle,0.01,1,deg\nnozzle,-0.02,1,deg\nnozzle,0.03,2,deg\nnozzle,0.00,2,deg\n\
                    warhead,0.1,1,deg\nwarhead,-0.1,1,deg\nwarhead,0.2,2,deg\nwarhead,0.05,2,deg\n";
        let wide = "subgroup,nozzle [deg],warhead\n1,0.01,0.1\n1,-0.02,-0.1\n2,0.03,0.2\n2,0.00,0.05\n";
        let (a, b) = (from_csv(long, &list()).unwrap(), from_csv(wide, &list()).unwrap());
        assert_eq!(a, b);
        assert_eq!(a.0["nozzle"].subgroup_order().unwrap().0, vec![2, 2]);
        // The long CSV written back reads as the same set.
        assert_eq!(from_csv(&to_csv(&a, &list()), &list()).unwrap(), a);
    }

    #[test]
    fn tilts_may_be_magnitudes_or_two_components() {
        let set = from_csv("nozzle:x,nozzle:y,warhead:magnitude\n0.03,0.04,0.1\n0.06,0.08,0.2\n0.01,0.0,0.05\n", &list()).unwrap();
        let nozzle = &set.0["nozzle"];
        assert_eq!(nozzle.form, Form::Components);
        let m = nozzle.sample();
        assert!((m[0] - 0.05).abs() < 1e-15 && (m[1] - 0.1).abs() < 1e-15, "{m:?}");
        assert_eq!(set.0["warhead"].form, Form::Magnitude);
        let long = from_csv(&to_csv(&set, &list()), &list()).unwrap();
        assert_eq!(long, set);
        let json: WireSet = serde_json::from_str(
            r#"{"nozzle": {"components": [[0.03, 0.04], [0.06, 0.08], [0.01, 0]]}, "warhead": {"magnitudes": [0.1, 0.2, 0.05]}}"#,
        )
        .unwrap();
        assert_eq!(json.into_set(&list()).unwrap(), set);
    }

    #[test]
    fn bom_and_semicolons_with_decimal_commas_are_read() {
        let set = from_csv("\u{feff}characteristic;value\nnozzle;0,01\nnozzle;-0,02\n", &list()).unwrap();
        assert_eq!(set.0["nozzle"].values, vec![0.01, -0.02]);
    }

    #[test]
    fn bad_files_name_the_row_and_the_column() {
        let cases: [(&str, &str, &str); 14] = [
            ("characteristic,value\nnozzle,0.01\nnozzle,abc\n", "row 3, value", "must be a number"),
            ("characteristic,value\nnozzle,0.01\nnozzle,NaN\n", "row 3, value", "finite"),
            ("nozzle\n0.01\ninf\n", "row 3, nozzle", "finite"),
            ("characteristic,value\nnozzle,0.01\nfins,0.02\n", "row 3, characteristic", "not a characteristic"),
            ("nozzle,fins\n0.01,0.2\n0.02,0.1\n", "row 1, fins", "not a characteristic"),
            ("nozzle,warhead\n0.01,0.2\n0.02,\n", "row 3, warhead", "is empty"),
            ("characteristic,value\nnozzle,0.01\n", "row 2, nozzle", "at least 2"),
            ("characteristic,value\nnozzle,0.01\nnozzle,0.01\n", "row 2, nozzle", "spread is 0"),
            ("characteristic,value,subgroup\nnozzle,0.01,a\nnozzle,0.02,a\nnozzle,0.03,b\n", "row 4, nozzle", "subgroup \"b\""),
            ("characteristic,value,unit\nnozzle,0.01,deg\nnozzle,0.02,mm\n", "row 3, unit", "not the unit"),
            ("characteristic,value\nnozzle,0,01\nnozzle,0.02\n", "row 2", "decimal mark"),
            ("nozzle:magnitude\n0.01\n-0.02\n", "row 3, nozzle", "≥ 0"),
            ("characteristic,value\nnozzle:x,0.03\nnozzle:x,0.01\n", "row 2, nozzle", "has no nozzle:y"),
            ("nozzle:magnitude\n0.01\n1e308\n", "column nozzle", "too large"),
        ];
        for (text, field, rule) in cases {
            let e = refused(text);
            assert_eq!(e.field, field, "{text:?}: {e}");
            assert!(e.rule.contains(rule), "{text:?}: {e}");
        }
        // A scalar kind has no magnitude (the reference design has only tilts: use a made-up list).
        let mut l = list();
        l[0].kind = crate::rocket::characteristic::Kind::PartMass;
        l[0].unit = crate::rocket::characteristic::Unit::Kg;
        let e = from_csv("warhead:magnitude\n0.1\n0.2\n", &l).unwrap_err();
        assert!(e.rule.contains("only tilts and offsets"), "{e}");
    }

    #[test]
    fn json_sets_name_the_path() {
        let read = |s: &str| {
            serde_json::from_str::<WireSet>(s).map_err(|e| e.to_string()).and_then(|w| w.into_set(&list()).map_err(|e| e.to_string()))
        };
        assert!(read(r#"{"nozzle": [0.01, 0.02], "nozzle": [0.1, 0.2]}"#).unwrap_err().contains("given twice"));
        assert_eq!(read(r#"{"nozzle": [0.01, 0.01]}"#).unwrap_err().split(':').next().unwrap(), "measurements.nozzle");
        assert!(read(r#"{"nozzle": {"values": [0.01, 0.02], "magnitudes": [0.1, 0.2]}}"#).unwrap_err().contains("exactly one"));
        assert!(read(r#"{"nozzle": {"values": [0.01, 0.02], "subgroups": [1]}}"#).unwrap_err().contains("1 subgroups"));
        assert!(read(r#"{"fins": [0.01, 0.02]}"#).unwrap_err().starts_with("measurements.fins"));
        assert!(read(r#"{}"#).unwrap_err().contains("at least one"));
        let ok = read(r#"{"nozzle": {"values": [0.01, 0.02, 0.03, 0.04], "subgroups": [1, 1, 2, 2]}}"#).unwrap();
        assert_eq!(ok.0["nozzle"].subgroups.as_ref().unwrap(), &["1", "1", "2", "2"]);
    }
}
