//! The database payload and build: the committed default database against the current code,
//! failure handling, settings overrides and merging, through the library.

use rov_oc::db::build::{build, solve_case, BuildConfig, BuildError};
use rov_oc::db::embedded::{default_database, DEFAULT_DB_BYTES};
use rov_oc::db::format::{vehicle_hash, Database, EntryStatus};
use rov_oc::db::grid::Grid;
use rov_oc::db::merge::{merge, MergeError};
use rov_oc::ocp::solve::{solution_of, Outcome};
use rov_oc::vehicle::VehicleParams;

const REBUILD: &str = "rebuild it with `cargo run --release -- build-db` and commit \
                       database/default.rovdb";

/// The cases of the thesis grid stored failed: none. (On the LTI closed loop eight were: tight
/// 3 m turns at 0.65 m/s or more and 45-90 deg turns over 20 m at top speed; the transcribed
/// problem on the nonlinear plant, with the lateral thruster, solves all 135.)
const KNOWN_INFEASIBLE: [&str; 0] = [];

fn embedded() -> &'static Database {
    default_database().unwrap_or_else(|e| panic!("embedded database: {e}; {REBUILD}"))
}

/// A tiny grid and a small budget (see tests/db_cli.rs).
fn tiny() -> BuildConfig {
    let mut cfg = BuildConfig::thesis();
    cfg.grid = Grid {
        distances_m: vec![3.0],
        headings_deg: vec![10.0, 5.0],
        initial_speeds: vec![0.65],
        final_speeds: vec![0.65],
    };
    cfg.with_settings_toml(
        "[ga]\npopulation_size = 20\nelite_count = 2\nmax_generations = 8\nstall_generations = 4\n\
         [scp]\nmax_iterations = 15\n[retry]\nattempts = 2\n",
        "tiny",
    )
    .expect("small settings")
}

#[test]
fn embedded_database_verifies_and_matches_the_current_defaults() {
    rov_oc::db::container::verify(DEFAULT_DB_BYTES, "embedded").expect("framing and checksum");
    let db = embedded();
    assert_eq!(db.entries.len(), 135, "{REBUILD}");
    for e in &db.entries {
        let key = db.header.grid.key_text(&e.key);
        if KNOWN_INFEASIBLE.contains(&key.as_str()) {
            assert!(
                matches!(e.status, EntryStatus::Failed { .. }),
                "{key} is now good: update KNOWN_INFEASIBLE and docs/database-format.md"
            );
        } else {
            assert_eq!(e.status, EntryStatus::Good, "{key} is not good; {REBUILD}");
        }
    }
    assert_eq!(db.good_count(), 135 - KNOWN_INFEASIBLE.len());
    let h = &db.header;
    assert_eq!(
        h.vehicle_hash,
        vehicle_hash(&VehicleParams::dst_r100_4()),
        "the vehicle model changed since the database was built; {REBUILD}"
    );
    // Everything but the crate version (a release bump alone does not change any entry).
    let mut current = BuildConfig::thesis().header();
    current.crate_version = h.crate_version.clone();
    let fields = [
        ("grid", h.grid == current.grid),
        ("shard", h.shard == current.shard),
        ("ocp", h.ocp == current.ocp),
        ("ga", h.ga == current.ga),
        ("scp", h.scp == current.scp),
        ("seed", h.seed == current.seed),
        ("retry", h.retry == current.retry),
        ("gains", h.gains == current.gains),
        ("vehicle", h.vehicle == current.vehicle),
    ];
    for (field, same) in fields {
        assert!(
            same,
            "header field `{field}` differs from the current defaults; {REBUILD}"
        );
    }
    assert_eq!(
        *h, current,
        "header differs from the current defaults; {REBUILD}"
    );
    assert_eq!(h.grid, Grid::thesis());
}

