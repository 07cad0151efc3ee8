//! Re-planning from the actual state (docs/decisions.md, D83): when the vehicle is off its
//! plan, the rest of the current leg is solved again from the estimated state, warm-started
//! from the plan, within a deterministic budget; if the solve does not finish inside it, the
//! plan is kept.
//!
//! # When
//!
//! [`Thresholds`]: the estimated position more than 0.5 m from the planned one, the heading
//! more than 5 deg or the surge speed more than 0.05 m/s off, checked at every control step and
//! at every waypoint switch (a new leg starts from where the vehicle is, not where the plan
//! put it), at most once every [`ReplanSettings::cooldown`] seconds, and never in the last
//! [`ReplanSettings::min_horizon`] seconds of a leg (too short to correct anything).
//!
//! # What
//!
//! From the estimated state (thrusts as planned at that time: the guidance does not see the
//! actual ones), to the leg's planned end if it is at most [`ReplanSettings::horizon`] (20 s)
//! away, else to the plan's state that far ahead (position within 0.2 m, heading and speed
//! within the pass boxes), on at most [`ReplanSettings::max_intervals`] (8) shooting
//! intervals, seeded by the plan from now on ([`super::leg::resampled_seed`]). A fresh
//! re-plan far off the plan is given at least [`fresh_time`], the distance at the leg's planned
//! pace (docs/decisions.md, D164).
//!
//! # Budget
//!
//! At most [`ReplanSettings::subproblems`] (3) SCP subproblems of at most
//! [`ReplanSettings::qp_iterations`] (30) interior-point iterations each: a count, not a clock, so
//! the flown result does not depend on the machine. The solution is used if its re-simulated
//! end reaches the rejoin state (whatever the SCP's status: [`super::reached`],
//! docs/decisions.md, D159), or if it stopped at the cap with that end within half of each
//! trigger threshold of the rejoin state (so it does not trigger the next re-plan by itself);
//! otherwise the plan is kept (a fallback, logged with its reason).

use super::leg::{
    hermite_seed, resampled_seed, solve_leg, transcription, LegGoal, LegPlan, LegSettings, LegState,
};
use crate::ocp::plant::{idx, ReducedModel};
use crate::ocp::problem::TrajectorySample;
use crate::ocp::scp::{KeepOut, ScpSettings, ScpStatus};
use crate::vehicle::kinematics::wrap_pi;
use serde::Serialize;

/// When the vehicle counts as off its plan (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Thresholds {
    /// Position error (m).
    #[serde(rename = "position_m")]
    pub position: f64,
    /// Heading error (rad).
    #[serde(rename = "heading_rad")]
    pub heading: f64,
    /// Surge speed error (m/s).
    #[serde(rename = "speed_mps")]
    pub speed: f64,
}

impl Default for Thresholds {
    fn default() -> Self {
        Self {
            position: 0.5,
            heading: 5f64.to_radians(),
            speed: 0.05,
        }
    }
}

/// How re-plans are made (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct ReplanSettings {
    /// When to re-plan.
    pub thresholds: Thresholds,
    /// Longest horizon of a re-plan (s).
    pub horizon: f64,
    /// Shortest time left on a leg worth re-planning (s).
    pub min_horizon: f64,
    /// Most shooting intervals.
    pub max_intervals: usize,
    /// Most SCP subproblems.
    pub subproblems: usize,
    /// Most interior-point iterations per subproblem.
    pub qp_iterations: u32,
    /// Least time between two re-plans (s).
    pub cooldown: f64,
    /// Radius of the circle around the planned rejoin point (m).
    pub rejoin_radius: f64,
}

impl Default for ReplanSettings {
    fn default() -> Self {
        Self {
            thresholds: Thresholds::default(),
            horizon: 20.0,
            min_horizon: 4.0,
            max_intervals: 8,
            subproblems: 3,
            qp_iterations: 30,
            cooldown: 5.0,
            rejoin_radius: 0.2,
        }
    }
}

/// Why a re-plan was made.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Trigger {
    /// A new leg starts away from its planned start.
    WaypointSwitch,
    /// The position error exceeded its threshold.
    Position,
    /// The heading error exceeded its threshold.
    Heading,
    /// The speed error exceeded its threshold.
    Speed,
    /// No plan to follow: an unplanned leg, or one given up after a failed re-plan far off
    /// it; a fresh re-plan to the leg's end.
    OffPlan,
    /// An obstacle the sonar has seen is in the way of the reference: the rest of the leg
    /// planned round it (docs/decisions.md, D171).
    Obstacle,
}

