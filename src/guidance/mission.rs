//! The mission runner: any [`Guidance`] with the [`Autopilot`] on a simulated [`Plant`].
//!
//! Each step of `dt`: the guidance turns the measurement (the true state; navigation comes later)
//! into references, the autopilot into thrust commands, the simulator advances. A run always ends:
//!
//! * [`StopReason::Completed`]: every waypoint reached or missed;
//! * [`StopReason::TimeLimit`]: `t_max` elapsed;
//! * [`StopReason::Stuck`]: the distance to the active waypoint has not dropped by
//!   [`PROGRESS_EPS`] for `stuck_time` seconds (e.g. circling a waypoint it cannot enter);
//! * [`StopReason::Diverged`]: the state became non-finite.

use super::{Guidance, WaypointOutcome};
use crate::control::{Autopilot, Measurement};
use crate::sim::{Sample, Simulator, State};
use crate::vehicle::Plant;
use serde::Serialize;

/// Progress (m) the distance to the active waypoint must make within `stuck_time`.
pub const PROGRESS_EPS: f64 = 0.1;

/// Limits of a mission run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MissionLimits {
    /// Time limit (s).
    pub t_max: f64,
    /// No-progress time after which the run stops as stuck (s).
    pub stuck_time: f64,
    /// Recording interval (s); 0 records every step, infinity records only start and end.
    pub record_dt: f64,
}

/// Why a mission run ended.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "reason", rename_all = "snake_case")]
pub enum StopReason {
    /// Every waypoint was reached or missed.
    Completed,
    /// The time limit elapsed.
    TimeLimit,
    /// No progress towards waypoint `waypoint` for `stuck_time` seconds.
    Stuck {
        /// The active waypoint.
        waypoint: usize,
    },
    /// The simulated state became non-finite.
    Diverged,
}

impl std::fmt::Display for StopReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StopReason::Completed => write!(f, "completed: every waypoint reached or missed"),
            StopReason::TimeLimit => write!(f, "time limit reached"),
            StopReason::Stuck { waypoint } => {
                write!(f, "stuck: no progress towards waypoint {waypoint}")
            }
            StopReason::Diverged => write!(f, "diverged: non-finite state"),
        }
    }
}

/// A recorded sample with the active waypoint.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Record {
    /// The simulator sample (time, eta, nu, thrusts, power, energy).
    pub sample: Sample,
    /// Active waypoint index at that time (`None` when done).
    pub active: Option<usize>,
}

/// The result of a mission run.
#[derive(Debug, Clone, PartialEq)]
pub struct MissionResult {
    /// Why it ended.
    pub stop: StopReason,
    /// The final state.
    pub final_state: State,
    /// Outcome per waypoint.
    pub outcomes: Vec<WaypointOutcome>,
    /// Recorded samples; the last one is the final state.
    pub log: Vec<Record>,
}

/// Fly `guidance` with `autopilot` on `sim` from `state0` until one of the stop reasons of the
/// module docs. The autopilot is reset first.
pub fn run_mission<P: Plant, G: Guidance>(
    sim: &Simulator<P>,
    autopilot: &mut Autopilot,
    guidance: &mut G,
    state0: State,
    limits: &MissionLimits,
) -> MissionResult {
    autopilot.reset();
    let dt = sim.dt;
    let every = if limits.record_dt.is_finite() {
        ((limits.record_dt / dt).round() as usize).max(1)
    } else {
        usize::MAX
    };
    let max_steps = (limits.t_max / dt).ceil().max(0.0) as usize;
    let mut log = Vec::with_capacity((max_steps / every.max(1)).min(1 << 20) + 2);
    let mut s = state0;
    let mut best = f64::INFINITY;
    let mut best_t = s.t;
    let mut last_active = None;
    let stop;
    let mut step = 0usize;
    loop {
        let m = Measurement {
            eta: s.eta,
            nu: s.nu,
        };
        let g = guidance.update(s.t, &m);
        let record = step % every == 0;
        if g.done() {
            stop = StopReason::Completed;
            log.push(Record {
                sample: Sample::of(sim, &s),
                active: None,
            });
            break;
        }
        if record {
            log.push(Record {
                sample: Sample::of(sim, &s),
                active: g.active,
            });
        }
        if g.active != last_active {
            last_active = g.active;
            best = g.distance;
            best_t = s.t;
        } else if g.distance < best - PROGRESS_EPS {
            best = g.distance;
            best_t = s.t;
        } else if s.t - best_t >= limits.stuck_time {
            stop = StopReason::Stuck {
                waypoint: g.active.unwrap_or(0),
            };
            push_final(&mut log, sim, &s, g.active, record);
            break;
        }
        if step >= max_steps {
            stop = StopReason::TimeLimit;
            push_final(&mut log, sim, &s, g.active, record);
            break;
        }
        let cmd = autopilot.update(&g.refs, &m, dt);
        sim.step(&mut s, &cmd);
        step += 1;
        if !(s.eta.iter().chain(s.nu.iter()).all(|v| v.is_finite())) {
            stop = StopReason::Diverged;
            push_final(&mut log, sim, &s, g.active, false);
            break;
        }
    }
    MissionResult {
        stop,
        final_state: s,
        outcomes: guidance.outcomes().to_vec(),
        log,
    }
}

fn push_final<P: Plant>(
    log: &mut Vec<Record>,
    sim: &Simulator<P>,
    s: &State,
    active: Option<usize>,
    already: bool,
) {
    if !already {
        log.push(Record {
            sample: Sample::of(sim, s),
            active,
        });
    }
}

/// The initial state of a scenario: its position, heading and body speeds, thrusters off.
pub fn initial_state(s: &crate::scenario::Scenario) -> State {
    let p = s.initial.position;
    let mut st = State::at_rest(nalgebra::Vector6::new(
        p[0],
        p[1],
        p[2],
        0.0,
        0.0,
        s.initial.heading_deg.to_radians(),
    ));
    st.nu[0] = s.initial.speeds[0];
    st.nu[1] = s.initial.speeds[1];
    st.nu[2] = s.initial.speeds[2];
    st
}

/// Fly a validated scenario with `guidance` on the nonlinear 6-DOF model of the DST-R-100-4
/// (neutral trim), with the scenario's current, autopilot gains, thruster weight and limits.
pub fn run_scenario<G: Guidance>(s: &crate::scenario::Scenario, guidance: &mut G) -> MissionResult {
    let params = crate::vehicle::VehicleParams::dst_r100_4();
    let mut sim = Simulator::new(
        crate::vehicle::NonlinearModel::new(params.clone()),
        s.sim.dt,
    );
    sim.current = nalgebra::Vector3::from(s.current.velocity);
    let mut ap = Autopilot::new(&params, s.autopilot.gains)
        .with_thruster_weight(s.autopilot.thruster_weight)
        .unwrap_or_else(|| Autopilot::new(&params, s.autopilot.gains));
    let limits = MissionLimits {
        t_max: s.sim.t_max,
        stuck_time: s.sim.stuck_time,
        record_dt: s.sim.record_dt,
    };
    run_mission(&sim, &mut ap, guidance, initial_state(s), &limits)
}
