//! One Algorithm 2 look-up, and a full WPG-OC mission end to end (map 1).

use criterion::{criterion_group, criterion_main, Criterion};
use rov_oc::db::embedded::default_database;
use rov_oc::db::lookup::{Lookup, Query};
use rov_oc::guidance::mission::run_scenario;
use rov_oc::guidance::oc::{OcConfig, OcGuidance};
use rov_oc::scenario::Scenario;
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
    let mut g = c.benchmark_group("oc_mission");
    g.sample_size(10);
    g.bench_function("fig5_20_map1", |b| {
        b.iter(|| {
            let mut oc = OcGuidance::new(
                OcConfig::from_scenario(&s, 2.2),
                Lookup::new(db).unwrap(),
                s.waypoints_ned(),
                s.initial.position[2],
            );
            black_box(run_scenario(&s, &mut oc).final_state.t)
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