impl Trigger {
    /// Every trigger, in report order.
    pub const ALL: [Trigger; 6] = [
        Trigger::WaypointSwitch,
        Trigger::Position,
        Trigger::Heading,
        Trigger::Speed,
        Trigger::OffPlan,
        Trigger::Obstacle,
    ];

    /// The name as reported.
    pub fn name(self) -> &'static str {
        match self {
            Trigger::WaypointSwitch => "waypoint_switch",
            Trigger::Position => "position",
            Trigger::Heading => "heading",
            Trigger::Speed => "speed",
            Trigger::OffPlan => "off_plan",
            Trigger::Obstacle => "obstacle",
        }
    }
}

/// The errors of an estimated state against a planned one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Deviation {
    /// Position (m).
    pub position: f64,
    /// Heading (rad, wrapped).
    pub heading: f64,
    /// Surge speed (m/s).
    pub speed: f64,
}

impl Deviation {
    /// `state` against the planned sample `plan`.
    pub fn of(state: &LegState, plan: &TrajectorySample) -> Self {
        let q = &state.q;
        Self {
            position: (q[idx::X] - plan.pose[0]).hypot(q[idx::Y] - plan.pose[1]),
            heading: wrap_pi(q[idx::PSI] - plan.pose[3]),
            speed: q[idx::U] - plan.vel[0],
        }
    }

    /// The first threshold exceeded, in the order position, heading, speed.
    pub fn trigger(&self, t: &Thresholds) -> Option<Trigger> {
        if self.position > t.position {
            Some(Trigger::Position)
        } else if self.heading.abs() > t.heading {
            Some(Trigger::Heading)
        } else if self.speed.abs() > t.speed {
            Some(Trigger::Speed)
        } else {
            None
        }
    }
}

/// Where a re-plan must end: the plan's state `at` seconds after now, in a circle of `radius`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rejoin {
    /// Seconds from now.
    pub at: f64,
    /// The planned state there.
    pub state: TrajectorySample,
    /// Radius (m) of the circle around the planned position.
    pub radius: f64,
    /// Heading (rad) and speed (m/s) box half-widths.
    pub tolerance: (f64, f64),
    /// Whether the heading and the speed are bound (not at a last waypoint without them).
    pub bound: (bool, bool),
}

impl Rejoin {
    /// The rejoin as a leg's goal: its circle about the rejoin position, its heading and speed
    /// boxes where they are bound.
    pub fn goal(&self) -> LegGoal {
        let p = self.state;
        let pass = [p.pose[0], p.pose[1]];
        LegGoal {
            center: pass,
            radius: self.radius,
            pass,
            heading: self.bound.0.then_some(p.pose[3]),
            speed: self.bound.1.then_some(p.vel[0]),
            heading_tolerance: self.tolerance.0,
            speed_tolerance: self.tolerance.1,
        }
    }
}

/// Why a re-plan was not used.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Fallback {
    /// The SCP could not be set up.
    Setup(String),
    /// The SCP stopped at its budget with the end outside the goal.
    Budget,
    /// The SCP ended otherwise without a usable solution.
    NotConverged(String),
    /// No detour round the charted obstacles reached the leg's end clear of them
    /// (docs/decisions.md, D171).
    Blocked,
}

/// Whether a re-plan stopped at its budget ends close enough to its rejoin state to be used:
/// within half of each threshold that triggers a re-plan (module docs), so that it does not
/// trigger the next one by itself.
fn close_enough(plan: &LegPlan, rejoin: &Rejoin, s: &ReplanSettings) -> bool {
    let d = Deviation::of(&plan.end(), &rejoin.state);
    let t = &s.thresholds;
    d.position <= (0.5 * t.position).max(rejoin.radius)
        && (!rejoin.bound.0 || d.heading.abs() <= 0.5 * t.heading)
        && (!rejoin.bound.1 || d.speed.abs() <= 0.5 * t.speed)
}

/// What a re-plan is seeded with.
#[derive(Debug, Clone, Copy)]
pub enum Seed<'a> {
    /// The planned trajectory `samples` from `offset` seconds into it.
    Plan {
        /// The planned samples.
        samples: &'a [TrajectorySample],
        /// Seconds into them.
        offset: f64,
    },
    /// A fresh path from the vehicle to the rejoin point ([`super::leg::hermite_seed`]): far
    /// off the plan, the plan is no start.
    Fresh,
}

