//! The genetic algorithm of Sec 5.3.1.2, as MATLAB's `ga` runs it on a bound-constrained problem.
//!
//! One generation (Fig 5.11, steps 4-7):
//!
//! - **Elites**: the `elite_count` best individuals pass unchanged (thesis: 10). Their costs are
//!   carried over, not re-evaluated (the objective is deterministic).
//! - **Crossover children**: `round(crossover_fraction * (population_size - elite_count))` of them
//!   (thesis: 0.65, so 91 of 140). Two parents are chosen by tournament; each gene is a random
//!   point between the parents' genes (MATLAB's `crossoverintermediate`, the default here) or
//!   one parent's gene (MATLAB's `crossoverscattered`); both keep children inside the box.
//! - **Mutation children**: the rest (49 of 140). One parent is chosen by tournament; each of its
//!   genes is perturbed with probability `mutation_rate` (thesis: 0.7) by a Gaussian step of
//!   standard deviation `sigma_i = mutation_scale * (ub_i - lb_i) * (1 - mutation_shrink * k / K)`
//!   at generation `k` of at most `K` (MATLAB's `mutationgaussian` scale/shrink schedule) and
//!   clamped to the box.
//! - **Selection**: tournaments of `tournament_size` individuals drawn uniformly with
//!   replacement; the lowest cost wins (ties: the lower index). The default size is 4, MATLAB's
//!   `selectiontournament` default; the thesis says only "tournament". A tournament on raw costs
//!   is the same as one on MATLAB's rank scaling, since only the order matters.
//!
//! Stopping (Sec 5.3.1.2, step 3): the best cost reaches `fitness_limit` (if set); or the best
//! cost improved on average by no more than `function_tolerance * |best|` per generation over the
//! last `stall_generations` generations (MATLAB's "average relative change"); or `max_generations` generations were produced.
//!
//! **Determinism.** Every random draw comes from one `ChaCha8Rng` seeded with `seed`, on the
//! calling thread, in a fixed order (initial population, then per generation: crossover parents
//! and genes, then mutation parents and steps). Only the cost evaluations run in parallel
//! (rayon), and `par_chunks(..).map(..).collect()` keeps their order, so the result is bit for bit
//! the same for any number of threads. A non-finite cost (NaN or infinite) ranks as `+inf`.

use super::{bad_setting, check_problem, residual_count_error, Evaluation, Objective, OptError};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Settings of the genetic algorithm. Serializable (it is stored in the database header);
/// check with [`GaSettings::validate`]. Missing fields deserialize to their defaults.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GaSettings {
    /// Individuals per generation. Default 150 (Sec 5.3.1.2).
    pub population_size: usize,
    /// Individuals copied unchanged into the next generation. Default 10 (Sec 5.3.1.2).
    pub elite_count: usize,
    /// Fraction of the non-elite children made by crossover, in [0, 1]. Default 0.65
    /// (Sec 5.3.1.2).
    pub crossover_fraction: f64,
    /// Probability, per gene of a mutation child, that the gene is perturbed, in [0, 1].
    /// Default 0.7 (Sec 5.3.1.2).
    pub mutation_rate: f64,
    /// Standard deviation of a mutation step at generation 0, as a fraction of the box width,
    /// positive. Default 0.1: not in the thesis (MATLAB's default is 1 over the initial range).
    /// Chosen with `crossover` on a shifted 4-D Rastrigin and a shifted 20-D sphere, 4 seeds
    /// each, other settings at their defaults. Worst best-cost of the four runs (Rastrigin /
    /// 20-D sphere), intermediate crossover: scale 1: 1.1 / 8.3; 0.5: 1.0 / 5.7; 0.25:
    /// 0.028 / 0.040; 0.1: 0.0016 / 0.0056; 0.05: 2.0 (a local minimum) / 0.0016.
    pub mutation_scale: f64,
    /// How much of the mutation step is gone by `max_generations`, in [0, 1] (1: the step
    /// shrinks linearly to zero, MATLAB's default). Default 1.
    pub mutation_shrink: f64,
    /// Individuals per tournament, >= 2. Default 4 (MATLAB's `selectiontournament` default;
    /// the thesis says "tournament" without a size).
    pub tournament_size: usize,
    /// Maximum number of generations after the initial one, >= 1. Default 200: not in the
    /// thesis (MATLAB's default is 100 x the number of variables, i.e. 2000-4000 here, far too
    /// many for 135 database cases on two cores); with the stall rule most runs stop earlier,
    /// and the SCP stage finds the optimum.
    pub max_generations: usize,
    /// Generations over which the best cost must improve, >= 1. Default 50 (MATLAB's default
    /// `MaxStallGenerations`).
    pub stall_generations: usize,
    /// Average improvement of the best cost per generation over the last `stall_generations`,
    /// relative to `|best|`, at or below which the run counts as stalled, >= 0. Default 1e-6
    /// (MATLAB's default `FunctionTolerance`).
    pub function_tolerance: f64,
    /// Stop as soon as the best cost is at or below this value (Sec 5.3.1.2: "value of the
    /// function"). Default none.
    pub fitness_limit: Option<f64>,
    /// Seed of the ChaCha8 generator. Default 0x005E_ED0C.
    pub seed: u64,
    /// How crossover children combine their two parents. Default
    /// `Intermediate { ratio: 1.0 }`, not MATLAB's default `Scattered`: scattered crossover
    /// only recombines existing gene values, and in the runs described at `mutation_scale`
    /// (scale 0.1) it left one 20-D sphere run stalled at 0.61 where intermediate crossover
    /// reached at most 0.0056. The thesis does not say which operator it used.
    pub crossover: Crossover,
}

