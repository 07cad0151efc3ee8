//! `rov-oc export`: every shipped scenario and imported mission, exported as a QGroundControl
//! plan and as `QGC WPL 110` text and imported again, gives the same waypoints, start, final
//! values and cruise speed; the plan has the fields QGroundControl writes (checked against a
//! file QGroundControl saved) and the values ArduSub's mission code accepts; the final
//! approach is a turn-in point and a final straight at `psi_f`; a flown export carries the
//! run's mean speeds; and the command checks its flags before it flies.

mod common;

use common::{bin, scenario_path, shipped_scenarios};
use rov_oc::export::{self, qgc, speeds, ArduSubMission, Role, DEFAULT_ORIGIN};
use rov_oc::guidance::approach::ApproachConfig;
use rov_oc::guidance::Plane;
use rov_oc::import::mavlink::{bearing_deg, heading_difference};
use rov_oc::import::{parse_mission, read_mission, Format, ImportOptions};
use rov_oc::scenario::Scenario;
use serde_json::Value;
use std::path::{Path, PathBuf};

fn imported_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/imported")
}

/// Every shipped scenario, and every shipped mission file imported.
fn every_scenario() -> Vec<(String, Scenario)> {
    let mut out: Vec<(String, Scenario)> = shipped_scenarios()
        .iter()
        .map(|p| (p.display().to_string(), Scenario::from_file(p).unwrap()))
        .collect();
    for name in [
        "harbour_survey.plan",
        "harbour_survey.waypoints",
        "uuv_inspection.yaml",
    ] {
        let p = imported_dir().join(name);
        let m = read_mission(&p, None, &ImportOptions::default()).unwrap();
        out.push((name.to_string(), m.to_scenario().unwrap()));
    }
    out
}

fn planned(s: &Scenario) -> ArduSubMission {
    export::mission(s, DEFAULT_ORIGIN, &speeds::planned(s), None).unwrap()
}

/// `text` in `format` read back around the export's origin.
fn read_back(text: &str, format: Format) -> Scenario {
    let opts = ImportOptions {
        origin: Some(DEFAULT_ORIGIN),
        ..ImportOptions::default()
    };
    let m = parse_mission(text, "exported", format, &opts).unwrap();
    assert!(m.unsupported.is_empty(), "{:?}", m.unsupported);
    m.to_scenario().unwrap()
}

fn same_heading(a: Option<f64>, b: Option<f64>) -> bool {
    match (a, b) {
        (Some(a), Some(b)) => heading_difference(a, b).abs() < 1e-6,
        (a, b) => a == b,
    }
}

#[test]
fn every_shipped_scenario_round_trips_through_both_formats() {
    let all = every_scenario();
    assert_eq!(all.len(), 19, "16 scenario files and 3 missions");
    for (name, s) in &all {
        let m = planned(s);
        for (text, format) in [
            (qgc::plan_json(&m), Format::QgcPlan),
            (qgc::wpl(&m), Format::QgcWpl),
        ] {
            let at = format!("{name} as {}", format.name());
            let b = read_back(&text, format);
            assert_eq!(b.waypoints_ned(), s.waypoints_ned(), "{at}");
            let (f, g) = (&s.final_values, &b.final_values);
            assert_eq!((g.u, g.w), (f.u, f.w), "{at}");
            assert!(same_heading(g.psi_deg, f.psi_deg), "{at}: {g:?} vs {f:?}");
            assert_eq!(b.route.cruise_speed, s.route.cruise_speed, "{at}");
            assert_eq!(b.route.acceptance_radius, s.route.acceptance_radius, "{at}");
            assert_eq!(b.initial.position, s.initial.position, "{at}");
            if s.initial.position[2] > 0.0 {
                let (h0, h1) = (s.initial.heading_deg, b.initial.heading_deg);
                assert!(same_heading(Some(h1), Some(h0)), "{at}: heading {h1}");
            }
            // A yaw-plane route stays one; the pitch plane reads as 3D.
            let plane = if s.plane() == Plane::Pitch {
                Plane::ThreeD
            } else {
                s.plane()
            };
            assert_eq!(b.plane(), plane, "{at}");
        }
    }
}

/// The key names of a JSON object.
fn keys(v: &Value) -> Vec<String> {
    let mut k: Vec<String> = v.as_object().unwrap().keys().cloned().collect();
    k.sort();
    k
}

/// The first item of `command` in a plan's items.
fn item_of(plan: &Value, command: u64) -> &Value {
    plan["mission"]["items"]
        .as_array()
        .unwrap()
        .iter()
        .find(|i| i["command"] == command)
        .unwrap()
}

