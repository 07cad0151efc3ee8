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

use super::stage::{with_defaults, History, StageSummary, Stop};
use super::{bad_setting, check_problem, residual_count_error, Evaluation, Objective, OptError};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

with_defaults! {
    /// Settings of the genetic algorithm. Serializable (it is stored in the database header);
    /// check with [`GaSettings::validate`]. Missing fields deserialize to their defaults. Why
    /// the defaults that are not the thesis' or MATLAB's are what they are, measured:
    /// docs/optimal-control.md, "The optimizers' settings".
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    #[serde(default, deny_unknown_fields)]
    pub struct GaSettings {
        /// Individuals per generation (Sec 5.3.1.2).
        pub population_size: usize = 150,
        /// Individuals copied unchanged into the next generation (Sec 5.3.1.2).
        pub elite_count: usize = 10,
        /// Fraction of the non-elite children made by crossover, in [0, 1] (Sec 5.3.1.2).
        pub crossover_fraction: f64 = 0.65,
        /// Probability, per gene of a mutation child, that the gene is perturbed, in [0, 1]
        /// (Sec 5.3.1.2).
        pub mutation_rate: f64 = 0.7,
        /// Standard deviation of a mutation step at generation 0, as a fraction of the box
        /// width, positive. Not in the thesis (MATLAB's default is 1 over the initial range).
        pub mutation_scale: f64 = 0.1,
        /// How much of the mutation step is gone by `max_generations`, in [0, 1] (1: the step
        /// shrinks linearly to zero, MATLAB's default).
        pub mutation_shrink: f64 = 1.0,
        /// Individuals per tournament, >= 2 (MATLAB's `selectiontournament` default; the
        /// thesis says "tournament" without a size).
        pub tournament_size: usize = 4,
        /// Maximum number of generations after the initial one, >= 1. Not in the thesis
        /// (MATLAB's default is 100 x the number of variables, far too many for a database);
        /// with the stall rule most runs stop earlier, and the SCP stage finds the optimum.
        pub max_generations: usize = 200,
        /// Generations over which the best cost must improve, >= 1 (MATLAB's default
        /// `MaxStallGenerations`).
        pub stall_generations: usize = 50,
        /// Average improvement of the best cost per generation over the last
        /// `stall_generations`, relative to `|best|`, at or below which the run counts as
        /// stalled, >= 0 (MATLAB's default `FunctionTolerance`).
        pub function_tolerance: f64 = 1e-6,
        /// Stop as soon as the best cost is at or below this value (Sec 5.3.1.2: "value of
        /// the function"); none: never.
        pub fitness_limit: Option<f64> = None,
        /// Seed of the ChaCha8 generator.
        pub seed: u64 = 0x005E_ED0C,
        /// How crossover children combine their two parents: intermediate, not MATLAB's
        /// default `Scattered`, which only recombines existing gene values. The thesis does
        /// not say which operator it used.
        pub crossover: Crossover = Crossover::Intermediate { ratio: 1.0 },
    }
}

/// The crossover operator (MATLAB's `CrossoverFcn`), spelled `scattered` and
/// `{ intermediate = { ratio = ... } }` in files (the capitalized names are still read).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Crossover {
    /// Each gene from one parent or the other with probability 1/2 (`crossoverscattered`,
    /// MATLAB's default for bound-constrained problems). Creates no new gene values.
    #[serde(alias = "Scattered")]
    Scattered,
    /// Each gene `p1 + u * ratio * (p2 - p1)` with `u` uniform in [0, 1]
    /// (`crossoverintermediate`); `ratio` in (0, 1] keeps children inside the box.
    #[serde(alias = "Intermediate")]
    Intermediate {
        /// The `ratio` of `crossoverintermediate`, in (0, 1].
        ratio: f64,
    },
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
    /// Why the run stopped: [`Stop::TargetCostReached`] (the fitness limit),
    /// [`Stop::Stalled`] or [`Stop::IterationLimit`] (`max_generations`).
    pub stop: Stop,
    /// Best cost of each generation, the initial population first (`generations + 1` entries,
    /// non-increasing thanks to the elites).
    pub history: History,
}

