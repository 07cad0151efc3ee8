//! QGroundControl missions: `.plan` files (JSON: `mission.items`, `plannedHomePosition`) and
//! `QGC WPL 110` text files (one tab-separated item per line: sequence, current, frame,
//! command, param1-param7, autocontinue). Both are lists of MAVLink mission items; what is
//! flown of them is in the parent module's docs.

use super::geodetic::Origin;
use super::{depth_of, Format, ImportOptions, Mission, Unsupported, Waypoint};
use crate::input::{InputError, InputErrorKind};
use serde::Deserialize;

/// `MAV_CMD_NAV_WAYPOINT`.
const NAV_WAYPOINT: u32 = 16;
/// `MAV_CMD_DO_CHANGE_SPEED`.
const DO_CHANGE_SPEED: u32 = 178;

/// The MAVLink name of command `id`, for messages.
fn command_name(id: u32) -> &'static str {
    match id {
        16 => "MAV_CMD_NAV_WAYPOINT",
        17 => "MAV_CMD_NAV_LOITER_UNLIM",
        18 => "MAV_CMD_NAV_LOITER_TURNS",
        19 => "MAV_CMD_NAV_LOITER_TIME",
        20 => "MAV_CMD_NAV_RETURN_TO_LAUNCH",
        21 => "MAV_CMD_NAV_LAND",
        22 => "MAV_CMD_NAV_TAKEOFF",
        82 => "MAV_CMD_NAV_SPLINE_WAYPOINT",
        93 => "MAV_CMD_NAV_DELAY",
        112 => "MAV_CMD_CONDITION_DELAY",
        115 => "MAV_CMD_CONDITION_YAW",
        177 => "MAV_CMD_DO_JUMP",
        178 => "MAV_CMD_DO_CHANGE_SPEED",
        181 => "MAV_CMD_DO_SET_RELAY",
        183 => "MAV_CMD_DO_SET_SERVO",
        203 => "MAV_CMD_DO_DIGICAM_CONTROL",
        206 => "MAV_CMD_DO_SET_CAM_TRIGG_DIST",
        2000 => "MAV_CMD_IMAGE_START_CAPTURE",
        2500 => "MAV_CMD_VIDEO_START_CAPTURE",
        _ => "a command",
    }
}

/// One mission item of either file format.
struct Item {
    /// Where it is in the file (`mission.items[3]`, `line 5`).
    at: String,
    command: u32,
    frame: u32,
    params: [Option<f64>; 7],
}

/// A `SimpleItem` of a `.plan` file (QGroundControl writes `null` for an unused parameter).
#[derive(Deserialize)]
struct SimpleItem {
    command: u32,
    frame: u32,
    params: Vec<Option<f64>>,
}

fn at_field(file: &str, field: &str, reason: impl Into<String>) -> InputError {
    InputError::invalid(field, reason).in_file(file)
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
                    at,
                    command: s.command,
                    frame: s.frame,
                    params,
                });
            }
            Some("ComplexItem") => unsupported.push(Unsupported {
                item: at,
                command: None,
                reason: format!(
                    "complex item {} is not flown (convert the pattern to waypoints in \
                     QGroundControl)",
                    it["complexItemType"]
                ),
            }),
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
        at: format!("line {line} (seq {seq})"),
        frame: int(2)?,
        command: int(3)?,
        params,
    };
    Ok((seq, item))
}

/// What the items add up to while they are read.
#[derive(Default)]
struct Acc {
    waypoints: Vec<Waypoint>,
    radii: Vec<f64>,
    cruise: Option<f64>,
    unsupported: Vec<Unsupported>,
    notes: Vec<String>,
}

/// The mission of `items` around the home position `home` (`[lat, lon, alt]`).
fn convert(
    items: &[Item],
    home: Option<[f64; 3]>,
    unsupported: Vec<Unsupported>,
    file: &str,
    format: Format,
    opts: &ImportOptions,
) -> Result<Mission, InputError> {
    let origin = match (opts.origin, home) {
        (Some(o), _) => o,
        (None, Some(h)) => {
            Origin::new(h[0], h[1]).map_err(|m| at_field(file, "home position", m))?
        }
        (None, None) => {
            return Err(InputError::whole(
                file,
                "the mission has no home position: give the NED origin (--origin LAT,LON)",
            ))
        }
    };
    let start = opts.start.unwrap_or_else(|| {
        home.map_or([0.0; 3], |h| {
            let ne = origin.north_east(h[0], h[1]);
            [ne[0], ne[1], 0.0]
        })
    });
    let mut acc = Acc {
        unsupported,
        ..Acc::default()
    };
    let home_alt = home.map_or(0.0, |h| h[2]);
    for it in items {
        match it.command {
            NAV_WAYPOINT => waypoint(it, &origin, home_alt, file, &mut acc)?,
            DO_CHANGE_SPEED => change_speed(it, &mut acc),
            c => acc.unsupported.push(Unsupported {
                item: it.at.clone(),
                command: Some(c),
                reason: format!("{} ({c}) is not flown", command_name(c)),
            }),
        }
    }
    finish(acc, file, format, origin, start, opts)
}

