//! Benchmarks of the two OCP optimizers (Sec 5.3.1) on cheap test functions: they measure the
//! optimizers' own overhead (selection, QP solves, bookkeeping), not the vehicle simulation.
//!
//! - `ga/sphere20_pop150_gen10`: the genetic algorithm, default settings but 10 generations
//!   (1550 evaluations) on a shifted 20-D sphere;
//! - `sqp/rosenbrock20`: the interior-point stage on the 20-D extended Rosenbrock function in
//!   residual form, from `[-1.2, 1, -1.2, 1, ...]`, default settings.

use criterion::{criterion_group, criterion_main, Criterion};
use rov_oc::ocp::ga::{self, GaSettings};
use rov_oc::ocp::interior::{self, InteriorSettings};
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

/// Extended Rosenbrock: `r_2i = 10 (x_2i+1 - x_2i^2)`, `r_2i+1 = 1 - x_2i`, weights 2.
struct Rosenbrock {
    lb: Vec<f64>,
    ub: Vec<f64>,
    s: Vec<f64>,
}

impl Objective for Rosenbrock {
    fn dim(&self) -> usize {
        self.lb.len()
    }
    fn bounds(&self) -> (&[f64], &[f64]) {
        (&self.lb, &self.ub)
    }
    fn weights(&self) -> &[f64] {
        &self.s
    }
    fn evaluate(&self, x: &[f64]) -> Evaluation {
        let mut r = [0.0; 20];
        for i in 0..x.len() / 2 {
            r[2 * i] = 10.0 * (x[2 * i + 1] - x[2 * i] * x[2 * i]);
            r[2 * i + 1] = 1.0 - x[2 * i];
        }
        Evaluation::new(&r[..x.len()], 0.0)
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

    let rosen = Rosenbrock {
        lb: vec![-5.0; 20],
        ub: vec![5.0; 20],
        s: vec![2.0; 20],
    };
    let x0: Vec<f64> = (0..20)
        .map(|i| if i % 2 == 0 { -1.2 } else { 1.0 })
        .collect();
    let is = InteriorSettings::default();
    let r = interior::minimize(&rosen, &x0, &is).unwrap();
    eprintln!(
        "sqp/rosenbrock20: {} after {} iterations, {} evaluations, f {:.2e}",
        r.status, r.iterations, r.evaluations, r.f
    );
    c.bench_function("sqp/rosenbrock20", |b| {
        b.iter(|| interior::minimize(black_box(&rosen), &x0, &is).unwrap())
    });
}

criterion_group!(optimizers, benches);
criterion_main!(optimizers);
