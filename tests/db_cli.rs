//! The database commands end to end, through the binary: `build-db` (determinism across
//! `--jobs`, shards, failure handling, argument validation) and `db info|show|verify|merge`.
//! Every build uses a tiny grid and a small GA budget, so each takes well under a second.

mod common;

use common::bin;
use std::path::{Path, PathBuf};
use std::process::Output;

/// Two 3 m cases (so that two threads have something to share).
const TINY_GRID: &str = "distances_m = [3.0]\nheadings_deg = [10.0, 5.0]\n\
                         initial_speeds = [0.65]\nfinal_speeds = [0.65]\n";

/// A small GA and SCP budget: the tiny cases still reach their targets.
const SMALL: &str = "[ga]\npopulation_size = 20\nelite_count = 2\nmax_generations = 8\n\
                     stall_generations = 4\n\n[scp]\nmax_iterations = 25\n\n\
                     [retry]\nattempts = 2\n";

/// A horizon as if the vehicle covered 3 m at 1.3 m/s from 0.65 m/s with no time to
/// accelerate: no case can reach its target, so every case fails.
const IMPOSSIBLE: &str = "[ga]\npopulation_size = 20\nelite_count = 2\nmax_generations = 4\n\
                          stall_generations = 2\n\n[scp]\nmax_iterations = 3\n\n\
                          [retry]\nattempts = 2\n\n[ocp.time]\ncruise_min = 1.3\n\
                          cruise_max = 1.3\nturn_allowance = 0.0\naccel_time = 0.0\n\
                          turn_rate = 1.0\n";

struct Dir {
    dir: tempfile::TempDir,
}

impl Dir {
    fn new() -> Self {
        let dir = tempfile::tempdir().expect("temp dir");
        std::fs::write(dir.path().join("grid.toml"), TINY_GRID).unwrap();
        std::fs::write(dir.path().join("small.toml"), SMALL).unwrap();
        std::fs::write(dir.path().join("impossible.toml"), IMPOSSIBLE).unwrap();
        Self { dir }
    }

    fn path(&self, name: &str) -> PathBuf {
        self.dir.path().join(name)
    }

    fn s(&self, name: &str) -> String {
        self.path(name).display().to_string()
    }

    /// `build-db` on the tiny grid with the small budget, plus `extra` arguments.
    fn build(&self, out: &str, extra: &[&str]) -> Output {
        let mut args = vec![
            "build-db".to_string(),
            "--grid".into(),
            self.s("grid.toml"),
            "--settings".into(),
            self.s("small.toml"),
            "--out".into(),
            self.s(out),
            "--quiet".into(),
        ];
        args.extend(extra.iter().map(|s| s.to_string()));
        run(&args)
    }
}

fn run<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> Output {
    bin()
        .args(args)
        .stdin(std::process::Stdio::null())
        .output()
        .expect("run rov-oc")
}

