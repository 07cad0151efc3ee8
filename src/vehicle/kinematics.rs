//! Kinematics: body-to-NED transformations (Eq 2.5-2.10, Appendix A).
//!
//! Appendix A's intermediate product for `T_BE,1` has typos (docs/decisions.md, D3); the final
//! matrix of Eq 2.6 is the standard `R_z(psi) R_y(theta) R_x(phi)` and is what is implemented.

use nalgebra::{Matrix3, Vector3, Vector6};

/// Sines and cosines of the Euler angles, computed once and shared by the kinematics and the
/// restoring forces (the trigonometry is most of the cost of a model evaluation).
#[derive(Debug, Clone, Copy)]
pub struct Trig {
    /// `sin(phi)`, `cos(phi)`.
    pub sf: f64,
    /// `cos(phi)`.
    pub cf: f64,
    /// `sin(theta)`.
    pub st: f64,
    /// `cos(theta)`.
    pub ct: f64,
    /// `sin(psi)`.
    pub sp: f64,
    /// `cos(psi)`.
    pub cp: f64,
}

impl Trig {
    /// The sines and cosines of `eta[3..6]`.
    pub fn of(eta: &Vector6<f64>) -> Self {
        let (sf, cf) = eta[3].sin_cos();
        let (st, ct) = eta[4].sin_cos();
        let (sp, cp) = eta[5].sin_cos();
        Self {
            sf,
            cf,
            st,
            ct,
            sp,
            cp,
        }
    }

    /// `T_BE,1` (Eq 2.6).
    pub fn rotation(&self) -> Matrix3<f64> {
        let Self {
            sf,
            cf,
            st,
            ct,
            sp,
            cp,
        } = *self;
        Matrix3::new(
            cp * ct,
            -sp * cf + cp * st * sf,
            sp * sf + cp * cf * st,
            sp * ct,
            cp * cf + sf * st * sp,
            -cp * sf + st * sp * cf,
            -st,
            ct * sf,
            ct * cf,
        )
    }

    /// `T_BE,2` (Eq 2.8).
    pub fn euler_rate_matrix(&self) -> Matrix3<f64> {
        let Self { sf, cf, st, ct, .. } = *self;
        let tt = st / ct;
        Matrix3::new(1.0, sf * tt, cf * tt, 0.0, cf, -sf, 0.0, sf / ct, cf / ct)
    }

    /// `eta_dot = T_BE(eta) nu` (Eq 2.10).
    pub fn eta_dot(&self, nu: &Vector6<f64>) -> Vector6<f64> {
        let lin = self.rotation() * Vector3::new(nu[0], nu[1], nu[2]);
        let ang = self.euler_rate_matrix() * Vector3::new(nu[3], nu[4], nu[5]);
        Vector6::new(lin[0], lin[1], lin[2], ang[0], ang[1], ang[2])
    }
}

/// Rotation matrix `T_BE,1(eta_2) = R_z(psi) R_y(theta) R_x(phi)`, body to NED (Eq 2.6, A.1).
pub fn rotation(phi: f64, theta: f64, psi: f64) -> Matrix3<f64> {
    Trig::of(&Vector6::new(0.0, 0.0, 0.0, phi, theta, psi)).rotation()
}

/// Euler-angle rate transformation `T_BE,2(eta_2)` (Eq 2.8, A.3); singular at `theta = +-pi/2`.
pub fn euler_rate_matrix(phi: f64, theta: f64) -> Matrix3<f64> {
    Trig::of(&Vector6::new(0.0, 0.0, 0.0, phi, theta, 0.0)).euler_rate_matrix()
}

/// `eta_dot = T_BE(eta) nu` (Eq 2.9-2.10).
pub fn eta_dot(eta: &Vector6<f64>, nu: &Vector6<f64>) -> Vector6<f64> {
    Trig::of(eta).eta_dot(nu)
}

/// Body-fixed current velocity `nu_c = [T_BE,1^T v_c^E; 0]` (Eq 5.34).
pub fn body_current(eta: &Vector6<f64>, current_ned: &Vector3<f64>) -> Vector6<f64> {
    body_current_trig(&Trig::of(eta), current_ned)
}

/// [`body_current`] with precomputed trigonometry.
pub fn body_current_trig(trig: &Trig, current_ned: &Vector3<f64>) -> Vector6<f64> {
    if *current_ned == Vector3::zeros() {
        return Vector6::zeros();
    }
    let c = trig.rotation().transpose() * current_ned;
    Vector6::new(c[0], c[1], c[2], 0.0, 0.0, 0.0)
}

/// Wrap an angle to `(-pi, pi]`.
pub fn wrap_pi(angle: f64) -> f64 {
    use std::f64::consts::PI;
    let y = angle + PI;
    // `rem_euclid` is exact and leaves `y` in `[0, 2 pi)` as it is: skip its `fmod` (the
    // closed loops wrap an angle at every step), with the same bits.
    let r = if (0.0..2.0 * PI).contains(&y) {
        y
    } else {
        y.rem_euclid(2.0 * PI)
    };
    let a = r - PI;
    if a <= -PI {
        a + 2.0 * PI
    } else {
        a
    }
}

/// Skew-symmetric cross-product matrix `S(a)`, with `S(a) b = a x b`.
pub fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a[2], a[1], a[2], 0.0, -a[0], -a[1], a[0], 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_is_orthonormal_with_unit_determinant() {
        let r = rotation(0.3, -0.2, 2.5);
        assert!((r * r.transpose() - Matrix3::identity()).abs().max() < 1e-14);
        assert!((r.determinant() - 1.0).abs() < 1e-14);
    }

    #[test]
    fn wrap_pi_maps_to_half_open_interval() {
        use std::f64::consts::PI;
        assert!((wrap_pi(PI) - PI).abs() < 1e-15);
        assert!((wrap_pi(-PI) - PI).abs() < 1e-15);
        assert!((wrap_pi(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-15);
        assert!((wrap_pi(-7.0) - (-7.0 + 2.0 * PI)).abs() < 1e-12);
    }
}
