//! The two generic optimizers of the OCP (Sec 5.3.1): the genetic algorithm (Sec 5.3.1.2) and
//! the interior-point stage (SQP on clarabel, docs/decisions.md, D11), on test functions with known
//! minima.

use rov_oc::ocp::ga::{self, Crossover, GaSettings, GaStop};
use rov_oc::ocp::interior::{self, InteriorSettings, InteriorStatus};
use rov_oc::ocp::{Evaluation, Objective, OptError};

/// A generic test objective: bounds, weights and a closure.
struct Fun<F> {
    lb: Vec<f64>,
    ub: Vec<f64>,
    s: Vec<f64>,
    f: F,
}

impl<F: Fn(&[f64]) -> Evaluation + Sync> Objective for Fun<F> {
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
        (self.f)(x)
    }
}

fn boxed<F>(n: usize, lo: f64, hi: f64, s: Vec<f64>, f: F) -> Fun<F> {
    Fun {
        lb: vec![lo; n],
        ub: vec![hi; n],
        s,
        f,
    }
}

const SHIFT: [f64; 6] = [1.5, -2.0, 0.7, 3.1, -0.4, 2.2];

fn sphere() -> Fun<impl Fn(&[f64]) -> Evaluation + Sync> {
    boxed(6, -5.0, 5.0, vec![], |x: &[f64]| {
        Evaluation::scalar(x.iter().zip(SHIFT).map(|(a, c)| (a - c).powi(2)).sum())
    })
}

/// Shifted Rastrigin on [-5.12, 5.12]^4: global minimum 0 at SHIFT[..4], local minima at every
/// integer offset from it.
fn rastrigin() -> Fun<impl Fn(&[f64]) -> Evaluation + Sync> {
    boxed(4, -5.12, 5.12, vec![], |x: &[f64]| {
        let v: f64 = x
            .iter()
            .zip(SHIFT)
            .map(|(a, c)| {
                let z = a - c;
                z * z - 10.0 * (std::f64::consts::TAU * z).cos() + 10.0
            })
            .sum();
        Evaluation::scalar(v)
    })
}

/// Rosenbrock in residual form r = [10 (x2 - x1^2), 1 - x1], weights 2: f = 100 (x2 - x1^2)^2 +
/// (1 - x1)^2.
fn rosenbrock() -> Fun<impl Fn(&[f64]) -> Evaluation + Sync> {
    boxed(2, -5.0, 5.0, vec![2.0, 2.0], |x: &[f64]| {
        Evaluation::new(&[10.0 * (x[1] - x[0] * x[0]), 1.0 - x[0]], 0.0)
    })
}

fn dist(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(p, q)| (p - q).abs())
        .fold(0.0, f64::max)
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

// ---------------------------------------------------------------- genetic algorithm

#[test]
fn ga_finds_shifted_sphere_minimum() {
    let obj = sphere();
    let r = ga::minimize(&obj, &GaSettings::default(), &[]).unwrap();
    eprintln!(
        "sphere: f {:.3e} after {} generations, {} evaluations, {:?}, |x - c| {:.2e}",
        r.f,
        r.generations,
        r.evaluations,
        r.stop,
        dist(&r.x, &SHIFT)
    );
    assert!(r.f < 1e-4, "f = {}", r.f);
    assert!(dist(&r.x, &SHIFT) < 0.01);
    assert_eq!(r.history.len(), r.generations + 1);
    assert!(r.history.windows(2).all(|w| w[1] <= w[0]), "elitism");
    assert_eq!(r.evaluations, 150 + r.generations * 140);
    assert_eq!(r.f, obj.cost(&r.x), "reported cost is the cost of x");
}

#[test]
fn ga_finds_bounded_rastrigin_global_minimum() {
    let obj = rastrigin();
    let r = ga::minimize(&obj, &GaSettings::default(), &[]).unwrap();
    eprintln!(
        "rastrigin: f {:.3e} after {} generations, {:?}, |x - c| {:.2e}",
        r.f,
        r.generations,
        r.stop,
        dist(&r.x, &SHIFT[..4])
    );
    // The nearest local minimum has f ~ 1: below 1e-3 means the global basin, polished.
    assert!(r.f < 1e-3, "f = {}", r.f);
    assert!(dist(&r.x, &SHIFT[..4]) < 0.005);
}

