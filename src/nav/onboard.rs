//! Navigation in the loop: what guidance and autopilots see when they fly on the estimate.
//!
//! [`Onboard`] holds the EKF ([`super::Ekf`]), the simulated sensors ([`super::sensors`]) and the
//! speed observer ([`super::velocity`]), and gives a [`Measurement`] at every control step:
//!
//! * **At each filter tick** (the filter period, a whole number of control steps) the EKF
//!   predicts over the last tick with the DVL/IMU inputs read at the previous tick (Eq 6.5),
//!   applies the position, depth and heading measurements due (each sensor at its own rate),
//!   then the inputs are read anew and the DVL reading corrects the speed observer.
//! * **Between ticks** the estimate is propagated at the control rate: position and heading
//!   from the last EKF estimate by the kinematics of Eq 6.1 (full form, [`super::model::rates`])
//!   with the observer's speeds and the gyro's rates, and the speeds from the observer, which
//!   predicts them from the thrust commands at every control step.
//!
//! So the autopilots see `eta = [x, y, z, phi_imu, theta_imu, psi]` and `nu = [u, v, w, 0,
//! q_imu, r_imu]` with `x, y, z, psi` the propagated estimate and `u, v, w` the observer's (or
//! the DVL readings as read, with the observer off). The suite has no roll-rate reading; no
//! autopilot uses `p`.
//!
//! **Why propagate.** Held for a whole filter period, the estimate is a staircase: every tick it
//! jumps by the distance flown in 0.1 s and by the filter's correction, and the heading loop's
//! derivative term, which differentiates the heading it is given (Sec 4.4.2), answers each step
//! with a spike. Propagated with the gyro, the heading it differentiates moves at the gyro's
//! rate between ticks and jumps only by the EKF's corrections (about 0.001 rad with the default
//! compass), so the derivative term acts on the measured yaw rate, as a heading controller
//! with a rate gyro does. The EKF itself is unchanged (its inputs are the raw readings, its
//! consistency is that of `docs/navigation.md`); the propagation is for the consumers only and
//! restarts from the EKF's estimate at every tick.

use super::sensors::SensorSuite;
use super::velocity::VelocityObserver;
use super::{Ekf, Inputs, NavConfig, NavError};
use crate::control::Measurement;
use crate::vehicle::kinematics::wrap_pi;
use crate::vehicle::VehicleParams;
use nalgebra::{Vector4, Vector6};
use serde::Serialize;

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

/// One navigation sample, recorded with each record of a mission log.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct NavRecord {
    /// EKF estimate `[x_hat, y_hat, z_hat, psi_hat]` (m, rad).
    pub estimate: [f64; 4],
    /// Standard deviations `sqrt(diag P)` `[sx, sy, sz, spsi]` (m, rad).
    pub std: [f64; 4],
    /// Normalized estimation error squared `e' P^-1 e` of the full state (4 degrees of
    /// freedom, heading error wrapped), against the true state.
    pub nees: f64,
}

/// The navigation record of a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NavTrace {
    /// One entry per record of the mission log, same index.
    pub records: Vec<NavRecord>,
    /// Filter errors (skipped predictions/updates).
    pub errors: usize,
}

/// The onboard navigation (see the module docs).
#[derive(Debug, Clone)]
pub struct Onboard {
    ekf: Ekf,
    sensors: SensorSuite,
    speeds: Option<VelocityObserver>,
    every: usize,
    dt: f64,
    inputs: Option<Inputs>,
    held: Measurement,
    drift: Vector4<f64>,
    trace: NavTrace,
}

impl Onboard {
    /// The navigation of `setup` for the vehicle `params` (the speed observer's model) at the
    /// control step `sim_dt` (s).
    pub fn new(setup: &NavSetup, params: &VehicleParams, sim_dt: f64) -> Result<Self, NavError> {
        let every = ((setup.period / sim_dt).round() as usize).max(1);
        let c = &setup.config;
        Ok(Self {
            ekf: Ekf::new(c, setup.x0)?,
            sensors: SensorSuite::new(c, setup.seed)?,
            speeds: c
                .velocity
                .enabled
                .then(|| VelocityObserver::new(params, &c.velocity, c.dvl.std_mps)),
            every,
            dt: every as f64 * sim_dt,
            inputs: None,
            held: Measurement {
                eta: Vector6::zeros(),
                nu: Vector6::zeros(),
            },
            drift: Vector4::zeros(),
            trace: NavTrace {
                records: Vec::new(),
                errors: 0,
            },
        })
    }

