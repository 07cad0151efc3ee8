//! Forward-mode dual numbers for exact Jacobians of the OCP's interval map.
//!
//! A [`Dual<N>`] carries a value and its `N` partial derivatives; every arithmetic operation
//! applies the chain rule, so a model written once over the [`Scalar`] trait gives its value
//! (with `f64`) and its exact Jacobian (with `Dual<N>`, one column per seeded input) from the same
//! code. The derivatives are exact up to rounding, not finite differences.
//!
//! Why not the `num-dual` crate: its releases that build here depend on nalgebra 0.33, the
//! project uses 0.34, and the OCP needs only `+ - * /`, `sin`, `cos`, `exp`, `abs` and `sqrt` on
//! fixed-size gradients, which this module gives in about a hundred lines with stack arrays (no
//! allocation in the hot loop). A test checks every operation against finite differences.

use std::ops::{Add, Div, Mul, Neg, Sub};

/// What the OCP's model needs from a number: `f64` and [`Dual`] implement it.
pub trait Scalar:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Add<f64, Output = Self>
    + Mul<f64, Output = Self>
{
    /// A constant (zero derivatives).
    fn cst(v: f64) -> Self;
    /// The value.
    fn re(self) -> f64;
    /// Sine.
    fn sin(self) -> Self;
    /// Cosine.
    fn cos(self) -> Self;
    /// `e^x`.
    fn exp(self) -> Self;
    /// Absolute value (derivative `sign(x)`, 0 at 0).
    fn abs(self) -> Self;
    /// Whether a product with a constant zero is worth skipping: true where a product costs
    /// a derivative vector (dual numbers), false for `f64`, whose dense loops vectorize. Adding
    /// `x * 0.0` leaves a sum unchanged, so the values are the same either way.
    const SKIP_ZEROS: bool = true;
}

impl Scalar for f64 {
    const SKIP_ZEROS: bool = false;
    fn cst(v: f64) -> Self {
        v
    }
    fn re(self) -> f64 {
        self
    }
    fn sin(self) -> Self {
        f64::sin(self)
    }
    fn cos(self) -> Self {
        f64::cos(self)
    }
    fn exp(self) -> Self {
        f64::exp(self)
    }
    fn abs(self) -> Self {
        f64::abs(self)
    }
}

/// A thrust as the model's rates take it: a number of the model's type, whose derivatives
/// count (the Jacobian's thrust columns), or a thrust [`Held`] constant (the local derivatives
/// over the states, most of the interval map's evaluations), whose products with the model's
/// coefficients are plain numbers.
pub trait Thrust<S: Scalar>: Copy {
    /// `acc + self c`.
    fn add_times(self, acc: S, c: f64) -> S;
    /// As a number of the model's type.
    fn scalar(self) -> S;
}

impl<S: Scalar> Thrust<S> for S {
    #[inline(always)]
    fn add_times(self, acc: S, c: f64) -> S {
        acc + self * c
    }
    #[inline(always)]
    fn scalar(self) -> S {
        self
    }
}

/// A thrust held constant (zero derivatives): the same values as `S::cst(t)`, without the
/// products and sums of its zero derivatives (only the value of `acc + t c` changes).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Held(pub f64);

impl<S: Scalar> Thrust<S> for Held {
    #[inline(always)]
    fn add_times(self, acc: S, c: f64) -> S {
        acc + self.0 * c
    }
    #[inline(always)]
    fn scalar(self) -> S {
        S::cst(self.0)
    }
}

/// A value with `N` partial derivatives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dual<const N: usize> {
    /// The value.
    pub v: f64,
    /// The partial derivatives.
    pub d: [f64; N],
}

impl<const N: usize> Dual<N> {
    /// The input variable number `i` with value `v` (derivative 1 in slot `i`).
    #[inline(always)]
    pub fn var(v: f64, i: usize) -> Self {
        let mut d = [0.0; N];
        d[i] = 1.0;
        Self { v, d }
    }

    /// `f(v)` with derivative `df(v)`, by the chain rule.
    #[inline(always)]
    fn chain(self, f: f64, df: f64) -> Self {
        Self {
            v: f,
            d: self.d.map(|x| df * x),
        }
    }
}

impl<const N: usize> Add for Dual<N> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Self {
            v: self.v + o.v,
            d: std::array::from_fn(|i| self.d[i] + o.d[i]),
        }
    }
}

impl<const N: usize> Sub for Dual<N> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Self {
            v: self.v - o.v,
            d: std::array::from_fn(|i| self.d[i] - o.d[i]),
        }
    }
}

