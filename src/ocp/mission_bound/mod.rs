//! The minimum energy of a whole mission: the energy-optimal trajectory through the circles of
//! acceptance of every waypoint, in order, in a given mission time, on the nonlinear yaw-plane
//! plant (docs/decisions.md, D35). It is the reference a waypoint guidance is measured against:
//! no guidance that reaches the same waypoints in the same time, with the same final values,
//! can use less energy (up to the mesh and the local optimality of the solver, below).
//!
//! # The problem
//!
//! `min E = xi int_0^T sum_i |T_i|^1.5 dt` over the thrust commands (Eq 5.9-5.10), on the
//! plant of the database ([`super::plant`], with the scenario's current), from the mission's
//! start state, subject to
//!
//! - the pass constraints `|(x, y)(t_j) - w_j| <= rho` for each waypoint `j` at its pass time
//!   `t_j`, `t_1 < t_2 < ... < t_m = T` (the mission ends in the last circle);
//! - the final values at `T` where the mission asks for them: `|u(T) - u_f|` and
//!   `|psi(T) - psi_f|` within the tolerance the database's entries are accepted with
//!   ([`super::problem::Tolerance`]: 0.05 m/s, 1 deg);
//! - Eq 5.13's `0 <= u <= u_max` at every node and `|T_i| <= T_max`.
//!
//! It is transcribed as the entries are ([`super::transcription`], multiple shooting over
//! piecewise-constant commands, `h <= 2 s`) over the whole mission, each pass constraint a
//! second-order cone on its node's position ([`super::scp::PassConstraint`]), and solved by the
//! same SCP ([`super::scp`]). The subproblem's KKT system is sparse and banded in time, so one
//! subproblem costs about linearly in the number of intervals.
//!
//! # Start
//!
//! Two starts, in turn, until one converges (docs/decisions.md, D57):
//!
//! - **the polyline**: the waypoints' polyline flown at the ground speed of each leg that
//!   minimizes steady cruise energy through the current in the mission time (each leg
//!   minimizes `(P(|g d - c|) + lambda) / g` over its ground speed `g`, `lambda` set by the total
//!   time), crabbing into a cross current (heading and surge speed through the water that give
//!   that ground velocity), heading and speed changes ramped about each vertex, the final
//!   heading's box on the branch nearest the last leg's heading (`-270.14 deg` is `89.86 deg`,
//!   reached by the shorter turn), commands at the surge trim;
//! - **a trajectory of the mission** (a flown run, a plan; [`mission_bound_from`]): its states
//!   and thrusts resampled on the mesh, time-scaled to `T` if it took another time, its pass
//!   times as the first pass nodes. A run that reached every waypoint in `T` is feasible by
//!   construction: it is the start for a mission that the polyline's does not solve.
//!
//! # Obstacles
//!
//! Obstacles at the mission's depth ([`MissionBoundProblem::obstacles`]) are kept out of: every
//! node stays [`CLEARANCE`] (the vehicle's collision radius) clear of each, through half-planes
//! taken afresh at each subproblem's reference ([`super::scp::Scp::with_keep_out`];
//! docs/decisions.md, D162). The polyline start goes round each obstacle in its way on the side
//! away from its centre (`detour.rs`); a trajectory start (a flown run) passes them as it flew.
//! With obstacles the problem is not convex: each start finds the optimum of the way round
//! that it starts on, so every start is solved and the least energy is the bound. Between two
//! nodes the trajectory is a chord, which may cut into the clearance by up to `s^2 / (8 R)` for
//! a chord of `s` past a circle of radius `R` (0.06 m for 1.2 m of chord past a 3 m rock): the
//! bound keeps its nodes clear, as a lower bound should, and reports the least clearance of its
//! nodes ([`MissionBound::clearance`]).
//!
//! # Two meshes
//!
//! A start is solved first on a mesh [`BoundSettings::coarsening`] times coarser (where that
//! still has 40 intervals; its RK4 substeps as many per interval as the fine mesh's), and the
//! coarse optimum, its commands interpolated linearly between the coarse intervals' midpoints
//! (docs/decisions.md, D131), starts the fine solve with the coarse penalty weights and a
//! trust region that shrinks as the mesh grows (D105): the fine mesh then needs few
//! subproblems, none of them rejected on the surveys of `benches/bound.rs`. If the coarse
//! solve or the fine one after it fails, the fine mesh is solved from the start itself.
//!
//! # Pass times
//!
//! The pass times are not fixed by the mission; with them fixed (each pass at a node) the
//! problem is the SCP's. They are found by Newton steps on the pass nodes (D58). Moving pass `j`
//! from `t_j` to `t_j + dt` holds the trajectory's point `x(t_j) + v_j dt` to the circle
//! instead of `x(t_j)`, the same as moving the circle by `-v_j dt`; the cone's multiplier
//! `(z_0, z_x, z_y)` ([`super::scp::Scp::run_with_pass_multipliers`]) is the sensitivity of the
//! optimal energy to the circle's centre, so `dE / dt_j = -(z_x, z_y) . v_j` (zero where the
//! trajectory passes tangent to the circle, or where the constraint is inactive). The step
//! solves `H dt = -g` with the curvature of cruise energy `E ~ s^3 / tau^2` in the legs'
//! durations (tridiagonal: moving one pass lengthens one leg and shortens the next), each move
//! at most two intervals and a quarter of its shorter leg, rounded to whole nodes, the order of
//! the passes kept. Each step's solve goes on from the last optimum, retimed to the new nodes;
//! the iteration stops at the first step that does not lower the energy, when the quadratic
//! model promises less than [`BoundSettings::stall`] of it, or after
//! [`BoundSettings::pass_iterations`] solves. [`MissionBound::pass_time_gradient`] reports how
//! stationary the passes are.
//!
//! # Acceptance
//!
//! A solve has converged when the SCP says so, or when its merit has decreased by less than
//! [`BoundSettings::stall`] over two accepted steps with its defects within tolerance (the
//! defect tolerance is per 40 intervals, as for an entry of the database). A run that ends
//! unconverged is started once more from its commands re-simulated without defects. The
//! reported energy is that of the optimal commands flown without the defects
//! ([`MissionBound::resimulated_drift`] says how far that flight strays from the optimum, a
//! few centimetres). When no start converges, the error names, per start, the SCP's status,
//! the dynamics defects (total against the tolerance, the largest by state and time) and what
//! the commands flown without defects miss: each circle, the final speed and the final heading,
//! by how much.

