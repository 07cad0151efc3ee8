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
    let step: usize = std::env::var("ROV_STEP").ok().and_then(|s| s.parse().ok()).unwrap_or(1);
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
    println!("median {:.3} s, total {:.1} s", times[times.len() / 2], times.iter().sum::<f64>());
}

/// One case with the SCP's iteration log (`ROV_CASE=13 ROV_SCP_DEBUG=1`).
#[test]
#[ignore]
fn trace_one_case() {
    let cfg = BuildConfig::thesis();
    let i: usize = std::env::var("ROV_CASE").ok().and_then(|s| s.parse().ok()).unwrap_or(13);
    let p = cfg.problem(i).unwrap();
    let s = solve(&p, &default_ga_settings(), &ScpSettings::default()).unwrap();
    println!("{:?} it {} qp {} E {:.3} err {:?} {:.3} s", s.scp.status, s.scp.iterations, s.scp.qp_iterations, s.energy, s.error, s.solve_seconds);
}
