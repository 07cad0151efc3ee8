//! Direct multiple shooting of the energy-optimal control problem over piecewise-constant thrust
//! commands (Eq 5.9-5.14, 5.22-5.25 with the thrusts as the decision variables).
//!
//! # Transcription
//!
//! `t_f` is split into `n` intervals of length `h = t_f / n` (`n = ceil(t_f / max_interval)`).
//! The decision variables are the node states `X_k = (q_k, T_k)`, `k = 0..n` (the moving
//! mechanical states of [`Space::active_states`] and the actual thrusts) and the commands `c_k`,
//! `k = 0..n-1`, each held over its interval. The interval map `Phi(X_k, c_k)` integrates the
//! model with the lag solved exactly and RK4 substeps of at most `max_substep` for `q`
//! ([`ReducedModel::advance`]); its Jacobian comes from the same code in dual numbers, so it is
//! exact ([`Transcription::linearize`]; a test compares it with finite differences).
//! The thrust part of `Phi` is linear, `T_{k+1} = a_h T_k + (1 - a_h) c_k` with
//! `a_h = e^(-h / tau_T)` of each thruster, and is imposed exactly.
//!
//! # Energy (Eq 5.9-5.10)
//!
//! `E = int_0^t_f sum_i P_i(T_i) dt` on the actual thrusts, `xi int sum_i |T_i|^1.5 dt` for the
//! thesis' law. Inside interval `k` each thrust is `T_i(t) = a(t) T_{k,i} + (1 - a(t)) c_{k,i}`,
//! linear in the decision variables, so each term `P_i(T_i(t))` (a convex power law) is convex
//! in them. The integral is taken by two-point Gauss-Legendre quadrature per interval
//! ([`GAUSS`]): `E = xi (h/2) sum_k sum_i sum_g e_i(T_i(t_g))` with `e_i = P_i / xi` the effort
//! ([`crate::vehicle::thrusters::ThrusterSet::effort`]; `|T_i|^1.5` for the thesis' law), a sum
//! of convex terms that the subproblems keep exactly as power cones (no linearization of the
//! energy). Mesh convergence (halving `h` changes `E` by less than 0.5 %) is tested.
//!
//! # Constraints
//!
//! - `X_0` is the start state;
//! - Eq 5.13 at every node `k >= 1`: `0 <= u_k <= u_max`, the heading box, in 3D
//!   `0 <= w_k <= w_max`; every command within its thruster's limits;
//! - the terminal state inside [`TerminalBox`], tighter than the acceptance tolerance.

use super::plant::{idx, ReducedModel, Space, NQ};
pub use super::sensitivity::Linearization;
use super::sensitivity::{interval_derivatives, Block};
use crate::vehicle::thrusters::{Thrusts, MAX_THRUSTERS};
use serde::{Deserialize, Serialize};

/// Gauss-Legendre nodes on [0, 1] (two points); each has weight 1/2.
pub const GAUSS: [f64; 2] = [0.211_324_865_405_187_1, 0.788_675_134_594_812_9];

/// How the horizon is cut (serializable; stored in the database header).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShootingSettings {
    /// Longest interval `h` (s).
    pub max_interval: f64,
    /// Fewest intervals: `n = max(ceil(t_f / max_interval), min_intervals)`.
    #[serde(default = "default_min_intervals")]
    pub min_intervals: usize,
    /// Longest RK4 substep inside an interval (s).
    pub max_substep: f64,
}

