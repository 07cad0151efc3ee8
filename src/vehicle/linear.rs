//! The LTI model (Eq 2.45-2.51) at a trim point `(u0, psi0)`.
//!
//! The trim of Sec 2.5.2: `nu0 = [u0 0 0 0 0 0]`, `phi0 = theta0 = 0`, `psi0` constant, with the
//! trim thrust `tau0 = D(nu0) nu0 + C(nu0) nu0` (surge drag at `u0`). Linearizing
//! `M nu_dot + C(nu) nu + D(nu) nu + g(eta) = tau` about it (Eq 2.43) gives
//! `M d(nu)_dot + (C_lin + D_lin) d(nu) + G d(eta) = d(tau)` with
//!
//! * `C_lin = d(C(nu) nu)/d(nu)` at `nu0` (Eq 2.48 is this matrix; computed here from the
//!   skew-symmetric form, which also carries the Munk moment `(Y_vdot - X_udot) u0` that the
//!   printed Eq 2.48 writes as `(m - X_udot) u0` entries),
//! * `D_lin`: either the derivative of the nonlinear damping (`X_u + 2 X_|u|u |u0|`, ...), used
//!   to cross-check against a numerical Jacobian, or the thesis' Case 2 linear fit (Eq 2.49,
//!   [`LtiDamping::Case2`]), which is the LTI model the thesis designs its autopilots on,
//! * `G = dg/d(eta)` at `eta0` (Eq 2.50),
//!
//! and the kinematics `d(eta)_dot = J(eta0) d(nu) + [dJ/d(eta) nu0] d(eta)` (Eq 2.44, 2.51).
//!
//! ## LTI dynamics with exact kinematics (a decision)
//!
//! The 12-state LTI model holds the heading at `psi0`, so it cannot describe a turn of 60 deg
//! (the OCP cases of Tables 5.1-5.3). [`LinearModel`] therefore implements [`super::Plant`] as the
//! linear *velocity* dynamics above, while the simulator integrates the exact kinematics
//! (Eq 2.9). This is what a Simulink model of the LTI block feeding a kinematics block does.

use super::dynamics::{added_mass_coriolis, coriolis, damping_force, restoring};
use super::kinematics::{body_current, eta_dot};

use super::params::VehicleParams;
use super::Plant;
use nalgebra::{Matrix3, Matrix6, SMatrix, Vector3, Vector6};

/// `C(nu) = C_RB(nu) + C_A(nu)` as the nonlinear model builds it.
fn total_coriolis(p: &VehicleParams, nu: &Vector6<f64>) -> Matrix6<f64> {
    coriolis(&p.rigid_body_mass_matrix(), nu) + added_mass_coriolis(p, &p.added_mass_matrix(), nu)
}

/// 12x12 state matrix of Eq 2.46.
pub type Matrix12 = SMatrix<f64, 12, 12>;
/// 12x6 input matrix of Eq 2.46 (input: generalized force `tau`).
pub type Matrix12x6 = SMatrix<f64, 12, 6>;

/// Which damping the linear model uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LtiDamping {
    /// Derivative of the nonlinear model's damping at the trim (for the Jacobian cross-check).
    Linearized,
    /// The thesis' Case 2 linear fit, Tables 3.1-3.3 and Eq 2.49.
    Case2,
}

/// Trim point of Sec 2.5.2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trim {
    /// Surge speed `u0` (m/s).
    pub u0: f64,
    /// Heading `psi0` (rad).
    pub psi0: f64,
}

/// `d(C(nu) nu)/d(nu)` at `nu0` (analytic, Eq 2.48). `C(nu) nu` is bilinear in the velocity
/// that builds the matrix and the velocity it multiplies, so column `k` is
/// `C(e_k) nu0 + C(nu0) e_k`; `c_of` is the Coriolis matrix function (rigid body plus added mass).
pub fn coriolis_jacobian(
    c_of: impl Fn(&Vector6<f64>) -> Matrix6<f64>,
    nu0: &Vector6<f64>,
) -> Matrix6<f64> {
    let c0 = c_of(nu0);
    Matrix6::from_fn(|i, k| {
        let e = Vector6::from_fn(|j, _| if j == k { 1.0 } else { 0.0 });
        (c_of(&e) * nu0)[i] + c0[(i, k)]
    })
}

