//! The OCP's plant: the vehicle that is flown, reduced to the manoeuvre's degrees of freedom,
//! written once over the [`Scalar`] trait so that the same code gives values (`f64`) and exact
//! Jacobians ([`super::dual::Dual`]).
//!
//! # The reduced nonlinear model (the default, [`PlantKind::Nonlinear`])
//!
//! The 6-DOF model of [`crate::vehicle::dynamics`] at `phi = theta = p = q = 0`: the mechanical
//! state is `q = [x, y, z, psi, u, v, w, r]` and
//!
//! - kinematics (Eq 2.9 at zero roll and pitch): `x_dot = u cos psi - v sin psi`,
//!   `y_dot = u sin psi + v cos psi`, `z_dot = w`, `psi_dot = r`;
//! - kinetics (Eq 2.11 with Fossen's current split, Eq 5.33):
//!   `nu_dot = M^-1 (tau - C_RB(nu) nu - C_A(nu_r) nu_r + M_A nu_c_dot - D(nu_r) nu_r - g(0))`,
//!   rows `u, v, w, r` of the full
//!   6-DOF right-hand side with the same mass, added mass, Coriolis (the project's Munk
//!   cancellation included), Case 1 damping and trim, and the current `nu_c = R^T v_c` of a
//!   constant earth-fixed current `v_c`. This is the full model's `nu_dot` at every instant the
//!   vehicle is level, evaluated as [`LevelKinetics`]: a short sum of terms whose coefficients
//!   are read off the 6-DOF model's force functions once ([`super::level`]; a test checks it
//!   against the 6-DOF `nu_dot`, another trajectories against the full simulator).
//!
//! In the yaw plane the heave is held (`w = 0`, `z` constant: the depth autopilot's job) and the
//! vertical thruster idles.
//!
//! # The LTI model ([`PlantKind::Lti`])
//!
//! The thesis' LTI model (Case 2 linear damping, trim `u0 = 0`) restricted to `u, v, w, r`: rows
//! and columns 0, 1, 2, 5 of `-M^-1 (C + D)` and `M^-1`, applied to the velocity relative to the
//! current. It is kept so that Tables 5.1-5.3 can be posed as the thesis posed them.
//!
//! # Thrusters
//!
//! The plant's thrusters are the vehicle's that move it in its space
//! ([`crate::vehicle::thrusters::ThrusterLayout::horizontal`] in the yaw plane: T1..T3 of the
//! DST-R-100-4; all of them in 3D), in the order of the layout; every thrust vector of the OCP
//! has one entry per thruster of [`ReducedModel::thrusters`]. Each thrust follows its command
//! by its first-order lag `T_dot = (T_cmd - T) / tau_T` ([`crate::vehicle::thrusters`]). Over an
//! interval where the command is constant the lag has the exact solution
//! `T(t) = T_cmd + (T0 - T_cmd) e^(-t/tau_T)`, which [`ReducedModel::advance`] uses at every
//! Runge-Kutta stage, so the thrust states are integrated exactly and only `q` is integrated
//! numerically (RK4).
//!
//! The kernels ([`ReducedModel::qdot`], the interval map) take the thrusts as `[S; NT]` and are
//! compiled for each thruster count `NT` (`for_thruster_count`): a four-thruster vehicle runs
//! the code it ran before the layouts were data, with no loop over a runtime count in the
//! inner loops (docs/decisions.md, D71).

use super::dual::{Scalar, Thrust};
use super::level::LevelKinetics;
use crate::control::distribution::{Allocator, Dof};
use crate::vehicle::linear::LinearModel;
use crate::vehicle::thrusters::{ThrusterSet, Thrusts, MAX_THRUSTERS};
use crate::vehicle::VehicleParams;
use nalgebra::Matrix4;
use serde::{Deserialize, Serialize};

/// Number of mechanical states `[x, y, z, psi, u, v, w, r]`.
pub const NQ: usize = 8;

