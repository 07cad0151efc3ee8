//! Thrusters: allocation (Eq 4.12), saturation (Sec 4.2.3), response and power (Eq 5.9-5.10).
//!
//! The four thrusters: T1 port forward, T2 starboard forward, T3 lateral (sway), T4 vertical
//! (heave, at the CG). See [`super::params`] for why Eq 4.12's yaw sign is used over Eq 4.14's.
//!
//! ## Response model
//!
//! The motor / propeller / fluid model of Sec 4.2 (Eq 4.1-4.11) needs `K1, K2, K_h, N, R, p`,
//! the blade lift and drag maxima, tunnel length, `gamma` and `Delta beta`, none of which the
//! thesis gives, so it cannot be parameterized honestly. We model each thruster as a first-order
//! lag `T_dot = (sat(T_cmd) - T) / tau_T` with `tau_T = 0.1 s` by default: the thesis' Simulink
//! model has no thruster dynamics at all (its future work, Sec 7.2), and 0.1 s is the spin-up
//! time scale of small brushless ROV thrusters; `time_constant = 0` recovers the thesis' model.
//!
//! ## Power (the energy meter)
//!
//! `P_i = xi |T_i|^1.5` (Eq 5.9-5.10 as the OCP cost uses it, Eq 5.11). `xi` comes from Eq B.14
//! with assumed bollard-pull coefficients of a 3-inch propeller (see [`super::params`]); every
//! energy comparison in rov-oc is a ratio between methods on the same meter, which does not
//! depend on `xi` (docs/decisions.md, D6).

use super::params::ThrusterParams;
use nalgebra::Vector6;

/// Generalized force of the four thrusts, Eq 4.12: `[T1+T2, T3, T4, 0, 0, d T1 - d T2 + h T3]`.
pub fn allocation(p: &ThrusterParams, t: &[f64; 4]) -> Vector6<f64> {
    Vector6::new(
        t[0] + t[1],
        t[2],
        t[3],
        0.0,
        0.0,
        p.d * (t[0] - t[1]) + p.h * t[2],
    )
}

/// Clamp each thrust to `[-t_max, t_max]`; NaN commands become 0 (a dead command, not a
/// runaway thruster).
pub fn saturate(p: &ThrusterParams, t: &[f64; 4]) -> [f64; 4] {
    t.map(|v| {
        if v.is_nan() {
            0.0
        } else {
            v.clamp(-p.t_max, p.t_max)
        }
    })
}

/// Electrical power of all thrusters, `sum_i xi |T_i|^1.5` (W), Eq 5.10.
pub fn power(p: &ThrusterParams, t: &[f64; 4]) -> f64 {
    p.xi * effort(t)
}

/// The OCP's effort integrand `sum_i |T_i|^1.5` (N^1.5), Eq 5.11.
pub fn effort(t: &[f64; 4]) -> f64 {
    t.iter().map(|v| v.abs() * v.abs().sqrt()).sum()
}

/// Rate of the first-order thrust response for actual thrust `t` and command `cmd`.
pub fn thrust_rate(p: &ThrusterParams, t: &[f64; 4], cmd: &[f64; 4]) -> [f64; 4] {
    let c = saturate(p, cmd);
    if p.time_constant <= 0.0 {
        return [0.0; 4];
    }
    [0, 1, 2, 3].map(|i| (c[i] - t[i]) / p.time_constant)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vehicle::VehicleParams;

    #[test]
    fn allocation_follows_eq_4_12() {
        let p = VehicleParams::dst_r100_4().thrusters;
        let tau = allocation(&p, &[22.0, -22.0, 0.0, 0.0]);
        assert_eq!(tau[0], 0.0);
        assert!((tau[5] - 2.0 * 22.0 * 0.095).abs() < 1e-12);
        let tau = allocation(&p, &[0.0, 0.0, 10.0, 5.0]);
        assert_eq!((tau[1], tau[2]), (10.0, 5.0));
        assert!((tau[5] - 0.67).abs() < 1e-12);
    }

    #[test]
    fn saturation_clamps_and_rejects_nan() {
        let p = VehicleParams::dst_r100_4().thrusters;
        assert_eq!(
            saturate(&p, &[30.0, -30.0, f64::NAN, 3.0]),
            [22.0, -22.0, 0.0, 3.0]
        );
    }

    #[test]
    fn power_is_xi_times_thrust_to_the_1_5() {
        let p = VehicleParams::dst_r100_4().thrusters;
        let expect = p.xi * 2.0 * 16.0_f64.powf(1.5);
        assert!((power(&p, &[16.0, -16.0, 0.0, 0.0]) - expect).abs() < 1e-9);
    }
}
