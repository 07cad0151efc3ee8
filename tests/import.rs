//! Missions from QGroundControl (`.plan`, `QGC WPL 110`) and UUV Simulator (YAML) read as
//! scenarios: the shipped real-format files under scenarios/imported/, the geodetic conversion
//! against the design of those files, unsupported items reported by place and command id, bad
//! files refused with the place named, and a `.plan` mission flown end to end.

mod common;

use rov_oc::import::geodetic::Origin;
use rov_oc::import::{parse_mission, read_mission, Format, ImportOptions, Mission};
use rov_oc::scenario::Scenario;
use std::path::{Path, PathBuf};

fn imported(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios/imported")
        .join(name)
}

fn read(name: &str) -> Mission {
    read_mission(&imported(name), None, &ImportOptions::default()).unwrap_or_else(|e| panic!("{e}"))
}

/// The north/east positions (m) the harbour-survey files were made from (scenarios/imported/README.md).
const DESIGN: [[f64; 2]; 4] = [[25.0, 5.0], [45.0, 30.0], [30.0, 60.0], [5.0, 55.0]];

#[test]
fn the_plan_file_gives_the_designed_waypoints_speed_and_radius() {
    let m = read("harbour_survey.plan");
    assert_eq!(m.format, Format::QgcPlan);
    assert!(m.unsupported.is_empty(), "{:?}", m.unsupported);
    assert_eq!(m.waypoints.len(), 4);
    for (w, d) in m.waypoints.iter().zip(DESIGN) {
        // Coordinates were written with 9 decimals (0.1 mm); the design used the local radii.
        assert!(
            (w.ned_m[0] - d[0]).abs() < 0.01 && (w.ned_m[1] - d[1]).abs() < 0.01,
            "{w:?}"
        );
        assert_eq!(w.ned_m[2], 5.0);
    }
    assert_eq!(m.start_m, [0.0, 0.0, 0.0]);
    assert_eq!(m.cruise_speed_mps, Some(0.6));
    assert_eq!(m.acceptance_radius_m, Some(3.0));
    let s = m.to_scenario().unwrap();
    assert_eq!(s.plane(), rov_oc::guidance::Plane::ThreeD);
    assert_eq!(s.route.cruise_speed, 0.6);
    assert_eq!(s.route.acceptance_radius, 3.0);
    // The start heading points at the first waypoint, 25 m north and 5 m east.
    assert!((s.initial.heading_deg - 5f64.atan2(25.0).to_degrees()).abs() < 0.05);
    assert_eq!(s.name, "harbour_survey");
}

#[test]
fn the_wpl_file_of_the_same_mission_gives_the_same_waypoints() {
    let (a, b) = (
        read("harbour_survey.plan"),
        read("harbour_survey.waypoints"),
    );
    assert_eq!(b.format, Format::QgcWpl);
    assert_eq!(a.waypoints.len(), b.waypoints.len());
    for (p, q) in a.waypoints.iter().zip(&b.waypoints) {
        for i in 0..3 {
            assert!((p.ned_m[i] - q.ned_m[i]).abs() < 1e-6, "{p:?} {q:?}");
        }
    }
    assert_eq!(b.cruise_speed_mps, Some(0.6));
    assert_eq!(b.waypoints[0].item, "line 4 (seq 2)");
}

#[test]
fn the_uuv_file_becomes_ned_with_its_speed_and_final_heading() {
    let m = read("uuv_inspection.yaml");
    assert_eq!(m.format, Format::UuvYaml);
    let ned: Vec<[f64; 3]> = m.waypoints.iter().map(|w| w.ned_m).collect();
    // ENU (x east, y north, z up) to NED.
    assert_eq!(ned[0], [20.0, 5.0, 8.0]);
    assert_eq!(ned[3], [0.0, 50.0, 8.0]);
    assert_eq!(m.cruise_speed_mps, Some(0.5));
    // ENU heading -pi/2 (facing -y, south) is NED 180 deg.
    let psi = m.final_heading_deg.unwrap();
    assert!((psi.abs() - 180.0).abs() < 1e-4, "{psi}");
    let s = m.to_scenario().unwrap();
    assert_eq!(s.final_values.psi_deg, Some(psi));
}

#[test]
fn an_origin_given_moves_the_frame() {
    let m = read("harbour_survey.plan");
    // The origin at the first waypoint: it maps to (0, 0), home to minus its offset.
    let text = std::fs::read_to_string(imported("harbour_survey.plan")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let p = &v["mission"]["items"][1]["params"];
    let o = Origin::new(p[4].as_f64().unwrap(), p[5].as_f64().unwrap()).unwrap();
    let opts = ImportOptions {
        origin: Some(o),
        ..ImportOptions::default()
    };
    let moved = parse_mission(&text, "h.plan", Format::QgcPlan, &opts).unwrap();
    assert!(moved.waypoints[0].ned_m[0].abs() < 1e-6 && moved.waypoints[0].ned_m[1].abs() < 1e-6);
    for k in 0..2 {
        let d = moved.start_m[k] - (m.start_m[k] - m.waypoints[0].ned_m[k]);
        assert!(d.abs() < 1e-3, "{:?}", moved.start_m);
    }
}

/// A plan with the items the import does not fly.
const WITH_UNSUPPORTED: &str = r#"{
  "fileType": "Plan", "groundStation": "QGroundControl", "version": 1,
  "mission": { "version": 2, "vehicleType": 12, "firmwareType": 3,
    "plannedHomePosition": [47.3977, 8.5456, 0],
    "items": [
      {"type": "SimpleItem", "command": 16, "frame": 3, "autoContinue": true, "doJumpId": 1,
       "params": [0, 2, 0, null, 47.3979, 8.5456, -4]},
      {"type": "ComplexItem", "complexItemType": "survey", "version": 5},
      {"type": "SimpleItem", "command": 16, "frame": 10, "autoContinue": true, "doJumpId": 3,
       "params": [0, 2, 0, null, 47.3980, 8.5458, -4]},
      {"type": "SimpleItem", "command": 178, "frame": 2, "autoContinue": true, "doJumpId": 4,
       "params": [1, 0.5, -1, 0, 0, 0, 0]},
      {"type": "SimpleItem", "command": 16, "frame": 3, "autoContinue": true, "doJumpId": 5,
       "params": [0, 2, 0, null, 47.3981, 8.5459, -6]},
      {"type": "SimpleItem", "command": 178, "frame": 2, "autoContinue": true, "doJumpId": 6,
       "params": [1, 0.9, -1, 0, 0, 0, 0]},
      {"type": "SimpleItem", "command": 20, "frame": 2, "autoContinue": true, "doJumpId": 7,
       "params": [0, 0, 0, 0, 0, 0, 0]}
    ] } }"#;

