//! The nonlinear 6-DOF dynamics `M nu_dot + C(nu) nu + D(nu) nu + g(eta) = tau` (Eq 2.11),
//! with ocean current by relative velocity (Eq 5.31-5.34).
//!
//! ## Forms used (docs/decisions.md, D3 and D4)
//!
//! The printed `M_RB` (Eq 2.14) and `g(eta)` (Eq 2.33) have typos; we use Fossen's standard
//! forms. Both Coriolis matrices use the skew-symmetric parametrization of Eq 2.15 and
//! Eq 2.22-2.23 (Fossen 2011, Theorem 3.2): for a symmetric mass matrix `M = [M11 M12; M21 M22]`,
//! `C(nu) = [0, -S(M11 nu1 + M12 nu2); -S(M11 nu1 + M12 nu2), -S(M21 nu1 + M22 nu2)]`.
//! Skew symmetry means the Coriolis forces do no work (`nu' C(nu) nu = 0`), which a test checks.
//!
//! ## Munk moments (docs/decisions.md, D13)
//!
//! With the printed added masses (`X_udot = -43.2`, `Y_vdot = -15.8`, Table 3.5) the full
//! `C_A` carries a yaw Munk moment `(X_udot - Y_vdot) u v` that, at 0.7 m/s in a turn, exceeds the
//! 4.2 N m that the forward thrusters can produce: the model vehicle could not turn at cruise
//! speed, against the manoeuvres of Sec 5.2-5.3 and the pool tests of Sec 7.2. As Fossen's
//! PythonVehicleSimulator does for the REMUS 100 ("CA-terms in roll, pitch and yaw can
//! destabilize the model if quadratic rotational damping is missing. These terms are assumed to
//! be zero"), the default cancels the entries (5,0), (5,1), (4,0), (4,2) of `C_A` and their
//! skew partners (0,5), (1,5), (0,4), (2,4), which keeps `C_A` skew-symmetric. We cancel the roll
//! row's (3,1), (3,2) (and (1,3), (2,3)) too: with `Z_wdot - Y_vdot = -27.4 kg` the roll Munk
//! moment `(Y_vdot - Z_wdot) v w` rolled the model 51 deg while diving in a turn (T1 = 18 N,
//! T2 = 10 N, T4 = 22 N), against the passive roll stability of Sec 2.2.2 and Sec 6.2 (the
//! restoring moment is only `W BG = 2.3 N m/rad`); the vehicle's own test
//! `diving_in_a_turn_keeps_roll_small` (tests/vehicle.rs) shows the bound.
//! `added_mass.munk_moments = true` restores the full potential-flow form.
//!
//! With an earth-fixed current `v_c` (constant or slowly varying), the relative velocity is
//! `nu_r = nu - nu_c`, `nu_c = [R^T v_c; 0]`, and Fossen's split is used:
//! `M_RB nu_dot + C_RB(nu) nu + M_A nu_r_dot + C_A(nu_r) nu_r + D(nu_r) nu_r + g(eta) = tau`,
//! where `nu_r_dot = nu_dot - nu_c_dot` and `nu_c_dot = [-S(nu2) nu_c1; 0]` (a constant NED
//! current seen from the rotating body).

use super::kinematics::{body_current_trig, skew, Trig};
use super::params::VehicleParams;
use nalgebra::{Matrix6, Vector3, Vector6};

/// The entries of `C_A` cancelled when Munk moments are off (each with its skew partner).
pub(crate) const MUNK_ENTRIES: [(usize, usize); 12] = [
    (5, 0),
    (0, 5),
    (5, 1),
    (1, 5),
    (4, 0),
    (0, 4),
    (4, 2),
    (2, 4),
    (3, 1),
    (1, 3),
    (3, 2),
    (2, 3),
];

/// Added-mass Coriolis matrix `C_A(nu)` (Eq 2.22-2.23), with the Munk entries cancelled unless
/// `p.added_mass.munk_moments` (see the module docs).
pub fn added_mass_coriolis(
    p: &VehicleParams,
    m_a: &Matrix6<f64>,
    nu: &Vector6<f64>,
) -> Matrix6<f64> {
    let mut c = coriolis(m_a, nu);
    if !p.added_mass.munk_moments {
        for (i, j) in MUNK_ENTRIES {
            c[(i, j)] = 0.0;
        }
    }
    c
}

