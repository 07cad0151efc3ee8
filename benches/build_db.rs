//! Benchmarks of the database build (Sec 5.3.2): what one grid case costs, and a whole (tiny)
//! build through the same path as `rov-oc build-db`.
//!
//! - `db/solve_case_d20_psi45_u065_u065`: one full case of the default grid with the default
//!   settings (GA, SCP stage, retries if any), `d=20,psi=45,ui=0.65,uf=0.65`;
//! - `db/build_tiny_grid`: `build()` of a 2-case grid (3 m, 10 and 5 deg, 0.65 m/s) with the
//!   default settings, in the global rayon pool, then encoding the file.
//!
//! Times are not asserted. The full 135-case figure comes from `rov-oc build-db` itself, which
//! prints the wall time and the median per-case solve time.

use criterion::{criterion_group, criterion_main, Criterion, SamplingMode};
use rov_oc::db::build::{build, solve_case, BuildConfig};
use rov_oc::db::grid::Grid;
use std::hint::black_box;
use std::time::Duration;

fn benches(c: &mut Criterion) {
    let cfg = BuildConfig::thesis();
    let key = cfg
        .grid
        .parse_key("d=20,psi=45,ui=0.65,uf=0.65")
        .expect("a thesis grid key");
    let index = cfg.grid.index_of(&key);
    let mut g = c.benchmark_group("db");
    // Each iteration takes seconds: few flat samples.
    g.sample_size(10);
    g.sampling_mode(SamplingMode::Flat);
    g.measurement_time(Duration::from_secs(40));
    g.bench_function("solve_case_d20_psi45_u065_u065", |b| {
        b.iter(|| solve_case(black_box(&cfg), index).expect("solve"))
    });

    let mut tiny = BuildConfig::thesis();
    tiny.grid = Grid {
        distances_m: vec![3.0],
        headings_deg: vec![10.0, 5.0],
        initial_speeds: vec![0.65],
        final_speeds: vec![0.65],
    };
    g.bench_function("build_tiny_grid", |b| {
        b.iter(|| {
            build(black_box(&tiny), true, |_, _| {})
                .expect("build")
                .to_bytes()
                .expect("encode")
        })
    });
    g.finish();
}

criterion_group!(build_db, benches);
criterion_main!(build_db);
