//! Sec 4.3 test cases 1-5 (22 N per thruster as listed there) on both models reproduce the
//! maximum speeds of Eq 4.15.

use nalgebra::Vector6;
use rov_oc::sim::{run, Simulator, State, TimeSeries};
use rov_oc::vehicle::linear::LinearModel;
use rov_oc::vehicle::{NonlinearModel, Plant, VehicleParams};

fn open_loop<P: Plant>(plant: P, t: [f64; 4], duration: f64) -> TimeSeries {
    let sim = Simulator::new(plant, 0.01);
    run(&sim, State::at_rest(Vector6::zeros()), duration, 10, |_| t)
}

fn both(t: [f64; 4], duration: f64) -> [TimeSeries; 2] {
    let p = VehicleParams::dst_r100_4();
    [
        open_loop(NonlinearModel::new(p.clone()), t, duration),
        open_loop(LinearModel::thesis(p), t, duration),
    ]
}

fn assert_within(name: &str, got: f64, want: f64, rel: f64) {
    println!("{name}: {got:.4} (thesis {want})");
    assert!(
        (got - want).abs() <= rel * want,
        "{name}: got {got:.4}, want {want} within {:.0}%",
        rel * 100.0
    );
}

#[test]
fn case1_both_forward_thrusters_give_u_max_1_3() {
    for (model, s) in ["nonlinear", "LTI"]
        .iter()
        .zip(both([22.0, 22.0, 0.0, 0.0], 60.0))
    {
        let last = s.last().unwrap();
        assert_within(&format!("{model} u_max"), last.nu[0], 1.3, 0.05);
        assert!(
            last.nu[1].abs() < 1e-9 && last.nu[5].abs() < 1e-9,
            "{model}: pure surge"
        );
    }
}

#[test]
fn case2_lateral_thruster_gives_v_max_0_55() {
    for (model, s) in ["nonlinear", "LTI"]
        .iter()
        .zip(both([0.0, 0.0, 22.0, 0.0], 60.0))
    {
        let v_max = s.max_of(|x| x.nu[1].abs());
        assert_within(&format!("{model} v_max"), v_max, 0.55, 0.15);
        // The lateral thruster's arm h makes the vehicle yaw as well (Sec 4.3).
        assert!(s.last().unwrap().nu[5] > 0.01, "{model}: T3 also yaws");
    }
}

#[test]
fn case3_vertical_thruster_gives_w_max_0_5() {
    for (model, s) in ["nonlinear", "LTI"]
        .iter()
        .zip(both([0.0, 0.0, 0.0, 22.0], 60.0))
    {
        assert_within(
            &format!("{model} w_max"),
            s.last().unwrap().nu[2],
            0.5,
            0.10,
        );
    }
}

#[test]
fn case4_opposed_forward_thrusters_give_r_max_20_deg_s() {
    for (model, s) in ["nonlinear", "LTI"]
        .iter()
        .zip(both([22.0, -22.0, 0.0, 0.0], 60.0))
    {
        let last = s.last().unwrap();
        assert_within(
            &format!("{model} r_max"),
            last.nu[5].to_degrees(),
            20.0,
            0.05,
        );
        assert!(
            last.nu[0].abs() < 0.02,
            "{model}: turning on the spot, u = {}",
            last.nu[0]
        );
    }
}

#[test]
fn case5_one_forward_thruster_gives_surge_and_yaw() {
    for (model, s) in ["nonlinear", "LTI"]
        .iter()
        .zip(both([0.0, 22.0, 0.0, 0.0], 60.0))
    {
        let last = s.last().unwrap();
        assert!(last.nu[0] > 0.3, "{model}: surge {}", last.nu[0]);
        // T2 is the starboard thruster (Eq 4.12): alone it turns the vehicle to port.
        assert!(last.nu[5] < -0.05, "{model}: yaw rate {}", last.nu[5]);
        let (x, y) = (s.max_of(|p| p.eta[0].abs()), s.max_of(|p| p.eta[1].abs()));
        assert!(x > 1.0 && y > 1.0, "{model}: moves in x and y: {x} {y}");
    }
}