/// Skew-symmetric Coriolis-centripetal matrix of a symmetric mass matrix (Eq 2.15, 2.22-2.23).
pub fn coriolis(mass: &Matrix6<f64>, nu: &Vector6<f64>) -> Matrix6<f64> {
    let a = mass * nu;
    let s1 = skew(&Vector3::new(a[0], a[1], a[2]));
    let s2 = skew(&Vector3::new(a[3], a[4], a[5]));
    let mut c = Matrix6::zeros();
    c.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-s1));
    c.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-s1));
    c.fixed_view_mut::<3, 3>(3, 3).copy_from(&(-s2));
    c
}

/// `C(nu) nu` without forming the matrix: `[nu2 x a1; nu1 x a1 + nu2 x a2]`, `a = M nu`.
pub fn coriolis_force(mass: &Matrix6<f64>, nu: &Vector6<f64>) -> Vector6<f64> {
    let a = mass * nu;
    let a1 = Vector3::new(a[0], a[1], a[2]);
    let a2 = Vector3::new(a[3], a[4], a[5]);
    let nu1 = Vector3::new(nu[0], nu[1], nu[2]);
    let nu2 = Vector3::new(nu[3], nu[4], nu[5]);
    let f1 = nu2.cross(&a1);
    let f2 = nu1.cross(&a1) + nu2.cross(&a2);
    Vector6::new(f1[0], f1[1], f1[2], f2[0], f2[1], f2[2])
}

/// Damping matrix `D(nu)`, linear plus quadratic with linear coupling (Eq 2.40).
pub fn damping(p: &VehicleParams, nu: &Vector6<f64>) -> Matrix6<f64> {
    let d = &p.damping;
    let mut out = Matrix6::zeros();
    for i in 0..6 {
        out[(i, i)] = -(d.linear[i] + d.quadratic[i] * nu[i].abs());
    }
    let [y_r, n_v, z_q, m_w] = d.coupling;
    out[(1, 5)] = -y_r;
    out[(5, 1)] = -n_v;
    out[(2, 4)] = -z_q;
    out[(4, 2)] = -m_w;
    out
}

/// `D(nu) nu` without forming the matrix (Eq 2.40).
pub fn damping_force(p: &VehicleParams, nu: &Vector6<f64>) -> Vector6<f64> {
    let d = &p.damping;
    let mut f = Vector6::zeros();
    for i in 0..6 {
        f[i] = -(d.linear[i] + d.quadratic[i] * nu[i].abs()) * nu[i];
    }
    let [y_r, n_v, z_q, m_w] = d.coupling;
    f[1] -= y_r * nu[5];
    f[5] -= n_v * nu[1];
    f[2] -= z_q * nu[4];
    f[4] -= m_w * nu[2];
    f
}

/// Restoring forces and moments `g(eta)` (Eq 2.31-2.32; Fossen 2011 Eq 4.6, correcting Eq 2.33).
pub fn restoring(p: &VehicleParams, eta: &Vector6<f64>) -> Vector6<f64> {
    restoring_trig(p, &Trig::of(eta))
}

/// [`restoring`] with precomputed trigonometry.
pub fn restoring_trig(p: &VehicleParams, trig: &Trig) -> Vector6<f64> {
    let w = p.weight();
    let b = p.buoyancy();
    let [xg, yg, zg] = p.r_g;
    let [xb, yb, zb] = p.r_b;
    let Trig { sf, cf, st, ct, .. } = *trig;
    Vector6::new(
        (w - b) * st,
        -(w - b) * ct * sf,
        -(w - b) * ct * cf,
        -(yg * w - yb * b) * ct * cf + (zg * w - zb * b) * ct * sf,
        (zg * w - zb * b) * st + (xg * w - xb * b) * ct * cf,
        -(xg * w - xb * b) * ct * sf - (yg * w - yb * b) * st,
    )
}

/// The nonlinear model with its constant matrices precomputed.
#[derive(Debug, Clone)]
pub struct NonlinearModel {
    /// The parameters it was built from.
    pub params: VehicleParams,
    /// `M_RB`.
    pub m_rb: Matrix6<f64>,
    /// `M_A`.
    pub m_a: Matrix6<f64>,
    /// `M^-1`.
    pub m_inv: Matrix6<f64>,
    /// Skip damping (for conservation tests).
    pub no_damping: bool,
    /// Skip restoring forces (for conservation tests).
    pub no_restoring: bool,
}