/// Run `$body` with `$nt` a `const usize` equal to the thruster count `$n`: the OCP's kernels
/// are compiled for each count from 1 to [`MAX_THRUSTERS`] (module docs).
macro_rules! for_thruster_count {
    ($n:expr, $nt:ident => $body:expr) => {
        for_thruster_count!(@arms $n, $nt, $body, 1 2 3 4 5 6 7 8)
    };
    (@arms $n:expr, $nt:ident, $body:expr, $($k:literal)*) => {
        match $n {
            $($k => {
                const $nt: usize = $k;
                $body
            })*
            n => panic!("{n} thrusters: the OCP's kernels take 1 to 8"),
        }
    };
}
pub(crate) use for_thruster_count;
const _: () = assert!(
    MAX_THRUSTERS == 8,
    "for_thruster_count has an arm per count"
);

/// Index of each mechanical state in `q`.
pub mod idx {
    /// North (m).
    pub const X: usize = 0;
    /// East (m).
    pub const Y: usize = 1;
    /// Down (m).
    pub const Z: usize = 2;
    /// Heading (rad).
    pub const PSI: usize = 3;
    /// Surge (m/s).
    pub const U: usize = 4;
    /// Sway (m/s).
    pub const V: usize = 5;
    /// Heave (m/s).
    pub const W: usize = 6;
    /// Yaw rate (rad/s).
    pub const R: usize = 7;
}

/// Yaw plane (2n variables) or 3D (3n variables).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Space {
    /// Eq 5.11-5.14: `x, y, u, psi`.
    YawPlane,
    /// Eq 5.22-5.25: `x, y, z, u, psi, w`.
    ThreeD,
}

impl Space {
    /// The mechanical states that move: yaw plane `x, y, psi, u, v, r`; 3D all eight.
    pub fn active_states(self) -> &'static [usize] {
        match self {
            Space::YawPlane => &[idx::X, idx::Y, idx::PSI, idx::U, idx::V, idx::R],
            Space::ThreeD => &[0, 1, 2, 3, 4, 5, 6, 7],
        }
    }

    /// The states the rate `q_dot` depends on nonlinearly (its *rate inputs*): heading, surge,
    /// sway and yaw rate, in 3D also heave. Positions never enter it, and the thrusts enter it
    /// linearly ([`super::sensitivity`]).
    pub fn rate_inputs(self) -> &'static [usize] {
        match self {
            Space::YawPlane => &[idx::PSI, idx::U, idx::V, idx::R],
            Space::ThreeD => &[idx::PSI, idx::U, idx::V, idx::W, idx::R],
        }
    }

    /// The vehicle's thrusters that move it in this space: those that act in the horizontal
    /// plane in the yaw plane (T1..T3 of the DST-R-100-4), all of them in 3D.
    pub fn thrusters(self, params: &VehicleParams) -> ThrusterSet {
        match self {
            Space::YawPlane => params.thrusters.horizontal(),
            Space::ThreeD => *params.thrusters.all(),
        }
    }
}

/// Which model the OCP is posed on (recorded in the database header).
/// Spelled `nonlinear` and `lti` in files, as on the command line (the capitalized names of
/// earlier versions are still read).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PlantKind {
    /// The reduced nonlinear model of the vehicle that is flown (Case 1 drag), the default.
    #[default]
    #[serde(alias = "Nonlinear")]
    Nonlinear,
    /// The thesis' LTI model (Case 2 drag), for Tables 5.1-5.3.
    #[serde(alias = "Lti")]
    Lti,
}

impl PlantKind {
    /// `nonlinear` or `lti`, as on the command line.
    pub fn name(self) -> &'static str {
        match self {
            PlantKind::Nonlinear => "nonlinear",
            PlantKind::Lti => "lti",
        }
    }
}

