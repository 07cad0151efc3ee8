//! Custom vehicles: the parameter set in either printed form (TOML of `rov-oc params`, JSON of
//! `rov-oc params --json`), a scenario's `[vehicle]` table (a file, overrides, or both) flown
//! for real, and a database refused for a vehicle it was not built for.

mod common;

use rov_oc::db::lookup::{Lookup, LookupError};
use rov_oc::scenario::Scenario;
use rov_oc::vehicle::VehicleParams;

#[test]
fn params_read_back_what_params_prints_in_toml_and_json() {
    let p = VehicleParams::dst_r100_4_as_printed();
    let json = serde_json::to_string_pretty(&p).unwrap();
    assert_eq!(VehicleParams::from_text(&json, "p.json").unwrap(), p);
    assert_eq!(VehicleParams::from_text(&p.to_toml(), "p.toml").unwrap(), p);
    // A JSON error names the file, the line and the field.
    let bad = json.replace("\"mass\": 15.5", "\"mass\": \"heavy\"");
    let e = VehicleParams::from_text(&bad, "p.json")
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("p.json:3:") && e.contains("invalid type"),
        "{e}"
    );
    let bad = json.replace("\"mass\": 15.5", "\"mass\": -15.5");
    let e = VehicleParams::from_text(&bad, "p.json")
        .unwrap_err()
        .to_string();
    assert_eq!(e, "p.json: field `mass`: must be positive");
}

fn with_vehicle(table: &str) -> Result<Scenario, String> {
    let base =
        std::fs::read_to_string(common::scenario_path("fig5_4_yaw_final_values.toml")).unwrap();
    Scenario::from_toml_str(&format!("{base}\n[vehicle]\n{table}\n"), "custom.toml")
        .map_err(|e| e.to_string())
}

#[test]
fn a_scenario_with_its_own_vehicle_flies_that_vehicle() {
    // Half the thrust of the DST-R-100-4 and a heavier hull.
    let s = with_vehicle("name = \"weak\"\nmass = 18.0\nthrusters = { t_max = 11.0 }").unwrap();
    let p = s.vehicle_params().unwrap();
    let limits: Vec<(f64, f64)> = (p.thrusters.units().iter())
        .map(|u| (u.forward_max, u.reverse_max))
        .collect();
    assert_eq!((p.name.as_str(), p.mass), ("weak", 18.0));
    assert_eq!(limits, [(11.0, 11.0); 4]);
    let mounts =
        |p: &VehicleParams| -> Vec<_> { p.thrusters.units().iter().map(|u| u.mount).collect() };
    assert_eq!(
        mounts(&p),
        mounts(&VehicleParams::dst_r100_4()),
        "the rest is the preset's"
    );
    let r = rov_oc::scenario::run_scenario(&s, &p, &mut s.los_guidance()).unwrap();
    common::all_reached("weak vehicle", &r);
    let peak = r
        .log
        .iter()
        .flat_map(|x| x.sample.thrust)
        .fold(0.0f64, |m, t| m.max(t.abs()));
    assert!(
        peak <= 11.0 + 1e-9,
        "thrust {peak} N beyond the custom limit"
    );
    // The preset's run on the same scenario uses more than 11 N at some point.
    let preset = common::fly_los(&s);
    let peak0 = preset
        .log
        .iter()
        .flat_map(|x| x.sample.thrust)
        .fold(0.0f64, |m, t| m.max(t.abs()));
    assert!(peak0 > 11.5, "{peak0}");
    assert_ne!(r.final_state.t, preset.final_state.t);
}

