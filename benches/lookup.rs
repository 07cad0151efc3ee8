//! One Algorithm 2 look-up and a full WPG-OC mission end to end (map 1); loading a database is
//! `benches/db_load.rs`.

use criterion::{criterion_group, criterion_main, Criterion};
use rov_oc::db::embedded::default_database;
use rov_oc::db::lookup::{Lookup, Query};
use rov_oc::scenario::{run_scenario, Scenario};
use rov_oc::vehicle::VehicleParams;
use std::hint::black_box;
use std::path::Path;

fn bench(c: &mut Criterion) {
    let db = default_database().expect("embedded database");
    let lookup = Lookup::new(db).unwrap();
    let q = Query {
        x: 3.0,
        y: -2.0,
        psi: 0.4,
        u: 0.6,
        waypoint: [60.0, 30.0],
        final_speed: 0.65,
        kappa: 2.2,
        rho: 3.0,
    };
    c.bench_function("lookup_select", |b| {
        b.iter(|| lookup.select(black_box(&q)).unwrap())
    });
    let s = Scenario::from_file(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/fig5_20_map1.toml"),
    )
    .unwrap();
    let params = VehicleParams::dst_r100_4();
    let mut g = c.benchmark_group("oc_mission");
    g.sample_size(10);
    g.bench_function("fig5_20_map1", |b| {
        b.iter(|| {
            let mut oc = s.oc_guidance(Lookup::new(db).unwrap(), 2.2);
            let r = run_scenario(&s, &params, &mut oc).unwrap();
            black_box(r.final_state.t)
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
