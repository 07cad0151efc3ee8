//! The thesis' force distribution law in closed form (Sec 4.4.1, Eq 4.17-4.18): commanded forces
//! to thrusts T1..T4 of a layout of the DST-R-100-4's shape ([`Geometry::of`]).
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
//! [`distribute`] is the stand-alone law; [`Geometry::range`] gives each loop of
//! [`crate::control::Autopilot`] the same limits inside its loops ([`super::Allocator`]).

use super::{Dof, Forces};
use crate::vehicle::thrusters::ThrusterLayout;

/// The geometry and limits the distribution law needs, read off a layout of the
/// DST-R-100-4's shape.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Geometry {
    /// Yaw arm of the forward thrusters `d` (m), Eq 4.12.
    pub d: f64,
    /// Yaw arm of the lateral thruster `h` (m), Eq 4.12.
    pub h: f64,
    /// Thrust limit per thruster (N).
    pub t_max: f64,
}

impl Geometry {
    /// The geometry of `layout` if it has the DST-R-100-4's shape, in its order: allocation
    /// columns `[1, 0, 0, 0, 0, d]`, `[1, 0, 0, 0, 0, -d]` (`d > 0`), `[0, 1, 0, 0, 0, h]` and
    /// `[0, 0, 1, 0, 0, 0]`, and one limit for every thruster in both directions; `None`
    /// otherwise (the general allocator then distributes).
    pub fn of(layout: &ThrusterLayout) -> Option<Self> {
        let set = layout.all();
        let c = set.columns();
        if c.len() != 4 {
            return None;
        }
        let t_max = set.limits(0).1;
        let one_limit = (0..4).all(|i| set.limits(i) == (-t_max, t_max));
        let (d, h) = (c[0][5], c[2][5]);
        let shape = [
            [1.0, 0.0, 0.0, 0.0, 0.0, d],
            [1.0, 0.0, 0.0, 0.0, 0.0, -d],
            [0.0, 1.0, 0.0, 0.0, 0.0, h],
            [0.0, 0.0, 1.0, 0.0, 0.0, 0.0],
        ];
        (one_limit && d > 0.0 && c == shape.as_slice()).then_some(Self { d, h, t_max })
    }

    /// Yaw authority of the forward pair under thruster weight `gamma`: `d Gamma T_max` (N m).
    #[inline]
    pub fn yaw_authority(&self, gamma: f64) -> f64 {
        self.d * gamma.clamp(0.0, 2.0) * self.t_max
    }

    /// The range of `dof` with the forces of `f` before it in the priority order set (the
    /// module docs): `+-T_max` for sway and heave, the yaw authority about the lateral
    /// thruster's moment `h Y`, and for surge what the forward pair has left after the yaw
    /// differential, `+-2 (T_max - |delta|)`.
    #[inline]
    pub fn range(&self, f: &Forces, dof: Dof, gamma: f64) -> (f64, f64) {
        match dof {
            Dof::Sway | Dof::Heave => (-self.t_max, self.t_max),
            Dof::Yaw => {
                let (n_t3, auth) = (self.h * f.y, self.yaw_authority(gamma));
                (n_t3 - auth, n_t3 + auth)
            }
            Dof::Surge => {
                let delta = (f.n - self.h * f.y) / (2.0 * self.d);
                let s_max = (self.t_max - delta.abs()).max(0.0);
                (-2.0 * s_max, 2.0 * s_max)
            }
        }
    }
}

/// The force distribution law (see the module docs): forces to thrust commands `[T1..T4]`,
/// every one within `[-T_max, T_max]`, with yaw moment preserved before surge force.
#[inline]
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
    use crate::vehicle::VehicleParams;

    fn geo() -> (Geometry, ThrusterLayout) {
        let p = VehicleParams::dst_r100_4().thrusters;
        (Geometry::of(&p).expect("the thesis' shape"), p)
    }

    fn allocation(p: &ThrusterLayout, t: &[f64; 4]) -> nalgebra::Vector6<f64> {
        p.all().tau(t)
    }

    #[test]
    fn the_dst_r100_4_has_the_thesis_shape_and_other_layouts_not() {
        let (g, p) = geo();
        assert_eq!((g.d, g.h, g.t_max), (0.095, 0.067, 22.0));
        assert!(Geometry::of(&p.with_units(|u| u.reverse_max = 10.0)).is_none());
        let mut units = p.units().to_vec();
        units.swap(2, 3);
        let swapped = ThrusterLayout::new(units, p.xi()).unwrap();
        assert!(Geometry::of(&swapped).is_none());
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
