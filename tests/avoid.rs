//! Obstacle avoidance (Sec 5.5, Algorithm 3): the scenarios after Figs 5.36 and 5.37 reach the
//! final point with a positive clearance (and collide without avoidance), a seeded batch of
//! random fields meets its floors, and bad obstacle tables give file+field errors.

mod common;

use common::{all_reached, fly_los, scenario, scenario_error as err};
use rov_oc::batch::obstacles::{run_batch, run_field, BatchConfig, FieldOutcome};
use rov_oc::guidance::mission::{MissionResult, StopReason};
use rov_oc::scenario::Scenario;
use rov_oc::vehicle::VehicleParams;

fn fly(s: &Scenario) -> (MissionResult, usize) {
    let mut g = s.avoid(s.los_guidance());
    let r = common::fly(s, &mut g);
    (r, g.episodes().len())
}

fn assert_reaches_with_clearance(name: &str, episodes_min: usize) -> f64 {
    let s = scenario(name);
    let (r, episodes) = fly(&s);
    all_reached(name, &r);
    assert!(!r.clearance.collided, "{name}");
    let c = r.clearance.min_clearance.expect("obstacles at depth");
    assert!(c > 0.0, "{name}: min clearance {c}");
    assert!(episodes >= episodes_min, "{name}: {episodes} episodes");
    println!(
        "{name}: min clearance {c:.3} m at t = {:.2} s, path {:.2} m, {episodes} episodes, t = {:.2} s",
        r.clearance.min_clearance_t.unwrap(),
        r.path_length,
        r.final_state.t
    );
    // Without avoidance the same route hits an obstacle: the scenario tests something.
    let p = fly_los(&s);
    assert!(
        matches!(p.stop, StopReason::Collision { .. }) && p.clearance.collided,
        "{name}: plain LOS {:?}",
        p.stop
    );
    c
}

#[test]
fn fig5_36_one_obstacle_is_avoided_with_positive_clearance() {
    assert_reaches_with_clearance("fig5_36_one_obstacle.toml", 1);
}

#[test]
fn fig5_37_two_obstacles_are_avoided_in_sequence() {
    assert_reaches_with_clearance("fig5_37_two_obstacles.toml", 2);
}

#[test]
fn random_field_batch_meets_its_floors() {
    // Measured (seed 1, 40 fields): 40/40 successes, 0 collisions, mean lengthening 21.0%,
    // smallest minimum clearance 3.12 m (an older build); before D163 12.0 %, 3.12 m; with D163
    // (the held heading steps back towards the line of sight where clear) 40/40, 0
    // collisions, 10.6 %, 3.12 m. Floors below with margin.
    let vehicle = VehicleParams::dst_r100_4();
    let (sum, fields) = run_batch(&vehicle, &BatchConfig::default(), 1, 40);
    println!("{sum:#?}");
    assert!(sum.success_rate >= 0.9, "{sum:#?}");
    assert_eq!(sum.collisions, 0, "{sum:#?}");
    assert!(
        sum.mean_lengthening > 0.0 && sum.mean_lengthening < 0.4,
        "{sum:#?}"
    );
    assert!(sum.min_clearance.unwrap() > 0.0);
    // The fields are hard: most of them block the straight line.
    assert!(sum.los_collision_fields >= 30, "{sum:#?}");
    // Deterministic: a field flown on its own gives the batch's result.
    assert_eq!(
        run_field(&vehicle, &BatchConfig::default(), 1, 7),
        fields[7]
    );
    assert!(fields
        .iter()
        .all(|f| f.outcome != FieldOutcome::Collision || f.min_clearance.unwrap() <= 0.0));
}

const ROUTE: &str = "[route]\nwaypoints = [[50.0, 0.0]]\n";

