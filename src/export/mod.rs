//! Missions that ArduSub can fly: a scenario's route, as planned or as flown, as the MAVLink
//! mission that QGroundControl saves and uploads ([`qgc`]: a `.plan` file or `QGC WPL 110`
//! text). `rov_oc::import` reads both back to the same scenario. What ArduSub does with each
//! item, from its code, and what it cannot express: docs/ardusub.md.
//!
//! ```
//! use rov_oc::export::{mission, qgc, speeds, DEFAULT_ORIGIN};
//! use rov_oc::import::{parse_mission, Format, ImportOptions};
//! use rov_oc::scenario::{Initial, Route, Scenario};
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let start = Initial { position: [0.0, 0.0, 5.0], heading_deg: 0.0, speeds: [0.0; 3] };
//! let s = Scenario::new("line", start, Route::new(vec![vec![40.0, 0.0], vec![40.0, 30.0]]));
//! let m = mission(&s, DEFAULT_ORIGIN, &speeds::planned(&s), None)?;
//! let plan = qgc::plan_json(&m);
//! // Imported again: the same waypoints, 5 m below the surface.
//! let back = parse_mission(&plan, "line.plan", Format::QgcPlan, &ImportOptions::default())?;
//! assert_eq!(back.to_scenario()?.waypoints_ned(), s.waypoints_ned());
//! # Ok(())
//! # }
//! ```
//!
//! ## What is written (docs/decisions.md, D77)
//!
//! * **Home** is the start's point on the surface; the NED origin is `origin` (latitude and
//!   longitude by [`Origin::lat_lon`], the importer's conversion inverted).
//! * **The start**, when it is below the surface, is a first waypoint straight below home: the
//!   vehicle is launched at home and dives to where the scenario starts. Its yaw (param 4) is
//!   the start heading.
//! * **The waypoints**, depth as a negative altitude relative to home (`MAV_FRAME_GLOBAL_
//!   RELATIVE_ALT`, what ArduSub flies), the acceptance radius in param 2.
//! * **The final segment**, when the scenario has final values: a point before the last
//!   waypoint from which the final values are flown. With `psi_f` it is the turn-in point of
//!   the final approach ([`crate::guidance::approach`]), on the line through the last waypoint
//!   at `psi_f`; without, the point where the final values begin, the final radius before the
//!   last waypoint along the last leg (at most half of it). The segment is flown at `u_f` (its
//!   own speed item) and its slope is `w_f / u_f`, so that a vehicle that flies it at `u_f`
//!   sinks or rises at `w_f`; without `w_f` it is level. Its start and the last waypoint carry
//!   `psi_f` as yaw (the start of the segment its bearing when there is no `psi_f`).
//! * **Speeds**: a `DO_CHANGE_SPEED` before each leg ([`LegSpeeds`], D78), written as
//!   QGroundControl writes it (ground speed, throttle unchanged); the final segment has its own
//!   only with `u_f` (or a flown speed).
//!
//! Obstacles, the current and the vehicle are not part of a mission and are not written; the
//! export notes them.

pub mod qgc;
pub mod speeds;

use crate::guidance::approach::{Approach, ApproachConfig, Pose};
use crate::guidance::Plane;
use crate::import::geodetic::Origin;
use crate::import::mavlink::bearing_deg;
use crate::input::InputError;
use crate::scenario::{Scenario, MAX_DEPTH};
use serde::Serialize;

/// The NED origin used without `--origin`: 60.3946 N, 5.3131 E, the home position of the
/// shipped `scenarios/imported/harbour_survey.plan` (a quay in Bergen), so that the shipped
/// examples lie on one chart (docs/decisions.md, D79).
pub const DEFAULT_ORIGIN: Origin = Origin {
    lat_deg: 60.3946,
    lon_deg: 5.3131,
};

/// The slowest speed ArduSub takes from a `DO_CHANGE_SPEED` (m/s): `AC_WPNav::set_speed_xy`
/// ignores speeds under `WPNAV_WP_SPEED_MIN`, 20 cm/s (docs/ardusub.md).
pub const ARDUSUB_MIN_SPEED: f64 = 0.2;

/// The speed of every leg of a route (m/s): the speeds a mission is exported with.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LegSpeeds {
    /// One per waypoint: the speed of the leg to it (the first leg from the start).
    pub legs: Vec<f64>,
    /// The final segment's speed; `None`: the last leg's speed carries on.
    pub final_segment: Option<f64>,
}

