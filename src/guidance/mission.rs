//! The mission runner: any [`Guidance`] with the [`Autopilot`] on a simulated [`Plant`].
//!
//! Each step of `dt`: the guidance turns the measurement into references, the autopilot into
//! thrust commands, the simulator advances. The measurement is the true state, or with
//! [`NavSetup`] the EKF's estimate (see "Navigation in the loop" below). A run always ends:
//!
//! * [`StopReason::Completed`]: every waypoint reached or missed;
//! * [`StopReason::TimeLimit`]: `t_max` elapsed;
//! * [`StopReason::Stuck`]: the distance to the active waypoint has not dropped by
//!   [`PROGRESS_EPS`] for `stuck_time` seconds (e.g. circling a waypoint it cannot enter); the
//!   clock restarts with every new waypoint and every new plan ([`RETARGET_JUMP`]), and stands
//!   still while the guidance detours around an obstacle ([`Guidance::detouring`]);
//! * [`StopReason::Diverged`]: the state became non-finite;
//! * [`StopReason::Collision`]: the vehicle touched an obstacle (below).
//!
//! ## Obstacles (Sec 5.5)
//!
//! With obstacles in the [`MissionEnv`], the runner checks the *true* position after every
//! step: the vehicle is a circle of radius [`crate::world::VEHICLE_RADIUS`] (0.3 m) at its depth, and its
//! clearance is the distance from that circle to the nearest obstacle existing at that depth.
//! A clearance `<= 0` is a collision and **ends the run** with [`StopReason::Collision`] (the
//! plant has no contact model, so flying on through the obstacle would mean nothing); the
//! minimum clearance, its time and the collision are in [`MissionResult::clearance`]. With a
//! sonar, the runner scans from the true pose every `period` seconds (from t = 0) and hands the
//! scan to [`Guidance::sense`] before the next guidance update.
//!
//! ## Navigation in the loop (Chapter 6)
//!
//! With a [`NavSetup`], guidance and autopilots fly on the onboard navigation
//! ([`crate::nav::onboard`]): the EKF at the filter rate (a whole number of control steps) on the
//! simulated sensors, the estimate propagated between filter ticks with the gyro and the
//! model-aided speed observer ([`crate::nav::velocity`]), which runs at the control rate on the
//! thrust commands of each step. The waypoint bookkeeping therefore accepts a waypoint when the
//! *estimate* is inside the circle of acceptance. A filter error (a non-finite reading, a
//! non-positive-definite innovation covariance) leaves the estimate unchanged and is counted in
//! [`NavTrace::errors`]. Collisions and the sonar always use the truth.
//!
//! ## Thrust activity
//!
//! [`MissionResult::thrust_variation`] sums `|T_i(k+1) - T_i(k)|` of the actual thrusts over
//! every step: a quiet autopilot on the true state moves its thrusters slowly; one that answers
//! sensor noise shows it here.

use super::{Guidance, WaypointOutcome};
use crate::control::{Autopilot, Measurement};
use crate::nav::onboard::Onboard;
pub use crate::nav::onboard::{NavRecord, NavSetup, NavTrace};
use crate::sim::{Sample, Simulator, State};
use crate::vehicle::Plant;
use crate::world::sonar::{Scan, Sonar};
use crate::world::{Clearance, Obstacle};
use nalgebra::Vector4;
use serde::Serialize;

/// Progress (m) the distance to the active waypoint must make within `stuck_time`.
pub const PROGRESS_EPS: f64 = 0.1;

/// A rise of the guidance's distance by more than this within one control step (m) is a new
/// target, not a lack of progress: the vehicle cannot move that far in a step, so the guidance
/// has changed what it measures to (a final approach planned anew, [`super::approach`]). The
/// progress reference restarts as it does for a new waypoint.
pub const RETARGET_JUMP: f64 = 1.0;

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
    /// The vehicle touched obstacle `obstacle` (clearance `<= 0`, true state).
    Collision {
        /// Index of the obstacle.
        obstacle: usize,
    },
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
            StopReason::Collision { obstacle } => {
                write!(f, "collision with obstacle {obstacle}")
            }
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
    /// Minimum clearance and collisions (all `None`/`false` without obstacles).
    pub clearance: Clearance,
    /// Horizontal path length of the true trajectory (m).
    pub path_length: f64,
    /// Total variation of each actual thrust over the run, `sum_k |T_i(k+1) - T_i(k)|` (N):
    /// how much the thrusters were worked back and forth (divided by the time, the thrust
    /// activity of the summary).
    pub thrust_variation: [f64; 4],
    /// The navigation record, when the run used a [`NavSetup`].
    pub nav: Option<NavTrace>,
}

