//! WPG-OC on the shipped scenarios: every waypoint reached, final values reported,
//! and on both maps less energy than WPG-LOS at a mission time within 10 % of LOS's.

mod common;

use common::{all_reached, fly_los, scenario};
use rov_oc::db::embedded::default_database;
use rov_oc::db::lookup::Lookup;
use rov_oc::guidance::mission::MissionResult;
use rov_oc::scenario::Scenario;

fn fly_oc(s: &Scenario) -> (MissionResult, usize, Vec<String>) {
    let db = default_database().unwrap();
    let mut g = s.oc_guidance(Lookup::new(db).unwrap(), 2.2);
    let r = common::fly(s, &mut g);
    (r, g.uses().len(), g.fallbacks().to_vec())
}

#[test]
fn oc_uses_less_energy_than_los_on_both_maps_at_a_similar_mission_time() {
    for name in ["fig5_20_map1.toml", "fig5_21_map2.toml"] {
        let s = scenario(name);
        let los = fly_los(&s);
        let (oc, entries, fallbacks) = fly_oc(&s);
        all_reached(name, &los);
        all_reached(name, &oc);
        let (el, eo) = (los.final_state.energy, oc.final_state.energy);
        let (tl, to) = (los.final_state.t, oc.final_state.t);
        let saving = 100.0 * (el - eo) / el;
        println!(
            "{name}: LOS {el:.0} J in {tl:.1} s, OC {eo:.0} J in {to:.1} s ({entries} entries, {} fallbacks): saving {saving:.2} %, time {:+.2} %",
            fallbacks.len(),
            100.0 * (to - tl) / tl
        );
        assert!(entries > 3, "{name}: OC flew only {entries} entries");
        assert!(eo < el, "{name}: OC {eo} J is not below LOS {el} J");
        assert!(
            (to - tl).abs() <= 0.10 * tl,
            "{name}: OC time {to} vs LOS {tl}"
        );
        // The thesis saved 0.45 %; require clearly more.
        assert!(saving > 2.0, "{name}: saving only {saving:.2} %");
    }
}

#[test]
fn oc_reaches_every_waypoint_in_3d_and_under_currents() {
    for name in [
        "sec5_3_5_oc_3d.toml",
        "fig5_29_31_oc_current_0p0_m0p2.toml",
        "fig5_29_31_oc_current_m0p1_0p0.toml",
        "fig5_29_31_oc_current_0p1_m0p2.toml",
    ] {
        let s = scenario(name);
        let (r, entries, fallbacks) = fly_oc(&s);
        let f = &r.final_state;
        println!(
            "{name}: {:.1} s, {:.0} J, {entries} entries, fallbacks {fallbacks:?}; final u {:.3} w {:.3} psi {:.2}",
            f.t,
            f.energy,
            f.nu[0],
            f.nu[2],
            f.eta[5].to_degrees()
        );
        all_reached(name, &r);
        assert!(entries > 0, "{name}: no database entry flown");
    }
}

#[cfg(feature = "cli")]
#[test]
fn compare_command_reports_both_runs_and_a_time_matched_los() {
    for map in ["scenarios/fig5_20_map1.toml", "scenarios/fig5_21_map2.toml"] {
        compare_map(map);
    }
}

