//! Re-planning from the actual state (`rov_oc::plan::replan`): the rest of a leg of waypoint
//! map 1's plan solved again from a state off the plan, within the re-planner's deterministic
//! budget (3 SCP subproblems of at most 30 interior-point iterations, at most 8 intervals), one
//! bench per kind of deviation the guidance re-plans on: position, heading and speed errors
//! mid-leg (rejoining the plan 20 s ahead, warm-started from it), a position error near the
//! leg's end (to the leg's end), a new leg started off its planned start, and a fresh re-plan
//! far off the plan (4 m and 40 deg off, seeded by a Hermite path). And a planned detour
//! (`rov_oc::guidance::plan::detour`, docs/decisions.md, D171): the rest of a 63 m leg planned
//! round a 4 m rock 30 m ahead, as when the sonar has charted it, on the full leg settings.

use criterion::{criterion_group, criterion_main, Criterion};
use rov_oc::ocp::plant::{idx, ReducedModel};
use rov_oc::ocp::scp::KeepOut;
use rov_oc::plan::leg::LegState;
use rov_oc::plan::replan::{fresh_time, replan, Rejoin, ReplanSettings, Seed};
use rov_oc::plan::turn::TurnModel;
use rov_oc::plan::{plan_mission, FlownLeg, MissionTime, PlanInputs, PlanSettings, Rung};
use rov_oc::scenario::Scenario;
use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

/// One re-plan case: the state, where it rejoins and from what it starts.
struct Case {
    name: &'static str,
    state: LegState,
    rejoin: Rejoin,
    offset: Option<f64>,
}

/// The planned state `e` seconds into `leg`, moved `side` metres to starboard, turned by
/// `dpsi` rad and `du` m/s faster, with the planned thrusts of the thrusters of `model`.
fn off_plan(
    model: &ReducedModel,
    leg: &FlownLeg,
    e: f64,
    (side, dpsi, du): (f64, f64, f64),
) -> LegState {
    let s = leg.at(e);
    let psi = s.pose[3];
    let mut q = [0.0; 8];
    q[idx::X] = s.pose[0] - side * psi.sin();
    q[idx::Y] = s.pose[1] + side * psi.cos();
    q[idx::PSI] = psi + dpsi;
    (q[idx::U], q[idx::V], q[idx::R]) = (s.vel[0] + du, s.vel[1], s.vel[3]);
    LegState {
        q,
        thrust: model.thrusters.compact(&s.thrust),
    }
}

fn cases(model: &ReducedModel, leg: &FlownLeg, s: &PlanSettings, r: &ReplanSettings) -> Vec<Case> {
    let off = |e: f64, side: f64, dpsi: f64, du: f64| off_plan(model, leg, e, (side, dpsi, du));
    let ahead = |e: f64| Rejoin {
        at: r.horizon,
        state: leg.at(e + r.horizon),
        radius: r.rejoin_radius,
        tolerance: s.pass_tolerance,
        bound: (true, true),
    };
    let to_end = |at: f64| Rejoin {
        at,
        state: leg.at(leg.time),
        radius: s.pass_radius,
        tolerance: s.pass_tolerance,
        bound: (true, true),
    };
    let mid = 20.0;
    let near = leg.time - 12.0;
    let far = off(mid, 4.0, 40f64.to_radians(), 0.0);
    let fresh_at = (leg.time - mid).max(fresh_time(&far, &leg.at(leg.time), leg.pace()));
    vec![
        Case {
            name: "position_0.6m",
            state: off(mid, 0.6, 0.0, 0.0),
            rejoin: ahead(mid),
            offset: Some(mid),
        },
        Case {
            name: "heading_6deg",
            state: off(mid, 0.0, 6f64.to_radians(), 0.0),
            rejoin: ahead(mid),
            offset: Some(mid),
        },
        Case {
            name: "speed_0.06mps",
            state: off(mid, 0.0, 0.0, 0.06),
            rejoin: ahead(mid),
            offset: Some(mid),
        },
        Case {
            name: "near_end_0.6m",
            state: off(near, 0.6, 0.0, 0.0),
            rejoin: to_end(leg.time - near),
            offset: Some(near),
        },
        Case {
            name: "waypoint_switch_1m",
            state: off(0.0, 1.0, 3f64.to_radians(), 0.0),
            rejoin: ahead(0.0),
            offset: Some(0.0),
        },
        Case {
            name: "fresh_4m_40deg",
            state: far,
            rejoin: to_end(fresh_at),
            offset: None,
        },
    ]
}

/// The CPU time (s) this thread has run, from Linux's `/proc/thread-self/schedstat` (0 where
/// it is not available).
fn thread_cpu() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|t| t.split_whitespace().next()?.parse::<f64>().ok())
        .map_or(0.0, |ns| 1e-9 * ns)
}