#[test]
fn a_vehicle_file_is_found_next_to_the_scenario() {
    let dir = tempfile::tempdir().unwrap();
    let mut p = VehicleParams::dst_r100_4();
    p.name = "from file".into();
    p.net_buoyancy = 1.5;
    std::fs::write(
        dir.path().join("rov.json"),
        serde_json::to_string(&p).unwrap(),
    )
    .unwrap();
    let base =
        std::fs::read_to_string(common::scenario_path("fig5_4_yaw_final_values.toml")).unwrap();
    let path = dir.path().join("run.toml");
    std::fs::write(
        &path,
        format!("{base}\n[vehicle]\nfile = \"rov.json\"\nmass = 16.0\n"),
    )
    .unwrap();
    let s = Scenario::from_file(&path).unwrap_or_else(|e| panic!("{e}"));
    let got = s.vehicle_params().unwrap();
    assert_eq!(
        (got.name.as_str(), got.net_buoyancy, got.mass),
        ("from file", 1.5, 16.0)
    );
}

#[test]
fn bad_vehicle_tables_name_the_field() {
    let e = with_vehicle("masss = 1.0").unwrap_err();
    assert!(
        e.contains("field `vehicle.masss`") && e.contains("unknown field"),
        "{e}"
    );
    let e = with_vehicle("mass = -2.0").unwrap_err();
    // Located at the value: the line of `mass` (after the base scenario and `[vehicle]`).
    let base =
        std::fs::read_to_string(common::scenario_path("fig5_4_yaw_final_values.toml")).unwrap();
    let line = base.lines().count() + 3;
    assert_eq!(
        e,
        format!("custom.toml:{line}:8: field `vehicle.mass`: must be positive")
    );
    // Seven values for a 6-vector: refused, not cut to six.
    let e =
        with_vehicle("added_mass = { diagonal = [-43.0, -15.0, -43.0, -0.5, -0.2, -0.5, 9.0] }")
            .unwrap_err();
    assert!(
        e.contains("field `vehicle.added_mass.diagonal`") && e.contains('7'),
        "{e}"
    );
    let e = with_vehicle("file = \"/nonexistent/rov.toml\"").unwrap_err();
    assert!(e.starts_with("/nonexistent/rov.toml: cannot read"), "{e}");
}

#[test]
fn a_database_is_refused_for_a_vehicle_it_was_not_built_for() {
    let db = rov_oc::db::embedded::default_database().unwrap();
    let preset = VehicleParams::dst_r100_4();
    assert!(Lookup::for_vehicle(db, &preset).is_ok());
    // The same coefficients under another name are the same vehicle.
    let mut renamed = preset.clone();
    renamed.name = "my copy".into();
    assert!(Lookup::for_vehicle(db, &renamed).is_ok());
    let mut heavier = preset.clone();
    heavier.mass = 16.0;
    match Lookup::for_vehicle(db, &heavier) {
        Err(LookupError::VehicleMismatch {
            built_for,
            built_hash,
            flown_hash,
            ..
        }) => {
            assert_eq!(built_for, preset.name);
            assert_eq!(built_hash, db.header.vehicle_hash);
            assert_ne!(flown_hash, built_hash);
        }
        other => panic!("expected a mismatch, got {:?}", other.map(|_| ())),
    }
}

/// The entry point every command and batch flies through makes the check (docs/decisions.md,
/// D30): OC on a database built for another vehicle is refused before the run, and so is a
/// random-mission batch run (the harness indexed the database without the check before), while
/// LOS, which flies no database, flies the heavier vehicle.
#[test]
fn the_entry_point_and_the_batches_refuse_a_database_built_for_another_vehicle() {
    use rov_oc::batch::missions::{run_one, Ending, MissionSettings};
    use rov_oc::guidance::method::Method;
    use rov_oc::guidance::mission::StopReason;
    use rov_oc::scenario::{fly, FlyError, FlySettings};
    let db = rov_oc::db::embedded::default_database().unwrap();
    let mut heavier = VehicleParams::dst_r100_4();
    heavier.mass = 16.0;
    let s = common::scenario("fig5_4_yaw_final_values.toml");
    let oc = FlySettings::new(Method::Oc, &heavier).with_db(db);
    match fly(&s, &oc) {
        Err(e @ FlyError::Lookup(LookupError::VehicleMismatch { .. })) => {
            assert!(
                e.to_string().contains("build a database for this vehicle"),
                "{e}"
            );
        }
        other => panic!("expected a vehicle mismatch, got {:?}", other.map(|_| ())),
    }
    let los = fly(&s, &oc.with_method(Method::Los)).unwrap();
    assert_eq!(los.result.stop, StopReason::Completed);
    let settings = MissionSettings {
        vehicle: heavier,
        ..MissionSettings::default()
    };
    match run_one(&settings, 1, 0, Method::Oc, Some(db)).ending {
        Ending::Failed { reason } => assert!(reason.contains("built for vehicle"), "{reason}"),
        other => panic!("expected the batch run refused, got {other:?}"),
    }
}

