//! Benchmark of the genetic algorithm (Sec 5.3.1.2) on a cheap test function: it measures the
//! optimizer's own overhead (selection, reproduction, bookkeeping), not the vehicle simulation.
//!
//! - `ga/sphere20_pop150_gen10`: default settings but 10 generations (1550 evaluations) on a
//!   shifted 20-D sphere.
//!
//! The SCP stage is benchmarked on the vehicle problem itself (`benches/ocp.rs`).

use criterion::{criterion_group, criterion_main, Criterion};
use rov_oc::ocp::ga::{self, GaSettings};
use rov_oc::ocp::{Evaluation, Objective};
use std::hint::black_box;

struct Sphere {
    lb: Vec<f64>,
    ub: Vec<f64>,
}

impl Objective for Sphere {
    fn dim(&self) -> usize {
        self.lb.len()
    }
    fn bounds(&self) -> (&[f64], &[f64]) {
        (&self.lb, &self.ub)
    }
    fn weights(&self) -> &[f64] {
        &[]
    }
    fn evaluate(&self, x: &[f64]) -> Evaluation {
        Evaluation::scalar(
            x.iter()
                .enumerate()
                .map(|(i, v)| (v - 0.1 * i as f64).powi(2))
                .sum(),
        )
    }
}

fn benches(c: &mut Criterion) {
    let sphere = Sphere {
        lb: vec![-5.0; 20],
        ub: vec![5.0; 20],
    };
    let gs = GaSettings {
        max_generations: 10,
        ..GaSettings::default()
    };
    c.bench_function("ga/sphere20_pop150_gen10", |b| {
        b.iter(|| ga::minimize(black_box(&sphere), &gs, &[]).unwrap())
    });
}

criterion_group!(optimizers, benches);
criterion_main!(optimizers);
