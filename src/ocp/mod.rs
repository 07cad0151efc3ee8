//! The energy-optimal control problem (Sec 5.3, Eq 5.9-5.14 and 5.22-5.25) and its two stages.
//!
//! # The pipeline: genetic algorithm, then an interior-point stage
//!
//! The thesis solves its OCP in two stages (Sec 5.3.1.2, last paragraph): a genetic algorithm
//! first, then MATLAB's `fmincon` interior-point algorithm. Here (docs/decisions.md, D11, D23):
//!
//! 1. [`ga::minimize`] over the reference schedules of Fig 5.12 flown in closed loop through
//!    the autopilots on the chosen plant ([`problem::Problem`], an [`Objective`]): the thesis'
//!    operators on a cut budget ([`solve::default_ga_settings`]). It gives the fallback seed and
//!    an upper bound on the energy.
//! 2. The interior-point stage: the OCP transcribed by direct multiple shooting over the thrust
//!    commands ([`transcription`], on the reduced model of [`plant`], whose rates [`level`]
//!    reads off the 6-DOF model, with exact dual-number Jacobians, [`dual`]), solved by sequential convex programming ([`scp`]) whose conic
//!    subproblems `clarabel` solves. [`solve::solve`] runs both and returns a
//!    [`solve::Solution`]: the optimal commands and trajectory.
//!
//! [`describe`] states the problem exactly as solved (for `--json` output); [`seed`] builds the
//! transcription of a problem and the SCP's starting points; [`sparse`] keeps clarabel's matrix
//! pattern fixed across subproblems; [`stage`] holds what the two stages share (why they stopped,
//! their history, their timing, settings with their defaults beside the fields).
//!
//! # The GA's objective
//!
//! The GA minimizes `f(x) = 0.5 * sum_i s_i r_i(x)^2 + e(x)` over `lb <= x <= ub`: the weighted
//! terminal-error term of Eq 5.11 (residuals `r = x(t_f) - x_f`, weights `s = diag(S)`) plus the
//! energy term `e = lambda * integral sum |T_i|^1.5`. An [`Objective`] returns the residuals and
//! the energy separately ([`Evaluation`]). Evaluations run in parallel (rayon), hence
//! `Objective: Sync`.

#[doc(hidden)]
pub mod describe;
#[doc(hidden)]
pub mod dual;
pub mod ga;
#[doc(hidden)]
pub mod level;
pub mod mission_bound;
#[doc(hidden)]
pub mod plant;
pub mod problem;
pub mod scp;
#[doc(hidden)]
pub mod seed;
#[doc(hidden)]
pub mod sensitivity;
pub mod solve;
#[doc(hidden)]
pub mod sparse;
pub mod stage;
#[doc(hidden)]
pub mod transcription;

use thiserror::Error;

/// Residuals stored inline (no heap allocation) up to this many; more spill to the heap.
///
/// The vehicle OCP has 4 (yaw plane: x, y, u, psi) to 6 (3D) terminal residuals.
pub const INLINE_RESIDUALS: usize = 8;

/// The terminal residuals of one evaluation: inline up to [`INLINE_RESIDUALS`], so that the
/// hot path (tens of thousands of evaluations per solve) does not allocate.
#[derive(Debug, Clone, PartialEq)]
enum Residuals {
    Inline([f64; INLINE_RESIDUALS], usize),
    Heap(Vec<f64>),
}

/// One evaluation of an [`Objective`]: the terminal residuals `r` and the energy term `e`.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    residuals: Residuals,
    /// The smooth (energy) part `e(x)` of the cost, already multiplied by its weight (lambda).
    pub energy: f64,
}

impl Evaluation {
    /// An evaluation with residuals `r` and energy term `energy`. Allocates only when
    /// `r.len() > INLINE_RESIDUALS`.
    pub fn new(residuals: &[f64], energy: f64) -> Self {
        let residuals = if residuals.len() <= INLINE_RESIDUALS {
            let mut a = [0.0; INLINE_RESIDUALS];
            a[..residuals.len()].copy_from_slice(residuals);
            Residuals::Inline(a, residuals.len())
        } else {
            Residuals::Heap(residuals.to_vec())
        };
        Self { residuals, energy }
    }

    /// An evaluation with no residuals: `f(x) = energy`.
    pub fn scalar(energy: f64) -> Self {
        Self::new(&[], energy)
    }

    /// The residuals `r`.
    pub fn residuals(&self) -> &[f64] {
        match &self.residuals {
            Residuals::Inline(a, n) => &a[..*n],
            Residuals::Heap(v) => v,
        }
    }

