//! Guidance: the layer that turns a route into autopilot [`References`] at every control step.
//!
//! * [`Guidance`] is the small trait every guidance law implements: line of sight ([`los`],
//!   Sec 5.2), the optimal-control guidance (Algorithm 2) and the obstacle-avoidance layer
//!   [`avoid::Avoid`] that wraps another guidance (Algorithm 3).
//! * [`route::RouteConfig`] holds the settings every law takes from the route (plane, circle of
//!   acceptance, speeds, final values); [`method::Method`] names the laws a mission can be
//!   flown with.
//! * [`WaypointTracker`] is the shared waypoint bookkeeping: circle/sphere of acceptance
//!   (Eq 5.3, 5.7, 5.8) and missed-waypoint detection (Eq 5.4); a guidance law owns one.
//! * [`mission::run_mission`] flies any [`Guidance`] with the autopilots on a simulated plant and
//!   always ends: all waypoints done, or a stated [`mission::StopReason`].

#[doc(hidden)]
pub mod aim;
#[doc(hidden)]
pub mod approach;
pub mod avoid;
pub mod ilos;
pub mod los;
pub mod method;
pub mod mission;
pub mod oc;
pub mod path;
pub mod plan;
pub mod route;

use crate::control::Measurement;
pub use crate::control::References;
use crate::vehicle::limits::VEHICLE_LENGTH;
use serde::{Deserialize, Serialize};

/// Which plane the guidance works in (Sec 5.2.1-5.2.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Plane {
    /// Yaw plane (Sec 5.2.1): heading from the LOS angle (Eq 5.1), depth held at the start depth.
    Yaw,
    /// Pitch plane (Sec 5.2.2): heading held, surge and heave speeds by Algorithm 1.
    Pitch,
    /// 3D (Sec 5.2.3): heading from Eq 5.1, surge and heave speeds by Algorithm 1, sphere of
    /// acceptance (Eq 5.8).
    #[serde(rename = "3d")]
    ThreeD,
}

/// Default radius `rho` of the circle (sphere) of acceptance (m): two vehicle lengths
/// (Sec 5.2.1, after the thesis' reference 21).
pub const DEFAULT_ACCEPTANCE_RADIUS: f64 = 2.0 * VEHICLE_LENGTH;

/// What a guidance law returns at each control step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GuidanceStep {
    /// References for the autopilots.
    pub refs: References,
    /// Index of the active waypoint, `None` once every waypoint is done.
    pub active: Option<usize>,
    /// Distance to the active waypoint in the guidance plane's metric (m); 0 when done.
    pub distance: f64,
    /// Feed-forward forces for the autopilots (a planned thrust trajectory; zero for
    /// feedback-only guidance), see [`crate::control::Autopilot::update_with_feedforward`].
    pub feedforward: crate::control::Feedforward,
}

impl GuidanceStep {
    /// Every waypoint done: stop, and hold the present heading and depth.
    pub fn finished(m: &Measurement) -> Self {
        Self {
            refs: References {
                surge: 0.0,
                sway: None,
                yaw: crate::control::YawRef::Heading(m.eta[5]),
                vertical: crate::control::VerticalRef::Depth(m.eta[2]),
            },
            active: None,
            distance: 0.0,
            feedforward: crate::control::Feedforward::default(),
        }
    }

    /// `true` once every waypoint has been reached or missed.
    pub fn done(&self) -> bool {
        self.active.is_none()
    }
}

/// A guidance law: references for the autopilots from the navigation measurement.
pub trait Guidance {
    /// One control step at time `t` (s): update the waypoint bookkeeping and return the
    /// references. Must not panic on any finite measurement.
    fn update(&mut self, t: f64, m: &Measurement) -> GuidanceStep;

    /// The outcome of every waypoint so far, in route order.
    fn outcomes(&self) -> &[WaypointOutcome];

    /// A new forward-looking sonar scan (Sec 5.5), delivered by the mission runner before the
    /// next [`Guidance::update`]. Guidance laws that do not avoid obstacles ignore it (the
    /// default); [`avoid::Avoid`] (Algorithm 3) decides on it.
    fn sense(&mut self, _scan: &crate::world::sonar::Scan) {}

