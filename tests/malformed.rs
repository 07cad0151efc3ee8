//! The malformed-input corpus, `tests/malformed/<format>/`: one file per class of bad input
//! (wrong array lengths, out-of-range or wrong-signed values, unknown fields, syntax and type
//! errors, invalid UTF-8, UTF-16, binary garbage; for databases truncation, wrong magic,
//! future version, trailing bytes, bit flips, forged lengths and payloads edited by hand with
//! the checksum recomputed). `tests/malformed/expected.tsv` says, for every file, the line
//! (`-` for a binary database), the field (`-` where the whole file is at fault) and a piece
//! of the reason that each refusal must contain. Every file is read from disk the way the
//! command line reads it, and must be refused, without a panic, with a message that names the
//! file, the line and the field.
//!
//! The database files are written from the default database by `write_malformed_databases`
//! (ignored; run it after a change of the database format); the text files are written by hand.

use rov_oc::db::build::BuildConfig;
use rov_oc::db::format::{Database, EntryStatus, StoredDatabase};
use rov_oc::db::grid::Grid;
use rov_oc::scenario::Scenario;
use rov_oc::vehicle::VehicleParams;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

fn corpus_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/malformed")
}

/// One row of `expected.tsv`.
struct Expected {
    file: String,
    line: Option<usize>,
    field: Option<String>,
    fragment: String,
}

fn expected() -> Vec<Expected> {
    let text = std::fs::read_to_string(corpus_dir().join("expected.tsv")).unwrap();
    let dash = |s: &str| (s != "-").then(|| s.to_string());
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| {
            let c: Vec<&str> = l.split('\t').collect();
            assert!(c.len() >= 3, "expected.tsv: bad row {l:?}");
            Expected {
                file: c[0].to_string(),
                line: dash(c[1]).map(|n| n.parse().unwrap()),
                field: dash(c[2]),
                fragment: c.get(3).unwrap_or(&"").to_string(),
            }
        })
        .collect()
}

/// The error of reading `path` as its format (the folder it is in), as the command line
/// prints it; `Ok` names what was wrongly accepted.
fn refusal(path: &Path) -> Result<String, String> {
    let format = path
        .parent()
        .unwrap()
        .file_name()
        .unwrap()
        .to_str()
        .unwrap();
    let accepted = |what: &str| Err(format!("{} accepted as {what}", path.display()));
    match format {
        "scenario" => match Scenario::from_file(path) {
            Ok(_) => accepted("a scenario"),
            Err(e) => Ok(e.to_string()),
        },
        "grid" => match rov_oc::input::from_file::<Grid>(path) {
            Ok(_) => accepted("a grid"),
            Err(e) => Ok(e.to_string()),
        },
        "params" => match rov_oc::input::from_file::<VehicleParams>(path) {
            Ok(_) => accepted("vehicle parameters"),
            Err(e) => Ok(e.to_string()),
        },
        "settings" => {
            let name = path.display().to_string();
            let read = rov_oc::input::read_text(path)
                .and_then(|t| BuildConfig::thesis().with_settings_toml(&t, &name));
            match read {
                Ok(_) => accepted("build settings"),
                Err(e) => Ok(e.to_string()),
            }
        }
        "database" => match Database::read(path) {
            Ok(_) => accepted("a database"),
            Err(e) => Ok(e.to_string()),
        },
        other => panic!("{}: no reader for folder {other}", path.display()),
    }
}

/// Every file of the corpus (relative to it), the manifest excepted.
fn corpus_files() -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    for dir in std::fs::read_dir(corpus_dir()).unwrap() {
        let dir = dir.unwrap().path();
        if !dir.is_dir() {
            continue;
        }
        for f in std::fs::read_dir(&dir).unwrap() {
            let f = f.unwrap().path();
            let rel = f.strip_prefix(corpus_dir()).unwrap();
            out.insert(rel.to_str().unwrap().to_string());
        }
    }
    out
}

#[test]
fn every_file_of_the_corpus_has_an_expectation() {
    let listed: BTreeSet<String> = expected().into_iter().map(|e| e.file).collect();
    let files = corpus_files();
    let unlisted: Vec<_> = files.difference(&listed).collect();
    let missing: Vec<_> = listed.difference(&files).collect();
    assert!(unlisted.is_empty(), "not in expected.tsv: {unlisted:?}");
    assert!(
        missing.is_empty(),
        "in expected.tsv but not on disk: {missing:?}"
    );
    assert!(files.len() >= 60, "{} files", files.len());
}

