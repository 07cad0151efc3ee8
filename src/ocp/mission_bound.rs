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
//! same SCP ([`super::scp`]).
//!
//! # Pass times
//!
//! The pass times are not fixed by the mission; with them fixed (each pass at a node) the
//! problem is the SCP's. They are found by Newton steps on the pass nodes. Moving pass `j`
//! from `t_j` to `t_j + dt` holds the trajectory's point `x(t_j) + v_j dt` to the circle
//! instead of `x(t_j)`, the same as moving the circle by `-v_j dt`; the cone's multiplier
//! `(z_0, z_x, z_y)` ([`Scp::run_with_pass_multipliers`]) is the sensitivity of the optimal
//! energy to the circle's centre, so `dE / dt_j = -(z_x, z_y) . v_j` (zero where the
//! trajectory passes tangent to the circle, or where the constraint is inactive). The step is
//! `dt_j = -(dE / dt_j) / H_j` with the curvature of cruise energy `E ~ s^3 / tau^2` in the two
//! legs' durations, `H_j = 6 (E_j / tau_j^2 + E_j+1 / tau_j+1^2)`, rounded to whole nodes, at
//! most a quarter of the shorter leg, and the order of the passes kept. The first pass times
//! are those at which a constant speed along the polyline of the waypoints passes them; the
//! iteration stops when no pass node moves (or after [`BoundSettings::pass_iterations`]
//! solves), and [`MissionBound::pass_time_gradient`] reports how stationary they are: on
//! waypoint map 1, `|dE / dt_j| <= 1.1 J/s`, which a whole-node move of 2 s cannot lower by
//! more than about 1 J.
//!
//! # Start
//!
//! The SCP starts from the polyline through the waypoints flown at the constant speed
//! `L / T`, heading along each leg (the seed need not be dynamically feasible: the virtual
//! control of the SCP absorbs its defects).

use super::plant::{idx, PlantKind, ReducedModel, Space, NQ};
use super::problem::Tolerance;
use super::scp::{PassConstraint, Scp, ScpReport, ScpSettings, ScpStatus};
use super::transcription::{Iterate, StateBox, Transcription};
use crate::control::distribution::surge_power;
use crate::vehicle::kinematics::wrap_pi;
use crate::vehicle::limits::U_MAX;
use crate::vehicle::thrusters::Thrusts;
use crate::vehicle::VehicleParams;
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
    /// The SCP could not be set up or did not converge.
    #[error("mission bound: the SCP did not converge ({0}); the mission may not be feasible in this time")]
    NotConverged(String),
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
}

/// How the bound is computed.
#[derive(Debug, Clone, PartialEq)]
pub struct BoundSettings {
    /// Longest shooting interval (s); 2 s as for the entries.
    pub max_interval: f64,
    /// Longest RK4 substep (s).
    pub max_substep: f64,
    /// Most solves while the pass nodes move (module docs).
    pub pass_iterations: usize,
    /// The SCP settings.
    pub scp: ScpSettings,
}

impl Default for BoundSettings {
    /// `h <= 2 s`, 0.1 s substeps (as the database's entries), at most 12 solves, and 150
    /// subproblems per solve (a mission has several hundred intervals, against 40-60 for an
    /// entry), converged to a relative decrease of 1e-5 and defects of 1e-4 per 40 intervals:
    /// at the entries' looser 1e-3 the re-simulated commands drift 3 cm out of a circle.
    fn default() -> Self {
        Self {
            max_interval: 2.0,
            max_substep: 0.1,
            pass_iterations: 12,
            scp: ScpSettings {
                max_iterations: 150,
                tolerance: 1e-5,
                defect_tolerance: 1e-4,
                ..ScpSettings::default()
            },
        }
    }
}

/// Missions longer than this are refused (s): bounds the transcription to 3000 intervals.
pub const MAX_TIME: f64 = 6000.0;

