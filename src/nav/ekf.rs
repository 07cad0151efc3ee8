//! The extended Kalman filter of Sec 6.3 (Eq 6.2-6.5) and its adaptive variant.
//!
//! ## Prediction
//!
//! `x_k|k-1 = f(x_k-1|k-1, u_k-1)` (Eq 6.5 with `dt`, [`model::predict`]) and
//! `P_k|k-1 = F P F' + G Sigma_u G' + Q_m dt` (Eq 6.3), with `F = df/dx` and `G = df/du` the
//! analytic Jacobians of [`model`] evaluated at the previous estimate (Eq 6.4). The inputs
//! `u = [u, v, w, q, r, phi, theta]` are sensor readings, not controls, so their noise
//! `Sigma_u = diag(s_u^2, s_v^2, s_w^2, s_q^2, s_r^2, s_phi^2, s_theta^2)` (white, one draw per
//! prediction step) is propagated through `G`: this is
//! the part of `Q_k` of Eq 6.2 the sensors explain. `Q_m = diag(q_h^2, q_h^2, q_z^2,
//! q_psi^2)` is the remaining model error as random walks (see [`NavConfig`]'s `process`).
//!
//! ## Update
//!
//! Measurements arrive asynchronously, each sensor at its own rate; every measurement is applied
//! on its own, in the order received (sequential updates; the sensors' noises are independent,
//! so this equals one stacked update). For a sensor with `h(x) = H x` (`H` selects `(x, y)`,
//! `z` or `psi`): innovation `nu = z - H x` (wrapped to `(-pi, pi]` for the heading),
//! `S = H P H' + R`, `K = P H' S^-1`, `x += K nu` (heading re-wrapped), and the Joseph form
//! `P = (I - K H) P (I - K H)' + K R K'`, which stays symmetric positive semi-definite for any
//! gain; `P` is re-symmetrized after every step.
//!
//! ## Adaptive R (Sec 6.4's failure under a tenfold noise jump)
//!
//! Innovation-based adaptive estimation (IAE) after Mohamed & Schwarz (1999, J. Geodesy 73,
//! "Adaptive Kalman filtering for INS/GPS"), per sensor: over a window of the last
//! `N = ceil(window_s * rate_hz)` innovations,
//!
//! ```text
//! C_k = (1/N) sum_j nu_j nu_j'          R_k = C_k - (1/N) sum_j H P_j|j-1 H'
//! ```
//!
//! (the windowed average of `H P- H'`, so both terms describe the same samples). The raw
//! estimate is not guaranteed positive definite; it is floored in the metric of the configured
//! `R0`: every eigenvalue of `R0^-1/2 R_k R0^-1/2` is raised to at least `floor` (default 1:
//! `R_k >= R0`, a sensor is never trusted more than specified). Until a window is full the
//! configured `R0` is used. The current innovation is in the window before its own update, so a
//! jump starts to raise `R` at once; the window length sets how fast `R` follows (10 s by
//! default) against how noisy the estimate is (relative standard deviation about
//! `sqrt(2/N)`). Sage-Husa estimation with a forgetting factor was the alternative; the window
//! was preferred because its memory is explicit in seconds and it has no bias-correction
//! weights to tune.
//!
//! The UKF of the thesis' future work is not implemented: with this model the only
//! nonlinearity is the heading rotation of the speed, the heading is measured directly at
//! 10 Hz with degrees of noise, and the EKF's linearization error is far below the noise
//! (the Monte Carlo NEES is in its band, `docs/navigation.md`); a UKF would cost nine sigma
//! points per step for no measurable gain.

use super::config::window_len;
use super::model::{self, Inputs, NavModel, StateVector, N_INPUTS};
use super::{NavConfig, NavError};
use crate::input::{InputError, Validate};
use crate::vehicle::kinematics::wrap_pi;
use nalgebra::{Cholesky, DMatrix, DVector, Matrix4, SMatrix, SVector, Vector4};
use std::collections::VecDeque;

