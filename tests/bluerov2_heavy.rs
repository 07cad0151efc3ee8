//! The BlueROV2 Heavy preset (`--params bluerov2-heavy`, vehicles/bluerov2-heavy.toml) against
//! its sources (docs/bluerov2-heavy.md): the T200 power fit from the shipped bench points
//! (data/t200/), the layout, the forces at full thrust and the top speeds; its shipped database
//! (database/bluerov2-heavy.rovdb) and the pipeline flown on it.

mod common;

use nalgebra::Vector6;
use rov_oc::sim::{run, Simulator, State};
use rov_oc::vehicle::presets::Preset;
use rov_oc::vehicle::thrusters::{PowerFit, PowerLaw};
use rov_oc::vehicle::{NonlinearModel, VehicleParams};

/// Standard gravity: the workbook gives force in kgf.
const G0: f64 = 9.80665;

fn heavy() -> VehicleParams {
    Preset::Bluerov2Heavy.params()
}

/// The `(thrust N, power W)` points of one direction at `volts` from the shipped table,
/// `P = V I`, thrust by magnitude.
fn t200_points(volts: f64, forward: bool) -> Vec<(f64, f64)> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/data/t200/t200_2019_14v_16v.csv"
    );
    let text = std::fs::read_to_string(path).unwrap();
    let mut out = Vec::new();
    for line in text.lines().filter(|l| !l.starts_with('#')).skip(1) {
        let f: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        let (v, current, kgf) = (f[0], f[2], f[3]);
        if v == volts && (kgf > 0.0) == forward && kgf != 0.0 {
            out.push((kgf.abs() * G0, v * current));
        }
    }
    out
}

fn fit(forward: bool) -> PowerFit {
    PowerLaw::fit(&t200_points(16.0, forward), 0.1).unwrap()
}

fn close(name: &str, got: f64, want: f64, tol: f64) {
    println!("{name}: {got:.5} (want {want} +- {tol})");
    assert!(
        (got - want).abs() <= tol,
        "{name}: {got} against {want} +- {tol}"
    );
}

/// The fit over 10-100 % of each direction's thrust range at 16 V (docs/parameters.md, "T200").
#[test]
fn the_t200_fit_at_16_v_gives_the_documented_law_and_error() {
    // c, p, max and RMS error (%), T_max (N), points: docs/parameters.md, "T200 thruster power".
    let table = [
        ("forward", true, [0.7367, 1.5829, 5.67, 2.33, 51.44], 77),
        ("reverse", false, [0.9441, 1.6230, 4.57, 2.08, 39.91], 78),
    ];
    for (name, forward, want, points) in table {
        let f = fit(forward);
        let got = [
            f.law.coefficient,
            f.law.exponent,
            100.0 * f.max_relative_error,
            100.0 * f.rms_relative_error,
            f.thrust_range[1],
        ];
        let tol = [5e-5, 5e-5, 5e-3, 5e-3, 5e-3];
        for (k, what) in ["c", "p", "max error %", "rms error %", "T_max"]
            .iter()
            .enumerate()
        {
            close(&format!("{name} {what}"), got[k], want[k], tol[k]);
        }
        assert_eq!(f.points, points, "{name}");
    }
    // The thesis' exponent fits the same points worse: best c with p = 1.5 is off by > 16 %.
    let pts = t200_points(16.0, true);
    let in_range: Vec<_> = pts.iter().copied().filter(|p| p.0 >= 0.1 * 51.44).collect();
    let thesis = PowerLaw::thesis(0.9489).relative_errors(&in_range).0;
    assert!(thesis > 0.16, "{thesis}");
}

/// Every unit of the preset carries the fit (to the digits the file prints) and the T200's
/// limits at 16 V.
#[test]
fn the_preset_thrusters_are_the_t200_at_16_v() {
    let (f, r) = (fit(true), fit(false));
    let p = heavy();
    assert_eq!(p.thrusters.len(), 8);
    for t in p.thrusters.units() {
        close(
            "forward c",
            t.power.forward.coefficient,
            f.law.coefficient,
            5e-5,
        );
        close("forward p", t.power.forward.exponent, f.law.exponent, 5e-5);
        close(
            "reverse c",
            t.power.reverse.coefficient,
            r.law.coefficient,
            5e-5,
        );
        close("reverse p", t.power.reverse.exponent, r.law.exponent, 5e-5);
        close("forward max", t.forward_max, f.thrust_range[1], 5e-3);
        close("reverse max", t.reverse_max, r.thrust_range[1], 5e-3);
    }
    // Energy is electrical, by direction: 30 N forward and 30 N in reverse.
    let w = p
        .thrusters
        .all()
        .power(&[30.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -30.0]);
    let want = 0.7367 * 30f64.powf(1.5829) + 0.9441 * 30f64.powf(1.6230);
    close("P(30 N fwd) + P(30 N rev) (W)", w, want, 1e-9);
    assert!((395.0..398.0).contains(&w), "{w}");
}

