//! A model-aided observer of the body speeds `u`, `v`, `w` and of the ocean current, for the
//! autopilots.
//!
//! The DVL reads the speeds at the filter rate (10 Hz) with 0.02 m/s of white noise. The
//! speed loops (Sec 4.4.1) act on their measurement with gains of 87-145 N per m/s, so fed the
//! raw readings they turn that noise into 1.7-2.9 N of thrust noise, held for 0.1 s at a time;
//! because the meter charges `|T|^1.5` (Eq 5.9-5.10), noise costs energy whatever its sign.
//!
//! The observer is a Kalman filter on the vehicle's own model. State
//! `x = [u, v, w, c_N, c_E, c_D]`: the body speeds over ground and the earth-fixed current.
//! Prediction at every control step, forward Euler on the translational rows of Eq 2.11 with
//! Fossen's current split (the plant's [`NonlinearModel::nu_dot`]):
//!
//! ```text
//! [u v w]' = rows 1-3 of  M^-1 (tau(T) - C_RB(nu) nu - C_A(nu_r) nu_r - D(nu_r) nu_r - g(eta))
//! c'       = white noise (a slowly varying current)
//! ```
//!
//! with `nu = [u, v, w, 0, q, r]` (the gyro's `q`, `r`; the suite reads no roll rate),
//! `nu_r = nu - nu_c(psi, c)`, the attitude from the AHRS and the EKF's heading, and `tau` the
//! allocation (Eq 4.12) of the *actual* thrusts: the observer runs the thrusters' first-order
//! lag on the commands. The Jacobian is taken by central differences of the model. Each DVL
//! reading is a Kalman update with `H = [I 0]`, `R = sigma_dvl^2 I`, Joseph form.
//!
//! The current is a state because it is what the vehicle's own model does not know: the DVL
//! reads the speed over ground, the drag acts on the speed through the water, so a current
//! shows as a thrust that does not produce the speed the model expects; with it estimated the
//! prediction stays right through turns, in which the body components of a current change by
//! its whole magnitude within seconds.
//!
//! **Bandwidths chosen together.** The speed loops close at `Kp / m_ii`, 1.5 rad/s in surge and
//! 2.5 rad/s in heave. A plain low-pass on the DVL quiet enough to help (a time constant near
//! 1 s) would put its lag inside those loops. The observer has none for what the model
//! explains, since its prediction follows the thrust at once; the DVL only corrects the
//! model's error, at the Kalman bandwidth that [`VelocityObserverConfig`] sets (measured
//! figures in `docs/navigation.md`).

use crate::input::{InputError, Validate};
use crate::vehicle::dynamics::NonlinearModel;
use crate::vehicle::thrusters::{Thrusts, MAX_THRUSTERS};
use crate::vehicle::VehicleParams;
use nalgebra::{Matrix3, SMatrix, SVector, Vector3, Vector6};
use serde::{Deserialize, Serialize};

type V6 = SVector<f64, 6>;
type M6 = SMatrix<f64, 6, 6>;

/// The observer's noise model, `[nav.velocity]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct VelocityObserverConfig {
    /// Feed the autopilots the observer's speeds (true) or the DVL readings as read.
    pub enabled: bool,
    /// Random walk of each speed beyond the model (m/s per sqrt(s)).
    pub speed_m_per_s_sqrt_s: f64,
    /// Random walk of each current component (m/s per sqrt(s)).
    pub current_m_per_s_sqrt_s: f64,
    /// Standard deviation of each current component at the start (m/s).
    pub initial_current_std_mps: f64,
}

impl Default for VelocityObserverConfig {
    /// On. 0.002 m/s/sqrt(s) for the speeds: what the model leaves out is the roll rate (not
    /// read) and the forward-Euler step, a few mm/s^2. 0.001 m/s/sqrt(s) for the current: a
    /// tidal current changes over hours, and 0.01 m/s per 100 s lets the estimate follow it and
    /// absorb slow model errors. 0.3 m/s at the start: the strongest current of the scenarios.
    fn default() -> Self {
        Self {
            enabled: true,
            speed_m_per_s_sqrt_s: 0.002,
            current_m_per_s_sqrt_s: 0.001,
            initial_current_std_mps: 0.3,
        }
    }
}

impl Validate for VelocityObserverConfig {
    /// Check the fields (finite, `>= 0`); the field is relative to the table.
    fn validate(&self) -> Result<(), InputError> {
        for (f, v) in [
            ("speed_m_per_s_sqrt_s", self.speed_m_per_s_sqrt_s),
            ("current_m_per_s_sqrt_s", self.current_m_per_s_sqrt_s),
            ("initial_current_std_mps", self.initial_current_std_mps),
        ] {
            if !v.is_finite() || v < 0.0 {
                let reason = format!("must be a finite number >= 0, got {v}");
                return Err(InputError::invalid(f, reason));
            }
        }
        Ok(())
    }
}

/// The attitude and rates the prediction takes from the other sensors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Attitude {
    /// Roll `phi` (rad), AHRS.
    pub phi: f64,
    /// Pitch `theta` (rad), AHRS.
    pub theta: f64,
    /// Heading `psi` (rad), the navigation estimate.
    pub psi: f64,
    /// Pitch rate `q` (rad/s), gyro.
    pub q: f64,
    /// Yaw rate `r` (rad/s), gyro.
    pub r: f64,
}

