//! The energy-optimal control problem: the thesis' three case studies (Tables 5.1-5.3) on the
//! LTI plant as the thesis posed them, the same on the nonlinear plant that is flown, bounds at
//! every node, the GA's closed loop as an upper bound, reproducibility, determinism across thread
//! counts, and refused input.

mod common;

use rov_oc::control::AutopilotGains;
use rov_oc::ocp::problem::{Endpoint, OcpSettings, PlantKind, Problem, Space, TimeRule};
use rov_oc::ocp::scp::ScpSettings;
use rov_oc::ocp::solve::{default_ga_settings, solve, Outcome, Solution};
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

fn on(plant: PlantKind) -> OcpSettings {
    OcpSettings {
        plant,
        ..OcpSettings::default()
    }
}

fn solve_default(p: &Problem) -> Solution {
    solve(p, &default_ga_settings(), &ScpSettings::default()).unwrap()
}

/// Everything a case must satisfy: converged, energy not above the GA's closed loop, Eq 5.13
/// at every sample, thrust limits, terminal accuracy within the terminal box (with the
/// integration's margin).
fn check_case(name: &str, problem: &Problem, s: &Solution) {
    println!(
        "{name} ({:?}): GA {:.2} J -> SCP {:.2} J ({} in {} subproblems); terminal {:?}; error {:?}",
        s.plant, s.ga.energy, s.energy, s.scp.status, s.scp.iterations, s.terminal, s.error
    );
    assert!(s.scp.status.is_converged(), "{name}: {}", s.scp.status);
    let ga_reached = rov_oc::ocp::solve::reaches(problem, &s.ga.terminal);
    assert!(
        !ga_reached || s.energy <= s.ga.energy,
        "{name}: SCP energy above the GA's"
    );
    let (lo, hi) = rov_oc::ocp::problem::heading_box(&problem.from, &problem.to);
    for t in &s.trajectory {
        let (u, psi, w) = (t.vel[0], t.pose[3], t.vel[2]);
        assert!(
            (-1e-3..=1.3 + 1e-3).contains(&u),
            "{name}: u = {u} at {}",
            t.t
        );
        assert!(psi >= lo - 1e-3 && psi <= hi + 1e-3, "{name}: psi = {psi}");
        assert!(t.command.iter().all(|f| f.abs() <= 22.0 + 1e-6));
        if problem.space == Space::ThreeD {
            assert!((-1e-3..=0.5 + 1e-3).contains(&w), "{name}: w = {w}");
        }
    }
    // The terminal box is 0.03 m per axis, 0.2 deg, 0.01 m/s; re-simulation adds the defects.
    assert!(s.error.position <= 0.06, "{name}: {}", s.error.position);
    assert!(
        s.error.heading_deg.abs() <= 0.25,
        "{name}: {}",
        s.error.heading_deg
    );
    assert!(s.error.surge.abs() <= 0.012, "{name}: {}", s.error.surge);
    assert!(s.error.heave.abs() <= 0.012, "{name}: {}", s.error.heave);
    assert_eq!(s.outcome, Outcome::Reached);
}

fn table_5_1(plant: PlantKind) -> Problem {
    pose(
        yaw(0.0, 0.0, 0.0, 0.0),
        yaw(20.0, 40.0, 0.8, 60.0),
        Space::YawPlane,
        on(plant),
    )
}

fn table_5_2(plant: PlantKind) -> Problem {
    pose(
        yaw(0.0, 0.0, 0.4, 10.0),
        yaw(30.0, 10.0, 0.6, 40.0),
        Space::YawPlane,
        on(plant),
    )
}

fn table_5_3(plant: PlantKind) -> Problem {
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
    pose(from, to, Space::ThreeD, on(plant))
}

#[test]
fn table_5_1_on_the_lti_plant_and_the_nonlinear_plant() {
    for plant in [PlantKind::Lti, PlantKind::Nonlinear] {
        let p = table_5_1(plant);
        check_case("Table 5.1", &p, &solve_default(&p));
    }
}

#[test]
fn table_5_2_on_the_lti_plant_and_the_nonlinear_plant() {
    for plant in [PlantKind::Lti, PlantKind::Nonlinear] {
        let p = table_5_2(plant);
        check_case("Table 5.2", &p, &solve_default(&p));
    }
}