/// Linear damping matrix `D_lin` at the trim (Eq 2.49 for [`LtiDamping::Case2`]).
pub fn damping_jacobian(p: &VehicleParams, nu0: &Vector6<f64>, which: LtiDamping) -> Matrix6<f64> {
    let d = &p.damping;
    let mut out = Matrix6::zeros();
    for i in 0..6 {
        out[(i, i)] = match which {
            LtiDamping::Linearized => -(d.linear[i] + 2.0 * d.quadratic[i] * nu0[i].abs()),
            LtiDamping::Case2 => -d.lti[i],
        };
    }
    let [y_r, n_v, z_q, m_w] = d.coupling;
    out[(1, 5)] = -y_r;
    out[(5, 1)] = -n_v;
    out[(2, 4)] = -z_q;
    out[(4, 2)] = -m_w;
    out
}

/// Restoring Jacobian `G = dg/d(eta)` at `phi = theta = 0` (Eq 2.50, general `r_G`, `r_B`).
pub fn restoring_jacobian(p: &VehicleParams) -> Matrix6<f64> {
    let w = p.weight();
    let b = p.buoyancy();
    let [xg, yg, zg] = p.r_g;
    let [xb, yb, zb] = p.r_b;
    let mut g = Matrix6::zeros();
    g[(0, 4)] = w - b;
    g[(1, 3)] = -(w - b);
    g[(3, 3)] = zg * w - zb * b;
    g[(4, 4)] = zg * w - zb * b;
    g[(3, 4)] = 0.0;
    g[(4, 3)] = 0.0;
    g[(5, 3)] = -(xg * w - xb * b);
    g[(5, 4)] = -(yg * w - yb * b);
    g
}

/// The linear velocity dynamics about a trim, usable as a [`Plant`].
#[derive(Debug, Clone)]
pub struct LinearModel {
    /// Parameters.
    pub params: VehicleParams,
    /// The trim point.
    pub trim: Trim,
    /// `M`.
    pub mass: Matrix6<f64>,
    /// `M^-1`.
    pub m_inv: Matrix6<f64>,
    /// `C_lin + D_lin`.
    pub cd: Matrix6<f64>,
    /// `G`.
    pub g: Matrix6<f64>,
    /// Trim force `tau0`.
    pub tau0: Vector6<f64>,
    /// `-M^-1 (C_lin + D_lin)`, cached for the hot path.
    a11: Matrix6<f64>,
    /// `-M^-1 G`, cached for the hot path.
    a12: Matrix6<f64>,
}

impl LinearModel {
    /// Linearize at `trim` with the chosen damping.
    pub fn new(params: VehicleParams, trim: Trim, damping: LtiDamping) -> Self {
        let mass = params.mass_matrix();
        let m_inv = mass.try_inverse().expect("validated mass matrix");
        let nu0 = Vector6::new(trim.u0, 0.0, 0.0, 0.0, 0.0, 0.0);
        let cd = coriolis_jacobian(|v| total_coriolis(&params, v), &nu0)
            + damping_jacobian(&params, &nu0, damping);
        let c_nu0 = total_coriolis(&params, &nu0) * nu0;
        let g = restoring_jacobian(&params);
        let tau0 = match damping {
            LtiDamping::Linearized => {
                c_nu0 + damping_force(&params, &nu0) + restoring(&params, &Vector6::zeros())
            }
            LtiDamping::Case2 => c_nu0 + damping_jacobian(&params, &nu0, damping) * nu0,
        };
        Self {
            a11: -(m_inv * cd),
            a12: -(m_inv * g),
            params,
            trim,
            mass,
            m_inv,
            cd,
            g,
            tau0,
        }
    }

    /// The thesis' LTI model (Case 2 damping, Eq 2.45-2.51) at `u0 = 0`, heading 0.
    pub fn thesis(params: VehicleParams) -> Self {
        Self::new(params, Trim { u0: 0.0, psi0: 0.0 }, LtiDamping::Case2)
    }

