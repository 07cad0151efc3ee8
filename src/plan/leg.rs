//! One leg of a mission plan as its own optimal control problem: from a full vehicle state
//! (pose, body speeds, actual thrusts) into a circle around a waypoint, there on a planned
//! heading and speed, in a planned time, on the plant the database's entries are solved on
//! ([`crate::ocp::plant`], with the mission's current).
//!
//! # The problem
//!
//! `min E = xi int_0^tau sum_i |T_i|^1.5 dt` (Eq 5.9-5.10) over piecewise-constant thrust
//! commands, transcribed by multiple shooting as an entry is ([`crate::ocp::transcription`]),
//! subject to the start state (every state and thrust: a leg starts where the last one ended,
//! turning or not), Eq 5.13's `0 <= u <= u_max` at every node, the end node inside the circle
//! (a second-order cone, [`crate::ocp::scp::PassConstraint`]: where on the circle is free) and
//! the end heading and speed inside their boxes. The end yaw rate and sway speed are free: the
//! vehicle may pass a waypoint turning, as the mission bound does.
//!
//! It is solved by the SCP stage alone ([`crate::ocp::scp`]), from a seed: a smooth path from
//! the start pose to the planned pass pose ([`hermite_seed`]), or a trajectory already planned
//! ([`resampled_seed`]: a re-plan from where the vehicle is, warm-started from the plan), or a
//! polyline round obstacles ([`path_seed`]). No GA and no straight line: the boundary states are
//! the plan's, not a grid's. With obstacles to keep out of ([`LegSettings::keep_out`]: a
//! planned detour round what the sonar has seen, docs/decisions.md, D171) every node also keeps
//! their clearance ([`crate::ocp::scp::KeepOut`]).

use super::PlanError;
use crate::ocp::plant::{idx, ReducedModel, NQ};
use crate::ocp::problem::TrajectorySample;
use crate::ocp::scp::{KeepOut, PassConstraint, Scp, ScpReport, ScpSettings};
use crate::ocp::solve::{sample, sample_at};
use crate::ocp::transcription::{Iterate, StateBox, Transcription};
use crate::vehicle::kinematics::wrap_pi;
use crate::vehicle::limits::U_MAX;
use crate::vehicle::thrusters::Thrusts;

/// A full yaw-plane vehicle state: mechanical state `[x, y, z, psi, u, v, w, r]`
/// ([`idx`]) and actual thrusts `T1..T4`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegState {
    /// Mechanical state.
    pub q: [f64; NQ],
    /// Actual thrusts (N), one per thruster of the plant.
    pub thrust: Thrusts,
}

impl LegState {
    /// The state at horizontal position `p`, heading `psi`, surge speed `u`, steady (no sway,
    /// no yaw rate) at the surge trim thrust of `model` through still water.
    pub fn steady(model: &ReducedModel, p: [f64; 2], psi: f64, u: f64) -> Self {
        let mut q = [0.0; NQ];
        (q[idx::X], q[idx::Y], q[idx::PSI], q[idx::U]) = (p[0], p[1], psi, u);
        Self {
            q,
            thrust: model.surge_trim(u),
        }
    }

    /// Horizontal position `[north, east]` (m).
    pub fn position(&self) -> [f64; 2] {
        [self.q[idx::X], self.q[idx::Y]]
    }
}

/// Where and how a leg ends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegGoal {
    /// The waypoint's circle: centre `[north, east]` (m) ...
    pub center: [f64; 2],
    /// ... and the radius the end node must be inside (m).
    pub radius: f64,
    /// The planned pass point (m), inside the circle: where the seed ends.
    pub pass: [f64; 2],
    /// The end heading (rad), if fixed: a continuous heading, on the start heading's wrap
    /// (a turn of 190 deg to port is not one of 170 deg to starboard; [`end_heading`] gives
    /// the short way round through the bearing).
    pub heading: Option<f64>,
    /// The end surge speed (m/s), if fixed.
    pub speed: Option<f64>,
    /// Half-width of the end heading box (rad).
    pub heading_tolerance: f64,
    /// Half-width of the end speed box (m/s).
    pub speed_tolerance: f64,
}

/// How a leg is cut and solved.
#[derive(Debug, Clone, PartialEq)]
pub struct LegSettings {
    /// Longest shooting interval (s).
    pub max_interval: f64,
    /// Fewest intervals.
    pub min_intervals: usize,
    /// Longest RK4 substep (s).
    pub max_substep: f64,
    /// Trajectory sampling interval of the solution (s).
    pub sample_interval: f64,
    /// The SCP settings; the defect tolerance is per 40 intervals (scaled with `n`).
    pub scp: ScpSettings,
    /// Obstacles every node keeps clear of (none by default).
    pub keep_out: KeepOut,
}

