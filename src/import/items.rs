//! From the MAVLink items of a QGroundControl mission (either file format, [`super::qgc`]) to a
//! [`Mission`]: waypoints in NED around the home position, the speed of every leg, the points
//! an export adds to the waypoints ([`super::roles`]) and what is not flown.
//!
//! Every `DO_CHANGE_SPEED` sets the speed of the legs after it, as ArduSub flies it: the item
//! runs when the waypoint before it is reached. One after the last waypoint sets the speed of no
//! leg that is flown and is listed as unsupported. A scenario has one cruise speed: the legs'
//! common speed or, when they differ, the speed that flies the route in the same time (the
//! route length over the sum of the legs' times), with a note (docs/decisions.md, D78).
//! North and east are rounded to the millimetre (D79).

use super::geodetic::Origin;
use super::mavlink::{heading_of_yaw, DO_CHANGE_SPEED, NAV_WAYPOINT};
use super::roles::{recognise, Read, Roles};
use super::{depth_of, Format, ImportOptions, Mission, Unsupported, Waypoint};
use crate::input::InputError;

/// One mission item of either file format.
pub(super) struct Item {
    /// Its place among the items, to list what is not flown in file order.
    pub index: usize,
    /// Where it is in the file (`mission.items[3]`, `line 5`).
    pub at: String,
    /// The MAVLink command.
    pub command: u32,
    /// The MAVLink frame.
    pub frame: u32,
    /// Params 1-7 (`None`: `null` in a plan).
    pub params: [Option<f64>; 7],
}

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

/// An error on `field` of `file`.
pub(super) fn at_field(file: &str, field: &str, reason: impl Into<String>) -> InputError {
    InputError::invalid(field, reason).in_file(file)
}

/// `v` (m) rounded to the millimetre (and no negative zero).
fn round_mm(v: f64) -> f64 {
    (v * 1e3).round() / 1e3 + 0.0
}

/// What the items add up to while they are read.
#[derive(Default)]
struct Acc {
    points: Vec<Read>,
    /// The speed in effect (m/s) and whether it was set since the last waypoint.
    speed: Option<f64>,
    own_speed: bool,
    /// Speed items since the last waypoint: `(index, place)`.
    trailing: Vec<(usize, String)>,
    unsupported: Vec<(usize, Unsupported)>,
    notes: Vec<String>,
}

/// Where the mission is: its NED origin, home position and home altitude.
struct Frame {
    origin: Origin,
    home_ne: Option<[f64; 2]>,
    home_alt: f64,
}

impl Frame {
    /// The origin is `--origin` or the home position `home` (`[lat, lon, alt]`).
    fn of(home: Option<[f64; 3]>, file: &str, opts: &ImportOptions) -> Result<Self, InputError> {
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
        let home_ne = home.map(|h| origin.north_east(h[0], h[1]).map(round_mm));
        Ok(Self {
            origin,
            home_ne,
            home_alt: home.map_or(0.0, |h| h[2]),
        })
    }
}

/// The mission of `items` around the home position `home` (`[lat, lon, alt]`); `unsupported`
/// holds what the file format itself does not fly (QGC's complex items), by item index.
pub(super) fn convert(
    items: &[Item],
    home: Option<[f64; 3]>,
    unsupported: Vec<(usize, Unsupported)>,
    file: &str,
    format: Format,
    opts: &ImportOptions,
) -> Result<Mission, InputError> {
    let frame = Frame::of(home, file, opts)?;
    let mut acc = Acc {
        unsupported,
        ..Acc::default()
    };
    for it in items {
        match it.command {
            NAV_WAYPOINT => waypoint(it, &frame, file, &mut acc)?,
            DO_CHANGE_SPEED => change_speed(it, &mut acc),
            c => acc.unsupported.push((
                it.index,
                Unsupported {
                    item: it.at.clone(),
                    command: Some(c),
                    reason: format!("{} ({c}) is not flown", command_name(c)),
                },
            )),
        }
    }
    for (index, at) in std::mem::take(&mut acc.trailing) {
        let reason = "MAV_CMD_DO_CHANGE_SPEED (178) after the last waypoint: it sets the speed \
                      of no leg that is flown";
        let item = Unsupported {
            item: at,
            command: Some(DO_CHANGE_SPEED),
            reason: reason.into(),
        };
        acc.unsupported.push((index, item));
    }
    if acc.points.is_empty() {
        return Err(InputError::whole(
            file,
            "the mission has no NAV_WAYPOINT item",
        ));
    }
    let roles = recognise(std::mem::take(&mut acc.points), frame.home_ne);
    Ok(finish(acc, roles, file, format, &frame, opts))
}