    /// `true` if control step `step` is a filter tick.
    pub fn is_tick(&self, step: usize) -> bool {
        step % self.every == 0
    }

    /// A filter tick at time `t` (s) with the true state `eta`, `nu` (module docs).
    pub fn tick(&mut self, t: f64, eta: &Vector6<f64>, nu: &Vector6<f64>) {
        if let Some(i) = &self.inputs {
            if self.ekf.predict(i, self.dt).is_err() {
                self.trace.errors += 1;
            }
        }
        for m in self.sensors.measurements(t, eta).iter().flatten() {
            if self.ekf.update(m).is_err() {
                self.trace.errors += 1;
            }
        }
        let i = self.sensors.inputs(eta, nu);
        if let Some(o) = self.speeds.as_mut() {
            o.update([i.u, i.v, i.w]);
        }
        let x = self.ekf.estimate();
        self.held = Measurement {
            eta: Vector6::new(x[0], x[1], x[2], i.phi, i.theta, x[3]),
            nu: Vector6::new(i.u, i.v, i.w, 0.0, i.q, i.r),
        };
        self.drift = Vector4::zeros();
        self.inputs = Some(i);
    }

    /// What guidance and autopilots see at this control step (module docs).
    pub fn measurement(&self) -> Measurement {
        let mut m = self.held;
        if let Some(o) = &self.speeds {
            let [u, v, w] = o.speeds();
            m.nu[0] = u;
            m.nu[1] = v;
            m.nu[2] = w;
        }
        m.eta[0] += self.drift[0];
        m.eta[1] += self.drift[1];
        m.eta[2] += self.drift[2];
        m.eta[5] = wrap_pi(m.eta[5] + self.drift[3]);
        m
    }

    /// The control step of length `dt` (s) with thrust commands `cmd` (N) has been flown:
    /// propagate the estimate and the speed observer over it.
    pub fn commanded(&mut self, cmd: &[f64], dt: f64) {
        let m = self.measurement();
        let i = Inputs {
            u: m.nu[0],
            v: m.nu[1],
            w: m.nu[2],
            q: m.nu[4],
            r: m.nu[5],
            phi: m.eta[3],
            theta: m.eta[4],
        };
        let x = Vector4::new(m.eta[0], m.eta[1], m.eta[2], m.eta[5]);
        let rate = super::model::rates(&x, &i);
        if rate.iter().all(|v| v.is_finite()) {
            self.drift += rate * dt;
        }
        if let Some(o) = self.speeds.as_mut() {
            let a = super::velocity::Attitude {
                phi: i.phi,
                theta: i.theta,
                psi: m.eta[5],
                q: i.q,
                r: i.r,
            };
            o.predict(cmd, &a, dt);
        }
    }

    /// Record the EKF's estimate, standard deviations and NEES against the true `eta`.
    pub fn record(&mut self, eta: &Vector6<f64>) {
        let x = self.ekf.estimate();
        let sd = self.ekf.std_devs();
        let mut e = Vector4::new(eta[0] - x[0], eta[1] - x[1], eta[2] - x[2], 0.0);
        e[3] = wrap_pi(eta[5] - x[3]);
        let nees = self
            .ekf
            .covariance()
            .cholesky()
            .map_or(f64::NAN, |c| e.dot(&c.solve(&e)));
        self.trace.records.push(NavRecord {
            estimate: [x[0], x[1], x[2], x[3]],
            std: [sd[0], sd[1], sd[2], sd[3]],
            nees,
        });
    }

    /// The navigation record so far.
    pub fn into_trace(self) -> NavTrace {
        self.trace
    }
}