impl Default for LegSettings {
    /// The entries' mesh (`h <= 2 s`, 0.1 s substeps, at least 10 intervals) and the mission
    /// bound's convergence (relative decrease 1e-5, defects 1e-4 per 40 intervals), at most 60
    /// subproblems.
    fn default() -> Self {
        Self {
            max_interval: 2.0,
            min_intervals: 10,
            max_substep: 0.1,
            sample_interval: 0.2,
            scp: ScpSettings {
                max_iterations: 60,
                tolerance: 1e-5,
                defect_tolerance: 1e-4,
                ..ScpSettings::default()
            },
            keep_out: KeepOut::default(),
        }
    }
}

/// A solved leg: the commands re-simulated from the start state without defects.
#[derive(Debug, Clone, PartialEq)]
pub struct LegPlan {
    /// Duration `tau` (s).
    pub time: f64,
    /// Interval length (s).
    pub h: f64,
    /// Node states, thrusts and commands of the re-simulated commands.
    pub iterate: Iterate,
    /// Energy (J) of the re-simulated commands.
    pub energy: f64,
    /// The SCP's report.
    pub report: ScpReport,
    /// The trajectory every `sample_interval` or finer, from `t = 0` at the leg's start.
    pub samples: Vec<TrajectorySample>,
}

impl LegPlan {
    /// The end state.
    pub fn end(&self) -> LegState {
        let n = self.iterate.q.len() - 1;
        LegState {
            q: self.iterate.q[n],
            thrust: self.iterate.t[n],
        }
    }

    /// The planned state at time `t` into the leg (clamped to the leg).
    pub fn at(&self, t: f64) -> TrajectorySample {
        sample_at(&self.samples, t)
    }
}

/// The transcription of a leg of `time` seconds from `start` towards `goal` (module docs).
pub fn transcription(
    model: &ReducedModel,
    start: &LegState,
    goal: &LegGoal,
    time: f64,
    s: &LegSettings,
) -> Transcription {
    let n = ((time / s.max_interval).ceil() as usize).max(s.min_intervals.max(1));
    let h = time / n as f64;
    let speed = StateBox {
        state: idx::U,
        lo: 0.0,
        hi: U_MAX,
    };
    let mut terminal = vec![speed];
    if let Some(u) = goal.speed {
        terminal[0] = StateBox {
            state: idx::U,
            lo: (u - goal.speed_tolerance).max(0.0),
            hi: (u + goal.speed_tolerance).min(U_MAX),
        };
    }
    if let Some(c) = goal.heading {
        terminal.push(StateBox {
            state: idx::PSI,
            lo: c - goal.heading_tolerance,
            hi: c + goal.heading_tolerance,
        });
    }
    Transcription {
        model: model.clone(),
        n,
        h,
        substeps: (h / s.max_substep).ceil().max(1.0) as usize,
        q0: start.q,
        t0: start.thrust,
        path_boxes: vec![speed],
        terminal_boxes: terminal,
    }
}

/// The end heading `psi` unwrapped the way a leg from `start` to `pass` turns: through the
/// bearing of `pass`, each turn the short way round.
pub fn end_heading(start: &LegState, pass: [f64; 2], psi: f64) -> f64 {
    let psi0 = start.q[idx::PSI];
    let (dx, dy) = (pass[0] - start.q[idx::X], pass[1] - start.q[idx::Y]);
    let bearing = if dx.hypot(dy) > 1e-9 {
        psi0 + wrap_pi(dy.atan2(dx) - psi0)
    } else {
        psi0
    };
    bearing + wrap_pi(psi - bearing)
}

/// A seed along the cubic Hermite curve from the start pose to the pass pose `(pass, psi1)`
/// (`psi1` continuous, on the start's wrap; tangents along the headings, as long as the
/// chord), flown at the constant speed its length takes in the leg's time, commands at the
/// steady surge thrust of that speed.
pub fn hermite_seed(tr: &Transcription, start: &LegState, pass: [f64; 2], psi1: f64) -> Iterate {
    let p0 = [start.q[idx::X], start.q[idx::Y]];
    let psi0 = start.q[idx::PSI];
    let chord = (pass[0] - p0[0]).hypot(pass[1] - p0[1]).max(1e-6);
    let m0 = [chord * psi0.cos(), chord * psi0.sin()];
    let m1 = [chord * psi1.cos(), chord * psi1.sin()];
    let curve = |s: f64| -> [f64; 2] {
        let (s2, s3) = (s * s, s * s * s);
        let (h00, h10, h01, h11) = (
            2.0 * s3 - 3.0 * s2 + 1.0,
            s3 - 2.0 * s2 + s,
            -2.0 * s3 + 3.0 * s2,
            s3 - s2,
        );
        std::array::from_fn(|i| h00 * p0[i] + h10 * m0[i] + h01 * pass[i] + h11 * m1[i])
    };
    // Arc length along a fine parameter grid, to space the nodes evenly in length.
    const FINE: usize = 400;
    let pts: Vec<[f64; 2]> = (0..=FINE).map(|i| curve(i as f64 / FINE as f64)).collect();
    path_seed(tr, &pts)
}

