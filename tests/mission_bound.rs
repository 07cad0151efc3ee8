//! The mission's minimum energy (`rov_oc::ocp::mission_bound`) on waypoint map 1, and the
//! energy breakdown of flown runs against it (`rov_oc::report::energy`).

mod common;

use rov_oc::batch::bound::bound_batch;
use rov_oc::batch::missions::{fly, MissionSettings};
use rov_oc::batch::random_mission::{mission, MissionSpec};
use rov_oc::guidance::method::Method;
use rov_oc::ocp::mission_bound::{cruise_power, mission_bound, BoundSettings};
use rov_oc::report::bound::flight_bound;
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

/// Maps 1 and 2 at WPG-OC's mission times with the start on the line of sight: 5578 J in
/// 395.0 s and 7688 J in 607.8 s (an independent CasADi + IPOPT solve agreed within 0.1-0.2 %),
/// kept within 0.2 %.
#[test]
fn maps_1_and_2_keep_their_bounds() {
    let params = VehicleParams::dst_r100_4();
    for (file, time, expected) in [
        ("fig5_20_map1.toml", 395.0, 5578.0),
        ("fig5_21_map2.toml", 607.8, 7688.0),
    ] {
        let p = bound_problem(&common::scenario(file), time).unwrap();
        let b = mission_bound(&p, &params, &BoundSettings::default()).unwrap();
        assert!(
            (b.energy - expected).abs() < 0.002 * expected,
            "{file} in {time} s: {:.1} J, expected {expected} J",
            b.energy
        );
    }
}

/// The random yaw-plane missions of the tests below (legs up to 300 m, currents, no obstacles).
fn random_settings() -> MissionSettings {
    MissionSettings {
        spec: MissionSpec {
            planes: [1.0, 0.0, 0.0],
            leg: (5.0, 300.0),
            extent: 1500.0,
            obstacle_probability: 0.0,
            ..MissionSpec::default()
        },
        ..MissionSettings::default()
    }
}

/// Seed 7's missions 0, 3 and 18: 2-3 waypoints, 100-370 m, currents of 0.3 and 0.08 m/s.
const RANDOM_SAMPLE: [u64; 3] = [0, 3, 18];

/// Seeded random yaw-plane missions with currents that LOS flies to the end: the bound at
/// LOS's own time converges and is below what LOS used, every circle passed.
#[test]
fn random_missions_flown_by_los_have_a_bound_below_them() {
    let settings = random_settings();
    for i in RANDOM_SAMPLE {
        let s = mission(&settings.spec, 7, i);
        let f = fly(&settings, &s, Method::Los, None).unwrap();
        common::all_reached(&format!("mission {i}"), &f.result);
        let b = flight_bound(&s, &settings.vehicle, &f, &BoundSettings::default())
            .unwrap_or_else(|e| panic!("mission {i}: {e}"));
        let flown = f.result.final_state.energy;
        assert!(
            b.energy < flown,
            "mission {i}: bound {:.0} J, LOS {flown:.0} J",
            b.energy
        );
        assert!((b.time - f.result.final_state.t).abs() < 1e-6);
        for pass in &b.passes {
            assert!(
                pass.distance <= s.route.acceptance_radius + 0.01,
                "{i}: {pass:?}"
            );
        }
    }
}

/// Seed 7's missions whose bound the ignored mesh test compares by default: the three above and
/// two longer ones.
const MESH_SAMPLE: [u64; 5] = [0, 3, 18, 1, 5];

/// The missions of `ROV_OC_MESH_MISSIONS` (seed 7 mission indices, comma-separated), else
/// [`MESH_SAMPLE`].
fn mesh_sample() -> Vec<u64> {
    match std::env::var("ROV_OC_MESH_MISSIONS") {
        Ok(v) => v
            .split(',')
            .map(|i| {
                i.trim()
                    .parse()
                    .expect("ROV_OC_MESH_MISSIONS: mission indices")
            })
            .collect(),
        Err(_) => MESH_SAMPLE.to_vec(),
    }
}