/// The reduced model (module docs) with its constant matrices.
#[derive(Debug, Clone)]
pub struct ReducedModel {
    /// Which model.
    pub kind: PlantKind,
    /// Yaw plane or 3D.
    pub space: Space,
    /// The thrusters in use (module docs): geometry, limits, lag and power.
    pub thrusters: ThrusterSet,
    /// Constant earth-fixed current `[north, east, down]` (m/s).
    pub current: [f64; 3],
    level: LevelKinetics,
    linear: [f64; 6],
    quadratic: [f64; 6],
    lti_a: Matrix4<f64>,
    lti_b: Matrix4<f64>,
    x_u_lti: f64,
    /// The thrusts of one newton of pure surge force ([`Allocator::unit`]).
    surge_unit: Thrusts,
}

impl ReducedModel {
    /// The reduced `kind` model of `params` in `space` with a constant current (NED, m/s).
    pub fn new(kind: PlantKind, space: Space, params: &VehicleParams, current: [f64; 3]) -> Self {
        let lin = LinearModel::thesis(params.clone());
        let a11 = -(lin.m_inv * lin.cd);
        const DOFS: [usize; 4] = [0, 1, 2, 5];
        let d = &params.damping;
        let thrusters = space.thrusters(params);
        Self {
            kind,
            space,
            thrusters,
            current,
            level: LevelKinetics::new(params, thrusters.columns()),
            linear: d.linear,
            quadratic: d.quadratic,
            lti_a: Matrix4::from_fn(|i, j| a11[(DOFS[i], DOFS[j])]),
            lti_b: Matrix4::from_fn(|i, j| lin.m_inv[(DOFS[i], DOFS[j])]),
            x_u_lti: d.lti[0],
            surge_unit: thrusters.compact(&Allocator::new(&params.thrusters).unit(Dof::Surge)),
        }
    }

    /// Surge drag (N) at speed `u` through still water: `-(X_u u + X_|u|u |u| u)` (Case 1) or
    /// `-X_u u` (Case 2, LTI).
    pub fn surge_drag(&self, u: f64) -> f64 {
        match self.kind {
            PlantKind::Nonlinear => -(self.linear[0] * u + self.quadratic[0] * u.abs() * u),
            PlantKind::Lti => -self.x_u_lti * u,
        }
    }

    /// The thrusts that hold speed `u` in a straight line through still water: the surge drag
    /// as a pure surge force (the forward pair's halves on the DST-R-100-4).
    pub fn surge_trim(&self, u: f64) -> Thrusts {
        let x = self.surge_drag(u);
        self.surge_unit.map(|v| v * x)
    }

    /// The current in body axes at heading psi (`R^T v_c` at zero roll and pitch).
    fn body_current<S: Scalar>(&self, s: S, c: S) -> [S; 3] {
        let [n, e, d] = self.current;
        [c * n + s * e, c * e - s * n, S::cst(d)]
    }

    /// `nu_dot` rows `[u, v, w, r]` of the LTI model.
    fn kinetics_lti<S: Scalar, T: Thrust<S>, const NT: usize>(
        &self,
        v: &[S; 4],
        nu_c: &[S; 3],
        t: &[T; NT],
    ) -> [S; 4] {
        let vr = [v[0] - nu_c[0], v[1] - nu_c[1], v[2] - nu_c[2], v[3]];
        let tau = self.thrusters.tau_of(&t.map(|x| x.scalar()), S::cst(0.0));
        let tr = [tau[0], tau[1], tau[2], tau[5]];
        std::array::from_fn(|i| {
            (0..4).fold(S::cst(0.0), |acc, j| {
                acc + vr[j] * self.lti_a[(i, j)] + tr[j] * self.lti_b[(i, j)]
            })
        })
    }

