//! The points that `rov-oc export` ([`crate::export`]) adds to a scenario's waypoints, told
//! apart from waypoints when a QGroundControl mission is read (docs/decisions.md, D77). Both
//! carry a yaw (param 4, [`super::mavlink`]), which ArduSub does not fly and a mission from
//! another planner seldom sets, so a mission without such yaws reads as it always did:
//!
//! * **the start**: a first waypoint with a yaw, straight below the home position
//!   ([`BELOW_HOME_M`]). The vehicle is launched at home and dives there; the scenario starts
//!   at that point, heading along its yaw.
//! * **the start of the final segment**: a second-last waypoint whose yaw is its bearing to the
//!   last one ([`BEARING_TOLERANCE_DEG`]) and, when the last one has a yaw, equal to it. It is
//!   the turn-in point of a final approach at `psi_f` (the last waypoint's yaw) or, without
//!   one, the point where the final values begin. The final segment gives the final values:
//!   `u_f` is the speed of a `DO_CHANGE_SPEED` between the two points, `w_f` that speed times
//!   the segment's depth change over its horizontal length (rounded to 0.1 mm/s; a level
//!   segment gives none).
//!
//! A last waypoint with a yaw and no such segment still gives the final heading `psi_f`: a
//! heading at the last waypoint is what the yaw states.

use super::mavlink::{bearing_deg, heading_difference, BEARING_TOLERANCE_DEG, BELOW_HOME_M};

/// A `NAV_WAYPOINT` as read.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Read {
    /// NED position (m).
    pub ned_m: [f64; 3],
    /// Where it is in the file.
    pub item: String,
    /// Acceptance radius, param 2 (m).
    pub radius: f64,
    /// The heading its yaw states (deg), if any.
    pub heading_deg: Option<f64>,
    /// The speed of the leg to it (m/s): the last `DO_CHANGE_SPEED` before it.
    pub speed: Option<f64>,
    /// Whether a `DO_CHANGE_SPEED` stands between it and the waypoint before it.
    pub own_speed: bool,
}

/// The waypoints sorted into the start, the route and the final values.
#[derive(Debug, Clone, Default, PartialEq)]
pub(super) struct Roles {
    /// The start position (m) and heading (deg), from a start waypoint.
    pub start: Option<([f64; 3], f64)>,
    /// The route's waypoints.
    pub route: Vec<Read>,
    /// `u_f` (m/s).
    pub u: Option<f64>,
    /// `w_f` (m/s).
    pub w: Option<f64>,
    /// `psi_f` (deg).
    pub psi_deg: Option<f64>,
    /// What was recognised, for the mission's notes.
    pub notes: Vec<String>,
}

/// Sort `points` (module docs); `home` is the home position `[north, east]` (m), if known.
pub(super) fn recognise(points: Vec<Read>, home: Option<[f64; 2]>) -> Roles {
    let mut r = Roles {
        route: points,
        ..Roles::default()
    };
    take_start(&mut r, home);
    take_final_segment(&mut r);
    if r.psi_deg.is_none() {
        r.psi_deg = r.route.last().and_then(|w| w.heading_deg);
    }
    let last = r.route.len().saturating_sub(1);
    for w in &r.route[..last] {
        if w.heading_deg.is_some() {
            r.notes
                .push(format!("{}: the yaw (param4) is not flown", w.item));
        }
    }
    r
}

/// The start: a first waypoint with a yaw straight below home, unless it is the only one.
fn take_start(r: &mut Roles, home: Option<[f64; 2]>) {
    let (Some(home), Some(first)) = (home, r.route.first()) else {
        return;
    };
    let Some(heading) = first.heading_deg else {
        return;
    };
    let off = (first.ned_m[0] - home[0]).hypot(first.ned_m[1] - home[1]);
    if off > BELOW_HOME_M || r.route.len() < 2 {
        return;
    }
    let p = r.route.remove(0);
    r.notes.push(format!(
        "{}: the start, {} m below home, heading {heading} deg (a waypoint with a yaw below \
         home)",
        p.item, p.ned_m[2]
    ));
    r.start = Some((p.ned_m, heading));
}

