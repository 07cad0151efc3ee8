//! The database payload and build: the committed default database against the current code,
//! failure handling, settings overrides and merging, through the library.

use rov_oc::db::build::{build, solve_case, BuildConfig, BuildError};
use rov_oc::db::embedded::{default_database, thesis_database, DEFAULT_DB_BYTES, THESIS_DB_BYTES};
use rov_oc::db::format::Entry;
use rov_oc::db::format::{vehicle_hash, Database, EntryStatus};
use rov_oc::db::grid::Grid;
use rov_oc::db::lookup::{Lookup, Query, Selection};
use rov_oc::db::merge::{merge, MergeError};
use rov_oc::db::mesh::halved;
use rov_oc::ocp::problem::{Endpoint, OcpSettings};
use rov_oc::ocp::solve::{solution_of_stored, Outcome};
use rov_oc::vehicle::VehicleParams;

const REBUILD: &str = "rebuild it with `cargo run --release -- build-db` (database/default.rovdb) \
                       or `cargo run --release -- build-db --grid thesis` (database/thesis.rovdb) \
                       and commit it";

/// The cases of the thesis grid stored failed: none. (On the LTI closed loop eight were: tight
/// 3 m turns at 0.65 m/s or more and 45-90 deg turns over 20 m at top speed; the transcribed
/// problem on the nonlinear plant, with the lateral thruster, solves all 135.)
const KNOWN_INFEASIBLE: [&str; 0] = [];

/// The thesis database (the three-case rebuild below uses its 3 m cases).
fn embedded() -> &'static Database {
    thesis_database().unwrap_or_else(|e| panic!("embedded database: {e}; {REBUILD}"))
}

/// Both embedded databases with the build each must match.
fn both() -> [(&'static Database, &'static [u8], BuildConfig); 2] {
    let get = |r: Result<&'static Database, _>| {
        r.unwrap_or_else(|e| panic!("embedded database: {e}; {REBUILD}"))
    };
    [
        (
            get(default_database()),
            DEFAULT_DB_BYTES,
            BuildConfig::default_grid(),
        ),
        (
            get(thesis_database()),
            THESIS_DB_BYTES,
            BuildConfig::thesis(),
        ),
    ]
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
fn embedded_databases_verify_and_match_the_current_defaults() {
    for (db, bytes, cfg) in both() {
        rov_oc::db::container::verify(bytes, "embedded").expect("framing and checksum");
        matches_its_build(db, &cfg);
    }
    assert_eq!(embedded().header.grid, Grid::thesis());
    assert_eq!(embedded().entries.len(), 135, "{REBUILD}");
}

/// Every case of the build's grid stored and good (but [`KNOWN_INFEASIBLE`]), and the header
/// the build's.
fn matches_its_build(db: &Database, cfg: &BuildConfig) {
    assert_eq!(db.entries.len(), cfg.grid.len(), "{REBUILD}");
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
    let h = &db.header;
    assert_eq!(
        h.vehicle_hash,
        vehicle_hash(&VehicleParams::dst_r100_4()),
        "the vehicle model changed since the database was built; {REBUILD}"
    );
    // Everything but the crate version (a release bump alone does not change any entry).
    let mut current = cfg.header();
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
}

/// `--db thesis` and `--grid thesis` name the thesis' grid of Eq 5.30 (the file
/// `database/thesis-grid.toml` too); `default` names the default database's.
#[test]
fn the_names_select_the_thesis_and_the_default_database() {
    let thesis = rov_oc::db::embedded::named_database("thesis")
        .unwrap()
        .unwrap();
    assert_eq!(thesis.header.grid, Grid::thesis());
    assert_eq!(thesis.entries.len(), 135);
    let default = rov_oc::db::embedded::named_database("default")
        .unwrap()
        .unwrap();
    assert!(std::ptr::eq(default, default_database().unwrap()));
    assert!(rov_oc::db::embedded::named_database("thesis.rovdb").is_none());
    let named = rov_oc::db::build::named_config("thesis").unwrap();
    assert_eq!(named.header(), BuildConfig::thesis().header());
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let file = Grid::from_toml_file(&root.join("database/thesis-grid.toml")).unwrap();
    assert_eq!(file, Grid::thesis());
    let default_file = Grid::from_toml_file(&root.join("database/default-grid.toml")).unwrap();
    assert_eq!(default_file, BuildConfig::default_grid().grid);
}