impl Default for ShootingSettings {
    /// `h <= 2 s` and at least 40 intervals, and RK4 substeps of at most 0.1 s. Measured
    /// (docs/optimal-control.md): halving `h` from there changes the energy by less than 0.5 %.
    /// Long legs converge at 2 s (d = 40 m, 45 deg: 866.3 J at h = 2 s, 867.0 J at 1 s, 866.5 J
    /// at 0.5 s); short ones need the 40 intervals (d = 3 m, 90 deg from rest: 146.3 J at
    /// h = 1 s, 137.0 J at 0.5 s, 134.5 J at 0.25 s, 134.1 J at 0.125 s). The substep: the
    /// quadratic yaw damping makes the yaw rate's eigenvalue
    /// `-(N_r + 2 N_|r|r |r|) / (I_z - N_rdot)` reach -17 /s at r_max (Eq 4.15), and RK4 is
    /// stable only for `h |lambda| < 2.78` (0.25 s substeps diverged in a turn).
    fn default() -> Self {
        Self {
            max_interval: 2.0,
            min_intervals: default_min_intervals(),
            max_substep: 0.1,
        }
    }
}

impl ShootingSettings {
    /// The number of intervals of horizon `t_f`: `n = max(ceil(t_f / max_interval),
    /// min_intervals)`, at least 1.
    pub fn intervals(&self, t_f: f64) -> usize {
        ((t_f / self.max_interval).ceil() as usize).max(self.min_intervals.max(1))
    }
}

fn default_min_intervals() -> usize {
    40
}

/// The terminal constraints: half-widths of the box around the target (tighter than the
/// acceptance tolerance, so a solution is accepted with margin).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TerminalBox {
    /// On each position coordinate (m); the distance is then within `sqrt(2 or 3)` times it.
    pub position: f64,
    /// On the heading (deg).
    pub heading_deg: f64,
    /// On the surge and heave speeds (m/s).
    pub speed: f64,
    /// On the final yaw rate (deg/s), so the heading stays at `psi_f` after `t_f`.
    pub yaw_rate_deg: f64,
}

impl Default for TerminalBox {
    fn default() -> Self {
        Self {
            position: 0.03,
            heading_deg: 0.2,
            speed: 0.01,
            yaw_rate_deg: 0.5,
        }
    }
}

/// One point of the decision space: node states and commands.
#[derive(Debug, Clone, PartialEq)]
pub struct Iterate {
    /// Mechanical node states `q_0..q_n` (all eight entries; inactive ones are constant).
    pub q: Vec<[f64; NQ]>,
    /// Actual thrusts at the nodes `T_0..T_n`, one per thruster of the plant.
    pub t: Vec<Thrusts>,
    /// Commands `c_0..c_{n-1}`.
    pub c: Vec<Thrusts>,
}

/// A box `lo <= q[state] <= hi` on one node.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StateBox {
    /// Index into `q`.
    pub state: usize,
    /// Lower bound.
    pub lo: f64,
    /// Upper bound.
    pub hi: f64,
}

/// The transcribed problem (module docs).
#[derive(Debug, Clone)]
pub struct Transcription {
    /// The plant.
    pub model: ReducedModel,
    /// Number of intervals `n`.
    pub n: usize,
    /// Interval length `h` (s).
    pub h: f64,
    /// RK4 substeps per interval.
    pub substeps: usize,
    /// Start state `q_0`.
    pub q0: [f64; NQ],
    /// Start thrusts `T_0`.
    pub t0: Thrusts,
    /// Boxes on nodes `1..n-1` (Eq 5.13).
    pub path_boxes: Vec<StateBox>,
    /// Boxes on node `n`: Eq 5.13 intersected with the terminal box.
    pub terminal_boxes: Vec<StateBox>,
}

impl Transcription {
    /// Yaw plane or 3D.
    pub fn space(&self) -> Space {
        self.model.space
    }

    /// Number of moving mechanical states.
    pub fn nqa(&self) -> usize {
        self.space().active_states().len()
    }

    /// Number of thrusters in use.
    pub fn nt(&self) -> usize {
        self.model.thrusters.len()
    }

    /// The power scale `xi` of the effort (W; [`crate::vehicle::thrusters::ThrusterSet::xi`]).
    pub fn xi(&self) -> f64 {
        self.model.thrusters.xi()
    }