#[test]
fn ga_is_bit_identical_on_one_and_two_threads() {
    let obj = rastrigin();
    let settings = GaSettings {
        max_generations: 40,
        ..GaSettings::default()
    };
    let run = |k: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(k)
            .build()
            .unwrap()
            .install(|| ga::minimize(&obj, &settings, &[]).unwrap())
    };
    let (a, b) = (run(1), run(2));
    assert_eq!(bits(&a.x), bits(&b.x));
    assert_eq!(bits(&a.history), bits(&b.history));
    assert_eq!(a.f.to_bits(), b.f.to_bits());
    assert_eq!(
        (a.generations, a.evaluations),
        (b.generations, b.evaluations)
    );
}

#[test]
fn ga_same_seed_same_result_different_seed_different_trajectory() {
    let obj = rastrigin();
    let s1 = GaSettings {
        max_generations: 30,
        ..GaSettings::default()
    };
    let s2 = GaSettings {
        seed: 7,
        ..s1.clone()
    };
    let a = ga::minimize(&obj, &s1, &[]).unwrap();
    let b = ga::minimize(&obj, &s1, &[]).unwrap();
    let c = ga::minimize(&obj, &s2, &[]).unwrap();
    assert_eq!(bits(&a.history), bits(&b.history));
    assert_eq!(bits(&a.x), bits(&b.x));
    assert_ne!(bits(&a.history), bits(&c.history));
    assert_ne!(bits(&a.x), bits(&c.x));
    // The other crossover operator: another trajectory, also reproducible, also descending.
    let s3 = GaSettings {
        crossover: Crossover::Scattered,
        ..s1.clone()
    };
    let d = ga::minimize(&obj, &s3, &[]).unwrap();
    assert_eq!(bits(&d.x), bits(&ga::minimize(&obj, &s3, &[]).unwrap().x));
    assert_ne!(bits(&a.history), bits(&d.history));
    assert!(d.f < 0.5 * d.history[0], "{:?}", d.history);
}

#[test]
fn ga_uses_seed_rows_and_stops_on_stall() {
    let obj = sphere();
    let settings = GaSettings {
        stall_generations: 5,
        ..GaSettings::default()
    };
    // The exact minimum as a seed: elitism keeps it, nothing beats f = 0, so it stalls.
    let r = ga::minimize(&obj, &settings, &[SHIFT.to_vec()]).unwrap();
    assert_eq!(r.history[0], 0.0);
    assert_eq!(r.f, 0.0);
    assert_eq!(r.x, SHIFT.to_vec());
    assert_eq!(r.stop, GaStop::Stall);
    assert_eq!(r.generations, 5);
    // Seeds outside the box are clamped onto it.
    let far = vec![100.0; 6];
    let r = ga::minimize(
        &obj,
        &GaSettings {
            max_generations: 1,
            ..settings
        },
        &[far],
    )
    .unwrap();
    assert_eq!(r.stop, GaStop::MaxGenerations);
    assert!(r.x.iter().all(|v| (-5.0..=5.0).contains(v)));
}

#[test]
fn ga_fitness_limit_and_nan_costs() {
    // NaN where x0 > 1, -inf where 0 < x0 <= 1: those individuals rank last (as +inf), the
    // run still finds the minimum at x0 = -1.
    let obj = boxed(2, -2.0, 2.0, vec![], |x: &[f64]| {
        if x[0] > 1.0 {
            Evaluation::scalar(f64::NAN)
        } else if x[0] > 0.0 {
            Evaluation::scalar(f64::NEG_INFINITY)
        } else {
            Evaluation::scalar((x[0] + 1.0).powi(2) + x[1] * x[1])
        }
    });
    let settings = GaSettings {
        fitness_limit: Some(1e-4),
        ..GaSettings::default()
    };
    let r = ga::minimize(&obj, &settings, &[]).unwrap();
    assert_eq!(r.stop, GaStop::FitnessLimit);
    assert!(r.f >= 0.0 && r.f <= 1e-4 && r.x[0] <= 0.0, "{r:?}");
}

