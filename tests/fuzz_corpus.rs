//! The fuzz targets' bodies (fuzz/src/lib.rs) on stable, inside `cargo test`: every seed of
//! `fuzz/seeds/<target>/`, every input the fuzzer found failing (`fuzz/regressions/<target>/`,
//! kept after the fix), and random mutations of the seeds (proptest). None may panic. The
//! seeds are written from the shipped files by `write_seeds` (ignored; run it after a change of
//! a shipped file or of the database format).

#[path = "../fuzz/src/lib.rs"]
#[allow(dead_code)]
mod harness;

use proptest::prelude::*;
use std::path::{Path, PathBuf};

/// A fuzz target: its name and its body.
type Target = (&'static str, fn(&[u8]));

const TARGETS: [Target; 7] = [
    ("scenario", harness::scenario),
    ("import", harness::import),
    ("grid", harness::grid),
    ("params", harness::params),
    ("settings", harness::settings),
    ("database", harness::database),
    ("database_payload", harness::database_payload),
];

fn fuzz_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz")
}

/// The files of `fuzz/<kind>/<target>/`, sorted (none if the folder does not exist).
fn files(kind: &str, target: &str) -> Vec<PathBuf> {
    let Ok(dir) = std::fs::read_dir(fuzz_dir().join(kind).join(target)) else {
        return Vec::new();
    };
    let mut v: Vec<PathBuf> = dir.map(|e| e.unwrap().path()).collect();
    v.sort();
    v
}

#[test]
fn every_seed_and_regression_runs_through_its_target() {
    for (name, body) in TARGETS {
        let seeds = files("seeds", name);
        assert!(!seeds.is_empty(), "no seeds for {name}: run write_seeds");
        for f in seeds.iter().chain(&files("regressions", name)) {
            let data = std::fs::read(f).unwrap();
            let r = std::panic::catch_unwind(|| body(&data));
            assert!(r.is_ok(), "{name}: {} panics", f.display());
        }
    }
}

#[test]
fn every_shipped_seed_is_accepted() {
    // The seeds are valid inputs (the mutations start from accepted files).
    for (name, _) in TARGETS {
        for f in files("seeds", name) {
            let data = std::fs::read(&f).unwrap();
            let text = || std::str::from_utf8(&data).unwrap();
            let ok = match name {
                "scenario" => rov_oc::scenario::Scenario::from_toml_str(text(), "s").is_ok(),
                "import" => rov_oc::import::read_mission(&f, None, &Default::default())
                    .and_then(|m| m.to_scenario())
                    .is_ok(),
                "grid" => rov_oc::db::grid::Grid::from_toml_str(text(), "g").is_ok(),
                "params" => rov_oc::vehicle::VehicleParams::from_toml_str(text(), "p").is_ok(),
                "settings" => rov_oc::db::build::BuildConfig::thesis()
                    .with_settings_toml(text(), "s")
                    .is_ok(),
                "database" => rov_oc::db::format::Database::from_bytes(&data, "d").is_ok(),
                _ => rov_oc::db::format::Database::from_bytes(
                    &rov_oc::db::container::frame(&data),
                    "d",
                )
                .is_ok(),
            };
            assert!(ok, "{name}: seed {} is refused", f.display());
        }
    }
}

/// One edit of a byte string.
#[derive(Debug, Clone)]
enum Edit {
    Flip(usize, u8),
    Set(usize, u8),
    Insert(usize, u8),
    Remove(usize),
    Duplicate(usize, usize),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (any::<usize>(), 0u8..8).prop_map(|(i, b)| Edit::Flip(i, b)),
        (any::<usize>(), any::<u8>()).prop_map(|(i, b)| Edit::Set(i, b)),
        (any::<usize>(), any::<u8>()).prop_map(|(i, b)| Edit::Insert(i, b)),
        any::<usize>().prop_map(Edit::Remove),
        (any::<usize>(), 1usize..64).prop_map(|(i, n)| Edit::Duplicate(i, n)),
    ]
}