/// The shortest time (s) to go from `state` to the rejoin point in a fresh re-plan: the
/// distance at the leg's planned pace `pace` (its planned path over its planned time, at least
/// [`FRESH_MIN_SPEED`]), the time lost changing speed from the present surge speed to that pace
/// and from it to the rejoin speed at [`FRESH_ACCELERATION`], and the turns through its bearing
/// at the route's turn rate (docs/decisions.md, D164). The plan chose each leg's pace at the
/// route's price on time, so the rest of a leg after a detour is flown at the pace of the
/// rest of the mission: at a given mission time an even speed costs least (the cruise power
/// grows with the cube of the speed). Before, the distance was reckoned at the mean of the
/// present and the rejoin speed (D129), and a leg ending slow was flown slower after a detour
/// than before it.
pub fn fresh_time(state: &LegState, rejoin: &TrajectorySample, pace: f64) -> f64 {
    let q = &state.q;
    let (dx, dy) = (rejoin.pose[0] - q[idx::X], rejoin.pose[1] - q[idx::Y]);
    let d = dx.hypot(dy);
    let b = dy.atan2(dx);
    let turn = wrap_pi(b - q[idx::PSI]).abs() + wrap_pi(rejoin.pose[3] - b).abs();
    let pace = pace.max(FRESH_MIN_SPEED);
    // Changing speed from `u` to `pace` at `a` takes (pace - u) / a and covers the mean of the
    // two over it: it loses (pace - u)^2 / (2 a pace) against the pace.
    let lost = |u: f64| (pace - u.max(0.0)).powi(2) / (2.0 * FRESH_ACCELERATION * pace);
    d / pace + lost(q[idx::U]) + lost(rejoin.vel[0]) + turn / super::route::TURN_RATE
}

/// The slowest pace (m/s) a fresh re-plan's time is reckoned at.
pub const FRESH_MIN_SPEED: f64 = 0.3;

/// The surge acceleration (m/s^2) a fresh re-plan's time reckons its speed changes at: about a
/// third of what the DST-R-100-4's forward pair gives at cruise.
pub const FRESH_ACCELERATION: f64 = 0.05;

/// Solve the re-plan from `state` to `rejoin`, seeded by `seed` (module docs), every node kept
/// out of `keep_out` (empty: open water; a detour's obstacles, docs/decisions.md, D171).
pub fn replan(
    model: &ReducedModel,
    state: &LegState,
    rejoin: &Rejoin,
    seed: Seed,
    s: &ReplanSettings,
    keep_out: &KeepOut,
) -> Result<LegPlan, Fallback> {
    let mut goal = rejoin.goal();
    let pass = goal.pass;
    let settings = LegSettings {
        max_interval: (rejoin.at / s.max_intervals as f64).max(2.0),
        min_intervals: 4,
        scp: ScpSettings {
            max_iterations: s.subproblems,
            qp_max_iterations: s.qp_iterations,
            ..LegSettings::default().scp
        },
        keep_out: keep_out.clone(),
        ..LegSettings::default()
    };
    let mut start = *state;
    let tr;
    let z0 = match seed {
        Seed::Plan { samples, offset } => {
            // Keep the heading on the plan's wrap, so that the terminal box is the plan's.
            let psi0 = crate::ocp::solve::sample_at(samples, offset).pose[3];
            start.q[idx::PSI] = psi0 + wrap_pi(state.q[idx::PSI] - psi0);
            tr = transcription(model, &start, &goal, rejoin.at, &settings);
            resampled_seed(&tr, samples, offset)
        }
        Seed::Fresh => {
            // The plan's heading there, the short way round from the vehicle's.
            if let Some(h) = goal.heading.as_mut() {
                *h = super::leg::end_heading(&start, pass, *h);
            }
            tr = transcription(model, &start, &goal, rejoin.at, &settings);
            let psi = goal.heading.unwrap_or(start.q[idx::PSI]);
            hermite_seed(&tr, &start, pass, psi)
        }
    };
    let plan = solve_leg(&tr, &goal, z0, &settings).map_err(|e| Fallback::Setup(e.to_string()))?;
    let used = super::reached(&tr, &goal, &plan)
        || (plan.report.status == ScpStatus::IterationLimit && close_enough(&plan, rejoin, s));
    match plan.report.status {
        _ if used => Ok(plan),
        ScpStatus::IterationLimit => Err(Fallback::Budget),
        other => Err(Fallback::NotConverged(other.to_string())),
    }
}