// ---------------------------------------------------------------- interior-point stage

#[test]
fn sqp_converges_on_rosenbrock_from_a_bad_start() {
    let obj = rosenbrock();
    for x0 in [[-1.2, 1.0], [-4.0, -4.0], [4.5, -3.0]] {
        let r = interior::minimize(&obj, &x0, &InteriorSettings::default()).unwrap();
        eprintln!(
            "rosenbrock from {x0:?}: {} after {} iterations ({} accepted), {} evaluations, \
             f {:.2e}, |x - 1| {:.2e}",
            r.status,
            r.iterations,
            r.accepted,
            r.evaluations,
            r.f,
            dist(&r.x, &[1.0, 1.0])
        );
        assert!(r.status.is_converged(), "{}", r.status);
        assert!(dist(&r.x, &[1.0, 1.0]) < 1e-6, "x = {:?}", r.x);
        assert!(r.f < 1e-12);
        assert!(r.history.windows(2).all(|w| w[1] < w[0]));
        assert_eq!(r.history.len(), r.accepted + 1);
        assert!(r.iterations < 100);
    }
}

#[test]
fn sqp_converges_on_20d_rosenbrock() {
    // Extended Rosenbrock: r_2i = 10 (x_2i+1 - x_2i^2), r_2i+1 = 1 - x_2i (20 residuals, the
    // heap path of Evaluation), from [-1.2, 1, -1.2, 1, ...].
    let obj = boxed(20, -5.0, 5.0, vec![2.0; 20], |x: &[f64]| {
        let r: Vec<f64> = (0..10)
            .flat_map(|i| [10.0 * (x[2 * i + 1] - x[2 * i] * x[2 * i]), 1.0 - x[2 * i]])
            .collect();
        Evaluation::new(&r, 0.0)
    });
    let x0: Vec<f64> = (0..20)
        .map(|i| if i % 2 == 0 { -1.2 } else { 1.0 })
        .collect();
    let r = interior::minimize(&obj, &x0, &InteriorSettings::default()).unwrap();
    eprintln!(
        "rosenbrock 20-D: {} after {} iterations ({} accepted), {} evaluations, f {:.2e}, \
         |x - 1| {:.2e}",
        r.status,
        r.iterations,
        r.accepted,
        r.evaluations,
        r.f,
        dist(&r.x, &[1.0; 20])
    );
    assert!(r.status.is_converged(), "{}", r.status);
    assert!(dist(&r.x, &[1.0; 20]) < 1e-6);
}

/// The vehicle OCP's shape: N = 40 variables, 4 residuals (rank-4 Gauss-Newton term), a smooth
/// convex energy `lambda * sum (x_i^2 + 0.01)^0.75` that carries the rest of the curvature.
fn vehicle_like() -> Fun<impl Fn(&[f64]) -> Evaluation + Sync> {
    boxed(40, -1.0, 1.5, vec![10.0, 10.0, 1.0, 1.0], |x: &[f64]| {
        let mut r = [-3.0, 2.0, -1.0, 0.5];
        for (i, v) in x.iter().enumerate() {
            let t = i as f64;
            r[0] += 0.2 * v;
            r[1] += 0.1 * (0.3 * t).sin() * v;
            r[2] += 0.05 * (t / 40.0) * v;
            r[3] += if i % 2 == 0 { 0.1 } else { -0.1 } * v;
        }
        let e: f64 = 0.05 * x.iter().map(|v| (v * v + 0.01).powf(0.75)).sum::<f64>();
        Evaluation::new(&r, e)
    })
}