fn text(o: &Output) -> String {
    format!(
        "status {:?}\n--- stdout\n{}\n--- stderr\n{}",
        o.status.code(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

fn ok(o: Output) -> Output {
    assert!(o.status.success(), "expected success:\n{}", text(&o));
    o
}

fn fails(o: Output) -> String {
    assert!(!o.status.success(), "expected failure:\n{}", text(&o));
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn read(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn the_file_does_not_depend_on_the_number_of_threads() {
    let d = Dir::new();
    let o = ok(d.build("one.rovdb", &["--jobs", "1"]));
    let summary = String::from_utf8_lossy(&o.stdout);
    assert!(summary.contains("2 good"), "{summary}");
    assert!(summary.contains("median"), "{summary}");
    ok(d.build("two.rovdb", &["--jobs", "2"]));
    let (a, b) = (read(&d.path("one.rovdb")), read(&d.path("two.rovdb")));
    assert!(a == b, "--jobs 1 and --jobs 2 gave different bytes");
}

#[test]
fn shards_merged_equal_a_full_build() {
    let d = Dir::new();
    ok(d.build("full.rovdb", &[]));
    ok(d.build("part-0.rovdb", &["--shard", "0/2"]));
    ok(d.build("part-1.rovdb", &["--shard", "1/2"]));
    let v = ok(run(&["db", "verify", &d.s("part-1.rovdb")]));
    assert!(String::from_utf8_lossy(&v.stdout).contains("shard 1/2"));
    ok(run(&[
        "db",
        "merge",
        "--out",
        &d.s("merged.rovdb"),
        &d.s("part-1.rovdb"),
        &d.s("part-0.rovdb"),
    ]));
    assert!(
        read(&d.path("merged.rovdb")) == read(&d.path("full.rovdb")),
        "merged shards differ from the full build"
    );

    // A missing shard is listed by key.
    let e = fails(run(&[
        "db",
        "merge",
        "--out",
        &d.s("bad.rovdb"),
        &d.s("part-0.rovdb"),
    ]));
    assert!(
        e.contains("missing") && e.contains("d=3,psi=5,ui=0.65,uf=0.65"),
        "{e}"
    );
    // The same shard twice overlaps.
    let e = fails(run(&[
        "db",
        "merge",
        "--out",
        &d.s("bad.rovdb"),
        &d.s("part-0.rovdb"),
        &d.s("part-0.rovdb"),
        &d.s("part-1.rovdb"),
    ]));
    assert!(
        e.contains("more than one file") && e.contains("d=3,psi=10,ui=0.65,uf=0.65"),
        "{e}"
    );
    // A shard built with another seed: the differing field is named.
    ok(d.build("other-1.rovdb", &["--shard", "1/2", "--seed", "7"]));
    let e = fails(run(&[
        "db",
        "merge",
        "--out",
        &d.s("bad.rovdb"),
        &d.s("part-0.rovdb"),
        &d.s("other-1.rovdb"),
    ]));
    assert!(e.contains("`seed`") && e.contains("other-1.rovdb"), "{e}");
    assert!(!d.path("bad.rovdb").exists());
}

#[test]
fn a_failed_build_leaves_the_previous_file_and_lists_the_cases() {
    let d = Dir::new();
    ok(d.build("db.rovdb", &[]));
    let before = read(&d.path("db.rovdb"));
    let o = run(&[
        "build-db",
        "--grid",
        &d.s("grid.toml"),
        "--settings",
        &d.s("impossible.toml"),
        "--out",
        &d.s("db.rovdb"),
        "--quiet",
    ]);
    let e = fails(o);
    assert!(
        e.contains("d=3,psi=10,ui=0.65,uf=0.65")
            && e.contains("d=3,psi=5,ui=0.65,uf=0.65")
            && e.contains("not written"),
        "{e}"
    );
    assert!(
        read(&d.path("db.rovdb")) == before,
        "a failed build changed the previous file"
    );

    // --allow-partial stores them, marked failed, and the file still verifies.
    ok(run(&[
        "build-db",
        "--grid",
        &d.s("grid.toml"),
        "--settings",
        &d.s("impossible.toml"),
        "--out",
        &d.s("partial.rovdb"),
        "--quiet",
        "--allow-partial",
    ]));
    let v = ok(run(&["db", "verify", &d.s("partial.rovdb")]));
    let v = String::from_utf8_lossy(&v.stdout);
    assert!(v.contains("0 good, 2 failed"), "{v}");
    let s = ok(run(&[
        "db",
        "show",
        &d.s("partial.rovdb"),
        "--case",
        "d=3,psi=5,ui=0.65,uf=0.65",
    ]));
    let s = String::from_utf8_lossy(&s.stdout);
    assert!(s.contains("FAILED"), "{s}");
}

#[test]
fn bad_arguments_are_refused_with_the_reason() {
    let d = Dir::new();
    for (args, expect) in [
        (vec!["--shard", "2/2"], "below N"),
        (vec!["--shard", "0/0"], "at least 1"),
        (vec!["--shard", "x"], "K/N"),
        (vec!["--jobs", "0"], "jobs"),
    ] {
        let o = d.build("never.rovdb", &args);
        assert!(!o.status.success(), "{args:?}: {}", text(&o));
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(e.contains(expect), "{args:?}: {e}");
    }
    std::fs::write(
        d.path("bad-grid.toml"),
        "distances_m = [3.0]\nheadings_deg = [200.0]\ninitial_speeds = [0.0]\nfinal_speeds = [0.0]\n",
    )
    .unwrap();
    let e = fails(run(&[
        "build-db",
        "--grid",
        &d.s("bad-grid.toml"),
        "--out",
        &d.s("never.rovdb"),
    ]));
    assert!(
        e.contains("bad-grid.toml") && e.contains("headings_deg"),
        "{e}"
    );
    std::fs::write(d.path("bad-settings.toml"), "[ga]\npopulaton_size = 3\n").unwrap();
    let e = fails(run(&[
        "build-db",
        "--grid",
        &d.s("grid.toml"),
        "--settings",
        &d.s("bad-settings.toml"),
        "--out",
        &d.s("never.rovdb"),
    ]));
    assert!(
        e.contains("bad-settings.toml") && e.contains("populaton_size"),
        "{e}"
    );
    assert!(!d.path("never.rovdb").exists());
}

#[test]
fn verify_rejects_corrupted_truncated_and_foreign_files_naming_them() {
    let d = Dir::new();
    ok(d.build("good.rovdb", &[]));
    let bytes = read(&d.path("good.rovdb"));
    let v = ok(run(&["db", "verify", &d.s("good.rovdb")]));
    assert!(String::from_utf8_lossy(&v.stdout).starts_with("OK"));

    let mut flipped = bytes.clone();
    let mid = flipped.len() / 2;
    flipped[mid] ^= 0x10;
    std::fs::write(d.path("flipped.rovdb"), &flipped).unwrap();
    std::fs::write(d.path("cut.rovdb"), &bytes[..bytes.len() - 7]).unwrap();
    std::fs::write(d.path("foreign.rovdb"), b"PK\x03\x04 not a database at all").unwrap();
    let mut future = bytes.clone();
    future[8] = 5;
    std::fs::write(d.path("future.rovdb"), &future).unwrap();
    for (name, what) in [
        ("flipped.rovdb", "bad checksum"),
        ("cut.rovdb", "truncated"),
        ("foreign.rovdb", "wrong magic"),
        ("future.rovdb", "version 5"),
        ("absent.rovdb", "absent.rovdb"),
    ] {
        let e = fails(run(&["db", "verify", &d.s(name)]));
        assert!(e.contains(name) && e.contains(what), "{name}: {e}");
    }
}

#[test]
fn show_and_info_print_text_and_json() {
    let d = Dir::new();
    ok(d.build("db.rovdb", &[]));
    let db = d.s("db.rovdb");

    let e = fails(run(&[
        "db",
        "show",
        &db,
        "--case",
        "d=4,psi=10,ui=0.65,uf=0.65",
    ]));
    assert!(
        e.contains("valid keys") && e.contains("d in [3]") && e.contains("psi in [10, 5]"),
        "{e}"
    );
    let e = fails(run(&["db", "show", &db, "--case", "7"]));
    assert!(e.contains("valid keys"), "{e}");

    let o = ok(run(&["db", "show", &db, "--case", "1"]));
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(
        s.contains("d=3,psi=5,ui=0.65,uf=0.65") && s.contains("T3 (N)") && s.contains("good"),
        "{s}"
    );

    let o = ok(run(&[
        "db",
        "show",
        &db,
        "--case",
        "d=3,psi=10,ui=0.65,uf=0.65",
        "--json",
    ]));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("show --json is JSON");
    let p = &v["problem"];
    for field in [
        "plant",
        "from",
        "to",
        "t_f_s",
        "objective",
        "bounds",
        "transcription",
        "tolerance",
        "playback",
    ] {
        assert!(!p[field].is_null(), "problem.{field} missing: {p}");
    }
    assert_eq!(p["plant"], "nonlinear");
    let n = p["transcription"]["intervals"].as_u64().unwrap() as usize;
    assert_eq!(n, 40);
    assert_eq!(
        v["solution"]["commands_n"].as_array().map(Vec::len),
        Some(n)
    );
    // The heading box as solved, not [-pi, pi].
    let psi = p["bounds"]["psi_deg"].as_array().unwrap();
    assert!(
        psi[0].as_f64().unwrap() < -85.9 && psi[1].as_f64().unwrap() > 97.4,
        "{psi:?}"
    );
    for field in ["gains", "vehicle", "vehicle_hash", "ga", "scp"] {
        assert!(
            !v["built_with"][field].is_null(),
            "built_with.{field} missing"
        );
    }
    assert!((p["to"]["psi_deg"].as_f64().unwrap() - 10.0).abs() < 1e-12);

    let o = ok(run(&["db", "info", &db, "--json"]));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("info --json is JSON");
    assert_eq!(v["counts"]["entries"], 2);
    assert_eq!(v["counts"]["good"], 2);
    assert_eq!(v["cases"], 2);
    assert_eq!(v["format_version"], 4);
    assert_eq!(v["ga"]["population_size"], 20);
    assert_eq!(v["checksum_sha256"].as_str().map(str::len), Some(64));
    assert_eq!(
        v["file_size_bytes"].as_u64(),
        Some(read(&d.path("db.rovdb")).len() as u64)
    );
    for field in [
        "grid",
        "ocp",
        "scp",
        "seed",
        "retry",
        "gains",
        "vehicle_hash",
        "vehicle_name",
        "crate_version",
    ] {
        assert!(!v[field].is_null(), "{field} missing: {v}");
    }

    let o = ok(run(&["db", "info", &db]));
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(
        s.contains("n = 10") && s.contains("lambda") && s.contains("SHA-256"),
        "{s}"
    );
}

#[test]
fn the_embedded_database_is_the_default_file() {
    let o = ok(run(&["db", "verify"]));
    let s = String::from_utf8_lossy(&o.stdout);
    let n = rov_oc::db::build::BuildConfig::default_grid().grid.len();
    assert!(
        s.contains("embedded") && s.contains(&format!("{n} entries ({n} good, 0 failed")),
        "{s}"
    );
    let o = ok(run(&[
        "db",
        "show",
        "--case",
        "d=20,psi=45,ui=0.65,uf=0.65",
    ]));
    assert!(String::from_utf8_lossy(&o.stdout).contains("good"));
}

#[test]
fn build_db_without_out_outside_the_repository_refuses_at_once() {
    // Run from a folder without `database/`: the default output cannot be written, which is
    // said before any case is solved.
    let d = Dir::new();
    let o = bin()
        .current_dir(d.dir.path())
        .args([
            "build-db",
            "--grid",
            "grid.toml",
            "--settings",
            "small.toml",
        ])
        .stdin(std::process::Stdio::null())
        .output()
        .unwrap();
    let e = fails(o);
    assert!(e.contains("--out"), "{e}");
    assert!(!d.path("database").exists());
}

#[test]
fn a_build_removes_the_temporary_files_of_killed_builds_into_the_same_file() {
    // `.NAME.PID.tmp` of a writer that no longer runs (no such process) is stale; the one of
    // another file in the folder is not this build's business.
    let d = Dir::new();
    let stale = d.path(".db.rovdb.4194000.tmp");
    let other = d.path(".other.rovdb.4194000.tmp");
    std::fs::write(&stale, b"half a database").unwrap();
    std::fs::write(&other, b"half another").unwrap();
    ok(d.build("db.rovdb", &[]));
    assert!(!stale.exists(), "the stale temporary file is left");
    assert!(other.exists());
    assert!(d.path("db.rovdb").exists());
}

/// `thesis` and `default` name the embedded databases wherever a database is given.
#[test]
fn the_thesis_database_is_named_by_one_word() {
    let o = ok(run(&["db", "info", "thesis", "--json"]));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("info --json is JSON");
    assert_eq!(v["cases"], 135);
    assert_eq!(v["file"], "<embedded database/thesis.rovdb>");
    assert_eq!(
        v["grid"]["headings_deg"],
        serde_json::json!([90.0, 45.0, 10.0, 5.0, 1.0])
    );
    let o = ok(run(&["db", "info", "default", "--json"]));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["file"], "<embedded database/default.rovdb>");
}
