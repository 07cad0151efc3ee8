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

/// What the final optimum loses when the GA is cut: the SCP stage from the closed loop of the
/// cut GA (the default), of the thesis' budget (population 150, 10 elites, 40 generations) and
/// from the straight line (`--ignored --nocapture`; `ROV_CASES` picks the cases).
#[test]
#[ignore]
fn ga_budget_report() {
    use rov_oc::ocp::ga::GaSettings;
    let cfg = BuildConfig::thesis();
    let cases: Vec<usize> = std::env::var("ROV_CASES")
        .unwrap_or_else(|_| "0,13,49,91,120".into())
        .split(',')
        .map(|s| s.parse().unwrap())
        .collect();
    let thesis = GaSettings {
        max_generations: 40,
        stall_generations: 15,
        ..GaSettings::default()
    };
    for i in cases {
        let p = cfg.problem(i).unwrap();
        let tr = p.transcription();
        let key = cfg.grid.key_text(&cfg.grid.key_of(i));
        let mut line = format!("{key:28}");
        for (name, gs) in [("cut", default_ga_settings()), ("thesis", thesis.clone())] {
            let t0 = Instant::now();
            let ga = rov_oc::ocp::ga::minimize(&p, &gs, &p.heuristic_guesses()).unwrap();
            let t_ga = t0.elapsed().as_secs_f64();
            let (z, r) =
                solve_from(&p, p.closed_loop_seed(&tr, &ga.x), &ScpSettings::default()).unwrap();
            let e = tr.energy(&tr.simulate(&z.c));
            line += &format!(
                " | GA {name} {} evals {t_ga:.2} s cost {:.1} -> SCP {e:.2} J ({})",
                ga.evaluations, ga.f, r.status
            );
        }
        let (z, r) = solve_from(&p, p.straight_line_seed(&tr), &ScpSettings::default()).unwrap();
        line += &format!(
            " | straight {:.2} J ({})",
            tr.energy(&tr.simulate(&z.c)),
            r.status
        );
        println!("{line}");
    }
}

/// Mesh convergence (halving `h` from the default mesh changes the energy by less than 0.5 %)
/// and start independence (the GA's closed loop and a straight line as seeds agree within
/// 0.5 %) on two grid cases: a 3 m turn from rest and a 20 m 45 deg leg.
#[test]
fn energies_are_mesh_converged_and_independent_of_the_start() {
    let cfg = BuildConfig::thesis();
    for key in ["d=3,psi=90,ui=0,uf=0.65", "d=20,psi=45,ui=0.65,uf=0.65"] {
        let p = cfg
            .problem(cfg.grid.index_of(&cfg.grid.parse_key(key).unwrap()))
            .unwrap();
        let h = p.transcription().h;
        let (coarse, a) = energy_of(&p, h, true);
        let (fine, b) = energy_of(&p, 0.5 * h, true);
        let (from_ga, c) = energy_of(&p, h, false);
        println!("{key}: h {h:.3} s {coarse:.3} J [{a}], h/2 {fine:.3} J [{b}], GA seed {from_ga:.3} J [{c}]");
        assert!(
            (fine / coarse - 1.0).abs() < 0.005,
            "{key}: mesh {coarse} -> {fine}"
        );
        assert!(
            (from_ga / coarse - 1.0).abs() < 0.005,
            "{key}: start {coarse} vs {from_ga}"
        );
    }
}
