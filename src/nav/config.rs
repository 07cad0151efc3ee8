//! The `[nav]` configuration: sensor noises and rates, process noise, the initial covariance
//! `P0` and the adaptive estimation of `R`.
//!
//! Every field has a default (`#[serde(default)]`), so a scenario's `[nav]` table only lists
//! what it changes; unknown fields are rejected. The thesis gives no noise figures (it says
//! only "GPS-like measurements and heading measurement with high covariances", Sec 6.1); each
//! default below states how it was chosen. Angles in the file are in degrees where the field
//! name says so (`_deg`); [`NavConfig`]'s accessors return SI units and radians.
//!
//! ```toml
//! [nav]
//! position = { std_m = 1.5, rate_hz = 1.0 }
//! heading  = { std_deg = 2.0, rate_hz = 10.0 }
//! adaptive = { enabled = true, window_s = 10.0 }
//! ```

use super::model::{NavModel, N_INPUTS};
use crate::input::{InputError, Validate};
use serde::{Deserialize, Serialize};

/// A measuring sensor: noise standard deviation and sampling rate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinearSensor {
    /// Standard deviation of the measurement noise, per axis (m).
    pub std_m: f64,
    /// Sampling rate (Hz).
    pub rate_hz: f64,
}

/// The compass heading measurement.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HeadingSensor {
    /// Standard deviation of the heading noise (deg).
    pub std_deg: f64,
    /// Sampling rate (Hz).
    pub rate_hz: f64,
}

/// The DVL, which supplies the body speeds used as inputs of the prediction (Eq 6.5).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Dvl {
    /// Standard deviation of each body speed `u`, `v`, `w` (m/s), per prediction step.
    pub std_mps: f64,
}

/// The compass/IMU inputs of the prediction (Eq 6.5): body rates and attitude.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Imu {
    /// Standard deviation of each body rate `q`, `r` (deg/s), per prediction step.
    pub rate_std_deg_s: f64,
    /// Standard deviation of each attitude angle `phi`, `theta` (deg), per prediction step.
    pub attitude_std_deg: f64,
}

/// Model (process) noise beyond the input noise: random walks of the position and heading.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Process {
    /// Horizontal position random-walk intensity `q_h` (m/sqrt(s)); adds `q_h^2 dt` to the
    /// variances of `x` and `y` per step.
    pub horizontal_m_per_sqrt_s: f64,
    /// Depth random-walk intensity `q_z` (m/sqrt(s)); adds `q_z^2 dt` to the variance of `z`.
    pub vertical_m_per_sqrt_s: f64,
    /// Heading random-walk intensity `q_psi` (deg/sqrt(s)); adds `q_psi^2 dt`.
    pub heading_deg_per_sqrt_s: f64,
}

/// The initial covariance `P0 = diag(s_p^2, s_p^2, s_p^2, s_psi^2)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Initial {
    /// Standard deviation of each initial position coordinate (m).
    pub position_std_m: f64,
    /// Standard deviation of the initial heading (deg).
    pub heading_std_deg: f64,
}

/// Innovation-based adaptive estimation of each sensor's `R` (see [`crate::nav::ekf`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Adaptive {
    /// Estimate `R` from the innovations (true) or keep the configured `R` (plain EKF).
    pub enabled: bool,
    /// Length of the innovation window (s); each sensor keeps its last
    /// `ceil(window_s * rate_hz)` innovations.
    pub window_s: f64,
    /// Floor of the estimate as a fraction of the configured `R` (in the metric of the
    /// configured `R`: every eigenvalue of `R0^-1/2 R R0^-1/2` is at least `floor`).
    pub floor: f64,
}

/// The navigation configuration, a scenario's `[nav]` table.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NavConfig {
    /// The prediction model: `"full"` (default) or `"eq61"` (Eq 6.1 as printed).
    pub model: NavModel,
    /// Horizontal position `(x, y)` from the surface vessel's GPS and sonar.
    pub position: LinearSensor,
    /// Depth `z` from the pressure sensor.
    pub depth: LinearSensor,
    /// Heading `psi` from the magnetic compass.
    pub heading: HeadingSensor,
    /// DVL inputs `u`, `v`, `w`.
    pub dvl: Dvl,
    /// Compass/IMU inputs `q`, `r`, `phi`, `theta`.
    pub imu: Imu,
    /// Model noise.
    pub process: Process,
    /// Initial covariance.
    pub initial: Initial,
    /// Adaptive `R`.
    pub adaptive: Adaptive,
    /// The model-aided speed observer that feeds the autopilots.
    pub velocity: super::velocity::VelocityObserverConfig,
}