    /// Called by [`avoid::Avoid`] before each [`Guidance::update`]: `true` while Algorithm 3
    /// steers (the heading this guidance returns is overridden), `false` once it has handed
    /// back. A path-following law freezes its integral state while avoiding and, on the
    /// hand-back, rejoins from where the vehicle is ([`ilos`]); the default ignores it.
    fn avoiding(&mut self, _active: bool) {}

    /// `true` while the guidance steers around an obstacle rather than towards the waypoint
    /// ([`avoid::Avoid`] avoiding or returning): the mission runner does not expect progress
    /// then, and measures it afresh from the end of the detour. The default is `false`.
    fn detouring(&self) -> bool {
        false
    }

    /// Called by [`avoid::Avoid`] at a decision at which a return is in the way, with the
    /// obstacles charted from what the sonar has seen (circles fitted to the returns,
    /// [`avoid::fit_circles`]) and the measurement `m` at time `t`: `true` if this guidance's own
    /// path ahead keeps clear of them (planned round them if need be), so that Algorithm 3 need
    /// not steer (docs/decisions.md, D171). The default, `false`, leaves the way to Algorithm 3;
    /// the plan guidance ([`plan::PlanGuidance`]) plans its detours.
    fn keeps_clear(
        &mut self,
        _t: f64,
        _m: &Measurement,
        _obstacles: &[crate::world::Obstacle],
    ) -> bool {
        false
    }
}

/// What happened to a waypoint.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "status", rename_all = "lowercase")]
pub enum WaypointOutcome {
    /// Not yet done.
    Pending,
    /// Entered the circle/sphere of acceptance at time `t` (Eq 5.3).
    Reached {
        /// Time (s).
        t: f64,
        /// Distance when accepted (m).
        distance: f64,
    },
    /// Missed per Eq 5.4 at time `t`, after a closest approach `d_min < rho_max`.
    Missed {
        /// Time (s).
        t: f64,
        /// Closest approach (m).
        d_min: f64,
    },
}

/// Hysteresis of the missed-waypoint test (m): Eq 5.4's `d_k > d_min` is read as
/// `d_k > d_min + 0.01 m`, so numerical jitter at the closest approach is not a miss
/// (docs/decisions.md, D19).
pub const MISS_HYSTERESIS: f64 = 0.01;

/// Waypoint bookkeeping shared by guidance laws: acceptance (Eq 5.3/5.7/5.8) and missed-waypoint
/// detection (Eq 5.4). Distances are measured in the plane's metric: `x-y` (yaw plane, Eq 5.3),
/// along-heading `x-z` (pitch plane, Eq 5.7), or 3D (Eq 5.8).
#[derive(Debug, Clone, PartialEq)]
pub struct WaypointTracker {
    waypoints: Vec<[f64; 3]>,
    plane: Plane,
    rho: f64,
    rho_max: f64,
    k: usize,
    d_min: f64,
    outcomes: Vec<WaypointOutcome>,
    hold_last: bool,
    misses_held: bool,
}

impl WaypointTracker {
    /// A tracker over `waypoints` (NED) with acceptance radius `rho` and maximum miss distance
    /// `rho_max > rho`.
    pub fn new(waypoints: Vec<[f64; 3]>, plane: Plane, rho: f64, rho_max: f64) -> Self {
        let n = waypoints.len();
        Self {
            waypoints,
            plane,
            rho,
            rho_max,
            k: 0,
            d_min: f64::INFINITY,
            outcomes: vec![WaypointOutcome::Pending; n],
            hold_last: false,
            misses_held: false,
        }
    }

    /// Hold (`true`) or release Eq 5.4's miss of the active waypoint: while held it can be
    /// reached but not missed. A planned trajectory may close on a waypoint and draw away from
    /// it again before it passes through its circle as planned (a tight turn at the waypoint
    /// before, 7 m away); the planned guidance holds the miss until the waypoint's leg is over
    /// (docs/decisions.md, D160). Releasing restarts Eq 5.4's closest approach.
    pub fn hold_misses(&mut self, hold: bool) {
        if self.misses_held && !hold {
            self.d_min = f64::INFINITY;
        }
        self.misses_held = hold;
    }

    /// Hold (`true`) or release the last waypoint: while held it is neither accepted nor
    /// missed, whatever the distance. A final approach holds it until the vehicle is on the
    /// final straight, so that crossing its circle on the way to the turn-in point is not an
    /// arrival ([`approach`]). Releasing restarts Eq 5.4's closest approach.
    pub fn hold_last(&mut self, hold: bool) {
        if self.hold_last && !hold && self.on_last() {
            self.d_min = f64::INFINITY;
        }
        self.hold_last = hold;
    }