/// The mission from what the items gave.
fn finish(
    mut acc: Acc,
    roles: Roles,
    file: &str,
    format: Format,
    frame: &Frame,
    opts: &ImportOptions,
) -> Mission {
    let start = opts
        .start
        .or(roles.start.map(|s| s.0))
        .unwrap_or_else(|| frame.home_ne.map_or([0.0; 3], |h| [h[0], h[1], 0.0]));
    let r0 = roles.route[0].radius;
    let acceptance_radius_m =
        (r0 > 0.0 && roles.route.iter().all(|w| w.radius == r0)).then_some(r0);
    if acceptance_radius_m.is_none() {
        acc.notes.push(
            "the waypoints give no common acceptance radius (param2): the scenario's default \
             is used"
                .into(),
        );
    }
    let cruise = cruise_of(start, &roles.route, &mut acc.notes);
    if cruise.is_none() && opts.cruise_speed.is_none() {
        acc.notes
            .push("no DO_CHANGE_SPEED item: the scenario's default cruise speed is used".into());
    }
    acc.notes.extend(roles.notes);
    acc.unsupported.sort_by_key(|(index, _)| *index);
    let waypoints = roles
        .route
        .iter()
        .map(|w| Waypoint {
            ned_m: w.ned_m,
            item: w.item.clone(),
            speed_mps: w.speed,
        })
        .collect();
    Mission {
        file: file.to_string(),
        format,
        origin: Some(frame.origin),
        start_m: start,
        initial_heading_deg: roles.start.map(|s| s.1),
        waypoints,
        cruise_speed_mps: cruise.or(opts.cruise_speed),
        acceptance_radius_m,
        final_u_mps: roles.u,
        final_w_mps: roles.w,
        final_heading_deg: roles.psi_deg,
        unsupported: acc.unsupported.into_iter().map(|(_, u)| u).collect(),
        notes: acc.notes,
    }
}

/// The cruise speed of legs `route` flown from `start` (module docs), with a note when the
/// legs' speeds differ; `None` if no leg has a speed.
fn cruise_of(start: [f64; 3], route: &[Read], notes: &mut Vec<String>) -> Option<f64> {
    let mut at = start;
    let (mut length, mut time) = (0.0, 0.0);
    let mut speeds = Vec::new();
    for w in route {
        let d: f64 = (0..3).map(|i| (w.ned_m[i] - at[i]).powi(2)).sum();
        at = w.ned_m;
        if let Some(u) = w.speed {
            length += d.sqrt();
            time += d.sqrt() / u;
            speeds.push(u);
        }
    }
    let first = *speeds.first()?;
    if speeds.iter().all(|u| *u == first) {
        return Some(first);
    }
    let mean = if time > 0.0 { length / time } else { first };
    let list: Vec<String> = speeds.iter().map(|u| format!("{u}")).collect();
    notes.push(format!(
        "the legs' speeds differ ({} m/s): the cruise speed is {mean:.4} m/s, the one that \
         flies the route in the same time",
        list.join(", ")
    ));
    Some(mean)
}

/// A `NAV_WAYPOINT`: latitude, longitude and altitude in params 5-7, the acceptance radius in
/// param 2, the hold time in param 1, the yaw in param 4.
fn waypoint(it: &Item, frame: &Frame, file: &str, acc: &mut Acc) -> Result<(), InputError> {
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
    let Some(depth) = depth_of(it.frame, alt, frame.home_alt) else {
        let reason = format!(
            "frame {} is not supported (use a global or relative-altitude frame; terrain frames \
             need a terrain model)",
            it.frame
        );
        let item = Unsupported {
            item: it.at.clone(),
            command: Some(it.command),
            reason,
        };
        acc.unsupported.push((it.index, item));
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
    let ne = frame.origin.north_east(lat, lon);
    acc.points.push(Read {
        ned_m: [round_mm(ne[0]), round_mm(ne[1]), depth],
        item: it.at.clone(),
        radius: p[1].unwrap_or(0.0),
        heading_deg: heading_of_yaw(p[3]),
        speed: acc.speed,
        own_speed: acc.own_speed,
    });
    acc.own_speed = false;
    acc.trailing.clear();
    Ok(())
}

/// A `DO_CHANGE_SPEED` (speed in param 2, m/s): the speed of the legs after it (module docs).
fn change_speed(it: &Item, acc: &mut Acc) {
    match it.params[1].filter(|v| v.is_finite() && *v > 0.0) {
        Some(u) => {
            acc.speed = Some(u);
            acc.own_speed = true;
            acc.trailing.push((it.index, it.at.clone()));
        }
        None => acc.unsupported.push((
            it.index,
            Unsupported {
                item: it.at.clone(),
                command: Some(it.command),
                reason: format!(
                    "{} ({}): no positive speed (param2)",
                    command_name(it.command),
                    it.command
                ),
            },
        )),
    }
}
