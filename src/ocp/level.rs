//! The kinetics of the level vehicle (`phi = theta = p = q = 0`) as a short sum of terms whose
//! coefficients are read off the 6-DOF model's own force functions, so that the OCP's plant
//! has no second copy of the physics and costs a fraction of the generic 6-DOF form.
//!
//! At zero roll and pitch only the velocities `v = [u, v, w, r]` move, and Eq 2.11 with
//! Fossen's current split (Eq 5.33) becomes, with `v_r = v - nu_c` the velocity through the water,
//!
//! `v_dot = M4^-1 (tau(T) - C_RB(v) v - C_A(v_r) v_r + M_A nu_c_dot - D(v_r) v_r - g(0))`,
//!
//! where `M4^-1` is the rows `u, v, w, r` of the 6-DOF `M^-1` (all six force rows enter: the
//! mass matrix couples surge with pitch and sway with roll). Each term has a fixed form:
//!
//! - `C(v) v` is a quadratic form in the four velocities (Eq 2.15, 2.22-2.23): its coefficient
//!   on each monomial `v_j v_k` is found by polarization of
//!   [`crate::vehicle::dynamics::coriolis_force`] (and of the added-mass matrix with the Munk
//!   entries cancelled, [`crate::vehicle::dynamics::added_mass_coriolis`]):
//!   `F(e_j)` for `j = k`, `F(e_j + e_k) - F(e_j) - F(e_k)` otherwise. Exact for a quadratic form.
//! - `D(v_r) v_r` (Eq 2.40) is separable by axis, `a_j x + b_j |x| x` along each velocity with
//!   linear couplings into other rows: from [`crate::vehicle::dynamics::damping_force`] at
//!   `x = 1` and `x = 2`, `b_j = (F(2 e_j) - 2 F(e_j)) / 2` and `a_j = F(e_j) - b_j`.
//! - `tau(T)` is linear in the thrusts (Eq 4.12): each thrust's coefficients are the rates of its
//!   allocation column ([`crate::vehicle::thrusters::ThrusterSet::columns`]);
//!   `nu_c_dot = [r nu_c,y, -r nu_c,x, 0]` for a constant earth-fixed current
//!   (`-omega x nu_c` with `omega = [0, 0, r]`); `g(0)` is constant.
//!
//! Every term is then premultiplied by `-M4^-1` (or `M4^-1`) once. Monomials whose coefficients
//! are all zero (for a vehicle symmetric about its centre plane, most of them) are dropped, and
//! dual numbers skip zero coefficients ([`Scalar::SKIP_ZEROS`]). A test
//! checks the rates against [`crate::vehicle::dynamics::NonlinearModel::nu_dot`] at random level
//! states in a current.

use super::dual::{Scalar, Thrust};
use crate::vehicle::dynamics::{added_mass_coriolis, coriolis_force, damping_force, restoring};
use crate::vehicle::thrusters::MAX_THRUSTERS;
use crate::vehicle::VehicleParams;
use nalgebra::Vector6;

/// The 6-DOF indices of the level velocities `[u, v, w, r]`.
const DOFS: [usize; 4] = [0, 1, 2, 5];

/// The monomial pairs `(j, k)`, `j <= k`, of four variables.
fn pairs() -> impl Iterator<Item = (usize, usize)> {
    (0..4).flat_map(|j| (j..4).map(move |k| (j, k)))
}

/// Coefficients on the four rates `[u_dot, v_dot, w_dot, r_dot]`.
type Gains = [f64; 4];