/// One waypoint's pass on the optimal trajectory.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Pass {
    /// Waypoint index.
    pub waypoint: usize,
    /// Pass time (s).
    #[serde(rename = "t_s")]
    pub t: f64,
    /// Distance to the waypoint then (m), at most `rho`.
    #[serde(rename = "distance_m")]
    pub distance: f64,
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
    /// Each leg.
    pub legs: Vec<BoundLeg>,
    /// Final surge speed (m/s) and heading (rad, wrapped).
    #[serde(rename = "final_speed_mps")]
    pub final_speed: f64,
    /// Final heading (rad, wrapped).
    #[serde(rename = "final_heading_deg", serialize_with = "degrees")]
    pub final_heading: f64,
    /// Solves while the pass nodes moved.
    pub solves: usize,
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
        Ok(())
    }

    /// The polyline the seed follows: the start, the waypoints, and the last circle's edge on
    /// the way in; with its cumulative lengths.
    fn polyline(&self) -> (Vec<[f64; 2]>, Vec<f64>) {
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
        let mut s = vec![0.0];
        for w in pts.windows(2) {
            let l = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
            s.push(s.last().copied().unwrap_or(0.0) + l);
        }
        (pts, s)
    }
}

/// Continuous headings along the polyline's legs, unwrapped from `psi0`.
fn leg_headings(pts: &[[f64; 2]], psi0: f64) -> Vec<f64> {
    let mut prev = psi0;
    pts.windows(2)
        .map(|w| {
            let (dx, dy) = (w[1][0] - w[0][0], w[1][1] - w[0][1]);
            if dx.hypot(dy) > 1e-9 {
                prev += wrap_pi(dy.atan2(dx) - prev);
            }
            prev
        })
        .collect()
}

/// The transcription of the whole mission (module docs), `n` intervals of `T / n`.
fn transcription(
    p: &MissionBoundProblem,
    params: &VehicleParams,
    s: &BoundSettings,
    psi_end: f64,
) -> Transcription {
    let n = (p.time / s.max_interval).ceil().max(1.0) as usize;
    let h = p.time / n as f64;
    let mut q0 = [0.0; NQ];
    (q0[idx::X], q0[idx::Y], q0[idx::PSI], q0[idx::U]) =
        (p.start[0], p.start[1], p.heading, p.speed);
    let speed = StateBox {
        state: idx::U,
        lo: 0.0,
        hi: U_MAX,
    };
    let mut terminal = vec![speed];
    if let Some(u) = p.final_speed {
        let tol = p.tolerance.speed;
        terminal[0] = StateBox {
            state: idx::U,
            lo: (u - tol).max(0.0),
            hi: (u + tol).min(U_MAX),
        };
    }
    if let Some(psi) = p.final_heading {
        let (c, tol) = (
            psi_end + wrap_pi(psi - psi_end),
            p.tolerance.heading_deg.to_radians(),
        );
        terminal.push(StateBox {
            state: idx::PSI,
            lo: c - tol,
            hi: c + tol,
        });
    }
    let model = ReducedModel::new(PlantKind::Nonlinear, Space::YawPlane, params, p.current);
    Transcription {
        t0: Thrusts::zeros(model.thrusters.len()),
        model,
        n,
        h,
        substeps: (h / s.max_substep).ceil().max(1.0) as usize,
        q0,
        path_boxes: vec![speed],
        terminal_boxes: terminal,
    }
}

/// The seed (module docs): the polyline at constant speed, commands at the steady surge thrust.
fn seed(tr: &Transcription, pts: &[[f64; 2]], s: &[f64], psi: &[f64]) -> Iterate {
    let total = s.last().copied().unwrap_or(0.0);
    let speed = total / (tr.n as f64 * tr.h);
    let q: Vec<[f64; NQ]> = (0..=tr.n)
        .map(|k| {
            if k == 0 {
                return tr.q0;
            }
            let at = total * k as f64 / tr.n as f64;
            let j = s.partition_point(|&v| v <= at).clamp(1, pts.len() - 1) - 1;
            let len = (s[j + 1] - s[j]).max(1e-9);
            let f = ((at - s[j]) / len).clamp(0.0, 1.0);
            let mut q = tr.q0;
            q[idx::X] = pts[j][0] + f * (pts[j + 1][0] - pts[j][0]);
            q[idx::Y] = pts[j][1] + f * (pts[j + 1][1] - pts[j][1]);
            q[idx::PSI] = psi[j];
            q[idx::U] = speed;
            q
        })
        .collect();
    let c = vec![tr.model.surge_trim(speed); tr.n];
    let mut t = vec![tr.t0];
    t.extend(c.iter().copied());
    Iterate { q, t, c }
}

