//! Planning time (`rov_oc::plan`) of a 10- and a 1000-waypoint yaw-plane survey: the route's
//! dynamic programme alone (pass points, speeds, times), and the whole plan (the route, each
//! leg solved as its own OCP, and on the top rung the legs refined together window by window).
//!
//! The survey is a zigzag, ten legs out and ten back: legs of 20-40 m that turn by 50-130 deg
//! to either side, rho = 3 m,
//! from rest, final values `u_f = 0.3 m/s`, `psi_f = 0`. The 1000-waypoint plan takes minutes:
//! it is timed once (printed) when `ROV_OC_BENCH_LONG` is set, and skipped otherwise.

use criterion::{criterion_group, criterion_main, Criterion};
use rov_oc::plan::route::RouteSettings;
use rov_oc::plan::turn::TurnModel;
use rov_oc::plan::Rung;
use rov_oc::plan::{plan_mission, plan_route, Mission, MissionTime, PlanInputs, PlanSettings};
use rov_oc::scenario::Scenario;
use std::hint::black_box;
use std::time::Instant;

/// The survey of `n` waypoints (module docs) as a scenario, deterministic.
fn survey(n: usize) -> Scenario {
    let mut p = [0.0f64, 0.0f64];
    let mut wps = Vec::with_capacity(n);
    for k in 0..n {
        let len = 20.0 + 20.0 * ((k * 7) % 11) as f64 / 10.0;
        let turn = (50.0 + 80.0 * ((k * 5) % 9) as f64 / 8.0).to_radians();
        // Ten legs out, ten back, zigzagging about the course: within a few hundred metres.
        let course = if (k / 10) % 2 == 0 {
            0.0
        } else {
            std::f64::consts::PI
        };
        let psi = course + if k % 2 == 0 { 0.5 * turn } else { -0.5 * turn };
        p = [p[0] + len * psi.cos(), p[1] + len * psi.sin()];
        wps.push(format!("[{:.2}, {:.2}]", p[0], p[1]));
    }
    let text = format!(
        "name = \"survey_{n}\"\n[initial]\nposition = [0.0, 0.0, 5.0]\nheading_deg = 0.0\n\
         [route]\nwaypoints = [{}]\nacceptance_radius = 3.0\ncruise_speed = 0.65\n\
         [final]\nu = 0.3\npsi_deg = 0.0\n[sim]\nt_max = {}\nrecord_dt = 1.0\n",
        wps.join(", "),
        100.0 * n as f64 + 600.0
    );
    Scenario::from_toml_str(&text, "survey.toml").unwrap()
}

fn bench(c: &mut Criterion) {
    let db = rov_oc::db::embedded::default_database().unwrap();
    let turns = TurnModel::from_database(db);
    let inputs = PlanInputs {
        turns: &turns,
        entries: None,
    };
    let missions: Vec<(usize, Scenario, Mission)> = [10, 1000]
        .into_iter()
        .map(|n| {
            let s = survey(n);
            let m = s.plan_mission(&s.vehicle_params().unwrap()).unwrap();
            (n, s, m)
        })
        .collect();
    let mut g = c.benchmark_group("plan");
    g.sample_size(10);
    for (n, s, m) in &missions {
        let params = s.vehicle_params().unwrap();
        g.bench_function(format!("route_{n}_waypoints"), |b| {
            b.iter(|| {
                let r = plan_route(
                    m,
                    &params,
                    &turns,
                    MissionTime::Cruise,
                    &RouteSettings::default(),
                );
                black_box(r.unwrap().time())
            })
        });
        for rung in [Rung::Legs, Rung::Refined] {
            let settings = PlanSettings {
                rung,
                ..Default::default()
            };
            let name = format!("{rung:?}_{n}_waypoints").to_lowercase();
            let plan = || plan_mission(m, &params, inputs, MissionTime::Cruise, &settings).unwrap();
            if *n > 100 {
                // Minutes a plan: timed once, and only when asked for.
                if std::env::var_os("ROV_OC_BENCH_LONG").is_none() {
                    eprintln!("plan/{name}: skipped (set ROV_OC_BENCH_LONG to time it once)");
                    continue;
                }
                let t0 = Instant::now();
                let p = plan();
                eprintln!(
                    "plan/{name}: {:.1} s once ({:.0} s, {:.0} J planned, {} of {} legs planned)",
                    t0.elapsed().as_secs_f64(),
                    p.time(),
                    p.energy(),
                    p.legs.iter().filter(|l| !l.samples.is_empty()).count(),
                    p.legs.len()
                );
                continue;
            }
            g.bench_function(name, |b| b.iter(|| black_box(plan().energy())));
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