/// The final segment: the second-last waypoint, if its yaw is its bearing to the last.
fn take_final_segment(r: &mut Roles) {
    let n = r.route.len();
    if n < 2 {
        return;
    }
    let (k, w) = (&r.route[n - 2], &r.route[n - 1]);
    let (a, b) = ([k.ned_m[0], k.ned_m[1]], [w.ned_m[0], w.ned_m[1]]);
    let length = (b[0] - a[0]).hypot(b[1] - a[1]);
    let Some(yaw) = k.heading_deg else {
        return;
    };
    let along = heading_difference(yaw, bearing_deg(a, b)).abs() <= BEARING_TOLERANCE_DEG;
    let same = w
        .heading_deg
        .is_none_or(|h| heading_difference(h, yaw).abs() <= BEARING_TOLERANCE_DEG);
    if length < 0.1 || !along || !same {
        return;
    }
    r.psi_deg = w.heading_deg;
    r.u = w.speed.filter(|_| w.own_speed);
    let dz = w.ned_m[2] - k.ned_m[2];
    r.w = match w.speed {
        Some(u) if dz.abs() > 1e-3 => Some((u * dz / length * 1e4).round() / 1e4),
        _ => None,
    };
    if dz.abs() > 1e-3 && w.speed.is_none() {
        r.notes.push(format!(
            "{}: the final segment changes depth but has no speed: no w_f",
            w.item
        ));
    }
    let k = r.route.remove(n - 2);
    r.notes.push(format!(
        "{}: the start of the final segment ({:.2} m to the last waypoint at {yaw:.2} deg): \
         not a waypoint",
        k.item, length
    ));
    let last = r.route.last_mut().expect("the last waypoint stays");
    last.speed = k.speed;
    last.own_speed = k.own_speed;
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(n: f64, e: f64, z: f64, heading: Option<f64>, speed: f64, own: bool) -> Read {
        Read {
            ned_m: [n, e, z],
            item: format!("wp({n}, {e})"),
            radius: 3.0,
            heading_deg: heading,
            speed: Some(speed),
            own_speed: own,
        }
    }

    #[test]
    fn the_start_and_the_final_segment_are_taken_out_of_the_route() {
        let pts = vec![
            read(0.0, 0.0, 5.0, Some(60.0), 0.5, true),
            read(20.0, 0.0, 5.0, None, 0.5, true),
            // The turn-in point 10 m before the last waypoint on the line at 90 deg.
            read(20.0, 10.0, 5.0, Some(90.0), 0.5, true),
            read(20.0, 20.0, 8.0, Some(90.0), 0.6, true),
        ];
        let r = recognise(pts, Some([0.0, 0.0]));
        assert_eq!(r.start, Some(([0.0, 0.0, 5.0], 60.0)));
        assert_eq!(r.route.len(), 2);
        assert_eq!((r.u, r.psi_deg), (Some(0.6), Some(90.0)));
        // 3 m down over 10 m at 0.6 m/s.
        assert_eq!(r.w, Some(0.18));
        assert_eq!(r.route[1].speed, Some(0.5));
    }

    #[test]
    fn missions_without_the_yaws_read_as_waypoints() {
        let plain = vec![
            read(0.0, 0.0, 5.0, None, 0.5, true),
            read(20.0, 0.0, 5.0, None, 0.5, false),
            read(20.0, 20.0, 5.0, None, 0.5, false),
        ];
        let r = recognise(plain.clone(), Some([0.0, 0.0]));
        assert_eq!(
            (r.route, r.start, r.u, r.psi_deg),
            (plain, None, None, None)
        );
        // A yaw that is not the bearing to the last waypoint: a waypoint, and the last one's
        // yaw is the final heading.
        let pts = vec![
            read(20.0, 0.0, 5.0, Some(10.0), 0.5, true),
            read(20.0, 20.0, 5.0, Some(45.0), 0.5, false),
        ];
        let r = recognise(pts, Some([0.0, 0.0]));
        assert_eq!(r.route.len(), 2);
        assert_eq!(r.psi_deg, Some(45.0));
        assert!(r.notes[0].contains("not flown"), "{:?}", r.notes);
    }
}
