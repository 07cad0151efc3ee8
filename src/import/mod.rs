//! Missions planned in other tools, read as scenarios: QGroundControl's `.plan` files (JSON) and
//! its older `QGC WPL 110` text files, as ArduSub missions are planned and saved, and UUV
//! Simulator's YAML waypoint lists.
//!
//! ```
//! use rov_oc::import::{parse_mission, Format, ImportOptions};
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let wpl = "QGC WPL 110\n\
//!     0\t1\t0\t16\t0\t0\t0\t0\t-33.8600\t151.2100\t0\t1\n\
//!     1\t0\t3\t16\t0\t2\t0\t0\t-33.8598\t151.2100\t-5\t1\n";
//! let m = parse_mission(wpl, "dive.waypoints", Format::QgcWpl, &ImportOptions::default())?;
//! let s = m.to_scenario()?;
//! // 0.0002 deg of latitude north of home is 22.2 m north; 5 m below the surface.
//! let w = s.waypoints_ned()[0];
//! assert!((w[0] - 22.18).abs() < 0.01 && w[1].abs() < 1e-6 && w[2] == 5.0);
//! assert_eq!(s.route.acceptance_radius, 2.0); // the waypoint's acceptance radius, param2
//! # Ok(())
//! # }
//! ```
//!
//! ## Frames, origin and depth
//!
//! * **QGroundControl** missions give latitude, longitude (deg, WGS84) and altitude (m). The NED
//!   origin is the plan's home position (`plannedHomePosition`; in a WPL file the item of
//!   sequence 0, QGroundControl's convention), or [`ImportOptions::origin`] (`--origin LAT,LON`),
//!   which then wins; latitude and longitude become north and east by
//!   [`geodetic::Origin::north_east`], to the millimetre. The vehicle starts at the home
//!   position on the surface, or at the start point of an exported mission below it.
//!   ArduSub's depth is a negative altitude: with a relative-altitude frame (MAVLink frames 3, 6)
//!   the depth is `-alt`; with an absolute frame (0, 5, AMSL) it is `home_alt - alt`. Terrain
//!   frames (10, 11) need a terrain model and are not supported.
//! * **UUV Simulator** waypoints are local metres in the `inertial_frame_id` frame: `world` is
//!   ENU (x east, y north, z up, so depth is `-z`), `world_ned` is NED. A bare list of waypoints
//!   is in `world`. The start is [`ImportOptions::start`], default the frame's origin on the
//!   surface.
//!
//! ## What is flown
//!
//! MAVLink `NAV_WAYPOINT` (16) items become waypoints; their `param2` (acceptance radius, m)
//! becomes the route's `acceptance_radius` when every waypoint gives the same positive value.
//! Every `DO_CHANGE_SPEED` (178) sets the speed (`param2`, m/s) of the legs after it; the
//! scenario's cruise speed is their common speed, or the one that flies the route in the same
//! time when they differ (`items`, docs/decisions.md, D78). A `NAV_WAYPOINT`'s yaw (`param4`)
//! states a heading there: the last waypoint's is the final heading, and the points that
//! `rov-oc export` adds to a scenario's waypoints (the start, the turn-in point of the final
//! approach, where the final values begin) are told apart by theirs and give the start, `u_f`,
//! `w_f` and `psi_f` back (`roles`, D77). Every other item (return to launch, loiter, jump,
//! spline waypoints, camera and servo commands, QGC's complex survey items, a speed change
//! after the last waypoint) is listed in [`Mission::unsupported`] with its place in the file
//! and its command id; the command line refuses such a mission unless told to skip them.
//! UUV's `max_forward_speed` gives the cruise speed (the first waypoint's; a scenario has
//! one), and the last waypoint's fixed heading (`use_fixed_heading`) the final heading; a fixed
//! heading on any other waypoint is unsupported. A scenario has one cruise speed, so speeds
//! that differ between waypoints are noted in [`Mission::notes`].
//!
//! The start heading is the start point's yaw, or points at the first waypoint; the time
//! limit is `max(1000 s, 3 L / u + 300 s)` for a route of horizontal and vertical length `L`
//! at cruise speed `u`, so that a long survey is not cut by the default limit.

pub mod geodetic;
mod items;
#[doc(hidden)]
pub mod mavlink;
mod qgc;
mod roles;
mod uuv;

