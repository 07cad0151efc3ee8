//! The genetic algorithm of the OCP (Sec 5.3.1.2) on test functions with known minima, and the
//! settings validation of both OCP stages (the SCP stage is tested on the vehicle problem in
//! tests/ocp.rs and tests/ocp_grid.rs).

use rov_oc::ocp::ga::{self, Crossover, GaSettings};
use rov_oc::ocp::scp::ScpSettings;
use rov_oc::ocp::stage::Stop;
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
    assert_eq!(r.stop, Stop::Stalled);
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
    assert_eq!(r.stop, Stop::IterationLimit);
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
    assert_eq!(r.stop, Stop::TargetCostReached);
    assert!(r.f >= 0.0 && r.f <= 1e-4 && r.x[0] <= 0.0, "{r:?}");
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

    let d = ScpSettings::default();
    assert!(d.validate().is_ok());
    let bad = [
        (
            ScpSettings {
                initial_radius: 0.0,
                ..d.clone()
            },
            "initial_radius",
        ),
        (
            ScpSettings {
                virtual_weight: f64::NAN,
                ..d.clone()
            },
            "virtual_weight",
        ),
        (
            ScpSettings {
                rho_low: 0.9,
                ..d.clone()
            },
            "rho_low",
        ),
        (
            ScpSettings {
                shrink: 1.0,
                ..d.clone()
            },
            "shrink",
        ),
        (
            ScpSettings {
                max_iterations: 0,
                ..d.clone()
            },
            "max_iterations",
        ),
    ];
    for (s, name) in bad {
        let e = s.validate().unwrap_err();
        assert!(e.to_string().contains(name), "{e}");
        assert_eq!(field(e.clone()), name);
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
    let i = ScpSettings::default();
    let back: ScpSettings = serde_json::from_str(&serde_json::to_string(&i).unwrap()).unwrap();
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
    let e = ga::minimize(&obj, &GaSettings::default(), &[vec![0.0]]).unwrap_err();
    assert!(matches!(e, OptError::InvalidProblem(_)), "{e}");
    // Three residuals, two weights.
    let wrong = boxed(2, -1.0, 1.0, vec![1.0, 1.0], |x: &[f64]| {
        Evaluation::new(&[x[0], x[1], 0.0], 0.0)
    });
    let e = ga::minimize(&wrong, &GaSettings::default(), &[]).unwrap_err();
    assert!(e.to_string().contains("3 residuals"), "{e}");
    let inverted = boxed(2, 1.0, -1.0, vec![], |_x: &[f64]| Evaluation::scalar(0.0));
    assert!(ga::minimize(&inverted, &GaSettings::default(), &[]).is_err());
}