    /// The cost `0.5 * sum_i s_i r_i^2 + energy` (Eq 5.11) with weights `s`.
    ///
    /// Residuals beyond `weights.len()` are ignored; the optimizers check the lengths match
    /// before they use this.
    pub fn cost(&self, weights: &[f64]) -> f64 {
        let ls: f64 = self
            .residuals()
            .iter()
            .zip(weights)
            .map(|(r, s)| s * r * r)
            .sum();
        0.5 * ls + self.energy
    }

    /// Whether the energy and every residual are finite.
    pub fn is_finite(&self) -> bool {
        self.energy.is_finite() && self.residuals().iter().all(|r| r.is_finite())
    }
}

/// A box-bounded objective of least-squares-plus-smooth form (see the module docs).
///
/// Implementations must be deterministic (the same `x` gives the same bits): both optimizers
/// rely on it for reproducibility, and the interior-point stage for its "never above the start
/// cost" guarantee.
pub trait Objective: Sync {
    /// Number of decision variables `N` (2n or 3n for the vehicle OCP).
    fn dim(&self) -> usize;
    /// Lower and upper bounds, each of length [`dim`](Objective::dim); finite, `lb <= ub`
    /// (Eq 5.13). A variable with `lb == ub` is held fixed.
    fn bounds(&self) -> (&[f64], &[f64]);
    /// The weights `s_i >= 0` of the residuals (the diagonal of S in Eq 5.11); the length must
    /// equal the number of residuals [`evaluate`](Objective::evaluate) returns.
    fn weights(&self) -> &[f64];
    /// Evaluates the residuals and the energy at `x` (inside the box).
    fn evaluate(&self, x: &[f64]) -> Evaluation;
    /// The cost `f(x)`.
    fn cost(&self, x: &[f64]) -> f64 {
        self.evaluate(x).cost(self.weights())
    }
}

/// Errors of the optimizers: invalid settings or an ill-posed problem. Failures during a run
/// (a non-finite objective, a failed QP) are not errors but statuses of the result.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum OptError {
    /// A settings field is out of its range.
    #[error("invalid setting `{field}`: {reason}")]
    InvalidSetting {
        /// The field's name, as in the settings struct.
        field: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// The problem (bounds, weights, start point, seeds, residual count) is ill-posed.
    #[error("invalid problem: {0}")]
    InvalidProblem(String),
}

/// Shorthand for an [`OptError::InvalidSetting`].
pub(crate) fn bad_setting(field: &'static str, reason: impl Into<String>) -> OptError {
    OptError::InvalidSetting {
        field,
        reason: reason.into(),
    }
}

/// Checks the dimension, bounds and weights of `obj`.
pub(crate) fn check_problem<O: Objective + ?Sized>(obj: &O) -> Result<(), OptError> {
    let n = obj.dim();
    if n == 0 {
        return Err(OptError::InvalidProblem("dimension is 0".into()));
    }
    let (lb, ub) = obj.bounds();
    if lb.len() != n || ub.len() != n {
        return Err(OptError::InvalidProblem(format!(
            "bounds have lengths {} and {}, dimension is {n}",
            lb.len(),
            ub.len()
        )));
    }
    for i in 0..n {
        if !(lb[i].is_finite() && ub[i].is_finite() && lb[i] <= ub[i]) {
            return Err(OptError::InvalidProblem(format!(
                "bound {i}: need finite lb <= ub, got [{}, {}]",
                lb[i], ub[i]
            )));
        }
    }
    if let Some((i, s)) = obj
        .weights()
        .iter()
        .enumerate()
        .find(|(_, s)| !(s.is_finite() && **s >= 0.0))
    {
        return Err(OptError::InvalidProblem(format!(
            "weight {i} is {s}; weights must be finite and >= 0"
        )));
    }
    Ok(())
}

/// The error for an evaluation with `got` residuals on an objective with `weights` weights.
pub(crate) fn residual_count_error(got: usize, weights: usize) -> OptError {
    OptError::InvalidProblem(format!(
        "objective returned {got} residuals but has {weights} weights"
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn evaluation_inline_and_heap_agree() {
        let r: Vec<f64> = (0..12).map(|i| i as f64).collect();
        let w = vec![2.0; 12];
        let small = Evaluation::new(&r[..3], 1.5);
        assert_eq!(small.residuals(), &r[..3]);
        assert_eq!(small.cost(&w[..3]), 0.5 * 2.0 * (0.0 + 1.0 + 4.0) + 1.5);
        let big = Evaluation::new(&r, 0.0);
        assert_eq!(big.residuals(), &r[..]);
        let expect: f64 = r.iter().map(|x| x * x).sum();
        assert_eq!(big.cost(&w), expect);
        assert!(!Evaluation::new(&[f64::NAN], 0.0).is_finite());
        assert!(!Evaluation::scalar(f64::INFINITY).is_finite());
    }
}