/// A file stores the commands, not what replaying them gives: each entry of a tiny build (3 m
/// cases, the shortest trajectories) takes a third or less of its full solution's encoding,
/// and the file reads back to the same database.
#[test]
fn a_small_grid_builds_and_loads_in_the_compact_format() {
    let db = build(&tiny(), false, |_, _| {}).unwrap();
    for e in &db.entries {
        let stored = encoded_len(&rov_oc::db::format::StoredEntry::of(e));
        let full = encoded_len(e);
        assert!(
            3 * stored < full,
            "{stored} bytes stored for {full} of full solution"
        );
    }
    let bytes = db.to_bytes().unwrap();
    assert_eq!(Database::from_bytes(&bytes, "tiny").unwrap(), db);
}

/// The length of a value's bincode encoding, as a file stores it.
fn encoded_len<T: serde::Serialize>(v: &T) -> usize {
    bincode::serde::encode_to_vec(v, bincode::config::standard())
        .unwrap()
        .len()
}

#[test]
fn every_embedded_entry_reaches_its_target_and_reproduces_its_cost() {
    for (db, _, _) in both() {
        reaches_and_reproduces(db);
    }
}

/// Whether `end` lies inside the problem's terminal box (position per axis, heading, speeds):
/// the terminal constraints of the transcribed OCP.
fn inside_terminal_box(p: &rov_oc::ocp::problem::Problem, end: &Endpoint) -> bool {
    let (tb, to) = (&p.settings.terminal, &p.to);
    let dpsi = (end.psi - to.psi + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
        - std::f64::consts::PI;
    (end.x - to.x).abs() <= tb.position
        && (end.y - to.y).abs() <= tb.position
        && dpsi.to_degrees().abs() <= tb.heading_deg
        && (end.u - to.u).abs() <= tb.speed
}

fn reaches_and_reproduces(db: &Database) {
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
        // The GA's closed loop is an upper bound wherever it is a feasible point of the OCP:
        // where it ends inside the terminal box (tighter than the acceptance tolerance; a closed
        // loop that stops 0.2 m short is accepted but not feasible, and can cost less).
        let ga_feasible = inside_terminal_box(&cfg.problem(e.index).unwrap(), &s.ga.terminal);
        assert!(
            !ga_feasible || s.energy <= s.ga.energy,
            "{key}: energy {} above the GA's closed loop {}",
            s.energy,
            s.ga.energy
        );
        assert_eq!(s.solve_seconds, 0.0, "{key}: a wall-clock time is stored");
        let problem = cfg.problem(e.index).expect("pose");
        assert_eq!(problem.t_f, s.t_f, "{key}: t_f; {REBUILD}");
        let tr = problem.transcription();
        let again = solution_of_stored(&problem, &tr, &s.commands, s.ga.clone(), s.scp.clone());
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
        let again = solution_of_stored(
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

/// The default grid, the denser one chosen by measurement (docs/decisions.md, D96, D125), and
/// its mesh (D98) are valid files, and the mesh gives every case of the grid at least the 160
/// intervals that the halving check needs.
#[test]
fn the_dense_grid_and_its_mesh_settings_are_valid() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let grid = Grid::from_toml_file(&root.join("database/default-grid.toml")).unwrap();
    assert_eq!(grid.len(), 675);
    assert_eq!(grid.headings_deg[0], 180.0);
    let path = root.join("database/default-settings.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let cfg = BuildConfig {
        grid,
        ..BuildConfig::thesis()
    }
    .with_settings_toml(&text, &path.display().to_string())
    .unwrap();
    for i in 0..cfg.grid.len() {
        let p = cfg.problem(i).unwrap();
        let n = cfg.ocp.shooting.intervals(p.t_f);
        assert!(
            n >= 160,
            "{}: {n} intervals",
            cfg.grid.key_text(&cfg.grid.key_of(i))
        );
    }
}

/// A database on `grid` whose every entry is good (a copy of one thesis entry: look-ups read
/// only the index and the status).
fn on_grid(grid: Grid) -> Database {
    let thesis = thesis_database().unwrap();
    let entry = thesis.entries[0].clone();
    let entries = (0..grid.len())
        .map(|i| Entry {
            index: i,
            key: grid.key_of(i),
            ..entry.clone()
        })
        .collect();
    let mut header = thesis.header.clone();
    header.grid = grid;
    Database { header, entries }
}

fn query(u: f64, bearing_deg: f64, distance: f64, final_speed: f64) -> Query {
    let b = bearing_deg.to_radians();
    Query {
        x: 0.0,
        y: 0.0,
        psi: 0.0,
        u,
        waypoint: [distance * b.cos(), distance * b.sin()],
        final_speed,
        kappa: 2.2,
        rho: 3.0,
    }
}

/// Algorithm 2 on a denser grid (docs/decisions.md, D99): headings up to 180 deg are used
/// as headings, not as the turn-on-the-spot of D50; speeds and headings are the nearest
/// bins, monotone in the error; the distance rule takes the new distances.
#[test]
fn a_denser_grid_is_used_bin_by_bin() {
    let grid = Grid {
        distances_m: vec![40.0, 20.0, 10.0, 3.0],
        headings_deg: vec![180.0, 135.0, 90.0, 67.5, 45.0, 25.0, 10.0, 5.0, 1.0],
        initial_speeds: vec![0.0, 0.3, 0.65, 1.0, 1.3],
        final_speeds: vec![0.0, 0.3, 0.65, 1.0, 1.3],
    };
    let db = on_grid(grid);
    let lookup = Lookup::new(&db).unwrap();
    let key = |q: &Query| match lookup.select(q).unwrap() {
        Selection::Entry(e) => lookup.grid().key_of(e.index),
        other => panic!("{q:?}: {other:?}"),
    };
    // 160 deg behind, 100 m away: the 180 deg entry over 40 m (100 >= 2.2 * 40).
    let k = key(&query(0.6, 160.0, 100.0, 0.65));
    assert_eq!((k.distance, k.heading), (0, 0));
    // 30 m away: the largest d_db with 30 >= 2.2 d_db is 10 m.
    assert_eq!(key(&query(0.6, 40.0, 30.0, 0.65)).distance, 2);
    // Speeds: the nearest bins (0.9 -> 1.0, a cruise of 0.556 -> 0.65, 0.4 -> 0.3).
    let k = key(&query(0.9, 40.0, 60.0, 0.556));
    assert_eq!((k.initial_speed, k.final_speed), (3, 2));
    assert_eq!(key(&query(0.4, 40.0, 60.0, 0.4)).final_speed, 1);
    // The heading bin never decreases as the error grows, and is the nearest one.
    let mut last = f64::NEG_INFINITY;
    for tenth in 6..1800 {
        let err = f64::from(tenth) / 10.0;
        let psi = lookup.grid().headings_deg[key(&query(0.6, err, 60.0, 0.65)).heading];
        assert!(psi >= last, "{err} deg -> {psi} after {last}");
        let nearest = (lookup.grid().headings_deg.iter())
            .map(|h| (h - err).abs())
            .fold(f64::INFINITY, f64::min);
        assert!((psi - err).abs() <= nearest + 1e-9, "{err} deg -> {psi}");
        last = psi;
    }
}

#[test]
fn the_halved_mesh_doubles_every_interval_count() {
    let ocp = OcpSettings::default();
    let fine = halved(&ocp);
    for t_f in [3.0, 9.7, 40.0, 81.3, 82.6, 200.0] {
        let (n, m) = (ocp.shooting.intervals(t_f), fine.shooting.intervals(t_f));
        assert!(m == 2 * n || m == 2 * n - 1, "t_f = {t_f} s: {n} -> {m}");
    }
    assert_eq!(fine.shooting.intervals(82.6), 83);
}