/// The first pass nodes: where the seed passes each waypoint but the last (which is node `n`),
/// strictly increasing.
fn initial_pass_nodes(n: usize, s: &[f64], waypoints: usize) -> Vec<usize> {
    let total = s.last().copied().unwrap_or(0.0).max(1e-9);
    let mut nodes: Vec<usize> = Vec::with_capacity(waypoints);
    for &sj in s.iter().skip(1).take(waypoints - 1) {
        let k = (n as f64 * sj / total).round() as usize;
        let lo = nodes.last().map_or(1, |&p| p + 1);
        nodes.push(k.max(lo));
    }
    nodes.push(n);
    nodes
}

fn pass_constraints(p: &MissionBoundProblem, nodes: &[usize]) -> Vec<PassConstraint> {
    nodes
        .iter()
        .zip(&p.waypoints)
        .map(|(&node, &center)| PassConstraint {
            node,
            center,
            radius: p.rho,
        })
        .collect()
}

/// The derivative of the optimal energy with respect to each intermediate pass time (J/s),
/// from the cones' multipliers (module docs): `dE / dt_j = -(z_x, z_y) . v_j`, with `v_j` the
/// velocity at the pass node by central differences.
fn pass_time_gradient(z: &Iterate, h: f64, nodes: &[usize], mult: &[[f64; 3]]) -> Vec<f64> {
    let last = nodes.len().saturating_sub(1);
    nodes[..last]
        .iter()
        .zip(mult)
        .map(|(&k, m)| {
            let (a, b) = (&z.q[k - 1], &z.q[k + 1]);
            let v = [
                (b[idx::X] - a[idx::X]) / (2.0 * h),
                (b[idx::Y] - a[idx::Y]) / (2.0 * h),
            ];
            -(m[1] * v[0] + m[2] * v[1])
        })
        .collect()
}

/// The energy of the intervals `a..b` of `z` (J).
fn energy_between(tr: &Transcription, z: &Iterate, a: usize, b: usize) -> f64 {
    tr.energy(&Iterate {
        q: Vec::new(),
        t: z.t[a..b].to_vec(),
        c: z.c[a..b].to_vec(),
    })
}

/// One Newton step on the pass times (module docs), in whole nodes: `dt_j = -g_j / H_j` with
/// the curvature of cruise energy `E ~ s^3 / tau^2` in the two legs' durations,
/// `H_j = 6 (E_j / tau_j^2 + E_j+1 / tau_j+1^2)`, each move at most a quarter of the shorter
/// leg, the order of the passes kept.
fn moved_pass_nodes(tr: &Transcription, z: &Iterate, nodes: &[usize], g: &[f64]) -> Vec<usize> {
    let h = tr.h;
    let mut bounds = vec![0];
    bounds.extend_from_slice(nodes);
    let leg = |j: usize| {
        let (a, b) = (bounds[j], bounds[j + 1]);
        ((b - a) as f64 * h, energy_between(tr, z, a, b))
    };
    let mut out = nodes.to_vec();
    for (j, gj) in g.iter().enumerate() {
        let ((t1, e1), (t2, e2)) = (leg(j), leg(j + 1));
        let curvature = 6.0 * (e1 / (t1 * t1) + e2 / (t2 * t2));
        let cap = 0.25 * t1.min(t2);
        let dt = (-gj / curvature.max(1e-9)).clamp(-cap, cap);
        let k = nodes[j] as f64 + (dt / h).round();
        let lo = if j == 0 { 1 } else { out[j - 1] + 1 };
        out[j] = (k.max(lo as f64) as usize).min(nodes[j + 1] - 1);
    }
    out
}

type Solved = (Iterate, ScpReport, Vec<[f64; 3]>);

fn run_scp(
    tr: &Transcription,
    seed: Iterate,
    passes: &[PassConstraint],
    s: &ScpSettings,
) -> Result<Solved, BoundError> {
    let scp = Scp::new(tr, seed, s)
        .and_then(|scp| scp.with_passes(passes))
        .map_err(|e| BoundError::NotConverged(e.to_string()))?;
    Ok(scp.run_with_pass_multipliers())
}