/// `rov-oc bound --time` for the scenario `path` (and `extra` arguments): the bound's energy (J).
#[cfg(feature = "cli")]
fn bound_energy(path: &std::path::Path, extra: &[&str]) -> f64 {
    let v = common::json_of(
        common::bin()
            .arg("bound")
            .arg(path)
            .args(["--time", "150", "--json"])
            .args(extra),
    );
    v["bound"]["energy_j"].as_f64().unwrap()
}

/// The mission bound is the minimum for the vehicle flown: a scenario's `[vehicle]` with twice
/// the quadratic drag needs more than twice the energy of the DST-R-100-4 in the same time
/// (drag power grows with the speed cubed; the linear drag is unchanged), and `--params` with
/// that vehicle gives the same bound as the table.
#[cfg(feature = "cli")]
#[test]
fn the_mission_bound_is_for_the_vehicle_flown() {
    let dir = tempfile::tempdir().unwrap();
    let base = common::scenario_path("fig5_4_yaw_final_values.toml");
    let drag = "name = \"draggy\"\n\
                damping = { quadratic = [-49.4, -106.76, -148.18, 0.0, 0.0, -65.4] }\n";
    let with = dir.path().join("draggy.toml");
    let text = std::fs::read_to_string(&base).unwrap();
    std::fs::write(&with, format!("{text}\n[vehicle]\n{drag}")).unwrap();
    let mut p = VehicleParams::dst_r100_4();
    p.name = "draggy".into();
    for (q, k) in p
        .damping
        .quadratic
        .iter_mut()
        .zip([2.0, 2.0, 2.0, 1.0, 1.0, 2.0])
    {
        *q *= k;
    }
    let file = dir.path().join("draggy-params.toml");
    std::fs::write(&file, p.to_toml()).unwrap();
    let preset = bound_energy(&base, &[]);
    let table = bound_energy(&with, &[]);
    let flag = bound_energy(&base, &["--params", file.to_str().unwrap()]);
    assert!(table > 2.0 * preset, "{table:.1} J against {preset:.1} J");
    assert!(
        (flag - table).abs() < 1e-3 * table,
        "{flag:.1} J against {table:.1} J"
    );
}

/// The preset's TOML with its `[thrusters]` table in the form files had before layouts were
/// data: the DST-R-100-4's five numbers.
fn with_legacy_thrusters(p: &VehicleParams) -> String {
    let text = p.to_toml();
    let head = &text[..text.find("[thrusters]").unwrap()];
    format!(
        "{head}[thrusters]\nd = 0.095\nh = 0.067\nt_max = 22.0\ntime_constant = 0.1\nxi = {}\n",
        p.thrusters.xi()
    )
}

#[test]
fn a_parameter_file_without_a_layout_reads_as_the_dst_r100_4s() {
    let p = VehicleParams::dst_r100_4();
    let legacy = with_legacy_thrusters(&p);
    assert!(!legacy.contains("[[thrusters.unit]]"));
    assert_eq!(VehicleParams::from_text(&legacy, "old.toml").unwrap(), p);
    // The same numbers changed are read as such.
    let weak = legacy.replace("t_max = 22.0", "t_max = 11.0");
    let w = VehicleParams::from_text(&weak, "old.toml").unwrap();
    assert!(w
        .thrusters
        .units()
        .iter()
        .all(|u| u.forward_max == 11.0 && u.reverse_max == 11.0));
    // Half a DST-R-100-4 form is refused, naming what is missing.
    let e = VehicleParams::from_text(&legacy.replace("h = 0.067\n", ""), "old.toml")
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("old.toml:") && e.contains("`h`"), "{e}");
}