/// The crossover operator (MATLAB's `CrossoverFcn`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Crossover {
    /// Each gene from one parent or the other with probability 1/2 (`crossoverscattered`,
    /// MATLAB's default for bound-constrained problems). Creates no new gene values.
    Scattered,
    /// Each gene `p1 + u * ratio * (p2 - p1)` with `u` uniform in [0, 1]
    /// (`crossoverintermediate`); `ratio` in (0, 1] keeps children inside the box.
    Intermediate {
        /// The `ratio` of `crossoverintermediate`, in (0, 1].
        ratio: f64,
    },
}

impl Default for GaSettings {
    fn default() -> Self {
        Self {
            population_size: 150,
            elite_count: 10,
            crossover_fraction: 0.65,
            mutation_rate: 0.7,
            mutation_scale: 0.1,
            mutation_shrink: 1.0,
            tournament_size: 4,
            max_generations: 200,
            stall_generations: 50,
            function_tolerance: 1e-6,
            fitness_limit: None,
            seed: 0x005E_ED0C,
            crossover: Crossover::Intermediate { ratio: 1.0 },
        }
    }
}

impl GaSettings {
    /// Checks every field's range; the error names the first offending field.
    pub fn validate(&self) -> Result<(), OptError> {
        if self.population_size < 2 {
            return Err(bad_setting("population_size", "must be at least 2"));
        }
        if self.elite_count >= self.population_size {
            return Err(bad_setting(
                "elite_count",
                format!(
                    "{} elites leave no children in a population of {}",
                    self.elite_count, self.population_size
                ),
            ));
        }
        unit_interval("crossover_fraction", self.crossover_fraction)?;
        unit_interval("mutation_rate", self.mutation_rate)?;
        if !(self.mutation_scale.is_finite() && self.mutation_scale > 0.0) {
            return Err(bad_setting(
                "mutation_scale",
                format!("must be finite and > 0, got {}", self.mutation_scale),
            ));
        }
        unit_interval("mutation_shrink", self.mutation_shrink)?;
        if let Crossover::Intermediate { ratio } = self.crossover {
            if !(ratio > 0.0 && ratio <= 1.0) {
                return Err(bad_setting(
                    "crossover",
                    format!("intermediate ratio must be in (0, 1], got {ratio}"),
                ));
            }
        }
        if self.tournament_size < 2 || self.tournament_size > self.population_size {
            return Err(bad_setting(
                "tournament_size",
                format!(
                    "must be in [2, population_size = {}], got {}",
                    self.population_size, self.tournament_size
                ),
            ));
        }
        if self.max_generations == 0 {
            return Err(bad_setting("max_generations", "must be at least 1"));
        }
        if self.stall_generations == 0 {
            return Err(bad_setting("stall_generations", "must be at least 1"));
        }
        if !(self.function_tolerance.is_finite() && self.function_tolerance >= 0.0) {
            return Err(bad_setting(
                "function_tolerance",
                format!("must be finite and >= 0, got {}", self.function_tolerance),
            ));
        }
        if let Some(l) = self.fitness_limit {
            if l.is_nan() {
                return Err(bad_setting("fitness_limit", "must not be NaN"));
            }
        }
        Ok(())
    }