/// ArduSub's vectored-6DOF allocation (docs/bluerov2-heavy.md, "Thruster layout"), and the yaw
/// plane's four horizontal thrusters.
#[test]
fn the_layout_is_ardusubs_vectored_frame_with_four_horizontal_thrusters() {
    let p = heavy();
    let b = p.thrusters.all().columns();
    let s = std::f64::consts::FRAC_1_SQRT_2;
    let want: [[f64; 6]; 8] = [
        [-s, s, 0.0, -0.0601, -0.0601, 0.1888],
        [-s, -s, 0.0, 0.0601, -0.0601, -0.1888],
        [s, s, 0.0, -0.0601, 0.0601, -0.1888],
        [s, -s, 0.0, 0.0601, 0.0601, 0.1888],
        [0.0, 0.0, 1.0, 0.218, -0.12, 0.0],
        [0.0, 0.0, 1.0, -0.218, -0.12, 0.0],
        [0.0, 0.0, 1.0, 0.218, 0.12, 0.0],
        [0.0, 0.0, 1.0, -0.218, 0.12, 0.0],
    ];
    for (i, (got, want)) in b.iter().zip(&want).enumerate() {
        for r in 0..6 {
            assert!((got[r] - want[r]).abs() < 1e-4, "unit {i} row {r}: {got:?}");
        }
    }
    let h = p.thrusters.horizontal();
    assert_eq!(
        (0..h.len()).map(|i| h.index(i)).collect::<Vec<_>>(),
        [0, 1, 2, 3]
    );
}

/// The full-thrust patterns of the largest pure force or moment along each axis (the linear
/// programs of tools/bluerov2_heavy_checks.py), with forward limit `f` and reverse `r`. The
/// horizontal thrusters sit 8.5 cm below CG, so in surge they pitch and in sway they roll the
/// vehicle; the vertical ones cancel that moment, with no heave force.
fn patterns(f: f64, r: f64) -> [(usize, [f64; 8]); 6] {
    let p = heavy();
    let all = p.thrusters.all();
    let cancel = |mut t: [f64; 8], row: usize, signs: [f64; 4]| {
        let verticals = &all.columns()[4..];
        let per_unit: f64 = signs.iter().zip(verticals).map(|(s, c)| s * c[row]).sum();
        let a = -all.tau(&t)[row] / per_unit;
        for (tj, s) in t[4..].iter_mut().zip(signs) {
            *tj = s * a;
        }
        t
    };
    [
        (
            0,
            cancel(
                [-r, -r, f, f, 0.0, 0.0, 0.0, 0.0],
                4,
                [1.0, 1.0, -1.0, -1.0],
            ),
        ),
        (
            1,
            cancel(
                [f, -r, f, -r, 0.0, 0.0, 0.0, 0.0],
                3,
                [1.0, -1.0, 1.0, -1.0],
            ),
        ),
        (2, [0.0, 0.0, 0.0, 0.0, f, f, f, f]),
        (3, [0.0, 0.0, 0.0, 0.0, r, -r, r, -r]),
        (4, [0.0, 0.0, 0.0, 0.0, -r, -r, r, r]),
        (5, [f, -r, -r, f, 0.0, 0.0, 0.0, 0.0]),
    ]
}

/// Forces at full thrust: the model's against the derived figures (0.5 %, numerics only) and,
/// with von Benzon et al.'s own 30.4 N per thruster, against their Table 4 (5 %).
#[test]
fn forces_at_full_thrust_match_the_sources() {
    let p = heavy();
    let all = p.thrusters.all();
    // X, Y, Z down, K, M, N: derived at 16 V (T200), then von Benzon et al. Table 4 at 30.4 N.
    let cases = [
        (
            "16 V",
            (51.44, 39.91),
            [129.19, 129.19, 205.76, 34.80, 19.16, 34.49],
            0.005,
        ),
        (
            "30.4 N, Table 4",
            (30.4, 30.4),
            [85.0, 85.0, 120.0, 26.0, 14.0, 22.0],
            0.05,
        ),
    ];
    for (what, (f, r), wants, rel) in cases {
        for ((axis, t), want) in patterns(f, r).iter().zip(wants) {
            let tau = all.tau(t);
            close(
                &format!("axis {axis}, {what}"),
                tau[*axis],
                want,
                rel * want,
            );
            for other in (0..6).filter(|o| o != axis) {
                assert!(tau[other].abs() < 1e-9, "axis {axis}: tau {tau:?}");
            }
        }
    }
    // Heave up is weaker by the T200's reverse/forward ratio.
    let up = all.tau(&[0.0, 0.0, 0.0, 0.0, -39.91, -39.91, -39.91, -39.91])[2];
    close("heave up", up, -159.64, 0.8);
}