#[test]
fn sqp_converges_on_low_rank_residuals_plus_energy() {
    // Convex: the minimum is unique, so two different starts must meet.
    let obj = vehicle_like();
    let a = interior::minimize(&obj, &[0.0; 40], &InteriorSettings::default()).unwrap();
    let b = interior::minimize(&obj, &[1.2; 40], &InteriorSettings::default()).unwrap();
    for r in [&a, &b] {
        eprintln!(
            "vehicle-like N=40: {:.8} -> {:.10} ({}, {} iterations, {} accepted, {} evaluations)",
            r.start_cost, r.f, r.status, r.iterations, r.accepted, r.evaluations
        );
        assert!(r.status.is_converged(), "{}", r.status);
    }
    assert!((a.f - b.f).abs() < 1e-9 * a.f, "{} vs {}", a.f, b.f);
    assert!(dist(&a.x, &b.x) < 1e-4, "{}", dist(&a.x, &b.x));
}

#[test]
fn sqp_stops_on_active_bounds_with_kkt_signs() {
    // 0.5 |x - c|^2 with c = [2, -3, 0.5] outside the box [-1, 1]^3: the solution is
    // [1, -1, 0.5], with gradient x - c = [-1, 2, 0].
    let c = [2.0, -3.0, 0.5];
    let obj = boxed(3, -1.0, 1.0, vec![1.0; 3], move |x: &[f64]| {
        Evaluation::new(&[x[0] - c[0], x[1] - c[1], x[2] - c[2]], 0.0)
    });
    let r = interior::minimize(&obj, &[0.0, 0.0, 0.0], &InteriorSettings::default()).unwrap();
    eprintln!(
        "bounded quadratic: {} after {} iterations, {} evaluations, x {:?}",
        r.status, r.iterations, r.evaluations, r.x
    );
    assert!(r.status.is_converged(), "{}", r.status);
    assert_eq!(r.x[0], 1.0, "on the upper bound exactly");
    assert_eq!(r.x[1], -1.0, "on the lower bound exactly");
    assert!((r.x[2] - 0.5).abs() < 1e-7);
    // KKT: at an upper bound the gradient is <= 0, at a lower bound >= 0, else 0.
    let h = 1e-6;
    let g = |i: usize| {
        let mut a = r.x.clone();
        a[i] -= h;
        (obj.cost(&r.x) - obj.cost(&a)) / h
    };
    assert!(g(0) < -0.9, "d f / d x0 = {}", g(0));
    assert!(g(1) > 1.9, "d f / d x1 = {}", g(1));
    assert!((r.x[2] - c[2]).abs() < 1e-7);
    assert!((r.f - 0.5 * (1.0 + 4.0)).abs() < 1e-12);
}

/// A nonsmooth objective: |x|^1.5 and |x| terms (a kink at 0) plus residuals.
fn nonsmooth() -> Fun<impl Fn(&[f64]) -> Evaluation + Sync> {
    boxed(4, -2.0, 2.0, vec![3.0, 1.0], |x: &[f64]| {
        let e: f64 = x
            .iter()
            .enumerate()
            .map(|(i, v)| (v - 0.3 * i as f64).abs().powf(1.5) + 0.5 * v.abs())
            .sum();
        Evaluation::new(&[x[0] + x[1] - 1.0, x[2] * x[3] - 0.5], e)
    })
}