#[test]
fn every_malformed_file_is_refused_naming_file_line_and_field() {
    let mut failures = Vec::new();
    for e in expected() {
        let path = corpus_dir().join(&e.file);
        let name = path.display().to_string();
        let got = std::panic::catch_unwind(|| refusal(&path))
            .unwrap_or_else(|_| Err(format!("{name}: the reader panics")));
        let message = match got {
            Ok(m) => m,
            Err(why) => {
                failures.push(why);
                continue;
            }
        };
        let at = match e.line {
            Some(l) => format!("{name}:{l}:"),
            None => format!("{name}: "),
        };
        let field_ok = match &e.field {
            Some(f) => message.contains(&format!("field `{f}`")),
            None => !message.contains("field `"),
        };
        if !message.starts_with(&at) || !field_ok || !message.contains(&e.fragment) {
            failures.push(format!(
                "{}: expected {at} field {:?} and {:?}, got\n    {message}",
                e.file, e.field, e.fragment
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The small database the database files are cut from: what the thesis database stores of its
/// two shortest entries (by encoded size), in index order.
fn small_db() -> StoredDatabase {
    let mut db = StoredDatabase::of(rov_oc::db::embedded::thesis_database().unwrap());
    let size = |e: &rov_oc::db::format::StoredEntry| {
        bincode::serde::encode_to_vec(e, bincode::config::standard())
            .unwrap()
            .len()
    };
    db.entries.sort_by_key(size);
    db.entries.truncate(2);
    db.entries.sort_by_key(|e| e.index);
    db
}

/// `edit` applied to the small database, encoded with a valid checksum.
fn edited(edit: impl Fn(&mut StoredDatabase)) -> Vec<u8> {
    let mut db = small_db();
    edit(&mut db);
    db.to_bytes().unwrap()
}

/// Write `tests/malformed/database/` (the rows of `expected.tsv` are kept by hand).
#[test]
#[ignore]
fn write_malformed_databases() {
    let dir = corpus_dir().join("database");
    std::fs::create_dir_all(&dir).unwrap();
    let good = small_db().to_bytes().unwrap();
    let n = good.len();
    let mut flipped = good.clone();
    flipped[n / 2] ^= 0x10;
    let mut future = good.clone();
    future[8..12].copy_from_slice(&99u32.to_le_bytes());
    let mut outdated = good.clone();
    outdated[8..12].copy_from_slice(&3u32.to_le_bytes());
    let mut forged = good.clone();
    forged[12..20].copy_from_slice(&u64::MAX.to_le_bytes());
    let mut magic = good.clone();
    magic[..4].copy_from_slice(b"PK\x03\x04");
    let mut trailing = good.clone();
    trailing.extend_from_slice(b"\n");
    let garbage: Vec<u8> = (0..200u32).map(|i| (i * 37 % 251) as u8).collect();
    let files: Vec<(&str, Vec<u8>)> = vec![
        ("empty.rovdb", Vec::new()),
        ("truncated_header.rovdb", good[..10].to_vec()),
        ("truncated_payload.rovdb", good[..n / 2].to_vec()),
        ("truncated_checksum.rovdb", good[..n - 5].to_vec()),
        ("bad_magic_zip.rovdb", magic),
        ("future_version.rovdb", future),
        ("outdated_version_3.rovdb", outdated),
        ("forged_length.rovdb", forged),
        ("trailing_newline.rovdb", trailing),
        ("bit_flip.rovdb", flipped),
        (
            "payload_garbage.rovdb",
            rov_oc::db::container::frame(&garbage),
        ),
        ("edited_header_dt.rovdb", edited(|d| d.header.ocp.dt = -1.0)),
        (
            "edited_vehicle_mass.rovdb",
            edited(|d| d.header.vehicle.mass *= 1.1),
        ),
        (
            "too_few_commands.rovdb",
            edited(|d| {
                d.entries[0].solution.commands.pop();
            }),
        ),
        (
            "edited_energy.rovdb",
            edited(|d| d.entries[1].solution.energy *= 0.9),
        ),
        (
            "edited_command.rovdb",
            edited(|d| d.entries[1].solution.commands[2][0] += 0.5),
        ),
        (
            "nan_in_command.rovdb",
            edited(|d| d.entries[1].solution.commands[5][0] = f64::NAN),
        ),
        (
            "command_beyond_limit.rovdb",
            edited(|d| d.entries[0].solution.commands[3][0] = 300.0),
        ),
        ("entries_unsorted.rovdb", edited(|d| d.entries.swap(0, 1))),
        (
            "failed_without_reason.rovdb",
            edited(|d| {
                d.entries[0].status = EntryStatus::Failed {
                    reason: String::new(),
                }
            }),
        ),
    ];
    for (name, bytes) in files {
        std::fs::write(dir.join(name), bytes).unwrap();
    }
}