impl StageSummary for GaResult {
    fn stop(&self) -> &Stop {
        &self.stop
    }
    fn iterations(&self) -> usize {
        self.generations
    }
    fn history(&self) -> &[f64] {
        &self.history
    }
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
    let mut run = Ga::start(obj, settings, seeds)?;
    loop {
        if let Some(stop) = run.stop_reason() {
            return Ok(run.finish(stop));
        }
        run.step()?;
    }
}

/// One run of the genetic algorithm: the population of the current generation, its costs and
/// the generator every draw comes from (module docs: determinism).
struct Ga<'a, O: ?Sized> {
    obj: &'a O,
    settings: &'a GaSettings,
    /// Genes per individual.
    n: usize,
    lb: &'a [f64],
    ub: &'a [f64],
    /// `ub - lb`, the scale of the mutation steps.
    width: Vec<f64>,
    rng: ChaCha8Rng,
    normal: Normal,
    /// The population, row-major (`population_size` rows of `n`).
    pop: Vec<f64>,
    costs: Vec<f64>,
    /// Indices of `pop` by increasing cost (after [`Ga::stop_reason`]).
    order: Vec<usize>,
    /// Best cost of each generation so far.
    history: History,
    generation: usize,
    evaluations: usize,
}

impl<'a, O: Objective + ?Sized> Ga<'a, O> {
    /// Checks the problem and evaluates the initial population (Fig 5.11, step 1).
    fn start(obj: &'a O, settings: &'a GaSettings, seeds: &[Vec<f64>]) -> Result<Self, OptError> {
        settings.validate()?;
        check_problem(obj)?;
        let n = obj.dim();
        check_seeds(seeds, n, settings.population_size)?;
        let (lb, ub) = obj.bounds();
        let mut run = Ga {
            obj,
            settings,
            n,
            lb,
            ub,
            width: lb.iter().zip(ub).map(|(l, u)| u - l).collect(),
            rng: ChaCha8Rng::seed_from_u64(settings.seed),
            normal: Normal::default(),
            pop: Vec::with_capacity(settings.population_size * n),
            costs: Vec::new(),
            order: (0..settings.population_size).collect(),
            history: Vec::new(),
            generation: 0,
            evaluations: settings.population_size,
        };
        for s in seeds {
            let clamped = s.iter().enumerate().map(|(i, v)| v.clamp(lb[i], ub[i]));
            run.pop.extend(clamped);
        }
        for _ in seeds.len()..settings.population_size {
            for i in 0..n {
                let u: f64 = run.rng.random();
                run.pop.push((lb[i] + u * run.width[i]).min(ub[i]));
            }
        }
        run.costs = evaluate_rows(obj, &run.pop, n)?;
        Ok(run)
    }

    /// Ranks the current generation (ties by index: the sort is stable), records its best cost
    /// and tells whether the run stops here (Sec 5.3.1.2, step 3).
    fn stop_reason(&mut self) -> Option<Stop> {
        let costs = &self.costs;
        self.order.sort_by(|&a, &b| costs[a].total_cmp(&costs[b]));
        let best = costs[self.order[0]];
        self.history.push(best);
        let (s, k) = (self.settings, self.generation);
        if s.fitness_limit.is_some_and(|l| best <= l) {
            Some(Stop::TargetCostReached)
        } else if k >= s.stall_generations
            && (self.history[k - s.stall_generations] - best) / s.stall_generations as f64
                <= s.function_tolerance * best.abs()
        {
            Some(Stop::Stalled)
        } else if k >= s.max_generations {
            Some(Stop::IterationLimit)
        } else {
            None
        }
    }

