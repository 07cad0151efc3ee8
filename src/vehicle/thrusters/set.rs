//! [`ThrusterSet`]: the thrusters in use (a whole layout, or the ones that act in one plane)
//! compiled into fixed-size arrays, with every thruster formula: allocation (Eq 4.12),
//! saturation, the first-order response and its exact solution, and power (Eq 5.9-5.10).

use super::power::PowerMap;
use super::thrusts::Thrusts;
use super::MAX_THRUSTERS;
use nalgebra::Vector6;
use std::ops::{Add, Mul, Neg, Sub};

/// The terms of one row of the allocation matrix, grouped by the magnitude of their
/// coefficient: `row(t) = sum_g c_g (sum_{i in g} +-t_i)`. For Eq 4.12's yaw row this is
/// `d (T1 - T2) + h T3`, the thesis' own form, so the generic allocation gives the thesis'
/// numbers to the last bit; and a symmetric layout needs fewer products.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Row {
    /// `(c_g, members, negative)`: bit `i` of `members` is thruster `i` of the set, bit `i` of
    /// `negative` whether its coefficient is `-c_g`.
    groups: [(f64, u16, u16); MAX_THRUSTERS],
    count: usize,
}

impl Row {
    fn new(coefficients: &[f64]) -> Self {
        let mut row = Self::default();
        for (i, &c) in coefficients.iter().enumerate() {
            if c == 0.0 {
                continue;
            }
            let bit = 1u16 << i;
            match row.groups[..row.count]
                .iter_mut()
                .find(|g| g.0.abs() == c.abs())
            {
                Some(g) => {
                    g.1 |= bit;
                    if c != g.0 {
                        g.2 |= bit;
                    }
                }
                None => {
                    row.groups[row.count] = (c, bit, 0);
                    row.count += 1;
                }
            }
        }
        row
    }

    /// `sum_g c_g (sum_{i in g} +-t_i)`, or `zero` for a row no thruster acts on; `t` has a
    /// value for every member.
    #[inline]
    fn apply<S>(&self, t: &[S], zero: S) -> S
    where
        S: Copy + Add<Output = S> + Sub<Output = S> + Neg<Output = S> + Mul<f64, Output = S>,
    {
        let group = |&(c, members, negative): &(f64, u16, u16)| -> S {
            let mut m = members;
            let i = m.trailing_zeros() as usize;
            m &= m - 1;
            let mut s = if negative >> i & 1 == 1 { -t[i] } else { t[i] };
            while m != 0 {
                let i = m.trailing_zeros() as usize;
                m &= m - 1;
                s = if negative >> i & 1 == 1 {
                    s - t[i]
                } else {
                    s + t[i]
                };
            }
            if c == 1.0 {
                s
            } else {
                s * c
            }
        };
        let Some((first, rest)) = self.groups[..self.count].split_first() else {
            return zero;
        };
        rest.iter().fold(group(first), |acc, g| acc + group(g))
    }
}

/// The thrusters in use, compiled (see the module docs). Built by
/// [`super::ThrusterLayout::all`] and [`super::ThrusterLayout::horizontal`]; every slice
/// argument has one value per thruster of the set, in set order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThrusterSet {
    n: usize,
    /// Thrusters of the layout the set is taken from.
    of: usize,
    index: [usize; MAX_THRUSTERS],
    columns: [[f64; 6]; MAX_THRUSTERS],
    rows: [Row; 6],
    lower: [f64; MAX_THRUSTERS],
    upper: [f64; MAX_THRUSTERS],
    time_constant: [f64; MAX_THRUSTERS],
    shared_lag: bool,
    power: [PowerMap; MAX_THRUSTERS],
    effort: [PowerMap; MAX_THRUSTERS],
    /// Every effort map is the thesis' `|T|^1.5` (the power `xi |T|^1.5`).
    thesis_effort: bool,
    /// The set is the first `n` thrusters of the layout, in order.
    prefix: bool,
    xi: f64,
}

