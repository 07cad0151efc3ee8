//! The interior-point stage (docs/decisions.md, D11; the thesis' `fmincon` interior-point run of
//! Sec 5.3.1.1-5.3.1.2): a trust-region sequential quadratic programming loop whose box-bounded
//! QP subproblems are solved by `clarabel`'s interior-point method, warm-started at the GA result.
//!
//! # One iteration
//!
//! At the current point `x` with cost `f`, gradient `g`, residual Jacobian `J` and model Hessian
//! `B`, in variables scaled by the box widths `w_i = ub_i - lb_i` (`p = W q`):
//!
//! ```text
//! min_q (W g)' q + 0.5 q' (W B W) q   s.t.  max((lb - x)/w, -Delta) <= q <= min((ub - x)/w, Delta)
//! ```
//!
//! The trust region is an infinity-norm box (relative to the box widths), so the subproblem stays a
//! box QP: `A = [I; -I]`, one `NonnegativeConeT`, `P` the upper triangle of `W B W` in CSC form.
//! The trial point `x + W q` (clamped to the box, and snapped onto a bound within `1e-8` of its
//! width) is evaluated; with `rho = (f - f_trial) / (predicted decrease)`, the step is accepted
//! only if the true cost decreases and `rho >= accept_ratio`; `Delta` is cut to a quarter of the
//! step if `rho < 0.25` and doubled (up to `max_radius`) if `rho > 0.75` with the step on the
//! region's edge. A non-finite trial cost is a rejected step (like `fmincon`, which backs off from
//! NaN/Inf trial points); a non-finite cost at the start point or in a gradient stencil is a
//! failure.
//!
//! # Derivatives: finite differences
//!
//! The vehicle objective is a closed-loop simulation with saturated thrusters and autopilots: it
//! has no cheap adjoint, and forward sensitivities would have to be hand-derived through every
//! saturation and PID branch. With `N = 2n` or `3n` of 20-60 variables, central differences
//! cost `2N` evaluations per gradient, all independent, so they run in parallel (rayon) and take
//! the wall time of about `2N / threads` simulations. The step is `fd_step` times the box width,
//! so it means the same on a speed (m/s) and a heading (rad); where `x +- h` would leave the box
//! the stencil is cut at the bound (one-sided there). The same `2N` evaluations give the
//! gradient of the cost, of the energy, and the residual Jacobian `J`.
//!
//! # Hessian model: Gauss-Newton plus structured damped BFGS
//!
//! `B = J' S J + A`. The Gauss-Newton term is exact for the second-order part that comes from the
//! residuals' first derivatives, costs nothing beyond the FD Jacobian, and is right from the first
//! iteration. It has rank at most the number of residuals (4-6 for the vehicle, far below N), so
//! the remainder `A` (the energy's Hessian plus `sum_i s_i r_i H(r_i)`) matters: it is a
//! BFGS approximation built from the structured secant `y = (J_new - J_old)' S r_new + grad
//! e_new - grad e_old` (Dennis, Gay and Welsch, NL2SOL, 1981), with NL2SOL's sizing factor
//! `min(1, |s'y| / s'As)` (so `A` fades when the residuals and the energy curvature are small, as
//! in a zero-residual problem, and Gauss-Newton's fast convergence is kept) and Powell's damping
//! (so `A` stays positive definite even where the energy is not convex or not smooth).
//! A single BFGS on the whole Hessian would discard the Gauss-Newton information and need about
//! N accepted steps to learn what `J' S J` gives at once. `A` starts at zero and is set to
//! `(y'y / s'y) I` at the first step with `s'y > 0`.
//!
//! # Stopping
//!
//! - converged, [`ConvergenceReason::GradientTolerance`]: the scaled projected gradient
//!   `max_i |clamp(x_i - w_i^2 g_i, lb_i, ub_i) - x_i| / w_i <= g_tol * max(1, |f|)`;
//! - converged, [`ConvergenceReason::StepTolerance`]: a step or the trust region (relative to the
//!   box widths) is below `x_tol`;
//! - converged, [`ConvergenceReason::CostTolerance`]: `f_tol_iterations` consecutive accepted
//!   steps each lowered the cost by less than `f_tol * |f|`;
//! - [`InteriorStatus::IterationLimit`]: `max_iterations` QP subproblems were solved;
//! - [`InteriorStatus::EvaluationLimit`]: the next trial or gradient would exceed
//!   `max_evaluations`;
//! - [`InteriorStatus::Failed`]: a QP was not solved (clarabel status other than `Solved` or
//!   `AlmostSolved`) or the objective was not finite where it must be.
//!
//! Whatever the status, the result is the best (last accepted) point, so its cost is never above
//! the cost at `x0`.

