//! Exact first and second derivatives of the interval map `Phi_q(q, T_0, c)`
//! ([`ReducedModel::advance`]) by forward sensitivities through the Runge-Kutta stages and a
//! second-order adjoint, with the plant's rate function differentiated locally.
//!
//! # Why local derivatives
//!
//! The rate `q_dot = g(q) + B T` is linear in the thrusts (`B` constant, Eq 4.12 through
//! `M^-1`) and nonlinear only in a few states, the *rate inputs* `p` ([`Space::rate_inputs`]:
//! heading, surge, sway, (heave,) yaw rate): positions never enter it. Every Runge-Kutta stage
//! input `q_s` and the lagged thrust `T_s` are affine in the previous stages, so the only
//! nonlinear operations of the whole interval map are the stage evaluations of `g`. Hence:
//!
//! - **Jacobian** (forward sensitivities, RK4 applied to the variational equation): with
//!   `D_s = d q_s / d z` over the interval's variables `z = [q_active, T_0, c]`,
//!   `d k_s / d z = G_s D_s[p] + B d T_s / d z`, where `G_s = d g / d p` at `q_s` comes from a
//!   small dual number over `p` only (4 or 5 slots instead of 12 or 16), the thrusts held
//!   constant in it ([`super::dual::Held`]: their products with the model's coefficients are
//!   plain numbers). The kernels are compiled for each thruster count
//!   (`super::plant::for_thruster_count`).
//! - **Hessian of `lam' Phi_q`** (the second-order adjoint of a computational graph whose
//!   nonlinear nodes are the `g` evaluations):
//!   `H = sum_s D_s[p]' (sum_i kbar_{s,i} d2 g_i / d p2 (q_s)) D_s[p]`, where `kbar_s` is the
//!   adjoint of stage `s`'s rate, from one backward sweep through the stages from `lam`, and
//!   `d2 g_i / d p2` comes from a hyper-dual number over `p` ([`HyperDual`]).
//!
//! Both are exact up to rounding; tests compare them with the dual-number Jacobian over all
//! variables and with finite differences of it. The symmetric second derivatives (of the
//! hyper-dual numbers and of each stage's block update) are computed on their upper triangle
//! and mirrored (docs/decisions.md, D148).

use super::dual::{Dual, Held, HyperDual, Scalar};
use super::plant::{for_thruster_count, ReducedModel, Space, NQ};
use crate::vehicle::thrusters::{ThrusterSet, Thrusts, MAX_THRUSTERS};

/// Most variables `[q_active, T, c]` of one interval: every mechanical state and two per
/// thruster.
pub const MAX_VARS: usize = NQ + 2 * MAX_THRUSTERS;

/// The value and exact Jacobian of the mechanical part of one interval map.
#[derive(Debug, Clone, Copy)]
pub struct Linearization {
    /// `Phi_q(X_k, c_k)`, the active states at the end of the interval.
    pub phi: [f64; NQ],
    /// `d Phi_q[a] / d [q_active, T, c][j]`, row `a` over the active states (the leading
    /// `nqa + 2 nt` columns used).
    pub jac: [[f64; MAX_VARS]; NQ],
}

/// A symmetric block over `[q_active, T, c]` (the leading `nqa + 2 nt` rows and columns used).
pub type Block = [[f64; MAX_VARS]; MAX_VARS];

/// What a local number gives: its gradient over the rate inputs and, for a hyper-dual number,
/// its Hessian.
trait Local<const P: usize>: Scalar {
    fn seed(v: f64, i: usize) -> Self;
    fn grad(&self) -> [f64; P];
    fn hess(&self) -> [[f64; P]; P];
}

impl<const P: usize> Local<P> for Dual<P> {
    fn seed(v: f64, i: usize) -> Self {
        Dual::var(v, i)
    }
    fn grad(&self) -> [f64; P] {
        self.d
    }
    fn hess(&self) -> [[f64; P]; P] {
        [[0.0; P]; P]
    }
}