#[test]
fn the_plan_has_the_fields_qgroundcontrol_writes() {
    let s = common::scenario("fig5_20_map1.toml");
    let ours: Value = serde_json::from_str(&qgc::plan_json(&planned(&s))).unwrap();
    // A plan QGroundControl saved for ArduSub has the same keys at every level.
    let theirs: Value = serde_json::from_str(
        &std::fs::read_to_string(imported_dir().join("harbour_survey.plan")).unwrap(),
    )
    .unwrap();
    for path in ["", "/mission", "/geoFence", "/rallyPoints"] {
        let (a, b) = (ours.pointer(path).unwrap(), theirs.pointer(path).unwrap());
        assert_eq!(keys(a), keys(b), "keys of `{path}`");
    }
    for command in [16, 178] {
        let (a, b) = (item_of(&ours, command), item_of(&theirs, command));
        assert_eq!(keys(a), keys(b), "keys of a command-{command} item");
    }
    assert_eq!(ours["fileType"], "Plan");
    assert_eq!(ours["version"], 1);
    assert!(ours["groundStation"].is_string());
    let mission = &ours["mission"];
    assert_eq!(mission["version"], 2);
    assert_eq!(mission["firmwareType"], 3, "MAV_AUTOPILOT_ARDUPILOTMEGA");
    assert_eq!(mission["vehicleType"], 12, "MAV_TYPE_SUBMARINE");
    assert_eq!(mission["cruiseSpeed"], 0.65);
    assert_eq!(mission["hoverSpeed"], 0.65);
    let home: Vec<f64> = serde_json::from_value(mission["plannedHomePosition"].clone()).unwrap();
    assert_eq!(home, vec![60.3946, 5.3131, 0.0]);
    for key in ["circles", "polygons"] {
        assert_eq!(ours["geoFence"][key], Value::Array(Vec::new()));
    }
    assert_eq!(ours["rallyPoints"]["points"], Value::Array(Vec::new()));
    let items = mission["items"].as_array().unwrap();
    // Start, five waypoints and the turn-in point, each after its leg's speed.
    assert_eq!(items.len(), 14);
    for (k, it) in items.iter().enumerate() {
        assert_eq!(it["type"], "SimpleItem");
        assert_eq!(it["doJumpId"], k as u64 + 1);
        assert_eq!(it["autoContinue"], true);
        let p = it["params"].as_array().unwrap();
        assert_eq!(p.len(), 7);
        // ArduPilot refuses NaN (null) in params 1-3 of any item.
        assert!(p[..3].iter().all(Value::is_number), "item {k}: {p:?}");
        let expect = if k % 2 == 0 { 178 } else { 16 };
        assert_eq!(it["command"], expect, "item {k}");
        if expect == 178 {
            // QGroundControl's speed item: ground speed, throttle unchanged.
            assert_eq!((&p[0], &p[2]), (&Value::from(1.0), &Value::from(-1.0)));
            assert!(p[3..].iter().all(|v| v == 0.0), "item {k}: {p:?}");
        } else {
            // Relative altitude, below the surface (ArduSub refuses a target above it).
            assert_eq!(it["frame"], 3);
            assert!(p[6].as_f64().unwrap() <= 0.0 && it["Altitude"] == p[6]);
            assert_eq!(p[1], 3.0, "the acceptance radius");
        }
    }
}

#[test]
fn the_final_approach_is_a_turn_in_point_and_a_final_straight_at_psi_f() {
    let s = common::scenario("fig5_20_map1.toml");
    let m = planned(&s);
    let n = m.points.len();
    let (k, w) = (&m.points[n - 2], &m.points[n - 1]);
    assert_eq!((k.role, w.role), (Role::FinalSegment, Role::Waypoint));
    let (a, b) = ([k.ned_m[0], k.ned_m[1]], [w.ned_m[0], w.ned_m[1]]);
    // 3 m + 12 s at 0.65 m/s, as LOS plans it (longer than two turn radii, 7.45 m).
    let straight = ApproachConfig::for_speed(0.65, 3.0).straight;
    assert!((straight - 10.8).abs() < 1e-12, "{straight}");
    assert!(((b[0] - a[0]).hypot(b[1] - a[1]) - straight).abs() < 1e-9);
    assert!(heading_difference(bearing_deg(a, b), -40.0).abs() < 1e-9);
    assert_eq!((k.heading_deg, w.heading_deg), (Some(-40.0), Some(-40.0)));
    // The straight is flown at u_f, the leg before it at the cruise speed.
    assert_eq!((k.speed_mps, w.speed_mps), (Some(0.65), Some(0.7)));
    let wpl = qgc::wpl(&m);
    let last: Vec<&str> = wpl.lines().rev().take(3).collect();
    assert!(last[0].contains("\t320.000000\t") && last[2].contains("\t320.000000\t"));
    assert!(last[1].contains("\t178\t1.000000\t0.700000\t-1.000000\t"));
}

