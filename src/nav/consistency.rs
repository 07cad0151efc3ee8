//! Consistency tools: estimation errors, NEES, chi-square quantiles and the ANEES band.
//!
//! **NEES** here is the full-state normalized estimation error squared,
//! `eps = e' P^-1 e` with `e = x_true - x_hat = [dx, dy, dz, wrap(dpsi)]` (4 degrees of
//! freedom). For `N` Monte Carlo runs the average `eps_bar_k = (1/N) sum_i eps_k^i` of a
//! consistent filter satisfies `N eps_bar_k ~ chi2(N * 4)`, so its two-sided 95% band is
//! `[chi2_0.025(4N), chi2_0.975(4N)] / N` ([`anees_band`]; Bar-Shalom, Li & Kirubarajan 2001,
//! Sec 5.4.2).
//!
//! Quantiles are computed here, without a statistics crate: the standard normal quantile by
//! Acklam's rational approximation (relative error below 1.2e-9) and the chi-square quantile
//! by the Wilson-Hilferty cube-root transformation
//! `chi2_p(k) ~ k (1 - 2/(9k) + z_p sqrt(2/(9k)))^3`, accurate to 0.1% at the `k = 200` used
//! by the 50-run band, but 7% low for the 2.5% quantile at `k = 4` and 2.5% low for the 95% one at `k = 1` (tested against tabulated
//! values); use it for bands with many degrees of freedom.

use super::model::StateVector;
use crate::vehicle::kinematics::wrap_pi;
use nalgebra::{Cholesky, Matrix4};

/// Estimation error `x_true - x_hat` with the heading difference wrapped to `(-pi, pi]`.
pub fn state_error(truth: &StateVector, estimate: &StateVector) -> StateVector {
    let mut e = truth - estimate;
    e[3] = wrap_pi(e[3]);
    e
}

/// Full-state NEES `e' P^-1 e`; infinity when `p` is not positive definite.
pub fn nees(error: &StateVector, p: &Matrix4<f64>) -> f64 {
    match Cholesky::new(*p) {
        Some(c) => error.dot(&c.solve(error)),
        None => f64::INFINITY,
    }
}

/// Standard normal quantile `z_p` (`P(Z <= z_p) = p`), Acklam's algorithm; NaN outside (0, 1).
pub fn normal_quantile(p: f64) -> f64 {
    if !(p > 0.0 && p < 1.0) {
        return f64::NAN;
    }
    const A: [f64; 6] = [
        -3.969683028665376e+01,
        2.209460984245205e+02,
        -2.759285104469687e+02,
        1.383_577_518_672_69e2,
        -3.066479806614716e+01,
        2.506628277459239e+00,
    ];
    const B: [f64; 5] = [
        -5.447609879822406e+01,
        1.615858368580409e+02,
        -1.556989798598866e+02,
        6.680131188771972e+01,
        -1.328068155288572e+01,
    ];
    const C: [f64; 6] = [
        -7.784894002430293e-03,
        -3.223964580411365e-01,
        -2.400758277161838e+00,
        -2.549732539343734e+00,
        4.374664141464968e+00,
        2.938163982698783e+00,
    ];
    const D: [f64; 4] = [
        7.784695709041462e-03,
        3.224671290700398e-01,
        2.445134137142996e+00,
        3.754408661907416e+00,
    ];
    let tail = |q: f64| {
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    };
    const P_LOW: f64 = 0.02425;
    if p < P_LOW {
        tail((-2.0 * p.ln()).sqrt())
    } else if p > 1.0 - P_LOW {
        -tail((-2.0 * (1.0 - p).ln()).sqrt())
    } else {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    }
}

/// Chi-square quantile with `dof` degrees of freedom (Wilson-Hilferty), floored at 0.
pub fn chi2_quantile(p: f64, dof: f64) -> f64 {
    let z = normal_quantile(p);
    let a = 2.0 / (9.0 * dof);
    (dof * (1.0 - a + z * a.sqrt()).powi(3)).max(0.0)
}

/// Two-sided `confidence` band of the average NEES over `runs` Monte Carlo runs of a
/// `dim`-dimensional state: `[chi2_lo(runs*dim), chi2_hi(runs*dim)] / runs`.
pub fn anees_band(runs: usize, dim: usize, confidence: f64) -> (f64, f64) {
    let dof = (runs * dim) as f64;
    let a = 0.5 * (1.0 - confidence);
    (
        chi2_quantile(a, dof) / runs as f64,
        chi2_quantile(1.0 - a, dof) / runs as f64,
    )
}

/// Settling time of one error component: the first sample time `t_s` from which `|e| <=
/// k_sigma * std` holds for at least `hold_s` seconds without a break; `None` if never.
pub fn settling_time(
    t: &[f64],
    error: impl Fn(usize) -> f64,
    std: impl Fn(usize) -> f64,
    k_sigma: f64,
    hold_s: f64,
) -> Option<f64> {
    let mut start: Option<usize> = None;
    for k in 0..t.len() {
        if error(k).abs() <= k_sigma * std(k) {
            let s = *start.get_or_insert(k);
            if t[k] - t[s] >= hold_s {
                return Some(t[s]);
            }
        } else {
            start = None;
        }
    }
    None
}

/// Root mean square of `values`; NaN for an empty iterator.
pub fn rms(values: impl IntoIterator<Item = f64>) -> f64 {
    let (mut sum, mut n) = (0.0, 0usize);
    for v in values {
        sum += v * v;
        n += 1;
    }
    if n == 0 {
        f64::NAN
    } else {
        (sum / n as f64).sqrt()
    }
}