impl<const P: usize> Local<P> for HyperDual<P> {
    fn seed(v: f64, i: usize) -> Self {
        HyperDual::var(v, i)
    }
    fn grad(&self) -> [f64; P] {
        self.d
    }
    fn hess(&self) -> [[f64; P]; P] {
        self.hessian()
    }
}

/// One Runge-Kutta stage as the backward sweep needs it.
struct Stage<const N: usize, const P: usize> {
    /// `d p_s / d z`.
    dp: [[f64; N]; P],
    /// `d g / d p` at the stage.
    grad: [[f64; P]; NQ],
    /// `d2 g_i / d p2` at the stage.
    hess: [[[f64; P]; P]; NQ],
}

/// A state value with its sensitivity to the interval's variables.
#[derive(Clone, Copy)]
struct Sensitive<const N: usize> {
    v: [f64; NQ],
    d: [[f64; N]; NQ],
}

impl<const N: usize> Sensitive<N> {
    /// `self + a * k`.
    fn shifted(&self, k: &Self, a: f64) -> Self {
        Self {
            v: std::array::from_fn(|i| self.v[i] + a * k.v[i]),
            d: std::array::from_fn(|i| std::array::from_fn(|j| self.d[i][j] + a * k.d[i][j])),
        }
    }
}

/// The interval map and its derivatives for one space (`N` variables, `P` rate inputs, `NT`
/// thrusters).
struct Interval<'a, const N: usize, const P: usize, const NT: usize> {
    model: &'a ReducedModel,
    act: &'static [usize],
    /// Whether each mechanical state moves (is active): the others keep zero sensitivities.
    moving: [bool; NQ],
    p: [usize; P],
    /// `B = d q_dot / d T` (constant: the rate is linear in the thrusts).
    b: [[f64; NT]; NQ],
    t0: [f64; NT],
    c: [f64; NT],
}

impl<'a, const N: usize, const P: usize, const NT: usize> Interval<'a, N, P, NT> {
    fn new(model: &'a ReducedModel, q: &[f64; NQ], t0: &[f64; NT], c: &[f64; NT]) -> Self {
        let space = model.space;
        let td: [Dual<NT>; NT] = std::array::from_fn(|i| Dual::var(t0[i], i));
        let rate = model.qdot(&q.map(Dual::cst), &td);
        Self {
            model,
            act: space.active_states(),
            moving: std::array::from_fn(|i| space.active_states().contains(&i)),
            p: std::array::from_fn(|a| space.rate_inputs()[a]),
            b: rate.map(|r| r.d),
            t0: *t0,
            c: *c,
        }
    }

    /// The lagged thrusts at time `t` into the interval and their weights on `T_0` (those on
    /// `c` are one minus them).
    fn thrust_at(&self, t: f64) -> ([f64; NT], [f64; NT]) {
        let l = self.model.thrusters.lag_weights::<NT>(t);
        let mut v = [0.0; NT];
        ThrusterSet::lagged(&self.t0, &self.c, &l, &mut v);
        (v, l)
    }

    /// The stage rate `k = g(q_s) + B T_s` with its sensitivity; the stage's local derivatives
    /// when `record` is given.
    fn rate<L: Local<P>>(
        &self,
        qs: &Sensitive<N>,
        t: f64,
        record: Option<&mut Vec<Stage<N, P>>>,
    ) -> Sensitive<N> {
        let (ts, l) = self.thrust_at(t);
        let mut ql: [L; NQ] = qs.v.map(L::cst);
        for (a, &s) in self.p.iter().enumerate() {
            ql[s] = L::seed(qs.v[s], a);
        }
        let g = self.model.qdot(&ql, &ts.map(Held));
        let grad: [[f64; P]; NQ] = g.map(|x| x.grad());
        let dp: [[f64; N]; P] = std::array::from_fn(|a| qs.d[self.p[a]]);
        let nqa = self.act.len();
        let d = std::array::from_fn(|i| {
            if !self.moving[i] {
                // A held state (depth and heave in the yaw plane): its rate is the constant zero.
                return [0.0; N];
            }
            let mut row: [f64; N] =
                std::array::from_fn(|j| (0..P).map(|a| grad[i][a] * dp[a][j]).sum::<f64>());
            for m in 0..NT {
                row[nqa + m] += self.b[i][m] * l[m];
                row[nqa + NT + m] += self.b[i][m] * (1.0 - l[m]);
            }
            row
        });
        if let Some(stages) = record {
            stages.push(Stage {
                dp,
                grad,
                hess: g.map(|x| x.hess()),
            });
        }
        Sensitive {
            v: g.map(|x| x.re()),
            d,
        }
    }