#[test]
fn the_final_segment_sinks_at_w_f_and_begins_at_the_final_radius_without_psi_f() {
    // 3D with psi_f: the turn-in point is higher by w_f / u_f times the straight.
    let s = common::scenario("sec5_3_5_oc_3d.toml");
    let m = planned(&s);
    let (k, w) = (&m.points[m.points.len() - 2], m.points.last().unwrap());
    let length = (w.ned_m[0] - k.ned_m[0]).hypot(w.ned_m[1] - k.ned_m[1]);
    let sink = 0.5 * (w.ned_m[2] - k.ned_m[2]) / length;
    assert!((sink - 0.3).abs() < 1e-12, "{sink} m/s at 0.5 m/s");
    // The pitch plane: the point 6 m (the final radius) before the last waypoint along the
    // leg, 5.69 m horizontally, on the slope 0.2 / 0.6, heading north (its bearing).
    let s = common::scenario("fig5_6_pitch_plane.toml");
    let m = planned(&s);
    let k = &m.points[m.points.len() - 2];
    let h = 6.0 * 30.0 / (30.0f64.powi(2) + 10.0f64.powi(2)).sqrt();
    assert!((k.ned_m[0] - (160.0 - h)).abs() < 1e-9 && k.ned_m[1].abs() < 1e-9);
    assert!(
        (k.ned_m[2] - (20.0 - h / 3.0)).abs() < 1e-9,
        "{:?}",
        k.ned_m
    );
    assert_eq!(k.heading_deg, Some(0.0));
    assert!(
        qgc::wpl(&m).contains("\t360.000000\t"),
        "north is written 360"
    );
    // No w_f: a level final segment.
    let p = imported_dir().join("uuv_inspection.yaml");
    let s = read_mission(&p, None, &ImportOptions::default())
        .unwrap()
        .to_scenario()
        .unwrap();
    let m = planned(&s);
    let (k, w) = (&m.points[m.points.len() - 2], m.points.last().unwrap());
    assert_eq!((k.role, k.ned_m[2]), (Role::FinalSegment, w.ned_m[2]));
}

#[test]
fn flown_speeds_are_the_runs_mean_speeds_over_ground() {
    // One leg: its speed is the horizontal path length over the mission time.
    let s = common::scenario("fig5_24_current_x.toml");
    let r = common::fly_los(&s);
    let v = speeds::flown(&s, &r, None).unwrap();
    let t = r.log.last().unwrap().sample.t;
    assert!(
        (v.legs[0] - r.path_length / t).abs() <= 5e-4,
        "{v:?}, {} m in {t} s",
        r.path_length
    );
    // Map 1 under LOS: the legs near the 0.65 m/s cruise speed, the final straight near the
    // 0.7 m/s of u_f.
    let s = common::scenario("fig5_20_map1.toml");
    let r = common::fly_los(&s);
    let start = export::final_segment_start(&s, None).unwrap();
    let v = speeds::flown(&s, &r, start).unwrap();
    assert_eq!(v.legs.len(), 5);
    for u in &v.legs {
        assert!((u - 0.65).abs() < 0.02, "{v:?}");
    }
    let last = v.final_segment.unwrap();
    assert!((last - 0.7).abs() < 0.01, "{v:?}");
    // A run cut short gives no speeds.
    let mut short = s.clone();
    short.sim.t_max = 100.0;
    let e = speeds::flown(&short, &common::fly_los(&short), start).unwrap_err();
    assert!(e.contains("time limit"), "{e}");
}