/// One thruster as a [`ThrusterSet`] takes it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unit {
    /// Its index in the layout.
    pub index: usize,
    /// Its allocation column `[X, Y, Z, K, M, N]` per newton of thrust.
    pub column: [f64; 6],
    /// Largest reverse thrust, as a magnitude (N).
    pub reverse_max: f64,
    /// Largest forward thrust (N).
    pub forward_max: f64,
    /// Time constant of its first-order response (s); 0 is instantaneous.
    pub time_constant: f64,
    /// Its power map.
    pub power: PowerMap,
}

impl ThrusterSet {
    /// The set of `units` (at most [`MAX_THRUSTERS`]) of a layout of `of` thrusters, whose
    /// effort is measured in units of `xi` (W per unit of effort, [`Self::effort`]).
    pub fn new(units: &[Unit], of: usize, xi: f64) -> Self {
        assert!(
            units.len() <= MAX_THRUSTERS,
            "at most {MAX_THRUSTERS} thrusters"
        );
        let mut s = Self {
            n: units.len(),
            of,
            index: [0; MAX_THRUSTERS],
            columns: [[0.0; 6]; MAX_THRUSTERS],
            rows: [Row::default(); 6],
            lower: [0.0; MAX_THRUSTERS],
            upper: [0.0; MAX_THRUSTERS],
            time_constant: [0.0; MAX_THRUSTERS],
            shared_lag: true,
            power: [PowerMap::symmetric(super::PowerLaw::thesis(xi)); MAX_THRUSTERS],
            effort: [PowerMap::symmetric(super::PowerLaw::thesis(1.0)); MAX_THRUSTERS],
            thesis_effort: false,
            prefix: units.iter().enumerate().all(|(i, u)| u.index == i),
            xi,
        };
        for (i, u) in units.iter().enumerate() {
            s.index[i] = u.index;
            s.columns[i] = u.column;
            s.lower[i] = -u.reverse_max;
            s.upper[i] = u.forward_max;
            s.time_constant[i] = u.time_constant;
            s.power[i] = u.power;
            s.effort[i] = u.power.scaled(xi);
        }
        s.shared_lag = units
            .iter()
            .all(|u| u.time_constant == units[0].time_constant);
        let unit_effort = super::PowerMap::symmetric(super::PowerLaw::thesis(1.0));
        s.thesis_effort = s.effort[..s.n].iter().all(|m| *m == unit_effort);
        for (r, row) in s.rows.iter_mut().enumerate() {
            let c: Vec<f64> = units.iter().map(|u| u.column[r]).collect();
            *row = Row::new(&c);
        }
        s
    }

    /// Number of thrusters in the set.
    #[inline]
    pub fn len(&self) -> usize {
        self.n
    }

    /// Whether the set has no thruster.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// The layout index of thruster `i` of the set.
    #[inline]
    pub fn index(&self, i: usize) -> usize {
        self.index[i]
    }

    /// The allocation columns `[X, Y, Z, K, M, N]` per newton, one per thruster.
    pub fn columns(&self) -> &[[f64; 6]] {
        &self.columns[..self.n]
    }

    /// The thrust range `[lower, upper]` of thruster `i` (N): `-reverse_max` to `forward_max`.
    #[inline]
    pub fn limits(&self, i: usize) -> (f64, f64) {
        (self.lower[i], self.upper[i])
    }

    /// The lowest reverse and the highest forward limit of the set (N): `[-22, 22]` on the
    /// DST-R-100-4.
    pub fn thrust_bounds(&self) -> [f64; 2] {
        let lo = self.lower[..self.n].iter().copied().fold(0.0, f64::min);
        let hi = self.upper[..self.n].iter().copied().fold(0.0, f64::max);
        [lo, hi]
    }

    /// The largest thrust magnitude of any thruster of the set, either direction (N): the
    /// scale of a thrust (the SCP's trust region on the commands).
    pub fn max_thrust(&self) -> f64 {
        (0..self.n)
            .map(|i| self.upper[i].max(-self.lower[i]))
            .fold(0.0, f64::max)
    }

    /// The power scale `xi` of the effort (W per unit, [`Self::effort`]).
    #[inline]
    pub fn xi(&self) -> f64 {
        self.xi
    }