#[test]
fn table_5_3_in_3d_on_the_lti_plant_and_the_nonlinear_plant() {
    for plant in [PlantKind::Lti, PlantKind::Nonlinear] {
        let p = table_5_3(plant);
        let s = solve_default(&p);
        check_case("Table 5.3", &p, &s);
        assert!((s.terminal.z - 10.0).abs() < 0.06);
    }
}

#[test]
fn the_nonlinear_plant_needs_less_energy_than_the_lti_model_says() {
    // Case 2's linear drag (34.58 kg/s) is twice the nonlinear drag at cruise speed.
    let lti = solve_default(&table_5_1(PlantKind::Lti));
    let nl = solve_default(&table_5_1(PlantKind::Nonlinear));
    println!(
        "Table 5.1 energy: LTI {:.1} J, nonlinear {:.1} J",
        lti.energy, nl.energy
    );
    assert!(nl.energy < 0.8 * lti.energy);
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
            .install(|| solve_default(&p))
    };
    let (mut a, mut b) = (run(1), run(2));
    for s in [&mut a, &mut b] {
        s.solve_seconds = 0.0;
        s.ga_seconds = 0.0;
    }
    assert_eq!(a, b);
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
    let s = solve_default(&p);
    println!("out of reach: {} error {:?}", s.scp.status, s.error);
    assert!(!s.scp.status.is_converged() || s.outcome == Outcome::MissedTarget);
    assert_eq!(s.outcome, Outcome::MissedTarget);
}

fn refused(from: Endpoint, to: Endpoint, space: Space) -> String {
    Problem::new(
        from,
        to,
        space,
        OcpSettings::default(),
        &VehicleParams::dst_r100_4(),
        AutopilotGains::default(),
    )
    .unwrap_err()
    .to_string()
}

#[test]
fn out_of_range_boundary_conditions_are_refused_with_the_field() {
    let rest = yaw(0.0, 0.0, 0.0, 0.0);
    let e = refused(
        yaw(0.0, 0.0, 2.0, 0.0),
        yaw(10.0, 0.0, 0.5, 0.0),
        Space::YawPlane,
    );
    assert!(e.contains("from.u") && e.contains("outside"), "{e}");
    let e = refused(rest, yaw(f64::NAN, 0.0, 0.5, 0.0), Space::YawPlane);
    assert!(e.contains("to.x") && e.contains("finite"), "{e}");
    let e = refused(
        yaw(1e308, 0.0, 0.0, 0.0),
        yaw(10.0, 0.0, 0.5, 0.0),
        Space::YawPlane,
    );
    assert!(e.contains("from.x"), "{e}");
    let e = refused(rest, yaw(0.0, 0.0, 0.5, 1e6), Space::YawPlane);
    // The heading given in degrees is quoted as given, not after a round trip through radians.
    assert!(e.contains("to.psi") && e.contains(" 1e6 deg "), "{e}");
    let e = refused(rest, yaw(300.0, 0.0, 0.5, 0.0), Space::YawPlane);
    assert!(e.contains("to") && e.contains("200"), "{e}");
    let above = Endpoint { z: -1.0, ..rest };
    let e = refused(above, Endpoint { x: 10.0, ..rest }, Space::ThreeD);
    assert!(e.contains("from.z") && e.contains("surface"), "{e}");
    let e = refused(
        rest,
        Endpoint {
            x: 20.0,
            y: 40.0,
            u: 0.8,
            w: 1e300,
            ..rest
        },
        Space::ThreeD,
    );
    assert!(e.contains("to.w"), "{e}");
    let bad = OcpSettings {
        intervals: 0,
        ..OcpSettings::default()
    };
    let e = Problem::new(
        rest,
        yaw(10.0, 0.0, 0.5, 0.0),
        Space::YawPlane,
        bad,
        &VehicleParams::dst_r100_4(),
        AutopilotGains::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("intervals"), "{e}");
}

