//! Electrical power against thrust: a power law per direction (Eq 5.9-5.10 in the thesis'
//! form `xi |T|^1.5`).

use serde::{Deserialize, Serialize};

/// `P = c |T|^p` (W) for a thrust `T` (N) in one direction.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PowerLaw {
    /// `c` (W / N^p).
    pub coefficient: f64,
    /// `p`, in `(1, 3]`: above 1 the law is strictly convex, so the OCP's subproblems keep it
    /// exactly as a power cone (`s >= |T|^p` is the cone of exponent `1 / p`).
    pub exponent: f64,
}

/// The thesis' exponent of Eq 5.9-5.10.
pub const THESIS_EXPONENT: f64 = 1.5;

/// The exponents a [`PowerLaw`] may have: `(1, MAX_EXPONENT]`.
pub const MAX_EXPONENT: f64 = 3.0;

impl PowerLaw {
    /// The thesis' law `xi |T|^1.5` (Eq 5.9-5.10).
    pub fn thesis(xi: f64) -> Self {
        Self {
            coefficient: xi,
            exponent: THESIS_EXPONENT,
        }
    }

    /// `|T|^p`. For the thesis' `p = 1.5` as `|T| sqrt(|T|)`: the same value to rounding as
    /// `powf(1.5)`, and several times cheaper in the closed loop that evaluates it at every
    /// step.
    #[inline]
    pub fn magnitude(&self, t: f64) -> f64 {
        let a = t.abs();
        if self.exponent == THESIS_EXPONENT {
            a * a.sqrt()
        } else {
            a.powf(self.exponent)
        }
    }
}

/// Power against thrust by direction: `forward` for `T >= 0`, `reverse` for `T < 0`. Real
/// thrusters draw more in reverse for the same thrust (their propellers are shaped for one
/// direction); both laws convex, so the map is convex too (both branches are 0 at `T = 0`
/// and increasing in `|T|`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PowerMap {
    /// For `T >= 0`.
    pub forward: PowerLaw,
    /// For `T < 0`.
    pub reverse: PowerLaw,
}

impl PowerMap {
    /// The same law in both directions.
    pub fn symmetric(law: PowerLaw) -> Self {
        Self {
            forward: law,
            reverse: law,
        }
    }

    /// Whether both directions have the same law.
    pub fn is_symmetric(&self) -> bool {
        self.forward == self.reverse
    }

    /// The law of thrust `t`'s direction.
    #[inline]
    pub fn law(&self, t: f64) -> &PowerLaw {
        if t >= 0.0 {
            &self.forward
        } else {
            &self.reverse
        }
    }

    /// Electrical power (W) at thrust `t` (N).
    pub fn power(&self, t: f64) -> f64 {
        let law = self.law(t);
        law.coefficient * law.magnitude(t)
    }

    /// The same map with every coefficient divided by `scale` (the OCP's effort, power in
    /// units of `scale`; [`super::ThrusterSet::effort`]).
    pub fn scaled(&self, scale: f64) -> Self {
        let s = |l: PowerLaw| PowerLaw {
            coefficient: l.coefficient / scale,
            exponent: l.exponent,
        };
        Self {
            forward: s(self.forward),
            reverse: s(self.reverse),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_thesis_law_is_xi_times_thrust_to_the_1_5_in_both_directions() {
        let m = PowerMap::symmetric(PowerLaw::thesis(0.5));
        for t in [-22.0, -3.0, 0.0, 0.7, 16.0] {
            let want = 0.5 * f64::abs(t).powf(1.5);
            assert!((m.power(t) - want).abs() <= 1e-14 * (1.0 + want), "{t}");
        }
    }

    #[test]
    fn each_direction_has_its_own_law() {
        let m = PowerMap {
            forward: PowerLaw {
                coefficient: 2.0,
                exponent: 1.4,
            },
            reverse: PowerLaw {
                coefficient: 3.0,
                exponent: 1.6,
            },
        };
        assert!(!m.is_symmetric());
        assert!((m.power(4.0) - 2.0 * 4f64.powf(1.4)).abs() < 1e-12);
        assert!((m.power(-4.0) - 3.0 * 4f64.powf(1.6)).abs() < 1e-12);
        assert_eq!(m.power(0.0), 0.0);
        let e = m.scaled(2.0);
        assert!((e.power(-4.0) * 2.0 - m.power(-4.0)).abs() < 1e-12);
    }
}
