//! The navigation model: Eq 6.1, its discrete form Eq 6.5 with `dt`, and the Jacobians (Eq 6.4).
//!
//! The state is `x = [x, y, z, psi]` (NED position in metres, heading in radians). Eq 6.1
//! neglects roll `phi` and sway `v`:
//!
//! ```text
//! x_dot   =  u cos(psi) cos(theta) + w cos(psi) sin(theta)
//! y_dot   =  u sin(psi) cos(theta) + w sin(psi) sin(theta)
//! z_dot   = -u sin(theta)          + w cos(theta)                          (Eq 6.1)
//! psi_dot =  r / cos(theta)
//! ```
//!
//! **The full kinematics.** On the 6-DOF plant of this crate neither neglect holds (measured,
//! `docs/navigation.md`): in T1/T2 differential turns the vehicle side-slips at
//! `v = -0.15..-0.19 m/s` (about 20% of `u`), and with heave it rolls to 0.2-0.3 rad (the
//! metacentric height is 1.5 cm). A DVL measures `v` and an AHRS measures roll and the pitch
//! rate as well, so the model used by default is the exact translational kinematics and yaw
//! row of Eq 2.9 restricted to the four states, with `phi`, `theta`, `q`, `r` as inputs:
//!
//! ```text
//! [x_dot, y_dot, z_dot]' = R_z(psi) b,  b = R_y(theta) R_x(phi) [u, v, w]'      (Eq 2.6, 2.9)
//! psi_dot = (q sin(phi) + r cos(phi)) / cos(theta)                              (Eq 2.8)
//! ```
//!
//! With `v = q = phi = 0` it is Eq 6.1 exactly ([`NavModel::Eq61`] zeroes them).
//!
//! **Discrete form (Eq 6.5, docs/decisions.md, D10).** The thesis prints
//! `x_k = x_{k-1} + u_{k-1} cos(psi_{k-1}) ...`, which has lost the time step. Restored, it is the
//! forward-Euler step `x_k = x_{k-1} + dt * f_c(x_{k-1}, u_{k-1})` of Eq 6.1, see [`predict`].

use crate::vehicle::kinematics::wrap_pi;
use nalgebra::{Matrix4, SMatrix, Vector3, Vector4};
use serde::{Deserialize, Serialize};

/// The filter state `[x, y, z, psi]`.
pub type StateVector = Vector4<f64>;

/// Number of inputs, `[u, v, w, q, r, phi, theta]`.
pub const N_INPUTS: usize = 7;

/// Jacobian of the discrete model with respect to the inputs `[u, v, w, q, r, phi, theta]`.
pub type InputJacobian = SMatrix<f64, 4, N_INPUTS>;

/// Which kinematics the filter predicts with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NavModel {
    /// Eq 6.1 as printed: sway `v`, roll `phi` and pitch rate `q` taken as zero.
    Eq61,
    /// Eq 6.1 completed with the DVL's sway and the AHRS's roll and pitch rate (module docs).
    #[default]
    Full,
}

/// The sensor-measured inputs of the prediction (Eq 6.5): body speeds from the DVL, body rates
/// and attitude from the compass/IMU.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Inputs {
    /// Surge speed `u` (m/s), DVL.
    pub u: f64,
    /// Sway speed `v` (m/s), DVL; not in Eq 6.1.
    pub v: f64,
    /// Heave speed `w` (m/s), DVL.
    pub w: f64,
    /// Pitch rate `q` (rad/s), IMU; not in Eq 6.1.
    pub q: f64,
    /// Yaw rate `r` (rad/s), compass/IMU.
    pub r: f64,
    /// Roll `phi` (rad), IMU; not in Eq 6.1.
    pub phi: f64,
    /// Pitch `theta` (rad), compass/IMU.
    pub theta: f64,
}

impl Inputs {
    /// The inputs as the vector `[u, v, w, q, r, phi, theta]`.
    pub fn as_array(&self) -> [f64; N_INPUTS] {
        [self.u, self.v, self.w, self.q, self.r, self.phi, self.theta]
    }

    /// Inputs from the vector `[u, v, w, q, r, phi, theta]`.
    pub fn from_array(a: [f64; N_INPUTS]) -> Self {
        Self {
            u: a[0],
            v: a[1],
            w: a[2],
            q: a[3],
            r: a[4],
            phi: a[5],
            theta: a[6],
        }
    }