    /// Number of crossover children per generation.
    pub fn crossover_count(&self) -> usize {
        let free = self.population_size - self.elite_count;
        ((self.crossover_fraction * free as f64).round() as usize).min(free)
    }
}

fn unit_interval(field: &'static str, v: f64) -> Result<(), OptError> {
    if (0.0..=1.0).contains(&v) {
        Ok(())
    } else {
        Err(bad_setting(field, format!("must be in [0, 1], got {v}")))
    }
}

/// Why the genetic algorithm stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum GaStop {
    /// `max_generations` generations were produced.
    MaxGenerations,
    /// The best cost did not improve enough over `stall_generations` generations.
    Stall,
    /// The best cost reached `fitness_limit`.
    FitnessLimit,
}

/// The outcome of [`minimize`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GaResult {
    /// The best individual found.
    pub x: Vec<f64>,
    /// Its cost (`+inf` if every cost was non-finite).
    pub f: f64,
    /// Generations produced after the initial population.
    pub generations: usize,
    /// Objective evaluations.
    pub evaluations: usize,
    /// Why the run stopped.
    pub stop: GaStop,
    /// Best cost of each generation, the initial population first (`generations + 1` entries,
    /// non-increasing thanks to the elites).
    pub history: Vec<f64>,
}

/// Runs the genetic algorithm on `obj`.
///
/// `seeds` are rows of the initial population supplied by the caller (e.g. a heuristic guess);
/// each must have `obj.dim()` finite entries and is clamped to the box; at most
/// `population_size` of them. The rest of the initial population is uniform in the box.
///
/// Errors: invalid settings, an ill-posed problem (see [`Objective`]), bad seeds, or an
/// evaluation whose residual count differs from the number of weights.
pub fn minimize<O: Objective + ?Sized>(
    obj: &O,
    settings: &GaSettings,
    seeds: &[Vec<f64>],
) -> Result<GaResult, OptError> {
    settings.validate()?;
    check_problem(obj)?;
    let n = obj.dim();
    let (lb, ub) = obj.bounds();
    let pop_size = settings.population_size;
    if seeds.len() > pop_size {
        return Err(OptError::InvalidProblem(format!(
            "{} seeds for a population of {pop_size}",
            seeds.len()
        )));
    }
    for (k, s) in seeds.iter().enumerate() {
        if s.len() != n || s.iter().any(|v| !v.is_finite()) {
            return Err(OptError::InvalidProblem(format!(
                "seed {k} must have {n} finite entries"
            )));
        }
    }
    let width: Vec<f64> = lb.iter().zip(ub).map(|(l, u)| u - l).collect();
    let mut rng = ChaCha8Rng::seed_from_u64(settings.seed);

    // Initial population (Fig 5.11, step 1), row-major.
    let mut pop = Vec::with_capacity(pop_size * n);
    for s in seeds {
        pop.extend(s.iter().enumerate().map(|(i, v)| v.clamp(lb[i], ub[i])));
    }
    for _ in seeds.len()..pop_size {
        for i in 0..n {
            let u: f64 = rng.random();
            pop.push((lb[i] + u * width[i]).min(ub[i]));
        }
    }
    let mut costs = evaluate_rows(obj, &pop, n)?;
    let mut evaluations = pop_size;

    let n_elite = settings.elite_count;
    let n_cross = settings.crossover_count();
    let n_mut = pop_size - n_elite - n_cross;
    let mut order: Vec<usize> = (0..pop_size).collect();
    let mut history = Vec::new();
    let mut next = Vec::with_capacity(pop_size * n);
    let mut children = Vec::with_capacity((pop_size - n_elite) * n);
    let mut normal = Normal::default();
    let mut generation = 0;

    loop {
        // Rank (ties by index: the sort is stable).
        order.sort_by(|&a, &b| costs[a].total_cmp(&costs[b]));
        let best = costs[order[0]];
        history.push(best);

        let stop = if settings.fitness_limit.is_some_and(|l| best <= l) {
            Some(GaStop::FitnessLimit)
        } else if generation >= settings.stall_generations
            && (history[generation - settings.stall_generations] - best)
                / settings.stall_generations as f64
                <= settings.function_tolerance * best.abs()
        {
            Some(GaStop::Stall)
        } else if generation >= settings.max_generations {
            Some(GaStop::MaxGenerations)
        } else {
            None
        };
        if let Some(stop) = stop {
            let b = order[0];
            return Ok(GaResult {
                x: pop[b * n..(b + 1) * n].to_vec(),
                f: best,
                generations: generation,
                evaluations,
                stop,
                history,
            });
        }
        generation += 1;

        // Reproduction (Fig 5.11, steps 4-6); all draws here, on this thread, in this order.
        children.clear();
        for _ in 0..n_cross {
            let p1 = tournament(&mut rng, &costs, settings.tournament_size);
            let p2 = tournament(&mut rng, &costs, settings.tournament_size);
            for i in 0..n {
                let (a, b) = (pop[p1 * n + i], pop[p2 * n + i]);
                children.push(match settings.crossover {
                    Crossover::Scattered => {
                        if rng.random_bool(0.5) {
                            a
                        } else {
                            b
                        }
                    }
                    Crossover::Intermediate { ratio } => {
                        let u: f64 = rng.random();
                        (a + u * ratio * (b - a)).clamp(lb[i], ub[i])
                    }
                });
            }
        }
        let shrink = (1.0
            - settings.mutation_shrink * generation as f64 / settings.max_generations as f64)
            .max(0.0);
        for _ in 0..n_mut {
            let p = tournament(&mut rng, &costs, settings.tournament_size);
            for i in 0..n {
                let mut v = pop[p * n + i];
                if rng.random_bool(settings.mutation_rate) {
                    let sigma = settings.mutation_scale * width[i] * shrink;
                    v = (v + sigma * normal.sample(&mut rng)).clamp(lb[i], ub[i]);
                }
                children.push(v);
            }
        }
        let child_costs = evaluate_rows(obj, &children, n)?;
        evaluations += pop_size - n_elite;

        // New generation (step 7): elites first, then the children.
        next.clear();
        let mut next_costs = Vec::with_capacity(pop_size);
        for &e in &order[..n_elite] {
            next.extend_from_slice(&pop[e * n..(e + 1) * n]);
            next_costs.push(costs[e]);
        }
        next.extend_from_slice(&children);
        next_costs.extend_from_slice(&child_costs);
        std::mem::swap(&mut pop, &mut next);
        costs = next_costs;
        for (k, o) in order.iter_mut().enumerate() {
            *o = k;
        }
    }
}

