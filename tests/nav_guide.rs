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
    let j = common::json_of(
        common::bin()
            .arg("guide")
            .arg(common::scenario_path("fig5_4_yaw_final_values.toml"))
            .args(["--nav", "ekf", "--json", "--csv"])
            .arg(&csv)
            .arg("--plot")
            .arg(&svg),
    );
    assert_eq!(j["stop"]["reason"], "completed");
    assert!(j["nav"]["position_rmse_m"].as_f64().unwrap() < 1.0);
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        format!(
            "{},{},{}",
            rov_oc::report::CSV_HEADER,
            rov_oc::report::CSV_NAV_COLUMNS,
            rov_oc::report::CSV_TRACK_COLUMNS
        )
    );
    // Every column but the active waypoint's, and the track errors (empty once done).
    let rows: Vec<Vec<f64>> = lines
        .map(|l| {
            l.split(',')
                .enumerate()
                .filter(|(i, _)| *i != 19 && *i < 28)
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
    assert_eq!(
        text.lines().next().unwrap(),
        format!(
            "{},{}",
            rov_oc::report::CSV_HEADER,
            rov_oc::report::CSV_TRACK_COLUMNS
        )
    );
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

/// `name` flown by LOS or, with `oc`, by WPG-OC on the embedded database, on navigation `mode`.
fn fly_map(s: &Scenario, oc: bool, mode: NavMode) -> MissionResult {
    let params = VehicleParams::dst_r100_4();
    if oc {
        let db = rov_oc::db::embedded::default_database().unwrap();
        let lookup = rov_oc::db::lookup::Lookup::new(db).unwrap();
        run_scenario_with(s, &params, &mut s.oc_guidance(lookup, 2.2), mode).unwrap()
    } else {
        run_scenario_with(s, &params, &mut s.los_guidance(), mode).unwrap()
    }
}

/// Flying on the estimate costs what flying on the truth costs: the autopilots act on the
/// model-aided speed observer and the gyro-propagated estimate, not on the raw readings
/// (`docs/navigation.md`, "Control on the estimate"). Measured: LOS +1.2 % / +1.1 %, OC
/// +1.9 % / +1.9 % on maps 1 / 2.
fn maps_on_the_ekf_within_3_percent(oc: bool) {
    let method = if oc { "oc" } else { "los" };
    for name in ["fig5_20_map1.toml", "fig5_21_map2.toml"] {
        let s = scenario(name);
        let truth = fly_map(&s, oc, NavMode::Truth);
        let ekf = fly_map(&s, oc, NavMode::Ekf);
        all_reached(name, &truth);
        all_reached(name, &ekf);
        let rel = ekf.final_state.energy / truth.final_state.energy - 1.0;
        println!(
            "{name} {method}: truth {:.1} J, EKF {:.1} J ({:+.2} %)",
            truth.final_state.energy,
            ekf.final_state.energy,
            100.0 * rel
        );
        assert!(
            rel.abs() < 0.03,
            "{name} {method}: EKF energy {:+.2} % off the truth's",
            100.0 * rel
        );
        // Consistency kept: the NEES of a consistent filter averages 4 and 95 % of its
        // samples fall in the per-sample band.
        let n = NavSummary::new(&s, &ekf).unwrap();
        assert!(
            (3.0..=6.0).contains(&n.nees_mean),
            "{name} {method}: NEES mean {}",
            n.nees_mean
        );
        assert!(n.nees_inside_95 >= 0.9, "{name}: {}", n.nees_inside_95);
        // The vertical thruster, idle on the truth in the yaw plane, is not worked by noise.
        let a = MissionSummary::new(&s, method, &ekf).thrust_activity;
        assert!(a[3] < 2.0, "{name} {method}: T4 activity {} N/s", a[3]);
    }
}

#[test]
fn maps_flown_by_los_on_the_ekf_cost_within_3_percent_of_the_true_state() {
    maps_on_the_ekf_within_3_percent(false);
}

#[test]
fn maps_flown_by_oc_on_the_ekf_cost_within_3_percent_of_the_true_state() {
    maps_on_the_ekf_within_3_percent(true);
}
