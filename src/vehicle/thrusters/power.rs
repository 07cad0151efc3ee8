//! Electrical power against thrust: a power law per direction (Eq 5.9-5.10 in the thesis'
//! form `xi |T|^1.5`), and its fit to bench data ([`PowerLaw::fit`]: the T200's, data/t200/,
//! docs/parameters.md; docs/decisions.md, D90).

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

/// A [`PowerLaw`] fitted to measured points (thrust, power), with its relative errors over the
/// points it was fitted to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PowerFit {
    /// The law.
    pub law: PowerLaw,
    /// Points fitted.
    pub points: usize,
    /// Their thrust range `[lowest, highest]` (N).
    pub thrust_range: [f64; 2],
    /// Largest `|c T^p - P| / P` over them.
    pub max_relative_error: f64,
    /// Root mean square of `(c T^p - P) / P` over them.
    pub rms_relative_error: f64,
}

impl PowerLaw {
    /// The law `P = c |T|^p` closest to the measured `(thrust, power)` points of one direction
    /// (N, W; thrust by magnitude) whose thrust is at least `low_fraction` of the largest and
    /// whose power is positive: least squares on the relative error `(c T^p - P) / P`, one
    /// weight per point, by Gauss-Newton with Levenberg's damping from the log-log line. Below
    /// `low_fraction` bench data are coarse (current in 0.05-0.1 A steps, dead band), so they
    /// are left out. `None` with fewer than two such points of different thrust.
    pub fn fit(points: &[(f64, f64)], low_fraction: f64) -> Option<PowerFit> {
        let t_max = points.iter().map(|p| p.0.abs()).fold(0.0, f64::max);
        let pts: Vec<(f64, f64)> = points
            .iter()
            .map(|&(t, p)| (t.abs(), p))
            .filter(|&(t, p)| t >= low_fraction * t_max && t > 0.0 && p > 0.0)
            .collect();
        let lo = pts.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
        if pts.len() < 2 || lo == t_max {
            return None;
        }
        let (mut a, mut p) = log_log_line(&pts);
        let cost = |a: f64, p: f64| -> f64 {
            pts.iter()
                .map(|&(t, w)| (a.exp() * t.powf(p) / w - 1.0).powi(2))
                .sum()
        };
        let mut mu = 1e-3;
        for _ in 0..200 {
            // Normal equations of r_i = e^a T^p / P - 1: dr/da = r + 1, dr/dp = (r + 1) ln T.
            let (mut h00, mut h01, mut h11, mut g0, mut g1) = (0.0, 0.0, 0.0, 0.0, 0.0);
            for &(t, w) in &pts {
                let q = a.exp() * t.powf(p) / w;
                let (ja, jp) = (q, q * t.ln());
                (g0, g1) = (g0 + ja * (q - 1.0), g1 + jp * (q - 1.0));
                (h00, h01, h11) = (h00 + ja * ja, h01 + ja * jp, h11 + jp * jp);
            }
            let (h00, h11) = (h00 * (1.0 + mu), h11 * (1.0 + mu));
            let det = h00 * h11 - h01 * h01;
            let da = -(h11 * g0 - h01 * g1) / det;
            let dp = -(h00 * g1 - h01 * g0) / det;
            if cost(a + da, p + dp) < cost(a, p) {
                (a, p, mu) = (a + da, p + dp, mu * 0.3);
                if da.abs() < 1e-13 && dp.abs() < 1e-13 {
                    break;
                }
            } else {
                mu *= 10.0;
            }
        }
        let law = PowerLaw {
            coefficient: a.exp(),
            exponent: p,
        };
        let (max, rms) = law.relative_errors(&pts);
        Some(PowerFit {
            law,
            points: pts.len(),
            thrust_range: [lo, t_max],
            max_relative_error: max,
            rms_relative_error: rms,
        })
    }

    /// The largest and the root-mean-square relative error `(c |T|^p - P) / P` of the law over
    /// `(thrust, power)` points (N, W).
    pub fn relative_errors(&self, points: &[(f64, f64)]) -> (f64, f64) {
        let rel: Vec<f64> = points
            .iter()
            .map(|&(t, w)| (self.coefficient * self.magnitude(t) - w) / w)
            .collect();
        let max = rel.iter().fold(0.0, |m: f64, r| m.max(r.abs()));
        let rms = (rel.iter().map(|r| r * r).sum::<f64>() / rel.len() as f64).sqrt();
        (max, rms)
    }
}

/// `(ln c, p)` of the least-squares line `ln P = ln c + p ln T` through `points`.
fn log_log_line(points: &[(f64, f64)]) -> (f64, f64) {
    let n = points.len() as f64;
    let (mut sx, mut sy, mut sxx, mut sxy) = (0.0, 0.0, 0.0, 0.0);
    for &(t, w) in points {
        let (x, y) = (t.ln(), w.ln());
        (sx, sy, sxx, sxy) = (sx + x, sy + y, sxx + x * x, sxy + x * y);
    }
    let p = (n * sxy - sx * sy) / (n * sxx - sx * sx);
    ((sy - p * sx) / n, p)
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
    fn the_fit_recovers_a_law_from_its_own_points_and_leaves_out_the_low_end() {
        let truth = PowerLaw {
            coefficient: 0.8,
            exponent: 1.6,
        };
        let mut pts: Vec<(f64, f64)> = (1..=40)
            .map(|k| {
                let t = 1.25 * f64::from(k);
                (t, truth.coefficient * truth.magnitude(t))
            })
            .collect();
        // A wrong point below 10 % of the range: not fitted.
        pts.push((2.0, 100.0));
        let f = PowerLaw::fit(&pts, 0.1).unwrap();
        assert!((f.law.coefficient - 0.8).abs() < 1e-9, "{f:?}");
        assert!((f.law.exponent - 1.6).abs() < 1e-10, "{f:?}");
        assert!(f.max_relative_error < 1e-9);
        assert_eq!((f.points, f.thrust_range), (37, [5.0, 50.0]));
        assert!(PowerLaw::fit(&[(3.0, 1.0)], 0.1).is_none());
    }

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