    /// RK4 over `substeps` with sensitivities (module docs); records every stage if asked.
    fn forward<L: Local<P>>(
        &self,
        q: &[f64; NQ],
        duration: f64,
        substeps: usize,
        mut record: Option<&mut Vec<Stage<N, P>>>,
    ) -> Sensitive<N> {
        let h = duration / substeps as f64;
        let mut x = Sensitive {
            v: *q,
            d: [[0.0; N]; NQ],
        };
        for (a, &s) in self.act.iter().enumerate() {
            x.d[s][a] = 1.0;
        }
        for k in 0..substeps {
            let t = k as f64 * h;
            let k1 = self.rate::<L>(&x, t, record.as_deref_mut());
            let k2 = self.rate::<L>(&x.shifted(&k1, 0.5 * h), t + 0.5 * h, record.as_deref_mut());
            let k3 = self.rate::<L>(&x.shifted(&k2, 0.5 * h), t + 0.5 * h, record.as_deref_mut());
            let k4 = self.rate::<L>(&x.shifted(&k3, h), t + h, record.as_deref_mut());
            x = rk4_step(&x, [&k1, &k2, &k3, &k4], h);
        }
        x
    }

    /// The value and Jacobian of the end state.
    fn linearization(&self, end: &Sensitive<N>) -> Linearization {
        let mut out = Linearization {
            phi: end.v,
            jac: [[0.0; MAX_VARS]; NQ],
        };
        for (a, &s) in self.act.iter().enumerate() {
            out.jac[a][..N].copy_from_slice(&end.d[s]);
        }
        out
    }

    /// The backward sweep from `lam` (over the active states) through the recorded stages,
    /// accumulating `H = sum_s D_s[p]' W_s D_s[p]` (module docs) into the leading `N x N`
    /// block of `out`.
    fn hessian(&self, stages: &[Stage<N, P>], h: f64, lam: &[f64], out: &mut Block) {
        let mut qbar = [0.0; NQ];
        for (a, &s) in self.act.iter().enumerate() {
            qbar[s] = lam[a];
        }
        for row in out.iter_mut().take(N) {
            row[..N].fill(0.0);
        }
        // Stage s's rate enters the step with weight w[s] and the next stage's input with a[s].
        let (w, a) = (
            [h / 6.0, h / 3.0, h / 3.0, h / 6.0],
            [0.5 * h, 0.5 * h, h, 0.0],
        );
        for sub in stages.chunks_exact(4).rev() {
            let mut next_input = [0.0; NQ];
            let mut total = qbar;
            for s in (0..4).rev() {
                let kbar: [f64; NQ] =
                    std::array::from_fn(|i| w[s] * qbar[i] + a[s] * next_input[i]);
                let st = &sub[s];
                accumulate(out, st, &kbar);
                next_input = [0.0; NQ];
                for (i, kb) in kbar.iter().enumerate() {
                    for (ai, &pi) in self.p.iter().enumerate() {
                        next_input[pi] += st.grad[i][ai] * kb;
                    }
                }
                for i in 0..NQ {
                    total[i] += next_input[i];
                }
            }
            qbar = total;
        }
        // The lower triangle mirrors the upper one.
        for i in 1..N {
            let (above, below) = out.split_at_mut(i);
            for (j, r) in above.iter().enumerate() {
                below[0][j] = r[i];
            }
        }
    }
}

