//! The energy-optimal control problem (Sec 5.3, Eq 5.11-5.14 and 5.22-5.25) and the two generic
//! optimizers that solve it.
//!
//! # The pipeline: genetic algorithm, then an interior-point stage
//!
//! The thesis solves its OCP in two stages (Sec 5.3.1.2, last paragraph): a genetic algorithm
//! first, whose best chromosome warm-starts MATLAB's `fmincon` interior-point algorithm. We do
//! the same with two optimizers that only see a box-bounded objective through [`Objective`]:
//!
//! 1. [`ga::minimize`]: the genetic algorithm of Sec 5.3.1.2 as MATLAB's `ga` runs it
//!    (population 150, crossover fraction 0.65, mutation rate 0.7, tournament selection, 10
//!    elites, stop on maximum generations or stall). It is global but slow to polish: it finds
//!    the basin.
//! 2. [`interior::minimize`]: the "interior-point stage" (docs/decisions.md, D11). `fmincon` is
//!    replaced by a trust-region sequential quadratic programming loop whose box-bounded QP
//!    subproblems are solved by `clarabel`'s interior-point method. It starts at the GA's best
//!    point and polishes it.
//!
//! **Why the interior-point cost is never above the GA cost.** The interior-point stage evaluates
//! the true cost at its start point (the GA result, so the same number the GA reported, since the
//! objective is deterministic) and moves only to trial points whose *true* cost is strictly lower
//! (the trust-region ratio test; a rejected trial only shrinks the region). Its returned point is
//! always the last accepted one, so its cost is at most the start cost whatever its status:
//! converged, iteration or evaluation limit, or a failed subproblem. This is the relation
//! Tables 5.1-5.3 show (IPA cost <= GA cost), guaranteed by construction instead of observed.
//!
//! # The objective
//!
//! Both optimizers minimize `f(x) = 0.5 * sum_i s_i r_i(x)^2 + e(x)` over `lb <= x <= ub`: the
//! weighted terminal-error term of Eq 5.11 (residuals `r = x(t_f) - x_f`, weights
//! `s = diag(S)`) plus the energy term `e = lambda * integral sum |T_i|^1.5`. An [`Objective`]
//! returns the residuals and the energy separately ([`Evaluation`]), so that the interior-point
//! stage can build a Gauss-Newton model of the least-squares part; the GA only uses
//! [`Evaluation::cost`]. Evaluations run in parallel (rayon), hence `Objective: Sync`.

pub mod describe;
pub mod dual;
pub mod ga;
pub mod plant;
pub mod problem;
pub mod scp;
pub mod seed;
pub mod solve;
pub mod sparse;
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
