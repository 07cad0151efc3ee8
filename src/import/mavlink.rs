//! The MAVLink mission conventions that the reader ([`super`]) and the writer
//! ([`crate::export`]) share: command, frame and vehicle ids, the speed item as QGroundControl
//! writes it, and the yaw of a `NAV_WAYPOINT` (param 4), which states a heading at a point and
//! marks the points an export adds to the waypoints (docs/decisions.md, D77).
//!
//! A yaw of exactly 0 reads as unset, as a missing (`null`, NaN) one does: Mission Planner and
//! QGroundControl's `QGC WPL` files write 0 for every parameter a command does not use, so a 0
//! cannot be told from "no yaw". North is therefore written as 360 ([`yaw_param`]).

/// `MAV_CMD_NAV_WAYPOINT`: fly to params 5-7 (latitude, longitude, altitude).
pub const NAV_WAYPOINT: u32 = 16;
/// `MAV_CMD_DO_CHANGE_SPEED`: param 1 speed type, param 2 speed (m/s), param 3 throttle.
pub const DO_CHANGE_SPEED: u32 = 178;
/// `MAV_FRAME_GLOBAL`: altitude above mean sea level (the frame of a WPL file's home line).
pub const FRAME_GLOBAL: u32 = 0;
/// `MAV_FRAME_MISSION`: the frame QGroundControl gives items without a position.
pub const FRAME_MISSION: u32 = 2;
/// `MAV_FRAME_GLOBAL_RELATIVE_ALT`: altitude relative to home, the one ArduSub flies.
pub const FRAME_GLOBAL_RELATIVE_ALT: u32 = 3;
/// `MAV_AUTOPILOT_ARDUPILOTMEGA`, ArduSub's autopilot id (a plan's `firmwareType`).
pub const AUTOPILOT_ARDUPILOTMEGA: u32 = 3;
/// `MAV_TYPE_SUBMARINE` (a plan's `vehicleType`).
pub const TYPE_SUBMARINE: u32 = 12;
/// `DO_CHANGE_SPEED` param 1, `SPEED_TYPE_GROUNDSPEED`: what QGroundControl writes.
pub const SPEED_TYPE_GROUND: f64 = 1.0;
/// `DO_CHANGE_SPEED` param 3: -1, the throttle unchanged, as QGroundControl writes.
pub const THROTTLE_UNCHANGED: f64 = -1.0;

/// Largest difference (deg) between the yaw of the second-last waypoint and its bearing to the
/// last one for it to begin the final segment (1 deg: a vehicle stores latitude and longitude
/// to 1e-7 deg, 1.1 cm, which turns a 2 m segment by 0.3 deg).
pub const BEARING_TOLERANCE_DEG: f64 = 1.0;

/// Largest horizontal distance (m) between the home position and a first waypoint that gives
/// the start (5 cm, the storage resolution of a vehicle and then some).
pub const BELOW_HOME_M: f64 = 0.05;

/// The yaw parameter (deg, in `(0, 360]`) that states the heading `psi_deg`: north is 360, since
/// a yaw of 0 reads as unset (module docs).
pub fn yaw_param(psi_deg: f64) -> f64 {
    let y = psi_deg.rem_euclid(360.0);
    if y == 0.0 {
        360.0
    } else {
        y
    }
}

/// The heading (deg, in `(-180, 180]`) that the yaw parameter `param` states; `None` for a
/// missing, non-finite or zero yaw (module docs).
pub fn heading_of_yaw(param: Option<f64>) -> Option<f64> {
    let y = param.filter(|y| y.is_finite() && *y != 0.0)?;
    let h = y.rem_euclid(360.0);
    Some(if h > 180.0 { h - 360.0 } else { h })
}

/// The bearing (deg, in `(-180, 180]`) from `a` to `b`, both `[north, east]` (m).
pub fn bearing_deg(a: [f64; 2], b: [f64; 2]) -> f64 {
    (b[1] - a[1]).atan2(b[0] - a[0]).to_degrees()
}

/// The difference `a - b` of two headings (deg), wrapped to `[-180, 180)`.
pub fn heading_difference(a: f64, b: f64) -> f64 {
    (a - b + 180.0).rem_euclid(360.0) - 180.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn headings_round_trip_through_the_yaw_param_and_north_is_360() {
        for psi in [-160.0, -40.0, 0.0, 25.0, 180.0, -145.0, 359.0, -360.0, 0.5] {
            let y = yaw_param(psi);
            assert!(y > 0.0 && y <= 360.0, "{psi}: {y}");
            let back = heading_of_yaw(Some(y)).unwrap();
            assert!(heading_difference(back, psi).abs() < 1e-12, "{psi}: {back}");
        }
        assert_eq!(yaw_param(0.0), 360.0);
        assert_eq!(heading_of_yaw(Some(320.0)), Some(-40.0));
        for unset in [None, Some(0.0), Some(f64::NAN), Some(f64::INFINITY)] {
            assert_eq!(heading_of_yaw(unset), None, "{unset:?}");
        }
    }

    #[test]
    fn bearings_are_ned() {
        assert_eq!(bearing_deg([0.0, 0.0], [10.0, 0.0]), 0.0);
        assert!((bearing_deg([0.0, 0.0], [0.0, 10.0]) - 90.0).abs() < 1e-12);
        assert!((bearing_deg([0.0, 0.0], [-1.0, -1.0]) + 135.0).abs() < 1e-12);
        assert!((heading_difference(179.0, -179.0) + 2.0).abs() < 1e-12);
    }
}
