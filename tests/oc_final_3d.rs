//! WPG-OC's final values on a 3D mission of the BlueROV2 Heavy: the last three legs of random
//! mission 2 of seed 1 (`rov-oc batch-missions --params bluerov2-heavy --seed 1 --scenario 2`,
//! cut to its last three waypoints, climbing from 34.5 m to 4.5 m).
//!
//! The final leg's OCP (the yaw-plane plant) crabs, as the Heavy's vectored thrusters allow, and
//! its played references must be flown as planned: the heading loop may carry no moment of its
//! own into the final leg. Loading the loop's last output into its integrator at the change from
//! a heading to a planned heading (before docs/decisions.md, D126) left a moment there that the
//! heading loop's `ki` of 0.013 held for the whole leg, balanced by its proportional term as a
//! 3-5 deg heading offset: the vehicle ran ahead of the plan, took the waypoint mid-turn, and
//! missed `psi_f` by +5.4 deg on this mission (+3.7 / -2.9 / -2.7 deg on missions 1, 2 and 17 of
//! that batch). docs/decisions.md, D153.
//!
//! The final leg starts with the heading loop's integral cleared (docs/decisions.md, D155):
//! on a yaw-plane mission of the DST-R-100-4 in a current the integral gathered before it held
//! the leg 3.5 deg off its plan and missed `psi_f` by -3.4 deg.
//!
//! In a current the final leg is solved in it, and the final straight trims the surge drag at
//! the speed through the water (docs/decisions.md, D154): random mission 12 of that batch, in a
//! 0.29 m/s current, arrived 0.057 m/s above `u_f` with a still-water final leg.

use rov_oc::db::format::Database;
use rov_oc::db::lookup::Lookup;
use rov_oc::guidance::method::Method;
use rov_oc::guidance::oc::{OcGuidance, DEFAULT_DISTANCE_KAPPA};
use rov_oc::guidance::WaypointOutcome;
use rov_oc::report::arrival::{FinalCheck, FinalTolerance};
use rov_oc::scenario::{fly, fly_guidance, Flight, FlySettings, MethodLog, NavMode, Scenario};
use rov_oc::vehicle::kinematics::wrap_pi;
use rov_oc::vehicle::presets::Preset;
use rov_oc::vehicle::VehicleParams;

/// The scenario `text` (named `file`) for the BlueROV2 Heavy, with the preset's own database.
fn heavy(text: &str, file: &str) -> (Scenario, VehicleParams, &'static Database) {
    let s = Scenario::from_toml_str(text, file).unwrap();
    let params = Preset::Bluerov2Heavy.params();
    let db = rov_oc::db::embedded::database_for(&params).unwrap();
    (s, params, db)
}

/// The largest heading difference (deg) between the flown and the planned final leg of the OC
/// run `f`, its first `skip` s and last 5 s left out; the run must record every step.
fn final_leg_offset(f: &Flight, skip: f64) -> f64 {
    let MethodLog::Oc(log) = &f.log else {
        panic!("an OC run logs OC")
    };
    let leg = log.final_leg.as_deref().expect("the final leg solved");
    let r = &f.result;
    let start = r
        .log
        .iter()
        .position(|x| {
            (x.sample.eta[0] - leg.from.x).abs() < 1e-9
                && (x.sample.eta[1] - leg.from.y).abs() < 1e-9
        })
        .expect("a recorded step at the final leg's start");
    let t0 = r.log[start].sample.t;
    let worst = r.log[start..]
        .iter()
        .map(|x| (x.sample.t - t0, x.sample.eta[5]))
        .filter(|(t, _)| *t > skip && *t < leg.t_f - 5.0)
        .map(|(t, psi)| wrap_pi(psi - leg.sample_at(t).pose[3]).to_degrees().abs())
        .fold(0.0, f64::max);
    println!(
        "final leg {:.1} s from t = {t0:.2} s: heading off the plan by at most {worst:.3} deg",
        leg.t_f
    );
    worst
}

/// The mission, every step recorded (to find the step the final leg was solved at).
const MISSION: &str = r#"
name = "bluerov2-3d-final"
[initial]
position = [-58.878, 19.060, 32.163]
heading_deg = 168.955
[route]
waypoints = [[-159.844, 38.768, 34.473], [-107.851, -12.377, 15.904], [-178.062, -19.088, 4.473]]
plane = "3d"
acceptance_radius = 3.0
cruise_speed = 0.707
heave_speed = 0.4
[final]
u = 0.588
psi_deg = 97.972
[sim]
t_max = 1000.0
record_dt = 0.01
"#;

/// Flown with OC on the preset's own database: every waypoint reached, `psi_f` within 0.5 deg
/// and `u_f` within 0.01 m/s (0.005 deg and 0.0000 m/s measured; +5.4 deg before D126), and the
/// flown heading within 0.5 deg of the final leg's planned one over the leg's steady crab (its
/// first 10 s and last 5 s left out, where the plan turns at up to 80 deg/s).
#[test]
fn the_bluerov2_meets_its_final_values_on_a_3d_mission_flying_the_final_leg_as_planned() {
    let (s, params, db) = heavy(MISSION, "bluerov2-3d-final.toml");
    let f = fly(&s, &FlySettings::new(Method::Oc, &params).with_db(db)).unwrap();
    let r = &f.result;
    assert!(
        r.outcomes
            .iter()
            .all(|o| matches!(o, WaypointOutcome::Reached { .. })),
        "{:?}",
        r.outcomes
    );
    let check = FinalCheck::of(&s, r, f.approach, &FinalTolerance::default()).unwrap();
    let (psi, u) = (check.psi_error_deg.unwrap(), check.u_error.unwrap());
    println!("final errors: psi {psi:+.4} deg, u {u:+.5} m/s");
    assert!(check.ok && psi.abs() < 0.5 && u.abs() < 0.01, "{check:?}");

    let worst = final_leg_offset(&f, 10.0);
    assert!(
        worst < 0.5,
        "the final leg flown {worst:.2} deg off its plan"
    );
}