/// The steady speed of the nonlinear model under thrust `t` held for 60 s, along `axis`.
fn top_speed(t: [f64; 8], axis: usize) -> f64 {
    let sim = Simulator::new(NonlinearModel::new(heavy()), 0.01);
    let s = run(&sim, State::at_rest(Vector6::zeros()), 60.0, 100, |_| t);
    let last = s.last().unwrap();
    println!("steady under {t:?}: nu {:?}, eta {:?}", last.nu, last.eta);
    last.nu[axis]
}

/// Top speeds: the derived figures at 16 V (1 %), [vB] Table 4's 0.72 m/s surge at their
/// 85 N (3 %), and Blue Robotics' 1 m/s for the standard BlueROV2 (15 %).
#[test]
fn top_speeds_match_the_sources() {
    let [surge, sway, heave, _, _, yaw] = patterns(51.44, 39.91);
    let u = top_speed(surge.1, 0);
    close("u_max 16 V", u, 0.910, 0.01 * 0.910);
    close("u_max against Blue Robotics' 1 m/s", u, 1.0, 0.15);
    close("v_max 16 V", top_speed(sway.1, 1), 0.772, 0.01 * 0.772);
    close(
        "w_max down 16 V",
        top_speed(heave.1, 2),
        0.957,
        0.01 * 0.957,
    );
    close("r_max 16 V", top_speed(yaw.1, 5), 4.795, 0.01 * 4.795);
    let vb = patterns(30.4, 30.4)[0].1;
    close(
        "u_max at 30.4 N against Table 4",
        top_speed(vb, 0),
        0.72,
        0.03 * 0.72,
    );
}

/// An unknown field in a commented `[[thrusters.unit]]` header's table names the field alone
/// (the header's comment is not part of it) and its line.
#[test]
fn an_unknown_thruster_field_is_named_alone() {
    let text = rov_oc::vehicle::presets::BLUEROV2_HEAVY_TOML.replacen(
        "reverse_max = 39.91",
        "reverse_maxx = 39.91",
        3,
    );
    let text = text.replacen("reverse_maxx", "reverse_max", 2);
    let e = VehicleParams::from_toml_str(&text, "heavy.toml").unwrap_err();
    assert_eq!(
        e.field.as_deref(),
        Some("thrusters.unit.reverse_maxx"),
        "{e}"
    );
    let line = text
        .lines()
        .position(|l| l.starts_with("reverse_maxx"))
        .unwrap()
        + 1;
    assert_eq!(e.line, Some(line), "{e}");
    assert!(
        e.to_string().starts_with(&format!("heavy.toml:{line}:")),
        "{e}"
    );
}