/// A measuring sensor.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Sensor {
    /// Horizontal position `(x, y)` from the surface vessel's GPS and sonar.
    Position,
    /// Depth `z` from the pressure sensor.
    Depth,
    /// Heading `psi` from the compass.
    Heading,
}

impl Sensor {
    /// All sensors, in the order the simulated suite reports them.
    pub const ALL: [Sensor; 3] = [Sensor::Position, Sensor::Depth, Sensor::Heading];

    /// Dimension of the measurement.
    pub fn dim(self) -> usize {
        match self {
            Sensor::Position => 2,
            Sensor::Depth | Sensor::Heading => 1,
        }
    }

    /// The state indices the sensor observes (`h(x) = H x` picks them).
    pub fn indices(self) -> &'static [usize] {
        match self {
            Sensor::Position => &[0, 1],
            Sensor::Depth => &[2],
            Sensor::Heading => &[3],
        }
    }
}

/// One measurement (Eq 6.2, `z_k = h(x_k) + v_k`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Measurement {
    /// NED position `(x, y)` (m).
    Position {
        /// North (m).
        x: f64,
        /// East (m).
        y: f64,
    },
    /// Depth `z` (m, down).
    Depth {
        /// Depth (m).
        z: f64,
    },
    /// Heading `psi` (rad).
    Heading {
        /// Heading (rad).
        psi: f64,
    },
}

impl Measurement {
    /// The sensor that produced the measurement.
    pub fn sensor(&self) -> Sensor {
        match self {
            Measurement::Position { .. } => Sensor::Position,
            Measurement::Depth { .. } => Sensor::Depth,
            Measurement::Heading { .. } => Sensor::Heading,
        }
    }

    /// The measured values as a vector of the sensor's dimension.
    pub fn values(&self) -> DVector<f64> {
        match *self {
            Measurement::Position { x, y } => DVector::from_vec(vec![x, y]),
            Measurement::Depth { z } => DVector::from_vec(vec![z]),
            Measurement::Heading { psi } => DVector::from_vec(vec![psi]),
        }
    }
}

/// Measurement function `h(x)` of `sensor` (Eq 6.2).
pub fn measure(sensor: Sensor, x: &StateVector) -> DVector<f64> {
    DVector::from_iterator(sensor.dim(), sensor.indices().iter().map(|&i| x[i]))
}

/// Measurement Jacobian `H = dh/dx` of `sensor` (Eq 6.4): rows of the identity.
pub fn measurement_jacobian(sensor: Sensor) -> DMatrix<f64> {
    let mut h = DMatrix::zeros(sensor.dim(), 4);
    for (row, &i) in sensor.indices().iter().enumerate() {
        h[(row, i)] = 1.0;
    }
    h
}

/// What one update did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UpdateReport {
    /// The sensor.
    pub sensor: Sensor,
    /// Normalized innovation squared `nu' S^-1 nu` (chi-square with `sensor.dim()` degrees of
    /// freedom for a consistent filter).
    pub nis: f64,
}

/// Per-sensor measurement model, `R` and adaptation window.
#[derive(Debug, Clone)]
struct Channel<const M: usize> {
    sensor: Sensor,
    /// Configured (nominal) standard deviations, `R0 = diag(std^2)`.
    std0: SVector<f64, M>,
    /// The `R` in use.
    r: SMatrix<f64, M, M>,
    /// Window capacity (0: not adaptive).
    cap: usize,
    floor: f64,
    /// `(nu nu', H P- H')` of the last `cap` updates.
    window: VecDeque<(SMatrix<f64, M, M>, SMatrix<f64, M, M>)>,
}

impl<const M: usize> Channel<M> {
    fn new(sensor: Sensor, std: f64, cfg: &NavConfig, rate_hz: f64) -> Self {
        let std0 = SVector::<f64, M>::repeat(std);
        let cap = if cfg.adaptive.enabled {
            window_len(cfg.adaptive.window_s, rate_hz)
        } else {
            0
        };
        Self {
            sensor,
            std0,
            r: SMatrix::from_diagonal(&std0.component_mul(&std0)),
            cap,
            floor: cfg.adaptive.floor,
            window: VecDeque::with_capacity(cap),
        }
    }

