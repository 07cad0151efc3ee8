//! The Table 5.1 case: one full solve (GA then interior point), and each stage alone.

use criterion::{criterion_group, criterion_main, Criterion};
use rov_oc::control::AutopilotGains;
use rov_oc::ocp::interior::{self, InteriorSettings};
use rov_oc::ocp::problem::{Endpoint, OcpSettings, Problem, Space};
use rov_oc::ocp::solve::{default_ga_settings, solve};
use rov_oc::ocp::{ga, Objective};
use rov_oc::vehicle::VehicleParams;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let to = Endpoint {
        x: 20.0,
        y: 40.0,
        u: 0.8,
        psi: 60f64.to_radians(),
        ..Endpoint::default()
    };
    let p = Problem::new(
        Endpoint::default(),
        to,
        Space::YawPlane,
        OcpSettings::default(),
        &VehicleParams::dst_r100_4(),
        AutopilotGains::default(),
    )
    .unwrap();
    let (gs, is) = (default_ga_settings(), InteriorSettings::default());
    let seeds = p.heuristic_guesses();
    let g = ga::minimize(&p, &gs, &seeds).unwrap();
    let ip = interior::minimize(&p, &g.x, &is).unwrap();
    eprintln!(
        "Table 5.1: GA {} evaluations (cost {:.3}), interior point {} evaluations in {} iterations (cost {:.3})",
        g.evaluations, g.f, ip.evaluations, ip.iterations, ip.f
    );
    let mut grp = c.benchmark_group("ocp_table_5_1");
    grp.sample_size(10);
    grp.bench_function("one_cost_evaluation", |b| {
        b.iter(|| black_box(p.cost(&g.x)))
    });
    grp.bench_function("ga", |b| {
        b.iter(|| ga::minimize(&p, &gs, &seeds).unwrap().f)
    });
    grp.bench_function("interior_point_from_ga", |b| {
        b.iter(|| interior::minimize(&p, &g.x, &is).unwrap().f)
    });
    grp.bench_function("full_solve", |b| {
        b.iter(|| solve(&p, &gs, &is).unwrap().cost)
    });
    grp.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
