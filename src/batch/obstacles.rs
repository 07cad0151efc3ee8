//! Seeded batches of random obstacle fields ([`crate::world::field`]) flown by LOS wrapped in
//! Algorithm 3 ([`crate::guidance::avoid::Avoid`]), on a given vehicle with given settings;
//! `rov-oc obstacles-batch` reports them.
//!
//! Each field is flown twice from rest at the origin towards the goal `(length, 0)` at the
//! batch depth: with avoidance (the result) and without (does plain LOS collide?). The
//! obstacle-free LOS path is the baseline of the path lengthening. Each run is the field as a
//! scenario ([`BatchConfig::scenario`]) flown by LOS through [`crate::scenario::fly`], the entry
//! point `rov-oc guide` flies through.

use super::mean;
use crate::control::AutopilotGains;
use crate::guidance::avoid::AvoidConfig;
use crate::guidance::method::Method;
use crate::guidance::mission::{MissionResult, StopReason};
use crate::guidance::{WaypointOutcome, DEFAULT_ACCEPTANCE_RADIUS};
use crate::scenario::{Flight, FlySettings, Initial, ObstacleSpec, Route, Scenario};
use crate::vehicle::VehicleParams;
use crate::world::field::FieldSpec;
use crate::world::sonar::SonarConfig;
use crate::world::{Obstacle, Shape};
use rayon::prelude::*;
use serde::Serialize;

/// How each field is flown.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BatchConfig {
    /// The random fields.
    pub spec: FieldSpec,
    /// Algorithm 3.
    pub avoid: AvoidConfig,
    /// The sonar.
    pub sonar: SonarConfig,
    /// The autopilot gains.
    pub gains: AutopilotGains,
    /// LOS cruise speed (m/s).
    #[serde(rename = "cruise_speed_mps")]
    pub cruise_speed: f64,
    /// LOS heave speed, Algorithm 1's `w_max` (m/s).
    #[serde(rename = "heave_speed_mps")]
    pub heave_speed: f64,
    /// Radius `rho` of the circle of acceptance at the goal (m); `rho_max` and the final
    /// radius are `2 rho`.
    #[serde(rename = "acceptance_radius_m")]
    pub acceptance_radius: f64,
    /// Depth of the run (m).
    #[serde(rename = "depth_m")]
    pub depth: f64,
    /// Integration and control step (s).
    #[serde(rename = "dt_s")]
    pub dt: f64,
    /// Time limit (s).
    #[serde(rename = "t_max_s")]
    pub t_max: f64,
    /// Stuck time (s), as in the mission runner.
    #[serde(rename = "stuck_time_s")]
    pub stuck_time: f64,
}

impl Default for BatchConfig {
    /// The default field, Algorithm 3, sonar and gains; 0.7 m/s (heave 0.4 m/s, the scenario
    /// defaults) at 5 m depth, the default circle of acceptance, dt 0.01 s, 600 s limit (four
    /// times the obstacle-free time), 60 s stuck time.
    fn default() -> Self {
        Self {
            spec: FieldSpec::default(),
            avoid: AvoidConfig::default(),
            sonar: SonarConfig::default(),
            gains: AutopilotGains::default(),
            cruise_speed: 0.7,
            heave_speed: 0.4,
            acceptance_radius: DEFAULT_ACCEPTANCE_RADIUS,
            depth: 5.0,
            dt: 0.01,
            t_max: 600.0,
            stuck_time: 60.0,
        }
    }
}

/// How a field ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FieldOutcome {
    /// The goal was reached without touching an obstacle.
    Success,
    /// The goal was missed (Eq 5.4).
    Missed,
    /// The vehicle touched an obstacle.
    Collision,
    /// No progress for the stuck time.
    Stuck,
    /// The time limit elapsed.
    TimeLimit,
    /// The simulation diverged.
    Diverged,
}

impl FieldOutcome {
    /// The outcome of a run towards one goal.
    fn of(r: &MissionResult) -> Self {
        match r.stop {
            StopReason::Completed => match r.outcomes.first() {
                Some(WaypointOutcome::Reached { .. }) => FieldOutcome::Success,
                _ => FieldOutcome::Missed,
            },
            StopReason::Collision { .. } => FieldOutcome::Collision,
            StopReason::Stuck { .. } => FieldOutcome::Stuck,
            StopReason::TimeLimit => FieldOutcome::TimeLimit,
            StopReason::Diverged => FieldOutcome::Diverged,
        }
    }
}

