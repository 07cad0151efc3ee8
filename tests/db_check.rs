//! The semantic checks of a database file (`rov_oc::db::check`): the embedded databases pass
//! them, and a payload edited by hand (and checksummed again, so that only the semantic checks
//! stand in the way) is refused naming the entry and the field, one class of edit at a time.
//! A file stores only what the replay needs (format 4: the commands, the energy and the
//! optimizers' reports); `random_payload_edits_are_refused_or_harmless` measures the same over
//! random bit flips.

use rov_oc::db::format::{Database, EntryStatus, StoredDatabase};
use rov_oc::db::{walk, DbError};

/// The thesis database cut to its first three entries (fast to check, still a real file).
fn small_db() -> Database {
    let mut db = rov_oc::db::embedded::thesis_database().unwrap().clone();
    db.entries.truncate(3);
    db
}

/// `edit` applied to what the small database stores, written and read back: the error.
fn refusal(edit: impl Fn(&mut StoredDatabase)) -> DbError {
    let mut db = StoredDatabase::of(&small_db());
    edit(&mut db);
    let bytes = db.to_bytes().unwrap();
    Database::from_bytes(&bytes, "forged.rovdb").expect_err("the edit was accepted")
}

#[test]
fn the_embedded_databases_pass_every_check() {
    for db in [
        rov_oc::db::embedded::default_database().unwrap(),
        rov_oc::db::embedded::thesis_database().unwrap(),
    ] {
        db.check("embedded").unwrap();
    }
    assert_eq!(
        rov_oc::db::embedded::thesis_database()
            .unwrap()
            .entries
            .len(),
        135
    );
}

#[test]
fn every_class_of_edit_is_refused_naming_the_entry_and_the_field() {
    type Edit = fn(&mut StoredDatabase);
    let cases: Vec<(&str, &str, Edit)> = vec![
        ("header", "ocp.dt", |d| d.header.ocp.dt = -1.0),
        ("header", "grid.headings_deg[0]", |d| {
            d.header.grid.headings_deg[0] = 200.0
        }),
        ("header", "vehicle.mass", |d| d.header.vehicle.mass = -1.0),
        ("header", "vehicle_hash", |d| {
            d.header.vehicle_hash = "00".into()
        }),
        ("header", "retry.attempts", |d| d.header.retry.attempts = 0),
        ("entry 1", "solution.commands[5][0]", |d| {
            d.entries[1].solution.commands[5][0] = f64::NAN
        }),
        ("entry 0", "key", |d| d.entries[0].key.final_speed = 2),
        ("entry 1", "index", |d| {
            d.entries[1].index = 0;
            d.entries[1].key = d.header.grid.key_of(0);
        }),
        ("entry 2", "attempts", |d| d.entries[2].attempts = 9),
        ("entry 2", "seed", |d| d.entries[2].seed ^= 1),
        ("entry 0", "solution.commands[3][1]", |d| {
            d.entries[0].solution.commands[3][1] = 30.0
        }),
        ("entry 1", "solution.commands", |d| {
            d.entries[1].solution.commands.pop();
        }),
        // A changed command: its replay no longer gives the stored energy.
        ("entry 1", "solution.energy", |d| {
            d.entries[1].solution.commands[2][0] += 0.5
        }),
        ("entry 2", "solution.energy", |d| {
            d.entries[2].solution.energy *= 0.9
        }),
        ("entry 2", "solution.energy", |d| {
            d.entries[2].solution.energy = -1.0
        }),
        // Commands that stay put, with their energy: good, but the target is missed.
        ("entry 0", "status", |d| {
            let s = &mut d.entries[0].solution;
            s.commands.iter_mut().for_each(|c| c.fill(0.0));
            s.energy = 0.0;
        }),
        ("entry 1", "solution.ga.schedule", |d| {
            d.entries[1].solution.ga.schedule.pop();
        }),
        ("entry 1", "solution.ga.cost", |d| {
            d.entries[1].solution.ga.cost = -1.0
        }),
        ("entry 2", "status", |d| {
            d.entries[2].status = EntryStatus::Failed {
                reason: String::new(),
            }
        }),
    ];
    for (place, field, edit) in cases {
        match refusal(edit) {
            DbError::Inconsistent {
                file,
                place: p,
                field: f,
                reason,
            } => {
                assert_eq!(file, "forged.rovdb");
                assert!(p.starts_with(place), "{field}: at {p}, expected {place}");
                assert!(
                    f.starts_with(field),
                    "{place}: field {f}, expected {field} ({reason})"
                );
                assert!(!reason.is_empty());
            }
            other => panic!("{place} {field}: {other}"),
        }
    }
}