pub(crate) mod detour;
mod levels;
mod passes;
mod result;
mod solve;
mod start;

pub use start::StartTrajectory;

use super::plant::PlantKind;
use super::problem::Tolerance;
use super::scp::{ScpReport, ScpSettings};
use crate::control::distribution::surge_power;
use crate::vehicle::limits::U_MAX;
use crate::vehicle::VehicleParams;
use crate::world::{Obstacle, VEHICLE_RADIUS};
use serde::Serialize;

/// Errors of the mission bound.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BoundError {
    /// A field of the problem is out of range.
    #[error("mission bound: `{field}` {reason}")]
    Invalid {
        /// The field.
        field: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// No start led to a converged solution: what each start's last run ended with and what
    /// its result misses, by how much.
    #[error("mission bound in {time:.1} s: no start converged ({}); the mission may not be feasible in this time", .attempts.join("; from "))]
    NotConverged {
        /// The mission time (s).
        time: f64,
        /// Per start, `"<start>: <why>"`.
        attempts: Vec<String>,
    },
}

/// A mission as the bound sees it (yaw plane).
#[derive(Debug, Clone, PartialEq)]
pub struct MissionBoundProblem {
    /// Start position `[north, east]` (m).
    pub start: [f64; 2],
    /// Start heading (rad).
    pub heading: f64,
    /// Start surge speed (m/s).
    pub speed: f64,
    /// Waypoints `[north, east]` (m), in order.
    pub waypoints: Vec<[f64; 2]>,
    /// Radius of the circles of acceptance (m).
    pub rho: f64,
    /// Final surge speed `u_f` (m/s), if asked for.
    pub final_speed: Option<f64>,
    /// Final heading `psi_f` (rad), if asked for.
    pub final_heading: Option<f64>,
    /// How close the final values must be.
    pub tolerance: Tolerance,
    /// Mission time `T` (s).
    pub time: f64,
    /// Constant current `[north, east, down]` (m/s).
    pub current: [f64; 3],
    /// Obstacles at the mission's depth, each kept [`CLEARANCE`] clear of (module docs,
    /// "Obstacles"); empty for the bound in open water.
    pub obstacles: Vec<Obstacle>,
}