#[test]
fn every_embedded_entry_reaches_its_target_and_reproduces_its_cost() {
    let db = embedded();
    let cfg = BuildConfig::from_header(&db.header);
    let tol = &db.header.ocp.tolerance;
    for e in &db.entries {
        let key = db.header.grid.key_text(&e.key);
        let s = &e.solution;
        if e.status == EntryStatus::Good {
            assert_eq!(s.outcome, Outcome::Reached, "{key}");
            assert!(s.error.position <= tol.position, "{key}: {:?}", s.error);
            assert!(
                s.error.heading_deg.abs() <= tol.heading_deg,
                "{key}: {:?}",
                s.error
            );
            assert!(s.error.surge.abs() <= tol.speed, "{key}: {:?}", s.error);
        } else {
            assert_eq!(
                s.outcome,
                Outcome::MissedTarget,
                "{key}: failed but reached"
            );
        }
        // The GA's closed loop is an upper bound wherever it reaches the target itself.
        let ga_reached =
            rov_oc::ocp::solve::reaches(&cfg.problem(e.index).unwrap(), &s.ga.terminal);
        assert!(
            !ga_reached || s.energy <= s.ga.energy,
            "{key}: energy {} above the GA's closed loop {}",
            s.energy,
            s.ga.energy
        );
        assert_eq!(s.solve_seconds, 0.0, "{key}: a wall-clock time is stored");
        let problem = cfg.problem(e.index).expect("pose");
        assert_eq!(problem.t_f, s.t_f, "{key}: t_f; {REBUILD}");
        let tr = problem.transcription();
        let again = solution_of(&problem, &tr, &s.commands, s.ga.clone(), s.scp.clone());
        let rel = (again.energy - s.energy).abs() / s.energy.abs().max(1e-300);
        assert!(
            rel <= 1e-9,
            "{key}: re-simulated energy {} vs stored {} (relative {rel:.2e}): the model \
             changed; {REBUILD}",
            again.energy,
            s.energy
        );
        assert_eq!(
            again.trajectory, s.trajectory,
            "{key}: trajectory; {REBUILD}"
        );
    }
}

#[test]
fn rebuilding_three_committed_cases_gives_identical_entries() {
    let db = embedded();
    let cfg = BuildConfig::from_header(&db.header);
    let g = &db.header.grid;
    // Spread over headings and speeds; the 3 m cases keep the test short.
    for key in [
        "d=3,psi=90,ui=0,uf=0",
        "d=3,psi=10,ui=0.65,uf=1.3",
        "d=3,psi=1,ui=1.3,uf=0.65",
    ] {
        let i = g.index_of(&g.parse_key(key).unwrap());
        let e = solve_case(&cfg, i).expect("solve");
        assert!(
            Some(&e) == db.entry(i),
            "{key}: a rebuild differs from the committed entry; {REBUILD}"
        );
    }
}

#[test]
fn a_failed_case_fails_the_build_or_is_stored_marked_failed() {
    let cfg = tiny()
        .with_settings_toml(
            "[ocp.time]\ncruise_min = 1.3\ncruise_max = 1.3\nturn_allowance = 0.0\n\
             accel_time = 0.0\nturn_rate = 1.0\n",
            "impossible",
        )
        .unwrap();
    match build(&cfg, false, |_, _| {}) {
        Err(BuildError::Failed(list)) => {
            assert_eq!(list.len(), 2, "{list:?}");
            assert!(
                list[0].starts_with("d=3,psi=10,ui=0.65,uf=0.65"),
                "{list:?}"
            );
            assert!(list[0].contains("missed its target"), "{list:?}");
        }
        other => panic!("expected a failed build, got {other:?}"),
    }
    let db = build(&cfg, true, |_, _| {}).expect("partial build");
    assert_eq!(db.entries.len(), 2);
    assert_eq!(db.good_count(), 0);
    for e in &db.entries {
        assert!(matches!(e.status, EntryStatus::Failed { .. }));
        assert_eq!(e.attempts, 2);
    }
    // The file round-trips; marking a failed entry good is refused on reading.
    let bytes = db.to_bytes().unwrap();
    assert_eq!(Database::from_bytes(&bytes, "partial").unwrap(), db);
    let mut forged = db.clone();
    forged.entries[0].status = EntryStatus::Good;
    let e = Database::from_bytes(&forged.to_bytes().unwrap(), "forged")
        .unwrap_err()
        .to_string();
    assert!(e.contains("forged") && e.contains("marked good"), "{e}");
}