#[test]
fn the_message_names_file_entry_key_and_field() {
    let e = refusal(|d| d.entries[1].solution.commands[5][0] = f64::INFINITY).to_string();
    assert_eq!(
        e,
        "forged.rovdb: entry 1 (d=40,psi=90,ui=0,uf=0.65): field \
         `solution.commands[5][0]`: is not a finite number"
    );
}

/// What a database stores that no check can pin down, because nothing in an entry depends on
/// it: the optimizers' settings and reports, the cost weights, the terminal box, the gains, the
/// build's version, a failure's text, and the sampling interval of the recomputed trajectory.
/// Guidance reads none of it but the trajectory, which the replay samples afresh. And the
/// grid's values, which are checked only through the entries of their cells (this database has
/// three: a value no entry uses is not checked, and a target moved within the tolerance is
/// still reached).
const UNCHECKABLE: [&str; 13] = [
    "header.ocp.sample_interval",
    "header.grid.",
    "header.crate_version",
    "header.ga.",
    "header.scp.",
    "header.gains.",
    "header.ocp.lambda",
    "header.ocp.weights.",
    "header.ocp.terminal.",
    "header.retry.budget_growth",
    ".solution.ga.",
    ".solution.scp.",
    ".status.Failed",
];

/// A file stores no value twice (format 4), so a stored value is checked through what it does:
/// the replayed energy (to [`REPLAY`]) and the target reached. A change whose effect stays below
/// that is undetectable and harmless; these bound it: relative for every value (a grid heading
/// 2e-6 deg off moves a target by micrometres), absolute for a command (N, ten-thousandths of
/// the thrust range: a small command's effect on the energy is smaller still).
const UNSEEN: f64 = 1e-6;
const COMMAND_RESOLUTION: f64 = 1e-4;

/// `ROV_EDITS` random single-bit flips (default 300) in the payload of the small database,
/// the checksum recomputed, so that only decoding and the semantic checks stand in the way.
/// An edit that is accepted must leave every stored scalar within [`UNSEEN`] of the original (a
/// command within [`COMMAND_RESOLUTION`]), or change only what no check can pin down
/// ([`UNCHECKABLE`]).
#[test]
fn random_payload_edits_are_refused_or_harmless() {
    let db = StoredDatabase::of(&small_db());
    let bytes = db.to_bytes().unwrap();
    let payload = &bytes[20..bytes.len() - 32];
    let original = walk::scalars(&db);
    let n: usize = std::env::var("ROV_EDITS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(300);
    let (mut decoded, mut tiny, mut uncheckable) = (0, 0, 0);
    let mut state = 12;
    for _ in 0..n {
        let mut p = payload.to_vec();
        let bit = (next(&mut state) % (8 * p.len() as u64)) as usize;
        p[bit / 8] ^= 1 << (bit % 8);
        let framed = rov_oc::db::container::frame(&p);
        if bincode::serde::decode_from_slice::<StoredDatabase, _>(&p, bincode::config::standard())
            .is_ok()
        {
            decoded += 1;
        }
        let Ok(got) = Database::from_bytes(&framed, "edited") else {
            continue;
        };
        let changed = walk::scalars(&StoredDatabase::of(&got));
        assert_eq!(
            changed.len(),
            original.len(),
            "bit {bit}: accepted with another shape"
        );
        let mut worst = None;
        for (i, (a, b)) in original.iter().zip(&changed).enumerate() {
            if a.to_bits() == b.to_bits() {
                continue;
            }
            let path = path_of(&db, i);
            let small = (a - b).abs() <= UNSEEN * (1.0 + a.abs().max(b.abs()))
                || (path.contains(".commands[") && (a - b).abs() <= COMMAND_RESOLUTION);
            let free = UNCHECKABLE.iter().any(|u| path.contains(u));
            assert!(
                small || free,
                "bit {bit}: {path} changed from {a} to {b} and was accepted"
            );
            worst = Some(small);
        }
        match worst {
            Some(true) => tiny += 1,
            Some(false) => uncheckable += 1,
            None => {}
        }
    }
    println!(
        "{n} random bit flips in the payload: {decoded} decode, {} refused by the semantic \
         checks, {tiny} accepted changing a value by at most {UNSEEN:e} (relative) or a command by \
         {COMMAND_RESOLUTION:e} N, \
         {uncheckable} accepted changing only settings or reports nothing depends on",
        decoded - tiny - uncheckable
    );
}

/// The path of scalar `i` of `db`.
fn path_of(db: &StoredDatabase, i: usize) -> String {
    let mut k = 0;
    walk::find(db, |_| {
        k += 1;
        k - 1 == i
    })
    .unwrap_or_default()
}

/// SplitMix64, for the random edits.
fn next(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}
