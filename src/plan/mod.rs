//! Mission-level planning: every waypoint's pass point, speed and heading and every leg's time,
//! chosen for the whole mission's energy in a given mission time, then each leg solved as its
//! own optimal control problem ([`leg`]).

pub mod cruise;
pub mod entries;
pub mod leg;
pub mod replan;
pub mod route;
pub mod turn;
pub mod window;

use crate::ocp::plant::{idx, PlantKind, ReducedModel, Space};
use crate::ocp::problem::TrajectorySample;
use crate::ocp::transcription::Transcription;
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
    /// The route's legs flown as the database's entries ([`entries`]).
    Entries,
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
            speed: self.start.q[idx::U],
            final_speed: self.final_speed,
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
            let route = best_route(&p, s, &pricing);
            route.with_runs(p.timed_runs(&route.pass, &cruise, lambda), lambda)
        }
    };
    Ok(route)
}

/// The planned pass state of waypoint `j` of `route`, with the legs' `bearings` continuous
/// from the start heading: heading halfway through the turn there (the final heading at the
/// last, on the last bearing's wrap), body surge speed the mean of the two legs' water speeds
/// (`u_f` at the last).
fn pass_state(m: &Mission, route: &Route, bearings: &[f64], j: usize) -> (f64, f64) {
    let last = j + 1 == route.pass.len();
    if last {
        let b = bearings[j];
        let psi = m.final_heading.map_or(b, |f| b + wrap_pi(f - b));
        let u = m.final_speed.unwrap_or(route.runs[j].water);
        return (psi, u);
    }
    let psi = bearings[j] + 0.5 * (bearings[j + 1] - bearings[j]);
    (psi, 0.5 * (route.runs[j].water + route.runs[j + 1].water))
}

/// The bearings of the legs through `pass` from `start`, continuous: each the short way round
/// from the one before, the first from the start heading `psi0`.
fn continuous_bearings(start: [f64; 2], psi0: f64, pass: &[[f64; 2]]) -> Vec<f64> {
    let mut prev = psi0;
    route::bearings(start, pass)
        .into_iter()
        .map(|b| {
            prev += wrap_pi(b - prev);
            prev
        })
        .collect()
}

/// Longer times a leg is retried with when its OCP does not reach its pass state in the
/// route's time, as factors of it (docs/decisions.md, D82).
pub const RETRY_TIMES: [f64; 2] = [1.5, 2.5];

/// Whether a solved leg reached its goal: the SCP converged and [`ends_inside`].
pub fn reached(tr: &Transcription, goal: &LegGoal, plan: &leg::LegPlan) -> bool {
    plan.report.status.is_converged() && ends_inside(tr, goal, plan)
}

/// Whether the re-simulated end of a solved leg is in the goal's circle and end boxes (1 mm
/// and 1e-3 of slack for the re-simulation).
pub fn ends_inside(tr: &Transcription, goal: &LegGoal, plan: &leg::LegPlan) -> bool {
    let end = plan.end();
    let d = (end.q[idx::X] - goal.center[0]).hypot(end.q[idx::Y] - goal.center[1]);
    d <= goal.radius + 1e-3 && tr.terminal_violation(&end.q) <= 1e-3
}

/// Solve one leg from `start` to `goal` in `time` seconds, seeded by `seed` if given, else
/// (and when that fails) along a Hermite curve, retried with the longer times of
/// [`RETRY_TIMES`]; `None` if no attempt reaches the goal.
fn solve_one(
    model: &ReducedModel,
    start: &LegState,
    goal: &LegGoal,
    (time, seed): (f64, Option<&[TrajectorySample]>),
    s: &LegSettings,
) -> Result<Option<leg::LegPlan>, PlanError> {
    if let Some(samples) = seed {
        let tr = transcription(model, start, goal, time, s);
        let plan = solve_leg(&tr, goal, leg::resampled_seed(&tr, samples, 0.0), s)?;
        if reached(&tr, goal, &plan) {
            return Ok(Some(plan));
        }
    }
    for f in std::iter::once(1.0).chain(RETRY_TIMES) {
        let tr = transcription(model, start, goal, f * time, s);
        let psi = goal
            .heading
            .unwrap_or_else(|| leg::end_heading(start, goal.pass, start.q[idx::PSI]));
        let seed = hermite_seed(&tr, start, goal.pass, psi);
        let plan = solve_leg(&tr, goal, seed, s)?;
        if reached(&tr, goal, &plan) {
            return Ok(Some(plan));
        }
    }
    Ok(None)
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

/// The pass states of a route (`pass_state`).
pub fn route_passes(m: &Mission, route: &Route) -> Vec<PassState> {
    let bearings = continuous_bearings(m.start.position(), m.start.q[idx::PSI], &route.pass);
    (0..route.pass.len())
        .map(|j| {
            let (heading, speed) = pass_state(m, route, &bearings, j);
            PassState {
                point: route.pass[j],
                heading,
                speed,
                time: route.runs[j].time,
                energy: route.runs[j].energy,
                seed: None,
            }
        })
        .collect()
}

/// Each leg solved as its own OCP between the pass states `passes`, in order, each from where
/// the last ended (module docs of [`leg`]); the last leg ends on the mission's final values
/// (free heading and speed without them). A leg whose OCP reaches its pass state in none of
/// the times tried is left unplanned (no samples: it is flown by the line of sight, and the
/// next leg is planned from the steady pass state).
pub fn solve_legs_between(
    m: &Mission,
    params: &VehicleParams,
    passes: &[PassState],
    s: &PlanSettings,
) -> Result<Vec<FlownLeg>, PlanError> {
    let model = ReducedModel::new(PlantKind::Nonlinear, Space::YawPlane, params, m.current);
    let mut start = m.start;
    let mut out = Vec::with_capacity(passes.len());
    for (j, p) in passes.iter().enumerate() {
        let last = j + 1 == passes.len();
        let (tol_psi, tol_u) = if last {
            s.final_tolerance
        } else {
            s.pass_tolerance
        };
        let (heading, speed) = if last {
            let psi_f = m.final_heading.map(|f| p.heading + wrap_pi(f - p.heading));
            (psi_f, m.final_speed)
        } else {
            (Some(p.heading), Some(p.speed))
        };
        let goal = LegGoal {
            center: p.point,
            radius: s.pass_radius,
            pass: p.point,
            heading,
            speed,
            heading_tolerance: tol_psi,
            speed_tolerance: tol_u,
        };
        let solved = solve_one(&model, &start, &goal, (p.time, p.seed.as_deref()), &s.leg)?;
        let (time, energy, samples) = match solved {
            Some(plan) => {
                start = plan.end();
                (plan.time, plan.energy, plan.samples)
            }
            None => {
                start = LegState::steady(&model, p.point, p.heading, p.speed);
                (p.time, p.energy, Vec::new())
            }
        };
        out.push(FlownLeg {
            waypoint: j,
            time,
            pass: p.point,
            speed: speed.unwrap_or(p.speed),
            energy,
            samples,
        });
    }
    Ok(out)
}

/// What a plan is made from: the database's turn energies, and for [`Rung::Entries`] its
/// entries with Algorithm 2's distance constant.
#[derive(Clone, Copy)]
pub struct PlanInputs<'a> {
    /// Turn energies ([`turn`]).
    pub turns: &'a TurnModel,
    /// The database indexed for look-ups, and `kappa`.
    pub entries: Option<(&'a crate::db::lookup::Lookup<'a>, f64)>,
}

