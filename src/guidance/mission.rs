//! The mission runner: any [`Guidance`] with the [`Autopilot`] on a simulated [`Plant`].
//!
//! Each step of `dt`: the guidance turns the measurement into references, the autopilot into
//! thrust commands, the simulator advances. The measurement is the true state, or with
//! [`NavSetup`] the EKF's estimate (see "Navigation in the loop" below). A run always ends:
//!
//! * [`StopReason::Completed`]: every waypoint reached or missed;
//! * [`StopReason::TimeLimit`]: `t_max` elapsed;
//! * [`StopReason::Stuck`]: the distance to the active waypoint has not dropped by
//!   [`PROGRESS_EPS`] for `stuck_time` seconds (e.g. circling a waypoint it cannot enter);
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
//! With a [`NavSetup`], an [`Ekf`] runs at the filter rate (a whole number of control steps):
//! at every filter tick it predicts over the last tick with the DVL/IMU inputs read at the
//! previous tick (Eq 6.5), then applies the position, depth and heading measurements due
//! ([`SensorSuite`], each at its own rate), then reads the inputs anew. Guidance and
//! autopilots then see, held until the next tick:
//!
//! * `eta = [x_hat, y_hat, z_hat, phi_imu, theta_imu, psi_hat]`: the estimate, with roll and
//!   pitch from the AHRS readings (the filter does not estimate them);
//! * `nu = [u_dvl, v_dvl, w_dvl, 0, q_imu, r_imu]`: the DVL speeds and the gyro rates as read
//!   (the suite has no roll-rate reading; no autopilot uses `p`).
//!
//! The waypoint bookkeeping therefore accepts a waypoint when the *estimate* is inside the
//! circle of acceptance. A filter error (a non-finite reading, a non-positive-definite
//! innovation covariance) leaves the estimate unchanged and is counted in
//! [`NavTrace::errors`]. Collisions and the sonar always use the truth.

use super::{Guidance, GuidanceStep, WaypointOutcome};
use crate::control::{Autopilot, Measurement};
use crate::nav::sensors::SensorSuite;
use crate::nav::{Ekf, NavConfig};
use crate::sim::{Sample, Simulator, State};
use crate::vehicle::Plant;
use crate::world::sonar::{Scan, Sonar};
use crate::world::{Clearance, Obstacle};
use nalgebra::{Vector4, Vector6};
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
    /// The navigation record, when the run used a [`NavSetup`].
    pub nav: Option<NavTrace>,
}

/// One navigation sample, recorded with each [`Record`] of the log.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct NavRecord {
    /// Estimate `[x_hat, y_hat, z_hat, psi_hat]` (m, rad).
    pub estimate: [f64; 4],
    /// Standard deviations `sqrt(diag P)` `[sx, sy, sz, spsi]` (m, rad).
    pub std: [f64; 4],
}

/// The navigation record of a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NavTrace {
    /// One entry per [`MissionResult::log`] record, same index.
    pub records: Vec<NavRecord>,
    /// Filter errors (skipped predictions/updates).
    pub errors: usize,
}

/// The EKF in the loop: configuration, noise seed, initial estimate and filter period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NavSetup {
    /// Sensors and filter.
    pub config: NavConfig,
    /// Sensor noise seed.
    pub seed: u64,
    /// Initial estimate `[x, y, z, psi]`.
    pub x0: Vector4<f64>,
    /// Filter period (s), rounded to a whole number of control steps.
    pub period: f64,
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

/// The EKF with its sensors, and the measurement it currently gives guidance.
struct NavLoop {
    ekf: Ekf,
    sensors: SensorSuite,
    every: usize,
    dt: f64,
    inputs: Option<crate::nav::Inputs>,
    meas: Measurement,
    trace: NavTrace,
}

impl NavLoop {
    fn new(setup: &NavSetup, sim_dt: f64) -> Result<Self, crate::nav::NavError> {
        let every = ((setup.period / sim_dt).round() as usize).max(1);
        Ok(Self {
            ekf: Ekf::new(&setup.config, setup.x0)?,
            sensors: SensorSuite::new(&setup.config, setup.seed)?,
            every,
            dt: every as f64 * sim_dt,
            inputs: None,
            meas: Measurement {
                eta: Vector6::zeros(),
                nu: Vector6::zeros(),
            },
            trace: NavTrace {
                records: Vec::new(),
                errors: 0,
            },
        })
    }

    /// A filter tick at the true state `s`.
    fn tick(&mut self, s: &State) {
        if let Some(i) = &self.inputs {
            if self.ekf.predict(i, self.dt).is_err() {
                self.trace.errors += 1;
            }
        }
        for m in self.sensors.measurements(s.t, &s.eta).iter().flatten() {
            if self.ekf.update(m).is_err() {
                self.trace.errors += 1;
            }
        }
        let i = self.sensors.inputs(&s.eta, &s.nu);
        let x = self.ekf.estimate();
        self.meas = Measurement {
            eta: Vector6::new(x[0], x[1], x[2], i.phi, i.theta, x[3]),
            nu: Vector6::new(i.u, i.v, i.w, 0.0, i.q, i.r),
        };
        self.inputs = Some(i);
    }

    fn record(&mut self) {
        let x = self.ekf.estimate();
        let sd = self.ekf.std_devs();
        self.trace.records.push(NavRecord {
            estimate: [x[0], x[1], x[2], x[3]],
            std: [sd[0], sd[1], sd[2], sd[3]],
        });
    }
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
/// Fails only if `env.nav` holds an invalid [`NavConfig`].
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
}

impl Progress {
    /// Note the guidance step `g` at time `t`; `true` if the distance has not dropped by
    /// [`PROGRESS_EPS`] for `stuck_time` on the same waypoint.
    fn stuck(&mut self, g: &GuidanceStep, t: f64, stuck_time: f64) -> bool {
        if g.active != self.last_active {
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
    nav: Option<NavLoop>,
    scan: Scan,
    clearance: Clearance,
    path_length: f64,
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
            nav: env.nav.as_ref().map(|n| NavLoop::new(n, dt)).transpose()?,
            scan: Scan::default(),
            clearance: Clearance::default(),
            path_length: 0.0,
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
            let stop = if progress.stuck(&g, s.t, self.limits.stuck_time) {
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

    /// What guidance and autopilots see: the truth, or the EKF's (held) measurement.
    fn measure(&mut self, s: &State) -> Measurement {
        match self.nav.as_mut() {
            Some(n) => {
                if self.step % n.every == 0 {
                    n.tick(s);
                }
                n.meas
            }
            None => Measurement {
                eta: s.eta,
                nu: s.nu,
            },
        }
    }

    /// One simulator step with `cmd`; a stop reason if the state diverged or collided.
    fn advance(
        &mut self,
        s: &mut State,
        cmd: &[f64; 4],
        active: Option<usize>,
    ) -> Option<StopReason> {
        let (x0, y0) = (s.eta[0], s.eta[1]);
        self.sim.step(s, cmd);
        self.step += 1;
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
            n.record();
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
            nav: self.nav.map(|n| n.trace),
        }
    }
}

fn pos(s: &State) -> [f64; 3] {
    [s.eta[0], s.eta[1], s.eta[2]]
}