use super::{bad_setting, check_problem, residual_count_error, Evaluation, Objective, OptError};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::fmt;

/// Points within this fraction of a box width of a bound are put on the bound (the QP's
/// interior-point solutions approach active bounds to about clarabel's tolerance, 1e-8).
const BOUND_SNAP: f64 = 1e-8;

/// Settings of the interior-point stage. Serializable (stored in the database header); check
/// with [`InteriorSettings::validate`]. Missing fields deserialize to their defaults. None of
/// these numbers is in the thesis (it used `fmincon`'s defaults without printing them); each
/// default says how it was chosen.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct InteriorSettings {
    /// Maximum number of QP subproblems (iterations), >= 1. Default 200 (`fmincon`'s
    /// interior-point default 1000 is for exact-gradient runs; our iterations cost 2N + 1
    /// simulations).
    pub max_iterations: usize,
    /// Maximum number of objective evaluations, >= 1. Default 20 000 (about 2 s of a 100 us
    /// simulation on one core; at N = 40 that is about 240 iterations).
    pub max_evaluations: usize,
    /// Initial trust-region half-width, relative to the box widths, in (0, max_radius].
    /// Default 0.1: the GA result is already in the right basin, a tenth of the box is a
    /// local move.
    pub initial_radius: f64,
    /// Largest trust-region half-width, relative to the box widths, > 0. Default 1 (the whole
    /// box).
    pub max_radius: f64,
    /// Step tolerance, relative to the box widths, > 0. Default 1e-10 (far below any
    /// meaningful change of a speed or heading reference, above the rounding of `x`).
    pub x_tol: f64,
    /// Relative cost decrease below which an accepted step counts as stalled, >= 0.
    /// Default 1e-12 (about the finite-difference noise floor of the gradient).
    pub f_tol: f64,
    /// Consecutive stalled accepted steps that stop the run, >= 1. Default 3.
    pub f_tol_iterations: usize,
    /// Tolerance on the scaled projected gradient, relative to `max(1, |f|)`, >= 0.
    /// Default 1e-9.
    pub g_tol: f64,
    /// Finite-difference step, relative to the box widths, in (0, 0.1]. Default 1e-6: central
    /// differences balance truncation (`h^2`) and rounding (`eps / h`) near `eps^(1/3) ~ 6e-6`
    /// of the variable's scale; a somewhat smaller step keeps stencils off the saturation kinks
    /// more often.
    pub fd_step: f64,
    /// Smallest ratio actual / predicted decrease for a step to be accepted, in [0, 0.25).
    /// Default 1e-4 (Nocedal and Wright's usual `eta`); the actual decrease must also be > 0.
    pub accept_ratio: f64,
    /// Iteration limit of each clarabel solve, >= 1. Default 100 (box QPs take 10-20).
    pub qp_max_iterations: u32,
}

impl Default for InteriorSettings {
    fn default() -> Self {
        Self {
            max_iterations: 200,
            max_evaluations: 20_000,
            initial_radius: 0.1,
            max_radius: 1.0,
            x_tol: 1e-10,
            f_tol: 1e-12,
            f_tol_iterations: 3,
            g_tol: 1e-9,
            fd_step: 1e-6,
            accept_ratio: 1e-4,
            qp_max_iterations: 100,
        }
    }
}