/// `max_horizon` bounds the horizon of every problem up to its distance (the settings check of
/// a whole grid relies on it): starts and targets all round the compass, at every speed.
#[test]
fn max_horizon_bounds_every_horizon_up_to_its_distance() {
    use rov_oc::ocp::problem::{horizon, max_horizon};
    let s = OcpSettings::default();
    let bound = max_horizon(&s, 40.0);
    // d (1 + 2 * 0.25) / 0.4 m/s + 4 s at the defaults, a whole number of 0.05 s steps.
    assert!((bound - 154.0).abs() < 1e-9, "{bound}");
    let mut longest: f64 = 0.0;
    for d in [0.5, 3.0, 20.0, 40.0] {
        for k in 0..16 {
            let bearing = k as f64 * std::f64::consts::PI / 8.0;
            for psi in [-179.0, -90.0, 0.0, 45.0, 180.0] {
                for (ui, uf) in [(0.0, 0.0), (0.0, 1.3), (1.3, 0.0), (0.65, 0.65)] {
                    let from = yaw(0.0, 0.0, ui, psi);
                    let to = yaw(d * bearing.cos(), d * bearing.sin(), uf, -psi);
                    let t = horizon(&s, &from, &to, Space::YawPlane);
                    assert!(
                        t <= bound + 1e-9,
                        "{t} s above {bound} s: {from:?} -> {to:?}"
                    );
                    longest = longest.max(t);
                }
            }
        }
    }
    // Not loose either: the slowest of these cases is within 20 % of the bound.
    assert!(longest > 0.8 * bound, "{longest} s against {bound} s");
}

/// The OCP's plant and its exact Jacobians on a layout of another count: the DST-R-100-4 with
/// its lateral thruster split in two alike halves (four thrusters in the yaw plane, five in
/// 3D) moves as the DST-R-100-4 when the halves carry half each, and the interval map's
/// dual-number Jacobian over the five thrusts equals central differences.
#[test]
fn the_plant_and_its_jacobian_take_any_thruster_count() {
    use rov_oc::ocp::plant::{idx, ReducedModel, NQ};
    use rov_oc::vehicle::thrusters::Thrusts;
    let (p4, p5) = (VehicleParams::dst_r100_4(), common::split_lateral());
    for space in [Space::YawPlane, Space::ThreeD] {
        let (m4, m5) = (
            ReducedModel::new(PlantKind::Nonlinear, space, &p4, [0.1, -0.2, 0.0]),
            ReducedModel::new(PlantKind::Nonlinear, space, &p5, [0.1, -0.2, 0.0]),
        );
        let n4 = m4.thrusters.len();
        assert_eq!(m5.thrusters.len(), n4 + 1);
        let on = |t: [f64; 4], n: usize, split: bool| {
            let t = if split {
                common::split_thrusts(&t)
            } else {
                t.to_vec()
            };
            Thrusts::from_slice(&t[..n])
        };
        let mut q = [0.0; NQ];
        (q[idx::U], q[idx::V], q[idx::R], q[idx::W]) = (0.6, -0.05, 0.1, 0.1);
        let (t, c) = ([10.0, 4.0, -2.0, 3.0], [15.0, 2.0, 3.0, -4.0]);
        let a = m4.advance(&q, &on(t, n4, false), &on(c, n4, false), 2.0, 20);
        let b = m5.advance(&q, &on(t, n4 + 1, true), &on(c, n4 + 1, true), 2.0, 20);
        for (x, y) in a.0.iter().zip(&b.0) {
            assert!((x - y).abs() < 1e-12, "{space:?}: {:?} vs {:?}", a.0, b.0);
        }
        let tr = rov_oc::ocp::transcription::Transcription {
            model: m5,
            n: 1,
            h: 0.8,
            substeps: 4,
            q0: q,
            t0: on(t, n4 + 1, true),
            path_boxes: vec![],
            terminal_boxes: vec![],
        };
        let (tt, cc) = (on(t, n4 + 1, true), on(c, n4 + 1, true));
        let lin = tr.linearize(&q, &tt, &cc);
        let (nqa, nt) = (tr.nqa(), tr.nt());
        for j in 0..2 * nt {
            let (mut tp, mut tm, mut cp, mut cm) = (tt, tt, cc, cc);
            let e = 1e-6;
            if j < nt {
                (tp[j], tm[j]) = (tt[j] + e, tt[j] - e);
            } else {
                (cp[j - nt], cm[j - nt]) = (cc[j - nt] + e, cc[j - nt] - e);
            }
            let (fp, fm) = (tr.phi(&q, &tp, &cp), tr.phi(&q, &tm, &cm));
            for (a, &s) in space.active_states().iter().enumerate() {
                let fd = (fp[s] - fm[s]) / (2.0 * e);
                let got = lin.jac[a][nqa + j];
                assert!(
                    (got - fd).abs() < 1e-6 * (1.0 + fd.abs()),
                    "{space:?} d{s}/d{j}: {got} vs {fd}"
                );
            }
        }
    }
}
