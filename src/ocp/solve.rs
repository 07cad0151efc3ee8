//! Solving a [`Problem`]: the genetic algorithm over reference schedules flown in closed loop
//! (Sec 5.3.1.2, the global stage), whose closed-loop trajectory seeds the sequential convex
//! programming stage on the transcribed problem ([`super::scp`]), then one recorded
//! simulation of the optimal commands.

use super::ga::{self, GaSettings};
use super::plant::{idx, PlantKind, NQ};
use super::problem::{Endpoint, LoopState, Problem, Space, TrajectorySample};
use super::scp::{Scp, ScpReport, ScpSettings, ScpStatus};
use super::stage::{ga_stop_code, timed, StageSummary, Stop};
use super::transcription::{Iterate, Transcription};
use super::{Objective, OptError};
use crate::vehicle::kinematics::wrap_pi;
use crate::vehicle::thrusters::Thrusts;
use serde::{Deserialize, Serialize};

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
    /// Its best cost `J` (Eq 5.11 with the closed loop's terminal errors).
    pub cost: f64,
    /// The energy of its best schedule flown in closed loop (J).
    pub energy: f64,
    /// Its best schedule `[u_1..u_n, psi_1..psi_n, (w_1..w_n)]` (Fig 5.12).
    pub schedule: Vec<f64>,
    /// The closed loop's final state.
    pub terminal: Endpoint,
    /// Generations.
    pub generations: usize,
    /// Objective evaluations.
    pub evaluations: usize,
    /// Why it stopped (stored with the GA's own codes, [`ga_stop_code`]).
    #[serde(with = "ga_stop_code")]
    pub stop: Stop,
}

impl StageSummary for GaReport {
    fn stop(&self) -> &Stop {
        &self.stop
    }
    fn iterations(&self) -> usize {
        self.generations
    }
    /// A GA report keeps no history (the run's is in [`ga::GaResult`]).
    fn history(&self) -> &[f64] {
        &[]
    }
}

/// A solved problem.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Solution {
    /// The start state (boundary speeds as aimed at, see `reachable_boundaries`).
    pub from: Endpoint,
    /// The target state.
    pub to: Endpoint,
    /// Yaw plane or 3D.
    pub space: Space,
    /// The plant the problem was posed on.
    pub plant: PlantKind,
    /// `t_f` (s).
    pub t_f: f64,
    /// Number of shooting intervals `n`.
    pub intervals: usize,
    /// Interval length `h = t_f / n` (s).
    pub interval: f64,
    /// The optimal commands `c_0..c_{n-1}` (N, one per thruster of the vehicle's layout, those
    /// the problem does not use at 0), each held over its interval.
    pub commands: Vec<Thrusts>,
    /// The GA stage.
    pub ga: GaReport,
    /// The SCP stage.
    pub scp: ScpReport,
    /// The energy `E = int sum_i P_i(T_i) dt` of the commands (J; `xi int sum |T_i|^1.5 dt`
    /// for the thesis' law).
    pub energy: f64,
    /// The final state reached by the commands.
    pub terminal: Endpoint,
    /// Its errors.
    pub error: TerminalError,
    /// Whether the target was reached.
    pub outcome: Outcome,
    /// The optimal trajectory, every `sample_interval` or finer (states, actual thrusts,
    /// commands).
    pub trajectory: Vec<TrajectorySample>,
    /// Wall-clock solve time (s, [`timed`]); zero in databases (it is not reproducible).
    pub solve_seconds: f64,
    /// Wall-clock time of the GA stage (s, [`timed`]); zero in databases.
    pub ga_seconds: f64,
}

/// The GA settings the OCP uses by default: the thesis' operators (Sec 5.3.1.2, the
/// [`GaSettings`] defaults) on the cut budget written below (population, elites, generations,
/// stall window). The thesis' population and elites would cost far more than the whole SCP
/// stage; docs/optimal-control.md gives what the final energy loses with the budget cut (the
/// GA only finds the basin; the SCP stage finds the optimum).
pub fn default_ga_settings() -> GaSettings {
    GaSettings {
        population_size: 24,
        elite_count: 2,
        max_generations: 6,
        stall_generations: 3,
        ..GaSettings::default()
    }
}

/// The final state of a node state as an [`Endpoint`].
fn endpoint(q: &[f64; NQ]) -> Endpoint {
    Endpoint {
        x: q[idx::X],
        y: q[idx::Y],
        z: q[idx::Z],
        u: q[idx::U],
        psi: q[idx::PSI],
        w: q[idx::W],
    }
}