    /// `a_h = e^(-h / tau_T)` of thruster `i`: the weight of `T_k` in `T_{k+1}`.
    pub fn lag_h(&self, i: usize) -> f64 {
        self.model.thrusters.lag_weight(i, self.h)
    }

    /// The lag weights of thruster `i` at the two Gauss points of an interval.
    pub fn lag_gauss(&self, i: usize) -> [f64; 2] {
        GAUSS.map(|g| self.model.thrusters.lag_weight(i, g * self.h))
    }

    /// The energy `E` (J) of an iterate (module docs).
    pub fn energy(&self, z: &Iterate) -> f64 {
        let th = &self.model.thrusters;
        let lg: [[f64; 2]; MAX_THRUSTERS] = std::array::from_fn(|i| self.lag_gauss(i));
        let mut e = 0.0;
        for (t0, c) in z.t.iter().zip(&z.c) {
            for (i, (ti, ci)) in t0.iter().zip(c.iter()).enumerate().take(self.nt()) {
                let m = th.effort_map(i);
                for l in lg[i] {
                    e += m.power(l * ti + (1.0 - l) * ci);
                }
            }
        }
        self.xi() * 0.5 * self.h * e
    }

    /// The interval map of the mechanical states, in `f64`.
    pub fn phi(&self, q: &[f64; NQ], t: &Thrusts, c: &Thrusts) -> [f64; NQ] {
        self.model.advance(q, t, c, self.h, self.substeps).0
    }

    /// The l1 norm of the dynamics defects `q_{k+1} - Phi_q(X_k, c_k)` of each active state
    /// (index `a` into [`Space::active_states`]), summed over the intervals.
    pub fn defect_by_state(&self, z: &Iterate) -> [f64; NQ] {
        let act = self.space().active_states();
        let mut out = [0.0; NQ];
        for k in 0..self.n {
            let p = self.phi(&z.q[k], &z.t[k], &z.c[k]);
            for (a, &s) in act.iter().enumerate() {
                out[a] += (z.q[k + 1][s] - p[s]).abs();
            }
        }
        out
    }

    /// The l1 norm of all dynamics defects.
    pub fn defects(&self, z: &Iterate) -> f64 {
        self.defect_by_state(z).iter().sum()
    }

    /// Value and exact Jacobian of the interval map at `(q, t, c)` ([`super::sensitivity`]).
    pub fn linearize(&self, q: &[f64; NQ], t: &Thrusts, c: &Thrusts) -> Linearization {
        interval_derivatives(&self.model, (q, t, c), (self.h, self.substeps), None)
    }

    /// Value and exact Jacobian of the interval map at `(q, t, c)`, and into `hessian` the exact
    /// Hessian of `lam' Phi_q` over `[q_active, T, c]` (`lam[a]` weighs active state `a`;
    /// [`super::sensitivity`]), symmetrized and projected onto the positive semidefinite cone
    /// (negative curvature is left to the trust region); the leading block of
    /// `nqa + 2 nt` rows and columns is written.
    pub fn linearize_with_hessian(
        &self,
        (q, t, c): (&[f64; NQ], &Thrusts, &Thrusts),
        lam: &[f64],
        hessian: &mut Block,
    ) -> Linearization {
        let step = (self.h, self.substeps);
        let lin = interval_derivatives(&self.model, (q, t, c), step, Some((lam, &mut *hessian)));
        psd_part(hessian, self.nqa() + 2 * self.nt());
        lin
    }

    /// Single shooting: the iterate that commands `c` produce from the start state (no defects).
    pub fn simulate(&self, c: &[Thrusts]) -> Iterate {
        let (mut q, mut t) = (vec![self.q0], vec![self.t0]);
        for ck in c {
            let k = q.len() - 1;
            let (qn, tn) = self.model.advance(&q[k], &t[k], ck, self.h, self.substeps);
            q.push(qn);
            t.push(tn);
        }
        Iterate {
            q,
            t,
            c: c.to_vec(),
        }
    }

