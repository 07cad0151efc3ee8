//! Mission-level planning: every waypoint's pass point, speed and heading and every leg's time,
//! chosen for the whole mission's energy in a given mission time, then each leg solved as its
//! own optimal control problem ([`leg`]).

pub mod cruise;
pub mod leg;
pub mod route;
pub mod turn;
pub mod window;

use crate::ocp::plant::{idx, PlantKind, ReducedModel, Space};
use crate::ocp::problem::TrajectorySample;
use crate::vehicle::kinematics::wrap_pi;
use crate::vehicle::VehicleParams;
use cruise::Cruise;
use leg::{hermite_seed, solve_leg, transcription, LegGoal, LegSettings, LegState};
use route::{best_route, route_in_time, Pricing, Route, RouteProblem, RouteSettings};
use turn::TurnModel;

/// Errors of planning.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// A field of the mission is out of range.
    #[error("mission plan: `{field}` {reason}")]
    Invalid {
        /// The field.
        field: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// The SCP could not be set up.
    #[error("mission plan: {0}")]
    Solver(String),
}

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
    /// Each leg solved as its own OCP between the route's pass states.
    Legs,
    /// The legs refined together through the circles ([`window`]).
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
    fn route_problem(&self) -> RouteProblem {
        RouteProblem {
            start: self.start.position(),
            heading: self.start.q[idx::PSI],
            waypoints: self.waypoints.clone(),
            rho: self.rho,
            final_heading: self.final_heading,
        }
    }

    fn check(&self) -> Result<(), PlanError> {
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

/// The price on time (J/s) at which steady cruise in still water runs at `u`:
/// `u P'(u) - P(u)` (the stationarity of `(P(u) + lambda) / u`, [`cruise`]).
pub fn price_of_speed(cruise: &Cruise, u: f64) -> f64 {
    let e = 1e-5;
    let dp = (cruise.power(u + e) - cruise.power(u - e)) / (2.0 * e);
    (u * dp - cruise.power(u)).max(0.0)
}

/// The route of a mission in the given time (docs/decisions.md, D81 for the default).
pub fn plan_route(
    m: &Mission,
    params: &VehicleParams,
    turns: &TurnModel,
    time: MissionTime,
    s: &RouteSettings,
) -> Result<Route, PlanError> {
    m.check()?;
    let cruise = Cruise::new(params, [m.current[0], m.current[1]]);
    let p = m.route_problem();
    let route = match time {
        MissionTime::Given(t) => {
            if !(t.is_finite() && t > 0.0) {
                return Err(PlanError::Invalid {
                    field: "time",
                    reason: format!("{t} s: must be finite and > 0"),
                });
            }
            route_in_time(&p, s, &cruise, turns, t)
        }
        MissionTime::Cruise => {
            let lambda = price_of_speed(&cruise, m.cruise_speed);
            let pricing = Pricing {
                cruise: &cruise,
                turns,
                lambda,
            };
            best_route(&p, s, &pricing)
        }
    };
    Ok(route)
}

/// The planned pass state of waypoint `j` of `route`: heading halfway through the turn there
/// (the final heading at the last), body surge speed the mean of the two legs' water speeds
/// (`u_f` at the last).
fn pass_state(m: &Mission, route: &Route, bearings: &[f64], j: usize) -> (f64, f64) {
    let last = j + 1 == route.pass.len();
    if last {
        let psi = m.final_heading.unwrap_or(route.runs[j].heading);
        let u = m.final_speed.unwrap_or(route.runs[j].water);
        return (psi, u);
    }
    let psi = bearings[j] + 0.5 * wrap_pi(bearings[j + 1] - bearings[j]);
    (psi, 0.5 * (route.runs[j].water + route.runs[j + 1].water))
}

/// Each leg of `route` solved as its own OCP, in order, each from where the last ended
/// (module docs of [`leg`]).
pub fn solve_legs(
    m: &Mission,
    params: &VehicleParams,
    route: &Route,
    s: &PlanSettings,
) -> Result<Vec<FlownLeg>, PlanError> {
    let model = ReducedModel::new(PlantKind::Nonlinear, Space::YawPlane, params, m.current);
    let bearings = route.bearings(m.start.position());
    let mut start = m.start;
    let mut out = Vec::with_capacity(route.pass.len());
    for (j, &pass) in route.pass.iter().enumerate() {
        let (psi, u) = pass_state(m, route, &bearings, j);
        let last = j + 1 == route.pass.len();
        let (tol_psi, tol_u) = if last {
            s.final_tolerance
        } else {
            s.pass_tolerance
        };
        let goal = LegGoal {
            center: pass,
            radius: s.pass_radius,
            pass,
            heading: (!last || m.final_heading.is_some()).then_some(psi),
            speed: (!last || m.final_speed.is_some()).then_some(u),
            heading_tolerance: tol_psi,
            speed_tolerance: tol_u,
        };
        let tr = transcription(&model, &start, &goal, route.runs[j].time, &s.leg);
        let seed = hermite_seed(&tr, &start, pass, psi);
        let plan = solve_leg(&tr, &goal, seed, &s.leg)?;
        start = plan.end();
        out.push(FlownLeg {
            waypoint: j,
            time: plan.time,
            pass,
            speed: u,
            energy: plan.energy,
            samples: plan.samples,
        });
    }
    Ok(out)
}

/// Plan a mission (module docs): the route, its legs, and on [`Rung::Refined`] the legs
/// refined together.
pub fn plan_mission(
    m: &Mission,
    params: &VehicleParams,
    turns: &TurnModel,
    time: MissionTime,
    s: &PlanSettings,
) -> Result<MissionPlan, PlanError> {
    let route = plan_route(m, params, turns, time, &s.route)?;
    let legs = solve_legs(m, params, &route, s)?;
    let legs = match s.rung {
        Rung::Legs => legs,
        Rung::Refined => window::refine(m, params, &legs, s)?,
    };
    Ok(MissionPlan {
        route,
        legs,
        rung: s.rung,
    })
}
