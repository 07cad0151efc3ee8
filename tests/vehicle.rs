//! Physics invariants of the 6-DOF model, the LTI cross-check, currents, buoyancy and
//! parameter-file validation.

mod common;

use nalgebra::{Vector3, Vector6};
use rov_oc::input::InputError;
use rov_oc::sim::{run, Simulator, State};
use rov_oc::vehicle::linear::{numerical_state_space, LinearModel, LtiDamping, Trim};
use rov_oc::vehicle::{NonlinearModel, VehicleParams};

#[test]
fn kinetic_energy_is_conserved_without_damping_restoring_or_input() {
    let mut model = NonlinearModel::new(VehicleParams::dst_r100_4());
    model.no_damping = true;
    model.no_restoring = true;
    let sim = Simulator::new(model, 0.01);
    let mut s = State::at_rest(Vector6::zeros());
    s.nu = Vector6::new(0.6, -0.3, 0.2, 0.15, -0.1, 0.25);
    let e0 = sim.plant.kinetic_energy(&s.nu);
    let mut worst: f64 = 0.0;
    for _ in 0..10_000 {
        sim.step(&mut s, &[0.0; 4]);
        worst = worst.max((sim.plant.kinetic_energy(&s.nu) - e0).abs() / e0);
    }
    assert!((s.t - 100.0).abs() < 1e-9);
    assert!(worst < 1e-6, "relative kinetic-energy drift {worst:e}");
}

#[test]
fn released_at_roll_and_pitch_10_deg_the_vehicle_rights_itself() {
    let sim = Simulator::new(NonlinearModel::new(VehicleParams::dst_r100_4()), 0.01);
    let ten = 10f64.to_radians();
    let s0 = State::at_rest(Vector6::new(0.0, 0.0, 5.0, ten, ten, 0.0));
    let series = run(&sim, s0, 60.0, 1, |_| [0.0; 4]);
    // First time after which both angles stay below 0.5 deg.
    let settle = series
        .samples
        .iter()
        .rev()
        .find(|x| x.eta[3].abs().max(x.eta[4].abs()) >= 0.5f64.to_radians())
        .map(|x| x.t)
        .unwrap();
    println!("roll and pitch below 0.5 deg for good after {settle:.2} s");
    assert!(settle < 30.0, "still above 0.5 deg at {settle} s");
    let last = series.last().unwrap();
    assert!(last.eta[3].abs() < 0.05f64.to_radians() && last.eta[4].abs() < 0.05f64.to_radians());
}

#[test]
fn analytic_linearization_matches_numerical_jacobian() {
    let p = VehicleParams::dst_r100_4();
    for (u0, psi0) in [(0.0, 0.0), (0.5, 0.3), (1.2, -2.0)] {
        let trim = Trim { u0, psi0 };
        let lin = LinearModel::new(p.clone(), trim, LtiDamping::Linearized);
        let (a, b) = lin.state_space();
        let (an, bn) = numerical_state_space(&NonlinearModel::new(p.clone()), trim, &lin.tau0);
        // Central differences of the |nu| nu terms are off by N_|r|r h at a zero speed (a kink
        // in the second derivative), about 3e-6 with h = 1e-7: hence 1e-5.
        let da = (a - an).abs().max();
        let db = (b - bn).abs().max();
        assert!(da < 1e-5, "u0 {u0} psi0 {psi0}: |A - A_num| = {da:e}");
        assert!(db < 1e-5, "u0 {u0} psi0 {psi0}: |B - B_num| = {db:e}");
    }
}

#[test]
fn thesis_lti_model_has_the_structure_of_eq_2_47_to_2_50() {
    let p = VehicleParams::dst_r100_4();
    let lin = LinearModel::thesis(p.clone());
    // Eq 2.49: D = -diag(Case 2) at u0 = 0 where C vanishes.
    for i in 0..6 {
        assert!((lin.cd[(i, i)] + p.damping.lti[i]).abs() < 1e-12);
    }
    // Eq 2.50: roll and pitch restoring -z_B B, no heave restoring.
    assert!((lin.g[(3, 3)] - 0.015 * p.buoyancy()).abs() < 1e-12);
    assert!((lin.g[(4, 4)] - 0.015 * p.buoyancy()).abs() < 1e-12);
    assert_eq!(lin.g[(2, 2)], 0.0);
}