/// How far the bound's nodes stay from every obstacle (m): the radius of the circle that
/// stands for the vehicle in collision detection ([`VEHICLE_RADIUS`]), so that the bound's
/// trajectory is one that a run without collisions could fly.
pub const CLEARANCE: f64 = VEHICLE_RADIUS;

/// How the bound is computed.
#[derive(Debug, Clone, PartialEq)]
pub struct BoundSettings {
    /// Longest shooting interval (s); 2 s as for the entries.
    pub max_interval: f64,
    /// Longest RK4 substep (s).
    pub max_substep: f64,
    /// Most solves while the pass nodes move (module docs).
    pub pass_iterations: usize,
    /// Relative decrease of the SCP's merit over two accepted steps below which a solve has
    /// converged, its defects within tolerance, and the relative decrease the pass-time step
    /// must promise to be taken (module docs).
    pub stall: f64,
    /// How many times longer the intervals of the coarse mesh are, solved first (module
    /// docs); 1: none.
    pub coarsening: usize,
    /// The SCP settings.
    pub scp: ScpSettings,
}

impl Default for BoundSettings {
    /// `h <= 2 s`, 0.1 s substeps (as the database's entries), at most 12 solves, and 150
    /// subproblems per solve (a mission has several hundred intervals, against 40-60 for an
    /// entry), converged to a relative decrease of 1e-5 or a stall below 1e-4 of the merit,
    /// with defects of 1e-3 per 40 intervals, the entries' (module docs, "Acceptance").
    fn default() -> Self {
        Self {
            max_interval: 2.0,
            max_substep: 0.1,
            pass_iterations: 12,
            stall: 1e-4,
            coarsening: 3,
            scp: ScpSettings {
                max_iterations: 150,
                tolerance: 1e-5,
                defect_tolerance: 1e-3,
                ..ScpSettings::default()
            },
        }
    }
}

/// Missions longer than this are refused (s): bounds the transcription to 3000 intervals.
pub const MAX_TIME: f64 = 6000.0;

/// How far outside its circle a pass of the re-simulated commands may be before a failed solve
/// names it (m).
const PASS_SLACK: f64 = 0.01;

/// One waypoint's pass on the optimal trajectory.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Pass {
    /// Waypoint index.
    pub waypoint: usize,
    /// Pass time (s).
    #[serde(rename = "t_s")]
    pub t: f64,
    /// Distance to the waypoint then (m), at most `rho` (up to the re-simulation, module docs).
    #[serde(rename = "distance_m")]
    pub distance: f64,
    /// Surge speed then (m/s).
    #[serde(rename = "speed_mps")]
    pub speed: f64,
    /// Heading then (rad, wrapped; in degrees in JSON).
    #[serde(rename = "heading_deg", serialize_with = "degrees")]
    pub heading: f64,
}

/// The optimal trajectory between two passes (the first from the start).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BoundLeg {
    /// Duration (s).
    #[serde(rename = "time_s")]
    pub time: f64,
    /// Horizontal path length (m).
    #[serde(rename = "path_m")]
    pub path: f64,
    /// Energy (J).
    #[serde(rename = "energy_j")]
    pub energy: f64,
}

/// An angle in radians written in degrees, as the command line gives angles.
fn degrees<S: serde::Serializer>(rad: &f64, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_f64(rad.to_degrees())
}