use crate::input::{InputError, Validate};
use crate::scenario::{Initial, Route, Scenario};
use geodetic::Origin;
use serde::Serialize;
use std::path::Path;

/// The file formats that can be imported.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Format {
    /// QGroundControl `.plan` (JSON).
    QgcPlan,
    /// QGroundControl `QGC WPL 110` text.
    QgcWpl,
    /// UUV Simulator YAML waypoints.
    UuvYaml,
}

impl Format {
    /// The name used on the command line (`plan`, `wpl`, `uuv`).
    pub fn name(self) -> &'static str {
        match self {
            Format::QgcPlan => "plan",
            Format::QgcWpl => "wpl",
            Format::UuvYaml => "uuv",
        }
    }

    /// The format of a file: `QGC WPL` text by its first line, otherwise by the extension
    /// (`.plan`, `.yaml` / `.yml`); `None` if neither tells.
    pub fn detect(path: &Path, text: &str) -> Option<Format> {
        if text.trim_start().starts_with("QGC WPL") {
            return Some(Format::QgcWpl);
        }
        match path.extension()?.to_str()? {
            "plan" => Some(Format::QgcPlan),
            "yaml" | "yml" => Some(Format::UuvYaml),
            _ => None,
        }
    }
}

/// How to read a mission (all optional).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ImportOptions {
    /// Origin of the NED frame; default the file's home position (QGroundControl formats).
    pub origin: Option<Origin>,
    /// Start position (m, NED); default the home position on the surface (QGroundControl) or
    /// the frame's origin on the surface (UUV Simulator).
    pub start: Option<[f64; 3]>,
    /// Cruise speed (m/s) when the file sets none; default the scenario's 0.7 m/s.
    pub cruise_speed: Option<f64>,
}

/// Something in the file that is not flown.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Unsupported {
    /// Where it is: `mission.items[4]` (plan), `line 6` (WPL), `waypoints[2]` (UUV).
    pub item: String,
    /// The MAVLink command id; `None` for a QGC complex item or a UUV field.
    pub command: Option<u32>,
    /// What it is and why it is not flown.
    pub reason: String,
}

/// One waypoint of an imported mission.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Waypoint {
    /// NED position (m).
    pub ned_m: [f64; 3],
    /// Where it is in the file.
    pub item: String,
    /// The speed of the leg to it (m/s), if the file sets one.
    pub speed_mps: Option<f64>,
}

/// A mission read from another tool's file, in the local NED frame.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Mission {
    /// The file.
    pub file: String,
    /// Its format.
    pub format: Format,
    /// The geodetic origin of the NED frame (QGroundControl formats).
    pub origin: Option<Origin>,
    /// Start position (m, NED).
    pub start_m: [f64; 3],
    /// Start heading (deg), if the file gives one (a start point's yaw).
    pub initial_heading_deg: Option<f64>,
    /// The waypoints, in order.
    pub waypoints: Vec<Waypoint>,
    /// Cruise speed (m/s), if the file or the options give one.
    pub cruise_speed_mps: Option<f64>,
    /// Acceptance radius (m), if the file gives one for every waypoint.
    pub acceptance_radius_m: Option<f64>,
    /// Final surge speed `u_f` (m/s), if the file gives one (a final segment's speed).
    pub final_u_mps: Option<f64>,
    /// Final heave speed `w_f` (m/s), if the file gives one (a final segment's slope).
    pub final_w_mps: Option<f64>,
    /// Final heading (deg), if the file gives one.
    pub final_heading_deg: Option<f64>,
    /// What the file holds that is not flown.
    pub unsupported: Vec<Unsupported>,
    /// What the import decided that the user should know.
    pub notes: Vec<String>,
}

/// Read the mission file `path`, in `format` or the detected one ([`Format::detect`]).
pub fn read_mission(
    path: &Path,
    format: Option<Format>,
    opts: &ImportOptions,
) -> Result<Mission, InputError> {
    let text = crate::input::read_mission_text(path)?;
    let file = path.display().to_string();
    let format = match format.or_else(|| Format::detect(path, &text)) {
        Some(f) => f,
        None => {
            let reason = "unknown mission format: expected a QGroundControl .plan, a QGC WPL \
                          text file or a UUV Simulator .yaml waypoint file";
            return Err(InputError::whole(&file, reason));
        }
    };
    parse_mission(&text, &file, format, opts)
}