/// What surrounds the vehicle in a run: obstacles (collision detection), the sonar and the
/// navigation. [`MissionEnv::default`] is the empty world with perfect navigation.
#[derive(Debug, Clone, Default)]
pub struct MissionEnv {
    /// Obstacles.
    pub obstacles: Vec<Obstacle>,
    /// The sonar and its scan period (s).
    pub sonar: Option<(Sonar, f64)>,
    /// EKF navigation; `None`: guidance and autopilots see the true state.
    pub nav: Option<NavSetup>,
}

/// Fly `guidance` with `autopilot` on `sim` from `state0` until one of the stop reasons of the
/// module docs, in the empty world with perfect navigation. The autopilot is reset first.
pub fn run_mission<P: Plant, G: Guidance>(
    sim: &Simulator<P>,
    autopilot: &mut Autopilot,
    guidance: &mut G,
    state0: State,
    limits: &MissionLimits,
) -> MissionResult {
    // The empty environment has no navigation setup, so this cannot fail.
    run_mission_in(
        sim,
        autopilot,
        guidance,
        state0,
        limits,
        &MissionEnv::default(),
    )
    .unwrap_or_else(|_| unreachable!("no navigation, no navigation error"))
}

/// [`run_mission`] in the environment `env`: obstacles, sonar and navigation (module docs).
/// Fails only if `env.nav` holds an invalid [`crate::nav::NavConfig`].
pub fn run_mission_in<P: Plant, G: Guidance>(
    sim: &Simulator<P>,
    autopilot: &mut Autopilot,
    guidance: &mut G,
    state0: State,
    limits: &MissionLimits,
    env: &MissionEnv,
) -> Result<MissionResult, crate::nav::NavError> {
    autopilot.reset();
    let dt = sim.dt;
    let every = if limits.record_dt.is_finite() {
        ((limits.record_dt / dt).round() as usize).max(1)
    } else {
        usize::MAX
    };
    let mut nav = env
        .nav
        .as_ref()
        .map(|n| Onboard::new(n, sim.plant.params(), dt))
        .transpose()?;
    let ping_every = env
        .sonar
        .as_ref()
        .map(|(_, period)| ((period / dt).round() as usize).max(1));
    let mut scan = Scan::default();
    let mut clearance = Clearance::default();
    let mut path_length = 0.0;
    let mut variation = [0.0; 4];
    let max_steps = (limits.t_max / dt).ceil().max(0.0) as usize;
    let mut log = Vec::with_capacity((max_steps / every.max(1)).min(1 << 20) + 2);
    let mut s = state0;
    let mut best = f64::INFINITY;
    let mut best_t = s.t;
    let mut last_active = None;
    let mut last_distance = f64::INFINITY;
    let stop;
    let mut step = 0usize;
    let push = |log: &mut Vec<Record>, nav: &mut Option<Onboard>, s: &State, active| {
        log.push(Record {
            sample: Sample::of(sim, s),
            active,
        });
        if let Some(n) = nav.as_mut() {
            n.record(&s.eta);
        }
    };
    if clearance.observe(&env.obstacles, s.t, pos(&s)) {
        let obstacle = clearance.first_collision_obstacle.unwrap_or(0);
        push(&mut log, &mut nav, &s, None);
        return Ok(finish(
            StopReason::Collision { obstacle },
            s,
            guidance,
            log,
            clearance,
            (path_length, variation),
            nav,
        ));
    }
    loop {
        if let (Some((sonar, _)), Some(k)) = (&env.sonar, ping_every) {
            if step % k == 0 {
                sonar.scan_into(&env.obstacles, pos(&s), s.eta[5], &mut scan);
                scan.t = s.t;
                guidance.sense(&scan);
            }
        }
        let m = match nav.as_mut() {
            Some(n) => {
                if n.is_tick(step) {
                    n.tick(s.t, &s.eta, &s.nu);
                }
                n.measurement()
            }
            None => Measurement {
                eta: s.eta,
                nu: s.nu,
            },
        };
        let g = guidance.update(s.t, &m);
        let record = step % every == 0;
        if g.done() {
            stop = StopReason::Completed;
            push(&mut log, &mut nav, &s, None);
            break;
        }
        if record {
            push(&mut log, &mut nav, &s, g.active);
        }
        let new_target = g.active != last_active
            || g.distance > last_distance + RETARGET_JUMP
            || guidance.detouring();
        last_distance = g.distance;
        if new_target {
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
            if !record {
                push(&mut log, &mut nav, &s, g.active);
            }
            break;
        }
        if step >= max_steps {
            stop = StopReason::TimeLimit;
            if !record {
                push(&mut log, &mut nav, &s, g.active);
            }
            break;
        }
        let cmd = autopilot.update(&g.refs, &m, dt);
        if let Some(n) = nav.as_mut() {
            n.commanded(&cmd, dt);
        }
        let (x0, y0, t0) = (s.eta[0], s.eta[1], s.thrust);
        sim.step(&mut s, &cmd);
        for (v, (a, b)) in variation.iter_mut().zip(s.thrust.iter().zip(t0)) {
            *v += (a - b).abs();
        }
        step += 1;
        if !(s.eta.iter().chain(s.nu.iter()).all(|v| v.is_finite())) {
            stop = StopReason::Diverged;
            push(&mut log, &mut nav, &s, g.active);
            break;
        }
        path_length += (s.eta[0] - x0).hypot(s.eta[1] - y0);
        if clearance.observe(&env.obstacles, s.t, pos(&s)) {
            stop = StopReason::Collision {
                obstacle: clearance.first_collision_obstacle.unwrap_or(0),
            };
            push(&mut log, &mut nav, &s, g.active);
            break;
        }
    }
    Ok(finish(
        stop,
        s,
        guidance,
        log,
        clearance,
        (path_length, variation),
        nav,
    ))
}

