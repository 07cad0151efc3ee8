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

use super::{Guidance, GuidanceStep, WaypointOutcome};
use crate::control::{Autopilot, Measurement};
use crate::nav::onboard::Onboard;
pub use crate::nav::onboard::{NavRecord, NavSetup, NavTrace};
use crate::sim::{Sample, Simulator, State};
use crate::vehicle::thrusters::Thrusts;
use crate::vehicle::Plant;
use crate::world::sonar::{Scan, Sonar};
use crate::world::{Clearance, Obstacle};
use serde::Serialize;

/// Progress (m) the distance to the active waypoint must make within `stuck_time`.
pub const PROGRESS_EPS: f64 = 0.1;

/// A rise of the guidance's distance by more than this within one control step (m) is a new
/// target, not a lack of progress: the vehicle cannot move that far in a step, so the guidance
/// has changed what it measures to (a final approach planned anew,
/// [`super::approach`]). The progress reference restarts as it does for a new waypoint.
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
    pub thrust_variation: Thrusts,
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
    let mut run = Run::new(sim, limits, env)?;
    let mut s = state0;
    let stop = if run.collides(&s) {
        run.push(&s, None);
        run.collision()
    } else {
        run.fly(autopilot, guidance, &mut s)
    };
    Ok(run.finish(stop, s, guidance))
}

/// Progress towards the active waypoint, for stuck detection.
struct Progress {
    best: f64,
    best_t: f64,
    last_active: Option<usize>,
    last_distance: f64,
}

impl Progress {
    /// Note the guidance step `g` at time `t`; `true` if the distance has not dropped by
    /// [`PROGRESS_EPS`] for `stuck_time` on the same target. A new waypoint, a jump of the
    /// distance ([`RETARGET_JUMP`]) or a detour (`detouring`) restarts the reference.
    fn stuck(&mut self, g: &GuidanceStep, t: f64, stuck_time: f64, detouring: bool) -> bool {
        let new_target = g.active != self.last_active
            || g.distance > self.last_distance + RETARGET_JUMP
            || detouring;
        self.last_distance = g.distance;
        if new_target {
            self.last_active = g.active;
            self.best = g.distance;
            self.best_t = t;
        } else if g.distance < self.best - PROGRESS_EPS {
            self.best = g.distance;
            self.best_t = t;
        } else if t - self.best_t >= stuck_time {
            return true;
        }
        false
    }
}

/// One mission run in progress: what it records and how often it senses.
struct Run<'a, P: Plant> {
    sim: &'a Simulator<P>,
    limits: &'a MissionLimits,
    env: &'a MissionEnv,
    record_every: usize,
    ping_every: Option<usize>,
    max_steps: usize,
    nav: Option<Onboard>,
    scan: Scan,
    clearance: Clearance,
    path_length: f64,
    variation: Thrusts,
    log: Vec<Record>,
    step: usize,
}

impl<'a, P: Plant> Run<'a, P> {
    fn new(
        sim: &'a Simulator<P>,
        limits: &'a MissionLimits,
        env: &'a MissionEnv,
    ) -> Result<Self, crate::nav::NavError> {
        let dt = sim.dt;
        let record_every = if limits.record_dt.is_finite() {
            ((limits.record_dt / dt).round() as usize).max(1)
        } else {
            usize::MAX
        };
        let max_steps = (limits.t_max / dt).ceil().max(0.0) as usize;
        Ok(Self {
            sim,
            limits,
            env,
            record_every,
            ping_every: env
                .sonar
                .as_ref()
                .map(|(_, period)| ((period / dt).round() as usize).max(1)),
            max_steps,
            nav: env
                .nav
                .as_ref()
                .map(|n| Onboard::new(n, sim.plant.params(), dt))
                .transpose()?,
            scan: Scan::default(),
            clearance: Clearance::default(),
            path_length: 0.0,
            variation: Thrusts::zeros(sim.thrusters().len()),
            log: Vec::with_capacity((max_steps / record_every.max(1)).min(1 << 20) + 2),
            step: 0,
        })
    }