#[test]
fn given_speeds_come_back_per_leg_and_as_the_cruise_speed_of_the_same_time() {
    let s = common::scenario("fig5_20_map1.toml");
    let given = export::LegSpeeds {
        legs: vec![0.5, 0.6, 0.7, 0.6, 0.5],
        final_segment: Some(0.7),
    };
    let m = export::mission(&s, DEFAULT_ORIGIN, &given, None).unwrap();
    let opts = ImportOptions {
        origin: Some(DEFAULT_ORIGIN),
        ..ImportOptions::default()
    };
    let back = parse_mission(&qgc::plan_json(&m), "given.plan", Format::QgcPlan, &opts).unwrap();
    let legs: Vec<Option<f64>> = back.waypoints.iter().map(|w| w.speed_mps).collect();
    let want: Vec<Option<f64>> = given.legs.iter().map(|u| Some(*u)).collect();
    assert_eq!(legs, want);
    assert_eq!(back.final_u_mps, Some(0.7));
    // The route's length over the time its legs take at those speeds.
    let (mut at, mut length, mut time) = (s.initial.position, 0.0, 0.0);
    for (w, u) in s.waypoints_ned().iter().zip(&given.legs) {
        let d = ((w[0] - at[0]).powi(2) + (w[1] - at[1]).powi(2)).sqrt();
        (length, time, at) = (length + d, time + d / u, *w);
    }
    let cruise = back.cruise_speed_mps.unwrap();
    assert!(
        (cruise - length / time).abs() < 1e-9,
        "{cruise} vs {}",
        length / time
    );
    assert!(back
        .notes
        .iter()
        .any(|n| n.contains("the legs' speeds differ")));
}

fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn the_command_checks_its_flags_before_it_flies() {
    let map1 = scenario_path("fig5_20_map1.toml");
    let run = |args: &[&str]| bin().arg("export").arg(&map1).args(args).output().unwrap();
    for (args, says) in [
        (&["--out", "x.plan", "--method", "oc"][..], "add --flown"),
        (
            &["--out", "x.plan", "--db", "d.rovdb"],
            "--db need(s) --flown",
        ),
        (&["--out", "x.mission"], "give --format plan or wpl"),
        (&["--out", "/no/such/folder/x.plan"], "does not exist"),
        (&["--out", "x.plan", "--origin", "91,0"], "--origin"),
        (
            &["--out", "x.plan", "--speeds", "0.5"],
            "1 speeds for 5 legs",
        ),
        (
            &["--out", "x.plan", "--speeds", "0.5,0.6,0,0.6,0.6"],
            "speeds[2]",
        ),
        (
            &["--out", "x.plan", "--flown", "--speeds", "0.5"],
            "drop one",
        ),
    ] {
        let o = run(args);
        assert!(!o.status.success(), "{args:?} was accepted");
        assert!(stderr(&o).contains(says), "{args:?}: {}", stderr(&o));
        assert!(!Path::new("x.plan").exists());
    }
}

#[test]
fn the_command_writes_to_stdout_and_says_what_is_not_written() {
    let o = bin()
        .arg("export")
        .arg(scenario_path("fig5_36_one_obstacle.toml"))
        .args(["--out", "-", "--format", "wpl"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8(o.stdout.clone()).unwrap();
    assert!(text.starts_with("QGC WPL 110\n0\t1\t0\t16\t"), "{text}");
    // The summary goes to stderr, with the obstacle that ArduSub will not avoid.
    assert!(
        stderr(&o).contains("obstacle(s) are not written"),
        "{}",
        stderr(&o)
    );
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("flown.plan");
    let v = common::json_of(
        bin()
            .arg("export")
            .arg(scenario_path("fig5_24_current_x.toml"))
            .args(["--flown", "--json", "--out"])
            .arg(&out),
    );
    assert_eq!(
        (v["speeds"].as_str(), v["method"].as_str()),
        (Some("flown"), Some("los"))
    );
    let notes = v["notes"].as_array().unwrap();
    assert!(
        notes
            .iter()
            .any(|n| n.as_str().unwrap().contains("current")),
        "{v}"
    );
    let back = read_mission(&out, None, &ImportOptions::default()).unwrap();
    let flown = v["points"][1]["speed_mps"].as_f64().unwrap();
    assert_eq!(back.cruise_speed_mps, Some(flown));
}

#[test]
fn the_shipped_example_is_what_the_command_writes() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/exported");
    for name in ["fig5_20_map1.plan", "fig5_20_map1.waypoints"] {
        let o = bin()
            .arg("export")
            .arg(scenario_path("fig5_20_map1.toml"))
            .args(["--out", "-"])
            .args([
                "--format",
                if name.ends_with("plan") {
                    "plan"
                } else {
                    "wpl"
                },
            ])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
        let shipped = std::fs::read(dir.join(name)).unwrap();
        assert!(
            o.stdout == shipped,
            "scenarios/exported/{name} is not what `rov-oc export` writes: regenerate it \
             (scenarios/exported/README.md)"
        );
    }
}
