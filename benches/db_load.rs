//! Loading the embedded databases as `rov-oc guide` does before it flies: the container
//! checks (magic, version, length, SHA-256), decoding, the semantic checks of every stored
//! entry and the replay that recomputes each entry's trajectory (`Database::from_bytes`), and
//! the look-up index (`Lookup::new`). The acceptance figure is the default database's
//! `default_load` below 0.5 s (README, docs/database-format.md give the measured figures).

use criterion::{criterion_group, criterion_main, Criterion};
use rov_oc::db::container;
use rov_oc::db::embedded::{DEFAULT_DB_BYTES, THESIS_DB_BYTES};
use rov_oc::db::format::Database;
use rov_oc::db::lookup::Lookup;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let mut load = c.benchmark_group("db_load");
    load.sample_size(10);
    for (name, bytes) in [("default", DEFAULT_DB_BYTES), ("thesis", THESIS_DB_BYTES)] {
        load.bench_function(format!("{name}_verify_container"), |b| {
            b.iter(|| container::verify(black_box(bytes), name).unwrap())
        });
        load.bench_function(format!("{name}_load"), |b| {
            b.iter(|| {
                let db = Database::from_bytes(black_box(bytes), name).unwrap();
                let lookup = Lookup::new(&db).unwrap();
                black_box(lookup.grid().len());
                db
            })
        });
    }
    load.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
