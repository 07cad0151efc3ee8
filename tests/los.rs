//! LOS guidance on the shipped scenarios (Sec 5.2, 5.4.1) with the nonlinear 6-DOF plant:
//! every waypoint reached or reported missed (Eq 5.4), and the final values at least as close
//! as the thesis' own.

mod common;

use common::{all_done, all_reached, fly_los, scenario};
use rov_oc::guidance::mission::{MissionResult, StopReason};
use rov_oc::guidance::WaypointOutcome;
use rov_oc::scenario::Scenario;
use rov_oc::vehicle::kinematics::wrap_pi;

fn fly(name: &str) -> (Scenario, MissionResult) {
    let s = scenario(name);
    let r = fly_los(&s);
    (s, r)
}

fn psi_deg(r: &MissionResult) -> f64 {
    wrap_pi(r.final_state.eta[5]).to_degrees()
}

#[test]
fn fig5_4_final_u_and_psi_at_least_as_close_as_the_thesis() {
    let (_, r) = fly("fig5_4_yaw_final_values.toml");
    all_reached("fig5_4", &r);
    let u = r.final_state.nu[0];
    let psi = psi_deg(&r);
    // Thesis: 0.21 m/s for 0.2, -165.43 deg for -160.
    assert!((u - 0.2).abs() <= 0.01, "u = {u}");
    assert!((psi + 160.0).abs() <= 5.43, "psi = {psi}");
    // Depth held at the start depth in the yaw plane.
    assert!((r.final_state.eta[2] - 5.0).abs() < 0.05);
}

#[test]
fn fig5_6_pitch_plane_final_u_and_w_at_least_as_close_as_the_thesis() {
    let (_, r) = fly("fig5_6_pitch_plane.toml");
    all_reached("fig5_6", &r);
    let (u, w) = (r.final_state.nu[0], r.final_state.nu[2]);
    // Thesis: 0.53 for 0.6, 0.29 for 0.2.
    assert!((u - 0.6).abs() <= 0.07, "u = {u}");
    assert!((w - 0.2).abs() <= 0.09, "w = {w}");
    // The heading is held in the pitch plane.
    assert!(psi_deg(&r).abs() < 1.0);
    assert!(
        r.final_state.eta[1].abs() < 0.5,
        "y = {}",
        r.final_state.eta[1]
    );
}

#[test]
fn fig5_7_3d_final_u_w_psi_at_least_as_close_as_the_thesis() {
    let (_, r) = fly("fig5_7_3d.toml");
    all_reached("fig5_7", &r);
    let (u, w, psi) = (r.final_state.nu[0], r.final_state.nu[2], psi_deg(&r));
    // Thesis: 0.37 for 0.4, 0.16 for 0.2, -135 for -145.
    assert!((u - 0.4).abs() <= 0.03, "u = {u}");
    assert!((w - 0.2).abs() <= 0.04, "w = {w}");
    assert!((psi + 145.0).abs() <= 10.0, "psi = {psi}");
}

#[test]
fn current_cases_of_sec_5_4_1_end_with_every_waypoint_done() {
    for name in [
        "fig5_24_current_x.toml",
        "fig5_25_current_x_psi60.toml",
        "fig5_26_current_y.toml",
        "fig5_27_current_xy.toml",
        "fig5_28_current_xy.toml",
    ] {
        let (s, r) = fly(name);
        all_done(name, &r);
        // The current really acts: the path deviates from the straight line start -> waypoint 0.
        let p0 = s.initial.position;
        let w0 = s.waypoints_ned()[0];
        let (dx, dy) = (w0[0] - p0[0], w0[1] - p0[1]);
        let len = dx.hypot(dy);
        let dev = r
            .log
            .iter()
            .take_while(|x| x.active == Some(0))
            .map(|x| ((x.sample.eta[0] - p0[0]) * dy - (x.sample.eta[1] - p0[1]) * dx).abs() / len)
            .fold(0.0, f64::max);
        assert!(dev > 0.5, "{name}: max cross-track deviation {dev:.2} m");
    }
}

#[test]
fn a_missed_waypoint_is_reported_per_eq_5_4() {
    // A small acceptance radius with waypoint 1 behind a sharp turn and Gamma = 0.3 (slow turns,
    // Fig 5.2/5.3): the vehicle passes waypoint 1 within rho_max but outside rho.
    let text = r#"
name = "miss"
[route]
waypoints = [[20.0, 0.0], [22.0, 3.0], [40.0, 0.0]]
acceptance_radius = 0.5
rho_max = 4.0
cruise_speed = 1.0
[autopilot]
thruster_weight = 0.3
"#;
    let s = Scenario::from_toml_str(text, "miss.toml").unwrap();
    let r = fly_los(&s);
    all_done("miss", &r);
    assert!(
        r.outcomes.iter().any(
            |o| matches!(o, WaypointOutcome::Missed { d_min, .. } if *d_min < 4.0 && *d_min > 0.5)
        ),
        "{:?}",
        r.outcomes
    );
}

#[test]
fn an_unreachable_waypoint_stops_the_run_with_a_reason() {
    // Gamma = 0.02 gives a yaw authority too small to turn onto a waypoint just abeam: the
    // vehicle circles it outside rho_max. The run must end with a reason: it crosses the
    // waypoint's normal and counts it missed, or it stops (stuck or time limit).
    let text = r#"
[route]
waypoints = [[0.0, 6.0]]
acceptance_radius = 0.3
rho_max = 0.5
cruise_speed = 1.2
[autopilot]
thruster_weight = 0.02
[sim]
t_max = 200.0
stuck_time = 30.0
"#;
    let s = Scenario::from_toml_str(text, "stuck.toml").unwrap();
    let r = fly_los(&s);
    assert!(
        matches!(
            (r.stop, r.outcomes[0]),
            (StopReason::Completed, WaypointOutcome::Missed { .. })
                | (StopReason::Stuck { waypoint: 0 }, _)
                | (StopReason::TimeLimit, _)
        ),
        "{:?} {:?}",
        r.stop,
        r.outcomes
    );
    assert!(r.final_state.t <= 200.0 + 1e-6);
}