/// A seed along the polyline `pts` (from the start's position; at least two points), its
/// nodes evenly spaced in length, flown at the constant speed its length takes in the leg's
/// time, each node's heading along its segment (continuous from the start's), commands at the
/// steady surge thrust of that speed: a leg seeded round an obstacle (docs/decisions.md, D171),
/// or along the dense polyline of a curve ([`hermite_seed`]).
pub fn path_seed(tr: &Transcription, pts: &[[f64; 2]]) -> Iterate {
    let psi0 = tr.q0[idx::PSI];
    let last = pts.len().saturating_sub(1);
    let mut arc = vec![0.0];
    for w in pts.windows(2) {
        let l = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
        arc.push(arc[arc.len() - 1] + l);
    }
    let length = arc[last];
    let speed = (length / (tr.n as f64 * tr.h)).min(U_MAX);
    let mut prev = psi0;
    let q: Vec<[f64; NQ]> = (0..=tr.n)
        .map(|k| {
            if k == 0 {
                return tr.q0;
            }
            let at = length * k as f64 / tr.n as f64;
            let i = arc.partition_point(|&a| a < at).clamp(1, last);
            let (a, b) = (pts[i - 1], pts[i]);
            let f = ((at - arc[i - 1]) / (arc[i] - arc[i - 1]).max(1e-12)).clamp(0.0, 1.0);
            let mut q = tr.q0;
            q[idx::X] = a[0] + f * (b[0] - a[0]);
            q[idx::Y] = a[1] + f * (b[1] - a[1]);
            let tangent = (b[1] - a[1]).atan2(b[0] - a[0]);
            prev += wrap_pi(tangent - prev);
            q[idx::PSI] = prev;
            q[idx::U] = speed;
            (q[idx::V], q[idx::R]) = (0.0, 0.0);
            q
        })
        .collect();
    let c = vec![tr.model.surge_trim(speed); tr.n];
    let mut t = vec![tr.t0];
    t.extend(c.iter().copied());
    Iterate { q, t, c }
}

/// A seed from a planned trajectory `samples`, from `offset` seconds into it, on the mesh of
/// `tr` (a re-plan warm-started from the plan); the first node is the transcription's start.
pub fn resampled_seed(tr: &Transcription, samples: &[TrajectorySample], offset: f64) -> Iterate {
    let node = |k: usize| sample_at(samples, offset + k as f64 * tr.h);
    let mut q: Vec<[f64; NQ]> = (0..=tr.n)
        .map(|k| {
            let s = node(k);
            let mut q = tr.q0;
            (q[idx::X], q[idx::Y], q[idx::PSI]) = (s.pose[0], s.pose[1], s.pose[3]);
            (q[idx::U], q[idx::V], q[idx::R]) = (s.vel[0], s.vel[1], s.vel[3]);
            q
        })
        .collect();
    // Keep the headings continuous with the start's wrap.
    let mut prev = tr.q0[idx::PSI];
    for qk in q.iter_mut().skip(1) {
        prev += wrap_pi(qk[idx::PSI] - prev);
        qk[idx::PSI] = prev;
    }
    q[0] = tr.q0;
    let th = &tr.model.thrusters;
    let c: Vec<Thrusts> = (0..tr.n).map(|k| th.compact(&node(k).command)).collect();
    let mut t: Vec<Thrusts> = (0..=tr.n).map(|k| th.compact(&node(k).thrust)).collect();
    t[0] = tr.t0;
    Iterate { q, t, c }
}

/// Solve a leg from the seed `seed` (module docs), the SCP run as `settings.scp` says, at
/// most `budget` subproblems if given (a re-plan's deterministic budget).
pub fn solve_leg(
    tr: &Transcription,
    goal: &LegGoal,
    seed: Iterate,
    settings: &LegSettings,
) -> Result<LegPlan, PlanError> {
    let scp = ScpSettings {
        defect_tolerance: settings.scp.defect_tolerance * (tr.n as f64 / 40.0).max(1.0),
        ..settings.scp.clone()
    };
    let pass = PassConstraint {
        node: tr.n,
        center: goal.center,
        radius: goal.radius,
    };
    let (z, report) = Scp::new(tr, seed, &scp)
        .and_then(|s| s.with_passes(&[pass]))
        .and_then(|s| s.with_keep_out(&settings.keep_out))
        .map_err(|e| PlanError::Solver(e.to_string()))?
        .run();
    let sim = tr.simulate(&z.c);
    Ok(LegPlan {
        time: tr.n as f64 * tr.h,
        h: tr.h,
        energy: tr.energy(&sim),
        samples: sample(tr, &sim, settings.sample_interval),
        iterate: sim,
        report,
    })
}