/// The mission from what the items gave.
fn finish(
    mut acc: Acc,
    file: &str,
    format: Format,
    origin: Origin,
    start: [f64; 3],
    opts: &ImportOptions,
) -> Result<Mission, InputError> {
    if acc.waypoints.is_empty() {
        return Err(InputError::whole(
            file,
            "the mission has no NAV_WAYPOINT item",
        ));
    }
    let r0 = acc.radii[0];
    let acceptance_radius_m = (r0 > 0.0 && acc.radii.iter().all(|r| *r == r0)).then_some(r0);
    if acceptance_radius_m.is_none() {
        acc.notes.push(
            "the waypoints give no common acceptance radius (param2): the scenario's default \
             is used"
                .into(),
        );
    }
    if acc.cruise.is_none() && opts.cruise_speed.is_none() {
        acc.notes
            .push("no DO_CHANGE_SPEED item: the scenario's default cruise speed is used".into());
    }
    Ok(Mission {
        file: file.to_string(),
        format,
        origin: Some(origin),
        start_m: start,
        waypoints: acc.waypoints,
        cruise_speed_mps: acc.cruise.or(opts.cruise_speed),
        acceptance_radius_m,
        final_heading_deg: None,
        unsupported: acc.unsupported,
        notes: acc.notes,
    })
}

/// A `NAV_WAYPOINT`: latitude, longitude and altitude in params 5-7, the acceptance radius in
/// param 2, the hold time in param 1.
fn waypoint(
    it: &Item,
    origin: &Origin,
    home_alt: f64,
    file: &str,
    acc: &mut Acc,
) -> Result<(), InputError> {
    let p = &it.params;
    let num = |k: usize, name: &str| {
        p[k].filter(|v| v.is_finite()).ok_or_else(|| {
            at_field(
                file,
                &it.at,
                format!("{name} (param{}) must be a number", k + 1),
            )
        })
    };
    let (lat, lon, alt) = (
        num(4, "latitude")?,
        num(5, "longitude")?,
        num(6, "altitude")?,
    );
    super::geodetic::check_lat_lon(lat, lon).map_err(|m| at_field(file, &it.at, m))?;
    let Some(depth) = depth_of(it.frame, alt, home_alt) else {
        acc.unsupported.push(Unsupported {
            item: it.at.clone(),
            command: Some(it.command),
            reason: format!(
                "frame {} is not supported (use a global or relative-altitude frame; terrain \
                 frames need a terrain model)",
                it.frame
            ),
        });
        return Ok(());
    };
    if depth < 0.0 {
        let reason = format!(
            "altitude {alt} m is {:.2} m above the surface (ArduSub gives depth as a negative \
             altitude)",
            -depth
        );
        return Err(at_field(file, &it.at, reason));
    }
    if p[0].is_some_and(|h| h > 0.0) {
        acc.notes
            .push(format!("{}: the hold time (param1) is not flown", it.at));
    }
    let ne = origin.north_east(lat, lon);
    acc.radii.push(p[1].unwrap_or(0.0));
    acc.waypoints.push(Waypoint {
        ned_m: [ne[0], ne[1], depth],
        item: it.at.clone(),
    });
    Ok(())
}

/// A `DO_CHANGE_SPEED` (speed in param 2, m/s): the first one sets the cruise speed; a later
/// different one cannot be flown (a scenario has one cruise speed).
fn change_speed(it: &Item, acc: &mut Acc) {
    let speed = it.params[1].filter(|v| v.is_finite() && *v > 0.0);
    let reason = match (acc.cruise, speed) {
        (None, Some(u)) => {
            acc.cruise = Some(u);
            return;
        }
        (Some(u0), Some(u)) if u == u0 => return,
        (Some(u0), Some(u)) => format!(
            "a change of the cruise speed from {u0} to {u} m/s: a scenario has one cruise speed"
        ),
        (_, None) => "no positive speed (param2)".to_string(),
    };
    acc.unsupported.push(Unsupported {
        item: it.at.clone(),
        command: Some(it.command),
        reason: format!("{} ({}): {reason}", command_name(it.command), it.command),
    });
}
