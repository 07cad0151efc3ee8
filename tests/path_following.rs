//! ILOS and ALOS against LOS under the Sec 5.4.2 current scenarios: path following removes the
//! crab offset, so the cross-track error at the end of every leg is below 0.1 m; LOS, steering
//! at the waypoint, crabs and ends its legs metres off them (docs/guidance.md).

mod common;

use common::{all_reached, scenario};
use rov_oc::guidance::method::Method;
use rov_oc::report::track::{track_errors, TrackErrors};
use rov_oc::scenario::{fly, FlySettings};
use rov_oc::vehicle::VehicleParams;

/// The shipped scenarios with a current (Figs 5.24-5.31).
const CURRENT_SCENARIOS: [&str; 8] = [
    "fig5_24_current_x.toml",
    "fig5_25_current_x_psi60.toml",
    "fig5_26_current_y.toml",
    "fig5_27_current_xy.toml",
    "fig5_28_current_xy.toml",
    "fig5_29_31_oc_current_0p0_m0p2.toml",
    "fig5_29_31_oc_current_0p1_m0p2.toml",
    "fig5_29_31_oc_current_m0p1_0p0.toml",
];

/// Fly `name` with `method` on the true state; every waypoint must be reached.
fn track(name: &str, method: Method) -> TrackErrors {
    let s = scenario(name);
    let v = VehicleParams::dst_r100_4();
    let f = fly(&s, &FlySettings::new(method, &v)).unwrap();
    all_reached(name, &f.result);
    track_errors(&s, &f.result)
}

/// The largest absolute cross-track error at a leg's end (m).
fn worst_leg_end(t: &TrackErrors) -> f64 {
    t.leg_ends
        .iter()
        .map(|l| l.cross_track.abs())
        .fold(0.0, f64::max)
}

fn cross_track_converges_on_every_leg(method: Method) {
    for name in CURRENT_SCENARIOS {
        let t = track(name, method);
        let l = track(name, Method::Los);
        let (e, el) = (worst_leg_end(&t), worst_leg_end(&l));
        println!(
            "{name}: {method} worst leg end {e:.3} m (RMS {:.3} m); LOS {el:.3} m (RMS {:.3} m)",
            t.cross_track_rms, l.cross_track_rms
        );
        assert!(e < 0.1, "{name}: {method} ends a leg {e:.3} m off it");
        // LOS does not converge: it ends a leg at least a quarter metre off, 2.5 times ILOS'
        // bound (measured 0.97-2.9 m).
        assert!(el > 0.25, "{name}: LOS worst leg end only {el:.3} m");
    }
}

#[test]
fn ilos_cross_track_converges_on_every_leg_in_the_current_scenarios() {
    cross_track_converges_on_every_leg(Method::Ilos);
}

#[test]
fn alos_cross_track_converges_on_every_leg_in_the_current_scenarios() {
    cross_track_converges_on_every_leg(Method::Alos);
}