fn bench(c: &mut Criterion) {
    let s = Scenario::from_file(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/fig5_20_map1.toml"),
    )
    .unwrap();
    let params = s.vehicle_params().unwrap();
    let db = rov_oc::db::embedded::default_database().unwrap();
    let settings = PlanSettings {
        rung: Rung::Legs,
        ..PlanSettings::default()
    };
    let mission = s.plan_mission(&params).unwrap();
    let turns = TurnModel::from_database(db);
    let inputs = PlanInputs {
        turns: &turns,
        entries: None,
    };
    let plan = plan_mission(&mission, &params, inputs, MissionTime::Cruise, &settings).unwrap();
    let leg = &plan.legs[1];
    let model = s.plan_model(&params);
    let r = ReplanSettings::default();
    let mut g = c.benchmark_group("replan");
    g.sample_size(20);
    for case in cases(&model, leg, &settings, &r) {
        let seed = || match case.offset {
            Some(offset) => Seed::Plan {
                samples: &leg.samples,
                offset,
            },
            None => Seed::Fresh,
        };
        let keep_out = KeepOut::default();
        let solve = || replan(&model, &case.state, &case.rejoin, seed(), &r, &keep_out);
        match solve() {
            Ok(p) => eprintln!(
                "{}: used, {} subproblems, {:?}, horizon {:.1} s",
                case.name, p.report.iterations, p.report.status, case.rejoin.at
            ),
            Err(f) => eprintln!("{}: fallback {f:?}", case.name),
        }
        // 30 solves timed one by one: criterion reports the typical wall time, this the median
        // and the slowest, in wall and in CPU time (which the machine's load does not inflate).
        let mut times: Vec<(f64, f64)> = (0..30)
            .map(|_| {
                let (t0, c0) = (Instant::now(), thread_cpu());
                black_box(solve().is_ok());
                (t0.elapsed().as_secs_f64(), thread_cpu() - c0)
            })
            .collect();
        times.sort_by(|a, b| a.1.total_cmp(&b.1));
        let (cpu_med, cpu_max) = (times[15].1, times[29].1);
        times.sort_by(|a, b| a.0.total_cmp(&b.0));
        eprintln!(
            "{}: 30 solves, CPU median {:.1} ms max {:.1} ms; wall median {:.1} ms max {:.1} ms",
            case.name,
            1e3 * cpu_med,
            1e3 * cpu_max,
            1e3 * times[15].0,
            1e3 * times[29].0
        );
        g.bench_function(case.name, |b| {
            b.iter(|| {
                let seed = match case.offset {
                    Some(offset) => Seed::Plan {
                        samples: &leg.samples,
                        offset,
                    },
                    None => Seed::Fresh,
                };
                let out = replan(
                    &model,
                    &case.state,
                    &case.rejoin,
                    seed,
                    &r,
                    &KeepOut::default(),
                );
                black_box(out.is_ok())
            })
        });
    }
    g.finish();
}

/// A planned detour (module docs): from 0.65 m/s at (5, 0) heading north to a pass circle at
/// (68, 0) at the same speed and heading, round a rock of 4 m at (35, 1), on map 1's plant.
fn detour(c: &mut Criterion) {
    use rov_oc::guidance::plan::detour::{plan_detour, route_round};
    use rov_oc::plan::leg::LegGoal;
    use rov_oc::world::Obstacle;
    let s = Scenario::from_file(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/fig5_20_map1.toml"),
    )
    .unwrap();
    let params = s.vehicle_params().unwrap();
    let model = s.plan_model(&params);
    let tol = PlanSettings::default().pass_tolerance;
    let state = LegState::steady(&model, [5.0, 0.0], 0.0, 0.65);
    let goal = LegGoal {
        center: [68.0, 0.0],
        radius: 0.05,
        pass: [68.0, 0.0],
        heading: Some(0.0),
        speed: Some(0.65),
        heading_tolerance: tol.0,
        speed_tolerance: tol.1,
    };
    let rock = [Obstacle::circle([35.0, 1.0], 4.0)];
    let (route, length) = route_round([5.0, 0.0], goal.pass, &rock);
    let time = length / 0.65;
    let solve = || plan_detour(&model, &state, &goal, (time, &route), &rock);
    let (plan, subproblems) = solve();
    match &plan {
        Some(p) => eprintln!(
            "detour: planned, {subproblems} subproblems, {:.1} s, {:.0} J, route {length:.1} m",
            p.time, p.energy
        ),
        None => eprintln!("detour: none clear of the rock ({subproblems} subproblems)"),
    }
    let mut cpu: Vec<f64> = (0..10)
        .map(|_| {
            let c0 = thread_cpu();
            black_box(solve().0.is_some());
            thread_cpu() - c0
        })
        .collect();
    cpu.sort_by(f64::total_cmp);
    eprintln!(
        "detour: 10 solves, CPU median {:.0} ms max {:.0} ms",
        1e3 * cpu[5],
        1e3 * cpu[9]
    );
    let mut g = c.benchmark_group("detour");
    g.sample_size(10);
    g.bench_function("rock 30 m ahead", |b| {
        b.iter(|| black_box(solve().0.is_some()))
    });
    g.finish();
}

criterion_group!(benches, bench, detour);
criterion_main!(benches);