impl Default for Dvl {
    /// 0.02 m/s: a small-ROV DVL (e.g. Water Linked A50 class, specified to about 1% of the
    /// speed plus a few mm/s) at the vehicle's 0.5-1.3 m/s, rounded up.
    fn default() -> Self {
        Self { std_mps: 0.02 }
    }
}

impl Default for Imu {
    /// 0.5 deg/s and 0.5 deg: a MEMS AHRS of the class a mini ROV carries (its gyro noise
    /// density is far lower; 0.5 deg/s per 10 Hz sample is a conservative round figure, and
    /// 0.5 deg is the usual roll/pitch accuracy).
    fn default() -> Self {
        Self {
            rate_std_deg_s: 0.5,
            attitude_std_deg: 0.5,
        }
    }
}

impl Default for Process {
    /// 0.01 m/sqrt(s) horizontal, 0.002 m/sqrt(s) vertical and 0.1 deg/sqrt(s): what is left
    /// of the model error with the full kinematics (forward-Euler discretization, inputs held
    /// over a 0.1 s step while the thrusters change the speeds). Chosen from a sweep of the
    /// 50-run NEES Monte Carlo of both thesis simulations (`docs/navigation.md`): with zero
    /// process noise the `x` error is 15% over its variance, with 0.03 m/sqrt(s) the filter is
    /// 10-30% conservative. With the Eq 6.1 model (no sway) no value makes it consistent.
    fn default() -> Self {
        Self {
            horizontal_m_per_sqrt_s: 0.01,
            vertical_m_per_sqrt_s: 0.002,
            heading_deg_per_sqrt_s: 0.1,
        }
    }
}

impl Default for Initial {
    /// 5 m and 60 deg: the thesis' worst initial estimate, `[5, 5, 5, 1]` against a start at
    /// the origin (Figs 6.4, 6.8), is about one standard deviation away.
    fn default() -> Self {
        Self {
            position_std_m: 5.0,
            heading_std_deg: 60.0,
        }
    }
}

impl Default for Adaptive {
    /// Off (the plain EKF of the thesis); when on, a 10 s window (10 position fixes at 1 Hz,
    /// 100 depth and heading samples at 10 Hz) and a floor at the configured `R`: a sensor is
    /// never trusted more than its specification, only less.
    fn default() -> Self {
        Self {
            enabled: false,
            window_s: 10.0,
            floor: 1.0,
        }
    }
}

impl Default for NavConfig {
    /// Position 1.5 m at 1 Hz: civilian GPS on the surface vessel (about 1.5 m per axis)
    /// combined with a sonar fix of the ROV relative to it (about 1% of a few tens of metres of
    /// slant range), at the 1 Hz typical of acoustic positioning. Depth 0.05 m at 10 Hz: a
    /// 30-bar pressure sensor with a few centimetres of noise after water-density and
    /// atmospheric-pressure uncertainty. Heading 2 deg at 10 Hz: a magnetic compass next to
    /// four thruster motors. Sensor rates divide the default 10 Hz prediction rate.
    fn default() -> Self {
        Self {
            position: LinearSensor {
                std_m: 1.5,
                rate_hz: 1.0,
            },
            depth: LinearSensor {
                std_m: 0.05,
                rate_hz: 10.0,
            },
            heading: HeadingSensor {
                std_deg: 2.0,
                rate_hz: 10.0,
            },
            model: NavModel::Full,
            dvl: Dvl::default(),
            imu: Imu::default(),
            process: Process::default(),
            initial: Initial::default(),
            adaptive: Adaptive::default(),
            velocity: Default::default(),
        }
    }
}

impl NavConfig {
    /// The configuration with adaptive estimation of `R` switched on.
    pub fn adaptive(mut self) -> Self {
        self.adaptive.enabled = true;
        self
    }

    /// Bandwidth (rad/s) of the depth estimate at filter period `period` (s): the steady-state
    /// Kalman gain `K` of the depth channel, a random walk of the DVL's heave noise and the
    /// vertical process noise observed by the pressure sensor, as the rate `-ln(1 - K) / T`
    /// of the sensor's period `T`. Depth-estimate errors slower than this pass to a depth
    /// loop; an autopilot faster than this follows them.
    pub fn depth_bandwidth(&self, period: f64) -> f64 {
        let t = 1.0 / self.depth.rate_hz;
        let q = t * self.process.vertical_m_per_sqrt_s.powi(2)
            + t / period * (period * self.dvl.std_mps).powi(2);
        let r = self.depth.std_m.powi(2);
        let p_prior = 0.5 * (q + (q * q + 4.0 * q * r).sqrt());
        let k = p_prior / (p_prior + r);
        -(1.0 - k).ln() / t
    }

    /// Heading measurement standard deviation (rad).
    pub fn heading_std(&self) -> f64 {
        self.heading.std_deg.to_radians()
    }

