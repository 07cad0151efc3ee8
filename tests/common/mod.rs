//! Helpers shared by the integration tests: the shipped scenarios, flying them, checking their
//! outcomes, and running the `rov-oc` binary.
//!
//! Each test crate uses only some of them.
#![allow(dead_code)]

use rov_oc::guidance::mission::{MissionResult, StopReason};
use rov_oc::guidance::{Guidance, WaypointOutcome};
use rov_oc::scenario::{run_scenario, Scenario};
use rov_oc::vehicle::VehicleParams;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The path of the shipped scenario `name` (e.g. `fig5_4_yaw_final_values.toml`).
pub fn scenario_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(name)
}

/// Every shipped scenario file, sorted.
pub fn shipped_scenarios() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    v.sort();
    v
}

/// Load the shipped scenario `name`; panics with the loader's message.
pub fn scenario(name: &str) -> Scenario {
    Scenario::from_file(&scenario_path(name)).unwrap_or_else(|e| panic!("{e}"))
}

/// Fly `s` with `guidance` on the DST-R-100-4, true navigation; panics if it cannot start.
pub fn fly<G: Guidance>(s: &Scenario, guidance: &mut G) -> MissionResult {
    run_scenario(s, &VehicleParams::dst_r100_4(), guidance).unwrap_or_else(|e| panic!("{e}"))
}

/// Fly `s` with LOS guidance on the DST-R-100-4, true navigation.
pub fn fly_los(s: &Scenario) -> MissionResult {
    fly(s, &mut s.los_guidance())
}

/// The run completed and no waypoint is pending (each reached or missed, Eq 5.4).
pub fn all_done(name: &str, r: &MissionResult) {
    assert_eq!(r.stop, StopReason::Completed, "{name}: {}", r.stop);
    assert!(
        r.outcomes
            .iter()
            .all(|o| !matches!(o, WaypointOutcome::Pending)),
        "{name}: {:?}",
        r.outcomes
    );
}

/// The run completed and every waypoint was reached (none missed).
pub fn all_reached(name: &str, r: &MissionResult) {
    all_done(name, r);
    for (k, o) in r.outcomes.iter().enumerate() {
        assert!(
            matches!(o, WaypointOutcome::Reached { .. }),
            "{name}: waypoint {k} {o:?}"
        );
    }
}

/// The error message of loading scenario text `text` as `bad.toml`; panics if it loads.
pub fn scenario_error(text: &str) -> String {
    match Scenario::from_toml_str(text, "bad.toml") {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

/// A command running the `rov-oc` binary. The binary exists only with the default `cli`
/// feature; without it the library's tests still compile and the command tests fail saying so.
pub fn bin() -> Command {
    match option_env!("CARGO_BIN_EXE_rov-oc") {
        Some(exe) => Command::new(exe),
        None => panic!("the rov-oc binary is built only with the `cli` feature"),
    }
}

/// Run `cmd` (a [`bin`] command), require it to succeed (else fail with its stderr) and read its
/// stdout as JSON.
pub fn json_of(cmd: &mut Command) -> serde_json::Value {
    let out = cmd.output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// The DST-R-100-4 with its lateral thruster T3 replaced by two alike thrusters at the same
/// place with half its limit each (T3a, T3b, then T4): a five-thruster layout that makes the
/// same forces when T3a and T3b each carry half of T3.
pub fn split_lateral() -> VehicleParams {
    let mut p = VehicleParams::dst_r100_4();
    let mut units = p.thrusters.units().to_vec();
    let mut half = units[2].clone();
    half.forward_max /= 2.0;
    half.reverse_max /= 2.0;
    units.splice(2..3, [half.clone(), half]);
    p.thrusters = rov_oc::vehicle::thrusters::ThrusterLayout::new(units, p.thrusters.xi()).unwrap();
    p
}

/// The DST-R-100-4's thrusts `t` (T1..T4) as [`split_lateral`]'s five.
pub fn split_thrusts(t: &[f64]) -> Vec<f64> {
    vec![t[0], t[1], 0.5 * t[2], 0.5 * t[2], t[3]]
}