/// The rates `[u_dot, v_dot, w_dot, r_dot]` of the level vehicle: a constant plus terms, each a
/// scalar function of the velocities or thrusts times its `Gains` (module docs).
#[derive(Debug, Clone)]
pub struct LevelKinetics {
    bias: Gains,
    /// `v_j v_k` of the velocities over ground (rigid-body Coriolis), nonzero terms only.
    rigid: Vec<(usize, usize, Gains)>,
    /// `v_r,j v_r,k` of the velocities through the water (added-mass Coriolis), nonzero only.
    added: Vec<(usize, usize, Gains)>,
    /// On `v_r,j` (linear damping and couplings).
    linear: [Gains; 4],
    /// On `|v_r,j| v_r,j` (quadratic damping).
    quadratic: [Gains; 4],
    /// On the thrust `T_i` (zero beyond the thrusters given).
    thrust: [Gains; MAX_THRUSTERS],
    /// On `nu_c_dot = [r nu_c,y, -r nu_c,x]` of a constant current.
    current: [Gains; 2],
}

/// `acc += x c`, skipping zero coefficients where that pays ([`Scalar::SKIP_ZEROS`]).
#[inline(always)]
fn add<S: Scalar, X: Thrust<S>>(acc: &mut [S; 4], x: X, c: &Gains) {
    for (a, ci) in acc.iter_mut().zip(c) {
        if !(S::SKIP_ZEROS && *ci == 0.0) {
            *a = x.add_times(*a, *ci);
        }
    }
}

impl LevelKinetics {
    /// The level kinetics of `params` driven by the thrusters of allocation `columns` (module
    /// docs for how each coefficient is found).
    pub fn new(params: &VehicleParams, columns: &[[f64; 6]]) -> Self {
        let m_rb = params.rigid_body_mass_matrix();
        let m_a = params.added_mass_matrix();
        let m_inv = (m_rb + m_a)
            .try_inverse()
            .expect("validated parameters: M is invertible");
        // The rates of a 6-DOF force vector: rows u, v, w, r of M^-1 f.
        let rates = |f: Vector6<f64>| -> Gains {
            let a = m_inv * f;
            DOFS.map(|d| a[d])
        };
        let unit = |j: usize, s: f64| {
            let mut nu = Vector6::zeros();
            nu[DOFS[j]] = s;
            nu
        };
        let quadratic_form = |f: &dyn Fn(&Vector6<f64>) -> Vector6<f64>| {
            pairs()
                .map(|(j, k)| (j, k, rates(polarize(f, &unit, j, k))))
                .filter(|(_, _, c)| c.iter().any(|v| *v != 0.0))
                .collect()
        };
        let damp = |j: usize, s: f64| -damping_force(params, &unit(j, s));
        // Along each axis: F(x) = a x + b |x| x, so F(2) - 2 F(1) = 2 b.
        let quad = |j: usize| (damp(j, 2.0) - 2.0 * damp(j, 1.0)) / 2.0;
        let mut thrust = [[0.0; 4]; MAX_THRUSTERS];
        for (g, c) in thrust.iter_mut().zip(columns) {
            *g = rates(Vector6::from(*c));
        }
        Self {
            bias: rates(-restoring(params, &Vector6::zeros())),
            rigid: quadratic_form(&|nu| -coriolis_force(&m_rb, nu)),
            added: quadratic_form(&|nu| -(added_mass_coriolis(params, &m_a, nu) * nu)),
            linear: std::array::from_fn(|j| rates(damp(j, 1.0) - quad(j))),
            quadratic: std::array::from_fn(|j| rates(quad(j))),
            thrust,
            current: std::array::from_fn(|j| rates(m_a * unit(j, 1.0))),
        }
    }

    /// The rates `[u_dot, v_dot, w_dot, r_dot]` at velocities over ground `v = [u, v, w, r]`,
    /// body current `nu_c` (m/s) and thrusts `t` (N, one per column given to [`Self::new`]).
    #[inline(always)]
    pub fn rates<S: Scalar, T: Thrust<S>, const NT: usize>(
        &self,
        v: &[S; 4],
        nu_c: &[S; 3],
        t: &[T; NT],
    ) -> [S; 4] {
        let vr = [v[0] - nu_c[0], v[1] - nu_c[1], v[2] - nu_c[2], v[3]];
        let mut acc = self.bias.map(S::cst);
        for (j, k, c) in &self.rigid {
            add(&mut acc, v[*j] * v[*k], c);
        }
        for (j, k, c) in &self.added {
            add(&mut acc, vr[*j] * vr[*k], c);
        }
        for ((x, lin), quad) in vr.iter().zip(&self.linear).zip(&self.quadratic) {
            add(&mut acc, *x, lin);
            add(&mut acc, x.abs() * *x, quad);
        }
        for (ti, c) in t.iter().zip(&self.thrust) {
            add(&mut acc, *ti, c);
        }
        let r = v[3];
        add(&mut acc, r * nu_c[1], &self.current[0]);
        add(&mut acc, -(r * nu_c[0]), &self.current[1]);
        acc
    }
}