#[test]
fn a_layout_round_trips_through_its_file_with_each_thruster_as_given() {
    use rov_oc::vehicle::thrusters::{Mount, PowerLaw, PowerMap, ThrusterLayout};
    let mut p = VehicleParams::dst_r100_4();
    let mut units = p.thrusters.units().to_vec();
    units[0].reverse_max = 15.0;
    units[2].mount = Mount::Column([0.0, 1.0, 0.0, 0.0, 0.0, 0.067]);
    units[3].time_constant = 0.05;
    units[1].power = PowerMap {
        forward: PowerLaw {
            coefficient: 0.74,
            exponent: 1.58,
        },
        reverse: PowerLaw {
            coefficient: 0.94,
            exponent: 1.62,
        },
    };
    p.thrusters = ThrusterLayout::new(units, p.thrusters.xi()).unwrap();
    let text = p.to_toml();
    assert!(
        !text.contains("t_max"),
        "the limits are not shared:\n{text}"
    );
    assert!(
        text.contains("reverse_max = 15.0") && text.contains("column = "),
        "{text}"
    );
    assert_eq!(VehicleParams::from_text(&text, "p.toml").unwrap(), p);
    let json = serde_json::to_string(&p).unwrap();
    assert_eq!(VehicleParams::from_text(&json, "p.json").unwrap(), p);
    // The same forces as before from the column given directly.
    let t = [3.0, -2.0, 5.0, 1.0];
    let (a, b) = (VehicleParams::dst_r100_4(), &p);
    assert_eq!(a.thrusters.all().tau(&t), b.thrusters.all().tau(&t));
}

#[test]
fn layout_errors_name_the_file_and_the_field() {
    let text = VehicleParams::dst_r100_4().to_toml();
    let cases = [
        (
            text.replace("[thrusters]\n", "[thrusters]\nd = 0.1\n"),
            "`d`",
        ),
        (
            text.replacen("direction = [1.0, 0.0, 0.0]\n", "", 1),
            "unit[0].position",
        ),
        (
            text.replacen(
                "direction = [1.0, 0.0, 0.0]",
                "direction = [0.0, 0.0, 0.0]",
                1,
            ),
            "thrusters.unit[0].direction",
        ),
        (
            text.replacen(
                "name = \"T2 starboard\"",
                "name = \"T2 starboard\"\nforward_max = -1.0",
                1,
            ),
            "thrusters.unit[1].forward_max",
        ),
        (
            text.replacen(
                "name = \"T4 vertical\"",
                "name = \"T4 vertical\"\npower = { coefficient = 1.0, exponent = 1.0 }",
                1,
            ),
            "thrusters.unit[3].power.exponent",
        ),
        (
            text.replace(
                "name = \"T3 lateral\"",
                "name = \"T3 lateral\"\ntime_constant = 0.2",
            )
            .replacen(
                "name = \"T1 port\"",
                "name = \"T1 port\"\ntime_constant = 0.2",
                1,
            )
            .replacen(
                "name = \"T2 starboard\"",
                "name = \"T2 starboard\"\ntime_constant = 0.2",
                1,
            )
            .replacen(
                "name = \"T4 vertical\"",
                "name = \"T4 vertical\"\ntime_constant = 0.2",
                1,
            ),
            "`time_constant`",
        ),
    ];
    for (bad, field) in cases {
        let e = VehicleParams::from_text(&bad, "v.toml")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("v.toml:") && e.contains(field),
            "{field}: {e}"
        );
    }
    let nine = text.clone()
        + &"[[thrusters.unit]]\nposition = [0.0, 0.0, 0.0]\ndirection = [0.0, 0.0, 1.0]\n"
            .repeat(5);
    let e = VehicleParams::from_text(&nine, "v.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("at most 8"), "{e}");
}
