//! Thrusters: a vehicle's layout as data, and every thruster formula once: allocation
//! (Eq 4.12), saturation (Sec 4.2.3), the first-order response and its exact solution, and
//! power (Eq 5.9-5.10). Everything else (simulator, autopilots, navigation filter, the OCP's
//! plant, transcription and SCP stage, energy meter, mission bound, reports) calls this module.
//!
//! ## The design (docs/decisions.md, D69-D71)
//!
//! * [`ThrusterLayout`] (a parameter set's `thrusters`, docs/parameters.md) is a list of
//!   [`Thruster`]s, each with a position and a direction in the body frame (or its allocation
//!   column given directly), its forward and reverse limits, its time constant and its power
//!   map, and the power scale `xi` of the OCP's effort. At most [`MAX_THRUSTERS`].
//! * [`ThrusterSet`] is a layout, or the part of it that acts in the horizontal plane
//!   ([`ThrusterLayout::horizontal`], the yaw plane's thrusters), compiled into fixed-size
//!   arrays: the allocation rows, the limits, the time constants, the power maps. It holds
//!   the formulas. The layout keeps its whole set compiled ([`ThrusterLayout::all`]), so the
//!   simulator's step reads arrays and never allocates.
//! * [`Thrusts`] carries one number per thruster (thrusts, commands) on the stack: a fixed
//!   capacity with a length, `Copy`, read as a slice, serialized as a plain array. The OCP's
//!   kernels take `[f64; N]` for the set's thruster count `N`, compiled for each count
//!   ([`crate::ocp::plant`]), so a four-thruster vehicle runs the same code as before.
//!
//! ## The DST-R-100-4 (Eq 4.12; docs/decisions.md, D14)
//!
//! One layout among others ([`ThrusterLayout::dst_r100_4`]): T1 port forward and T2 starboard
//! forward at `y = -+d`, T3 lateral `h` ahead of CO, T4 vertical at CO, so that the columns are
//! Eq 4.12's `X = T1 + T2, Y = T3, Z = T4, N = d T1 - d T2 + h T3`. The allocation evaluates each
//! row with the terms of equal coefficient magnitude summed first ([`ThrusterSet::tau`]), which
//! is Eq 4.12's own form `N = d (T1 - T2) + h T3`: the DST-R-100-4's numbers are those of the
//! four-thruster code to the last bit. A parameter file written before layouts were data
//! (`d`, `h`, `t_max`, `time_constant`, `xi`) reads as this layout.
//!
//! ## Response model
//!
//! The motor / propeller / fluid model of Sec 4.2 (Eq 4.1-4.11) needs `K1, K2, K_h, N, R, p`,
//! the blade lift and drag maxima, tunnel length, `gamma` and `Delta beta`, none of which the
//! thesis gives, so it cannot be parameterized honestly. Each thruster is a first-order lag
//! `T_dot = (sat(T_cmd) - T) / tau_T` ([`ThrusterSet::thrust_rate`]), by default with
//! `tau_T = 0.1 s`: the thesis' Simulink model has no thruster dynamics at all (its future work,
//! Sec 7.2), and 0.1 s is the spin-up time scale of small brushless ROV thrusters;
//! `time_constant = 0` recovers the thesis' model. Over an interval of constant command the
//! lag has the exact solution `T(t) = l T0 + (1 - l) T_cmd`, `l = e^(-t / tau_T)`
//! ([`ThrusterSet::lagged`], [`ThrusterSet::lag_weight`]), which the OCP's plant integrates
//! with.
//!
//! ## Power (the energy meter)
//!
//! Each thruster has a [`PowerMap`]: a law `P = c |T|^p` for each direction, convex
//! (`1 < p <= 3`), so that the OCP's subproblems keep the energy exactly as power cones. The
//! thesis' `P_i = xi |T_i|^1.5` (Eq 5.9-5.10 as the OCP cost uses it, Eq 5.11) is the default,
//! `xi` from Eq B.14 with assumed bollard-pull coefficients of a 3-inch propeller (see
//! [`super::params`]); every energy comparison in rov-oc is a ratio between methods on the
//! same meter, which does not depend on `xi` (docs/decisions.md, D6). The OCP's effort is the
//! power in units of `xi` ([`ThrusterSet::effort`]): Eq 5.11's `sum_i |T_i|^1.5` for the thesis'
//! law.

mod layout;
mod power;
mod set;
mod thrusts;

pub use layout::{Mount, Thruster, ThrusterLayout};
pub use power::{PowerLaw, PowerMap, MAX_EXPONENT, THESIS_EXPONENT};
pub use set::{ThrusterSet, Unit};
pub use thrusts::Thrusts;