    fn r0(&self) -> SMatrix<f64, M, M> {
        SMatrix::from_diagonal(&self.std0.component_mul(&self.std0))
    }

    /// IAE: push `(nu nu', H P- H')`; once the window is full, `R = floor(C - mean(H P- H'))`.
    fn adapt(&mut self, nu: &SVector<f64, M>, hph: &SMatrix<f64, M, M>) {
        if self.cap == 0 {
            return;
        }
        if self.window.len() == self.cap {
            self.window.pop_front();
        }
        self.window.push_back((nu * nu.transpose(), *hph));
        if self.window.len() < self.cap {
            return;
        }
        let n = self.window.len() as f64;
        let mut est = SMatrix::<f64, M, M>::zeros();
        for (c, h) in &self.window {
            est += c - h;
        }
        est /= n;
        // Normalize by R0^-1/2, floor the eigenvalues, scale back.
        let d = self.std0.map(|s| 1.0 / s);
        let a = SMatrix::<f64, M, M>::from_fn(|i, j| est[(i, j)] * d[i] * d[j]);
        let a = floor_eigenvalues(&a, self.floor);
        self.r = SMatrix::from_fn(|i, j| a[(i, j)] * self.std0[i] * self.std0[j]);
    }

    /// Sequential EKF update with this sensor's `z` (Joseph form).
    fn update(
        &mut self,
        x: &mut StateVector,
        p: &mut Matrix4<f64>,
        z: SVector<f64, M>,
        wrap: bool,
    ) -> Result<UpdateReport, NavError> {
        let mut h = SMatrix::<f64, M, 4>::zeros();
        let mut hx = SVector::<f64, M>::zeros();
        for (row, &i) in self.sensor.indices().iter().enumerate() {
            h[(row, i)] = 1.0;
            hx[row] = x[i];
        }
        let mut nu = z - hx;
        if wrap {
            nu = nu.map(wrap_pi);
        }
        let hp = h * *p;
        let hph = sym(&(hp * h.transpose()));
        self.adapt(&nu, &hph);
        let s = sym(&(hph + self.r));
        let chol = Cholesky::new(s).ok_or(NavError::NotPositiveDefinite {
            sensor: self.sensor,
        })?;
        // K' = S^-1 H P (S and P symmetric).
        let k = chol.solve(&hp).transpose();
        let nis = nu.dot(&chol.solve(&nu));
        *x += k * nu;
        x[3] = wrap_pi(x[3]);
        let ikh = Matrix4::identity() - k * h;
        *p = sym(&(ikh * *p * ikh.transpose() + k * self.r * k.transpose()));
        Ok(UpdateReport {
            sensor: self.sensor,
            nis,
        })
    }
}

fn sym<const M: usize>(a: &SMatrix<f64, M, M>) -> SMatrix<f64, M, M> {
    (a + a.transpose()) * 0.5
}

/// Raise every eigenvalue of the symmetric 1x1 or 2x2 matrix `a` to at least `floor`.
fn floor_eigenvalues<const M: usize>(a: &SMatrix<f64, M, M>, floor: f64) -> SMatrix<f64, M, M> {
    let mut out = *a;
    match M {
        1 => out[(0, 0)] = a[(0, 0)].max(floor),
        2 => {
            let (p, q, r) = (a[(0, 0)], 0.5 * (a[(0, 1)] + a[(1, 0)]), a[(1, 1)]);
            let mean = 0.5 * (p + r);
            let rad = (0.25 * (p - r) * (p - r) + q * q).sqrt();
            let (l1, l2) = (mean + rad, mean - rad);
            // Unit eigenvector of l1 (any unit vector when a is a multiple of I).
            let (c, s) = if rad == 0.0 {
                (1.0, 0.0)
            } else {
                let ang = 0.5 * (2.0 * q).atan2(p - r);
                (ang.cos(), ang.sin())
            };
            let (m1, m2) = (l1.max(floor), l2.max(floor));
            out[(0, 0)] = m1 * c * c + m2 * s * s;
            out[(1, 1)] = m1 * s * s + m2 * c * c;
            out[(0, 1)] = (m1 - m2) * c * s;
            out[(1, 0)] = out[(0, 1)];
        }
        _ => unreachable!("sensor dimensions are 1 or 2"),
    }
    out
}