    /// `q_dot` for mechanical state `q` and actual thrusts `t` (one per thruster of
    /// [`Self::thrusters`]; numbers of the state's type, or [`super::dual::Held`] constants).
    pub fn qdot<S: Scalar, T: Thrust<S>, const NT: usize>(
        &self,
        q: &[S; NQ],
        t: &[T; NT],
    ) -> [S; NQ] {
        let (s, c) = (q[idx::PSI].sin(), q[idx::PSI].cos());
        let (u, v, w, r) = (q[idx::U], q[idx::V], q[idx::W], q[idx::R]);
        let z = S::cst(0.0);
        let nu_c = self.body_current(s, c);
        let [du, dv, dw, dr] = match self.kind {
            PlantKind::Nonlinear => self.level.rates(&[u, v, w, r], &nu_c, t),
            PlantKind::Lti => self.kinetics_lti(&[u, v, w, r], &nu_c, t),
        };
        let three_d = self.space == Space::ThreeD;
        [
            u * c - v * s,
            u * s + v * c,
            if three_d { w } else { z },
            r,
            du,
            dv,
            if three_d { dw } else { z },
            dr,
        ]
    }

    /// Advance `(q, T)` over `duration` seconds with the commands `cmd` held, in `substeps` RK4
    /// steps of `q` with the thrusts at each stage from the lag's exact solution (module docs).
    /// Returns the new `(q, T)`. Panics, in every build, if `t0` or `cmd` does not hold one
    /// value per thruster of the set (values in layout order are narrowed first,
    /// [`ThrusterSet::compact`]): the kernels would otherwise read a prefix of them.
    pub fn advance(
        &self,
        q: &[f64; NQ],
        t0: &Thrusts,
        cmd: &Thrusts,
        duration: f64,
        substeps: usize,
    ) -> ([f64; NQ], Thrusts) {
        let nt = self.thrusters.len();
        assert!(
            t0.len() == nt && cmd.len() == nt,
            "ReducedModel::advance: thrusts of {} and commands of {} values for a plant of {nt} \
             thrusters",
            t0.len(),
            cmd.len()
        );
        for_thruster_count!(self.thrusters.len(), NT => {
            let (q, t) = self.advance_n::<NT>(q, &t0.array(), &cmd.array(), duration, substeps);
            (q, Thrusts::from(t))
        })
    }

    /// [`Self::advance`] for `NT` thrusters.
    pub fn advance_n<const NT: usize>(
        &self,
        q: &[f64; NQ],
        t0: &[f64; NT],
        cmd: &[f64; NT],
        duration: f64,
        substeps: usize,
    ) -> ([f64; NQ], [f64; NT]) {
        let h = duration / substeps as f64;
        let thrust_at = |t: f64| -> [f64; NT] {
            let l = self.thrusters.lag_weights::<NT>(t);
            let mut out = [0.0; NT];
            ThrusterSet::lagged(t0, cmd, &l, &mut out);
            out
        };
        let mut q = *q;
        for k in 0..substeps {
            let ts = k as f64 * h;
            let thrusts = [thrust_at(ts), thrust_at(ts + 0.5 * h), thrust_at(ts + h)];
            q = self.rk4_step(&q, &thrusts, h);
        }
        (q, thrust_at(duration))
    }

    /// One RK4 step of length `h` from `q`, given the actual thrusts at the step's start,
    /// middle and end (from the lag's exact solution): [`Self::advance_n`]'s step, for callers
    /// that know the lag's weights beforehand (the GA's closed loop, a fixed step).
    #[inline]
    pub fn rk4_step<const NT: usize>(
        &self,
        q: &[f64; NQ],
        [ta, tm, tb]: &[[f64; NT]; 3],
        h: f64,
    ) -> [f64; NQ] {
        let k1 = self.qdot(q, ta);
        let k2 = self.qdot(&shifted(q, &k1, 0.5 * h), tm);
        let k3 = self.qdot(&shifted(q, &k2, 0.5 * h), tm);
        let k4 = self.qdot(&shifted(q, &k3, h), tb);
        std::array::from_fn(|i| q[i] + (k1[i] + (k2[i] + k3[i]) * 2.0 + k4[i]) * (h / 6.0))
    }
}

