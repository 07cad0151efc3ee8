//! A full LOS mission end to end (scenario load excluded): the Fig 5.4 scenario on the nonlinear
//! 6-DOF model with the autopilots. Criterion's throughput is set to the simulated seconds, so
//! its "elem/s" figure is simulated seconds per wall-clock second.
//!
//! `cargo bench --bench guide`

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use rov_oc::scenario::{run_scenario, Scenario};
use rov_oc::vehicle::VehicleParams;
use std::hint::black_box;
use std::path::Path;

fn bench(c: &mut Criterion) {
    let params = VehicleParams::dst_r100_4();
    let mut g = c.benchmark_group("los_mission");
    for name in ["fig5_4_yaw_final_values", "fig5_7_3d"] {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("scenarios")
            .join(format!("{name}.toml"));
        let s = Scenario::from_file(&path).expect("shipped scenario");
        let sim_time = run_scenario(&s, &params, &mut s.los_guidance())
            .expect("a shipped scenario flies")
            .final_state
            .t;
        g.throughput(Throughput::Elements(sim_time.round() as u64));
        g.bench_function(name, |b| {
            b.iter(|| {
                let r = run_scenario(black_box(&s), &params, &mut s.los_guidance());
                black_box(r.map(|r| r.final_state.t))
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