impl InteriorSettings {
    /// Checks every field's range; the error names the first offending field.
    pub fn validate(&self) -> Result<(), OptError> {
        if self.max_iterations == 0 {
            return Err(bad_setting("max_iterations", "must be at least 1"));
        }
        if self.max_evaluations == 0 {
            return Err(bad_setting("max_evaluations", "must be at least 1"));
        }
        positive("max_radius", self.max_radius)?;
        if !(self.initial_radius > 0.0 && self.initial_radius <= self.max_radius) {
            return Err(bad_setting(
                "initial_radius",
                format!(
                    "must be in (0, max_radius = {}], got {}",
                    self.max_radius, self.initial_radius
                ),
            ));
        }
        positive("x_tol", self.x_tol)?;
        non_negative("f_tol", self.f_tol)?;
        if self.f_tol_iterations == 0 {
            return Err(bad_setting("f_tol_iterations", "must be at least 1"));
        }
        non_negative("g_tol", self.g_tol)?;
        if !(self.fd_step > 0.0 && self.fd_step <= 0.1) {
            return Err(bad_setting(
                "fd_step",
                format!("must be in (0, 0.1], got {}", self.fd_step),
            ));
        }
        if !(self.accept_ratio >= 0.0 && self.accept_ratio < 0.25) {
            return Err(bad_setting(
                "accept_ratio",
                format!("must be in [0, 0.25), got {}", self.accept_ratio),
            ));
        }
        if self.qp_max_iterations == 0 {
            return Err(bad_setting("qp_max_iterations", "must be at least 1"));
        }
        Ok(())
    }
}

fn positive(field: &'static str, v: f64) -> Result<(), OptError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(bad_setting(
            field,
            format!("must be finite and > 0, got {v}"),
        ))
    }
}

fn non_negative(field: &'static str, v: f64) -> Result<(), OptError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(bad_setting(
            field,
            format!("must be finite and >= 0, got {v}"),
        ))
    }
}

/// Which tolerance stopped a converged run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ConvergenceReason {
    /// The step or the trust region fell below `x_tol`.
    StepTolerance,
    /// `f_tol_iterations` accepted steps in a row lowered the cost by less than `f_tol`.
    CostTolerance,
    /// The projected gradient fell below `g_tol`.
    GradientTolerance,
}

/// How the interior-point stage ended.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum InteriorStatus {
    /// A tolerance was met.
    Converged {
        /// Which one.
        reason: ConvergenceReason,
    },
    /// `max_iterations` QP subproblems were solved.
    IterationLimit,
    /// The evaluation budget would have been exceeded.
    EvaluationLimit,
    /// A QP subproblem failed or the objective was not finite where it had to be.
    Failed {
        /// What happened.
        message: String,
        /// clarabel's status (e.g. `"MaxIterations"`, `"NumericalError"`) when a QP failed.
        clarabel_status: Option<String>,
    },
}

impl InteriorStatus {
    /// Whether a tolerance was met.
    pub fn is_converged(&self) -> bool {
        matches!(self, Self::Converged { .. })
    }
}

impl fmt::Display for InteriorStatus {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Converged { reason } => write!(f, "converged ({reason:?})"),
            Self::IterationLimit => write!(f, "iteration limit"),
            Self::EvaluationLimit => write!(f, "evaluation limit"),
            Self::Failed {
                message,
                clarabel_status: Some(s),
            } => write!(f, "failed: {message} (clarabel: {s})"),
            Self::Failed { message, .. } => write!(f, "failed: {message}"),
        }
    }
}

/// The outcome of [`minimize`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InteriorResult {
    /// The last accepted point (`x0` if no step was accepted).
    pub x: Vec<f64>,
    /// Its cost; never above `start_cost`.
    pub f: f64,
    /// Its residuals.
    pub residuals: Vec<f64>,
    /// Its energy term.
    pub energy: f64,
    /// The cost at `x0`.
    pub start_cost: f64,
    /// QP subproblems solved.
    pub iterations: usize,
    /// Accepted steps.
    pub accepted: usize,
    /// Objective evaluations.
    pub evaluations: usize,
    /// How the run ended.
    pub status: InteriorStatus,
    /// The cost at `x0` and after each accepted step (`accepted + 1` entries, decreasing).
    pub history: Vec<f64>,
}