/// Most thrusters a layout may have (eight: a BlueROV2 Heavy's).
pub const MAX_THRUSTERS: usize = 8;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vehicle::VehicleParams;

    fn dst() -> ThrusterLayout {
        VehicleParams::dst_r100_4().thrusters
    }

    #[test]
    fn allocation_follows_eq_4_12() {
        let p = dst();
        let tau = p.all().tau(&[22.0, -22.0, 0.0, 0.0]);
        assert_eq!(tau[0], 0.0);
        assert!((tau[5] - 2.0 * 22.0 * 0.095).abs() < 1e-12);
        let tau = p.all().tau(&[0.0, 0.0, 10.0, 5.0]);
        assert_eq!((tau[1], tau[2]), (10.0, 5.0));
        assert!((tau[5] - 0.67).abs() < 1e-12);
        assert_eq!((tau[3], tau[4]), (0.0, 0.0));
    }

    /// D70: the grouped rows are Eq 4.12's own form, bit for bit.
    #[test]
    fn the_allocation_is_eq_4_12_to_the_last_bit() {
        let p = dst();
        let (d, h) = (0.095, 0.067);
        for t in [
            [13.7, -4.1, 2.9, 7.3],
            [0.1, 0.2, -0.3, 21.9],
            [-22.0, 22.0, 1e-9, 0.0],
        ] {
            let tau = p.all().tau(&t);
            let thesis = [
                t[0] + t[1],
                t[2],
                t[3],
                0.0,
                0.0,
                d * (t[0] - t[1]) + h * t[2],
            ];
            assert_eq!(tau.as_slice(), thesis.as_slice(), "{t:?}");
        }
    }

    #[test]
    fn a_placed_thruster_pushes_along_its_direction_with_the_moment_of_its_arm() {
        let m = Mount::Placed {
            position: [0.1, -0.2, 0.05],
            direction: [0.0, 3.0, 4.0],
        };
        let c = m.column();
        let e = [0.0, 0.6, 0.8];
        let r = [0.1, -0.2, 0.05];
        let moment = [
            r[1] * e[2] - r[2] * e[1],
            r[2] * e[0] - r[0] * e[2],
            r[0] * e[1] - r[1] * e[0],
        ];
        for (got, want) in c.iter().zip(e.iter().chain(&moment)) {
            assert!((got - want).abs() < 1e-15, "{c:?}");
        }
    }

    #[test]
    fn saturation_clamps_to_each_direction_and_rejects_nan() {
        let p = dst();
        assert_eq!(
            *p.all().saturate(&[30.0, -30.0, f64::NAN, 3.0]),
            [22.0, -22.0, 0.0, 3.0]
        );
        let weak_reverse = p.with_units(|u| u.reverse_max = 8.0);
        assert_eq!(
            *weak_reverse.all().saturate(&[30.0, -30.0, -5.0, 3.0]),
            [22.0, -8.0, -5.0, 3.0]
        );
    }

    #[test]
    fn power_is_xi_times_thrust_to_the_1_5() {
        let p = dst();
        let xi = p.xi();
        let expect = xi * 2.0 * 16.0_f64.powf(1.5);
        assert!((p.all().power(&[16.0, -16.0, 0.0, 0.0]) - expect).abs() < 1e-9);
        assert_eq!(p.all().effort(&[4.0, 0.0, 0.0, 0.0]), 8.0);
    }

    #[test]
    fn the_lag_follows_its_exact_solution() {
        let p = dst();
        let s = p.all();
        let (t0, cmd) = ([0.0, 10.0, -4.0, 2.0], [20.0, 10.0, 4.0, -30.0]);
        let t = s.lagged_at(&t0, &cmd, 0.1);
        let l = (-1.0f64).exp();
        assert!((t[0] - 20.0 * (1.0 - l)).abs() < 1e-12);
        assert_eq!(t[1], 10.0);
        // The rate at the start is (sat(cmd) - T) / tau.
        let r = s.thrust_rate(&t0, &cmd);
        assert_eq!(*r, [200.0, 0.0, 80.0, -240.0]);
        assert_eq!(s.lag_weights::<4>(0.2), [(-2.0f64).exp(); 4]);
    }

    #[test]
    fn the_yaw_plane_uses_the_thrusters_that_act_in_the_horizontal_plane() {
        let h = dst().horizontal();
        assert_eq!(h.len(), 3);
        assert_eq!((0..3).map(|i| h.index(i)).collect::<Vec<_>>(), [0, 1, 2]);
        assert_eq!(*h.expand(&[1.0, 2.0, 3.0]), [1.0, 2.0, 3.0, 0.0]);
        assert_eq!(*h.compact(&[1.0, 2.0, 3.0, 4.0]), [1.0, 2.0, 3.0]);
    }

    #[test]
    fn rows_the_thrusters_couple_are_found() {
        let rows = dst().all().independent_rows();
        assert_eq!(rows, [true, true, true, false, false, true]);
        // A lateral thruster ahead of CO and nothing else that yaws: Y and N together.
        let coupled = ThrusterLayout::new(
            vec![dst().units()[2].clone(), dst().units()[3].clone()],
            1.0,
        )
        .unwrap();
        assert!(coupled.validate_fields().is_err());
    }
}
