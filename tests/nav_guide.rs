//! `rov-oc guide --nav ekf` (Chapter 6 in the loop): guidance and autopilots on the EKF
//! estimate still reach every waypoint, the estimation error stays inside its 3-sigma bound,
//! the CSV and SVG carry the estimate, and bad `[nav]` fields give file+field errors.

mod common;

use common::{all_reached, scenario, scenario_error as err};
use rov_oc::guidance::mission::MissionResult;
use rov_oc::report::{MissionSummary, NavSummary};
use rov_oc::scenario::Scenario;
use rov_oc::scenario::{run_scenario_with, NavMode};
use rov_oc::vehicle::VehicleParams;

fn fly(s: &Scenario) -> MissionResult {
    let params = VehicleParams::dst_r100_4();
    run_scenario_with(s, &params, &mut s.los_guidance(), NavMode::Ekf).unwrap()
}

fn check(name: &str, s: &Scenario) -> NavSummary {
    let r = fly(s);
    all_reached(name, &r);
    let n = NavSummary::new(s, &r).unwrap();
    println!("{name}: {n:?}");
    assert_eq!(n.filter_errors, 0);
    for (i, f) in n.inside_3sigma.iter().enumerate() {
        assert!(*f >= 0.95, "{name}: component {i} inside 3 sigma {f}");
    }
    // Accepted on the estimate; the truth is near: within rho + 3 m (the horizontal 3-sigma
    // bound is about 1 m after settling).
    for d in n.true_distance_at_acceptance.iter().flatten() {
        assert!(*d < s.route.acceptance_radius + 3.0, "{name}: {d}");
    }
    n
}

#[test]
fn shipped_los_scenarios_flown_on_the_ekf_reach_every_waypoint() {
    for name in ["fig5_4_yaw_final_values.toml", "fig5_7_3d.toml"] {
        let s = scenario(name);
        check(name, &s);
    }
}

#[test]
fn a_bad_initial_estimate_converges_and_the_run_still_completes() {
    let mut s = scenario("fig5_4_yaw_final_values.toml");
    // The thesis' worst guess [5, 5, 5, 1 rad] relative to the start.
    s.nav_sim.initial_error = [5.0, 5.0, 5.0, 1f64.to_degrees()];
    let n = check("initial error", &s);
    for t in n.settling_time {
        assert!(t.is_some_and(|t| t < 10.0), "{n:?}");
    }
}

#[test]
fn the_seed_fixes_the_run() {
    let s = scenario("fig5_27_current_xy.toml");
    let (a, b) = (fly(&s), fly(&s));
    assert_eq!(a.final_state, b.final_state);
    let mut s2 = s.clone();
    s2.nav_sim.seed = 99;
    assert_ne!(fly(&s2).final_state, a.final_state);
    // Truth navigation differs from the EKF run and has no trace.
    let t = common::fly_los(&s);
    assert!(t.nav.is_none() && MissionSummary::new(&s, "los", &t).nav.is_none());
    assert_ne!(t.final_state, a.final_state);
}

#[cfg(feature = "cli")]
#[test]
fn guide_cli_writes_estimate_columns_and_the_error_panel() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("a.csv");
    let svg = dir.path().join("a.svg");
    let out = common::bin()
        .arg("guide")
        .arg(common::scenario_path("fig5_4_yaw_final_values.toml"))
        .args(["--nav", "ekf", "--json", "--csv"])
        .arg(&csv)
        .arg("--plot")
        .arg(&svg)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(j["stop"]["reason"], "completed");
    assert!(j["nav"]["position_rmse_m"].as_f64().unwrap() < 1.0);
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        format!(
            "{},{}",
            rov_oc::report::CSV_HEADER,
            rov_oc::report::CSV_NAV_COLUMNS
        )
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| {
            l.split(',')
                .enumerate()
                .filter(|(i, _)| *i != 19)
                .map(|(_, v)| v.parse::<f64>().unwrap())
                .collect()
        })
        .collect();
    // After settling the estimate is near the truth and the sigmas are positive.
    for r in rows.iter().filter(|r| r[0] > 20.0) {
        assert!(
            (r[1] - r[19]).abs() < 3.0 && (r[2] - r[20]).abs() < 3.0,
            "{r:?}"
        );
        assert!(r[23..27].iter().all(|s| *s > 0.0));
    }
    let plot = std::fs::read_to_string(&svg).unwrap();
    assert!(
        plot.contains("estimation error")
            && plot.contains("3 sigma")
            && plot.contains("EKF estimate")
    );
    // Truth navigation keeps the plain CSV.
    let out = common::bin()
        .arg("guide")
        .arg(common::scenario_path("fig5_4_yaw_final_values.toml"))
        .args(["--nav", "truth", "--csv"])
        .arg(&csv)
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(text.lines().next().unwrap(), rov_oc::report::CSV_HEADER);
}

#[test]
fn bad_nav_fields_name_file_and_field() {
    let route = "[route]\nwaypoints = [[50.0, 0.0]]\n";
    let cases = [
        (
            "[nav]\nposition = { std_m = -1.0, rate_hz = 1.0 }\n",
            "nav.position.std_m",
        ),
        (
            "[nav]\ndepth = { std_m = 0.05, rate_hz = 0.0 }\n",
            "nav.depth.rate_hz",
        ),
        (
            "[nav]\nheading = { std_deg = nan, rate_hz = 10.0 }\n",
            "nav.heading.std_deg",
        ),
        (
            "[nav]\nadaptive = { enabled = true, floor = 2.0 }\n",
            "nav.adaptive.floor",
        ),
        ("[nav]\ndvl = { std_mps = -0.1 }\n", "nav.dvl.std_mps"),
        (
            "[nav_sim]\nfilter_rate_hz = 0.0\n",
            "nav_sim.filter_rate_hz",
        ),
        (
            "[nav_sim]\nfilter_rate_hz = 1000.0\n",
            "nav_sim.filter_rate_hz",
        ),
        (
            "[nav_sim]\ninitial_error = [0.0, 0.0, 0.0, 400.0]\n",
            "nav_sim.initial_error[3]",
        ),
    ];
    for (extra, field) in cases {
        let e = err(&format!("{route}{extra}"));
        assert!(
            e.starts_with("bad.toml") && e.contains(field),
            "{extra}: {e}"
        );
    }
    // Unknown fields and wrong types: the line and the field.
    let e = err(&format!(
        "{route}[nav]\nposiiton = {{ std_m = 1.0, rate_hz = 1.0 }}\n"
    ));
    assert!(
        e.starts_with("bad.toml:4:") && e.contains("posiiton"),
        "{e}"
    );
    let e = err(&format!(
        "{route}[nav]\nposition = {{ std_m = \"x\", rate_hz = 1.0 }}\n"
    ));
    assert!(
        e.starts_with("bad.toml:4:") && e.contains("nav.position"),
        "{e}"
    );
    let e = err(&format!("{route}[nav_sim]\nsed = 3\n"));
    assert!(e.starts_with("bad.toml:") && e.contains("sed"), "{e}");
    // A partial [nav] table keeps the other defaults.
    let s = Scenario::from_toml_str(
        &format!("{route}[nav]\nheading = {{ std_deg = 3.0, rate_hz = 5.0 }}\n"),
        "ok.toml",
    )
    .unwrap();
    assert_eq!(s.nav_config().heading.std_deg, 3.0);
    assert_eq!(
        s.nav_config().position,
        rov_oc::nav::NavConfig::default().position
    );
}
