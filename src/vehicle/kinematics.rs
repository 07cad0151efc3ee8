//! Kinematics: body-to-NED transformations (Eq 2.5-2.10, Appendix A).
//!
//! Appendix A's intermediate product for `T_BE,1` has typos (DESIGN.md item 3); the final
//! matrix of Eq 2.6 is the standard `R_z(psi) R_y(theta) R_x(phi)` and is what is implemented.

use nalgebra::{Matrix3, Vector3, Vector6};

/// Rotation matrix `T_BE,1(eta_2) = R_z(psi) R_y(theta) R_x(phi)`, body to NED (Eq 2.6, A.1).
pub fn rotation(phi: f64, theta: f64, psi: f64) -> Matrix3<f64> {
    let (sf, cf) = phi.sin_cos();
    let (st, ct) = theta.sin_cos();
    let (sp, cp) = psi.sin_cos();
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

/// Euler-angle rate transformation `T_BE,2(eta_2)` (Eq 2.8, A.3); singular at `theta = +-pi/2`.
pub fn euler_rate_matrix(phi: f64, theta: f64) -> Matrix3<f64> {
    let (sf, cf) = phi.sin_cos();
    let (st, ct) = theta.sin_cos();
    let tt = st / ct;
    Matrix3::new(1.0, sf * tt, cf * tt, 0.0, cf, -sf, 0.0, sf / ct, cf / ct)
}

/// `eta_dot = T_BE(eta) nu` (Eq 2.9-2.10).
pub fn eta_dot(eta: &Vector6<f64>, nu: &Vector6<f64>) -> Vector6<f64> {
    let r = rotation(eta[3], eta[4], eta[5]);
    let t = euler_rate_matrix(eta[3], eta[4]);
    let lin = r * Vector3::new(nu[0], nu[1], nu[2]);
    let ang = t * Vector3::new(nu[3], nu[4], nu[5]);
    Vector6::new(lin[0], lin[1], lin[2], ang[0], ang[1], ang[2])
}

/// Body-fixed current velocity `nu_c = [T_BE,1^T v_c^E; 0]` (Eq 5.34).
pub fn body_current(eta: &Vector6<f64>, current_ned: &Vector3<f64>) -> Vector6<f64> {
    let r = rotation(eta[3], eta[4], eta[5]);
    let c = r.transpose() * current_ned;
    Vector6::new(c[0], c[1], c[2], 0.0, 0.0, 0.0)
}

/// Wrap an angle to `(-pi, pi]`.
pub fn wrap_pi(angle: f64) -> f64 {
    use std::f64::consts::PI;
    let a = (angle + PI).rem_euclid(2.0 * PI) - PI;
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
