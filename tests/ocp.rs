//! The energy-optimal control problem: the thesis' three case studies (Tables
//! 5.1-5.3), reproducibility, determinism across thread counts, and failure reporting.

use rov_oc::control::AutopilotGains;
use rov_oc::ocp::ga::GaSettings;
use rov_oc::ocp::interior::InteriorSettings;
use rov_oc::ocp::problem::{Endpoint, OcpSettings, Problem, Space, TimeRule};
use rov_oc::ocp::solve::{default_ga_settings, evaluate_schedule, solve, Outcome, Solution};
use rov_oc::ocp::Objective;
use rov_oc::vehicle::VehicleParams;

fn pose(from: Endpoint, to: Endpoint, space: Space, settings: OcpSettings) -> Problem {
    Problem::new(
        from,
        to,
        space,
        settings,
        &VehicleParams::dst_r100_4(),
        AutopilotGains::default(),
    )
    .unwrap()
}

fn yaw(x: f64, y: f64, u: f64, psi_deg: f64) -> Endpoint {
    Endpoint {
        x,
        y,
        u,
        psi: psi_deg.to_radians(),
        ..Endpoint::default()
    }
}

fn ga_budget(generations: usize) -> GaSettings {
    GaSettings {
        max_generations: generations,
        ..default_ga_settings()
    }
}

/// Everything a thesis case must show: IP <= GA, bounds, terminal accuracy.
fn check_case(name: &str, problem: &Problem, s: &Solution) {
    println!(
        "{name}: GA {:.3} -> IP {:.3}; terminal {:?}; error {:?}; energy {:.1} J; {:.1} s",
        s.ga.cost, s.interior.cost, s.terminal, s.error, s.energy, s.solve_seconds
    );
    assert!(
        s.interior.cost <= s.ga.cost,
        "{name}: IP cost above GA cost"
    );
    let (lb, ub) = problem.bounds();
    for (i, v) in s.schedule.iter().enumerate() {
        assert!(
            *v >= lb[i] && *v <= ub[i],
            "{name}: schedule[{i}] = {v} out of bounds"
        );
    }
    for t in &s.trajectory {
        assert!(
            t.vel[0] <= 1.3 + 1e-6 && t.vel[0] >= -0.05,
            "{name}: u = {}",
            t.vel[0]
        );
        assert!(t.thrust.iter().all(|f| f.abs() <= 22.0 + 1e-9));
        if problem.space == Space::ThreeD {
            assert!(
                t.vel[2] <= 0.5 + 1e-6 && t.vel[2] >= -0.05,
                "{name}: w = {}",
                t.vel[2]
            );
        }
    }
    assert!(
        s.error.position <= 0.5,
        "{name}: position error {}",
        s.error.position
    );
    assert!(
        s.error.heading_deg.abs() <= 1.0,
        "{name}: heading error {}",
        s.error.heading_deg
    );
    assert!(
        s.error.surge.abs() <= 0.05,
        "{name}: surge error {}",
        s.error.surge
    );
    assert!(
        s.error.heave.abs() <= 0.05,
        "{name}: heave error {}",
        s.error.heave
    );
    assert_eq!(s.outcome, Outcome::Reached);
}

#[test]
fn table_5_1_from_rest_to_20_40_at_0_8_and_60_deg() {
    let p = pose(
        yaw(0.0, 0.0, 0.0, 0.0),
        yaw(20.0, 40.0, 0.8, 60.0),
        Space::YawPlane,
        OcpSettings::default(),
    );
    let s = solve(&p, &default_ga_settings(), &InteriorSettings::default()).unwrap();
    check_case("Table 5.1", &p, &s);
}

#[test]
fn table_5_2_from_0_4_at_10_deg_to_30_10_at_0_6_and_40_deg() {
    let p = pose(
        yaw(0.0, 0.0, 0.4, 10.0),
        yaw(30.0, 10.0, 0.6, 40.0),
        Space::YawPlane,
        OcpSettings::default(),
    );
    let s = solve(&p, &default_ga_settings(), &InteriorSettings::default()).unwrap();
    check_case("Table 5.2", &p, &s);
}

#[test]
fn table_5_3_in_3d_to_30_20_10() {
    let from = Endpoint {
        u: 0.6,
        psi: 10f64.to_radians(),
        ..Endpoint::default()
    };
    let to = Endpoint {
        x: 30.0,
        y: 20.0,
        z: 10.0,
        u: 0.0,
        psi: 40f64.to_radians(),
        w: 0.2,
    };
    let p = pose(from, to, Space::ThreeD, OcpSettings::default());
    let s = solve(&p, &default_ga_settings(), &InteriorSettings::default()).unwrap();
    check_case("Table 5.3", &p, &s);
    assert!((s.terminal.z - 10.0).abs() < 0.5);
}