/// The result of one field.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FieldResult {
    /// Field index.
    pub index: u64,
    /// Number of circles.
    pub obstacles: usize,
    /// How it ended.
    pub outcome: FieldOutcome,
    /// End time (s).
    #[serde(rename = "time_s")]
    pub time: f64,
    /// Horizontal path length (m).
    #[serde(rename = "path_length_m")]
    pub path_length: f64,
    /// Minimum clearance over the run (m).
    #[serde(rename = "min_clearance_m")]
    pub min_clearance: Option<f64>,
    /// Avoidance episodes.
    pub episodes: usize,
    /// `true` if plain LOS (no avoidance) collides in this field.
    pub los_collides: bool,
}

/// The batch figures.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BatchSummary {
    /// Fields flown.
    pub fields: usize,
    /// Seed.
    pub seed: u64,
    /// The vehicle's parameter set ([`VehicleParams::name`]).
    pub vehicle: String,
    /// Settings.
    pub config: BatchConfig,
    /// Fields per outcome.
    pub successes: usize,
    /// Successes / fields.
    #[serde(rename = "success_fraction")]
    pub success_rate: f64,
    /// Collisions.
    pub collisions: usize,
    /// Stuck runs.
    pub stuck: usize,
    /// Time-outs.
    pub timeouts: usize,
    /// Missed goals.
    pub missed: usize,
    /// Diverged runs.
    pub diverged: usize,
    /// Fields in which plain LOS collides.
    pub los_collision_fields: usize,
    /// Path length of the obstacle-free LOS run (m).
    #[serde(rename = "baseline_path_length_m")]
    pub baseline_path_length: f64,
    /// Mean of `path / baseline - 1` over the successes.
    #[serde(rename = "mean_lengthening_fraction")]
    pub mean_lengthening: f64,
    /// Largest lengthening over the successes.
    #[serde(rename = "max_lengthening_fraction")]
    pub max_lengthening: f64,
    /// Smallest minimum clearance over all fields (m).
    #[serde(rename = "min_clearance_m")]
    pub min_clearance: Option<f64>,
    /// Mean of the per-field minimum clearances over the successes (m).
    #[serde(rename = "mean_min_clearance_m")]
    pub mean_min_clearance: f64,
}

impl BatchConfig {
    /// A field as a scenario: from rest at the origin, heading north at the batch depth, to
    /// the goal `(length, 0)` with `rho_max` and the final radius `2 rho`, through `obstacles`
    /// (circles), with the batch's sonar, Algorithm 3 (`avoid`: on or off), gains, step and
    /// limits; only the start and end are recorded.
    pub fn scenario(&self, obstacles: &[Obstacle], avoid: bool) -> Scenario {
        let rho = self.acceptance_radius;
        let mut route = Route::new(vec![vec![self.spec.length, 0.0]]);
        route.acceptance_radius = rho;
        route.rho_max = Some(2.0 * rho);
        route.final_radius = Some(2.0 * rho);
        route.cruise_speed = self.cruise_speed;
        route.heave_speed = self.heave_speed;
        let initial = Initial {
            position: [0.0, 0.0, self.depth],
            heading_deg: 0.0,
            speeds: [0.0; 3],
        };
        let mut s = Scenario::new("obstacle field", initial, route);
        s.obstacles = obstacles.iter().map(spec).collect();
        s.sonar = self.sonar;
        s.avoidance = AvoidConfig {
            enabled: avoid,
            ..self.avoid
        };
        s.autopilot.gains = self.gains;
        s.sim.dt = self.dt;
        s.sim.t_max = self.t_max;
        s.sim.stuck_time = self.stuck_time;
        s.sim.record_dt = f64::INFINITY;
        s
    }
}

/// The scenario table of an obstacle.
fn spec(o: &Obstacle) -> ObstacleSpec {
    let mut spec = ObstacleSpec {
        depth: o.depth,
        ..ObstacleSpec::default()
    };
    match &o.shape {
        Shape::Circle { center, radius } => {
            spec.center = Some(*center);
            spec.radius = Some(*radius);
        }
        Shape::Polygon { vertices } => spec.vertices = Some(vertices.clone()),
    }
    spec
}