#[test]
fn settings_overrides_name_the_bad_field() {
    let cfg = BuildConfig::thesis();
    let c = cfg
        .clone()
        .with_settings_toml(
            "[ga]\nmax_generations = 5\n[ocp.tolerance]\nspeed = 0.1\n",
            "f",
        )
        .unwrap();
    assert_eq!(c.ga.max_generations, 5);
    assert_eq!(c.ga.population_size, cfg.ga.population_size);
    assert_eq!(c.ocp.tolerance.speed, 0.1);
    assert_eq!(c.ocp.tolerance.position, cfg.ocp.tolerance.position);
    for (text, expect) in [
        ("[ga]\nmax_generatons = 5\n", "max_generatons"),
        ("[gaa]\nmax_generations = 5\n", "gaa"),
        ("[ocp]\ndt = -1.0\n", "dt"),
        ("[retry]\nattempts = 0\n", "attempts"),
        ("[ga]\npopulation_size = \"x\"\n", "population_size"),
        ("ga = 3\n", "ga"),
        ("[ga\n", "f.toml"),
    ] {
        let e = cfg
            .clone()
            .with_settings_toml(text, "f.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("f.toml") && e.contains(expect), "{text:?}: {e}");
    }
}

#[test]
fn merge_checks_headers_and_coverage() {
    let mut cfg = tiny();
    cfg.shard = Some((0, 2));
    let a = build(&cfg, false, |_, _| {}).unwrap();
    cfg.shard = Some((1, 2));
    let b = build(&cfg, false, |_, _| {}).unwrap();
    cfg.shard = None;
    let full = build(&cfg, false, |_, _| {}).unwrap();
    let m = merge(&[("b".into(), b.clone()), ("a".into(), a.clone())]).unwrap();
    assert_eq!(m.to_bytes().unwrap(), full.to_bytes().unwrap());

    let mut other = b.clone();
    other.header.ocp.lambda *= 2.0;
    let e = merge(&[("a".into(), a.clone()), ("b".into(), other)]).unwrap_err();
    assert!(
        matches!(e, MergeError::HeaderMismatch { field: "ocp", .. }),
        "{e}"
    );
    let e = merge(&[("a".into(), a.clone())]).unwrap_err();
    assert!(matches!(&e, MergeError::Missing(v) if v.len() == 1), "{e}");
    let e = merge(&[("a".into(), a.clone()), ("full".into(), full.clone())]).unwrap_err();
    assert!(matches!(&e, MergeError::Overlap(v) if v.len() == 1), "{e}");
    let mut wrong = a.clone();
    wrong.entries.clear();
    let e = merge(&[("a".into(), wrong), ("b".into(), b)]).unwrap_err();
    assert!(matches!(e, MergeError::ShardContents { .. }), "{e}");
}

#[test]
fn thread_count_does_not_change_the_bytes() {
    let cfg = tiny();
    let bytes = |threads| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| build(&cfg, false, |_, _| {}))
            .unwrap()
            .to_bytes()
            .unwrap()
    };
    assert!(bytes(1) == bytes(2));
}

/// The re-simulation check of the embedded file, on a fresh tiny build: posing the problem from
/// a header and simulating the stored commands gives back the stored energy, trajectory and end
/// state exactly (so the 1e-9 check above only fires when the code changed).
#[test]
fn stored_commands_resimulate_to_their_stored_energy() {
    let db = build(&tiny(), false, |_, _| {}).unwrap();
    let db = Database::from_bytes(&db.to_bytes().unwrap(), "tiny").unwrap();
    let cfg = BuildConfig::from_header(&db.header);
    for e in &db.entries {
        let p = cfg.problem(e.index).unwrap();
        let s = &e.solution;
        let again = solution_of(
            &p,
            &p.transcription(),
            &s.commands,
            s.ga.clone(),
            s.scp.clone(),
        );
        assert_eq!(again.energy, s.energy);
        assert_eq!(again.trajectory, s.trajectory);
        assert_eq!(again.terminal, s.terminal);
    }
}