/// What a point of an exported mission is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    /// The start, below home.
    Start,
    /// A waypoint of the route.
    Waypoint,
    /// The start of the final segment.
    FinalSegment,
}

/// One `NAV_WAYPOINT` of an exported mission.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Point {
    /// What it is.
    pub role: Role,
    /// For a waypoint, its index in the route.
    pub waypoint: Option<usize>,
    /// NED position (m).
    pub ned_m: [f64; 3],
    /// Latitude (deg, WGS84).
    pub lat_deg: f64,
    /// Longitude (deg, WGS84).
    pub lon_deg: f64,
    /// The heading it states (deg), written as its yaw.
    pub heading_deg: Option<f64>,
    /// The speed of the leg to it (m/s): a `DO_CHANGE_SPEED` before it; `None`, no item.
    pub speed_mps: Option<f64>,
}

/// A scenario's route as a mission for ArduSub (module docs).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ArduSubMission {
    /// The NED origin.
    pub origin: Origin,
    /// The home position: the start's point on the surface.
    pub home: Origin,
    /// The acceptance radius (m), every waypoint's param 2.
    pub acceptance_radius_m: f64,
    /// The cruise speed (m/s), the plan's `cruiseSpeed` and `hoverSpeed`.
    pub cruise_speed_mps: f64,
    /// The points, in order.
    pub points: Vec<Point>,
    /// What the user should know: what ArduSub will not do as the scenario says.
    pub notes: Vec<String>,
}

/// The horizontal position of the final segment's start (module docs), `None` without final
/// values. `turn_in` is a flown run's turn-in point; without it the final approach is planned
/// as LOS plans it, at the cruise speed. Errors name the field.
pub fn final_segment_start(
    s: &Scenario,
    turn_in: Option<[f64; 2]>,
) -> Result<Option<[f64; 2]>, InputError> {
    let wps = s.waypoints_ned();
    let n = wps.len();
    let w = wps[n - 1];
    let prev = if n > 1 {
        wps[n - 2]
    } else {
        s.initial.position
    };
    let (wh, ph) = ([w[0], w[1]], [prev[0], prev[1]]);
    let fv = s.final_values();
    if let (Some(psi), true) = (fv.psi, s.plane() != Plane::Pitch) {
        let planned = || {
            let from = Pose {
                p: ph,
                course: bearing_deg(ph, wh).to_radians(),
            };
            let cfg = ApproachConfig::for_speed(s.route.cruise_speed, s.route.acceptance_radius);
            Approach::plan(&from, wh, psi, cfg).turn_in
        };
        return Ok(Some(turn_in.unwrap_or_else(planned)));
    }
    if fv.u.is_none() && fv.w.is_none() {
        return Ok(None);
    }
    let h = (wh[0] - ph[0]).hypot(wh[1] - ph[1]);
    if h < 0.01 {
        return Err(InputError::invalid(
            format!("route.waypoints[{}]", n - 1),
            "the last leg is vertical: it gives the final values' segment no direction",
        ));
    }
    let l3 = (h * h + (w[2] - prev[2]).powi(2)).sqrt();
    let d = (s.final_radius() * h / l3).min(0.5 * h);
    Ok(Some([
        wh[0] - d * (wh[0] - ph[0]) / h,
        wh[1] - d * (wh[1] - ph[1]) / h,
    ]))
}

/// The mission of scenario `s` around the NED origin `origin`, flown at `speeds`; `turn_in`
/// is a flown run's turn-in point ([`final_segment_start`]). Errors name the field.
pub fn mission(
    s: &Scenario,
    origin: Origin,
    speeds: &LegSpeeds,
    turn_in: Option<[f64; 2]>,
) -> Result<ArduSubMission, InputError> {
    check_speeds(s, speeds)?;
    let wps = s.waypoints_ned();
    let p0 = s.initial.position;
    let mut points = Vec::new();
    let point = |role, waypoint, ned_m: [f64; 3], heading_deg, speed_mps| {
        let ll = origin.lat_lon(ned_m[0], ned_m[1]);
        Point {
            role,
            waypoint,
            ned_m,
            lat_deg: ll[0],
            lon_deg: ll[1],
            heading_deg,
            speed_mps,
        }
    };
    if p0[2] > 0.0 {
        let h0 = Some(s.initial.heading_deg);
        points.push(point(Role::Start, None, p0, h0, Some(speeds.legs[0])));
    }
    for (k, w) in wps.iter().enumerate() {
        points.push(point(
            Role::Waypoint,
            Some(k),
            *w,
            None,
            Some(speeds.legs[k]),
        ));
    }
    if let Some(k) = final_segment_start(s, turn_in)? {
        let last = points.pop().expect("a route has a waypoint");
        let (start, heading) = segment_point(s, k, &last.ned_m, speeds)?;
        points.push(point(
            Role::FinalSegment,
            None,
            start,
            Some(heading),
            last.speed_mps,
        ));
        let psi = s.final_values.psi_deg.filter(|_| s.plane() != Plane::Pitch);
        let speed = speeds.final_segment;
        points.push(point(Role::Waypoint, last.waypoint, last.ned_m, psi, speed));
    }
    let home = origin.lat_lon(p0[0], p0[1]);
    Ok(ArduSubMission {
        origin,
        home: Origin {
            lat_deg: home[0],
            lon_deg: home[1],
        },
        acceptance_radius_m: s.route.acceptance_radius,
        cruise_speed_mps: s.route.cruise_speed,
        notes: notes(s, speeds),
        points,
    })
}