    /// The 12-state matrices `(A, B)` of Eq 2.46 with state `[d(nu); d(eta)]`.
    pub fn state_space(&self) -> (Matrix12, Matrix12x6) {
        let mut a = Matrix12::zeros();
        a.fixed_view_mut::<6, 6>(0, 0).copy_from(&self.a11);
        a.fixed_view_mut::<6, 6>(0, 6).copy_from(&self.a12);
        // Kinematics (Eq 2.44): d(eta_dot) = J(eta0) d(nu) + d(J(eta) nu0)/d(eta) d(eta). With
        // nu0 = [u0 0 0 0 0 0] and phi0 = theta0 = 0 only the first column of R depends on eta:
        // u0 [c_psi c_theta, s_psi c_theta, -s_theta], whose derivatives are u0 [0, 0, -1] in
        // theta and u0 [-s_psi, c_psi, 0] in psi.
        let (sp, cp) = self.trim.psi0.sin_cos();
        let u0 = self.trim.u0;
        let mut j = Matrix6::zeros();
        j.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&super::kinematics::rotation(0.0, 0.0, self.trim.psi0));
        j.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&Matrix3::identity());
        a.fixed_view_mut::<6, 6>(6, 0).copy_from(&j);
        a[(8, 10)] = -u0;
        a[(6, 11)] = -u0 * sp;
        a[(7, 11)] = u0 * cp;
        let mut b = Matrix12x6::zeros();
        b.fixed_view_mut::<6, 6>(0, 0).copy_from(&self.m_inv);
        (a, b)
    }
}

impl Plant for LinearModel {
    fn params(&self) -> &VehicleParams {
        &self.params
    }

    fn nu_dot(
        &self,
        eta: &Vector6<f64>,
        nu: &Vector6<f64>,
        tau: &Vector6<f64>,
        current_ned: &Vector3<f64>,
    ) -> Vector6<f64> {
        let nu_r = nu - body_current(eta, current_ned);
        let mut d_nu = nu_r;
        d_nu[0] -= self.trim.u0;
        let d_eta = Vector6::new(0.0, 0.0, 0.0, eta[3], eta[4], 0.0);
        self.a11 * d_nu + self.a12 * d_eta + self.m_inv * (tau - self.tau0)
    }
}

/// Numerical Jacobian of the nonlinear 12-state model `f([nu; eta], tau)` by central
/// differences, for cross-checking [`LinearModel::state_space`].
pub fn numerical_state_space(
    model: &super::NonlinearModel,
    trim: Trim,
    tau0: &Vector6<f64>,
) -> (Matrix12, Matrix12x6) {
    let x0 = {
        let mut x = SMatrix::<f64, 12, 1>::zeros();
        x[0] = trim.u0;
        x[11] = trim.psi0;
        x
    };
    let f = |x: &SMatrix<f64, 12, 1>, tau: &Vector6<f64>| -> SMatrix<f64, 12, 1> {
        let nu = Vector6::from_fn(|i, _| x[i]);
        let eta = Vector6::from_fn(|i, _| x[6 + i]);
        let nd = model.nu_dot(&eta, &nu, tau, &Vector3::zeros());
        let ed = eta_dot(&eta, &nu);
        SMatrix::<f64, 12, 1>::from_fn(|i, _| if i < 6 { nd[i] } else { ed[i - 6] })
    };
    let h = 1e-7;
    let mut a = Matrix12::zeros();
    for k in 0..12 {
        let mut xp = x0;
        xp[k] += h;
        let mut xm = x0;
        xm[k] -= h;
        a.set_column(k, &((f(&xp, tau0) - f(&xm, tau0)) / (2.0 * h)));
    }
    let mut b = Matrix12x6::zeros();
    for k in 0..6 {
        let mut tp = *tau0;
        tp[k] += h;
        let mut tm = *tau0;
        tm[k] -= h;
        b.set_column(k, &((f(&x0, &tp) - f(&x0, &tm)) / (2.0 * h)));
    }
    (a, b)
}
