//! QGroundControl missions: `.plan` files (JSON: `mission.items`, `plannedHomePosition`) and
//! `QGC WPL 110` text files (one tab-separated item per line: sequence, current, frame,
//! command, param1-param7, autocontinue). Both are lists of MAVLink mission items, read here
//! and turned into a mission by [`super::items`]; what is flown of them is in the parent
//! module's docs.

use super::items::{at_field, convert, Item};
use super::{Format, ImportOptions, Mission, Unsupported};
use crate::input::{InputError, InputErrorKind};
use serde::Deserialize;

/// A `SimpleItem` of a `.plan` file (QGroundControl writes `null` for an unused parameter).
#[derive(Deserialize)]
struct SimpleItem {
    command: u32,
    frame: u32,
    params: Vec<Option<f64>>,
}

/// Parse a `.plan` file.
pub fn parse_plan(text: &str, file: &str, opts: &ImportOptions) -> Result<Mission, InputError> {
    let v: serde_json::Value = serde_json::from_str(text).map_err(|e| InputError {
        kind: InputErrorKind::Parse,
        file: Some(file.to_string()),
        line: Some(e.line()),
        column: Some(e.column()),
        field: None,
        reason: format!("not a QGroundControl plan (JSON): {e}"),
    })?;
    if v["fileType"] != "Plan" {
        return Err(at_field(file, "fileType", "must be \"Plan\""));
    }
    let items = v["mission"]["items"]
        .as_array()
        .ok_or_else(|| at_field(file, "mission.items", "missing or not a list"))?;
    let home = plan_home(&v["mission"]["plannedHomePosition"], file)?;
    let mut parsed = Vec::new();
    let mut unsupported = Vec::new();
    for (i, it) in items.iter().enumerate() {
        let at = format!("mission.items[{i}]");
        match it["type"].as_str() {
            Some("SimpleItem") => {
                let s: SimpleItem = serde_json::from_value(it.clone())
                    .map_err(|e| at_field(file, &at, e.to_string()))?;
                let mut params = [None; 7];
                for (k, p) in s.params.iter().take(7).enumerate() {
                    params[k] = *p;
                }
                parsed.push(Item {
                    index: i,
                    at,
                    command: s.command,
                    frame: s.frame,
                    params,
                });
            }
            Some("ComplexItem") => unsupported.push((
                i,
                Unsupported {
                    item: at,
                    command: None,
                    reason: format!(
                        "complex item {} is not flown (convert the pattern to waypoints in \
                         QGroundControl)",
                        it["complexItemType"]
                    ),
                },
            )),
            _ => return Err(at_field(file, &format!("{at}.type"), "unknown item type")),
        }
    }
    convert(&parsed, home, unsupported, file, Format::QgcPlan, opts)
}

/// `plannedHomePosition`: `[lat, lon, alt]`, or absent.
fn plan_home(v: &serde_json::Value, file: &str) -> Result<Option<[f64; 3]>, InputError> {
    if v.is_null() {
        return Ok(None);
    }
    let field = "mission.plannedHomePosition";
    let h: Vec<f64> = serde_json::from_value(v.clone())
        .map_err(|_| at_field(file, field, "expected [latitude, longitude, altitude]"))?;
    match h.as_slice() {
        [lat, lon, alt] => Ok(Some([*lat, *lon, *alt])),
        _ => Err(at_field(
            file,
            field,
            "expected [latitude, longitude, altitude]",
        )),
    }
}

/// Parse a `QGC WPL 110` file; the item of sequence 0 is the home position.
pub fn parse_wpl(text: &str, file: &str, opts: &ImportOptions) -> Result<Mission, InputError> {
    let mut lines = text.lines().enumerate();
    let header = lines.next().map_or("", |(_, l)| l.trim());
    if !header.starts_with("QGC WPL 110") {
        return Err(wpl_error(
            file,
            1,
            None,
            "the first line must be `QGC WPL 110`",
        ));
    }
    let mut home = None;
    let mut items = Vec::new();
    for (n, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let (seq, item) = wpl_item(line, n + 1, file)?;
        if seq == 0 {
            let p = item.params;
            home = Some([
                p[4].unwrap_or(0.0),
                p[5].unwrap_or(0.0),
                p[6].unwrap_or(0.0),
            ]);
        } else {
            items.push(item);
        }
    }
    convert(&items, home, Vec::new(), file, Format::QgcWpl, opts)
}

fn wpl_error(file: &str, line: usize, field: Option<&str>, reason: &str) -> InputError {
    InputError {
        kind: InputErrorKind::Parse,
        file: Some(file.to_string()),
        line: Some(line),
        column: None,
        field: field.map(String::from),
        reason: reason.to_string(),
    }
}

/// The columns of a WPL line.
const WPL_COLUMNS: [&str; 12] = [
    "seq",
    "current",
    "frame",
    "command",
    "param1",
    "param2",
    "param3",
    "param4",
    "param5 (latitude)",
    "param6 (longitude)",
    "param7 (altitude)",
    "autocontinue",
];

/// One WPL line (number `line`): its sequence number and item.
fn wpl_item(text: &str, line: usize, file: &str) -> Result<(usize, Item), InputError> {
    let cols: Vec<&str> = text.split('\t').map(str::trim).collect();
    let cols: Vec<&str> = if cols.len() == 12 {
        cols
    } else {
        text.split_whitespace().collect()
    };
    if cols.len() != 12 {
        let reason = format!("expected 12 tab-separated columns, got {}", cols.len());
        return Err(wpl_error(file, line, None, &reason));
    }
    let int = |k: usize| -> Result<u32, InputError> {
        cols[k].parse().map_err(|_| {
            wpl_error(
                file,
                line,
                Some(WPL_COLUMNS[k]),
                "not a non-negative integer",
            )
        })
    };
    let mut params = [None; 7];
    for (k, p) in params.iter_mut().enumerate() {
        let v: f64 = cols[4 + k]
            .parse()
            .map_err(|_| wpl_error(file, line, Some(WPL_COLUMNS[4 + k]), "not a number"))?;
        *p = Some(v);
    }
    let seq = int(0)? as usize;
    let item = Item {
        index: line,
        at: format!("line {line} (seq {seq})"),
        frame: int(2)?,
        command: int(3)?,
        params,
    };
    Ok((seq, item))
}
