//! What each WPG-OC change is worth on waypoint maps 1 and 2: aim points inside the circles of
//! acceptance (`rov_oc::guidance::aim`) and the start on the line of sight
//! (`OcConfig::accelerate_on_los`), each on and off, against LOS flown at OC's mission time.
//! `cargo test --release --test aim_points -- --ignored --nocapture`

mod common;

use rov_oc::db::embedded::default_database;
use rov_oc::db::lookup::Lookup;
use rov_oc::guidance::mission::MissionResult;
use rov_oc::guidance::oc::OcGuidance;
use rov_oc::scenario::Scenario;

/// Fly OC on `s` with aim circles of `fraction rho`, accelerating on LOS or not.
fn fly_oc(s: &Scenario, fraction: f64, accelerate_on_los: bool) -> MissionResult {
    let db = default_database().unwrap();
    let mut cfg = s.oc_config(2.2);
    cfg.aim_fraction = fraction;
    cfg.accelerate_on_los = accelerate_on_los;
    let mut g = OcGuidance::new(
        cfg,
        Lookup::new(db).unwrap(),
        s.waypoints_ned(),
        s.initial.position[2],
    );
    common::fly(s, &mut g)
}

/// LOS at the cruise speed that takes about `time` (as `rov-oc compare` matches it).
fn los_at_time(s: &Scenario, time: f64) -> MissionResult {
    let nominal = common::fly_los(s);
    let mut slower = s.clone();
    slower.route.cruise_speed =
        (s.route.cruise_speed * nominal.final_state.t / time).clamp(0.05, 1.3);
    common::fly_los(&slower)
}

#[test]
#[ignore]
fn aim_points_and_start_report() {
    for name in ["fig5_20_map1.toml", "fig5_21_map2.toml"] {
        let s = common::scenario(name);
        for f in [0.0, 0.3, 0.5, 0.7] {
            for accelerate in [false, true] {
                let oc = fly_oc(&s, f, accelerate);
                let los = los_at_time(&s, oc.final_state.t);
                let (e_oc, e_los) = (oc.final_state.energy, los.final_state.energy);
                println!(
                    "{name} aim {f:.1} accelerate on LOS {accelerate:5}: OC {:.1} s {e_oc:.0} J \
                     path {:.1} m, LOS {:.1} s {e_los:.0} J path {:.1} m: {:.2} %",
                    oc.final_state.t,
                    oc.path_length,
                    los.final_state.t,
                    los.path_length,
                    100.0 * (e_los - e_oc) / e_los
                );
            }
        }
    }
}