/// The OCP on the BlueROV2 Heavy: its four horizontal thrusters in the yaw plane, each with its
/// forward and reverse T200 law in the SCP stage's cones (docs/decisions.md, D90).
#[test]
fn the_ocp_solves_a_manoeuvre_with_four_thrusters_and_two_laws_each() {
    use rov_oc::control::AutopilotGains;
    use rov_oc::ocp::problem::{Endpoint, OcpSettings, Problem, Space};
    use rov_oc::ocp::scp::ScpSettings;
    use rov_oc::ocp::solve::{default_ga_settings, solve, Outcome};
    let to = Endpoint {
        x: 8.0,
        y: 2.0,
        u: 0.3,
        psi: 20f64.to_radians(),
        ..Endpoint::default()
    };
    let v = heavy();
    let problem = Problem::new(
        Endpoint::default(),
        to,
        Space::YawPlane,
        OcpSettings::default(),
        &v,
        AutopilotGains::default(),
    )
    .unwrap();
    let s = solve(&problem, &default_ga_settings(), &ScpSettings::default()).unwrap();
    println!(
        "{:?}, energy {} J (GA {} J), {:?}",
        s.outcome, s.energy, s.ga.energy, s.scp.status
    );
    assert_eq!(s.outcome, Outcome::Reached);
    assert!(s.energy <= s.ga.energy, "the SCP never ends above the GA");
    // All four horizontal thrusters work, the vertical ones are off (yaw plane), and the front
    // pair pushes the vehicle ahead in reverse, on its reverse law.
    let used = |i: usize| s.commands.iter().any(|c| c[i].abs() > 1.0);
    assert!((0..4).all(used), "{:?}", s.commands[0]);
    assert!(s.commands.iter().all(|c| c[4..].iter().all(|t| *t == 0.0)));
    assert!(s.commands.iter().any(|c| c[0] < -1.0 && c[1] < -1.0));
    // It sways freely: the optimum uses sway force where it pays (no sway reference holds it).
    let sway = s.commands.iter().map(|c| v.thrusters.all().tau(c)[1].abs());
    assert!(sway.fold(0.0, f64::max) > 0.5, "no sway force");
    // The energy is the electrical energy of the commands on the T200's two laws (the 0.02 s
    // lag is short beside the interval, so the thrust is the command to 1 %).
    let all = v.thrusters.all();
    let held = s.commands.iter().map(|c| all.power(c)).sum::<f64>() * s.interval;
    assert!(
        (held - s.energy).abs() < 0.01 * s.energy,
        "{held} against {}",
        s.energy
    );
}

/// The shipped database (`rov-oc build-db --params bluerov2-heavy --grid thesis`): the thesis'
/// 135 cases, every one good within the OCP's tolerance, built for the preset with the default
/// settings (docs/decisions.md, D115). Decoding it replays every entry on the header's plant.
#[test]
fn the_shipped_database_is_the_thesis_grid_built_good_for_the_preset() {
    use rov_oc::db::build::BuildConfig;
    use rov_oc::db::format::EntryStatus;
    use rov_oc::ocp::problem::OcpSettings;
    let db = rov_oc::db::embedded::bluerov2_heavy_database().unwrap();
    let h = &db.header;
    assert!(h.vehicle.same_model(&heavy()), "{}", h.vehicle.name);
    let thesis = BuildConfig::thesis();
    assert_eq!(h.grid, thesis.grid);
    assert_eq!(h.ocp, thesis.ocp);
    assert_eq!(db.entries.len(), 135);
    let tol = OcpSettings::default().tolerance;
    let mut worst = [0.0f64; 3];
    for e in &db.entries {
        assert_eq!(e.status, EntryStatus::Good, "case {}", e.index);
        let err = &e.solution.error;
        let got = [err.position, err.heading_deg.abs(), err.surge.abs()];
        for (w, g) in worst.iter_mut().zip(got) {
            *w = w.max(g);
        }
        // Only the horizontal thrusters work in the yaw plane.
        assert!(e
            .solution
            .commands
            .iter()
            .all(|c| c[4..].iter().all(|t| *t == 0.0)));
    }
    println!("worst terminal errors: {worst:?}");
    assert!(worst[0] <= tol.position, "{worst:?}");
    assert!(worst[1] <= tol.heading_deg, "{worst:?}");
    assert!(worst[2] <= tol.speed + 1e-12, "{worst:?}");
    // `--db bluerov2-heavy` names it.
    let named = rov_oc::db::embedded::named_database("bluerov2-heavy").unwrap();
    assert!(std::ptr::eq(named.unwrap(), db));
}

/// A vehicle flies the database built for it when none is named: the preset's own, the
/// DST-R-100-4's default; any other vehicle gets the default, which the one check refuses with
/// how to get the right one (docs/decisions.md, D115, D30).
#[test]
fn a_preset_flies_its_own_database_and_another_vehicle_is_told_how_to_get_one() {
    use rov_oc::db::embedded::{database_for, default_database};
    use rov_oc::guidance::method::Method;
    use rov_oc::scenario::{fly, FlySettings};
    let b2 = database_for(&heavy()).unwrap();
    assert!(b2.header.vehicle.same_model(&heavy()));
    let mut renamed = heavy();
    renamed.name = "my BlueROV2".into();
    assert!(std::ptr::eq(database_for(&renamed).unwrap(), b2));
    let dst = VehicleParams::dst_r100_4();
    assert!(std::ptr::eq(
        database_for(&dst).unwrap(),
        default_database().unwrap()
    ));
    let mut heavier = heavy();
    heavier.mass += 1.0;
    let db = database_for(&heavier).unwrap();
    assert!(std::ptr::eq(db, default_database().unwrap()));
    let s = common::scenario("fig5_20_map1.toml");
    let e = fly(&s, &FlySettings::new(Method::Oc, &heavier).with_db(db))
        .expect_err("refused")
        .to_string();
    for want in [
        "built for vehicle",
        "rov-oc build-db --params",
        "--db bluerov2-heavy",
    ] {
        assert!(e.contains(want), "{want}: {e}");
    }
}