/// Plan a mission (module docs): the route, its legs, and on [`Rung::Refined`] the legs
/// refined together.
pub fn plan_mission(
    m: &Mission,
    params: &VehicleParams,
    inputs: PlanInputs,
    time: MissionTime,
    s: &PlanSettings,
) -> Result<MissionPlan, PlanError> {
    let route = plan_route(m, params, inputs.turns, time, &s.route)?;
    let legs = match (s.rung, inputs.entries) {
        (Rung::Entries, Some((lookup, kappa))) => {
            entries::entry_legs(m, params, &route, lookup, kappa, s)?
        }
        (Rung::Entries, None) => {
            return Err(PlanError::Invalid {
                field: "rung",
                reason: "entries need the database's entries".into(),
            })
        }
        (Rung::Legs, _) => solve_legs_between(m, params, &route_passes(m, &route), s)?,
        (Rung::Refined, _) => {
            let legs = solve_legs_between(m, params, &route_passes(m, &route), s)?;
            refined(m, params, legs, s)?
        }
    };
    Ok(MissionPlan {
        route,
        legs,
        rung: s.rung,
    })
}

/// Missions longer than this (s) are not refined through the mission bound, whose work grows
/// faster than the mission's length (minutes for an hour of mission); their legs are refined
/// window by window ([`window::refine`]).
pub const PASS_BOUND_MAX_TIME: f64 = 1500.0;

/// The top rung ([`window`]): the legs between the pass states of the mission bound through
/// the pass circles in the legs' time if it converges and every leg reaches its pass, else the
/// legs refined together, else the legs as they are.
fn refined(
    m: &Mission,
    params: &VehicleParams,
    legs: Vec<FlownLeg>,
    s: &PlanSettings,
) -> Result<Vec<FlownLeg>, PlanError> {
    let time: f64 = legs.iter().map(|l| l.time).sum();
    let bound = (time <= PASS_BOUND_MAX_TIME)
        .then(|| window::pass_bound(m, params, time, s))
        .flatten();
    if let Some(b) = bound {
        let model = ReducedModel::new(PlantKind::Nonlinear, Space::YawPlane, params, m.current);
        let between = solve_legs_between(m, params, &bound_passes(&b, &model), s)?;
        if between.iter().all(|l| !l.samples.is_empty()) {
            return Ok(between);
        }
    }
    window::refine(m, params, &legs, s)
}

/// The pass states of a mission bound: its node at each pass, each leg seeded with its nodes
/// (thrusts at the surge trim of `model`).
pub fn bound_passes(
    b: &crate::ocp::mission_bound::MissionBound,
    model: &ReducedModel,
) -> Vec<PassState> {
    let h = b.time / b.intervals.max(1) as f64;
    let node_of = |t: f64| ((t / h).round() as usize).min(b.nodes.len() - 1);
    let mut k0 = 0;
    b.passes
        .iter()
        .zip(&b.legs)
        .map(|(p, l)| {
            let k = node_of(p.t);
            let n = b.nodes[k];
            let t0 = b.nodes[k0][0];
            let seed = b.nodes[k0..=k]
                .iter()
                .map(|q| {
                    let trim = model.thrusters.expand(&model.surge_trim(q[4]));
                    TrajectorySample {
                        t: q[0] - t0,
                        pose: [q[1], q[2], 0.0, q[3]],
                        vel: [q[4], q[5], 0.0, q[6]],
                        thrust: trim,
                        command: trim,
                    }
                })
                .collect();
            let time = n[0] - t0;
            k0 = k;
            PassState {
                point: [n[1], n[2]],
                heading: n[3],
                speed: n[4],
                time,
                energy: l.energy,
                seed: Some(seed),
            }
        })
        .collect()
}