fn apply(data: &mut Vec<u8>, e: &Edit) {
    if data.is_empty() {
        data.push(b'[');
    }
    let at = |i: usize| i % data.len();
    match *e {
        Edit::Flip(i, b) => {
            let i = at(i);
            data[i] ^= 1 << b;
        }
        Edit::Set(i, b) => {
            let i = at(i);
            data[i] = b;
        }
        Edit::Insert(i, b) => {
            let i = at(i);
            data.insert(i, b);
        }
        Edit::Remove(i) => {
            let i = at(i);
            data.remove(i);
        }
        Edit::Duplicate(i, n) => {
            let i = at(i);
            let piece: Vec<u8> = data[i..(i + n).min(data.len())].to_vec();
            data.splice(i..i, piece);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    #[test]
    fn mutated_seeds_never_panic(
        target in 0usize..TARGETS.len(),
        seed in any::<usize>(),
        edits in proptest::collection::vec(edit(), 1..6),
    ) {
        let (name, body) = TARGETS[target];
        let seeds = files("seeds", name);
        let mut data = std::fs::read(&seeds[seed % seeds.len()]).unwrap();
        for e in &edits {
            apply(&mut data, e);
        }
        let r = std::panic::catch_unwind(|| body(&data));
        prop_assert!(r.is_ok(), "{}: panics on a mutated seed", name);
    }
}

/// Write `fuzz/seeds/` from the shipped files: the scenarios, the imported and exported missions' examples,
/// the default grid, the vehicle
/// presets, settings that touch every table, and small databases cut from the default one
/// (one entry each, so that a fuzz run is fast).
#[test]
#[ignore]
fn write_seeds() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let put = |target: &str, name: &str, bytes: &[u8]| {
        let dir = fuzz_dir().join("seeds").join(target);
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join(name), bytes).unwrap();
    };
    for e in std::fs::read_dir(root.join("scenarios")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_none_or(|x| x != "toml") {
            continue;
        }
        put(
            "scenario",
            &p.file_name().unwrap().to_string_lossy(),
            &std::fs::read(&p).unwrap(),
        );
    }
    let missions = ["scenarios/imported", "scenarios/exported"]
        .iter()
        .flat_map(|d| std::fs::read_dir(root.join(d)).unwrap());
    for e in missions {
        let p = e.unwrap().path();
        if p.extension().is_none_or(|x| x == "md") {
            continue;
        }
        let name = p.file_name().unwrap().to_string_lossy().to_string();
        put("import", &name, &std::fs::read(&p).unwrap());
    }
    put(
        "grid",
        "default-grid.toml",
        &std::fs::read(root.join("database/default-grid.toml")).unwrap(),
    );
    use rov_oc::vehicle::VehicleParams;
    put(
        "params",
        "dst_r100_4.toml",
        VehicleParams::dst_r100_4().to_toml().as_bytes(),
    );
    put(
        "params",
        "as_printed.toml",
        VehicleParams::dst_r100_4_as_printed().to_toml().as_bytes(),
    );
    let cfg = rov_oc::db::build::BuildConfig::thesis();
    let mut all = toml::Table::new();
    let table = |v: toml::Table| toml::Value::Table(v);
    all.insert(
        "ocp".into(),
        table(toml::Table::try_from(&cfg.ocp).unwrap()),
    );
    all.insert("ga".into(), table(toml::Table::try_from(&cfg.ga).unwrap()));
    all.insert(
        "scp".into(),
        table(toml::Table::try_from(&cfg.scp).unwrap()),
    );
    all.insert(
        "retry".into(),
        table(toml::Table::try_from(&cfg.retry).unwrap()),
    );
    put(
        "settings",
        "every_field.toml",
        toml::to_string(&all).unwrap().as_bytes(),
    );
    put(
        "settings",
        "ga.toml",
        b"[ga]\nmax_generations = 5\npopulation_size = 30\n",
    );
    use rov_oc::db::format::Database;
    let db = rov_oc::db::embedded::thesis_database().unwrap();
    let mut sizes: Vec<(usize, usize)> = db
        .entries
        .iter()
        .enumerate()
        .map(|(i, e)| {
            (
                bincode::serde::encode_to_vec(e, bincode::config::standard())
                    .unwrap()
                    .len(),
                i,
            )
        })
        .collect();
    sizes.sort();
    for (_, i) in sizes.iter().take(3) {
        let one = Database {
            header: db.header.clone(),
            entries: vec![db.entries[*i].clone()],
        };
        let bytes = one.to_bytes().unwrap();
        let name = format!("entry{}.rovdb", db.entries[*i].index);
        put("database", &name, &bytes);
        let n = bytes.len();
        put(
            "database_payload",
            &format!("entry{}.bin", db.entries[*i].index),
            &bytes[20..n - 32],
        );
    }
}
