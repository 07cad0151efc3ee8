//! Scenario files: every shipped one loads; malformed and invalid files give errors that name
//! the file, the field and (for parse errors) the line.

mod common;

use common::{scenario_error as err, shipped_scenarios};
use rov_oc::guidance::Plane;
use rov_oc::input::InputErrorKind;
use rov_oc::scenario::Scenario;
use std::path::Path;

#[test]
fn every_shipped_scenario_loads() {
    let all = shipped_scenarios();
    for p in &all {
        Scenario::from_file(p).unwrap_or_else(|e| panic!("{e}"));
    }
    assert!(all.len() >= 8, "{} scenarios", all.len());
}

#[test]
fn plane_is_inferred_from_the_waypoints() {
    let s = Scenario::from_toml_str("[route]\nwaypoints = [[1.0, 2.0, 3.0]]\n", "a").unwrap();
    assert_eq!(s.plane(), Plane::ThreeD);
}

#[test]
fn wrong_type_names_file_line_and_field() {
    let e = err("name = \"x\"\n[route]\nwaypoints = [[1.0, 0.0]]\nacceptance_radius = \"big\"\n");
    assert!(e.starts_with("bad.toml:4:"), "{e}");
    assert!(e.contains("route.acceptance_radius"), "{e}");
}

#[test]
fn unknown_field_names_file_line_and_field() {
    let e = err("[route]\nwaypoints = [[1.0, 0.0]]\nacceptanse_radius = 2.0\n");
    assert!(e.starts_with("bad.toml:3:"), "{e}");
    assert!(e.contains("acceptanse_radius"), "{e}");
    let e = err("[route]\nwaypoints = [[1.0, 0.0]]\n[sim]\ndt = 0.01\nfoo = 1\n");
    assert!(e.contains("bad.toml:5:") && e.contains("sim.foo"), "{e}");
}

#[test]
fn missing_route_names_the_field() {
    let e = err("[initial]\nheading_deg = 0.0\n");
    assert!(
        e.contains("bad.toml:") && e.contains("field `route`"),
        "{e}"
    );
}

#[test]
fn invalid_values_name_file_and_field() {
    let base = "[route]\nwaypoints = [[10.0, 0.0]]\n";
    for (extra, field) in [
        ("acceptance_radius = -1.0\n", "route.acceptance_radius"),
        ("acceptance_radius = nan\n", "route.acceptance_radius"),
        ("rho_max = 0.5\n", "route.rho_max"),
        ("cruise_speed = 3.0\n", "route.cruise_speed"),
        ("[sim]\ndt = 0.0\n", "sim.dt"),
        ("[sim]\nt_max = inf\n", "sim.t_max"),
        (
            "[autopilot]\nthruster_weight = 2.5\n",
            "autopilot.thruster_weight",
        ),
        (
            "[current]\nvelocity = [0.9, 0.0, 0.0]\n",
            "current.velocity",
        ),
        ("[final]\nw = 0.1\n", "final.w"),
        (
            "[initial]\nposition = [0.0, 0.0, -3.0]\n",
            "initial.position[2]",
        ),
    ] {
        let e = err(&format!("{base}{extra}"));
        // `bad.toml:LINE:COLUMN: field `...`: the line of the field (or of its table).
        let at = e.strip_prefix("bad.toml:").unwrap_or("");
        assert!(at.starts_with(|c: char| c.is_ascii_digit()), "{e}");
        assert!(e.contains(&format!("`{field}`")), "{field}: {e}");
    }
}

#[test]
fn waypoint_errors_name_the_waypoint() {
    for (wps, field) in [
        ("[]", "route.waypoints"),
        ("[[1.0]]", "route.waypoints[0]"),
        ("[[1.0, 0.0], [1.0, 2.0, 3.0]]", "route.waypoints[1]"),
        ("[[1.0, 0.0, 500.0]]", "route.waypoints[0][2]"),
        ("[[1.0, 0.0, -1.0]]", "route.waypoints[0][2]"),
    ] {
        let e = err(&format!("[route]\nwaypoints = {wps}\n"));
        assert!(e.contains(&format!("`{field}`")), "{wps}: {e}");
    }
    let e = err("[route]\nplane = \"pitch\"\nwaypoints = [[10.0, 5.0, 3.0]]\n");
    assert!(
        e.contains("route.waypoints[0]") && e.contains("pitch plane"),
        "{e}"
    );
}

#[test]
fn a_missing_file_names_the_file() {
    let e = Scenario::from_file(Path::new("/nonexistent/x.toml")).unwrap_err();
    assert_eq!(e.kind, InputErrorKind::Unreadable);
    assert!(e.to_string().contains("/nonexistent/x.toml"));
}