/// `x + (k1 + 2 (k2 + k3) + k4) h / 6` for the values and the sensitivities, in the order of
/// [`ReducedModel::advance`] (so the values are the same to the bit).
fn rk4_step<const N: usize>(x: &Sensitive<N>, k: [&Sensitive<N>; 4], h: f64) -> Sensitive<N> {
    let comb = |x: f64, a: f64, b: f64, c: f64, d: f64| x + (a + (b + c) * 2.0 + d) * (h / 6.0);
    Sensitive {
        v: std::array::from_fn(|i| comb(x.v[i], k[0].v[i], k[1].v[i], k[2].v[i], k[3].v[i])),
        d: std::array::from_fn(|i| {
            std::array::from_fn(|j| {
                comb(
                    x.d[i][j],
                    k[0].d[i][j],
                    k[1].d[i][j],
                    k[2].d[i][j],
                    k[3].d[i][j],
                )
            })
        }),
    }
}

/// `H += D[p]' (sum_i kbar_i d2 g_i) D[p]` for one stage, on and above the diagonal of `H`.
fn accumulate<const N: usize, const P: usize>(out: &mut Block, st: &Stage<N, P>, kbar: &[f64; NQ]) {
    let mut w = [[0.0; P]; P];
    for (i, kb) in kbar.iter().enumerate() {
        if *kb != 0.0 {
            for (wr, hr) in w.iter_mut().zip(&st.hess[i]) {
                for (x, y) in wr.iter_mut().zip(hr) {
                    *x += kb * y;
                }
            }
        }
    }
    // M = W D[p] (P x N), then H += D[p]' M.
    let m: [[f64; N]; P] = std::array::from_fn(|a| {
        std::array::from_fn(|j| (0..P).map(|b| w[a][b] * st.dp[b][j]).sum::<f64>())
    });
    // The upper triangle only: the sweep mirrors it at the end.
    for (i, row) in out.iter_mut().enumerate().take(N) {
        for (j, v) in row.iter_mut().enumerate().take(N).skip(i) {
            *v += (0..P).map(|a| st.dp[a][i] * m[a][j]).sum::<f64>();
        }
    }
}

/// Value and exact Jacobian of the interval map of `model` over `duration` in `substeps` RK4
/// steps at `(q, T_0, c)`; with `(lam, hessian)`, also the exact Hessian of `lam' Phi_q` over
/// `[q_active, T, c]` into the leading block of `hessian` (module docs).
pub fn interval_derivatives(
    model: &ReducedModel,
    (q, t0, c): (&[f64; NQ], &Thrusts, &Thrusts),
    (duration, substeps): (f64, usize),
    hessian: Option<(&[f64], &mut Block)>,
) -> Linearization {
    let step = (duration, substeps);
    for_thruster_count!(model.thrusters.len(), NT => {
        let (t0, c) = (t0.array::<NT>(), c.array::<NT>());
        match model.space {
            Space::YawPlane => {
                derivatives_n::<{ 6 + 2 * NT }, 4, NT>(model, (q, &t0, &c), step, hessian)
            }
            Space::ThreeD => {
                derivatives_n::<{ 8 + 2 * NT }, 5, NT>(model, (q, &t0, &c), step, hessian)
            }
        }
    })
}

fn derivatives_n<const N: usize, const P: usize, const NT: usize>(
    model: &ReducedModel,
    (q, t0, c): (&[f64; NQ], &[f64; NT], &[f64; NT]),
    (duration, substeps): (f64, usize),
    hessian: Option<(&[f64], &mut Block)>,
) -> Linearization {
    let iv = Interval::<N, P, NT>::new(model, q, t0, c);
    debug_assert_eq!(N, iv.act.len() + 2 * NT);
    match hessian {
        None => {
            let end = iv.forward::<Dual<P>>(q, duration, substeps, None);
            iv.linearization(&end)
        }
        Some((lam, out)) => {
            let mut stages = Vec::with_capacity(4 * substeps);
            let end = iv.forward::<HyperDual<P>>(q, duration, substeps, Some(&mut stages));
            let h = duration / substeps as f64;
            iv.hessian(&stages, h, lam, out);
            iv.linearization(&end)
        }
    }
}
