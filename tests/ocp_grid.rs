//! The transcribed OCP on grid cases: optimality checks (mesh convergence, start independence,
//! never above the GA's closed-loop energy) and a timing report.

use rov_oc::db::build::BuildConfig;
use rov_oc::ocp::scp::ScpSettings;
use rov_oc::ocp::solve::{default_ga_settings, solve};
use std::time::Instant;

/// Every grid case: GA + SCP, status, energy, times (`--ignored --nocapture`).
#[test]
#[ignore]
fn report_every_grid_case() {
    let cfg = BuildConfig::thesis();
    let step: usize = std::env::var("ROV_STEP")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    let mut times = Vec::new();
    for i in (0..cfg.grid.len()).step_by(step) {
        let p = cfg.problem(i).unwrap();
        let t0 = Instant::now();
        let s = solve(&p, &default_ga_settings(), &ScpSettings::default()).unwrap();
        let dt = t0.elapsed().as_secs_f64();
        times.push(dt);
        println!(
            "{i:3} {:28} n {:3} {:?} it {:2} qp {:4} E {:8.2} GA {:8.2} err {:.3} m {:+.3} deg {:+.4} ; {:.3} s (GA {:.3})",
            cfg.grid.key_text(&cfg.grid.key_of(i)),
            s.intervals,
            s.scp.status,
            s.scp.iterations,
            s.scp.qp_iterations,
            s.energy,
            s.ga.energy,
            s.error.position,
            s.error.heading_deg,
            s.error.surge,
            dt,
            s.ga_seconds
        );
    }
    times.sort_by(f64::total_cmp);
    println!(
        "median {:.3} s, total {:.1} s",
        times[times.len() / 2],
        times.iter().sum::<f64>()
    );
}

/// One case with the SCP's iteration log (`ROV_CASE=13 ROV_SCP_DEBUG=1`).
#[test]
#[ignore]
fn trace_one_case() {
    let cfg = BuildConfig::thesis();
    let i: usize = std::env::var("ROV_CASE")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(13);
    let p = cfg.problem(i).unwrap();
    let s = solve(&p, &default_ga_settings(), &ScpSettings::default()).unwrap();
    println!(
        "{:?} it {} qp {} E {:.3} err {:?} {:.3} s",
        s.scp.status, s.scp.iterations, s.scp.qp_iterations, s.energy, s.error, s.solve_seconds
    );
}

use rov_oc::ocp::problem::Problem;
use rov_oc::ocp::solve::solve_from;

/// The SCP energy of case `i` on a mesh of `max_interval`, from the GA's seed or a straight line.
fn energy_of(p: &Problem, max_interval: f64, straight: bool) -> (f64, String) {
    let mut p = p.clone();
    p.settings.shooting.max_interval = max_interval;
    p.settings.shooting.max_substep = p.settings.shooting.max_substep.min(max_interval);
    let tr = p.transcription();
    let seed = if straight {
        p.straight_line_seed(&tr)
    } else {
        let ga =
            rov_oc::ocp::ga::minimize(&p, &default_ga_settings(), &p.heuristic_guesses()).unwrap();
        p.closed_loop_seed(&tr, &ga.x)
    };
    let tol = std::env::var("ROV_TOL")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1e-5);
    let (z, r) = solve_from(
        &p,
        seed,
        &ScpSettings {
            tolerance: tol,
            max_iterations: 80,
            ..ScpSettings::default()
        },
    )
    .unwrap();
    let s = rov_oc::ocp::solve::solution_of(
        &p,
        &tr,
        &z.c,
        rov_oc::ocp::solve::evaluate_schedule(&p, &p.heuristic_guesses()[0]),
        r.clone(),
    );
    (
        s.energy,
        format!("{} in {} ({:?})", r.status, r.iterations, s.outcome),
    )
}

/// Mesh convergence and start independence on sample cases (`--ignored --nocapture`;
/// `ROV_CASES=0,13,49` picks them).
#[test]
#[ignore]
fn mesh_and_start_report() {
    let cfg = BuildConfig::thesis();
    let cases: Vec<usize> = std::env::var("ROV_CASES")
        .unwrap_or_else(|_| "13,49,91,112".into())
        .split(',')
        .map(|s| s.parse().unwrap())
        .collect();
    for i in cases {
        let p = cfg.problem(i).unwrap();
        let key = cfg.grid.key_text(&cfg.grid.key_of(i));
        let hs: Vec<f64> = std::env::var("ROV_HS")
            .unwrap_or_else(|_| "2,1,0.5".into())
            .split(",")
            .map(|s| s.parse().unwrap())
            .collect();
        for h in hs {
            let (e, st) = energy_of(&p, h, false);
            let (es, sts) = energy_of(&p, h, true);
            println!("{key:28} h {h:4}: GA seed {e:9.3} J [{st}]  straight {es:9.3} J [{sts}] diff {:+.3} %", 100.0 * (es / e - 1.0));
        }
    }
}
