//! Flying a mission plan ([`crate::plan`]): each leg's planned trajectory is played as
//! time-indexed references `u(t)`, `psi(t)`, `v(t)` with its planned thrusts as feed-forward
//! forces through the autopilots (planned-heading mode), as WPG-OC plays a database entry
//! (docs/decisions.md, D26), leg after leg.
//!
//! A leg ends when its planned time is over *and* its waypoint has been reached; then the next
//! leg starts. A waypoint reached early does not cut its leg short (the next leg starts from
//! the planned state, at the planned time). A leg whose time is over before its waypoint is
//! reached is followed by the line of sight to its pass point at its end speed until it is.
//! With final values the last waypoint is held until the last leg's time is over, so that the
//! vehicle arrives on `psi_f` at `u_f` as planned.

use super::{Guidance, GuidanceStep, Plane, WaypointOutcome, WaypointTracker};
use crate::control::distribution::Geometry;
use crate::control::{Feedforward, Forces, Measurement, References, VerticalRef, YawRef};
use crate::ocp::problem::TrajectorySample;
use crate::plan::FlownLeg;
use crate::vehicle::VehicleParams;

/// Settings of the plan guidance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanConfig {
    /// Circle of acceptance `rho` (m).
    pub rho: f64,
    /// Maximum miss distance `rho_max` (m), Eq 5.4.
    pub rho_max: f64,
    /// Hold the last waypoint until the last leg's time is over (final values asked for).
    pub hold_last: bool,
}

/// The guidance that flies a plan (module docs).
pub struct PlanGuidance {
    cfg: PlanConfig,
    legs: Vec<FlownLeg>,
    tracker: WaypointTracker,
    geometry: Geometry,
    hold_depth: f64,
    /// The leg being flown and when it started.
    leg: usize,
    t_leg: f64,
}

/// The feed-forward forces of thrust commands `c = [T1, T2, T3, T4]` (Eq 4.12 in the yaw
/// plane).
pub fn command_forces(geometry: &Geometry, c: &[f64; 4]) -> Forces {
    Forces {
        x: c[0] + c[1],
        y: c[2],
        z: 0.0,
        n: geometry.d * (c[0] - c[1]) + geometry.h * c[2],
    }
}

impl PlanGuidance {
    /// The guidance over `waypoints` (NED) flying `legs` (one per waypoint, in order) for the
    /// vehicle `params`, holding depth `z0`.
    pub fn new(
        cfg: PlanConfig,
        legs: Vec<FlownLeg>,
        waypoints: Vec<[f64; 3]>,
        params: &VehicleParams,
        z0: f64,
    ) -> Self {
        let mut tracker = WaypointTracker::new(waypoints, Plane::Yaw, cfg.rho, cfg.rho_max);
        tracker.hold_last(cfg.hold_last);
        Self {
            cfg,
            legs,
            tracker,
            geometry: Geometry::from(&params.thrusters),
            hold_depth: z0,
            leg: 0,
            t_leg: 0.0,
        }
    }

    /// The plan's legs.
    pub fn legs(&self) -> &[FlownLeg] {
        &self.legs
    }

    /// Move on to the next leg when this one's time is over and its waypoint reached.
    fn advance_leg(&mut self, t: f64) {
        while let Some(l) = self.legs.get(self.leg) {
            let over = t - self.t_leg >= l.time;
            let reached = self.tracker.active().is_none_or(|k| k > l.waypoint);
            if !(over && reached) || self.leg + 1 >= self.legs.len() {
                break;
            }
            self.t_leg += l.time;
            self.leg += 1;
        }
    }

    fn planned(&self, s: &TrajectorySample) -> (References, Feedforward) {
        let refs = References {
            surge: s.vel[0],
            sway: Some(s.vel[1]),
            yaw: YawRef::Heading(s.pose[3]),
            vertical: VerticalRef::Depth(self.hold_depth),
        };
        let ff = Feedforward {
            forces: command_forces(&self.geometry, &s.command),
            planned: true,
        };
        (refs, ff)
    }

    /// The line of sight to `p` at `speed`.
    fn line_of_sight(&self, m: &Measurement, p: [f64; 2], speed: f64) -> References {
        References {
            surge: speed,
            sway: None,
            yaw: YawRef::Heading((p[1] - m.eta[1]).atan2(p[0] - m.eta[0])),
            vertical: VerticalRef::Depth(self.hold_depth),
        }
    }
}

impl Guidance for PlanGuidance {
    fn update(&mut self, t: f64, m: &Measurement) -> GuidanceStep {
        let distance = self.tracker.advance(t, m);
        self.advance_leg(t);
        let Some(l) = self.legs.get(self.leg) else {
            return GuidanceStep::finished(m);
        };
        let elapsed = t - self.t_leg;
        if self.leg + 1 == self.legs.len() && elapsed >= l.time {
            self.tracker.hold_last(false);
        }
        let Some(k) = self.tracker.active() else {
            return GuidanceStep::finished(m);
        };
        let (refs, feedforward) = if elapsed < l.time {
            self.planned(&l.at(elapsed))
        } else {
            let last = l.at(l.time);
            let mut refs = self.line_of_sight(m, l.pass, l.speed);
            if self.leg + 1 == self.legs.len() {
                refs.yaw = YawRef::Heading(last.pose[3]);
            }
            (refs, Feedforward::default())
        };
        GuidanceStep {
            refs,
            active: Some(k),
            distance,
            feedforward,
        }
    }

    fn outcomes(&self) -> &[WaypointOutcome] {
        self.tracker.outcomes()
    }
}