    /// The inputs Eq 6.1 uses: `v`, `q`, `phi` set to zero.
    pub fn eq61(&self) -> Self {
        Self {
            v: 0.0,
            q: 0.0,
            phi: 0.0,
            ..*self
        }
    }

    /// True when every input is finite.
    pub fn is_finite(&self) -> bool {
        self.as_array().iter().all(|v| v.is_finite())
    }
}

/// `b = R_y(theta) R_x(phi) [u, v, w]'`: the velocity in the heading-aligned level frame.
fn level_velocity(i: &Inputs) -> Vector3<f64> {
    let (sf, cf) = i.phi.sin_cos();
    let (st, ct) = i.theta.sin_cos();
    let w1 = sf * i.v + cf * i.w;
    Vector3::new(ct * i.u + st * w1, cf * i.v - sf * i.w, -st * i.u + ct * w1)
}

/// Continuous-time model `x_dot = f_c(x, inputs)`: Eq 6.1 when `v = q = phi = 0`, the full
/// kinematics (module docs) otherwise.
pub fn rates(x: &StateVector, i: &Inputs) -> StateVector {
    let (sp, cp) = x[3].sin_cos();
    let (sf, cf) = i.phi.sin_cos();
    let b = level_velocity(i);
    Vector4::new(
        cp * b[0] - sp * b[1],
        sp * b[0] + cp * b[1],
        b[2],
        (i.q * sf + i.r * cf) / i.theta.cos(),
    )
}

/// Discrete model `x_k = f(x_{k-1}, inputs_{k-1})`, Eq 6.5 with the time step restored:
/// `x_k = x_{k-1} + dt * f_c(x_{k-1}, inputs_{k-1})`; the heading is wrapped to `(-pi, pi]`.
pub fn predict(x: &StateVector, i: &Inputs, dt: f64) -> StateVector {
    let mut n = x + rates(x, i) * dt;
    n[3] = wrap_pi(n[3]);
    n
}

/// State Jacobian `F = df/dx` of Eq 6.5 (Eq 6.4): the identity plus `dt` times the heading
/// column `d(x_dot, y_dot)/d psi = [-sin(psi) b0 - cos(psi) b1, cos(psi) b0 - sin(psi) b1]`.
pub fn state_jacobian(x: &StateVector, i: &Inputs, dt: f64) -> Matrix4<f64> {
    let (sp, cp) = x[3].sin_cos();
    let b = level_velocity(i);
    let mut f = Matrix4::identity();
    f[(0, 3)] = dt * (-sp * b[0] - cp * b[1]);
    f[(1, 3)] = dt * (cp * b[0] - sp * b[1]);
    f
}

/// Input Jacobian `G = df/d[u, v, w, q, r, phi, theta]` of Eq 6.5. Input noise `Sigma_u`
/// enters the prediction covariance as `G Sigma_u G'` (see [`crate::nav::ekf`]).
pub fn input_jacobian(x: &StateVector, i: &Inputs, dt: f64) -> InputJacobian {
    let (sp, cp) = x[3].sin_cos();
    let (sf, cf) = i.phi.sin_cos();
    let (st, ct) = i.theta.sin_cos();
    let w1 = sf * i.v + cf * i.w; // (R_x(phi) nu)_z
    let v1 = cf * i.v - sf * i.w; // (R_x(phi) nu)_y
                                  // Columns d b / d input, for [u, v, w, q, r, phi, theta].
    let db: [Vector3<f64>; N_INPUTS] = [
        Vector3::new(ct, 0.0, -st),
        Vector3::new(st * sf, cf, ct * sf),
        Vector3::new(st * cf, -sf, ct * cf),
        Vector3::zeros(),
        Vector3::zeros(),
        Vector3::new(st * v1, -w1, ct * v1),
        Vector3::new(-st * i.u + ct * w1, 0.0, -ct * i.u - st * w1),
    ];
    let yaw_rate = i.q * sf + i.r * cf;
    let dpsi = [
        0.0,
        0.0,
        0.0,
        sf / ct,
        cf / ct,
        (i.q * cf - i.r * sf) / ct,
        yaw_rate * st / (ct * ct),
    ];
    let mut g = InputJacobian::zeros();
    for j in 0..N_INPUTS {
        let d = &db[j];
        g[(0, j)] = cp * d[0] - sp * d[1];
        g[(1, j)] = sp * d[0] + cp * d[1];
        g[(2, j)] = d[2];
        g[(3, j)] = dpsi[j];
    }
    g * dt
}