/// The terminal errors of `end` against the problem's target.
fn terminal_error(problem: &Problem, end: &Endpoint) -> (TerminalError, Outcome) {
    let to = problem.to;
    let three_d = problem.space == Space::ThreeD;
    let dz = if three_d { end.z - to.z } else { 0.0 };
    let error = TerminalError {
        position: ((end.x - to.x).powi(2) + (end.y - to.y).powi(2) + dz * dz).sqrt(),
        heading_deg: wrap_pi(end.psi - to.psi).to_degrees(),
        surge: end.u - to.u,
        heave: if three_d { end.w - to.w } else { 0.0 },
    };
    let tol = &problem.settings.tolerance;
    let reached = error.position <= tol.position
        && error.heading_deg.abs() <= tol.heading_deg
        && error.surge.abs() <= tol.speed
        && error.heave.abs() <= tol.speed;
    let outcome = if reached {
        Outcome::Reached
    } else {
        Outcome::MissedTarget
    };
    (error, outcome)
}

/// Whether a final state reaches the problem's target within its tolerance.
pub fn reaches(problem: &Problem, end: &Endpoint) -> bool {
    terminal_error(problem, end).1 == Outcome::Reached
}

/// The GA stage: its best schedule flown in closed loop.
fn run_ga(problem: &Problem, settings: &GaSettings) -> Result<GaReport, OptError> {
    let g = ga::minimize(problem, settings, &problem.heuristic_guesses())?;
    let end: LoopState = problem.simulate(&g.x, |_, _| {});
    Ok(GaReport {
        cost: g.f,
        energy: problem.xi() * end.effort,
        terminal: endpoint(&end.q),
        schedule: g.x,
        generations: g.generations,
        evaluations: g.evaluations,
        stop: g.stop,
    })
}

/// Whether `a` is a better solution than `b`: reached before missed, converged before not,
/// then less energy.
fn better(a: &Solution, b: &Solution) -> bool {
    let rank = |s: &Solution| (s.outcome != Outcome::Reached, !s.scp.status.is_converged());
    match rank(a).cmp(&rank(b)) {
        std::cmp::Ordering::Less => true,
        std::cmp::Ordering::Greater => false,
        std::cmp::Ordering::Equal => a.energy < b.energy,
    }
}

/// Solve `problem`: the GA (seeded by `ga_settings.seed`) over reference schedules in closed
/// loop and, at the same time, the SCP stage from a straight-line seed; if that does not
/// converge below the GA's closed-loop energy, the SCP stage again from the GA's closed loop,
/// keeping the better.
///
/// Why the straight line first (a measured decision, docs/optimal-control.md): on the grid
/// cases where both converge the straight-line start ends at the same or a lower energy (up to
/// 0.7 % lower; the GA's closed loop, a feedback trajectory, leads the SCP into a slightly
/// worse local optimum on 20-40 m turns) in 2-3 times fewer subproblems.
pub fn solve(
    problem: &Problem,
    ga_settings: &GaSettings,
    scp_settings: &ScpSettings,
) -> Result<Solution, OptError> {
    let (solved, seconds) = timed(|| solve_timed(problem, ga_settings, scp_settings));
    let (mut s, ga_seconds) = solved?;
    s.solve_seconds = seconds;
    s.ga_seconds = ga_seconds;
    Ok(s)
}

/// [`solve`]'s work, with the GA stage's time.
fn solve_timed(
    problem: &Problem,
    ga_settings: &GaSettings,
    scp_settings: &ScpSettings,
) -> Result<(Solution, f64), OptError> {
    let tr = problem.transcription();
    // The straight-line run does not need the GA: both run at once (each is deterministic,
    // so the result does not depend on the threads).
    let ((ga, ga_seconds), straight) = rayon::join(
        || timed(|| run_ga(problem, ga_settings)),
        || Ok::<_, OptError>(Scp::new(&tr, problem.straight_line_seed(&tr), scp_settings)?.run()),
    );
    let (ga, (z, scp)) = (ga?, straight?);
    let mut s = solution_of(problem, &tr, &z.c, ga.clone(), scp);
    if !(s.scp.status.is_converged() && s.energy <= s.ga.energy) {
        let seed = problem.closed_loop_seed(&tr, &ga.schedule);
        let (z, scp) = Scp::new(&tr, seed, scp_settings)?.run();
        let from_ga = solution_of(problem, &tr, &z.c, ga, scp);
        if better(&from_ga, &s) {
            s = from_ga;
        }
    }
    Ok((s, ga_seconds))
}

/// Solve the transcribed problem from a given seed (no GA): for start-independence checks.
pub fn solve_from(
    problem: &Problem,
    seed: Iterate,
    scp_settings: &ScpSettings,
) -> Result<(Iterate, ScpReport), OptError> {
    let tr = problem.transcription();
    Ok(Scp::new(&tr, seed, scp_settings)?.run())
}

