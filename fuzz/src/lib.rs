//! The bodies of the fuzz targets, one function per reader of outside input. Each takes any
//! bytes and panics only when a property fails:
//!
//! * the reader never panics, and refuses with an error that names the file and gives a
//!   reason (parse and encoding errors also the line);
//! * what it accepts is usable: a scenario flies (a few steps, on the EKF), a parameter set
//!   builds a model that steps, an imported mission is a scenario that flies, a grid's keys
//!   round-trip, a settings file poses a problem, a
//!   database indexes for look-ups and answers them;
//! * what it accepts round-trips: written back as TOML and read again, it is the same value.
//!
//! The same functions run in stable `cargo test` (tests/fuzz_corpus.rs includes this file) on
//! the seed corpus (`fuzz/seeds/`), on every input the fuzzer ever found failing
//! (`fuzz/regressions/`) and on random mutations of the seeds.

use rov_oc::db::build::BuildConfig;
use rov_oc::db::format::{Database, EntryStatus};
use rov_oc::db::grid::Grid;
use rov_oc::db::lookup::{Lookup, Query};
use rov_oc::import::{parse_mission, Format, ImportOptions};
use rov_oc::input::{InputError, InputErrorKind};
use rov_oc::scenario::{run_scenario_with, NavMode, Scenario};
use rov_oc::sim::{Simulator, State};
use rov_oc::vehicle::{NonlinearModel, VehicleParams};

/// The file name the targets give their input.
pub const FILE: &str = "fuzz.toml";

/// A refusal names the file and a reason; parse and encoding errors name the line.
fn check_refusal(e: &InputError) {
    assert_eq!(e.file.as_deref(), Some(FILE), "{e}");
    assert!(!e.reason.is_empty(), "{e:?}");
    if matches!(e.kind, InputErrorKind::Parse | InputErrorKind::Encoding) {
        assert!(e.line.is_some(), "no line: {e}");
    }
    assert!(e.to_string().starts_with(FILE), "{e}");
}

/// The UTF-8 text of `data`, or `None` after checking the refusal.
fn text(data: &[u8]) -> Option<&str> {
    rov_oc::input::text::utf8(data, FILE)
        .map_err(|e| check_refusal(&e))
        .ok()
}

/// `value` written as TOML reads back as itself through `read`.
fn round_trip<T: serde::Serialize + PartialEq + std::fmt::Debug>(
    value: &T,
    read: impl Fn(&str) -> Result<T, InputError>,
) {
    let written = toml::to_string(value).expect("an accepted value serializes to TOML");
    let again = read(&written).unwrap_or_else(|e| panic!("written back, refused: {e}\n{written}"));
    assert_eq!(&again, value, "round trip changed the value:\n{written}");
}

/// A scenario file.
pub fn scenario(data: &[u8]) {
    let Some(t) = text(data) else { return };
    match Scenario::from_toml_str(t, FILE) {
        Err(e) => check_refusal(&e),
        Ok(s) => {
            round_trip(&s, |t| Scenario::from_toml_str(t, FILE));
            fly_briefly(&s);
        }
    }
}

/// Fly an accepted scenario for 20 steps with LOS guidance on the EKF: it must start.
fn fly_briefly(s: &Scenario) {
    let mut s = s.clone();
    s.sim.t_max = s.sim.t_max.min(20.0 * s.sim.dt);
    let params = VehicleParams::dst_r100_4();
    let mut g = s.los_guidance();
    let r = run_scenario_with(&s, &params, &mut g, NavMode::Ekf)
        .unwrap_or_else(|e| panic!("an accepted scenario does not start: {e}"));
    assert!(!r.log.is_empty());
}

/// A mission file of another tool (`rov-oc import`), read as each of the three formats: what
/// an importer accepts becomes a scenario or is refused, and an accepted scenario round-trips
/// and flies like a scenario file.
pub fn import(data: &[u8]) {
    let Some(t) = text(data) else { return };
    for format in [Format::QgcPlan, Format::QgcWpl, Format::UuvYaml] {
        let scenario =
            parse_mission(t, FILE, format, &ImportOptions::default()).and_then(|m| m.to_scenario());
        match scenario {
            Err(e) => check_refusal(&e),
            Ok(s) => {
                round_trip(&s, |t| Scenario::from_toml_str(t, FILE));
                fly_briefly(&s);
            }
        }
    }
}

/// A grid file.
pub fn grid(data: &[u8]) {
    let Some(t) = text(data) else { return };
    match Grid::from_toml_str(t, FILE) {
        Err(e) => check_refusal(&e),
        Ok(g) => {
            round_trip(&g, |t| Grid::from_toml_str(t, FILE));
            assert!(g.len() <= rov_oc::db::grid::MAX_CASES);
            for i in [0, g.len() / 2, g.len() - 1] {
                let k = g.key_of(i);
                assert_eq!(g.index_of(&k), i);
                assert_eq!(g.parse_key(&g.key_text(&k)).ok(), Some(k));
            }
        }
    }
}

/// A vehicle parameter file.
pub fn params(data: &[u8]) {
    let Some(t) = text(data) else { return };
    match VehicleParams::from_toml_str(t, FILE) {
        Err(e) => check_refusal(&e),
        Ok(p) => {
            round_trip(&p, |t| VehicleParams::from_toml_str(t, FILE));
            let sim = Simulator::new(NonlinearModel::new(p), 0.01);
            let mut s = State::at_rest(Default::default());
            sim.step(&mut s, &[1.0, 1.0, 0.0, 0.0]);
        }
    }
}

/// A build-settings file (`build-db --settings`).
pub fn settings(data: &[u8]) {
    let Some(t) = text(data) else { return };
    match BuildConfig::thesis().with_settings_toml(t, FILE) {
        Err(e) => check_refusal(&e),
        Ok(cfg) => {
            // Any case of the grid can be posed or is refused; neither panics.
            let _ = cfg.problem(0);
        }
    }
}

/// A database file, as bytes.
pub fn database(data: &[u8]) {
    if let Ok(db) = Database::from_bytes(data, "fuzz.rovdb") {
        use_database(&db);
    }
}

/// A database payload, framed as a valid container (right magic, version, length and
/// checksum), so that the fuzzer reaches the decoder and the semantic checks.
pub fn database_payload(data: &[u8]) {
    database(&rov_oc::db::container::frame(data));
}

/// An accepted database indexes and answers look-ups; its good entries play back.
fn use_database(db: &Database) {
    let Ok(lookup) = Lookup::new(db) else {
        assert!(db.entries.iter().all(|e| e.status != EntryStatus::Good));
        return;
    };
    for (psi_deg, d) in [(45.0f64, 60.0), (-80.0, 10.0), (2.0, 3.5), (170.0, 500.0)] {
        let b = psi_deg.to_radians();
        let q = Query {
            x: 1.0,
            y: -2.0,
            psi: 0.3,
            u: 0.6,
            waypoint: [1.0 + d * (0.3 + b).cos(), -2.0 + d * (0.3 + b).sin()],
            final_speed: 0.65,
            kappa: 2.2,
            rho: 3.0,
        };
        lookup.select(&q).expect("a finite query is answered");
    }
    for e in db.entries.iter().filter(|e| e.status == EntryStatus::Good) {
        let s = &e.solution;
        for t in [0.0, 0.5 * s.t_f, s.t_f, 2.0 * s.t_f] {
            let x = s.sample_at(t);
            assert!(x.vel.iter().chain(&x.pose).all(|v| v.is_finite()));
        }
    }
}