#[test]
fn bad_obstacle_tables_name_file_and_field() {
    let cases = [
        ("[[obstacle]]\ncenter = [10.0, 0.0]\nradius = -1.0\n", "obstacle[0].radius"),
        ("[[obstacle]]\ncenter = [10.0, 0.0]\n", "obstacle[0].radius"),
        ("[[obstacle]]\nradius = 2.0\n", "obstacle[0].center"),
        (
            "[[obstacle]]\ncenter = [10.0, 0.0]\nradius = 1.0\n[[obstacle]]\nvertices = [[0.0, 5.0], [1.0, 5.0]]\n",
            "obstacle[1].vertices",
        ),
        (
            "[[obstacle]]\nvertices = [[20.0, 0.0], [22.0, 2.0], [22.0, 0.0], [20.0, 2.0]]\n",
            "obstacle[0].vertices",
        ),
        (
            "[[obstacle]]\ncenter = [10.0, 0.0]\nradius = 1.0\nvertices = [[0.0, 5.0], [1.0, 5.0], [1.0, 6.0]]\n",
            "obstacle[0].vertices",
        ),
        ("[[obstacle]]\ncenter = [0.5, 0.0]\nradius = 1.0\n", "obstacle[0]"),
        ("[[obstacle]]\ncenter = [50.0, 1.0]\nradius = 2.0\n", "obstacle[0]"),
        (
            "[[obstacle]]\ncenter = [10.0, 0.0]\nradius = 1.0\ndepth = [5.0, 2.0]\n",
            "obstacle[0].depth",
        ),
        ("[sonar]\nrange_m = 0.0\n", "sonar.range_m"),
        ("[sonar]\nbeam_deg = 400.0\n", "sonar.beam_deg"),
        ("[avoidance]\nstep_deg = -5.0\n", "avoidance.step_deg"),
        ("[avoidance]\nperiod_s = 0.001\n", "avoidance.period_s"),
    ];
    for (extra, field) in cases {
        let e = err(&format!("{ROUTE}{extra}"));
        assert!(
            e.starts_with("bad.toml") && e.contains(field),
            "{extra}: {e}"
        );
    }
    // Parse errors carry the line.
    let e = err(&format!(
        "{ROUTE}[[obstacle]]\ncentre = [10.0, 0.0]\nradius = 1.0\n"
    ));
    assert!(e.starts_with("bad.toml:") && e.contains("centre"), "{e}");
    let e = err(&format!(
        "{ROUTE}[[obstacle]]\ncenter = [10.0, 0.0]\nradius = \"big\"\n"
    ));
    assert!(e.starts_with("bad.toml:5:") && e.contains("radius"), "{e}");
    // An obstacle below the vehicle's depth does not cover the start.
    Scenario::from_toml_str(
        &format!("{ROUTE}[[obstacle]]\ncenter = [0.5, 0.0]\nradius = 1.0\ndepth = [10.0, 20.0]\n"),
        "ok.toml",
    )
    .unwrap();
}

#[cfg(feature = "cli")]
#[test]
fn guide_cli_reports_clearance_and_avoidance() {
    let p = common::scenario_path("fig5_36_one_obstacle.toml");
    let j = common::json_of(common::bin().arg("guide").arg(&p).arg("--json"));
    assert_eq!(j["stop"]["reason"], "completed");
    assert_eq!(j["obstacles"]["collided"], false);
    assert!(j["obstacles"]["min_clearance_m"].as_f64().unwrap() > 0.0);
    assert!(!j["obstacles"]["episodes"].as_array().unwrap().is_empty());
    // With avoidance switched off the run says it collided.
    let dir = tempfile::tempdir().unwrap();
    let off = dir.path().join("off.toml");
    let text = std::fs::read_to_string(&p)
        .unwrap()
        .replace("step_deg = 5.0", "step_deg = 5.0\nenabled = false");
    std::fs::write(&off, text).unwrap();
    let out = common::bin().arg("guide").arg(&off).output().unwrap();
    assert!(out.status.success());
    let s = String::from_utf8(out.stdout).unwrap();
    assert!(
        s.contains("collision with obstacle 0") && s.contains("collided: YES"),
        "{s}"
    );
}

#[cfg(feature = "cli")]
#[test]
fn obstacles_batch_command_runs_and_is_deterministic() {
    let run = || {
        common::bin()
            .args(["obstacles-batch", "--fields", "6", "--seed", "3", "--json"])
            .output()
            .unwrap()
    };
    let (a, b) = (run(), run());
    assert!(a.status.success(), "{}", String::from_utf8_lossy(&a.stderr));
    assert_eq!(a.stdout, b.stdout);
    let j: serde_json::Value = serde_json::from_slice(&a.stdout).unwrap();
    assert_eq!(j["summary"]["fields"], 6);
    assert_eq!(j["fields"].as_array().unwrap().len(), 6);
    let out = common::bin()
        .args(["obstacles-batch", "--fields", "0"])
        .output()
        .unwrap();
    assert!(!out.status.success());
}