/// The final segment's start at horizontal position `k` before the last waypoint `w`: its
/// depth (the slope `w_f / u`, or level) and the heading it states (`psi_f`, or its bearing).
fn segment_point(
    s: &Scenario,
    k: [f64; 2],
    w: &[f64; 3],
    speeds: &LegSpeeds,
) -> Result<([f64; 3], f64), InputError> {
    let length = (w[0] - k[0]).hypot(w[1] - k[1]);
    let u = speeds
        .final_segment
        .unwrap_or(*speeds.legs.last().expect("a leg"));
    let w_f = s.final_values.w.filter(|_| s.plane() != Plane::Yaw);
    let depth = w[2] - w_f.map_or(0.0, |w_f| w_f / u * length);
    if !(0.0..=MAX_DEPTH).contains(&depth) {
        return Err(InputError::invalid(
            "final.w",
            format!(
                "w_f = {} m/s at {u} m/s over the final segment's {length:.2} m needs it to \
                 begin at depth {depth:.2} m, outside [0, {MAX_DEPTH}] m",
                w_f.unwrap_or(0.0)
            ),
        ));
    }
    let psi = s.final_values.psi_deg.filter(|_| s.plane() != Plane::Pitch);
    let heading = psi.unwrap_or_else(|| bearing_deg(k, [w[0], w[1]]));
    Ok(([k[0], k[1], depth], heading))
}

/// `speeds` has one positive finite speed per waypoint, each at most 10 m/s.
fn check_speeds(s: &Scenario, speeds: &LegSpeeds) -> Result<(), InputError> {
    let n = s.route.waypoints.len();
    if speeds.legs.len() != n {
        return Err(InputError::invalid(
            "speeds",
            format!(
                "{} speeds for {n} legs: give one per waypoint",
                speeds.legs.len()
            ),
        ));
    }
    let all = speeds.legs.iter().enumerate().map(|(k, u)| (k, *u));
    let fin = speeds.final_segment.map(|u| (n, u));
    for (k, u) in all.chain(fin) {
        if !(u.is_finite() && u > 0.0 && u <= 10.0) {
            let field = if k < n {
                format!("speeds[{k}]")
            } else {
                "speeds.final_segment".into()
            };
            return Err(InputError::invalid(
                field,
                format!("{u} m/s is not in (0, 10]"),
            ));
        }
    }
    Ok(())
}

/// What ArduSub will not fly as scenario `s` says.
fn notes(s: &Scenario, speeds: &LegSpeeds) -> Vec<String> {
    let mut n = Vec::new();
    let slow: Vec<String> = speeds
        .legs
        .iter()
        .chain(speeds.final_segment.iter())
        .filter(|u| **u < ARDUSUB_MIN_SPEED)
        .map(|u| format!("{u:.3}"))
        .collect();
    if !slow.is_empty() {
        n.push(format!(
            "speeds {} m/s are under ArduSub's 0.2 m/s minimum: it keeps the speed before them",
            slow.join(", ")
        ));
    }
    let p0 = s.initial.position;
    if p0[0] != 0.0 || p0[1] != 0.0 {
        n.push(format!(
            "home is the start's surface point, {:.2} m north and {:.2} m east of the NED \
             origin: import with the same --origin to read the same coordinates",
            p0[0], p0[1]
        ));
    }
    if !s.obstacles.is_empty() {
        n.push(format!(
            "the {} obstacle(s) are not written: ArduSub's mission has no obstacles",
            s.obstacles.len()
        ));
    }
    if s.current.velocity != [0.0; 3] {
        n.push("the current is not written: it is the water's, not the mission's".into());
    }
    n
}