#[test]
fn unsupported_items_are_listed_by_place_and_command() {
    let m = parse_mission(
        WITH_UNSUPPORTED,
        "u.plan",
        Format::QgcPlan,
        &ImportOptions::default(),
    )
    .unwrap();
    let listed: Vec<(&str, Option<u32>)> = m
        .unsupported
        .iter()
        .map(|u| (u.item.as_str(), u.command))
        .collect();
    assert_eq!(
        listed,
        vec![
            ("mission.items[1]", None),
            ("mission.items[2]", Some(16)),
            ("mission.items[5]", Some(178)),
            ("mission.items[6]", Some(20)),
        ]
    );
    assert!(
        m.unsupported[1].reason.contains("frame 10"),
        "{:?}",
        m.unsupported[1]
    );
    assert!(m.unsupported[3].reason.contains("RETURN_TO_LAUNCH"));
    // The supported waypoints are kept, the first speed is the cruise speed.
    assert_eq!(m.waypoints.len(), 2);
    assert_eq!(m.cruise_speed_mps, Some(0.5));
}

fn import_error(text: &str, format: Format) -> String {
    match parse_mission(text, "bad", format, &ImportOptions::default()) {
        Ok(m) => match m.to_scenario() {
            Ok(_) => panic!("accepted:\n{text}"),
            Err(e) => e.to_string(),
        },
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_files_are_refused_naming_the_place() {
    let wpl = "QGC WPL 110\n0\t1\t0\t16\t0\t0\t0\t0\t47.39\t8.54\t0\t1\n1\t0\t3\t16\t0\t2\t0\n";
    let e = import_error(wpl, Format::QgcWpl);
    assert!(
        e.starts_with("bad:3:") && e.contains("12 tab-separated columns"),
        "{e}"
    );
    let e = import_error(
        "QGC WPL 110\n1\t0\t3\t16\t0\t2\t0\t0\t47.39\t8.54\t-3\t1\n",
        Format::QgcWpl,
    );
    assert!(
        e.contains("no home position") && e.contains("--origin"),
        "{e}"
    );
    let above = "QGC WPL 110\n0\t1\t0\t16\t0\t0\t0\t0\t47.39\t8.54\t0\t1\n1\t0\t3\t16\t0\t2\t0\t0\t47.3902\t8.54\t4\t1\n";
    let e = import_error(above, Format::QgcWpl);
    assert!(
        e.contains("line 3 (seq 1)") && e.contains("above the surface"),
        "{e}"
    );
    let deep = above.replace("\t4\t1", "\t-140\t1");
    let e = import_error(&deep, Format::QgcWpl);
    assert!(
        e.contains("route.waypoints[0]") && e.contains("from line 3 (seq 1)"),
        "{e}"
    );
    let e = import_error("inertial_frame_id: map\nwaypoints: []\n", Format::UuvYaml);
    assert!(e.contains("inertial_frame_id"), "{e}");
    let e = import_error(
        "inertial_frame_id: world\nwaypoints:\n  - point: [1, 2]\n    max_forward_speed: 0.4\n",
        Format::UuvYaml,
    );
    assert!(e.contains("waypoints[0]"), "{e}");
    let e = import_error("{\"fileType\": \"Plan\", \"mission\": {}}", Format::QgcPlan);
    assert!(e.contains("mission.items"), "{e}");
    let e = import_error("{\"fileType\": ", Format::QgcPlan);
    assert!(e.starts_with("bad:1:"), "{e}");
}

#[test]
fn an_imported_scenario_round_trips_through_its_toml() {
    let s = read("harbour_survey.plan").to_scenario().unwrap();
    let back = Scenario::from_toml_str(&s.to_toml(), "written.toml").unwrap();
    assert_eq!(back, s);
}

#[test]
fn the_plan_mission_flies_end_to_end() {
    let s = read("harbour_survey.plan").to_scenario().unwrap();
    let r = common::fly_los(&s);
    common::all_reached("harbour_survey.plan", &r);
    let end = r.final_state.eta;
    let last = s.waypoints_ned()[3];
    let d = ((end[0] - last[0]).powi(2) + (end[1] - last[1]).powi(2) + (end[2] - last[2]).powi(2))
        .sqrt();
    assert!(
        d < 2.0 * s.route.acceptance_radius,
        "ended {d:.2} m from the last waypoint"
    );
    let s = read("uuv_inspection.yaml").to_scenario().unwrap();
    common::all_reached("uuv_inspection.yaml", &common::fly_los(&s));
}