/// Perturb the trim with small thrusts and compare the deviations of both models.
#[test]
fn nonlinear_and_lti_agree_within_2_percent_for_small_perturbations() {
    let p = VehicleParams::dst_r100_4();
    let u0 = 0.5;
    let trim = Trim { u0, psi0: 0.0 };
    let lin = LinearModel::new(p.clone(), trim, LtiDamping::Linearized);
    let t_trim = lin.tau0[0] / 2.0;
    // Sizes chosen so that every channel stays in its linear regime: the quadratic sway and
    // yaw damping (zero slope at v = r = 0) allows only tiny sway and yaw deviations.
    let cases: [(&str, [f64; 4], usize); 4] = [
        ("surge", [0.05, 0.05, 0.0, 0.0], 0),
        ("sway", [0.0, 0.0, 1e-4, 0.0], 1),
        ("heave", [0.0, 0.0, 0.0, 1e-4], 2),
        ("yaw", [2e-4, -2e-4, 0.0, 0.0], 5),
    ];
    for (name, d, k) in cases {
        let cmd = [t_trim + d[0], t_trim + d[1], d[2], d[3]];
        let mut s0 = State::at_rest(Vector6::zeros());
        s0.nu[0] = u0;
        s0.thrust = [t_trim, t_trim, 0.0, 0.0].into();
        let nl = run(
            &Simulator::new(NonlinearModel::new(p.clone()), 0.01),
            s0,
            10.0,
            1,
            |_| cmd,
        );
        let li = run(&Simulator::new(lin.clone(), 0.01), s0, 10.0, 1, |_| cmd);
        let base = if k == 0 { u0 } else { 0.0 };
        let peak = nl.max_of(|x| (x.nu[k] - base).abs());
        let err = nl
            .samples
            .iter()
            .zip(&li.samples)
            .map(|(a, b)| (a.nu[k] - b.nu[k]).abs())
            .fold(0.0, f64::max);
        assert!(peak > 0.0);
        assert!(
            err <= 0.02 * peak,
            "{name}: |NL - LTI| {err:e} vs peak {peak:e}"
        );
    }
}

#[test]
fn without_thrust_the_vehicle_drifts_with_the_current() {
    let mut sim = Simulator::new(NonlinearModel::new(VehicleParams::dst_r100_4()), 0.02);
    let c = Vector3::new(0.2 * 0.6, 0.2 * 0.8, 0.0);
    sim.current = c;
    let s0 = State::at_rest(Vector6::new(0.0, 0.0, 10.0, 0.0, 0.0, 0.4));
    let series = run(&sim, s0, 400.0, 100, |_| [0.0; 4]);
    let last = series.last().unwrap();
    let state = State {
        t: last.t,
        eta: Vector6::from(last.eta),
        nu: Vector6::from(last.nu),
        thrust: last.thrust,
        energy: last.energy,
    };
    let v = state.ned_velocity();
    let rel = (v - c).norm() / c.norm();
    assert!(
        rel < 0.01,
        "earth velocity {v:?} vs current {c:?}: {rel:.4}"
    );
}

#[test]
fn with_the_printed_buoyancy_full_down_thrust_cannot_dive() {
    // B = 192.5703 N, W = 152.055 N (Eq 2.37-2.38): 40.5 N up against 22 N down.
    let p = VehicleParams::dst_r100_4_as_printed();
    assert!((p.net_buoyancy - 40.5153).abs() < 1e-3);
    let sim = Simulator::new(NonlinearModel::new(p), 0.01);
    let s0 = State::at_rest(Vector6::new(0.0, 0.0, 10.0, 0.0, 0.0, 0.0));
    let series = run(&sim, s0, 60.0, 10, |_| [0.0, 0.0, 0.0, 22.0]);
    let last = series.last().unwrap();
    println!(
        "printed B, T4 = 22 N down: w = {:.3} m/s, z = {:.2} m",
        last.nu[2], last.eta[2]
    );
    assert!(last.nu[2] < -0.3, "rises: w = {}", last.nu[2]);
    assert!(
        last.eta[2] < 0.0,
        "rose above its start depth: z = {}",
        last.eta[2]
    );
    // The neutral default dives at about w_max.
    let sim = Simulator::new(NonlinearModel::new(VehicleParams::dst_r100_4()), 0.01);
    let last = *run(&sim, s0, 60.0, 10, |_| [0.0, 0.0, 0.0, 22.0])
        .last()
        .unwrap();
    assert!(last.nu[2] > 0.45 && last.eta[2] > 30.0);
}