/// The minimum-energy mission (its JSON keys carry their units; `scp` is left to the caller).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MissionBound {
    /// Minimum energy (J), of the optimal commands re-simulated without defects.
    #[serde(rename = "energy_j")]
    pub energy: f64,
    /// Mission time `T` (s).
    #[serde(rename = "time_s")]
    pub time: f64,
    /// Shooting intervals.
    pub intervals: usize,
    /// Path length of the optimal trajectory (m).
    #[serde(rename = "path_length_m")]
    pub path_length: f64,
    /// Pass of each waypoint.
    pub passes: Vec<Pass>,
    /// The least distance of a node of the optimal trajectory to an obstacle, less the
    /// vehicle's radius (m): `>= 0` up to the solver's tolerance; `None` without obstacles.
    #[serde(rename = "obstacle_clearance_m")]
    pub clearance: Option<f64>,
    /// Each leg.
    pub legs: Vec<BoundLeg>,
    /// Final surge speed (m/s) and heading (rad, wrapped).
    #[serde(rename = "final_speed_mps")]
    pub final_speed: f64,
    /// Final heading (rad, wrapped).
    #[serde(rename = "final_heading_deg", serialize_with = "degrees")]
    pub final_heading: f64,
    /// The start that converged (module docs).
    pub start: String,
    /// The farthest the optimal commands, flown without the defects, drift from the optimal
    /// trajectory (m; module docs, "Acceptance").
    #[serde(rename = "resimulated_drift_m")]
    pub resimulated_drift: f64,
    /// Solves while the pass nodes moved.
    pub solves: usize,
    /// Subproblems over every solve.
    pub subproblems: usize,
    /// Subproblems on the coarse mesh before (module docs).
    pub coarse_subproblems: usize,
    /// `dE / dt_j` at the last solve for each pass but the last (J/s): how far the pass times
    /// are from stationary (module docs).
    #[serde(rename = "pass_time_gradient_j_per_s")]
    pub pass_time_gradient: Vec<f64>,
    /// The last solve's SCP report.
    #[serde(skip)]
    pub scp: ScpReport,
    /// Node states `[t, x, y, psi, u, v, r]` of the optimal trajectory.
    #[serde(skip)]
    pub nodes: Vec<[f64; 7]>,
}

impl MissionBoundProblem {
    fn check(&self) -> Result<(), BoundError> {
        let bad = |field, reason: &str| BoundError::Invalid {
            field,
            reason: reason.to_string(),
        };
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        if !finite(&self.start) || !self.heading.is_finite() {
            return Err(bad("start", "must be finite"));
        }
        if !(self.speed.is_finite() && (0.0..=U_MAX).contains(&self.speed)) {
            return Err(bad("speed", "must be within [0, 1.3] m/s (Eq 5.13)"));
        }
        if self.waypoints.is_empty() || !self.waypoints.iter().all(|w| finite(w)) {
            return Err(bad("waypoints", "must be one or more finite points"));
        }
        if !(self.rho.is_finite() && self.rho > 0.0) {
            return Err(bad("rho", "must be finite and > 0"));
        }
        if !(self.time.is_finite() && self.time > 0.0 && self.time <= MAX_TIME) {
            return Err(bad("time", "must be in (0, 6000] s"));
        }
        if self
            .final_speed
            .is_some_and(|u| !(0.0..=U_MAX).contains(&u))
        {
            return Err(bad("final_speed", "must be within [0, 1.3] m/s (Eq 5.13)"));
        }
        if self.final_heading.is_some_and(|p| !p.is_finite()) || !finite(&self.current) {
            return Err(bad("final_heading", "and the current must be finite"));
        }
        self.check_obstacles()
    }