/// Fly the field `obstacles` on `vehicle` by LOS, wrapped in Algorithm 3 with `avoid`.
fn fly(vehicle: &VehicleParams, cfg: &BatchConfig, obstacles: &[Obstacle], avoid: bool) -> Flight {
    let s = cfg.scenario(obstacles, avoid);
    crate::scenario::fly(&s, &FlySettings::new(Method::Los, vehicle))
        .unwrap_or_else(|e| unreachable!("the batch's own scenario flies: {e}"))
}

/// Fly field `index` of `seed` on `vehicle` with avoidance (and once without, for
/// [`FieldResult::los_collides`]).
pub fn run_field(vehicle: &VehicleParams, cfg: &BatchConfig, seed: u64, index: u64) -> FieldResult {
    let obstacles = cfg.spec.field(seed, index);
    let plain = fly(vehicle, cfg, &obstacles, false).result;
    let f = fly(vehicle, cfg, &obstacles, true);
    let r = &f.result;
    FieldResult {
        index,
        obstacles: obstacles.len(),
        outcome: FieldOutcome::of(r),
        time: r.final_state.t,
        path_length: r.path_length,
        min_clearance: r.clearance.min_clearance,
        episodes: f.episodes.len(),
        los_collides: plain.clearance.collided,
    }
}

/// Fly fields `0..fields` of `seed` on `vehicle` in parallel (deterministic: each field has its
/// own random stream and the results are in index order).
pub fn run_batch(
    vehicle: &VehicleParams,
    cfg: &BatchConfig,
    seed: u64,
    fields: usize,
) -> (BatchSummary, Vec<FieldResult>) {
    run_batch_with(vehicle, cfg, seed, fields, |_| {})
}

/// [`run_batch`], calling `on_field` with each field's result as it finishes (in any order,
/// from the worker threads), e.g. to show progress.
pub fn run_batch_with(
    vehicle: &VehicleParams,
    cfg: &BatchConfig,
    seed: u64,
    fields: usize,
    on_field: impl Fn(&FieldResult) + Sync,
) -> (BatchSummary, Vec<FieldResult>) {
    let results: Vec<FieldResult> = (0..fields as u64)
        .into_par_iter()
        .map(|i| {
            let r = run_field(vehicle, cfg, seed, i);
            on_field(&r);
            r
        })
        .collect();
    let baseline = fly(vehicle, cfg, &[], false).result.path_length;
    let summary = summarize(vehicle, cfg, seed, &results, baseline);
    (summary, results)
}

/// The figures of `results`, with the obstacle-free path length `baseline`.
fn summarize(
    vehicle: &VehicleParams,
    cfg: &BatchConfig,
    seed: u64,
    results: &[FieldResult],
    baseline: f64,
) -> BatchSummary {
    let fields = results.len();
    let count = |o: FieldOutcome| results.iter().filter(|r| r.outcome == o).count();
    let ok: Vec<&FieldResult> = results
        .iter()
        .filter(|r| r.outcome == FieldOutcome::Success)
        .collect();
    let lengthening = || ok.iter().map(|r| r.path_length / baseline - 1.0);
    BatchSummary {
        fields,
        seed,
        vehicle: vehicle.name.clone(),
        config: *cfg,
        successes: ok.len(),
        success_rate: ok.len() as f64 / fields.max(1) as f64,
        collisions: count(FieldOutcome::Collision),
        stuck: count(FieldOutcome::Stuck),
        timeouts: count(FieldOutcome::TimeLimit),
        missed: count(FieldOutcome::Missed),
        diverged: count(FieldOutcome::Diverged),
        los_collision_fields: results.iter().filter(|r| r.los_collides).count(),
        baseline_path_length: baseline,
        mean_lengthening: mean(lengthening()),
        max_lengthening: lengthening().fold(f64::NAN, f64::max),
        min_clearance: results
            .iter()
            .filter_map(|r| r.min_clearance)
            .min_by(f64::total_cmp),
        mean_min_clearance: mean(ok.iter().filter_map(|r| r.min_clearance)),
    }
}
