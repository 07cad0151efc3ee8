//! The mission's minimum energy (`rov_oc::ocp::mission_bound`) on waypoint map 1, and the
//! energy breakdown of flown runs against it (`rov_oc::report::energy`).

mod common;

use rov_oc::ocp::mission_bound::{cruise_power, mission_bound, BoundSettings};
use rov_oc::report::energy::{bound_problem, EnergyBreakdown};
use rov_oc::vehicle::VehicleParams;

/// Map 1 in 423.01 s (WPG-OC's mission time when this was measured): 4918 J, the figure an
/// independent transcription (CasADi + IPOPT) gave as about 4919 J. Every circle is passed at
/// its edge, the final values are met, and the bound is within 2 % of steady cruise on its own
/// path, which is 247.5 m (the shortest path through the circles is 247.1 m).
#[test]
fn map_1_bound_in_423_s_is_4919_j() {
    let s = common::scenario("fig5_20_map1.toml");
    let p = bound_problem(&s, 423.01).unwrap();
    let params = VehicleParams::dst_r100_4();
    let b = mission_bound(&p, &params, &BoundSettings::default()).unwrap();
    assert!(
        (b.energy - 4919.0).abs() < 0.01 * 4919.0,
        "{:.1} J",
        b.energy
    );
    assert!(
        (b.path_length - 247.5).abs() < 0.5,
        "{:.2} m",
        b.path_length
    );
    for pass in &b.passes {
        assert!(pass.distance <= 3.0 + 0.01, "{pass:?}");
    }
    assert!((b.final_speed - 0.7).abs() <= 0.05 + 1e-3);
    assert!((b.final_heading.to_degrees() + 40.0).abs() <= 1.0 + 1e-2);
    let cruise = cruise_power(&params, b.path_length / b.time) * b.time;
    assert!(
        b.energy > cruise && b.energy < 1.02 * cruise,
        "{:.1} J against cruise {cruise:.1} J",
        b.energy
    );
    assert!(b.pass_time_gradient.iter().all(|g| g.abs() < 2.0));
}

/// The breakdown adds up: legs sum to the run's energy, time and path.
#[test]
fn los_on_map_1_breaks_down_by_leg_above_the_bound() {
    let s = common::scenario("fig5_20_map1.toml");
    let params = VehicleParams::dst_r100_4();
    let run = common::fly_los(&s);
    let b = EnergyBreakdown::of(&run, &params);
    let end = run.log.last().unwrap().sample;
    assert_eq!(b.legs.len(), 5);
    assert!((b.energy - end.energy).abs() < 1e-6);
    assert!((b.time - end.t).abs() < 1e-6);
    assert!(
        (b.path - run.path_length).abs() < 0.05,
        "{} {}",
        b.path,
        run.path_length
    );
    // LOS turns at each waypoint with the forward pair alone (the vertical thruster only
    // trims the depth): most of its excess over cruise.
    for l in &b.legs[1..] {
        assert!(l.lateral < 1.0, "{l:?}");
        assert!(l.differential > 0.5 * (l.energy - l.cruise), "{l:?}");
    }
}

/// Mesh convergence of the bound: halving the interval changes it by less than 0.5 %.
/// `cargo test --release --test mission_bound -- --ignored --nocapture`
#[test]
#[ignore]
fn map_1_bound_is_mesh_converged() {
    let s = common::scenario("fig5_20_map1.toml");
    let p = bound_problem(&s, 423.01).unwrap();
    let params = VehicleParams::dst_r100_4();
    let e = |h: f64| {
        let settings = BoundSettings {
            max_interval: h,
            ..BoundSettings::default()
        };
        mission_bound(&p, &params, &settings).unwrap().energy
    };
    let (e2, e1) = (e(2.0), e(1.0));
    println!("map 1 bound in 423.01 s: h = 2 s {e2:.1} J, h = 1 s {e1:.1} J");
    assert!((e2 - e1).abs() < 0.005 * e1);
}

/// `--db` and `--kappa` set up the flown OC run that `--time` skips: refused with it, naming
/// both flags, before any work.
#[cfg(feature = "cli")]
#[test]
fn bound_refuses_oc_flags_with_time() {
    let out = common::bin()
        .args([
            "bound",
            "scenarios/fig5_20_map1.toml",
            "--time",
            "423",
            "--kappa",
            "2.2",
        ])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--kappa") && err.contains("--time"), "{err}");
}
