//! Solving a [`Problem`]: the genetic algorithm, then the interior-point stage warm-started at
//! its result (Sec 5.3.1.2), then one recorded simulation of the final schedule.

use super::ga::{self, GaSettings, GaStop};
use super::interior::{self, InteriorSettings, InteriorStatus};
use super::problem::{Endpoint, Problem, Space, TrajectorySample};
use super::{Objective, OptError};
use crate::vehicle::kinematics::wrap_pi;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Whether a solution reaches its target within [`super::problem::Tolerance`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Outcome {
    /// Terminal errors inside the tolerance.
    Reached,
    /// A terminal error is above the tolerance: not a usable solution.
    MissedTarget,
}

/// Terminal errors of a solution.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TerminalError {
    /// Distance to the target position (m), 3D in 3D.
    pub position: f64,
    /// Heading error (deg, wrapped).
    pub heading_deg: f64,
    /// Surge speed error (m/s).
    pub surge: f64,
    /// Heave speed error (m/s; 0 in the yaw plane).
    pub heave: f64,
}

/// What the GA stage did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GaReport {
    /// Its best cost.
    pub cost: f64,
    /// Its best schedule.
    pub schedule: Vec<f64>,
    /// Generations.
    pub generations: usize,
    /// Objective evaluations.
    pub evaluations: usize,
    /// Why it stopped.
    pub stop: GaStop,
}

/// What the interior-point stage did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InteriorReport {
    /// Its final cost (never above the GA cost).
    pub cost: f64,
    /// QP subproblems solved.
    pub iterations: usize,
    /// Objective evaluations.
    pub evaluations: usize,
    /// How it ended.
    pub status: InteriorStatus,
}

/// A solved problem.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Solution {
    /// The start state.
    pub from: Endpoint,
    /// The target state.
    pub to: Endpoint,
    /// Yaw plane or 3D.
    pub space: Space,
    /// `t_f` (s).
    pub t_f: f64,
    /// Number of intervals `n`.
    pub intervals: usize,
    /// The optimal schedule `[u_1..u_n, psi_1..psi_n, (w_1..w_n)]` (Fig 5.12).
    pub schedule: Vec<f64>,
    /// The GA stage.
    pub ga: GaReport,
    /// The interior-point stage.
    pub interior: InteriorReport,
    /// The cost `J` of the schedule (the interior-point cost).
    pub cost: f64,
    /// The effort `int sum |T_i|^1.5 dt` (N^1.5 s).
    pub effort: f64,
    /// The energy `xi * effort` (J) on the energy meter.
    pub energy: f64,
    /// The final state reached.
    pub terminal: Endpoint,
    /// Its errors.
    pub error: TerminalError,
    /// Whether the target was reached.
    pub outcome: Outcome,
    /// The simulated trajectory, every `sample_interval`.
    pub trajectory: Vec<TrajectorySample>,
    /// Wall-clock solve time (s); not stored in databases (it is not reproducible).
    pub solve_seconds: f64,
}

/// The GA settings the OCP uses by default: the thesis' operators (population 150, crossover
/// fraction 0.65, mutation rate 0.7, tournament selection, 10 elites, Sec 5.3.1.2) with our
/// generation budget of 40 (stall window 15). The thesis gives no budget; the interior-point
/// stage does the polishing, and on the Table 5.1 case 200 generations (GA cost 169.7) and 60
/// generations (226.6) ended at the same interior-point cost, 92.47, at a fifth of the time.
pub fn default_ga_settings() -> GaSettings {
    GaSettings {
        max_generations: 40,
        stall_generations: 15,
        ..GaSettings::default()
    }
}

/// Solve `problem` with the GA (seeded by `ga.seed`) then the interior-point stage.
pub fn solve(
    problem: &Problem,
    ga_settings: &GaSettings,
    ip_settings: &InteriorSettings,
) -> Result<Solution, OptError> {
    let start = Instant::now();
    let seeds = problem.heuristic_guesses();
    let g = ga::minimize(problem, ga_settings, &seeds)?;
    let ip = interior::minimize(problem, &g.x, ip_settings)?;
    let mut solution = evaluate_schedule(problem, &ip.x);
    solution.ga = GaReport {
        cost: g.f,
        schedule: g.x,
        generations: g.generations,
        evaluations: g.evaluations,
        stop: g.stop,
    };
    solution.interior = InteriorReport {
        cost: ip.f,
        iterations: ip.iterations,
        evaluations: ip.evaluations,
        status: ip.status,
    };
    solution.solve_seconds = start.elapsed().as_secs_f64();
    Ok(solution)
}

/// Simulate a schedule and report it as a solution (the stage reports are left empty).
pub fn evaluate_schedule(problem: &Problem, schedule: &[f64]) -> Solution {
    let mut trajectory = Vec::new();
    let end = problem.simulate(schedule, |s| {
        trajectory.push(TrajectorySample {
            t: s.t,
            pose: [s.x, s.y, s.z, s.psi],
            vel: s.vel,
            thrust: s.thrust,
        })
    });
    let cost = problem.cost(schedule);
    let to = problem.to;
    let three_d = problem.space == Space::ThreeD;
    let dz = if three_d { end.z - to.z } else { 0.0 };
    let error = TerminalError {
        position: ((end.x - to.x).powi(2) + (end.y - to.y).powi(2) + dz * dz).sqrt(),
        heading_deg: wrap_pi(end.psi - to.psi).to_degrees(),
        surge: end.vel[0] - to.u,
        heave: if three_d { end.vel[2] - to.w } else { 0.0 },
    };
    let tol = &problem.settings.tolerance;
    let reached = error.position <= tol.position
        && error.heading_deg.abs() <= tol.heading_deg
        && error.surge.abs() <= tol.speed
        && error.heave.abs() <= tol.speed;
    let xi = problem.xi();
    Solution {
        from: problem.from,
        to,
        space: problem.space,
        t_f: problem.t_f,
        intervals: problem.intervals(),
        schedule: schedule.to_vec(),
        ga: GaReport {
            cost,
            schedule: schedule.to_vec(),
            generations: 0,
            evaluations: 0,
            stop: GaStop::MaxGenerations,
        },
        interior: InteriorReport {
            cost,
            iterations: 0,
            evaluations: 0,
            status: InteriorStatus::IterationLimit,
        },
        cost,
        effort: end.effort,
        energy: xi * end.effort,
        terminal: Endpoint {
            x: end.x,
            y: end.y,
            z: end.z,
            u: end.vel[0],
            psi: end.psi,
            w: end.vel[2],
        },
        error,
        outcome: if reached {
            Outcome::Reached
        } else {
            Outcome::MissedTarget
        },
        trajectory,
        solve_seconds: 0.0,
    }
}