    /// The power map of thruster `i`.
    #[inline]
    pub fn power_map(&self, i: usize) -> &PowerMap {
        &self.power[i]
    }

    /// The power map of thruster `i` divided by `xi`: its effort (Eq 5.11's `|T_i|^1.5` for
    /// the thesis' law).
    #[inline]
    pub fn effort_map(&self, i: usize) -> &PowerMap {
        &self.effort[i]
    }

    /// The generalized force of thrusts `t`, `tau = sum_i column_i T_i` (Eq 4.12 for the
    /// DST-R-100-4), over any number type (the OCP differentiates it); `zero` is the number 0.
    #[inline]
    pub fn tau_of<S>(&self, t: &[S], zero: S) -> [S; 6]
    where
        S: Copy + Add<Output = S> + Sub<Output = S> + Neg<Output = S> + Mul<f64, Output = S>,
    {
        std::array::from_fn(|r| self.rows[r].apply(t, zero))
    }

    /// The generalized force `tau = [X, Y, Z, K, M, N]` of thrusts `t` (Eq 4.12).
    #[inline]
    pub fn tau(&self, t: &[f64]) -> Vector6<f64> {
        Vector6::from(self.tau_of(t, 0.0))
    }

    /// Command `v` of thruster `i` clamped to its range; NaN becomes 0 (a dead command, not a
    /// runaway thruster).
    #[inline]
    pub fn saturate_one(&self, i: usize, v: f64) -> f64 {
        if v.is_nan() {
            0.0
        } else {
            v.clamp(self.lower[i], self.upper[i])
        }
    }

    /// Every command clamped to its thruster's range ([`Self::saturate_one`]; a missing
    /// command is 0).
    pub fn saturate(&self, cmd: &[f64]) -> Thrusts {
        Thrusts::from_fn(self.n, |i| {
            self.saturate_one(i, cmd.get(i).copied().unwrap_or(0.0))
        })
    }

    /// Whether thruster `i` responds instantly (time constant 0).
    #[inline]
    pub fn is_instant(&self, i: usize) -> bool {
        self.time_constant[i] <= 0.0
    }

    /// The weight `e^(-t / tau_i)` of the initial thrust of thruster `i` in the response's
    /// exact solution `t` seconds into a constant command (0 for an instant thruster).
    #[inline]
    pub fn lag_weight(&self, i: usize, t: f64) -> f64 {
        let tc = self.time_constant[i];
        if tc <= 0.0 {
            0.0
        } else {
            (-t / tc).exp()
        }
    }

    /// The weights [`Self::lag_weight`] of every thruster `t` seconds into an interval (one
    /// exponential when the thrusters share their time constant).
    #[inline]
    pub fn lag_weights<const N: usize>(&self, t: f64) -> [f64; N] {
        if self.shared_lag && N > 0 {
            [self.lag_weight(0, t); N]
        } else {
            std::array::from_fn(|i| self.lag_weight(i, t))
        }
    }

    /// The response's exact solution over a constant command, `T(t) = l T0 + (1 - l) T_cmd`
    /// with `l = e^(-t / tau)` ([`Self::lag_weight`]), given the weights `l` of each thruster.
    #[inline]
    pub fn lagged<S>(t0: &[S], cmd: &[S], l: &[f64], out: &mut [S])
    where
        S: Copy + Add<Output = S> + Mul<f64, Output = S>,
    {
        for (((o, a), b), l) in out.iter_mut().zip(t0).zip(cmd).zip(l) {
            *o = *a * *l + *b * (1.0 - *l);
        }
    }

    /// The thrusts `t` seconds into a constant command `cmd` from `t0` (exact solution of the
    /// first-order response).
    pub fn lagged_at(&self, t0: &[f64], cmd: &[f64], t: f64) -> Thrusts {
        let l: [f64; MAX_THRUSTERS] = self.lag_weights(t);
        let mut out = Thrusts::zeros(self.n);
        Self::lagged(&t0[..self.n], &cmd[..self.n], &l[..self.n], &mut out);
        out
    }