/// The navigation filter: EKF of Eq 6.3 on the model of Eq 6.5, optionally with adaptive `R`.
///
/// Use: [`Ekf::predict`] every time step with the latest inputs, [`Ekf::update`] with every
/// measurement that arrived since, then read [`Ekf::estimate`] and [`Ekf::covariance`].
#[derive(Debug, Clone)]
pub struct Ekf {
    x: StateVector,
    p: Matrix4<f64>,
    sigma_u: SMatrix<f64, N_INPUTS, N_INPUTS>,
    model: NavModel,
    q_rate: Vector4<f64>,
    position: Channel<2>,
    depth: Channel<1>,
    heading: Channel<1>,
}

impl Ekf {
    /// A filter with the configuration `cfg` (validated), initial estimate `x0` and the
    /// configured initial covariance `P0`.
    pub fn new(cfg: &NavConfig, x0: StateVector) -> Result<Self, NavError> {
        let p0 = Matrix4::from_diagonal(&Vector4::from(cfg.initial_variances()));
        Self::with_covariance(cfg, x0, p0)
    }

    /// A filter with an explicit initial covariance `p0` (symmetric positive definite).
    pub fn with_covariance(
        cfg: &NavConfig,
        x0: StateVector,
        p0: Matrix4<f64>,
    ) -> Result<Self, NavError> {
        cfg.validate()?;
        if !x0.iter().all(|v| v.is_finite()) {
            return Err(NavError::NonFinite {
                what: "initial estimate",
            });
        }
        if !p0.iter().all(|v| v.is_finite())
            || (p0 - p0.transpose()).abs().max() > 1e-9 * p0.abs().max()
            || Cholesky::new(p0).is_none()
        {
            return Err(NavError::Invalid(InputError::invalid(
                "P0",
                "must be finite, symmetric and positive definite",
            )));
        }
        let qp = cfg.process.horizontal_m_per_sqrt_s.powi(2);
        let qz = cfg.process.vertical_m_per_sqrt_s.powi(2);
        let qh = cfg.process.heading_deg_per_sqrt_s.to_radians().powi(2);
        let mut x = x0;
        x[3] = wrap_pi(x[3]);
        Ok(Self {
            x,
            p: p0,
            sigma_u: SMatrix::from_diagonal(&SVector::from(cfg.input_variances())),
            model: cfg.model,
            q_rate: Vector4::new(qp, qp, qz, qh),
            position: Channel::new(
                Sensor::Position,
                cfg.position.std_m,
                cfg,
                cfg.position.rate_hz,
            ),
            depth: Channel::new(Sensor::Depth, cfg.depth.std_m, cfg, cfg.depth.rate_hz),
            heading: Channel::new(Sensor::Heading, cfg.heading_std(), cfg, cfg.heading.rate_hz),
        })
    }

    /// Prediction over `dt` seconds with the inputs measured at the start of the step:
    /// `x = f(x, u)` (Eq 6.5) and `P = F P F' + G Sigma_u G' + Q_m dt` (Eq 6.3-6.4).
    /// With the Eq 6.1 model, `v`, `q` and `phi` are ignored.
    pub fn predict(&mut self, inputs: &Inputs, dt: f64) -> Result<(), NavError> {
        if !dt.is_finite() || dt <= 0.0 {
            return Err(NavError::TimeStep { dt });
        }
        if !inputs.is_finite() {
            return Err(NavError::NonFinite { what: "inputs" });
        }
        let i = match self.model {
            NavModel::Full => *inputs,
            NavModel::Eq61 => inputs.eq61(),
        };
        let f = model::state_jacobian(&self.x, &i, dt);
        let g = model::input_jacobian(&self.x, &i, dt);
        self.x = model::predict(&self.x, &i, dt);
        let q = g * self.sigma_u * g.transpose() + Matrix4::from_diagonal(&(self.q_rate * dt));
        self.p = sym(&(f * self.p * f.transpose() + q));
        Ok(())
    }