#[cfg(feature = "cli")]
fn compare_map(map: &str) {
    let v = common::json_of(
        common::bin()
            .args(["compare", map, "--json"])
            .current_dir(env!("CARGO_MANIFEST_DIR")),
    );
    let run = |i: usize, k: &str| v["runs"][i][k].as_f64().unwrap();
    let (tl, to) = (run(0, "time_s"), run(1, "time_s"));
    assert_eq!(v["runs"][0]["method"], "los");
    assert_eq!(v["runs"][1]["method"], "oc");
    for i in 0..2 {
        assert_eq!(
            v["runs"][i]["stop"]["reason"], "completed",
            "{map}: {}",
            v["runs"][i]
        );
        assert_eq!(v["runs"][i]["missed"], 0, "{map}: {}", v["runs"][i]);
    }
    let oc = &v["oc"];
    let tm = oc["los_time_matched"]["time_s"].as_f64().unwrap();
    assert!(oc["entries"].as_u64().unwrap() > 3);
    assert!(
        (tm - to).abs() < 0.03 * to,
        "time-matched LOS {tm} s vs OC {to} s (LOS {tl} s)"
    );
    let (el, eo) = (run(0, "energy_j"), run(1, "energy_j"));
    let em = oc["los_time_matched"]["energy_j"].as_f64().unwrap();
    // Both runs end fairly (every waypoint reached, psi_f and u_f met): the comparison prints
    // its percentages, and they are the energies' (OC measured +0.2 deg / 0.00 m/s off the
    // final values on both maps, after the planned final approach).
    let why = &v["endings"]["mismatch"];
    assert!(why.is_null(), "{map}: {why}");
    for i in 0..2 {
        assert_eq!(
            v["runs"][i]["arrival"]["met"], true,
            "{map}: {}",
            v["runs"][i]
        );
    }
    let change = v["energy_change_percent"]["oc"].as_f64().unwrap();
    assert!((change - 100.0 * (eo - el) / el).abs() < 1e-9);
    let matched = oc["energy_saving_time_matched_percent"].as_f64().unwrap();
    assert!((matched - 100.0 * (em - eo) / em).abs() < 1e-9);
    // The optimal trajectories, not only the slower flight, save energy: OC beats LOS flown at
    // OC's own mission time by at least 10 %. Measured on the shipped database 13.11 % on map 1
    // and 11.25 % on map 2 (docs/optimal-control.md: on a database whose energies differed by at
    // most 0.012 %, other entries won Algorithm 2's discrete choices and map 2 gave 9.88 %).
    assert!(
        matched >= 10.0,
        "{map}: {matched:.2} % against the time-matched LOS"
    );
}

#[cfg(feature = "cli")]
#[test]
fn guide_oc_with_a_bad_database_file_names_it() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.rovdb");
    std::fs::write(&bad, b"not a database at all, just text").unwrap();
    let out = common::bin()
        .args([
            "guide",
            "scenarios/fig5_20_map1.toml",
            "--method",
            "oc",
            "--db",
        ])
        .arg(&bad)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("bad.rovdb") && err.contains("not a rov-oc database"),
        "{err}"
    );
}

#[cfg(feature = "cli")]
#[test]
fn oc_guidance_flies_through_obstacle_avoidance_and_the_ekf() {
    // The fewest entries each run must fly. Measured on the shipped database: 1, 3 and 34
    // (before the heading loop kept its integral across a change of yaw mode,
    // docs/decisions.md, D126: 5, 13 and 39; the entries after each hand-back corrected the
    // heading offset the loaded integrator held, so two obstacles now need 2, not 4).
    // With one obstacle, Algorithm 3 steers over 7-48 s and 57-65 s, where WPG-OC plays no
    // entry (docs/decisions.md, D65), and the vehicle holds the line of sight before and
    // between (start from rest; heading error below half the smallest bin); after the
    // hand-back at 65 s one 3 m, 1 deg entry leaves the error below 0.5 deg and the line of
    // sight is held to the waypoint. On the database before the cheaper SCP that entry left
    // it just above 0.5 deg and was flown 11 times in a row: a threshold, so only "at least
    // one entry" is pinned there.
    for (scenario, nav, min_entries) in [
        ("scenarios/fig5_36_one_obstacle.toml", "truth", 1),
        ("scenarios/fig5_37_two_obstacles.toml", "truth", 2),
        ("scenarios/fig5_20_map1.toml", "ekf", 4),
    ] {
        let out = common::bin()
            .args(["guide", scenario, "--method", "oc", "--nav", nav, "--json"])
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(
            v["stop"]["reason"], "completed",
            "{scenario}: {}",
            v["stop"]
        );
        assert_eq!(v["reached"], v["waypoints"], "{scenario}");
        let entries = v["entries_used"].as_array().unwrap();
        assert!(entries.len() >= min_entries, "{scenario}: {entries:?}");
        // No entry starts while Algorithm 3 steers (D65; before it, 3 of the 9 entries of the
        // one-obstacle run started inside an episode); map 1 has no obstacles.
        let episodes = v["obstacles"]["episodes"].as_array();
        assert_eq!(episodes.is_some_and(|e| !e.is_empty()), nav == "truth");
        for ep in episodes.into_iter().flatten() {
            let (a, b) = (ep["start_time_s"].as_f64(), ep["end_time_s"].as_f64());
            for e in entries {
                let t = e["start_time_s"].as_f64().unwrap();
                assert!(
                    !(t >= a.unwrap() && b.is_none_or(|b| t < b)),
                    "{scenario}: entry at {t} s inside {ep}"
                );
            }
        }
        if nav == "truth" {
            assert_eq!(v["obstacles"]["collided"], false, "{scenario}");
            assert!(
                v["obstacles"]["min_clearance_m"].as_f64().unwrap() > 0.0,
                "{scenario}"
            );
        }
    }
}