    /// How far the terminal state is outside its box (0 inside): the largest violation,
    /// each in its own unit (m, rad, m/s, rad/s).
    pub fn terminal_violation(&self, q: &[f64; NQ]) -> f64 {
        self.terminal_boxes
            .iter()
            .map(|b| (b.lo - q[b.state]).max(q[b.state] - b.hi).max(0.0))
            .fold(0.0, f64::max)
    }

    /// The heading box `(lo, hi)` of the path constraints.
    pub fn heading_box(&self) -> Option<(f64, f64)> {
        self.path_boxes
            .iter()
            .find(|b| b.state == idx::PSI)
            .map(|b| (b.lo, b.hi))
    }
}

/// The leading `nd x nd` block of `h` replaced by the positive semidefinite part of its
/// symmetric part (its eigenvalues clipped at zero).
fn psd_part(h: &mut Block, nd: usize) {
    let m = nalgebra::DMatrix::<f64>::from_fn(nd, nd, |i, j| 0.5 * (h[i][j] + h[j][i]));
    let eig = m.symmetric_eigen();
    let clipped = eig.eigenvalues.map(|v| v.max(0.0));
    let psd = &eig.eigenvectors
        * nalgebra::DMatrix::from_diagonal(&clipped)
        * eig.eigenvectors.transpose();
    for (i, row) in h.iter_mut().enumerate().take(nd) {
        for (j, v) in row.iter_mut().enumerate().take(nd) {
            *v = psd[(i, j)];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ocp::plant::PlantKind;
    use crate::vehicle::VehicleParams;

    fn transcription(space: Space) -> Transcription {
        let p = VehicleParams::dst_r100_4();
        let mut q0 = [0.0; NQ];
        q0[idx::U] = 0.6;
        q0[idx::PSI] = 0.3;
        Transcription {
            model: ReducedModel::new(PlantKind::Nonlinear, space, &p, [0.1, -0.15, 0.0]),
            n: 4,
            h: 0.8,
            substeps: 4,
            q0,
            t0: Thrusts::from_slice(&[8.0, 9.0, 1.0, 2.0][..space.thrusters(&p).len()]),
            path_boxes: vec![],
            terminal_boxes: vec![],
        }
    }

    fn thrusts(tr: &Transcription, t: [f64; 4]) -> Thrusts {
        Thrusts::from_slice(&t[..tr.nt()])
    }

    /// The dual-number Jacobian of the interval map equals central differences, in both spaces.
    #[test]
    fn interval_jacobian_matches_finite_differences() {
        for space in [Space::YawPlane, Space::ThreeD] {
            let tr = transcription(space);
            let act = space.active_states();
            let (nqa, nt) = (act.len(), tr.nt());
            let mut q = tr.q0;
            q[idx::V] = -0.05;
            q[idx::R] = 0.1;
            q[idx::W] = 0.1;
            let t = thrusts(&tr, [10.0, 4.0, -2.0, 3.0]);
            let c = thrusts(&tr, [15.0, 2.0, 3.0, -4.0]);
            let lin = tr.linearize(&q, &t, &c);
            let base = tr.phi(&q, &t, &c);
            for &s in act {
                assert_eq!(lin.phi[s], base[s]);
            }
            for j in 0..nqa + 2 * nt {
                let (mut qp, mut tp, mut cp) = (q, t, c);
                let (mut qm, mut tm, mut cm) = (q, t, c);
                let eps = 1e-6;
                if j < nqa {
                    qp[act[j]] += eps;
                    qm[act[j]] -= eps;
                } else if j < nqa + nt {
                    tp[j - nqa] += eps;
                    tm[j - nqa] -= eps;
                } else {
                    cp[j - nqa - nt] += eps;
                    cm[j - nqa - nt] -= eps;
                }
                let (fp, fm) = (tr.phi(&qp, &tp, &cp), tr.phi(&qm, &tm, &cm));
                for (a, &s) in act.iter().enumerate() {
                    let fd = (fp[s] - fm[s]) / (2.0 * eps);
                    let err = (lin.jac[a][j] - fd).abs();
                    assert!(
                        err < 1e-6 * (1.0 + fd.abs()),
                        "{space:?} d phi[{s}] / d z[{j}]: dual {} fd {fd}",
                        lin.jac[a][j]
                    );
                }
            }
        }
    }

    #[test]
    fn simulated_iterates_have_no_defects() {
        let tr = transcription(Space::YawPlane);
        let c = vec![thrusts(&tr, [12.0, 10.0, 1.0, 0.0]); tr.n];
        let z = tr.simulate(&c);
        assert_eq!(tr.defects(&z), 0.0);
        // Steady full-forward energy: 2 thrusters at 12 and 10 N and T3 at 1 N over 3.2 s, plus
        // the lag transient from T_0.
        let steady = tr.xi() * 3.2 * (12f64.powf(1.5) + 10f64.powf(1.5) + 1.0);
        assert!((tr.energy(&z) - steady).abs() < 0.05 * steady);
    }

    /// The exact Hessian of `lam' Phi_q` (before the PSD projection) equals central differences
    /// of the exact Jacobian, in both spaces and on both plants.
    #[test]
    fn lagrangian_hessian_matches_differences_of_the_jacobian() {
        use crate::ocp::sensitivity::interval_derivatives;
        for (space, kind) in [
            (Space::YawPlane, PlantKind::Nonlinear),
            (Space::ThreeD, PlantKind::Nonlinear),
            (Space::YawPlane, PlantKind::Lti),
        ] {
            let mut tr = transcription(space);
            tr.model.kind = kind;
            let act = space.active_states();
            let (nqa, nt) = (act.len(), tr.nt());
            let nd = nqa + 2 * nt;
            let mut q = tr.q0;
            q[idx::V] = -0.05;
            q[idx::R] = 0.1;
            q[idx::W] = 0.1;
            let (t, c) = (
                thrusts(&tr, [10.0, 4.0, -2.0, 3.0]),
                thrusts(&tr, [15.0, 2.0, 3.0, -4.0]),
            );
            let lam: Vec<f64> = (0..nqa)
                .map(|a| 1.0 + 0.7 * a as f64 - 0.3 * (a * a) as f64)
                .collect();
            let step = (tr.h, tr.substeps);
            let mut h =
                [[0.0; crate::ocp::sensitivity::MAX_VARS]; crate::ocp::sensitivity::MAX_VARS];
            interval_derivatives(&tr.model, (&q, &t, &c), step, Some((&lam, &mut h)));
            let grad = |q: &[f64; NQ], t: &Thrusts, c: &Thrusts| -> Vec<f64> {
                let l = tr.linearize(q, t, c);
                (0..nd)
                    .map(|j| (0..nqa).map(|a| lam[a] * l.jac[a][j]).sum())
                    .collect()
            };
            for j in 0..nd {
                let (mut qp, mut tp, mut cp) = (q, t, c);
                let (mut qm, mut tm, mut cm) = (q, t, c);
                let e = 1e-5;
                let (vp, vm) = if j < nqa {
                    (&mut qp[act[j]], &mut qm[act[j]])
                } else if j < nqa + nt {
                    (&mut tp[j - nqa], &mut tm[j - nqa])
                } else {
                    (&mut cp[j - nqa - nt], &mut cm[j - nqa - nt])
                };
                *vp += e;
                *vm -= e;
                let (gp, gm) = (grad(&qp, &tp, &cp), grad(&qm, &tm, &cm));
                for i in 0..nd {
                    let fd = (gp[i] - gm[i]) / (2.0 * e);
                    assert!(
                        (h[i][j] - fd).abs() < 1e-6 * (1.0 + fd.abs()),
                        "{space:?} {kind:?} H[{i}][{j}]: exact {} fd {fd}",
                        h[i][j]
                    );
                }
            }
        }
    }
}