    /// Rate of the first-order response `T_dot = (sat(T_cmd) - T) / tau` for actual thrusts
    /// `t` and commands `cmd` (0 for an instant thruster, whose thrust is the saturated
    /// command itself).
    pub fn thrust_rate(&self, t: &[f64], cmd: &[f64]) -> Thrusts {
        let c = self.saturate(cmd);
        Thrusts::from_fn(self.n, |i| {
            if self.is_instant(i) {
                0.0
            } else {
                (c[i] - t[i]) / self.time_constant[i]
            }
        })
    }

    /// One explicit Euler step of the same response over `dt`, clamped at the command
    /// (`T += min(dt / tau, 1) (sat(T_cmd) - T)`): the navigation filter's predictor of the
    /// thrusts ([`crate::nav`]), which follows the commands at its own rate.
    pub fn euler_lag(&self, t: &mut [f64], cmd: &[f64], dt: f64) {
        let c = self.saturate(cmd);
        for (i, ti) in t.iter_mut().enumerate().take(self.n) {
            let k = if self.is_instant(i) {
                1.0
            } else {
                (dt / self.time_constant[i]).min(1.0)
            };
            *ti += k * (c[i] - *ti);
        }
    }

    /// The OCP's effort `sum_i P_i(T_i) / xi` (Eq 5.11: `sum_i |T_i|^1.5` for the thesis' law)
    /// of thrusts `t`, one per thruster of the set.
    #[inline]
    pub fn effort(&self, t: &[f64]) -> f64 {
        if self.thesis_effort {
            let law = super::PowerLaw::thesis(1.0);
            t.iter().map(|v| law.magnitude(*v)).sum()
        } else {
            t.iter()
                .zip(&self.effort[..self.n])
                .map(|(v, m)| m.power(*v))
                .sum()
        }
    }

    /// Electrical power of all thrusters, `sum_i P_i(T_i)` (W), Eq 5.10, as `xi` times the
    /// effort.
    #[inline]
    pub fn power(&self, t: &[f64]) -> f64 {
        self.xi * self.effort(t)
    }

    /// Which rows of `[X, Y, Z, K, M, N]` the set controls independently: taken in the order
    /// `X, Y, Z, N, K, M`, a row counts if some thruster acts on it and it is not a linear
    /// combination of the rows counted before it (Gram-Schmidt on the rows of the allocation
    /// matrix). A row some thruster acts on that does not count is coupled to others.
    pub fn independent_rows(&self) -> [bool; 6] {
        let mut basis: Vec<Vec<f64>> = Vec::new();
        let mut out = [false; 6];
        for r in [0, 1, 2, 5, 3, 4] {
            let mut v: Vec<f64> = self.columns().iter().map(|c| c[r]).collect();
            let norm0 = v.iter().map(|x| x * x).sum::<f64>().sqrt();
            if norm0 == 0.0 {
                continue;
            }
            for b in &basis {
                let dot: f64 = v.iter().zip(b).map(|(x, y)| x * y).sum();
                v.iter_mut().zip(b).for_each(|(x, y)| *x -= dot * y);
            }
            let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
            if norm > 1e-9 * norm0 {
                basis.push(v.iter().map(|x| x / norm).collect());
                out[r] = true;
            }
        }
        out
    }

    /// Whether some thruster acts on row `r` of `[X, Y, Z, K, M, N]`.
    pub fn acts_on(&self, r: usize) -> bool {
        self.columns().iter().any(|c| c[r] != 0.0)
    }

    /// The thrusts of the set placed in layout order (thrusters outside the set at 0).
    pub fn expand(&self, t: &[f64]) -> Thrusts {
        let mut out = Thrusts::zeros(self.of);
        for (i, v) in t.iter().enumerate().take(self.n) {
            out[self.index[i]] = *v;
        }
        out
    }

    /// The set's thrusts out of thrusts in layout order (a missing one is 0).
    #[inline]
    pub fn compact(&self, t: &[f64]) -> Thrusts {
        if self.prefix && t.len() >= self.n {
            Thrusts::from_slice(&t[..self.n])
        } else {
            Thrusts::from_fn(self.n, |i| t.get(self.index[i]).copied().unwrap_or(0.0))
        }
    }
}