    /// `true` while the active waypoint is the last one and held.
    pub fn held(&self) -> bool {
        self.hold_last && self.on_last()
    }

    /// Count the active waypoint as missed at time `t` (a path-following law passed its
    /// normal outside the circle of acceptance) and make the next one active. Does nothing
    /// when done.
    pub fn pass(&mut self, t: f64) {
        if let Some(k) = self.active() {
            self.outcomes[k] = WaypointOutcome::Missed {
                t,
                d_min: self.d_min,
            };
            self.k += 1;
            self.d_min = f64::INFINITY;
        }
    }

    /// The waypoints.
    pub fn waypoints(&self) -> &[[f64; 3]] {
        &self.waypoints
    }

    /// The active waypoint's index, `None` when done.
    pub fn active(&self) -> Option<usize> {
        (self.k < self.waypoints.len()).then_some(self.k)
    }

    /// `true` if the active waypoint is the last one.
    pub fn on_last(&self) -> bool {
        self.k + 1 == self.waypoints.len()
    }

    /// The outcomes.
    pub fn outcomes(&self) -> &[WaypointOutcome] {
        &self.outcomes
    }

    /// Distance from `pos` to waypoint `wp` in the plane's metric.
    pub fn distance(&self, pos: &[f64; 3], wp: &[f64; 3]) -> f64 {
        let (dx, dy, dz) = (wp[0] - pos[0], wp[1] - pos[1], wp[2] - pos[2]);
        match self.plane {
            Plane::Yaw => dx.hypot(dy),
            // The pitch plane contains the route, so the horizontal offset is the along-track one.
            Plane::Pitch => dx.hypot(dy).hypot(dz),
            Plane::ThreeD => dx.hypot(dy).hypot(dz),
        }
    }

    /// Advance the bookkeeping for position `pos` at time `t`: accept (Eq 5.3/5.7/5.8) or detect a
    /// miss (Eq 5.4), possibly several waypoints in one call if they overlap. Returns the
    /// distance to the (new) active waypoint, 0 if done.
    pub fn update(&mut self, t: f64, pos: &[f64; 3]) -> f64 {
        self.step(t, pos, None)
    }

    /// [`WaypointTracker::update`] for the measurement `m`, whose velocity also decides the
    /// miss: Eq 5.4's `d_k > d_min` must hold *and* the vehicle must be moving away from the
    /// waypoint (positive range rate from `m`'s body speeds). On the EKF's estimate the 1 Hz
    /// position fixes move the estimate by centimetres at a time; without the range rate such
    /// a correction away from the waypoint, while the vehicle still approaches it, would count
    /// as a miss.
    pub fn advance(&mut self, t: f64, m: &crate::control::Measurement) -> f64 {
        let v = crate::vehicle::kinematics::eta_dot(&m.eta, &m.nu);
        self.step(t, &[m.eta[0], m.eta[1], m.eta[2]], Some([v[0], v[1], v[2]]))
    }

    /// `true` if the velocity `vel` takes `pos` away from `wp` in the plane's metric.
    fn receding(&self, pos: &[f64; 3], wp: &[f64; 3], vel: &[f64; 3]) -> bool {
        let (dx, dy, dz) = (wp[0] - pos[0], wp[1] - pos[1], wp[2] - pos[2]);
        let closing = match self.plane {
            Plane::Yaw => dx * vel[0] + dy * vel[1],
            Plane::Pitch | Plane::ThreeD => dx * vel[0] + dy * vel[1] + dz * vel[2],
        };
        closing < 0.0
    }