#[test]
fn resimulating_the_schedule_reproduces_the_cost() {
    let p = pose(
        yaw(0.0, 0.0, 0.4, 10.0),
        yaw(30.0, 10.0, 0.6, 40.0),
        Space::YawPlane,
        OcpSettings::default(),
    );
    let s = solve(&p, &ga_budget(10), &InteriorSettings::default()).unwrap();
    let again = evaluate_schedule(&p, &s.schedule);
    let rel = (again.cost - s.cost).abs() / s.cost;
    assert!(rel <= 1e-9, "cost {} vs {}", again.cost, s.cost);
    assert!((s.cost - s.interior.cost).abs() <= 1e-9 * s.cost);
    assert_eq!(again.trajectory, s.trajectory);
}

#[test]
fn same_seed_gives_identical_solutions_on_one_and_two_threads() {
    let p = pose(
        yaw(0.0, 0.0, 0.0, 0.0),
        yaw(15.0, 10.0, 0.65, 45.0),
        Space::YawPlane,
        OcpSettings::default(),
    );
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| solve(&p, &ga_budget(8), &InteriorSettings::default()).unwrap())
    };
    let (mut a, mut b) = (run(1), run(2));
    a.solve_seconds = 0.0;
    b.solve_seconds = 0.0;
    assert_eq!(a, b);
}

#[test]
fn interior_point_stage_improves_a_poor_ga_result() {
    let p = pose(
        yaw(0.0, 0.0, 0.0, 0.0),
        yaw(20.0, 40.0, 0.8, 60.0),
        Space::YawPlane,
        OcpSettings::default(),
    );
    let poor = GaSettings {
        population_size: 20,
        elite_count: 2,
        max_generations: 2,
        ..GaSettings::default()
    };
    let s = solve(&p, &poor, &InteriorSettings::default()).unwrap();
    println!("poor GA {:.2} -> IP {:.2}", s.ga.cost, s.interior.cost);
    assert!(
        s.interior.cost < 0.5 * s.ga.cost,
        "GA {} IP {}",
        s.ga.cost,
        s.interior.cost
    );
    assert_eq!(s.outcome, Outcome::Reached);
}

#[test]
fn an_out_of_reach_target_is_reported_as_missed() {
    // t_f set as if the vehicle could cover the distance at u_max from rest: impossible.
    let settings = OcpSettings {
        time: TimeRule {
            cruise_min: 1.3,
            cruise_max: 1.3,
            turn_allowance: 0.0,
            accel_time: 0.0,
            turn_rate: 1.0,
        },
        ..OcpSettings::default()
    };
    let p = pose(
        yaw(0.0, 0.0, 0.0, 0.0),
        yaw(40.0, 0.0, 0.0, 0.0),
        Space::YawPlane,
        settings,
    );
    let s = solve(&p, &ga_budget(10), &InteriorSettings::default()).unwrap();
    println!("out of reach: error {:?}", s.error);
    assert!(s.error.position > 0.5);
    assert_eq!(s.outcome, Outcome::MissedTarget);
}

#[test]
fn bad_boundary_conditions_are_rejected_with_the_field() {
    let p = VehicleParams::dst_r100_4();
    let g = AutopilotGains::default();
    let e = Problem::new(
        yaw(0.0, 0.0, 2.0, 0.0),
        yaw(10.0, 0.0, 0.5, 0.0),
        Space::YawPlane,
        OcpSettings::default(),
        &p,
        g,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("from.u") && e.contains("outside"), "{e}");
    let e = Problem::new(
        yaw(0.0, 0.0, 0.0, 0.0),
        yaw(f64::NAN, 0.0, 0.5, 0.0),
        Space::YawPlane,
        OcpSettings::default(),
        &p,
        g,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("to.x") && e.contains("finite"), "{e}");
    let bad = OcpSettings {
        intervals: 0,
        ..OcpSettings::default()
    };
    let e = Problem::new(
        yaw(0.0, 0.0, 0.0, 0.0),
        yaw(10.0, 0.0, 0.5, 0.0),
        Space::YawPlane,
        bad,
        &p,
        g,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("intervals"), "{e}");
}
