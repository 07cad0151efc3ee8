//! The force distribution law (Sec 4.4.1, Eq 4.17-4.18): commanded forces to thrusts T1..T4.
//!
//! The thesis' rules, and how they are read here:
//!
//! * Sway force `Y` goes to the lateral thruster only, `T3 = Y`; heave force `Z` to the vertical
//!   thruster, `T4 = Z`. The forward thrusters never produce sway, and T3 never produces yaw on
//!   purpose: its side effect `h T3` on the yaw moment (Eq 4.12) is cancelled by the forward pair.
//! * Surge force `X` and yaw moment `N` go to the forward pair. Eq 4.12 gives
//!   `X = T1 + T2`, `N = d (T1 - T2) + h T3`, hence the common mode `s = X / 2` and the half
//!   differential `delta = (N - h T3) / (2 d)`, `T1 = s + delta`, `T2 = s - delta`.
//!   Only surge: `T1 = T2`; only yaw: `T1 = -T2`; both: different thrusts with `T1 > T2` for a
//!   clockwise (positive NED yaw rate) turn: the three cases of Sec 4.4.1.
//! * **Eq 4.17 maps rpm, we map thrust.** The thesis assumes "thruster rpm is proportional with
//!   generated force", so `T1_rpm = k`, `T2_rpm = k - Gamma k` is the same law in thrust:
//!   `T1 = k`, `T2 = (1 - Gamma) k`. With `k` at most the thrust limit `T_max`, the differential
//!   `T1 - T2 = Gamma k` is at most `Gamma T_max`. We therefore read the **thruster weight**
//!   `Gamma` (0 < Gamma < 2, Eq 4.18) as the cap on the differential thrust,
//!   `|T1 - T2| <= Gamma T_max`, i.e. the yaw authority `|N - h T3| <= d Gamma T_max`. A smaller
//!   Gamma gives a smaller yaw moment, a slower turn and a larger turning circle (Sec 4.4.1:
//!   "the diameter of circle is inversely proportional with thruster weight"; Fig 5.2). The limit
//!   `Gamma = 2` is the unrestricted pair (`T2 = -T1` at full differential), the default.
//! * **Priority when the thrusters saturate: yaw first, then surge.** The yaw moment is kept
//!   (up to the Gamma cap and the thruster limit), and the surge force is reduced to what the
//!   forward pair has left, `|s| <= T_max - |delta|`. A saturated surge request therefore never
//!   costs heading control, which is what keeps LOS guidance on its line; the surge loop sees the
//!   reduced limit as its own output limit, so its integral does not wind up
//!   ([`crate::control::pid`]). With one surge component, reducing `X` is the same as scaling it.
//!
//! [`distribute`] is the stand-alone law; [`crate::control::Autopilot`] applies the same limits
//! inside its loops.

use crate::vehicle::params::ThrusterParams;
use serde::{Deserialize, Serialize};

/// Commanded generalized forces of the autopilots: surge force, sway force, heave force (N) and
/// yaw moment (N m).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Forces {
    /// Surge force `X` (N).
    pub x: f64,
    /// Sway force `Y` (N).
    pub y: f64,
    /// Heave force `Z` (N).
    pub z: f64,
    /// Yaw moment `N` (N m).
    pub n: f64,
}

/// The geometry and limits the distribution law needs (a copy of [`ThrusterParams`]' fields).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Geometry {
    /// Yaw arm of the forward thrusters `d` (m), Eq 4.12.
    pub d: f64,
    /// Yaw arm of the lateral thruster `h` (m), Eq 4.12.
    pub h: f64,
    /// Thrust limit per thruster (N).
    pub t_max: f64,
}

impl From<&ThrusterParams> for Geometry {
    fn from(p: &ThrusterParams) -> Self {
        Self {
            d: p.d,
            h: p.h,
            t_max: p.t_max,
        }
    }
}

/// The default thruster weight: the unrestricted limit of Eq 4.18.
pub const GAMMA_UNRESTRICTED: f64 = 2.0;

/// `true` if `gamma` is a valid thruster weight, `0 < Gamma <= 2` (Eq 4.18 plus its limit 2).
pub fn valid_gamma(gamma: f64) -> bool {
    gamma.is_finite() && gamma > 0.0 && gamma <= 2.0
}

