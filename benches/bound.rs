//! The mission bound's time against the mission's duration: a zig-zag survey of 100 m legs
//! (one waypoint per leg, so the waypoint count grows with the duration) flown at about
//! 0.6 m/s through a 0.1 m/s cross current, from rest, with a final speed and heading, in 500,
//! 1000, 2000 and 4000 s (`cargo bench --bench bound`). Each size's energy, mesh and
//! subproblems are printed once before it is timed.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use rov_oc::ocp::mission_bound::{mission_bound, BoundSettings, MissionBoundProblem};
use rov_oc::ocp::problem::OcpSettings;
use rov_oc::vehicle::VehicleParams;
use std::time::Duration;

/// The survey flown in `time` seconds: legs of 100 m alternating 30 deg either side of north,
/// as many as 0.6 m/s covers in that time.
fn survey(time: f64) -> MissionBoundProblem {
    let legs = ((0.6 * time / 100.0).round() as usize).max(1);
    let mut p = [0.0, 0.0];
    let waypoints = (0..legs)
        .map(|j| {
            let a = if j % 2 == 0 { 30f64 } else { -30.0 }.to_radians();
            p = [p[0] + 100.0 * a.cos(), p[1] + 100.0 * a.sin()];
            p
        })
        .collect();
    MissionBoundProblem {
        start: [0.0, 0.0],
        heading: 0.0,
        speed: 0.0,
        waypoints,
        rho: 3.0,
        final_speed: Some(0.4),
        final_heading: Some(90f64.to_radians()),
        tolerance: OcpSettings::default().tolerance,
        time,
        current: [0.0, 0.1, 0.0],
        obstacles: Vec::new(),
    }
}

fn bench(c: &mut Criterion) {
    let params = VehicleParams::dst_r100_4();
    let settings = BoundSettings::default();
    let mut grp = c.benchmark_group("mission_bound");
    grp.sample_size(10);
    grp.measurement_time(Duration::from_secs(30));
    for time in [500.0, 1000.0, 2000.0, 4000.0] {
        let p = survey(time);
        let b = mission_bound(&p, &params, &settings).unwrap();
        eprintln!(
            "survey in {time} s: {} waypoints, {:.0} J, {} intervals, {} + {} coarse subproblems, \
             {} solves",
            p.waypoints.len(),
            b.energy,
            b.intervals,
            b.subproblems,
            b.coarse_subproblems,
            b.solves
        );
        grp.bench_with_input(BenchmarkId::from_parameter(time), &p, |bch, p| {
            bch.iter(|| mission_bound(p, &params, &settings).unwrap().energy)
        });
    }
    grp.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