    /// Each obstacle well formed, clear of the start, and leaving part of every circle clear.
    fn check_obstacles(&self) -> Result<(), BoundError> {
        let bad = |reason: String| BoundError::Invalid {
            field: "obstacles",
            reason,
        };
        for (i, o) in self.obstacles.iter().enumerate() {
            let ok = match &o.shape {
                crate::world::Shape::Circle { center, radius } => {
                    center.iter().all(|c| c.is_finite()) && radius.is_finite() && *radius > 0.0
                }
                crate::world::Shape::Polygon { vertices } => {
                    vertices.len() >= 3 && vertices.iter().flatten().all(|v| v.is_finite())
                }
            };
            if !ok {
                return Err(bad(format!(
                    "{i} must be a finite circle of radius > 0 or a polygon of three or more \
                     finite vertices"
                )));
            }
            let d = o.signed_distance(self.start);
            if d < CLEARANCE {
                return Err(bad(format!(
                    "{i}: the start is {d:.2} m from it, inside the vehicle's {CLEARANCE:.2} m"
                )));
            }
            for (j, w) in self.waypoints.iter().enumerate() {
                let d = o.signed_distance(*w);
                if d + self.rho < CLEARANCE {
                    return Err(bad(format!(
                        "{i} covers the whole circle of waypoint {j} ({:.2} m of it inside, \
                         with the vehicle's {CLEARANCE:.2} m)",
                        CLEARANCE - d
                    )));
                }
            }
        }
        Ok(())
    }

    /// The polyline the polyline start follows: the start, the waypoints, and the last
    /// circle's edge on the way in.
    fn polyline(&self) -> Vec<[f64; 2]> {
        let mut pts = vec![self.start];
        pts.extend(self.waypoints.iter().copied());
        let m = pts.len();
        let (a, b) = (pts[m - 2], pts[m - 1]);
        let d = (b[0] - a[0]).hypot(b[1] - a[1]);
        if d > self.rho {
            let f = (d - self.rho) / d;
            pts[m - 1] = [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])];
        } else {
            pts[m - 1] = a;
        }
        pts
    }
}

/// The minimum-energy mission (module docs) for the vehicle `params`, from the polyline
/// start.
pub fn mission_bound(
    p: &MissionBoundProblem,
    params: &VehicleParams,
    settings: &BoundSettings,
) -> Result<MissionBound, BoundError> {
    check(p, settings)?;
    attempt(p, params, &[&|s| start::polyline(p, params, s)], settings)
}

/// The minimum-energy mission from the polyline, then, if that does not converge, from a
/// trajectory of it (a flown run, a plan; module docs).
pub fn mission_bound_from(
    p: &MissionBoundProblem,
    params: &VehicleParams,
    settings: &BoundSettings,
    run: &StartTrajectory,
) -> Result<MissionBound, BoundError> {
    check(p, settings)?;
    run.check(p.waypoints.len())?;
    let starts: [MakeStart; 2] = [&|s| start::polyline(p, params, s), &|s| {
        start::trajectory(p, params, s, run)
    }];
    attempt(p, params, &starts, settings)
}

fn check(p: &MissionBoundProblem, s: &BoundSettings) -> Result<(), BoundError> {
    p.check()?;
    if start::intervals(p, s) < p.waypoints.len() {
        return Err(BoundError::Invalid {
            field: "time",
            reason: format!("too short for {} waypoints", p.waypoints.len()),
        });
    }
    Ok(())
}

/// A start for given settings (the mesh).
type MakeStart<'a> = &'a dyn Fn(&BoundSettings) -> start::Start;

/// Solve from each start in turn until one converges; with obstacles, from every start, the
/// least energy taken (module docs, "Obstacles").
fn attempt(
    p: &MissionBoundProblem,
    params: &VehicleParams,
    starts: &[MakeStart],
    settings: &BoundSettings,
) -> Result<MissionBound, BoundError> {
    let mut attempts = Vec::new();
    let mut best: Option<MissionBound> = None;
    for make in starts {
        match levels::solve_levels(p, params, settings, make) {
            Ok(b) if p.obstacles.is_empty() => return Ok(b),
            Ok(b) => {
                if best.as_ref().is_none_or(|x| b.energy < x.energy) {
                    best = Some(b);
                }
            }
            Err(why) => attempts.push(why),
        }
    }
    best.ok_or(BoundError::NotConverged {
        time: p.time,
        attempts,
    })
}