/// docs/decisions.md, D128: once Algorithm 3 has turned, a rock that is in the way of the line
/// of sight only, not of the heading, holds the heading. Around a 4 m rock 35 m ahead, 1 m off
/// a 70 m leg, LOS under Algorithm 3 kept turning while the line of sight was blocked: 50 deg
/// off the leg and 10.7 m aside (clearance 5.2 m, path 108.3 m). Holding the clear heading
/// keeps the detour narrower and still clear of the rock: measured 30.2 deg, 7.6 m aside,
/// clearance 4.2 m, path 105.6 m; with the held heading stepping back towards the line of
/// sight where that is clear (D163) 30.2 deg, 7.28 m aside, clearance 3.95 m, path 105.52 m.
#[test]
fn a_clear_heading_is_held_while_only_the_line_of_sight_is_blocked() {
    let s = Scenario::from_toml_str(
        "name = \"rock\"\n[initial]\nposition = [0.0, 0.0, 5.0]\nheading_deg = 0.0\n\
         [route]\nwaypoints = [[70.0, 0.0], [90.0, 30.0]]\nacceptance_radius = 2.0\n\
         cruise_speed = 0.65\n[[obstacle]]\ncenter = [35.0, 1.0]\nradius = 4.0\n\
         [sim]\nt_max = 900.0\n",
        "rock.toml",
    )
    .unwrap();
    let (r, episodes) = fly(&s);
    all_reached("rock", &r);
    assert!(episodes >= 1);
    let c = r.clearance.min_clearance.unwrap();
    let first_leg = r.log.iter().filter(|k| k.active == Some(0));
    let aside = first_leg
        .clone()
        .map(|k| k.sample.eta[1].abs())
        .fold(0.0, f64::max);
    let off = first_leg.map(|k| k.sample.eta[5].abs()).fold(0.0, f64::max);
    println!(
        "clearance {c:.2} m, {aside:.2} m aside, {:.1} deg off, path {:.2} m",
        off.to_degrees(),
        r.path_length
    );
    assert!(c > 1.0, "clearance {c} m");
    assert!(aside < 9.0, "{aside} m aside");
    assert!(
        off < 40f64.to_radians(),
        "{} deg off the leg",
        off.to_degrees()
    );
}

/// D165: Algorithm 3 remembers the returns it has seen. A 5 m rock 4 m to port of the line to a
/// point 80 m north, passed at 0.4 m/s in a current of 0.35 m/s setting west (onto the rock):
/// the vehicle turns to starboard, the rock leaves the 90 deg fan while it is still abeam, and
/// deciding on the last scan alone (`memory_m = 0`) steps the heading back towards the point
/// while the current carries the vehicle sideways into the rock (measured: a collision at
/// 100.3 s). With the returns remembered within 15 m (the default) the heading is held until the
/// way along it and along the track is clear (measured: clearance 0.72 m, the point reached).
#[test]
fn a_rock_out_of_the_fan_is_remembered_in_a_cross_current() {
    let toml = |memory: f64| {
        format!(
            "name = \"cross-current\"\n[initial]\nposition = [0.0, 0.0, 5.0]\nheading_deg = 0.0\n\
             [route]\nwaypoints = [[80.0, 0.0]]\nacceptance_radius = 3.0\ncruise_speed = 0.4\n\
             [current]\nvelocity = [0.0, -0.35, 0.0]\n\
             [[obstacle]]\ncenter = [40.0, -4.0]\nradius = 5.0\n\
             [avoidance]\nmemory_m = {memory}\n[sim]\nt_max = 600.0\n"
        )
    };
    let fly_with = |memory: f64| {
        let s = Scenario::from_toml_str(&toml(memory), "cross-current.toml").unwrap();
        fly(&s).0
    };
    let forgetful = fly_with(0.0);
    assert!(
        forgetful.clearance.collided,
        "without memory: {:?}, clearance {:?}",
        forgetful.stop, forgetful.clearance.min_clearance
    );
    let r = fly_with(15.0);
    all_reached("cross-current", &r);
    let c = r.clearance.min_clearance.unwrap();
    println!(
        "with memory: clearance {c:.2} m, t = {:.1} s",
        r.final_state.t
    );
    assert!(!r.clearance.collided && c > 0.5, "clearance {c} m");
}
