//! Mission-level planning: every waypoint's pass point, speed and heading and every leg's time,
//! chosen for the whole mission's energy in a given mission time, then each leg solved as its
//! own optimal control problem ([`leg`]).

pub mod between;
pub mod cruise;
pub mod entries;
pub mod error;
pub mod leg;
pub mod mission;
pub mod replan;
pub mod route;
pub mod turn;
pub mod window;

use crate::ocp::plant::{idx, PlantKind, ReducedModel, Space};
use crate::ocp::problem::TrajectorySample;
use crate::vehicle::kinematics::wrap_pi;
use crate::vehicle::VehicleParams;
pub use between::{ends_inside, plan_rest_of_leg, reached, solve_legs_between, RETRY_TIMES};
use cruise::Cruise;
pub use error::PlanError;
pub use mission::{FlownLeg, Mission, MissionPlan, MissionTime, PassState, PlanSettings, Rung};
use route::{best_route, route_in_time, Pricing, Route, RouteSettings};
use turn::TurnModel;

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
/// the pass circles in the legs' time if it converges and every leg reaches its pass in the
/// bound's time for it, else the legs refined together, else the legs as they are. A leg
/// between the bound's passes that needed a longer time ([`RETRY_TIMES`]) would move every
/// later pass off the bound's schedule and lengthen the mission the route chose, so it sends
/// the plan down to the next rung (docs/decisions.md, D159).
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
        let passes = bound_passes(&b, &model);
        let between = solve_legs_between(m, params, &passes, s)?;
        let on_time = |(l, p): (&FlownLeg, &PassState)| {
            !l.samples.is_empty() && l.time <= p.time * (1.0 + 1e-9) + 1e-9
        };
        if between.iter().zip(&passes).all(on_time) {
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
