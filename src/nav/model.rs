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
//! **Sway.** On the 6-DOF plant of this crate the vehicle side-slips in turns: with T1/T2
//! differential thrust it reaches `v = -0.15..-0.19 m/s` at `u = 0.6..0.86 m/s` (measured,
//! `docs/navigation.md`), about 20% of the surge speed, so "v close to zero" (Sec 6.2) does not
//! hold. A DVL measures `v` as well, so the model optionally adds the sway column of the
//! rotation matrix (Eq 2.6 with `phi = 0`): `-v sin(psi)` to `x_dot` and `+v cos(psi)` to
//! `y_dot`. With `v = 0` ([`Inputs::v`], or `nav.dvl.sway = false`) the model is Eq 6.1 exactly.
//!
//! **Discrete form (Eq 6.5, DESIGN.md item 10).** The thesis prints
//! `x_k = x_{k-1} + u_{k-1} cos(psi_{k-1}) ...`, which has lost the time step. Restored, it is the
//! forward-Euler step `x_k = x_{k-1} + dt * f_c(x_{k-1}, u_{k-1})` of Eq 6.1, see [`predict`].

use crate::vehicle::kinematics::wrap_pi;
use nalgebra::{Matrix4, SMatrix, Vector4};

/// The filter state `[x, y, z, psi]`.
pub type StateVector = Vector4<f64>;

/// Jacobian of the discrete model with respect to the five inputs `[u, v, w, r, theta]`.
pub type InputJacobian = SMatrix<f64, 4, 5>;

/// The sensor-measured inputs of the prediction (Eq 6.5): body speeds from the DVL, yaw rate
/// and pitch from the compass/IMU.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Inputs {
    /// Surge speed `u` (m/s), DVL.
    pub u: f64,
    /// Sway speed `v` (m/s), DVL; zero recovers Eq 6.1 (see the module docs).
    pub v: f64,
    /// Heave speed `w` (m/s), DVL.
    pub w: f64,
    /// Yaw rate `r` (rad/s), compass/IMU.
    pub r: f64,
    /// Pitch `theta` (rad), compass/IMU.
    pub theta: f64,
}

impl Inputs {
    /// The inputs as the vector `[u, v, w, r, theta]`.
    pub fn as_array(&self) -> [f64; 5] {
        [self.u, self.v, self.w, self.r, self.theta]
    }

    /// Inputs from the vector `[u, v, w, r, theta]`.
    pub fn from_array(a: [f64; 5]) -> Self {
        Self {
            u: a[0],
            v: a[1],
            w: a[2],
            r: a[3],
            theta: a[4],
        }
    }

    /// True when every input is finite.
    pub fn is_finite(&self) -> bool {
        self.as_array().iter().all(|v| v.is_finite())
    }
}

/// Continuous-time model `x_dot = f_c(x, inputs)`, Eq 6.1 (plus the optional sway terms).
pub fn rates(x: &StateVector, i: &Inputs) -> StateVector {
    let (sp, cp) = x[3].sin_cos();
    let (st, ct) = i.theta.sin_cos();
    let fwd = i.u * ct + i.w * st; // speed along the horizontal projection of the body x axis
    Vector4::new(
        fwd * cp - i.v * sp,
        fwd * sp + i.v * cp,
        -i.u * st + i.w * ct,
        i.r / ct,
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
/// column `d(x_dot, y_dot)/d psi`.
pub fn state_jacobian(x: &StateVector, i: &Inputs, dt: f64) -> Matrix4<f64> {
    let (sp, cp) = x[3].sin_cos();
    let (st, ct) = i.theta.sin_cos();
    let fwd = i.u * ct + i.w * st;
    let mut f = Matrix4::identity();
    f[(0, 3)] = dt * (-fwd * sp - i.v * cp);
    f[(1, 3)] = dt * (fwd * cp - i.v * sp);
    f
}

/// Input Jacobian `G = df/d[u, v, w, r, theta]` of Eq 6.5. Input noise `Sigma_u` enters the
/// prediction covariance as `G Sigma_u G'` (see [`crate::nav::ekf`]).
pub fn input_jacobian(x: &StateVector, i: &Inputs, dt: f64) -> InputJacobian {
    let (sp, cp) = x[3].sin_cos();
    let (st, ct) = i.theta.sin_cos();
    // d(fwd)/d theta = -u sin(theta) + w cos(theta)
    let dfwd = -i.u * st + i.w * ct;
    #[rustfmt::skip]
    let g = InputJacobian::from_row_slice(&[
        ct * cp, -sp, st * cp, 0.0,      dfwd * cp,
        ct * sp,  cp, st * sp, 0.0,      dfwd * sp,
        -st,     0.0, ct,      0.0,      -i.u * ct - i.w * st,
        0.0,     0.0, 0.0,     1.0 / ct, i.r * st / (ct * ct),
    ]);
    g * dt
}