fn load(text: &str) -> Result<VehicleParams, InputError> {
    VehicleParams::from_toml_str(text, "bad.toml")
}

fn preset_with(key: &str, value: &str) -> String {
    let text = VehicleParams::dst_r100_4().to_toml();
    let mut out = String::new();
    let mut done = false;
    for line in text.lines() {
        if !done && line.starts_with(&format!("{key} = ")) {
            out.push_str(&format!("{key} = {value}\n"));
            done = true;
        } else {
            out.push_str(line);
            out.push('\n');
        }
    }
    assert!(done, "no line for {key}");
    out
}

#[test]
fn parameter_files_round_trip() {
    let p = VehicleParams::dst_r100_4();
    assert_eq!(load(&p.to_toml()).unwrap(), p);
}

#[test]
fn bad_parameter_files_are_rejected_naming_file_and_field() {
    let text = VehicleParams::dst_r100_4()
        .to_toml()
        .replace("mass = 15.5\n", "");
    let e = load(&text).unwrap_err().to_string();
    assert!(
        e.contains("bad.toml") && e.contains("missing field `mass`"),
        "{e}"
    );

    let e = load(&preset_with("mass", "nan")).unwrap_err().to_string();
    assert!(
        e.contains("bad.toml") && e.contains("`mass`") && e.contains("finite"),
        "{e}"
    );

    let e = load(&preset_with("mass", "-15.5")).unwrap_err().to_string();
    assert!(e.contains("`mass`") && e.contains("positive"), "{e}");

    let e = load(&preset_with(
        "diagonal",
        "[20.0, -15.8, -43.2, -0.56, -0.25, -0.56]",
    ))
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("`added_mass`") && e.contains("positive definite"),
        "{e}"
    );

    let e = load(&preset_with(
        "inertia",
        "[[0.292, 0.0, 0.9], [0.0, 0.724, 0.0], [0.9, 0.0, 0.817]]",
    ))
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("`inertia`") && e.contains("positive definite"),
        "{e}"
    );

    let e = load(&format!(
        "{}\nsurprise = 1\n",
        VehicleParams::dst_r100_4().to_toml()
    ))
    .unwrap_err()
    .to_string();
    assert!(e.contains("surprise"), "{e}");
}

#[test]
fn diving_in_a_turn_keeps_roll_small() {
    // Passive roll stability (Sec 2.2.2, Sec 6.2) with the roll Munk terms cancelled; with only
    // the pitch and yaw ones cancelled this manoeuvre rolled the model 51 deg.
    let sim = Simulator::new(NonlinearModel::new(VehicleParams::dst_r100_4()), 0.01);
    let s = run(&sim, State::at_rest(Vector6::zeros()), 60.0, 10, |_| {
        [18.0, 10.0, 0.0, 22.0]
    });
    let roll = s.max_of(|x| x.eta[3].abs()).to_degrees();
    assert!(roll < 5.0, "max roll {roll:.1} deg");
}

/// A layout of another count flies as the thesis' one when it makes the same forces: the lateral
/// thruster split in two alike halves at the same place, each carrying half.
#[test]
fn a_thruster_split_in_two_alike_halves_flies_as_the_one() {
    let sim4 = Simulator::new(NonlinearModel::new(VehicleParams::dst_r100_4()), 0.01);
    let sim5 = Simulator::new(NonlinearModel::new(common::split_lateral()), 0.01);
    let cmd = |t: f64| {
        [
            15.0 + 5.0 * (0.3 * t).sin(),
            9.0,
            12.0 * (0.2 * t).cos(),
            3.0,
        ]
    };
    let a = run(&sim4, State::at_rest(Vector6::zeros()), 40.0, 100, |s| {
        cmd(s.t)
    });
    let b = run(&sim5, State::at_rest(Vector6::zeros()), 40.0, 100, |s| {
        common::split_thrusts(&cmd(s.t))
    });
    let (a, b) = (a.last().unwrap(), b.last().unwrap());
    assert_eq!(b.thrust.len(), 5);
    for (x, y) in a.eta.iter().chain(&a.nu).zip(b.eta.iter().chain(&b.nu)) {
        assert!((x - y).abs() < 1e-9, "{:?} vs {:?}", a.eta, b.eta);
    }
    assert!((a.eta[5]).abs() > 0.5, "the run turns: psi {}", a.eta[5]);
    // Two halves draw less than one thruster at full thrust: |T|^1.5 is convex.
    assert!(b.energy < a.energy, "{} J vs {} J", b.energy, a.energy);
}