    /// The best individual of the ranked generation.
    fn finish(self, stop: Stop) -> GaResult {
        let (b, n) = (self.order[0], self.n);
        GaResult {
            x: self.pop[b * n..(b + 1) * n].to_vec(),
            f: self.costs[b],
            generations: self.generation,
            evaluations: self.evaluations,
            stop,
            history: self.history,
        }
    }

    /// The next generation (Fig 5.11, steps 4-7): crossover then mutation children, all drawn
    /// here on this thread in this order, evaluated in parallel; the elites first.
    fn step(&mut self) -> Result<(), OptError> {
        self.generation += 1;
        let n_elite = self.settings.elite_count;
        let mut children = Vec::with_capacity((self.settings.population_size - n_elite) * self.n);
        self.crossover_children(&mut children);
        self.mutation_children(&mut children);
        let child_costs = evaluate_rows(self.obj, &children, self.n)?;
        self.evaluations += children.len() / self.n;

        let n = self.n;
        let mut next = Vec::with_capacity(self.pop.len());
        let mut next_costs = Vec::with_capacity(self.costs.len());
        for &e in &self.order[..n_elite] {
            next.extend_from_slice(&self.pop[e * n..(e + 1) * n]);
            next_costs.push(self.costs[e]);
        }
        next.extend_from_slice(&children);
        next_costs.extend_from_slice(&child_costs);
        self.pop = next;
        self.costs = next_costs;
        for (k, o) in self.order.iter_mut().enumerate() {
            *o = k;
        }
        Ok(())
    }

    /// Crossover children (module docs), appended to `out`.
    fn crossover_children(&mut self, out: &mut Vec<f64>) {
        let (s, n) = (self.settings, self.n);
        for _ in 0..s.crossover_count() {
            let p1 = tournament(&mut self.rng, &self.costs, s.tournament_size);
            let p2 = tournament(&mut self.rng, &self.costs, s.tournament_size);
            for i in 0..n {
                let (a, b) = (self.pop[p1 * n + i], self.pop[p2 * n + i]);
                out.push(match s.crossover {
                    Crossover::Scattered => {
                        if self.rng.random_bool(0.5) {
                            a
                        } else {
                            b
                        }
                    }
                    Crossover::Intermediate { ratio } => {
                        let u: f64 = self.rng.random();
                        (a + u * ratio * (b - a)).clamp(self.lb[i], self.ub[i])
                    }
                });
            }
        }
    }

    /// Mutation children (module docs), appended to `out`: the step's standard deviation
    /// shrinks with the generation.
    fn mutation_children(&mut self, out: &mut Vec<f64>) {
        let (s, n) = (self.settings, self.n);
        let n_mut = s.population_size - s.elite_count - s.crossover_count();
        let shrink =
            (1.0 - s.mutation_shrink * self.generation as f64 / s.max_generations as f64).max(0.0);
        for _ in 0..n_mut {
            let p = tournament(&mut self.rng, &self.costs, s.tournament_size);
            for i in 0..n {
                let mut v = self.pop[p * n + i];
                if self.rng.random_bool(s.mutation_rate) {
                    let sigma = s.mutation_scale * self.width[i] * shrink;
                    let step = sigma * self.normal.sample(&mut self.rng);
                    v = (v + step).clamp(self.lb[i], self.ub[i]);
                }
                out.push(v);
            }
        }
    }
}

/// Caller-supplied rows of the initial population: at most `pop_size`, each `n` finite values.
fn check_seeds(seeds: &[Vec<f64>], n: usize, pop_size: usize) -> Result<(), OptError> {
    if seeds.len() > pop_size {
        return Err(OptError::InvalidProblem(format!(
            "{} seeds for a population of {pop_size}",
            seeds.len()
        )));
    }
    match seeds
        .iter()
        .position(|s| s.len() != n || s.iter().any(|v| !v.is_finite()))
    {
        Some(k) => Err(OptError::InvalidProblem(format!(
            "seed {k} must have {n} finite entries"
        ))),
        None => Ok(()),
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