/// The solution of commands `c` (one per thruster of the plant): simulated from the start
/// state, sampled, checked.
pub fn solution_of(
    problem: &Problem,
    tr: &Transcription,
    c: &[Thrusts],
    ga: GaReport,
    scp: ScpReport,
) -> Solution {
    let z = tr.simulate(c);
    let terminal = endpoint(&z.q[tr.n]);
    let (error, outcome) = terminal_error(problem, &terminal);
    Solution {
        from: problem.from,
        to: problem.to,
        space: problem.space,
        plant: tr.model.kind,
        t_f: problem.t_f,
        intervals: tr.n,
        interval: tr.h,
        commands: c.iter().map(|c| tr.model.thrusters.expand(c)).collect(),
        ga,
        scp,
        energy: tr.energy(&z),
        terminal,
        error,
        outcome,
        trajectory: sample(tr, &z, problem.settings.sample_interval),
        solve_seconds: 0.0,
        ga_seconds: 0.0,
    }
}

/// [`solution_of`] for commands as a [`Solution`] stores them (in layout order, thrusters
/// outside the plant's set at 0, [`Solution::commands`]): each is first narrowed to the plant's
/// set, the order [`solution_of`] takes. What replaying a stored entry calls.
pub fn solution_of_stored(
    problem: &Problem,
    tr: &Transcription,
    stored: &[Thrusts],
    ga: GaReport,
    scp: ScpReport,
) -> Solution {
    let th = &tr.model.thrusters;
    let c: Vec<Thrusts> = stored.iter().map(|c| th.compact(c)).collect();
    solution_of(problem, tr, &c, ga, scp)
}

/// The trajectory of a simulated iterate every `h / ceil(h / dt)` (at most `dt`), from the
/// nodes with the interval's command.
pub fn sample(tr: &Transcription, z: &Iterate, dt: f64) -> Vec<TrajectorySample> {
    let m = (tr.h / dt).ceil().max(1.0) as usize;
    let d = tr.h / m as f64;
    let sub = (d / (tr.h / tr.substeps as f64)).ceil().max(1.0) as usize;
    let mut out = Vec::with_capacity(tr.n * m + 1);
    let th = &tr.model.thrusters;
    let at = |t: f64, q: &[f64; NQ], thrust: &Thrusts, command: &Thrusts| TrajectorySample {
        t,
        pose: [q[idx::X], q[idx::Y], q[idx::Z], q[idx::PSI]],
        vel: [q[idx::U], q[idx::V], q[idx::W], q[idx::R]],
        thrust: th.expand(thrust),
        command: th.expand(command),
    };
    for k in 0..tr.n {
        let (mut q, mut t) = (z.q[k], z.t[k]);
        for j in 0..m {
            out.push(at((k * m + j) as f64 * d, &q, &t, &z.c[k]));
            (q, t) = tr.model.advance(&q, &t, &z.c[k], d, sub);
        }
    }
    let last = z.c.last().copied().unwrap_or(Thrusts::zeros(tr.nt()));
    out.push(at(tr.n as f64 * tr.h, &z.q[tr.n], &z.t[tr.n], &last));
    out
}

/// The GA report of a schedule flown in closed loop (no GA run): for re-evaluating a stored one.
pub fn evaluate_schedule(problem: &Problem, schedule: &[f64]) -> GaReport {
    let end = problem.simulate(schedule, |_, _| {});
    GaReport {
        cost: problem.cost(schedule),
        energy: problem.xi() * end.effort,
        terminal: endpoint(&end.q),
        schedule: schedule.to_vec(),
        generations: 0,
        evaluations: 0,
        stop: Stop::IterationLimit,
    }
}

/// Whether a status counts as a solved SCP stage.
pub fn scp_solved(status: &ScpStatus) -> bool {
    status.is_converged()
}

impl Solution {
    /// The optimal trajectory at time `t` (s) into the manoeuvre, clamped to `[0, t_f]`: states
    /// and actual thrusts linear between samples, the command of the interval holding `t`.
    pub fn sample_at(&self, t: f64) -> TrajectorySample {
        sample_at(&self.trajectory, t)
    }
}

/// A sampled trajectory at time `t` (s), clamped to its span: states and actual thrusts linear
/// between samples, the command of the sample before `t` (held from it on).
pub fn sample_at(tr: &[TrajectorySample], t: f64) -> TrajectorySample {
    let k = tr
        .partition_point(|s| s.t <= t)
        .clamp(1, tr.len().max(2) - 1);
    let (a, b) = (&tr[k - 1], &tr[k.min(tr.len() - 1)]);
    let f = if b.t > a.t {
        ((t - a.t) / (b.t - a.t)).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let lerp = |p: &[f64; 4], q: &[f64; 4]| -> [f64; 4] {
        std::array::from_fn(|i| p[i] + f * (q[i] - p[i]))
    };
    let (ta, tb) = (&a.thrust, &b.thrust);
    TrajectorySample {
        t: a.t + f * (b.t - a.t),
        pose: lerp(&a.pose, &b.pose),
        vel: lerp(&a.vel, &b.vel),
        thrust: Thrusts::from_fn(ta.len(), |i| ta[i] + f * (tb[i] - ta[i])),
        command: a.command,
    }
}
