//! The Table 5.1 case on the nonlinear plant: one full solve (GA, then SCP), each stage alone
//! (the SCP stage from the straight line, as `solve` runs it first, and from the GA's seed), and
//! one SCP iteration's derivative work: the exact linearization of every interval, alone and
//! with the exact Lagrangian Hessian blocks.

use criterion::{criterion_group, criterion_main, Criterion};
use rov_oc::control::AutopilotGains;
use rov_oc::ocp::ga;
use rov_oc::ocp::problem::{Endpoint, OcpSettings, Problem, Space};
use rov_oc::ocp::scp::{Scp, ScpSettings};
use rov_oc::ocp::solve::{default_ga_settings, solve};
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
    let (gs, ss) = (default_ga_settings(), ScpSettings::default());
    let seeds = p.heuristic_guesses();
    let g = ga::minimize(&p, &gs, &seeds).unwrap();
    let tr = p.transcription();
    let seed = p.closed_loop_seed(&tr, &g.x);
    let s = solve(&p, &gs, &ss).unwrap();
    eprintln!(
        "Table 5.1 (nonlinear): GA {} evaluations, energy {:.1} J; SCP {} in {} subproblems, \
         {} clarabel iterations, energy {:.1} J; n = {}",
        g.evaluations,
        s.ga.energy,
        s.scp.status,
        s.scp.iterations,
        s.scp.qp_iterations,
        s.energy,
        tr.n
    );
    let mut grp = c.benchmark_group("ocp_table_5_1");
    grp.sample_size(10);
    grp.bench_function("full_solve", |b| {
        b.iter(|| solve(&p, &gs, &ss).unwrap().energy)
    });
    grp.bench_function("ga", |b| {
        b.iter(|| ga::minimize(&p, &gs, &seeds).unwrap().f)
    });
    let line = p.straight_line_seed(&tr);
    grp.bench_function("scp_from_straight_line", |b| {
        b.iter(|| Scp::new(&tr, line.clone(), &ss).unwrap().run().1.energy)
    });
    grp.bench_function("scp_from_ga_seed", |b| {
        b.iter(|| Scp::new(&tr, seed.clone(), &ss).unwrap().run().1.energy)
    });
    grp.bench_function("linearize_every_interval", |b| {
        b.iter(|| {
            (0..tr.n)
                .map(|k| tr.linearize(&seed.q[k], &seed.t[k], &seed.c[k]).phi[0])
                .sum::<f64>()
        })
    });
    let lam = vec![1.0; tr.nqa()];
    let mut hessian =
        [[0.0; rov_oc::ocp::sensitivity::MAX_VARS]; rov_oc::ocp::sensitivity::MAX_VARS];
    grp.bench_function("linearize_with_hessian_every_interval", |b| {
        b.iter(|| {
            (0..tr.n)
                .map(|k| {
                    let z = (&seed.q[k], &seed.t[k], &seed.c[k]);
                    tr.linearize_with_hessian(z, &lam, &mut hessian);
                    hessian[0][0]
                })
                .sum::<f64>()
        })
    });
    grp.bench_function("closed_loop_evaluation", |b| {
        b.iter(|| black_box(p.simulate(&g.x, |_, _| {}).effort))
    });
    grp.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