fn pos(s: &State) -> [f64; 3] {
    [s.eta[0], s.eta[1], s.eta[2]]
}

fn finish<G: Guidance>(
    stop: StopReason,
    s: State,
    guidance: &G,
    log: Vec<Record>,
    clearance: Clearance,
    (path_length, thrust_variation): (f64, [f64; 4]),
    nav: Option<Onboard>,
) -> MissionResult {
    MissionResult {
        stop,
        final_state: s,
        outcomes: guidance.outcomes().to_vec(),
        log,
        clearance,
        path_length,
        thrust_variation,
        nav: nav.map(Onboard::into_trace),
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

/// How guidance and autopilots learn the vehicle's state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum NavMode {
    /// The true state.
    #[default]
    Truth,
    /// The EKF of Chapter 6 on the scenario's `[nav]` sensors (`[nav_sim]` seed and rate).
    Ekf,
}

/// The environment of a validated scenario: its obstacles, the sonar (when there are
/// obstacles) with Algorithm 3's decision period, and the navigation for `mode`.
pub fn scenario_env(s: &crate::scenario::Scenario, mode: NavMode) -> MissionEnv {
    let obstacles = s.obstacles();
    let sonar = (!obstacles.is_empty()).then(|| (Sonar::new(s.sonar), s.avoidance.period_s));
    let nav = (mode == NavMode::Ekf).then(|| {
        let p = s.initial.position;
        let e = s.nav_sim.initial_error;
        NavSetup {
            config: s.nav_config(),
            seed: s.nav_sim.seed,
            x0: Vector4::new(
                p[0] + e[0],
                p[1] + e[1],
                p[2] + e[2],
                s.initial.heading_deg.to_radians() + e[3].to_radians(),
            ),
            period: 1.0 / s.nav_sim.filter_rate_hz,
        }
    });
    MissionEnv {
        obstacles,
        sonar,
        nav,
    }
}

/// Fly a validated scenario with `guidance` on the nonlinear 6-DOF model of the DST-R-100-4
/// (neutral trim), with the scenario's current, autopilot gains, thruster weight and limits,
/// and its obstacles (collision detection; sonar scans for a guidance that uses them, such as
/// [`super::avoid::Avoid`]). Guidance and autopilots see the true state.
pub fn run_scenario<G: Guidance>(s: &crate::scenario::Scenario, guidance: &mut G) -> MissionResult {
    // Truth navigation cannot fail.
    run_scenario_with(s, guidance, NavMode::Truth)
        .unwrap_or_else(|_| unreachable!("no navigation, no navigation error"))
}

/// [`run_scenario`] with the navigation `mode`; fails only on an invalid `[nav]` (which
/// scenario validation already rejects).
pub fn run_scenario_with<G: Guidance>(
    s: &crate::scenario::Scenario,
    guidance: &mut G,
    mode: NavMode,
) -> Result<MissionResult, crate::nav::NavError> {
    run_scenario_on(
        &crate::vehicle::VehicleParams::dst_r100_4(),
        s,
        guidance,
        mode,
    )
}

/// [`run_scenario_with`] on the vehicle `params` instead of the DST-R-100-4.
pub fn run_scenario_on<G: Guidance>(
    params: &crate::vehicle::VehicleParams,
    s: &crate::scenario::Scenario,
    guidance: &mut G,
    mode: NavMode,
) -> Result<MissionResult, crate::nav::NavError> {
    let mut sim = Simulator::new(
        crate::vehicle::NonlinearModel::new(params.clone()),
        s.sim.dt,
    );
    sim.current = nalgebra::Vector3::from(s.current.velocity);
    let mut ap = Autopilot::new(params, s.autopilot.gains)
        .with_thruster_weight(s.autopilot.thruster_weight)
        .unwrap_or_else(|| Autopilot::new(params, s.autopilot.gains));
    let limits = MissionLimits {
        t_max: s.sim.t_max,
        stuck_time: s.sim.stuck_time,
        record_dt: s.sim.record_dt,
    };
    let env = scenario_env(s, mode);
    run_mission_in(&sim, &mut ap, guidance, initial_state(s), &limits, &env)
}
