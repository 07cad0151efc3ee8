//! EKF cost: one 10 Hz filter tick (predict + heading + depth updates), one position update,
//! and a 50-run Monte Carlo of simulation 1 (the NEES test's workload).
//!
//! `cargo bench --bench ekf`

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::Vector4;
use rov_oc::nav::replay::{monte_carlo, truth, Simulation};
use rov_oc::nav::{Ekf, Inputs, Measurement, NavConfig};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let inputs = Inputs {
        u: 0.8,
        v: -0.15,
        w: 0.1,
        q: 0.01,
        r: 0.15,
        phi: 0.1,
        theta: 0.02,
    };
    for (name, cfg) in [
        ("ekf", NavConfig::default()),
        ("adaptive", NavConfig::default().adaptive()),
    ] {
        let mut ekf = Ekf::new(&cfg, Vector4::zeros()).unwrap();
        c.bench_function(&format!("{name}: predict + depth + heading update"), |b| {
            b.iter(|| {
                ekf.predict(black_box(&inputs), 0.1).unwrap();
                ekf.update(&Measurement::Depth { z: 0.01 }).unwrap();
                ekf.update(&Measurement::Heading { psi: 0.02 }).unwrap();
            })
        });
        c.bench_function(&format!("{name}: position update"), |b| {
            b.iter(|| {
                ekf.update(black_box(&Measurement::Position { x: 0.1, y: -0.1 }))
                    .unwrap()
            })
        });
    }
    let tr = truth(Simulation::YawPlane, 0.1);
    let cfg = NavConfig::default();
    let mut g = c.benchmark_group("monte carlo");
    g.sample_size(10);
    g.bench_function("50 runs x 90 s, simulation 1", |b| {
        b.iter(|| monte_carlo(&tr, &cfg, 50, 1, None).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