#[test]
fn sqp_never_returns_a_cost_above_the_start() {
    let obj = nonsmooth();
    let starts = [
        [0.0, 0.0, 0.0, 0.0],
        [1.9, -1.9, 1.0, -0.5],
        [-2.0, 2.0, -2.0, 2.0],
        [0.3, 0.7, 0.9, 0.55],
    ];
    for x0 in starts {
        let f0 = obj.cost(&x0);
        for settings in [
            InteriorSettings::default(),
            InteriorSettings {
                max_iterations: 2,
                ..InteriorSettings::default()
            },
            InteriorSettings {
                max_evaluations: 12,
                ..InteriorSettings::default()
            },
        ] {
            let r = interior::minimize(&obj, &x0, &settings).unwrap();
            assert_eq!(r.start_cost.to_bits(), f0.to_bits());
            assert!(r.f <= f0, "from {x0:?}: {} > {f0} ({})", r.f, r.status);
            assert_eq!(r.f, obj.cost(&r.x), "reported cost is the cost of x");
            assert!(r.evaluations <= settings.max_evaluations);
            assert!(r.history.windows(2).all(|w| w[1] < w[0]));
        }
        let r = interior::minimize(&obj, &x0, &InteriorSettings::default()).unwrap();
        eprintln!(
            "nonsmooth from {x0:?}: {f0:.4} -> {:.6} ({}, {} iterations, {} evaluations)",
            r.f, r.status, r.iterations, r.evaluations
        );
        assert!(r.f < f0 - 0.05, "it improves: {f0} -> {}", r.f);
    }
    // Already at the minimum of a kinked function: returns it unchanged.
    let kink = boxed(3, -1.0, 1.0, vec![], |x: &[f64]| {
        Evaluation::scalar(x.iter().map(|v| v.abs()).sum())
    });
    let r = interior::minimize(&kink, &[0.0; 3], &InteriorSettings::default()).unwrap();
    assert_eq!(r.f, 0.0);
    assert_eq!(r.x, vec![0.0; 3]);
}

#[test]
fn sqp_budget_limits_are_reported() {
    let obj = rosenbrock();
    let x0 = [-1.2, 1.0];
    let s = InteriorSettings {
        max_iterations: 3,
        ..InteriorSettings::default()
    };
    let r = interior::minimize(&obj, &x0, &s).unwrap();
    assert_eq!(r.status, InteriorStatus::IterationLimit);
    assert_eq!(r.iterations, 3);
    let s = InteriorSettings {
        max_evaluations: 30,
        ..InteriorSettings::default()
    };
    let r = interior::minimize(&obj, &x0, &s).unwrap();
    assert_eq!(r.status, InteriorStatus::EvaluationLimit);
    assert!(r.evaluations <= 30);
    assert!(r.f < obj.cost(&x0));
}

#[test]
fn sqp_nan_objective_fails_without_panic() {
    // NaN everywhere: fails at the start point.
    let obj = boxed(2, -1.0, 1.0, vec![1.0], |_x: &[f64]| {
        Evaluation::new(&[f64::NAN], 0.0)
    });
    let r = interior::minimize(&obj, &[0.0, 0.0], &InteriorSettings::default()).unwrap();
    match &r.status {
        InteriorStatus::Failed {
            message,
            clarabel_status: None,
        } => assert!(message.contains("not finite"), "{message}"),
        other => panic!("expected Failed, got {other:?}"),
    }
    assert_eq!(r.iterations, 0);
    // NaN in the gradient stencil (x0 > 0.5 is NaN, start 1e-9 below): fails with a message
    // and returns the start point.
    let obj = boxed(2, -1.0, 1.0, vec![], |x: &[f64]| {
        Evaluation::scalar(if x[0] > 0.5 {
            f64::NAN
        } else {
            x[0] * x[0] + x[1] * x[1]
        })
    });
    let x0 = [0.5 - 1e-9, 0.3];
    let r = interior::minimize(&obj, &x0, &InteriorSettings::default()).unwrap();
    assert!(
        matches!(&r.status, InteriorStatus::Failed { message, .. } if message.contains("stencil")),
        "{:?}",
        r.status
    );
    assert_eq!(r.x, x0.to_vec());
    // NaN only at trial points beyond x0 > 0.2 (minimum at 0.4 is in the NaN region): trials
    // there are rejected, the run ends below the start cost at a finite point.
    let obj = boxed(1, -1.0, 1.0, vec![], |x: &[f64]| {
        Evaluation::scalar(if x[0] > 0.2 {
            f64::NAN
        } else {
            (x[0] - 0.4).powi(2)
        })
    });
    let r = interior::minimize(&obj, &[-0.9], &InteriorSettings::default()).unwrap();
    eprintln!("NaN region: {} at x {:?}, f {}", r.status, r.x, r.f);
    assert!(r.f.is_finite() && r.f < obj.cost(&[-0.9]));
    assert!(r.x[0] <= 0.2);
}