/// Derivatives at a point by finite differences.
struct Derivs {
    /// Gradient of the cost.
    g: Vec<f64>,
    /// Gradient of the energy term.
    ge: Vec<f64>,
    /// Residual Jacobian, column-major: `jac[i * m + k] = d r_k / d x_i`.
    jac: Vec<f64>,
}

/// The problem data one run needs.
struct Ctx<'a, O: ?Sized> {
    obj: &'a O,
    lb: &'a [f64],
    ub: &'a [f64],
    w: Vec<f64>,
    s: &'a [f64],
    /// Indices of the variables with `lb < ub`.
    free: Vec<usize>,
    n: usize,
    m: usize,
    fd_step: f64,
}

impl<O: Objective + ?Sized> Ctx<'_, O> {
    /// Central differences (cut at the bounds), `2 * free.len()` evaluations in parallel.
    fn derivs(&self, x: &[f64]) -> Result<Derivs, String> {
        let stencil = |k: usize| {
            let i = self.free[k / 2];
            let h = self.fd_step * self.w[i];
            if k % 2 == 0 {
                (x[i] - h).max(self.lb[i])
            } else {
                (x[i] + h).min(self.ub[i])
            }
        };
        let evs: Vec<Evaluation> = (0..2 * self.free.len())
            .into_par_iter()
            .map_init(
                || x.to_vec(),
                |buf, k| {
                    let i = self.free[k / 2];
                    buf[i] = stencil(k);
                    let ev = self.obj.evaluate(buf);
                    buf[i] = x[i];
                    ev
                },
            )
            .collect();
        let (n, m) = (self.n, self.m);
        let mut d = Derivs {
            g: vec![0.0; n],
            ge: vec![0.0; n],
            jac: vec![0.0; n * m],
        };
        for (a, &i) in self.free.iter().enumerate() {
            let (lo, hi) = (&evs[2 * a], &evs[2 * a + 1]);
            for ev in [lo, hi] {
                if ev.residuals().len() != m {
                    return Err(residual_count_error(ev.residuals().len(), m).to_string());
                }
                if !(ev.is_finite() && ev.cost(self.s).is_finite()) {
                    return Err(format!(
                        "objective not finite in the finite-difference stencil of variable {i}"
                    ));
                }
            }
            let dx = stencil(2 * a + 1) - stencil(2 * a);
            d.g[i] = (hi.cost(self.s) - lo.cost(self.s)) / dx;
            d.ge[i] = (hi.energy - lo.energy) / dx;
            for k in 0..m {
                d.jac[i * m + k] = (hi.residuals()[k] - lo.residuals()[k]) / dx;
            }
        }
        Ok(d)
    }

    /// `J' S J + A` (dense, row-major, symmetric).
    fn model_hessian(&self, d: &Derivs, a: Option<&[f64]>) -> Vec<f64> {
        let (n, m) = (self.n, self.m);
        let mut b = match a {
            Some(a) => a.to_vec(),
            None => vec![0.0; n * n],
        };
        for &i in &self.free {
            for &j in &self.free {
                if j < i {
                    continue;
                }
                let gn: f64 = (0..m)
                    .map(|k| self.s[k] * d.jac[i * m + k] * d.jac[j * m + k])
                    .sum();
                let v = 0.5 * (b[i * n + j] + b[j * n + i]) + gn;
                b[i * n + j] = v;
                b[j * n + i] = v;
            }
        }
        b
    }

    /// The projected-gradient stationarity measure (see the module docs).
    fn projected_gradient(&self, x: &[f64], g: &[f64]) -> f64 {
        self.free
            .iter()
            .map(|&i| {
                let w = self.w[i];
                ((x[i] - w * w * g[i]).clamp(self.lb[i], self.ub[i]) - x[i]).abs() / w
            })
            .fold(0.0, f64::max)
    }
}