/// Map 1 on the BlueROV2 Heavy with `rov-oc bound`, which flies LOS and OC (on the preset's
/// own database, no `--db`): every waypoint reached, OC's final values met (the surge drag fed
/// forward on its final straight, docs/decisions.md, D116), and every method above the minimum
/// energy through the circles in its own time, OC much nearer it than LOS (measured 54 % and
/// 121 % above; the vectored thrusters let the entries crab).
#[cfg(feature = "cli")]
#[test]
fn oc_flies_map_1_with_its_final_values_and_every_method_is_above_the_bound() {
    let path = common::scenario_path("fig5_20_map1.toml");
    let v = common::json_of(common::bin().args([
        "bound",
        path.to_str().unwrap(),
        "--params",
        "bluerov2-heavy",
        "--json",
    ]));
    let methods = v["methods"].as_array().unwrap();
    let above = |name: &str| {
        let m = methods.iter().find(|m| m["method"] == name).unwrap();
        let (e, b) = (
            m["energy_j"].as_f64().unwrap(),
            m["bound"]["energy_j"].as_f64().unwrap(),
        );
        println!("{name}: {e:.0} J, bound {b:.0} J");
        assert!(b > 0.0 && e > b, "{name}: {e} J against the bound {b} J");
        100.0 * (e - b) / b
    };
    let (los, oc) = (above("los"), above("oc"));
    assert!((40.0..70.0).contains(&oc), "OC {oc:.1} % above the bound");
    assert!(
        (100.0..140.0).contains(&los),
        "LOS {los:.1} % above the bound"
    );
    // The same OC run by `guide`: final values met within the tolerance (2 deg, 0.05 m/s).
    let g = common::json_of(common::bin().args([
        "guide",
        path.to_str().unwrap(),
        "--method",
        "oc",
        "--params",
        "bluerov2-heavy",
        "--json",
    ]));
    assert_eq!(g["reached"], 5, "{}", g["outcomes"]);
    assert_eq!(g["arrival"]["met"], true, "{}", g["arrival"]);
    let u = g["final_u_mps"]["reached"].as_f64().unwrap();
    let psi = g["final_psi_deg"]["reached"].as_f64().unwrap();
    assert!((u - 0.7).abs() < 0.01, "u_f {u}");
    assert!((psi + 40.0).abs() < 0.5, "psi_f {psi}");
    assert!(g["entries_used"].as_array().unwrap().len() > 20);
}

/// A random mission of the batch harness (`rov-oc batch-missions --params bluerov2-heavy`, seed 1,
/// mission 8: yaw plane, five waypoints, `u_f` 0.37 m/s, `psi_f` 147.9 deg) by LOS and by OC on
/// the preset's database: both complete it with the final values met, and OC needs about half
/// LOS's energy (measured 317.7 kJ against 637.3 kJ).
#[test]
fn a_random_mission_is_flown_by_los_and_oc_with_the_final_values_met() {
    use rov_oc::batch::missions::{run_one, Ending, MissionSettings};
    use rov_oc::guidance::method::Method;
    use rov_oc::guidance::Plane;
    let settings = MissionSettings {
        vehicle: heavy(),
        ..MissionSettings::default()
    };
    let db = rov_oc::db::embedded::database_for(&settings.vehicle).unwrap();
    let [los, oc] = [Method::Los, Method::Oc].map(|m| run_one(&settings, 1, 8, m, Some(db)));
    for r in [&los, &oc] {
        println!(
            "{:?}: {:?}, {:.0} J in {:.1} s",
            r.method, r.ending, r.energy, r.time
        );
        assert_eq!(r.plane, Plane::Yaw);
        assert_eq!(r.ending, Ending::Completed, "{:?}", r.method);
        let check = r.final_check.expect("u_f and psi_f requested");
        assert!(check.ok, "{:?}: {check:?}", r.method);
    }
    let ratio = oc.energy / los.energy;
    assert!((0.4..0.6).contains(&ratio), "OC / LOS energy {ratio:.3}");
}