    /// Step until a stop reason; `s` is left at the final state.
    fn fly<G: Guidance>(
        &mut self,
        autopilot: &mut Autopilot,
        guidance: &mut G,
        s: &mut State,
    ) -> StopReason {
        let mut progress = Progress {
            best: f64::INFINITY,
            best_t: s.t,
            last_active: None,
            last_distance: f64::INFINITY,
        };
        loop {
            self.ping(guidance, s);
            let m = self.measure(s);
            let g = guidance.update(s.t, &m);
            let recorded = self.step % self.record_every == 0;
            if g.done() {
                self.push(s, None);
                return StopReason::Completed;
            }
            if recorded {
                self.push(s, g.active);
            }
            let stuck = progress.stuck(&g, s.t, self.limits.stuck_time, guidance.detouring());
            let stop = if stuck {
                Some(StopReason::Stuck {
                    waypoint: g.active.unwrap_or(0),
                })
            } else {
                (self.step >= self.max_steps).then_some(StopReason::TimeLimit)
            };
            if let Some(stop) = stop {
                if !recorded {
                    self.push(s, g.active);
                }
                return stop;
            }
            let cmd = autopilot.update_with_feedforward(&g.refs, &m, self.sim.dt, &g.feedforward);
            if let Some(n) = self.nav.as_mut() {
                n.commanded(&cmd, self.sim.dt);
            }
            if let Some(stop) = self.advance(s, &cmd, g.active) {
                return stop;
            }
        }
    }

    /// A sonar scan from the true pose when one is due, handed to the guidance.
    fn ping<G: Guidance>(&mut self, guidance: &mut G, s: &State) {
        if let (Some((sonar, _)), Some(k)) = (&self.env.sonar, self.ping_every) {
            if self.step % k == 0 {
                sonar.scan_into(&self.env.obstacles, pos(s), s.eta[5], &mut self.scan);
                self.scan.t = s.t;
                guidance.sense(&self.scan);
            }
        }
    }

    /// What guidance and autopilots see: the truth, or the onboard navigation's measurement.
    fn measure(&mut self, s: &State) -> Measurement {
        match self.nav.as_mut() {
            Some(n) => {
                if n.is_tick(self.step) {
                    n.tick(s.t, &s.eta, &s.nu);
                }
                n.measurement()
            }
            None => Measurement {
                eta: s.eta,
                nu: s.nu,
            },
        }
    }

    /// One simulator step with `cmd`; a stop reason if the state diverged or collided.
    fn advance(&mut self, s: &mut State, cmd: &[f64], active: Option<usize>) -> Option<StopReason> {
        let (x0, y0, t0) = (s.eta[0], s.eta[1], s.thrust);
        self.sim.step(s, cmd);
        self.step += 1;
        for (v, (a, b)) in self.variation.iter_mut().zip(s.thrust.iter().zip(t0)) {
            *v += (a - b).abs();
        }
        if !(s.eta.iter().chain(s.nu.iter()).all(|v| v.is_finite())) {
            self.push(s, active);
            return Some(StopReason::Diverged);
        }
        self.path_length += (s.eta[0] - x0).hypot(s.eta[1] - y0);
        if self.collides(s) {
            self.push(s, active);
            return Some(self.collision());
        }
        None
    }

    /// Update the clearance at `s`; `true` on a collision.
    fn collides(&mut self, s: &State) -> bool {
        self.clearance.observe(&self.env.obstacles, s.t, pos(s))
    }

    fn collision(&self) -> StopReason {
        StopReason::Collision {
            obstacle: self.clearance.first_collision_obstacle.unwrap_or(0),
        }
    }

    /// Record `s` (and the navigation sample) with the active waypoint.
    fn push(&mut self, s: &State, active: Option<usize>) {
        self.log.push(Record {
            sample: Sample::of(self.sim, s),
            active,
        });
        if let Some(n) = self.nav.as_mut() {
            n.record(&s.eta);
        }
    }

    fn finish<G: Guidance>(self, stop: StopReason, s: State, guidance: &G) -> MissionResult {
        MissionResult {
            stop,
            final_state: s,
            outcomes: guidance.outcomes().to_vec(),
            log: self.log,
            clearance: self.clearance,
            path_length: self.path_length,
            thrust_variation: self.variation,
            nav: self.nav.map(Onboard::into_trace),
        }
    }
}

fn pos(s: &State) -> [f64; 3] {
    [s.eta[0], s.eta[1], s.eta[2]]
}