/// Solves the scaled box QP; returns `q` (one entry per free variable) or the failure status.
fn solve_qp<O: Objective + ?Sized>(
    ctx: &Ctx<'_, O>,
    x: &[f64],
    g: &[f64],
    b: &[f64],
    delta: f64,
    max_iter: u32,
) -> Result<Vec<f64>, InteriorStatus> {
    let (n, nf) = (ctx.n, ctx.free.len());
    // P: upper triangle of W B W, column by column.
    let mut colptr = Vec::with_capacity(nf + 1);
    let mut rowval = Vec::with_capacity(nf * (nf + 1) / 2);
    let mut nzval = Vec::with_capacity(nf * (nf + 1) / 2);
    colptr.push(0);
    for (cb, &j) in ctx.free.iter().enumerate() {
        for (ra, &i) in ctx.free.iter().enumerate().take(cb + 1) {
            let v = ctx.w[i] * b[i * n + j] * ctx.w[j];
            if v != 0.0 {
                rowval.push(ra);
                nzval.push(v);
            }
        }
        colptr.push(rowval.len());
    }
    let p = CscMatrix::new(nf, nf, colptr, rowval, nzval);
    let q: Vec<f64> = ctx.free.iter().map(|&i| ctx.w[i] * g[i]).collect();
    // A = [I; -I], b = [hi; -lo]: q <= hi and -q <= -lo.
    let a = CscMatrix::new(
        2 * nf,
        nf,
        (0..=nf).map(|c| 2 * c).collect(),
        (0..nf).flat_map(|c| [c, nf + c]).collect(),
        (0..nf).flat_map(|_| [1.0, -1.0]).collect(),
    );
    let mut rhs = vec![0.0; 2 * nf];
    for (c, &i) in ctx.free.iter().enumerate() {
        let w = ctx.w[i];
        rhs[c] = ((ctx.ub[i] - x[i]) / w).min(delta).max(0.0);
        rhs[nf + c] = -((ctx.lb[i] - x[i]) / w).max(-delta).min(0.0);
    }
    let cones = [SupportedConeT::NonnegativeConeT(2 * nf)];
    let failed = |message: String, status: Option<String>| InteriorStatus::Failed {
        message,
        clarabel_status: status,
    };
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .max_iter(max_iter)
        .build()
        .map_err(|e| failed(format!("QP settings: {e}"), None))?;
    let mut solver = DefaultSolver::new(&p, &q, &a, &rhs, &cones, settings)
        .map_err(|e| failed(format!("QP setup: {e}"), None))?;
    solver.solve();
    let status = solver.solution.status;
    match status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => {}
        other => {
            return Err(failed(
                "QP subproblem not solved".into(),
                Some(format!("{other:?}")),
            ))
        }
    }
    let sol = solver.solution.x.clone();
    if sol.len() != nf || sol.iter().any(|v| !v.is_finite()) {
        return Err(failed(
            "QP subproblem returned a non-finite step".into(),
            Some(format!("{status:?}")),
        ));
    }
    Ok(sol)
}

/// Damped, sized BFGS update of the remainder `A` (see the module docs).
fn update_remainder(a: &mut Option<Vec<f64>>, s: &[f64], y: &[f64]) {
    let n = s.len();
    let dot = |u: &[f64], v: &[f64]| u.iter().zip(v).map(|(p, q)| p * q).sum::<f64>();
    let sy = dot(s, y);
    let ss = dot(s, s);
    if ss == 0.0 || !sy.is_finite() {
        return;
    }
    let h = match a {
        Some(h) => h,
        None => {
            if sy <= 0.0 {
                return;
            }
            let gamma = dot(y, y) / sy;
            let mut h = vec![0.0; n * n];
            for i in 0..n {
                h[i * n + i] = gamma;
            }
            a.insert(h)
        }
    };
    let mut hs: Vec<f64> = (0..n).map(|i| dot(&h[i * n..(i + 1) * n], s)).collect();
    let mut shs = dot(s, &hs);
    if !(shs > 0.0 && shs.is_finite()) {
        return;
    }
    // NL2SOL sizing.
    let tau = (sy.abs() / shs).min(1.0);
    if tau < 1.0 {
        h.iter_mut().for_each(|v| *v *= tau);
        hs.iter_mut().for_each(|v| *v *= tau);
        shs *= tau;
    }
    if shs <= f64::MIN_POSITIVE {
        return;
    }
    // Powell damping.
    let theta = if sy >= 0.2 * shs {
        1.0
    } else {
        0.8 * shs / (shs - sy)
    };
    let r: Vec<f64> = (0..n)
        .map(|i| theta * y[i] + (1.0 - theta) * hs[i])
        .collect();
    let sr = dot(s, &r);
    if !(sr > 0.0 && sr.is_finite()) {
        return;
    }
    for i in 0..n {
        for j in 0..n {
            h[i * n + j] += r[i] * r[j] / sr - hs[i] * hs[j] / shs;
        }
    }
}