impl NonlinearModel {
    /// Build the model; the parameters are assumed validated ([`crate::input::Validate`]).
    pub fn new(params: VehicleParams) -> Self {
        let m_rb = params.rigid_body_mass_matrix();
        let m_a = params.added_mass_matrix();
        let m_inv = (m_rb + m_a)
            .try_inverse()
            .expect("validated parameters have an invertible mass matrix");
        Self {
            params,
            m_rb,
            m_a,
            m_inv,
            no_damping: false,
            no_restoring: false,
        }
    }

    /// Body-frame acceleration `nu_dot` for state `(eta, nu)`, generalized force `tau` and an
    /// earth-fixed current `current_ned` (Eq 2.11 with Fossen's current split, Eq 5.33).
    pub fn nu_dot(
        &self,
        eta: &Vector6<f64>,
        nu: &Vector6<f64>,
        tau: &Vector6<f64>,
        current_ned: &Vector3<f64>,
    ) -> Vector6<f64> {
        self.nu_dot_trig(&Trig::of(eta), nu, tau, current_ned)
    }

    /// [`Self::nu_dot`] with precomputed trigonometry.
    pub fn nu_dot_trig(
        &self,
        trig: &Trig,
        nu: &Vector6<f64>,
        tau: &Vector6<f64>,
        current_ned: &Vector3<f64>,
    ) -> Vector6<f64> {
        let nu_c = body_current_trig(trig, current_ned);
        let nu_r = nu - nu_c;
        // d/dt of a constant NED current seen in the rotating body frame: -omega x v_c.
        let w = Vector3::new(nu[3], nu[4], nu[5]);
        let vc = Vector3::new(nu_c[0], nu_c[1], nu_c[2]);
        let vc_dot = -w.cross(&vc);
        let nu_c_dot = Vector6::new(vc_dot[0], vc_dot[1], vc_dot[2], 0.0, 0.0, 0.0);
        let c_a_nu = if self.params.added_mass.munk_moments {
            coriolis_force(&self.m_a, &nu_r)
        } else {
            added_mass_coriolis(&self.params, &self.m_a, &nu_r) * nu_r
        };
        let mut rhs = tau - coriolis_force(&self.m_rb, nu) - c_a_nu + self.m_a * nu_c_dot;
        if !self.no_damping {
            rhs -= damping_force(&self.params, &nu_r);
        }
        if !self.no_restoring {
            rhs -= restoring_trig(&self.params, trig);
        }
        self.m_inv * rhs
    }

    /// Kinetic energy `0.5 nu' M nu` (J).
    pub fn kinetic_energy(&self, nu: &Vector6<f64>) -> f64 {
        0.5 * nu.dot(&((self.m_rb + self.m_a) * nu))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coriolis_matrices_are_skew_symmetric() {
        let p = VehicleParams::dst_r100_4();
        let nu = Vector6::new(0.7, -0.2, 0.1, 0.05, -0.03, 0.2);
        let (m_rb, m_a) = (p.rigid_body_mass_matrix(), p.added_mass_matrix());
        let c_a = added_mass_coriolis(&p, &m_a, &nu);
        for (m, c) in [(m_rb, coriolis(&m_rb, &nu)), (m_a, coriolis(&m_a, &nu))] {
            assert!((c + c.transpose()).abs().max() < 1e-12);
            assert!((c * nu - coriolis_force(&m, &nu)).abs().max() < 1e-12);
            assert!(nu.dot(&(c * nu)).abs() < 1e-12);
        }
        assert!((c_a + c_a.transpose()).abs().max() < 1e-12);
        assert!(nu.dot(&(c_a * nu)).abs() < 1e-12);
    }

    #[test]
    fn damping_matrix_and_force_agree() {
        let mut p = VehicleParams::dst_r100_4();
        p.damping.coupling = [-0.3, -0.2, 0.1, 0.05].map(|v: f64| -v.abs());
        let nu = Vector6::new(0.7, -0.2, 0.1, 0.05, -0.03, 0.2);
        assert!((damping(&p, &nu) * nu - damping_force(&p, &nu)).abs().max() < 1e-12);
    }

    #[test]
    fn neutral_vehicle_at_rest_is_in_equilibrium() {
        let p = VehicleParams::dst_r100_4();
        assert!(restoring(&p, &Vector6::zeros()).abs().max() < 1e-12);
    }
}