#[allow(clippy::suspicious_arithmetic_impl)] // the product rule: (a b)' = a' b + a b'
impl<const N: usize> Mul for Dual<N> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        Self {
            v: self.v * o.v,
            d: std::array::from_fn(|i| self.d[i] * o.v + self.v * o.d[i]),
        }
    }
}

impl<const N: usize> Div for Dual<N> {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        let inv = 1.0 / o.v;
        let v = self.v * inv;
        Self {
            v,
            d: std::array::from_fn(|i| (self.d[i] - v * o.d[i]) * inv),
        }
    }
}

impl<const N: usize> Neg for Dual<N> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Self {
            v: -self.v,
            d: self.d.map(|x| -x),
        }
    }
}

impl<const N: usize> Add<f64> for Dual<N> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: f64) -> Self {
        Self {
            v: self.v + o,
            d: self.d,
        }
    }
}

impl<const N: usize> Mul<f64> for Dual<N> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: f64) -> Self {
        Self {
            v: self.v * o,
            d: self.d.map(|x| x * o),
        }
    }
}

impl<const N: usize> Scalar for Dual<N> {
    #[inline(always)]
    fn cst(v: f64) -> Self {
        Self { v, d: [0.0; N] }
    }
    #[inline(always)]
    fn re(self) -> f64 {
        self.v
    }
    #[inline(always)]
    fn sin(self) -> Self {
        let (s, c) = self.v.sin_cos();
        self.chain(s, c)
    }
    #[inline(always)]
    fn cos(self) -> Self {
        let (s, c) = self.v.sin_cos();
        self.chain(c, -s)
    }
    #[inline(always)]
    fn exp(self) -> Self {
        let e = self.v.exp();
        self.chain(e, e)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        let sign = sign(self.v);
        self.chain(self.v.abs(), sign)
    }
}

/// A value with `P` partial derivatives and its `P x P` second derivatives (a hyper-dual
/// number, truncated Taylor arithmetic of order two): the local Hessians of the plant's rate
/// function ([`super::sensitivity`]). Every operation applies the second-order chain rule
/// `(f o a)'' = f'(a) a'' + f''(a) a' a'^T`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HyperDual<const P: usize> {
    /// The value.
    pub v: f64,
    /// The partial derivatives.
    pub d: [f64; P],
    /// The second partial derivatives: their upper triangle `h[i][j]`, `i <= j`, each entry
    /// computed once; the entries below the diagonal stay zero ([`HyperDual::hessian`] gives
    /// the symmetric matrix; docs/decisions.md, D148).
    pub h: [[f64; P]; P],
}

/// The `P x P` array of `f(i, j)` on and above the diagonal, zero below it.
#[inline(always)]
fn upper<const P: usize>(f: impl Fn(usize, usize) -> f64) -> [[f64; P]; P] {
    std::array::from_fn(|i| std::array::from_fn(|j| if i <= j { f(i, j) } else { 0.0 }))
}

impl<const P: usize> HyperDual<P> {
    /// The input variable number `i` with value `v`.
    #[inline(always)]
    pub fn var(v: f64, i: usize) -> Self {
        let mut d = [0.0; P];
        d[i] = 1.0;
        Self {
            v,
            d,
            h: [[0.0; P]; P],
        }
    }

    /// The symmetric matrix of the second partial derivatives (the upper triangle mirrored).
    pub fn hessian(&self) -> [[f64; P]; P] {
        std::array::from_fn(|i| std::array::from_fn(|j| self.h[i.min(j)][i.max(j)]))
    }

    /// `f(v)` with derivatives `df(v)`, `d2f(v)`.
    #[inline(always)]
    fn chain(self, f: f64, df: f64, d2f: f64) -> Self {
        let a = &self;
        Self {
            v: f,
            d: a.d.map(|x| df * x),
            h: upper(|i, j| df * a.h[i][j] + d2f * a.d[i] * a.d[j]),
        }
    }

    /// `1 / self`.
    #[inline(always)]
    fn recip(self) -> Self {
        let inv = 1.0 / self.v;
        self.chain(inv, -inv * inv, 2.0 * inv * inv * inv)
    }
}

impl<const P: usize> Add for HyperDual<P> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Self {
            v: self.v + o.v,
            d: std::array::from_fn(|i| self.d[i] + o.d[i]),
            h: upper(|i, j| self.h[i][j] + o.h[i][j]),
        }
    }
}

impl<const P: usize> Sub for HyperDual<P> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        self + (-o)
    }
}

#[allow(clippy::suspicious_arithmetic_impl)] // the product rule to second order
impl<const P: usize> Mul for HyperDual<P> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        let (a, b) = (&self, &o);
        Self {
            v: a.v * b.v,
            d: std::array::from_fn(|i| a.d[i] * b.v + a.v * b.d[i]),
            h: upper(|i, j| a.h[i][j] * b.v + a.v * b.h[i][j] + a.d[i] * b.d[j] + a.d[j] * b.d[i]),
        }
    }
}