/// Runs the interior-point stage on `obj` from `x0` (inside the box, e.g. the GA result).
///
/// Errors (nothing is evaluated beyond `x0`): invalid settings, an ill-posed problem, `x0` of the
/// wrong length, not finite or outside the box, or a residual count that differs from the number
/// of weights. Everything that goes wrong later is a [`InteriorStatus`] of the result.
pub fn minimize<O: Objective + ?Sized>(
    obj: &O,
    x0: &[f64],
    settings: &InteriorSettings,
) -> Result<InteriorResult, OptError> {
    settings.validate()?;
    check_problem(obj)?;
    let n = obj.dim();
    let (lb, ub) = obj.bounds();
    if x0.len() != n {
        return Err(OptError::InvalidProblem(format!(
            "x0 has {} entries, dimension is {n}",
            x0.len()
        )));
    }
    if let Some(i) = (0..n).find(|&i| !(x0[i] >= lb[i] && x0[i] <= ub[i])) {
        return Err(OptError::InvalidProblem(format!(
            "x0[{i}] = {} is not in [{}, {}]",
            x0[i], lb[i], ub[i]
        )));
    }
    let s = obj.weights();
    let w: Vec<f64> = lb.iter().zip(ub).map(|(l, u)| u - l).collect();
    let ctx = Ctx {
        obj,
        lb,
        ub,
        free: (0..n).filter(|&i| w[i] > 0.0).collect(),
        w,
        s,
        n,
        m: s.len(),
        fd_step: settings.fd_step,
    };

    let mut x = x0.to_vec();
    let mut ev = obj.evaluate(&x);
    if ev.residuals().len() != ctx.m {
        return Err(residual_count_error(ev.residuals().len(), ctx.m));
    }
    let mut f = ev.cost(s);
    let mut evaluations = 1;
    let mut iterations = 0;
    let mut accepted = 0;
    let mut history = vec![f];
    let start_cost = f;

    let finish = |x: Vec<f64>,
                  ev: &Evaluation,
                  f: f64,
                  iterations,
                  accepted,
                  evaluations,
                  status,
                  history| InteriorResult {
        x,
        f,
        residuals: ev.residuals().to_vec(),
        energy: ev.energy,
        start_cost,
        iterations,
        accepted,
        evaluations,
        status,
        history,
    };
    let failed = |message: String| InteriorStatus::Failed {
        message,
        clarabel_status: None,
    };

    if !(ev.is_finite() && f.is_finite()) {
        let status = failed(format!(
            "objective not finite at the start point (cost {f})"
        ));
        return Ok(finish(x, &ev, f, 0, 0, 1, status, history));
    }
    let grad_cost = 2 * ctx.free.len();
    if evaluations + grad_cost > settings.max_evaluations {
        let status = InteriorStatus::EvaluationLimit;
        return Ok(finish(x, &ev, f, 0, 0, evaluations, status, history));
    }
    let mut d = match ctx.derivs(&x) {
        Ok(d) => d,
        Err(msg) => {
            let status = failed(msg);
            return Ok(finish(
                x,
                &ev,
                f,
                0,
                0,
                evaluations + grad_cost,
                status,
                history,
            ));
        }
    };
    evaluations += grad_cost;

    let mut remainder: Option<Vec<f64>> = None;
    let mut delta = settings.initial_radius;
    let mut stalled = 0;
    let status = loop {
        if ctx.projected_gradient(&x, &d.g) <= settings.g_tol * f.abs().max(1.0) {
            break InteriorStatus::Converged {
                reason: ConvergenceReason::GradientTolerance,
            };
        }
        if iterations >= settings.max_iterations {
            break InteriorStatus::IterationLimit;
        }
        if evaluations + 1 > settings.max_evaluations {
            break InteriorStatus::EvaluationLimit;
        }
        iterations += 1;
        let b = ctx.model_hessian(&d, remainder.as_deref());
        let q = match solve_qp(&ctx, &x, &d.g, &b, delta, settings.qp_max_iterations) {
            Ok(q) => q,
            Err(status) => break status,
        };
        let mut xt = x.clone();
        for (c, &i) in ctx.free.iter().enumerate() {
            let (l, u, wi) = (lb[i], ub[i], ctx.w[i]);
            let mut v = (x[i] + wi * q[c]).clamp(l, u);
            if v - l <= BOUND_SNAP * wi {
                v = l;
            } else if u - v <= BOUND_SNAP * wi {
                v = u;
            }
            xt[i] = v;
        }
        let p: Vec<f64> = xt.iter().zip(&x).map(|(a, b)| a - b).collect();
        let step = ctx
            .free
            .iter()
            .map(|&i| p[i].abs() / ctx.w[i])
            .fold(0.0, f64::max);
        if step <= settings.x_tol {
            break InteriorStatus::Converged {
                reason: ConvergenceReason::StepTolerance,
            };
        }
        let bp: Vec<f64> = (0..n)
            .map(|i| (0..n).map(|j| b[i * n + j] * p[j]).sum())
            .collect();
        let gp: f64 = d.g.iter().zip(&p).map(|(a, b)| a * b).sum();
        let pbp: f64 = p.iter().zip(&bp).map(|(a, b)| a * b).sum();
        let predicted = -(gp + 0.5 * pbp);

        let evt = obj.evaluate(&xt);
        evaluations += 1;
        if evt.residuals().len() != ctx.m {
            break failed(residual_count_error(evt.residuals().len(), ctx.m).to_string());
        }
        let ft = evt.cost(s);
        let actual = f - ft;
        let rho = if evt.is_finite() && ft.is_finite() && predicted > 0.0 {
            actual / predicted
        } else {
            f64::NEG_INFINITY
        };

        if actual > 0.0 && rho >= settings.accept_ratio {
            // Accept: the true cost went down.
            let rel = actual / f.abs().max(f64::MIN_POSITIVE);
            x = xt;
            f = ft;
            ev = evt;
            accepted += 1;
            history.push(f);
            if evaluations + grad_cost > settings.max_evaluations {
                break InteriorStatus::EvaluationLimit;
            }
            let dn = match ctx.derivs(&x) {
                Ok(dn) => dn,
                Err(msg) => {
                    evaluations += grad_cost;
                    break failed(msg);
                }
            };
            evaluations += grad_cost;
            let m = ctx.m;
            let y: Vec<f64> = (0..n)
                .map(|i| {
                    let jr: f64 = (0..m)
                        .map(|k| (dn.jac[i * m + k] - d.jac[i * m + k]) * s[k] * ev.residuals()[k])
                        .sum();
                    jr + dn.ge[i] - d.ge[i]
                })
                .collect();
            update_remainder(&mut remainder, &p, &y);
            d = dn;
            stalled = if rel < settings.f_tol { stalled + 1 } else { 0 };
            if stalled >= settings.f_tol_iterations {
                break InteriorStatus::Converged {
                    reason: ConvergenceReason::CostTolerance,
                };
            }
        }
        if rho < 0.25 {
            delta = 0.25 * step.min(delta);
        } else if rho > 0.75 && step >= 0.99 * delta {
            delta = (2.0 * delta).min(settings.max_radius);
        }
        if delta < settings.x_tol {
            break InteriorStatus::Converged {
                reason: ConvergenceReason::StepTolerance,
            };
        }
    };
    Ok(finish(
        x,
        &ev,
        f,
        iterations,
        accepted,
        evaluations,
        status,
        history,
    ))
}