/// Parse mission `text` of `file` in `format`.
pub fn parse_mission(
    text: &str,
    file: &str,
    format: Format,
    opts: &ImportOptions,
) -> Result<Mission, InputError> {
    match format {
        Format::QgcPlan => qgc::parse_plan(text, file, opts),
        Format::QgcWpl => qgc::parse_wpl(text, file, opts),
        Format::UuvYaml => uuv::parse(text, file, opts),
    }
}

impl Mission {
    /// The scenario that flies this mission (module docs: start heading, time limit),
    /// validated; an error names the mission item behind the field.
    pub fn to_scenario(&self) -> Result<Scenario, InputError> {
        let name = Path::new(&self.file)
            .file_stem()
            .map_or("imported".into(), |s| s.to_string_lossy().to_string());
        let mut s = Scenario::new(&name, self.initial(), Route::new(self.route_points()));
        s.description = self.description();
        if let Some(u) = self.cruise_speed_mps {
            s.route.cruise_speed = u;
        }
        if let Some(r) = self.acceptance_radius_m {
            s.route.acceptance_radius = r;
        }
        s.final_values.psi_deg = self.final_heading_deg;
        s.final_values.u = self.final_u_mps;
        s.final_values.w = self.final_w_mps;
        s.sim.t_max = self.time_limit(s.route.cruise_speed);
        s.validate()
            .map_err(|e| self.name_item(e).in_file(&self.file))?;
        Ok(s)
    }

    /// The start: position, the file's heading or towards the first waypoint (0 if it is
    /// straight below).
    fn initial(&self) -> Initial {
        let p = self.start_m;
        let towards = self.waypoints.first().map_or(0.0, |w| {
            let (dn, de) = (w.ned_m[0] - p[0], w.ned_m[1] - p[1]);
            if dn.hypot(de) > 0.1 {
                de.atan2(dn).to_degrees()
            } else {
                0.0
            }
        });
        Initial {
            position: p,
            heading_deg: self.initial_heading_deg.unwrap_or(towards),
            speeds: [0.0; 3],
        }
    }

    /// `[x, y]` waypoints if all lie at the start depth (yaw plane), else (or with `w_f`)
    /// `[x, y, z]` (3D).
    fn route_points(&self) -> Vec<Vec<f64>> {
        let z0 = self.start_m[2];
        let flat = self.final_w_mps.is_none() && self.waypoints.iter().all(|w| w.ned_m[2] == z0);
        self.waypoints
            .iter()
            .map(|w| {
                let n = if flat { 2 } else { 3 };
                w.ned_m[..n].to_vec()
            })
            .collect()
    }

    /// `max(1000 s, 3 L / u + 300 s)` for the route length `L` at cruise speed `u`.
    fn time_limit(&self, cruise: f64) -> f64 {
        let mut length = 0.0;
        let mut at = self.start_m;
        for w in &self.waypoints {
            let d: f64 = (0..3).map(|i| (w.ned_m[i] - at[i]).powi(2)).sum();
            length += d.sqrt();
            at = w.ned_m;
        }
        (3.0 * length / cruise + 300.0).max(1000.0).ceil()
    }

    fn description(&self) -> String {
        let mut d = format!(
            "imported by rov-oc from {} ({})",
            self.file,
            self.format.name()
        );
        if let Some(o) = &self.origin {
            d.push_str(&format!(
                "; NED origin {:.7} N, {:.7} E (WGS84)",
                o.lat_deg, o.lon_deg
            ));
        }
        d
    }

    /// An error on `route.waypoints[k]` also names the mission item it came from.
    fn name_item(&self, mut e: InputError) -> InputError {
        let item = e.field.as_deref().and_then(|f| {
            let k: usize = f
                .strip_prefix("route.waypoints[")?
                .split(']')
                .next()?
                .parse()
                .ok()?;
            self.waypoints.get(k).map(|w| w.item.clone())
        });
        if let Some(item) = item {
            e.reason = format!("{} (from {item})", e.reason);
        }
        e
    }
}

/// The depth (m, positive down) of a waypoint at altitude `alt` (m) in MAVLink frame `frame`
/// above a home at altitude `home_alt` (module docs); `None` for a frame that is not supported.
fn depth_of(frame: u32, alt: f64, home_alt: f64) -> Option<f64> {
    match frame {
        3 | 6 => Some(-alt),
        0 | 5 => Some(home_alt - alt),
        _ => None,
    }
}