#[test]
fn sqp_failed_qp_reports_clarabel_status() {
    // One clarabel iteration cannot solve the QP: the run stops with clarabel's status, at x0.
    let obj = rosenbrock();
    let s = InteriorSettings {
        qp_max_iterations: 1,
        ..InteriorSettings::default()
    };
    let r = interior::minimize(&obj, &[-1.2, 1.0], &s).unwrap();
    match &r.status {
        InteriorStatus::Failed {
            clarabel_status: Some(st),
            ..
        } => assert_eq!(st, "MaxIterations"),
        other => panic!("expected a failed QP, got {other:?}"),
    }
    assert!(r.f <= obj.cost(&[-1.2, 1.0]));
}

#[test]
fn ga_then_sqp_never_raises_the_cost() {
    let obj = nonsmooth();
    let g = ga::minimize(
        &obj,
        &GaSettings {
            max_generations: 20,
            ..GaSettings::default()
        },
        &[],
    )
    .unwrap();
    let r = interior::minimize(&obj, &g.x, &InteriorSettings::default()).unwrap();
    eprintln!(
        "GA {:.6} ({} evals) -> SQP {:.6} ({}, {} evals)",
        g.f, g.evaluations, r.f, r.status, r.evaluations
    );
    assert_eq!(r.start_cost, g.f);
    assert!(r.f <= g.f);
}

#[test]
fn fixed_variables_stay_fixed() {
    let obj = Fun {
        lb: vec![-2.0, 0.5],
        ub: vec![2.0, 0.5],
        s: vec![2.0, 2.0],
        f: |x: &[f64]| Evaluation::new(&[10.0 * (x[1] - x[0] * x[0]), 1.0 - x[0]], 0.0),
    };
    // 100 (0.5 - x^2)^2 + (1 - x)^2 has its global minimum just above sqrt(0.5) and a local
    // one just below -sqrt(0.5); from x = 0.2 the descent goes to the global one.
    let r = interior::minimize(&obj, &[0.2, 0.5], &InteriorSettings::default()).unwrap();
    assert!(r.status.is_converged(), "{}", r.status);
    assert_eq!(r.x[1], 0.5);
    let x = r.x[0];
    let df = -400.0 * x * (0.5 - x * x) - 2.0 * (1.0 - x);
    assert!(x > 0.70 && x < 0.75 && df.abs() < 1e-6, "x {x}, f' {df}");
    let g = ga::minimize(&obj, &GaSettings::default(), &[]).unwrap();
    assert_eq!(g.x[1], 0.5);
}

// ---------------------------------------------------------------- settings and problems

fn field(e: OptError) -> &'static str {
    match e {
        OptError::InvalidSetting { field, .. } => field,
        other => panic!("expected InvalidSetting, got {other}"),
    }
}