/// Evaluates the rows of `rows` (row-major, `n` columns) in parallel, in order; non-finite costs
/// become `+inf`.
fn evaluate_rows<O: Objective + ?Sized>(
    obj: &O,
    rows: &[f64],
    n: usize,
) -> Result<Vec<f64>, OptError> {
    let w = obj.weights();
    let out: Vec<(f64, usize)> = rows
        .par_chunks(n)
        .map(|x| {
            let ev: Evaluation = obj.evaluate(x);
            let c = ev.cost(w);
            (
                if c.is_finite() { c } else { f64::INFINITY },
                ev.residuals().len(),
            )
        })
        .collect();
    if let Some(&(_, len)) = out.iter().find(|(_, len)| *len != w.len()) {
        return Err(residual_count_error(len, w.len()));
    }
    Ok(out.into_iter().map(|(c, _)| c).collect())
}

/// Tournament selection: `size` indices uniform with replacement; the lowest cost wins, ties to
/// the lower index.
fn tournament(rng: &mut ChaCha8Rng, costs: &[f64], size: usize) -> usize {
    let mut best = rng.random_range(0..costs.len());
    for _ in 1..size {
        let c = rng.random_range(0..costs.len());
        if costs[c] < costs[best] || (costs[c] == costs[best] && c < best) {
            best = c;
        }
    }
    best
}

/// Standard normal draws by the Box-Muller transform (rand 0.9 has no normal distribution
/// without `rand_distr`); the second value of each pair is kept for the next draw, so the
/// sequence depends only on the generator's state.
#[derive(Default)]
struct Normal {
    spare: Option<f64>,
}

impl Normal {
    fn sample(&mut self, rng: &mut ChaCha8Rng) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        let u1 = 1.0 - rng.random::<f64>(); // (0, 1]
        let u2: f64 = rng.random();
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (std::f64::consts::TAU * u2).sin_cos();
        self.spare = Some(r * s);
        r * c
    }
}