/// `q + a k`.
#[inline(always)]
fn shifted(q: &[f64; NQ], k: &[f64; NQ], a: f64) -> [f64; NQ] {
    std::array::from_fn(|i| q[i] + k[i] * a)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::{Simulator, State};
    use crate::vehicle::NonlinearModel;
    use nalgebra::{Vector3, Vector6};

    /// A manoeuvre with surge, sway, yaw and a large heading change, in a current.
    fn cmd_at(t: f64) -> Thrusts {
        Thrusts::from([
            12.0 + 6.0 * (0.3 * t).sin(),
            10.0 - 5.0 * (0.2 * t).cos(),
            3.0 * (0.1 * t).sin(),
        ])
    }

    #[test]
    fn reduced_nonlinear_model_matches_the_full_simulator() {
        let p = VehicleParams::dst_r100_4();
        let current = [0.1, -0.2, 0.0];
        let dt = 0.05;
        let red = ReducedModel::new(PlantKind::Nonlinear, Space::YawPlane, &p, current);
        let mut full = Simulator::new(NonlinearModel::new(p), dt);
        full.current = Vector3::from(current);
        let mut b = State::at_rest(Vector6::zeros());
        let (mut q, mut t) = ([0.0; NQ], Thrusts::zeros(3));
        let mut worst: f64 = 0.0;
        for k in 0..1200 {
            let cmd = cmd_at(k as f64 * dt);
            (q, t) = red.advance(&q, &t, &cmd, dt, 1);
            full.step(&mut b, &cmd);
            let d = (q[0] - b.eta[0]).hypot(q[1] - b.eta[1]);
            worst = worst.max(d);
        }
        assert!(
            q[idx::PSI].abs() > 1.0,
            "the manoeuvre turns: psi = {}",
            q[3]
        );
        // Dropping roll and pitch (the vehicle's are below 1 deg here) costs centimetres over 60 s.
        assert!(worst < 0.05, "position difference {worst} m over 60 s");
        assert!(
            (q[idx::U] - b.nu[0]).abs() < 0.005,
            "{} vs {}",
            q[4],
            b.nu[0]
        );
        for (i, (a, b)) in t.iter().zip(&b.thrust).take(3).enumerate() {
            assert!((a - b).abs() < 1e-3, "thrust {i}");
        }
    }

    /// Commands in layout order (the DST-R-100-4's four values) on the yaw-plane plant's set
    /// of three are refused in every build, not read as their first three.
    #[test]
    #[should_panic(expected = "commands of 4 values for a plant of 3 thrusters")]
    fn advance_refuses_commands_of_another_length_than_the_plants_set() {
        let p = VehicleParams::dst_r100_4();
        let red = ReducedModel::new(PlantKind::Nonlinear, Space::YawPlane, &p, [0.0; 3]);
        assert_eq!(red.thrusters.len(), 3);
        let layout = red.thrusters.expand(&cmd_at(0.0));
        red.advance(&[0.0; NQ], &Thrusts::zeros(3), &layout, 0.1, 1);
    }

    #[test]
    fn reduced_lti_model_matches_the_full_simulator_on_the_lti_model() {
        let p = VehicleParams::dst_r100_4();
        let dt = 0.02;
        let red = ReducedModel::new(PlantKind::Lti, Space::YawPlane, &p, [0.0; 3]);
        let full = Simulator::new(LinearModel::thesis(p), dt);
        let mut b = State::at_rest(Vector6::zeros());
        let (mut q, mut t) = ([0.0; NQ], Thrusts::zeros(3));
        let mut worst: f64 = 0.0;
        for k in 0..3000 {
            let cmd = cmd_at(k as f64 * dt);
            (q, t) = red.advance(&q, &t, &cmd, dt, 1);
            full.step(&mut b, &cmd);
            worst = worst.max((q[0] - b.eta[0]).hypot(q[1] - b.eta[1]));
        }
        assert!(
            q[idx::PSI].abs() > 0.5,
            "the manoeuvre turns: psi = {}",
            q[idx::PSI]
        );
        assert!(worst < 0.01, "position difference {worst} m");
    }
}