/// Random mission 12 of seed 1 for the BlueROV2 Heavy (`--scenario 12`), waypoints to the
/// millimetre: 3D, a 0.29 m/s current, `u_f` 0.779 m/s above the cruise speed at the end of a
/// 7.1 m last leg.
const IN_A_CURRENT: &str = r#"
name = "bluerov2-3d-current"
[initial]
position = [0.0, 0.0, 39.928]
heading_deg = -151.327
[route]
waypoints = [[-37.807, -46.630, 33.370], [-76.230, -21.324, 18.773], [-99.767, -39.001, 11.151], [-103.301, -33.190, 11.283], [-129.228, -26.269, 2.175], [-122.355, -24.372, 4.237]]
plane = "3d"
acceptance_radius = 2.0
cruise_speed = 0.55
heave_speed = 0.4
[final]
u = 0.779
psi_deg = -178.291
[current]
velocity = [-0.134, 0.260, 0.0]
[sim]
t_max = 600.0
"#;

/// D154: with the final leg solved in the mission's current (the default) every waypoint is
/// reached and `u_f` met within 0.01 m/s (-0.00004 m/s measured); the same guidance solving its
/// final leg in still water overshoots `u_f` by more than the 0.05 m/s tolerance (+0.057 m/s):
/// the surge trim of the still-water drag at `u_f` is 27 N above what the current, 0.13 m/s
/// along `psi_f`, leaves to hold.
#[test]
fn the_final_leg_solved_in_the_current_meets_u_f_where_the_still_water_one_overshoots() {
    let (s, params, db) = heavy(IN_A_CURRENT, "bluerov2-3d-current.toml");
    let u_error = |current: Option<[f64; 3]>| {
        let mut cfg = s.oc_config(DEFAULT_DISTANCE_KAPPA);
        assert_eq!(cfg.current, [-0.134, 0.260, 0.0]);
        if let Some(c) = current {
            cfg.current = c;
        }
        let lookup = Lookup::for_vehicle(db, &params).unwrap();
        let g = OcGuidance::new(cfg, lookup, s.waypoints_ned(), s.initial.position[2]);
        let f = fly_guidance(&s, &params, g, NavMode::Truth).unwrap();
        let r = &f.result;
        let approach = f.guidance.approach_status();
        let check = FinalCheck::of(&s, r, approach, &FinalTolerance::default()).unwrap();
        println!("current {current:?}: {check:?}");
        assert!(check.reached, "{:?}", r.outcomes);
        check.u_error.unwrap()
    };
    let in_current = u_error(None);
    assert!(in_current.abs() < 0.01, "{in_current:+.4} m/s");
    let still = u_error(Some([0.0; 3]));
    assert!(still > 0.05, "{still:+.4} m/s");
}

/// Random mission 15 of seed 1 for the DST-R-100-4 (`rov-oc batch-missions --seed 1
/// --scenario 15`), waypoints and current to the millimetre: yaw plane, a 0.12 m/s current.
const DST_IN_A_CURRENT: &str = r#"
name = "dst-yaw-current"
[initial]
position = [0.0, 0.0, 5.0]
heading_deg = 169.557
[route]
waypoints = [[-58.572, 54.264], [-57.920, 19.215], [-57.844, 74.044], [-60.548, 84.528], [-125.957, 166.838]]
plane = "yaw"
acceptance_radius = 3.0
cruise_speed = 0.913
[final]
psi_deg = -108.14
[current]
velocity = [0.116, 0.028, 0.0]
[sim]
t_max = 800.0
record_dt = 0.01
"#;

/// D155: the DST-R-100-4's final leg, started with the heading integral cleared, is flown
/// within 0.5 deg of its plan from 2 s on (3.5 deg off from its start, and `psi_f` missed by
/// -3.4 deg, with the integral gathered before it), and `psi_f` is met within 0.5 deg.
#[test]
fn the_dst_r100_4_flies_its_final_leg_as_planned_in_a_current() {
    let s = Scenario::from_toml_str(DST_IN_A_CURRENT, "dst-yaw-current.toml").unwrap();
    let params = VehicleParams::dst_r100_4();
    let db = rov_oc::db::embedded::database_for(&params).unwrap();
    let f = fly(&s, &FlySettings::new(Method::Oc, &params).with_db(db)).unwrap();
    let check = FinalCheck::of(&s, &f.result, f.approach, &FinalTolerance::default()).unwrap();
    println!("{check:?}");
    assert!(
        check.ok && check.psi_error_deg.unwrap().abs() < 0.5,
        "{check:?}"
    );
    let worst = final_leg_offset(&f, 2.0);
    assert!(
        worst < 0.5,
        "the final leg flown {worst:.2} deg off its plan"
    );
}