    /// Sequential update with one measurement (Eq 6.3, Joseph form); with adaptation on, the
    /// sensor's `R` is re-estimated from its innovation window first. On error the state is
    /// unchanged.
    pub fn update(&mut self, m: &Measurement) -> Result<UpdateReport, NavError> {
        match *m {
            Measurement::Position { x, y } => {
                if !(x.is_finite() && y.is_finite()) {
                    return Err(NavError::NonFinite {
                        what: "position measurement",
                    });
                }
                self.position
                    .update(&mut self.x, &mut self.p, SVector::from([x, y]), false)
            }
            Measurement::Depth { z } => {
                if !z.is_finite() {
                    return Err(NavError::NonFinite {
                        what: "depth measurement",
                    });
                }
                self.depth
                    .update(&mut self.x, &mut self.p, SVector::from([z]), false)
            }
            Measurement::Heading { psi } => {
                if !psi.is_finite() {
                    return Err(NavError::NonFinite {
                        what: "heading measurement",
                    });
                }
                self.heading
                    .update(&mut self.x, &mut self.p, SVector::from([psi]), true)
            }
        }
    }

    /// The current estimate `[x, y, z, psi]` (heading in `(-pi, pi]`).
    pub fn estimate(&self) -> &StateVector {
        &self.x
    }

    /// The current error covariance `P`.
    pub fn covariance(&self) -> &Matrix4<f64> {
        &self.p
    }

    /// Standard deviations `sqrt(diag P)`.
    pub fn std_devs(&self) -> Vector4<f64> {
        self.p.diagonal().map(f64::sqrt)
    }

    /// The measurement covariance `R` currently used for `sensor` (the configured one for the
    /// plain EKF, the floored estimate once the adaptive window is full).
    pub fn measurement_covariance(&self, sensor: Sensor) -> DMatrix<f64> {
        match sensor {
            Sensor::Position => DMatrix::from_column_slice(2, 2, self.position.r.as_slice()),
            Sensor::Depth => DMatrix::from_element(1, 1, self.depth.r[(0, 0)]),
            Sensor::Heading => DMatrix::from_element(1, 1, self.heading.r[(0, 0)]),
        }
    }

    /// The configured (nominal) `R0` of `sensor`.
    pub fn nominal_measurement_covariance(&self, sensor: Sensor) -> DMatrix<f64> {
        match sensor {
            Sensor::Position => DMatrix::from_column_slice(2, 2, self.position.r0().as_slice()),
            Sensor::Depth => DMatrix::from_element(1, 1, self.depth.r0()[(0, 0)]),
            Sensor::Heading => DMatrix::from_element(1, 1, self.heading.r0()[(0, 0)]),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix2;

    #[test]
    fn floor_keeps_eigenvectors_and_raises_small_eigenvalues() {
        // Eigenvalues 3 and -1 with eigenvectors (1,1)/sqrt2 and (1,-1)/sqrt2.
        let a = Matrix2::new(1.0, 2.0, 2.0, 1.0);
        let f = floor_eigenvalues(&a, 0.5);
        let e = f.symmetric_eigen();
        let mut ev: Vec<f64> = e.eigenvalues.iter().copied().collect();
        ev.sort_by(f64::total_cmp);
        assert!(
            (ev[0] - 0.5).abs() < 1e-12 && (ev[1] - 3.0).abs() < 1e-12,
            "{ev:?}"
        );
        let v = Vector2::new(1.0, 1.0) / 2f64.sqrt();
        assert!((f * v - v * 3.0).norm() < 1e-12);
        // Already above the floor: unchanged.
        let b = Matrix2::new(4.0, 1.0, 1.0, 3.0);
        assert!((floor_eigenvalues(&b, 1.0) - b).abs().max() < 1e-12);
    }

    use nalgebra::Vector2;
}