/// The observer (see the module docs).
#[derive(Debug, Clone)]
pub struct VelocityObserver {
    model: NonlinearModel,
    q: V6,
    r: f64,
    c0: f64,
    thrust: Thrusts,
    x: V6,
    p: M6,
    started: bool,
}

impl VelocityObserver {
    /// An observer for the vehicle `params` with DVL noise `dvl_std` (m/s).
    pub fn new(params: &VehicleParams, cfg: &VelocityObserverConfig, dvl_std: f64) -> Self {
        let (s, c) = (cfg.speed_m_per_s_sqrt_s, cfg.current_m_per_s_sqrt_s);
        Self {
            model: NonlinearModel::new(params.clone()),
            q: V6::from([s * s, s * s, s * s, c * c, c * c, c * c]),
            r: dvl_std.powi(2).max(1e-12),
            c0: cfg.initial_current_std_mps,
            thrust: Thrusts::zeros(params.thrusters.len().min(MAX_THRUSTERS)),
            x: V6::zeros(),
            p: M6::identity(),
            started: false,
        }
    }

    /// The estimate `[u, v, w]` (m/s).
    pub fn speeds(&self) -> [f64; 3] {
        [self.x[0], self.x[1], self.x[2]]
    }

    /// The current estimate `[c_N, c_E, c_D]` (m/s, NED).
    pub fn current(&self) -> [f64; 3] {
        [self.x[3], self.x[4], self.x[5]]
    }

    /// Standard deviations of `[u, v, w]` (m/s).
    pub fn speed_std(&self) -> [f64; 3] {
        [0, 1, 2].map(|i| self.p[(i, i)].max(0.0).sqrt())
    }

    /// `d/dt [u v w]` at state `x` with the actual thrusts.
    fn accel(&self, x: &V6, a: &Attitude) -> Vector3<f64> {
        let eta = Vector6::new(0.0, 0.0, 0.0, a.phi, a.theta, a.psi);
        let nu = Vector6::new(x[0], x[1], x[2], 0.0, a.q, a.r);
        let tau = self.model.params.thrusters.all().tau(&self.thrust);
        let d = self
            .model
            .nu_dot(&eta, &nu, &tau, &Vector3::new(x[3], x[4], x[5]));
        Vector3::new(d[0], d[1], d[2])
    }

    /// Predict over `dt` (s) with the thrust commands `cmd` (N, one per thruster) of that
    /// interval and the attitude `a`. Non-finite inputs skip the step.
    pub fn predict(&mut self, cmd: &[f64], a: &Attitude, dt: f64) {
        let finite = [a.phi, a.theta, a.psi, a.q, a.r, dt]
            .iter()
            .chain(cmd)
            .all(|v| v.is_finite());
        if !self.started || !finite || dt <= 0.0 {
            return;
        }
        let f0 = self.accel(&self.x, a);
        let mut f = M6::identity();
        for j in 0..6 {
            let h = 1e-4;
            let mut xp = self.x;
            let mut xm = self.x;
            xp[j] += h;
            xm[j] -= h;
            let col = (self.accel(&xp, a) - self.accel(&xm, a)) / (2.0 * h);
            for i in 0..3 {
                f[(i, j)] += dt * col[i];
            }
        }
        for i in 0..3 {
            self.x[i] += dt * f0[i];
        }
        let p = f * self.p * f.transpose() + M6::from_diagonal(&(self.q * dt));
        self.p = (p + p.transpose()) * 0.5;
        self.lag_thrusters(cmd, dt);
    }

    /// The thrusters' first-order response to the commands over `dt`, one explicit Euler
    /// step ([`crate::vehicle::thrusters::ThrusterSet::euler_lag`]).
    fn lag_thrusters(&mut self, cmd: &[f64], dt: f64) {
        let tp = self.model.params.thrusters.all();
        tp.euler_lag(&mut self.thrust, cmd, dt);
    }

    /// Correct with a DVL reading `[u, v, w]` (m/s); the first reading starts the observer at
    /// the reading with no current.
    pub fn update(&mut self, dvl: [f64; 3]) {
        if !dvl.iter().all(|v| v.is_finite()) {
            return;
        }
        if !self.started {
            self.x = V6::from([dvl[0], dvl[1], dvl[2], 0.0, 0.0, 0.0]);
            let c = self.c0 * self.c0;
            self.p = M6::from_diagonal(&V6::from([self.r, self.r, self.r, c, c, c]));
            self.started = true;
            return;
        }
        let h = SMatrix::<f64, 3, 6>::identity();
        let s = h * self.p * h.transpose() + Matrix3::identity() * self.r;
        let Some(s_inv) = s.try_inverse() else {
            return;
        };
        let k = self.p * h.transpose() * s_inv;
        self.x += k * (Vector3::from(dvl) - h * self.x);
        let ikh = M6::identity() - k * h;
        let p = ikh * self.p * ikh.transpose() + k * k.transpose() * self.r;
        self.p = (p + p.transpose()) * 0.5;
    }
}