/// The minimum-energy mission (module docs) for the vehicle `params`.
pub fn mission_bound(
    p: &MissionBoundProblem,
    params: &VehicleParams,
    settings: &BoundSettings,
) -> Result<MissionBound, BoundError> {
    p.check()?;
    let (pts, s) = p.polyline();
    let psi = leg_headings(&pts, p.heading);
    let psi_end = psi.last().copied().unwrap_or(p.heading);
    let tr = transcription(p, params, settings, psi_end);
    if tr.n < p.waypoints.len() {
        return Err(BoundError::Invalid {
            field: "time",
            reason: format!("too short for {} waypoints", p.waypoints.len()),
        });
    }
    // The defect tolerance is an l1 sum over the intervals: per interval as for an entry of
    // the database's 40.
    let scp = ScpSettings {
        defect_tolerance: settings.scp.defect_tolerance * (tr.n as f64 / 40.0).max(1.0),
        ..settings.scp.clone()
    };
    let mut nodes = initial_pass_nodes(tr.n, &s, p.waypoints.len());
    let mut z = seed(&tr, &pts, &s, &psi);
    let mut solves = 0;
    loop {
        let (next, report, mult) = run_scp(&tr, z, &pass_constraints(p, &nodes), &scp)?;
        solves += 1;
        z = next;
        let g = pass_time_gradient(&z, tr.h, &nodes, &mult);
        let moved = moved_pass_nodes(&tr, &z, &nodes, &g);
        if moved == nodes || solves >= settings.pass_iterations {
            return finish(&tr, p, &z, &nodes, (solves, report, g));
        }
        nodes = moved;
    }
}

/// The result of the last solve: its commands re-simulated without defects, checked.
fn finish(
    tr: &Transcription,
    p: &MissionBoundProblem,
    z: &Iterate,
    nodes: &[usize],
    (solves, report, gradient): (usize, ScpReport, Vec<f64>),
) -> Result<MissionBound, BoundError> {
    if !matches!(report.status, ScpStatus::Converged) {
        return Err(BoundError::NotConverged(report.status.to_string()));
    }
    let sim = tr.simulate(&z.c);
    let dist = |k: usize, w: [f64; 2]| (sim.q[k][idx::X] - w[0]).hypot(sim.q[k][idx::Y] - w[1]);
    let passes = nodes
        .iter()
        .zip(&p.waypoints)
        .enumerate()
        .map(|(j, (&k, &w))| Pass {
            waypoint: j,
            t: k as f64 * tr.h,
            distance: dist(k, w),
        })
        .collect();
    let path = |a: usize, b: usize| -> f64 {
        (a..b)
            .map(|k| {
                let (q0, q1) = (&sim.q[k], &sim.q[k + 1]);
                (q1[idx::X] - q0[idx::X]).hypot(q1[idx::Y] - q0[idx::Y])
            })
            .sum()
    };
    let mut legs = Vec::with_capacity(nodes.len());
    let mut a = 0;
    for &b in nodes {
        legs.push(BoundLeg {
            time: (b - a) as f64 * tr.h,
            path: path(a, b),
            energy: energy_between(tr, &sim, a, b),
        });
        a = b;
    }
    let end = &sim.q[tr.n];
    Ok(MissionBound {
        energy: tr.energy(&sim),
        time: tr.n as f64 * tr.h,
        intervals: tr.n,
        path_length: path(0, tr.n),
        passes,
        legs,
        final_speed: end[idx::U],
        final_heading: wrap_pi(end[idx::PSI]),
        solves,
        pass_time_gradient: gradient,
        scp: report,
        nodes: (0..=tr.n)
            .map(|k| {
                let q = &sim.q[k];
                let t = k as f64 * tr.h;
                [
                    t,
                    q[idx::X],
                    q[idx::Y],
                    q[idx::PSI],
                    q[idx::U],
                    q[idx::V],
                    q[idx::R],
                ]
            })
            .collect(),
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

    fn straight(time: f64) -> MissionBoundProblem {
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
        let (pts, s) = m.polyline();
        let psi = leg_headings(&pts, m.heading);
        let tr = transcription(&m, &params, &settings, psi[psi.len() - 1]);
        let nodes = initial_pass_nodes(tr.n, &s, 2);
        let solve = |m: &MissionBoundProblem, seed: Iterate| {
            run_scp(&tr, seed, &pass_constraints(m, &nodes), &settings.scp).unwrap()
        };
        let (z, report, mult) = solve(&m, seed(&tr, &pts, &s, &psi));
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