/// The coefficient of `x_j x_k` in the quadratic form `f` of the level velocities (`unit(j, 1)`
/// is the unit velocity `j` in 6-DOF form): `f(e_j)` on the diagonal,
/// `f(e_j + e_k) - f(e_j) - f(e_k)` off it.
fn polarize(
    f: &dyn Fn(&Vector6<f64>) -> Vector6<f64>,
    unit: &impl Fn(usize, f64) -> Vector6<f64>,
    j: usize,
    k: usize,
) -> Vector6<f64> {
    let (ej, ek) = (unit(j, 1.0), unit(k, 1.0));
    if j == k {
        f(&ej)
    } else {
        f(&(ej + ek)) - f(&ej) - f(&ek)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vehicle::kinematics::Trig;
    use crate::vehicle::NonlinearModel;
    use nalgebra::Vector3;
    use rand::{Rng, SeedableRng};

    /// The 6-DOF rates at a level state, rows u, v, w, r.
    fn full_rates(
        model: &NonlinearModel,
        psi: f64,
        v: [f64; 4],
        t: [f64; 4],
        current: Vector3<f64>,
    ) -> [f64; 4] {
        let eta = Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, psi);
        let nu = Vector6::new(v[0], v[1], v[2], 0.0, 0.0, v[3]);
        let tau = model.params.thrusters.all().tau(&t);
        let a = model.nu_dot_trig(&Trig::of(&eta), &nu, &tau, &current);
        DOFS.map(|d| a[d])
    }

    fn check(params: VehicleParams) {
        let level = LevelKinetics::new(&params, params.thrusters.all().columns());
        let model = NonlinearModel::new(params);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for _ in 0..200 {
            let psi = rng.random_range(-3.2..3.2);
            let v = [
                rng.random_range(-0.5..1.4),
                rng.random_range(-0.5..0.5),
                rng.random_range(-0.3..0.6),
                rng.random_range(-0.6..0.6),
            ];
            let t: [f64; 4] = std::array::from_fn(|_| rng.random_range(-22.0..22.0));
            let vc = Vector3::new(
                rng.random_range(-0.3..0.3),
                rng.random_range(-0.3..0.3),
                rng.random_range(-0.1..0.1),
            );
            let (s, c) = (psi.sin(), psi.cos());
            let nu_c = [c * vc[0] + s * vc[1], c * vc[1] - s * vc[0], vc[2]];
            let got = level.rates(&v, &nu_c, &t);
            let want = full_rates(&model, psi, v, t, vc);
            for (g, w) in got.iter().zip(want) {
                assert!(
                    (g - w).abs() <= 1e-12 * (1.0 + w.abs()),
                    "{got:?} vs {want:?}"
                );
            }
        }
    }

    #[test]
    fn level_rates_equal_the_six_dof_model_at_level_states() {
        check(VehicleParams::dst_r100_4());
    }

    #[test]
    fn level_rates_equal_the_six_dof_model_with_munk_moments_and_an_offset_centre() {
        let mut p = VehicleParams::dst_r100_4();
        p.added_mass.munk_moments = true;
        p.r_g = [0.01, 0.004, 0.02];
        p.added_mass.z_qdot = 0.8;
        let m = p.rigid_body_mass_matrix() + p.added_mass_matrix();
        let m_inv = m.try_inverse().expect("invertible");
        assert!(m_inv[(0, 4)] != 0.0, "surge couples with pitch");
        check(p);
    }
}