/// A waypoint 110 m behind the vehicle at 100-180 deg off the bow, then one further on: WPG-OC
/// turns back and completes as LOS does. It used to fly the 40 m entry of the 90 deg bin, which
/// ran beam-on to the waypoint for a minute without progress and stopped `stuck`.
#[test]
fn oc_turns_back_to_waypoints_behind_it() {
    for off in [100.0f64, 135.0, 158.0, 170.0, 178.0, -150.0, -179.0] {
        let (s, c) = off.to_radians().sin_cos();
        let wp = [110.0 * c, 110.0 * s];
        let text = format!(
            "name = \"behind_{off}\"\ndescription = \"a waypoint behind\"\n[initial]\n\
             position = [0.0, 0.0, 5.0]\nheading_deg = 0.0\nspeeds = [0.65, 0.0, 0.0]\n[route]\n\
             waypoints = [[{:.2}, {:.2}], [{:.2}, {:.2}]]\nacceptance_radius = 3.0\n\
             cruise_speed = 0.65\n[sim]\nt_max = 1500.0\n",
            wp[0],
            wp[1],
            wp[0] + 40.0,
            wp[1]
        );
        let sc = Scenario::from_toml_str(&text, "behind.toml").unwrap();
        let los = fly_los(&sc);
        let (oc, entries, fallbacks) = fly_oc(&sc);
        all_reached(&sc.name, &los);
        all_reached(&sc.name, &oc);
        let (tl, to) = (los.final_state.t, oc.final_state.t);
        println!("{off} deg: LOS {tl:.1} s, OC {to:.1} s, {entries} entries, {fallbacks:?}");
        assert!(
            to < 1.25 * tl,
            "{off} deg: OC {to:.1} s against LOS {tl:.1} s"
        );
        assert!(fallbacks.is_empty(), "{off} deg: {fallbacks:?}");
    }
}

/// While Algorithm 3 steers, WPG-OC plays no entry (docs/decisions.md, D65): the line of
/// sight at the cruise speed, no sway reference, no feed-forward, no entry selected; at the
/// hand-back it selects a fresh entry from where the vehicle is. A waypoint 30 m away, 100 deg
/// to starboard, from cruise speed: an entry from the first step.
#[test]
fn oc_plays_no_entry_while_algorithm_3_steers() {
    use rov_oc::control::Measurement;
    use rov_oc::guidance::Guidance;
    let text = "[initial]\nspeeds = [0.65, 0.0, 0.0]\n[route]\nwaypoints = [[-5.0, 30.0]]\n\
                cruise_speed = 0.65\n";
    let s = Scenario::from_toml_str(text, "s.toml").unwrap();
    let db = default_database().unwrap();
    let mut g = s.oc_guidance(Lookup::new(db).unwrap(), 2.2);
    let st = s.initial_state();
    let m = Measurement {
        eta: st.eta,
        nu: st.nu,
    };
    let first = g.update(0.0, &m);
    assert!(first.feedforward.planned && first.refs.sway.is_some());
    assert_eq!(g.uses().len(), 1);
    for k in 1..=300 {
        g.avoiding(true);
        let step = g.update(0.01 * k as f64, &m);
        assert!(!step.feedforward.planned, "step {k}");
        assert_eq!(step.refs.sway, None);
        assert_eq!(step.feedforward.forces, Default::default());
        assert_eq!(step.refs.surge, 0.65);
    }
    assert_eq!(g.uses().len(), 1, "no entry selected while avoiding");
    g.avoiding(false);
    let back = g.update(3.01, &m);
    assert!(back.feedforward.planned);
    assert_eq!(g.uses().len(), 2);
    assert_eq!(g.uses()[1].t, 3.01, "a fresh entry at the hand-back");
}