#[allow(clippy::suspicious_arithmetic_impl)] // a / b = a * (1 / b)
impl<const P: usize> Div for HyperDual<P> {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        self * o.recip()
    }
}

impl<const P: usize> Neg for HyperDual<P> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        self * -1.0
    }
}

impl<const P: usize> Add<f64> for HyperDual<P> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: f64) -> Self {
        Self {
            v: self.v + o,
            ..self
        }
    }
}

impl<const P: usize> Mul<f64> for HyperDual<P> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: f64) -> Self {
        Self {
            v: self.v * o,
            d: self.d.map(|x| x * o),
            h: upper(|i, j| self.h[i][j] * o),
        }
    }
}

impl<const P: usize> Scalar for HyperDual<P> {
    #[inline(always)]
    fn cst(v: f64) -> Self {
        Self {
            v,
            d: [0.0; P],
            h: [[0.0; P]; P],
        }
    }
    #[inline(always)]
    fn re(self) -> f64 {
        self.v
    }
    #[inline(always)]
    fn sin(self) -> Self {
        let (s, c) = self.v.sin_cos();
        self.chain(s, c, -s)
    }
    #[inline(always)]
    fn cos(self) -> Self {
        let (s, c) = self.v.sin_cos();
        self.chain(c, -s, -c)
    }
    #[inline(always)]
    fn exp(self) -> Self {
        let e = self.v.exp();
        self.chain(e, e, e)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        let sign = sign(self.v);
        self.chain(self.v.abs(), sign, 0.0)
    }
}

/// The derivative of `|v|`: `sign(v)`, 0 at 0 (unlike `f64::signum`, which gives +-1 there).
fn sign(v: f64) -> f64 {
    if v > 0.0 {
        1.0
    } else if v < 0.0 {
        -1.0
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A function using every operation, written once over `Scalar`.
    fn f<S: Scalar>(x: S, y: S) -> S {
        let a = x * y + x.sin() * 2.0 - y.cos() + (x * 0.3).exp();
        let b = (x - y).abs() * x + S::cst(1.5);
        -(a / (b + 2.0)) + x * x * x
    }

    #[test]
    fn dual_derivatives_match_central_differences() {
        for &(x, y) in &[(0.7, -1.3), (-2.1, 0.4), (1.9, 2.5)] {
            let d = f(Dual::<2>::var(x, 0), Dual::<2>::var(y, 1));
            assert!((d.v - f(x, y)).abs() < 1e-14 * (1.0 + d.v.abs()));
            let h = 1e-6;
            let fx = (f(x + h, y) - f(x - h, y)) / (2.0 * h);
            let fy = (f(x, y + h) - f(x, y - h)) / (2.0 * h);
            assert!((d.d[0] - fx).abs() < 1e-7 * (1.0 + fx.abs()), "{d:?} {fx}");
            assert!((d.d[1] - fy).abs() < 1e-7 * (1.0 + fy.abs()), "{d:?} {fy}");
        }
    }

    #[test]
    fn hyper_dual_second_derivatives_match_central_differences() {
        for &(x, y) in &[(0.7, -1.3), (-2.1, 0.4), (1.9, 2.5)] {
            let d = f(HyperDual::<2>::var(x, 0), HyperDual::<2>::var(y, 1));
            let hess = d.hessian();
            let first = f(Dual::<2>::var(x, 0), Dual::<2>::var(y, 1));
            assert!((d.v - f(x, y)).abs() < 1e-14 * (1.0 + d.v.abs()));
            for i in 0..2 {
                assert!((d.d[i] - first.d[i]).abs() < 1e-12 * (1.0 + first.d[i].abs()));
            }
            let e = 1e-5;
            let grad = |x: f64, y: f64| f(Dual::<2>::var(x, 0), Dual::<2>::var(y, 1)).d;
            let (gxp, gxm) = (grad(x + e, y), grad(x - e, y));
            let (gyp, gym) = (grad(x, y + e), grad(x, y - e));
            for j in 0..2 {
                let fx = (gxp[j] - gxm[j]) / (2.0 * e);
                let fy = (gyp[j] - gym[j]) / (2.0 * e);
                assert!(
                    (hess[0][j] - fx).abs() < 1e-6 * (1.0 + fx.abs()),
                    "{d:?} {fx}"
                );
                assert!(
                    (hess[1][j] - fy).abs() < 1e-6 * (1.0 + fy.abs()),
                    "{d:?} {fy}"
                );
            }
        }
    }
}