/// Seed 7's missions flown by LOS, each bound at LOS's time on a mesh twice as fine (h = 1 s,
/// coarse mesh 3 s): the bound moves by less than 0.5 % (docs/optimal-control.md).
/// `cargo test --release --test mission_bound -- --ignored --nocapture`
/// (`ROV_OC_MESH_MISSIONS=0,3` picks the missions).
#[test]
#[ignore]
fn random_mission_bounds_are_mesh_converged() {
    let settings = random_settings();
    for i in mesh_sample() {
        let s = mission(&settings.spec, 7, i);
        let f = fly(&settings, &s, Method::Los, None).unwrap();
        common::all_reached(&format!("mission {i}"), &f.result);
        let e = |h: f64| {
            let bs = BoundSettings {
                max_interval: h,
                ..BoundSettings::default()
            };
            flight_bound(&s, &settings.vehicle, &f, &bs).unwrap().energy
        };
        let (e2, e1) = (e(2.0), e(1.0));
        println!(
            "seed 7 mission {i}: {} waypoints in {:.1} s: h = 2 s {e2:.1} J, h = 1 s {e1:.1} J \
             ({:+.3} %)",
            s.route.waypoints.len(),
            f.result.final_state.t,
            100.0 * (e2 - e1) / e1
        );
        assert!((e2 - e1).abs() < 0.005 * e1, "mission {i}");
    }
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

/// Round a rock the bound keeps its nodes clear, and its chords may cut the clearance by up to
/// `s^2 / (8 R)` (docs/decisions.md, D162): on a mesh twice as fine the chords halve, and the
/// bound round the 6 m rock of the scenario after Fig 5.36 (in LOS's time there, 117.5 s)
/// moves by less than 0.5 %, its nodes still clear.
/// `cargo test --release --test mission_bound -- --ignored --nocapture`
#[test]
#[ignore]
fn a_bound_round_a_rock_is_mesh_converged() {
    let s = common::scenario("fig5_36_one_obstacle.toml");
    let p = bound_problem(&s, 117.5).unwrap();
    assert_eq!(p.obstacles.len(), 1);
    let params = VehicleParams::dst_r100_4();
    let b = |h: f64| {
        let settings = BoundSettings {
            max_interval: h,
            ..BoundSettings::default()
        };
        mission_bound(&p, &params, &settings).unwrap()
    };
    let (b2, b1) = (b(2.0), b(1.0));
    println!(
        "fig 5.36 bound in 117.5 s: h = 2 s {:.1} J (clear {:.3} m), h = 1 s {:.1} J (clear \
         {:.3} m)",
        b2.energy,
        b2.clearance.unwrap(),
        b1.energy,
        b1.clearance.unwrap()
    );
    assert!((b2.energy - b1.energy).abs() < 0.005 * b1.energy);
    assert!(b2.clearance.unwrap() > -1e-3 && b1.clearance.unwrap() > -1e-3);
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

/// The missions `batch-missions --bound` draws: the default generator's, yaw plane only.
fn bound_batch_settings() -> MissionSettings {
    let mut settings = MissionSettings::default();
    settings.spec.planes = [1.0, 0.0, 0.0];
    settings
}

/// `batch-missions --bound` pairs each run with the bound of its own mission at its own time:
/// seed 7's yaw-plane missions 0 and 1 flown by LOS (46 m with a 0.28 m/s current, 111.5 s;
/// 422 m in still water, 558.7 s) have the bounds that `flight_bound` gives each flight alone,
/// each percentage is `100 (E - E_bound) / E_bound` of the run's own figures, and the median
/// and p90 of two runs interpolate between them. Measured: 654.8 % (the bound drifts with the
/// current, LOS holds 0.82 m/s through the water) and 62.5 %.
#[test]
fn a_bound_batch_pairs_each_run_with_its_own_missions_bound() {
    let settings = bound_batch_settings();
    let b = bound_batch(&settings, 7, 2, &[Method::Los], None, &|| {});
    assert_eq!((b.missions, b.not_yaw_plane, b.runs.len()), (2, 0, 2));
    let mut above = Vec::new();
    for r in &b.runs {
        let s = mission(&settings.spec, 7, r.mission);
        let f = fly(&settings, &s, Method::Los, None).unwrap();
        let alone = flight_bound(&s, &settings.vehicle, &f, &BoundSettings::default()).unwrap();
        assert!(r.completed, "{r:?}");
        assert_eq!(r.time, f.result.final_state.t, "mission {}", r.mission);
        assert_eq!(
            r.energy, f.result.final_state.energy,
            "mission {}",
            r.mission
        );
        assert_eq!(r.bound, Some(alone.energy), "mission {}", r.mission);
        let pct = r.above_bound_percent.unwrap();
        let expected = 100.0 * (r.energy - alone.energy) / alone.energy;
        assert!((pct - expected).abs() < 1e-9, "{pct} against {expected}");
        above.push(pct);
    }
    assert!((above[0] - 654.8).abs() < 10.0, "{above:?}");
    assert!((above[1] - 62.5).abs() < 5.0, "{above:?}");
    let (m, t) = &b.tallies[0];
    assert_eq!(*m, Method::Los);
    assert_eq!((t.runs, t.completed, t.bounds_failed), (2, 2, 0));
    let (lo, hi) = (above[0].min(above[1]), above[0].max(above[1]));
    assert!((t.median_above_percent - 0.5 * (lo + hi)).abs() < 1e-9);
    assert!((t.p90_above_percent - (lo + 0.9 * (hi - lo))).abs() < 1e-9);
}

/// The command line: `batch-missions --bound --json` prints each run's figures under their
/// names with the percentage computed from them, and `--scenario N` with `--bound` prints the
/// yaw-plane mission that the batch flew as mission N (without `--bound`, mission 1 of seed 7
/// is a 3D one); `compare --bound` on mission 0's file finds the same LOS run and the same
/// bound.
#[cfg(feature = "cli")]
#[test]
fn batch_and_compare_bounds_agree_on_the_command_line() {
    let dir = tempfile::tempdir().unwrap();
    let batch = common::json_of(common::bin().args([
        "batch-missions",
        "--missions",
        "2",
        "--seed",
        "7",
        "--methods",
        "los",
        "--bound",
        "--quiet",
        "--json",
    ]));
    let tally = &batch["tallies"][0];
    assert_eq!(tally["method"], "los");
    assert_eq!(tally["bounds_failed"], 0);
    assert_eq!(tally["completed"], 2);
    let f = |v: &serde_json::Value, k: &str| v[k].as_f64().unwrap_or_else(|| panic!("{k}: {v}"));
    for (i, run) in batch["runs"].as_array().unwrap().iter().enumerate() {
        assert_eq!(run["mission"].as_u64(), Some(i as u64));
        assert_eq!(run["completed"].as_bool(), Some(true));
        assert!(run["error"].is_null(), "{run}");
        let (e, eb) = (f(run, "energy_j"), f(run, "bound_j"));
        assert!((f(run, "above_bound_percent") - 100.0 * (e - eb) / eb).abs() < 1e-9);
    }
    let print = |mission: &str, bound: bool| {
        let mut c = common::bin();
        c.args(["batch-missions", "--seed", "7", "--scenario", mission]);
        if bound {
            c.arg("--bound");
        }
        let out = c.output().unwrap();
        assert!(out.status.success());
        String::from_utf8(out.stdout).unwrap()
    };
    assert!(print("1", false).contains("plane = \"3d\""));
    let yaw = print("1", true);
    assert!(yaw.contains("plane = \"yaw\""), "{yaw}");
    let file = dir.path().join("m0.toml");
    std::fs::write(&file, print("0", true)).unwrap();
    let cmp = common::json_of(common::bin().args([
        "compare",
        file.to_str().unwrap(),
        "--methods",
        "los,ilos",
        "--bound",
        "--json",
    ]));
    let (run, b) = (&batch["runs"][0], &cmp["bounds"][0]);
    let eb = f(run, "bound_j");
    assert_eq!(b["method"], "los");
    assert!((f(b, "time_s") - f(run, "time_s")).abs() < 1e-9, "{b}");
    assert!((f(b, "bound_j") - eb).abs() < 1e-6 * eb, "{b} against {eb}");
    let e_cmp = f(&cmp["runs"][0], "energy_j");
    assert!((e_cmp - f(run, "energy_j")).abs() < 1e-6 * e_cmp);
    assert!((f(b, "above_bound_percent") - 100.0 * (e_cmp - eb) / eb).abs() < 1e-6);
    assert!(cmp["bounds"][1]["bound_j"].as_f64().is_some(), "{cmp}");
}