    /// Input noise covariance diagonal `Sigma_u` for `[u, v, w, q, r, phi, theta]` (SI, rad);
    /// zero for `v`, `q`, `phi` with the Eq 6.1 model, which does not use them.
    pub fn input_variances(&self) -> [f64; N_INPUTS] {
        let s = self.dvl.std_mps.powi(2);
        let r = self.imu.rate_std_deg_s.to_radians().powi(2);
        let a = self.imu.attitude_std_deg.to_radians().powi(2);
        match self.model {
            NavModel::Full => [s, s, s, r, r, a, a],
            NavModel::Eq61 => [s, 0.0, s, 0.0, r, 0.0, a],
        }
    }

    /// Initial covariance diagonal `[s_p^2, s_p^2, s_p^2, s_psi^2]` (SI, rad).
    pub fn initial_variances(&self) -> [f64; 4] {
        let p = self.initial.position_std_m.powi(2);
        [p, p, p, self.initial.heading_std_deg.to_radians().powi(2)]
    }

    /// Parse a `[nav]` table (the TOML text of the table's body, in memory) and validate it;
    /// errors give the line within `text` and the field within the table.
    pub fn from_toml_str(text: &str) -> Result<Self, InputError> {
        let c: Self = crate::input::parse(text, None)?;
        c.validate()?;
        Ok(c)
    }

    fn rates(&self) -> [(&'static str, f64); 3] {
        [
            ("position", self.position.rate_hz),
            ("depth", self.depth.rate_hz),
            ("heading", self.heading.rate_hz),
        ]
    }
}

impl Validate for NavConfig {
    /// Check every field: noise standard deviations finite and `>= 0` (measurement noise
    /// `> 0`, since `R` must be positive definite), rates finite and `> 0`, `P0` positive,
    /// and, when adaptation is on, a window holding at least 3 samples of every sensor and a
    /// floor in `(0, 1]`. Errors name the field within the table (`depth.rate_hz`).
    fn validate(&self) -> Result<(), InputError> {
        let bad = |field: &str, reason: String| InputError::invalid(field, reason);
        let positive: [(&str, f64); 8] = [
            ("position.std_m", self.position.std_m),
            ("position.rate_hz", self.position.rate_hz),
            ("depth.std_m", self.depth.std_m),
            ("depth.rate_hz", self.depth.rate_hz),
            ("heading.std_deg", self.heading.std_deg),
            ("heading.rate_hz", self.heading.rate_hz),
            ("initial.position_std_m", self.initial.position_std_m),
            ("initial.heading_std_deg", self.initial.heading_std_deg),
        ];
        let non_negative: [(&str, f64); 6] = [
            ("dvl.std_mps", self.dvl.std_mps),
            ("imu.rate_std_deg_s", self.imu.rate_std_deg_s),
            ("imu.attitude_std_deg", self.imu.attitude_std_deg),
            (
                "process.horizontal_m_per_sqrt_s",
                self.process.horizontal_m_per_sqrt_s,
            ),
            (
                "process.vertical_m_per_sqrt_s",
                self.process.vertical_m_per_sqrt_s,
            ),
            (
                "process.heading_deg_per_sqrt_s",
                self.process.heading_deg_per_sqrt_s,
            ),
        ];
        for (f, v) in positive {
            if !v.is_finite() || v <= 0.0 {
                return Err(bad(f, format!("must be a finite number > 0, got {v}")));
            }
        }
        for (f, v) in non_negative {
            if !v.is_finite() || v < 0.0 {
                return Err(bad(f, format!("must be a finite number >= 0, got {v}")));
            }
        }
        self.velocity.validate().map_err(|e| e.within("velocity"))?;
        let a = &self.adaptive;
        if !a.window_s.is_finite() || a.window_s <= 0.0 {
            return Err(bad(
                "adaptive.window_s",
                format!("must be a finite number > 0, got {}", a.window_s),
            ));
        }
        if !a.floor.is_finite() || a.floor <= 0.0 || a.floor > 1.0 {
            return Err(bad(
                "adaptive.floor",
                format!("must be in (0, 1], got {}", a.floor),
            ));
        }
        if a.enabled {
            for (name, rate) in self.rates() {
                let n = window_len(a.window_s, rate);
                if n < 3 {
                    return Err(bad(
                        "adaptive.window_s",
                        format!(
                            "holds {n} sample(s) of the {name} sensor at {rate} Hz; at least 3 needed"
                        ),
                    ));
                }
            }
        }
        Ok(())
    }
}

/// Number of samples a window of `window_s` seconds holds at `rate_hz`.
pub(crate) fn window_len(window_s: f64, rate_hz: f64) -> usize {
    (window_s * rate_hz - 1e-9).ceil().max(1.0) as usize
}
