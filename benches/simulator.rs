//! One RK4 step of the 6-DOF model, and a 600 s simulation at dt = 0.01 s.

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::Vector6;
use rov_oc::sim::{Simulator, State};
use rov_oc::vehicle::linear::LinearModel;
use rov_oc::vehicle::{NonlinearModel, VehicleParams};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let p = VehicleParams::dst_r100_4();
    let nl = Simulator::new(NonlinearModel::new(p.clone()), 0.01);
    let lti = Simulator::new(LinearModel::thesis(p), 0.01);
    let mut s0 = State::at_rest(Vector6::zeros());
    s0.nu = Vector6::new(0.8, 0.1, 0.05, 0.01, 0.02, 0.1);
    let cmd = [15.0, 12.0, 3.0, -4.0];
    c.bench_function("rk4_step_nonlinear", |b| {
        let mut s = s0;
        b.iter(|| {
            nl.step(black_box(&mut s), black_box(&cmd));
        })
    });
    c.bench_function("rk4_step_lti", |b| {
        let mut s = s0;
        b.iter(|| {
            lti.step(black_box(&mut s), black_box(&cmd));
        })
    });
    let mut g = c.benchmark_group("simulate_600s_dt_0.01");
    g.sample_size(20);
    g.bench_function("nonlinear", |b| {
        b.iter(|| {
            let mut s = s0;
            for _ in 0..60_000 {
                nl.step(&mut s, &cmd);
            }
            black_box(s)
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