#[test]
fn settings_validation_names_the_field() {
    let d = GaSettings::default();
    assert!(d.validate().is_ok());
    let bad = [
        (
            GaSettings {
                elite_count: 150,
                ..d.clone()
            },
            "elite_count",
        ),
        (
            GaSettings {
                population_size: 1,
                ..d.clone()
            },
            "population_size",
        ),
        (
            GaSettings {
                crossover_fraction: 1.2,
                ..d.clone()
            },
            "crossover_fraction",
        ),
        (
            GaSettings {
                mutation_rate: -0.1,
                ..d.clone()
            },
            "mutation_rate",
        ),
        (
            GaSettings {
                mutation_rate: f64::NAN,
                ..d.clone()
            },
            "mutation_rate",
        ),
        (
            GaSettings {
                mutation_scale: 0.0,
                ..d.clone()
            },
            "mutation_scale",
        ),
        (
            GaSettings {
                tournament_size: 1,
                ..d.clone()
            },
            "tournament_size",
        ),
        (
            GaSettings {
                stall_generations: 0,
                ..d.clone()
            },
            "stall_generations",
        ),
        (
            GaSettings {
                crossover: Crossover::Intermediate { ratio: 0.0 },
                ..d.clone()
            },
            "crossover",
        ),
        (
            GaSettings {
                max_generations: 0,
                ..d.clone()
            },
            "max_generations",
        ),
    ];
    for (s, name) in bad {
        let e = s.validate().unwrap_err();
        assert!(e.to_string().contains(name), "{e}");
        assert_eq!(field(e.clone()), name);
        // The optimizer refuses them too, before evaluating anything.
        assert_eq!(ga::minimize(&sphere(), &s, &[]).unwrap_err(), e);
    }

    let d = InteriorSettings::default();
    assert!(d.validate().is_ok());
    let bad = [
        (
            InteriorSettings {
                initial_radius: 2.0,
                ..d.clone()
            },
            "initial_radius",
        ),
        (
            InteriorSettings {
                fd_step: 0.0,
                ..d.clone()
            },
            "fd_step",
        ),
        (
            InteriorSettings {
                x_tol: -1.0,
                ..d.clone()
            },
            "x_tol",
        ),
        (
            InteriorSettings {
                f_tol: f64::NAN,
                ..d.clone()
            },
            "f_tol",
        ),
        (
            InteriorSettings {
                accept_ratio: 0.5,
                ..d.clone()
            },
            "accept_ratio",
        ),
        (
            InteriorSettings {
                max_evaluations: 0,
                ..d.clone()
            },
            "max_evaluations",
        ),
    ];
    for (s, name) in bad {
        let e = s.validate().unwrap_err();
        assert!(e.to_string().contains(name), "{e}");
        assert_eq!(field(e.clone()), name);
        assert_eq!(
            interior::minimize(&rosenbrock(), &[0.0, 0.0], &s).unwrap_err(),
            e
        );
    }
}

#[test]
fn settings_serde_round_trip_and_defaults() {
    let g = GaSettings {
        seed: 42,
        fitness_limit: Some(1.0),
        ..GaSettings::default()
    };
    let back: GaSettings = serde_json::from_str(&serde_json::to_string(&g).unwrap()).unwrap();
    assert_eq!(back, g);
    let partial: GaSettings = serde_json::from_str(r#"{"population_size": 60}"#).unwrap();
    assert_eq!(partial.population_size, 60);
    assert_eq!(partial.elite_count, 10);
    assert!(serde_json::from_str::<GaSettings>(r#"{"populaton_size": 60}"#).is_err());
    let i = InteriorSettings::default();
    let back: InteriorSettings = serde_json::from_str(&serde_json::to_string(&i).unwrap()).unwrap();
    assert_eq!(back, i);
    let d = GaSettings::default();
    assert_eq!(
        (
            d.population_size,
            d.elite_count,
            d.crossover_fraction,
            d.mutation_rate
        ),
        (150, 10, 0.65, 0.7),
        "Sec 5.3.1.2"
    );
    assert_eq!(d.crossover_count(), 91);
}

#[test]
fn ill_posed_problems_are_errors() {
    let obj = rosenbrock();
    let s = InteriorSettings::default();
    let e = interior::minimize(&obj, &[6.0, 0.0], &s).unwrap_err();
    assert!(matches!(e, OptError::InvalidProblem(_)), "{e}");
    assert!(interior::minimize(&obj, &[0.0], &s).is_err());
    assert!(interior::minimize(&obj, &[f64::NAN, 0.0], &s).is_err());
    assert!(ga::minimize(&obj, &GaSettings::default(), &[vec![0.0]]).is_err());
    // Three residuals, two weights.
    let wrong = boxed(2, -1.0, 1.0, vec![1.0, 1.0], |x: &[f64]| {
        Evaluation::new(&[x[0], x[1], 0.0], 0.0)
    });
    let e = interior::minimize(&wrong, &[0.0, 0.0], &s).unwrap_err();
    assert!(e.to_string().contains("3 residuals"), "{e}");
    assert!(ga::minimize(&wrong, &GaSettings::default(), &[]).is_err());
    let inverted = boxed(2, 1.0, -1.0, vec![], |_x: &[f64]| Evaluation::scalar(0.0));
    assert!(ga::minimize(&inverted, &GaSettings::default(), &[]).is_err());
}