impl Geometry {
    /// Yaw authority of the forward pair under thruster weight `gamma`: `d Gamma T_max` (N m).
    pub fn yaw_authority(&self, gamma: f64) -> f64 {
        self.d * gamma.clamp(0.0, 2.0) * self.t_max
    }
}

/// The force distribution law (see the module docs): forces to thrust commands `[T1..T4]`,
/// every one within `[-T_max, T_max]`, with yaw moment preserved before surge force.
pub fn distribute(g: &Geometry, gamma: f64, f: &Forces) -> [f64; 4] {
    let clean = |v: f64| if v.is_finite() { v } else { 0.0 };
    let t3 = clean(f.y).clamp(-g.t_max, g.t_max);
    let t4 = clean(f.z).clamp(-g.t_max, g.t_max);
    let auth = g.yaw_authority(gamma);
    let n_fwd = (clean(f.n) - g.h * t3).clamp(-auth, auth);
    let delta = n_fwd / (2.0 * g.d);
    let s_max = (g.t_max - delta.abs()).max(0.0);
    let s = (clean(f.x) / 2.0).clamp(-s_max, s_max);
    [s + delta, s - delta, t3, t4]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vehicle::thrusters::allocation;
    use crate::vehicle::VehicleParams;

    fn geo() -> (Geometry, ThrusterParams) {
        let p = VehicleParams::dst_r100_4().thrusters;
        ((&p).into(), p)
    }

    #[test]
    fn unsaturated_forces_are_reproduced_exactly() {
        let (g, p) = geo();
        let f = Forces {
            x: 10.0,
            y: 5.0,
            z: -3.0,
            n: 1.0,
        };
        let t = distribute(&g, 2.0, &f);
        let tau = allocation(&p, &t);
        assert!((tau[0] - 10.0).abs() < 1e-12);
        assert!((tau[1] - 5.0).abs() < 1e-12);
        assert!((tau[2] + 3.0).abs() < 1e-12);
        assert!((tau[5] - 1.0).abs() < 1e-12);
    }

    #[test]
    fn the_three_cases_of_sec_4_4_1() {
        let (g, _) = geo();
        let t = distribute(
            &g,
            2.0,
            &Forces {
                x: 20.0,
                ..Default::default()
            },
        );
        assert_eq!(t[0], t[1]);
        let t = distribute(
            &g,
            2.0,
            &Forces {
                n: 1.0,
                ..Default::default()
            },
        );
        assert_eq!(t[0], -t[1]);
        let t = distribute(
            &g,
            2.0,
            &Forces {
                x: 20.0,
                n: 0.5,
                y: 0.0,
                z: 0.0,
            },
        );
        assert!(t[0] > t[1] && t[1] > 0.0, "clockwise turn: T1 > T2 ({t:?})");
    }

    #[test]
    fn saturation_keeps_yaw_and_reduces_surge() {
        let (g, p) = geo();
        let f = Forces {
            x: 44.0,
            n: 1.9,
            y: 0.0,
            z: 0.0,
        };
        let t = distribute(&g, 2.0, &f);
        assert!(t.iter().all(|v| v.abs() <= 22.0 + 1e-12));
        let tau = allocation(&p, &t);
        assert!((tau[5] - 1.9).abs() < 1e-12, "yaw kept: {}", tau[5]);
        assert!(tau[0] < 44.0 && tau[0] > 20.0, "surge reduced: {}", tau[0]);
    }

    #[test]
    fn gamma_caps_the_differential_thrust() {
        let (g, _) = geo();
        let t = distribute(
            &g,
            0.5,
            &Forces {
                x: 10.0,
                n: 4.0,
                y: 0.0,
                z: 0.0,
            },
        );
        assert!((t[0] - t[1] - 0.5 * 22.0).abs() < 1e-12, "{t:?}");
    }

    #[test]
    fn lateral_thruster_yaw_is_cancelled() {
        let (g, p) = geo();
        let t = distribute(
            &g,
            2.0,
            &Forces {
                y: 10.0,
                ..Default::default()
            },
        );
        assert!(allocation(&p, &t)[5].abs() < 1e-12);
    }

    #[test]
    fn nan_forces_give_zero_thrust() {
        let (g, _) = geo();
        let nan = f64::NAN;
        let t = distribute(
            &g,
            2.0,
            &Forces {
                x: nan,
                y: nan,
                z: nan,
                n: nan,
            },
        );
        assert_eq!(t, [0.0; 4]);
    }
}
