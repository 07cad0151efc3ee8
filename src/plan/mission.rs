//! What the planner is given and gives: the mission, how a plan is made, the planned pass
//! states and the legs as flown.

use super::error::PlanError;
use super::leg::{LegSettings, LegState};
use super::route::{Route, RouteProblem, RouteSettings};
use crate::ocp::plant::idx;
use crate::ocp::problem::TrajectorySample;
use crate::world::polyline_length;

/// One leg of a plan as flown: a trajectory in the world frame from `t = 0` at its start, and
/// the waypoint it ends at.
#[derive(Debug, Clone, PartialEq)]
pub struct FlownLeg {
    /// The waypoint the leg ends at.
    pub waypoint: usize,
    /// Duration (s).
    pub time: f64,
    /// The planned pass point (m).
    pub pass: [f64; 2],
    /// The planned end speed (m/s).
    pub speed: f64,
    /// The trajectory: states, actual thrusts and commands.
    pub samples: Vec<TrajectorySample>,
    /// The planned energy (J).
    pub energy: f64,
}

impl FlownLeg {
    /// The planned state `t` seconds into the leg (clamped to the leg).
    pub fn at(&self, t: f64) -> TrajectorySample {
        crate::ocp::solve::sample_at(&self.samples, t)
    }

    /// The leg's planned pace: its planned path over its planned time (m/s); for a leg
    /// without samples (an unplanned leg), its planned end speed.
    pub fn pace(&self) -> f64 {
        if self.samples.len() < 2 {
            return self.speed;
        }
        let path = polyline_length(self.samples.iter().map(|s| [s.pose[0], s.pose[1]]));
        if self.time > 0.0 {
            path / self.time
        } else {
            0.0
        }
    }
}

/// A yaw-plane mission as the planner sees it.
#[derive(Debug, Clone, PartialEq)]
pub struct Mission {
    /// The start state.
    pub start: LegState,
    /// Waypoints `[north, east]` (m), in order.
    pub waypoints: Vec<[f64; 2]>,
    /// Radius of the circles of acceptance (m).
    pub rho: f64,
    /// Final surge speed `u_f` (m/s), if asked for.
    pub final_speed: Option<f64>,
    /// Final heading `psi_f` (rad), if asked for.
    pub final_heading: Option<f64>,
    /// Constant current `[north, east, down]` (m/s).
    pub current: [f64; 3],
    /// The route's cruise speed (m/s): the default mission time's.
    pub cruise_speed: f64,
}

/// The mission time a plan is made for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MissionTime {
    /// This many seconds.
    Given(f64),
    /// The time of the least `E + lambda T` with the price `lambda` of the cruise speed
    /// (docs/decisions.md, D81).
    Cruise,
}

/// How far up the ladder a plan is made (docs/decisions.md, D82).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Rung {
    /// The route's legs flown as the database's entries ([`super::entries`]).
    Entries,
    /// Each leg solved as its own OCP between the route's pass states.
    Legs,
    /// The legs refined together through the circles ([`super::window`]).
    Refined,
}

/// How a plan is made.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanSettings {
    /// The route's dynamic programme.
    pub route: RouteSettings,
    /// Each leg's OCP.
    pub leg: LegSettings,
    /// Radius (m) of the circle around a planned pass point a leg must end in.
    pub pass_radius: f64,
    /// End heading (rad) and speed (m/s) box half-widths at an intermediate pass.
    pub pass_tolerance: (f64, f64),
    /// The same at the last waypoint, with final values (inside the arrival check's 2 deg,
    /// 0.05 m/s).
    pub final_tolerance: (f64, f64),
    /// How far up the ladder.
    pub rung: Rung,
}

impl Default for PlanSettings {
    fn default() -> Self {
        Self {
            route: RouteSettings::default(),
            leg: LegSettings::default(),
            pass_radius: 0.05,
            pass_tolerance: (0.2f64.to_radians(), 0.005),
            final_tolerance: (0.5f64.to_radians(), 0.02),
            rung: Rung::Refined,
        }
    }
}

/// A mission plan: the route and its legs as they are flown.
#[derive(Debug, Clone, PartialEq)]
pub struct MissionPlan {
    /// The route (pass points, runs, price on time).
    pub route: Route,
    /// The legs, one per waypoint.
    pub legs: Vec<FlownLeg>,
    /// The rung the legs come from.
    pub rung: Rung,
}

impl MissionPlan {
    /// Planned mission time (s).
    pub fn time(&self) -> f64 {
        self.legs.iter().map(|l| l.time).sum()
    }

    /// Planned energy (J).
    pub fn energy(&self) -> f64 {
        self.legs.iter().map(|l| l.energy).sum()
    }
}

impl Mission {
    pub(super) fn route_problem(&self) -> RouteProblem {
        RouteProblem {
            start: self.start.position(),
            heading: self.start.q[idx::PSI],
            waypoints: self.waypoints.clone(),
            rho: self.rho,
            final_heading: self.final_heading,
            speed: self.start.q[idx::U],
            final_speed: self.final_speed,
        }
    }

    pub(super) fn check(&self) -> Result<(), PlanError> {
        let bad = |field, reason: &str| PlanError::Invalid {
            field,
            reason: reason.to_string(),
        };
        if self.waypoints.is_empty() {
            return Err(bad("waypoints", "must hold one or more points"));
        }
        let finite = self.waypoints.iter().flatten().all(|v| v.is_finite())
            && self.start.q.iter().all(|v| v.is_finite());
        if !finite {
            return Err(bad("waypoints", "and the start must be finite"));
        }
        if !(self.rho.is_finite() && self.rho > 0.0) {
            return Err(bad("rho", "must be finite and > 0"));
        }
        if !(self.cruise_speed.is_finite() && self.cruise_speed > 0.0) {
            return Err(bad("cruise_speed", "must be finite and > 0"));
        }
        Ok(())
    }
}

/// A planned pass: where, on which heading and at which speed a leg ends, and how long it takes.
#[derive(Debug, Clone, PartialEq)]
pub struct PassState {
    /// The pass point (m).
    pub point: [f64; 2],
    /// The pass heading (rad).
    pub heading: f64,
    /// The surge speed (m/s).
    pub speed: f64,
    /// The leg's duration (s).
    pub time: f64,
    /// The energy the leg is modelled with, for an unplanned leg (J).
    pub energy: f64,
    /// A trajectory of the leg to seed its OCP with (from `t = 0` at its start), if known.
    pub seed: Option<Vec<TrajectorySample>>,
}
