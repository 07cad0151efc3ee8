//! UUV Simulator waypoint files (`uuv_control_utils`, `WaypointSet.read_from_file`): YAML with
//! `inertial_frame_id` (`world`, ENU, or `world_ned`) and a list `waypoints` of `point: [x, y,
//! z]`, `max_forward_speed` (m/s), `heading` (rad) and `use_fixed_heading`; or a bare list of
//! such waypoints, in `world`. Read with `serde-saphyr`.

use super::{ImportOptions, Mission, Unsupported, Waypoint};
use crate::input::{InputError, InputErrorKind};
use serde::Deserialize;

/// One waypoint of the file.
#[derive(Deserialize)]
struct UuvWaypoint {
    point: [f64; 3],
    max_forward_speed: f64,
    #[serde(default)]
    heading: f64,
    #[serde(default)]
    use_fixed_heading: bool,
}

/// The inertial frame of the points.
#[derive(Clone, Copy, PartialEq)]
enum Frame {
    /// x east, y north, z up; headings from x, counter-clockwise.
    Enu,
    /// x north, y east, z down; headings from x, clockwise.
    Ned,
}

impl Frame {
    /// NED position of point `p`.
    fn ned(self, p: [f64; 3]) -> [f64; 3] {
        match self {
            Frame::Enu => [p[1], p[0], -p[2]],
            Frame::Ned => p,
        }
    }

    /// NED heading (deg, in (-180, 180]) of heading `h` (rad).
    fn heading_deg(self, h: f64) -> f64 {
        let psi = match self {
            Frame::Enu => std::f64::consts::FRAC_PI_2 - h,
            Frame::Ned => h,
        };
        crate::vehicle::kinematics::wrap_pi(psi).to_degrees()
    }
}

fn bad(file: &str, field: &str, reason: impl Into<String>) -> InputError {
    InputError::invalid(field, reason).in_file(file)
}

/// Parse a UUV Simulator waypoint file.
pub fn parse(text: &str, file: &str, opts: &ImportOptions) -> Result<Mission, InputError> {
    let doc: serde_json::Value = serde_saphyr::from_str(text).map_err(|e| {
        let loc = e.location();
        InputError {
            kind: InputErrorKind::Parse,
            file: Some(file.to_string()),
            line: loc.map(|l| l.line() as usize),
            column: loc.map(|l| l.column() as usize),
            field: None,
            reason: format!("not YAML: {e}"),
        }
    })?;
    let (frame, list, prefix) = match &doc {
        serde_json::Value::Array(list) => (Frame::Enu, list, ""),
        serde_json::Value::Object(map) => {
            let frame = match map.get("inertial_frame_id").and_then(|v| v.as_str()) {
                Some("world") => Frame::Enu,
                Some("world_ned") => Frame::Ned,
                _ => {
                    let reason = "must be `world` (ENU) or `world_ned` (NED)";
                    return Err(bad(file, "inertial_frame_id", reason));
                }
            };
            let list = map
                .get("waypoints")
                .and_then(|v| v.as_array())
                .ok_or_else(|| bad(file, "waypoints", "missing or not a list"))?;
            (frame, list, "waypoints")
        }
        _ => return Err(InputError::whole(file, "expected a waypoint list or set")),
    };
    let mut wps = Vec::with_capacity(list.len());
    for (k, v) in list.iter().enumerate() {
        let field = format!("{prefix}[{k}]");
        let w: UuvWaypoint =
            serde_json::from_value(v.clone()).map_err(|e| bad(file, &field, e.to_string()))?;
        wps.push((field, w));
    }
    mission(file, frame, &wps, opts)
}

/// The mission of the waypoints `wps` (each with its field name) in `frame`.
fn mission(
    file: &str,
    frame: Frame,
    wps: &[(String, UuvWaypoint)],
    opts: &ImportOptions,
) -> Result<Mission, InputError> {
    let Some((_, first)) = wps.first() else {
        return Err(InputError::whole(file, "the file holds no waypoint"));
    };
    let mut notes = Vec::new();
    let mut unsupported = Vec::new();
    let speeds: Vec<f64> = wps.iter().map(|(_, w)| w.max_forward_speed).collect();
    let (lo, hi) = speeds
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(*v), b.max(*v))
        });
    if hi > lo {
        notes.push(format!(
            "max_forward_speed varies from {lo} to {hi} m/s: a scenario has one cruise speed, \
             the first waypoint's {} m/s is used",
            first.max_forward_speed
        ));
    }
    let last = wps.len() - 1;
    for (k, (field, w)) in wps.iter().enumerate() {
        if w.use_fixed_heading && k != last {
            unsupported.push(Unsupported {
                item: field.clone(),
                command: None,
                reason: "a fixed heading on a waypoint other than the last is not flown (the \
                         last one's becomes the final heading)"
                    .into(),
            });
        }
    }
    let (_, end) = &wps[last];
    Ok(Mission {
        file: file.to_string(),
        format: super::Format::UuvYaml,
        origin: None,
        start_m: opts.start.unwrap_or([0.0; 3]),
        initial_heading_deg: None,
        waypoints: wps
            .iter()
            .map(|(field, w)| Waypoint {
                ned_m: frame.ned(w.point),
                item: field.clone(),
                speed_mps: Some(w.max_forward_speed),
            })
            .collect(),
        cruise_speed_mps: Some(first.max_forward_speed),
        acceptance_radius_m: None,
        final_u_mps: None,
        final_w_mps: None,
        final_heading_deg: end
            .use_fixed_heading
            .then(|| frame.heading_deg(end.heading)),
        unsupported,
        notes,
    })
}