    fn step(&mut self, t: f64, pos: &[f64; 3], vel: Option<[f64; 3]>) -> f64 {
        while let Some(k) = self.active() {
            let wp = self.waypoints[k];
            let d = self.distance(pos, &wp);
            if !d.is_finite() {
                return f64::INFINITY;
            }
            if self.held() {
                return d;
            }
            let passed = !self.misses_held
                && d < self.rho_max
                && d > self.d_min + MISS_HYSTERESIS
                && vel.is_none_or(|v| self.receding(pos, &wp, &v));
            if d <= self.rho {
                self.outcomes[k] = WaypointOutcome::Reached { t, distance: d };
            } else if passed {
                self.outcomes[k] = WaypointOutcome::Missed {
                    t,
                    d_min: self.d_min,
                };
            } else {
                self.d_min = self.d_min.min(d);
                return d;
            }
            self.k += 1;
            self.d_min = f64::INFINITY;
        }
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn accepts_inside_rho() {
        let mut t = WaypointTracker::new(
            vec![[10.0, 0.0, 0.0], [20.0, 0.0, 0.0]],
            Plane::Yaw,
            1.0,
            2.0,
        );
        assert!((t.update(0.0, &[0.0, 0.0, 0.0]) - 10.0).abs() < 1e-12);
        t.update(1.0, &[9.5, 0.0, 0.0]);
        assert_eq!(t.active(), Some(1));
        assert!(matches!(t.outcomes()[0], WaypointOutcome::Reached { .. }));
    }

    #[test]
    fn eq_5_4_detects_a_miss_after_the_closest_approach() {
        let mut t = WaypointTracker::new(
            vec![[10.0, 0.0, 0.0], [20.0, 0.0, 0.0]],
            Plane::Yaw,
            1.0,
            3.0,
        );
        // Pass at 1.5 m abeam: never within rho, closest approach within rho_max.
        for k in 0..=200 {
            let x = k as f64 * 0.1;
            t.update(k as f64, &[x, 1.5, 0.0]);
            if t.active() == Some(1) {
                break;
            }
        }
        match t.outcomes()[0] {
            WaypointOutcome::Missed { d_min, .. } => assert!((d_min - 1.5).abs() < 0.02),
            o => panic!("{o:?}"),
        }
    }

    /// While misses are held (D160), the same pass at 1.5 m abeam is not a miss; a turn back
    /// into the circle is an arrival; released, Eq 5.4 starts its closest approach again.
    #[test]
    fn a_held_miss_waits_and_the_waypoint_can_still_be_reached() {
        let wps = vec![[10.0, 0.0, 0.0], [20.0, 0.0, 0.0]];
        let mut t = WaypointTracker::new(wps.clone(), Plane::Yaw, 1.0, 3.0);
        t.hold_misses(true);
        for k in 0..=150 {
            t.update(k as f64, &[k as f64 * 0.1, 1.5, 0.0]);
        }
        assert_eq!(t.outcomes()[0], WaypointOutcome::Pending);
        t.update(151.0, &[10.2, 0.5, 0.0]);
        assert!(matches!(t.outcomes()[0], WaypointOutcome::Reached { .. }));

        let mut t = WaypointTracker::new(wps, Plane::Yaw, 1.0, 3.0);
        t.hold_misses(true);
        for k in 0..=110 {
            t.update(k as f64, &[k as f64 * 0.1, 1.5, 0.0]);
        }
        t.hold_misses(false);
        // Released 1.86 m away and receding: the closest approach restarts there: a miss.
        for k in 111..=130 {
            t.update(k as f64, &[k as f64 * 0.1, 1.5, 0.0]);
        }
        match t.outcomes()[0] {
            WaypointOutcome::Missed { d_min, .. } => {
                assert!((d_min - 1.1f64.hypot(1.5)).abs() < 1e-9, "{d_min}")
            }
            o => panic!("{o:?}"),
        }
    }

    #[test]
    fn a_pass_outside_rho_max_is_neither_reached_nor_missed() {
        let mut t = WaypointTracker::new(vec![[10.0, 0.0, 0.0]], Plane::Yaw, 1.0, 3.0);
        for k in 0..=200 {
            t.update(k as f64, &[k as f64 * 0.1, 5.0, 0.0]);
        }
        assert_eq!(t.outcomes()[0], WaypointOutcome::Pending);
    }

    #[test]
    fn sphere_of_acceptance_uses_depth() {
        let mut t = WaypointTracker::new(vec![[0.0, 0.0, 5.0]], Plane::ThreeD, 1.0, 2.0);
        assert!((t.update(0.0, &[0.0, 0.0, 0.0]) - 5.0).abs() < 1e-12);
        let mut y = WaypointTracker::new(vec![[0.0, 0.0, 5.0]], Plane::Yaw, 1.0, 2.0);
        assert_eq!(y.update(0.0, &[0.0, 0.0, 0.0]), 0.0);
    }
}