/// The power (W) of steady straight cruise at surge speed `u` through still water: the surge
/// drag `X(u)` as a pure surge force ([`surge_power`];
/// `xi 2 (X(u) / 2)^1.5` on the DST-R-100-4's forward pair, Eq 5.10 at the trim thrust).
pub fn cruise_power(params: &VehicleParams, u: f64) -> f64 {
    let drag = super::problem::surge_drag(params, PlantKind::Nonlinear, u);
    surge_power(&params.thrusters, drag)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ocp::scp::Scp;
    use crate::ocp::transcription::Iterate;

    pub(super) fn straight(time: f64) -> MissionBoundProblem {
        MissionBoundProblem {
            start: [0.0, 0.0],
            heading: 0.0,
            speed: 0.6,
            waypoints: vec![[30.0, 0.0], [63.0, 0.0]],
            rho: 3.0,
            final_speed: Some(0.6),
            final_heading: Some(0.0),
            tolerance: Tolerance {
                position: 0.5,
                heading_deg: 1.0,
                speed: 0.05,
            },
            time,
            current: [0.0; 3],
            obstacles: Vec::new(),
        }
    }

    /// A straight mission at its cruise speed costs what steady cruise costs: 60 m in 100 s
    /// from 0.6 m/s to 0.6 m/s, within 2 % of `P(0.6) 100 s`.
    #[test]
    fn a_straight_mission_costs_steady_cruise() {
        let p = VehicleParams::dst_r100_4();
        let b = mission_bound(&straight(100.0), &p, &BoundSettings::default()).unwrap();
        let cruise = cruise_power(&p, 0.6) * 100.0;
        assert!(
            (b.energy - cruise).abs() < 0.02 * cruise,
            "bound {:.1} J, cruise {cruise:.1} J",
            b.energy
        );
        assert!(b.passes.iter().all(|x| x.distance <= 3.0 + 1e-3));
        assert!((b.final_speed - 0.6).abs() <= 0.05 + 1e-3);
    }

    /// The cones' multipliers give the optimal energy's sensitivity to a circle's position,
    /// which the pass-time step relies on: moving the corner waypoint of an L-shaped mission
    /// by 0.2 m towards and away from the path changes the re-solved energy as
    /// `(z_x, z_y) . dw` predicts, within 2 % (measured: 58.05 against 58.05 J/m).
    #[test]
    fn pass_multipliers_are_the_energy_sensitivity_to_the_circle() {
        let params = VehicleParams::dst_r100_4();
        let mut m = straight(90.0);
        m.waypoints = vec![[25.0, 0.0], [25.0, 28.0]];
        m.final_heading = None;
        let settings = BoundSettings::default();
        let st = start::polyline(&m, &params, &settings);
        let scp = solve::scp_settings(&st.tr, &settings);
        let solve = |m: &MissionBoundProblem, seed: Iterate| {
            Scp::new(&st.tr, seed, &scp)
                .and_then(|s| s.with_passes(&passes::constraints(m, &st.nodes)))
                .unwrap()
                .run_with_pass_multipliers()
        };
        let (z, report, mult) = solve(&m, st.z.clone());
        assert!(report.status.is_converged(), "{:?}", report.status);
        let dir = [
            std::f64::consts::FRAC_1_SQRT_2,
            -std::f64::consts::FRAC_1_SQRT_2,
        ];
        let de = |step: f64| {
            let mut moved = m.clone();
            moved.waypoints[0][0] += step * dir[0];
            moved.waypoints[0][1] += step * dir[1];
            solve(&moved, z.clone()).1.energy
        };
        let fd = (de(0.2) - de(-0.2)) / 0.4;
        let predicted = mult[0][1] * dir[0] + mult[0][2] * dir[1];
        assert!(
            fd.abs() > 1.0,
            "the corner constraint should be active: {fd} J/m"
        );
        assert!(
            (predicted - fd).abs() < 0.02 * fd.abs(),
            "multipliers {predicted:.2} J/m, finite differences {fd:.2} J/m"
        );
    }

    /// A rock on the way: the bound goes round it with its nodes clear by the vehicle's radius,
    /// costs more than in open water, and its commands flown without defects stay clear too;
    /// a rock 19 m off the way is not touched. Measured: open water 1235.9 J, path 60.00 m;
    /// round the rock 1308.9 J, 61.42 m, its nodes 0.0000 m clear. With the far rock 1219.5 J:
    /// its keep-out rows, inactive, change clarabel's path and the SCP ends in another local
    /// optimum, the same path flown crabbing up to 4 deg (the forward pair's thrust shared with
    /// the lateral thruster), 1.3 % below the straight one (docs/decisions.md, D162).
    #[test]
    fn a_rock_on_the_way_is_gone_round() {
        let params = VehicleParams::dst_r100_4();
        let s = BoundSettings::default();
        let open = mission_bound(&straight(100.0), &params, &s).unwrap();
        assert_eq!(open.clearance, None);
        let mut m = straight(100.0);
        m.obstacles = vec![Obstacle::circle([46.0, 0.5], 6.0)];
        let b = mission_bound(&m, &params, &s).unwrap();
        let clear = b.clearance.unwrap();
        assert!(clear > -1e-3, "nodes {clear:.4} m clear");
        assert!(
            b.energy > 1.01 * open.energy && b.path_length > open.path_length + 0.5,
            "round the rock {:.1} J {:.1} m, open water {:.1} J {:.1} m",
            b.energy,
            b.path_length,
            open.energy,
            open.path_length
        );
        // Flown without defects, at the nodes and between them: clear but for the chord.
        let rock = &m.obstacles[0];
        let least = b
            .nodes
            .iter()
            .map(|q| rock.signed_distance([q[1], q[2]]) - CLEARANCE)
            .fold(f64::INFINITY, f64::min);
        assert!(least > -1e-3, "{least}");
        m.obstacles = vec![Obstacle::circle([46.0, 25.0], 6.0)];
        let off = mission_bound(&m, &params, &s).unwrap();
        assert!(off.clearance.unwrap() > 10.0, "{:?}", off.clearance);
        assert!(
            off.energy <= open.energy * (1.0 + 1e-4) && off.energy > 0.98 * open.energy,
            "{} against {}",
            off.energy,
            open.energy
        );
    }

    /// An obstacle over a whole circle of acceptance, or over the start, is refused by name.
    #[test]
    fn obstacles_that_leave_no_way_are_refused() {
        let params = VehicleParams::dst_r100_4();
        let mut m = straight(100.0);
        m.obstacles = vec![Obstacle::circle([30.0, 0.0], 4.0)];
        let e = mission_bound(&m, &params, &BoundSettings::default()).unwrap_err();
        assert!(
            e.to_string().contains("`obstacles`") && e.to_string().contains("waypoint 0"),
            "{e}"
        );
        m.obstacles = vec![Obstacle::circle([1.0, 0.0], 1.0)];
        let e = mission_bound(&m, &params, &BoundSettings::default()).unwrap_err();
        assert!(e.to_string().contains("the start is"), "{e}");
        m.obstacles = vec![Obstacle::circle([1.0, f64::NAN], 1.0)];
        let e = mission_bound(&m, &params, &BoundSettings::default()).unwrap_err();
        assert!(e.to_string().contains("`obstacles`"), "{e}");
    }

    #[test]
    fn out_of_range_fields_are_refused_by_name() {
        let p = VehicleParams::dst_r100_4();
        let mut m = straight(f64::NAN);
        let e = mission_bound(&m, &p, &BoundSettings::default()).unwrap_err();
        assert!(e.to_string().contains("`time`"), "{e}");
        m.time = 100.0;
        m.waypoints.clear();
        let e = mission_bound(&m, &p, &BoundSettings::default()).unwrap_err();
        assert!(e.to_string().contains("`waypoints`"), "{e}");
    }
}
