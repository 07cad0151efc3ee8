//! Building a database: every case of a grid (or of one shard of it) solved in parallel with
//! rayon, retried when it misses its target, collected in index order.
//!
//! Determinism: each case's GA seed is [`case_seed`]`(base, index, attempt)`, the solvers are
//! deterministic for any number of threads, and entries are sorted by index, so the same inputs
//! give the same file bytes with any `--jobs`.

use super::format::{case_seed, vehicle_hash, Database, Entry, EntryStatus, Header, RetryPolicy};
use super::grid::Grid;
use crate::control::AutopilotGains;
use crate::input::{overlay, InputError};
use crate::ocp::ga::GaSettings;
use crate::ocp::problem::{Endpoint, OcpError, OcpSettings, Problem, Space};
use crate::ocp::scp::ScpSettings;
use crate::ocp::solve::{default_ga_settings, solve, Outcome, Solution};
use crate::ocp::OptError;
use crate::vehicle::VehicleParams;
use rayon::prelude::*;
use std::time::{Duration, Instant};

/// Everything a build needs.
#[derive(Debug, Clone)]
pub struct BuildConfig {
    /// The grid.
    pub grid: Grid,
    /// `Some((k, n))` to build only shard `k` of `n`.
    pub shard: Option<(usize, usize)>,
    /// OCP settings.
    pub ocp: OcpSettings,
    /// GA settings (the seed is set per case).
    pub ga: GaSettings,
    /// Settings of the SCP stage (the interior-point stage).
    pub scp: ScpSettings,
    /// Base seed.
    pub seed: u64,
    /// Retries.
    pub retry: RetryPolicy,
    /// Autopilot gains.
    pub gains: AutopilotGains,
    /// Vehicle.
    pub vehicle: VehicleParams,
}

/// The GA budget of the thesis database's build ([`BuildConfig::thesis`]):
/// [`default_ga_settings`] with population 18 and 4 generations (82 evaluations a case instead
/// of 156). Measured on the thesis grid: every entry the same to the bit, no GA closed loop
/// below its entry; `solve` keeps the larger budget, whose seed the LTI Table 5.2 case needs
/// (docs/decisions.md, D120).
pub fn build_ga_settings() -> GaSettings {
    GaSettings {
        population_size: 18,
        max_generations: 4,
        ..default_ga_settings()
    }
}

/// The default database's grid (`database/default-grid.toml`), as compiled in.
pub const DEFAULT_GRID_TOML: &str = include_str!("../../database/default-grid.toml");

/// The default database's settings overrides (`database/default-settings.toml`), as compiled in.
pub const DEFAULT_SETTINGS_TOML: &str = include_str!("../../database/default-settings.toml");

/// What `--grid` and `--db` call the embedded databases' grids: `default` and `thesis`.
pub fn named_config(name: &str) -> Option<BuildConfig> {
    match name {
        "default" => Some(BuildConfig::default_grid()),
        "thesis" => Some(BuildConfig::thesis()),
        _ => None,
    }
}

impl BuildConfig {
    /// The build of the embedded default database: the thesis' settings with the grid of
    /// `database/default-grid.toml` and the overrides of `database/default-settings.toml`
    /// (docs/decisions.md, D96 and D98), seed 2013.
    pub fn default_grid() -> Self {
        let grid = Grid::from_toml_str(DEFAULT_GRID_TOML, "database/default-grid.toml")
            .expect("the committed default grid is valid (tests/db.rs)");
        // The dense default keeps `solve`'s GA budget: the build's smaller one was measured
        // on the thesis grid only (docs/decisions.md, D120).
        let cfg = Self {
            grid,
            ga: default_ga_settings(),
            ..Self::thesis()
        };
        cfg.with_settings_toml(DEFAULT_SETTINGS_TOML, "database/default-settings.toml")
            .expect("the committed default settings are valid (tests/db.rs)")
    }

    /// The thesis' build: the grid of Eq 5.30, default settings, seed 2013 (the embedded
    /// `database/thesis.rovdb`).
    pub fn thesis() -> Self {
        Self {
            grid: Grid::thesis(),
            shard: None,
            ocp: OcpSettings::default(),
            ga: build_ga_settings(),
            scp: ScpSettings::default(),
            seed: 2013,
            retry: RetryPolicy::default(),
            gains: AutopilotGains::default(),
            vehicle: VehicleParams::dst_r100_4(),
        }
    }

    /// The header a build with this configuration writes.
    pub fn header(&self) -> Header {
        Header {
            crate_version: env!("CARGO_PKG_VERSION").to_string(),
            grid: self.grid.clone(),
            shard: self.shard,
            ocp: self.ocp.clone(),
            ga: self.ga.clone(),
            scp: self.scp.clone(),
            seed: self.seed,
            retry: self.retry.clone(),
            gains: self.gains,
            vehicle: self.vehicle.clone(),
            vehicle_hash: vehicle_hash(&self.vehicle),
        }
    }

    /// The configuration that made a database: every setting from its header, the shard
    /// dropped (so it poses and rebuilds any case of the grid).
    pub fn from_header(h: &Header) -> Self {
        Self {
            grid: h.grid.clone(),
            shard: None,
            ocp: h.ocp.clone(),
            ga: h.ga.clone(),
            scp: h.scp.clone(),
            seed: h.seed,
            retry: h.retry.clone(),
            gains: h.gains,
            vehicle: h.vehicle.clone(),
        }
    }

    /// Override settings from a TOML text (`build-db --settings FILE`): optional tables
    /// `[ocp]`, `[ga]`, `[scp]` and `[retry]`, each naming only the fields to change,
    /// e.g. `[ga]\nmax_generations = 5`. Unknown tables or fields and invalid values are
    /// refused; errors name `file` and the field.
    pub fn with_settings_toml(mut self, text: &str, file: &str) -> Result<Self, InputError> {
        let bad = |field: &str, message: String| {
            InputError::invalid(field, message)
                .located(text)
                .in_file(file)
        };
        let overrides: toml::Table = crate::input::parse(text, Some(file))?;
        for (section, value) in &overrides {
            let Some(table) = value.as_table() else {
                return Err(bad(section, "must be a table, e.g. [ga]".into()));
            };
            match section.as_str() {
                "ocp" => {
                    self.ocp =
                        overlay_section(&self.ocp, table, "ocp").map_err(|(f, m)| bad(&f, m))?
                }
                "ga" => {
                    self.ga = overlay_section(&self.ga, table, "ga").map_err(|(f, m)| bad(&f, m))?
                }
                "scp" => {
                    self.scp =
                        overlay_section(&self.scp, table, "scp").map_err(|(f, m)| bad(&f, m))?
                }
                "retry" => {
                    self.retry =
                        overlay_section(&self.retry, table, "retry").map_err(|(f, m)| bad(&f, m))?
                }
                other => return Err(bad(other, "unknown table (use ocp, ga, scp, retry)".into())),
            }
        }
        let read = serde_json::json!({
            "ocp": &self.ocp, "ga": &self.ga, "scp": &self.scp, "retry": &self.retry,
        });
        crate::input::check_shapes(text, &read).map_err(|e| e.in_file(file))?;
        self.validate().map_err(|e| e.located(text).in_file(file))?;
        Ok(self)
    }

    /// Check the settings (OCP, GA, SCP, retry policy); the error names the field as a
    /// settings file does (`ga.population_size`).
    pub fn validate(&self) -> Result<(), InputError> {
        self.ocp.validate().map_err(|e| match e {
            OcpError::Setting { field, reason } => {
                InputError::invalid(format!("ocp.{field}"), reason)
            }
            other => InputError::invalid("ocp", other.to_string()),
        })?;
        self.ga.validate().map_err(|e| optimizer_setting("ga", e))?;
        self.scp
            .validate()
            .map_err(|e| optimizer_setting("scp", e))?;
        if self.retry.attempts == 0 {
            return Err(InputError::invalid("retry.attempts", "must be at least 1"));
        }
        if self.retry.budget_growth == 0 {
            return Err(InputError::invalid(
                "retry.budget_growth",
                "must be at least 1",
            ));
        }
        if let Some((k, n)) = self.shard {
            if n == 0 || k >= n {
                return Err(InputError::invalid(
                    "shard",
                    format!("{k}/{n}: need K < N and N >= 1"),
                ));
            }
        }
        self.check_horizons()
    }

    /// Settings valid one by one can still combine into a horizon whose work is beyond
    /// [`crate::ocp::problem::ranges`] (a tiny `sample_interval`): refused here, when the
    /// settings are read, naming the setting, rather than case by case during the build. Checked
    /// at the longest horizon the time rule gives for the grid's longest distance
    /// ([`crate::ocp::problem::max_horizon`]), in constant time whatever the grid's size.
    fn check_horizons(&self) -> Result<(), InputError> {
        let d_max = self.grid.distances_m.iter().copied().fold(0.0, f64::max);
        match crate::ocp::problem::check_max_work(&self.ocp, d_max) {
            Err(OcpError::Setting { field, reason }) => Err(InputError::invalid(
                format!("ocp.{field}"),
                format!("on this grid (distances up to {d_max} m): {reason}"),
            )),
            _ => Ok(()),
        }
    }

    /// The indices this build solves.
    pub fn indices(&self) -> Vec<usize> {
        match self.shard {
            Some((k, n)) => self.grid.shard(k, n),
            None => (0..self.grid.len()).collect(),
        }
    }

    /// Pose the yaw-plane problem of grid case `index`.
    pub fn problem(&self, index: usize) -> Result<Problem, crate::ocp::problem::OcpError> {
        let c = self.grid.case(index);
        let end = |b: super::grid::Boundary| Endpoint {
            x: b.x,
            y: b.y,
            u: b.u,
            psi: b.psi,
            ..Endpoint::default()
        };
        Problem::new(
            end(c.start),
            end(c.target),
            Space::YawPlane,
            self.ocp.clone(),
            &self.vehicle,
            self.gains,
        )
    }
}

/// An optimizer's settings error as the field of table `table` of a settings file.
fn optimizer_setting(table: &str, e: OptError) -> InputError {
    match e {
        OptError::InvalidSetting { field, reason } => {
            InputError::invalid(field, reason).within(table)
        }
        other => InputError::invalid(table, other.to_string()),
    }
}

/// Errors of a build.
#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    /// A case could not be posed or solved at all.
    #[error("case {index}: {message}")]
    Case {
        /// Grid index.
        index: usize,
        /// What went wrong.
        message: String,
    },
    /// The configuration is invalid (the error names the field).
    #[error("invalid build settings: {0}")]
    Settings(InputError),
    /// Cases still missing their target after all retries (without `--allow-partial`).
    #[error("{} case(s) still fail after retries: {}", .0.len(), .0.join("; "))]
    Failed(Vec<String>),
}

impl From<OptError> for BuildError {
    fn from(e: OptError) -> Self {
        BuildError::Case {
            index: usize::MAX,
            message: e.to_string(),
        }
    }
}

/// `base` overlaid with table `name` of a settings file. On failure the error names the field:
/// the first key of `table` that fails on its own (`ga.max_generatons`), so that the error is
/// located at its line, else the table.
fn overlay_section<T: serde::Serialize + serde::de::DeserializeOwned>(
    base: &T,
    table: &toml::Table,
    name: &str,
) -> Result<T, (String, String)> {
    overlay(base, table).map_err(|message| {
        let alone = |(k, v): &(&String, &toml::Value)| {
            let one = toml::Table::from_iter([((*k).clone(), (*v).clone())]);
            overlay(base, &one).is_err()
        };
        match table.iter().find(alone) {
            Some((k, _)) => {
                // toml ends a nested error with "\nin `key`": the field says it already.
                let own = format!("\nin `{k}`");
                let reason = message.trim_end().trim_end_matches(&own).replace('\n', " ");
                (format!("{name}.{k}"), reason)
            }
            None => (name.to_string(), message.replace('\n', " ")),
        }
    })
}

/// Solve one case with retries. Attempt `a` uses the GA seed `case_seed(base, index, a)` and a
/// GA budget grown by `budget_growth^a`; from the second attempt on the terminal box is widened
/// to [`crate::ocp::problem::Tolerance::relaxed_box`] (a case whose tight box is out of reach, e.g. a 45 deg turn
/// into a point 3 m away at top speed, may still be flown within the tolerance). The first
/// attempt whose SCP stage converged to a solution within the tolerance is stored good;
/// failing that, the reached one of least energy; failing that, the last attempt, marked failed.
pub fn solve_case(cfg: &BuildConfig, index: usize) -> Result<Entry, BuildError> {
    let case_err = |e: &dyn std::fmt::Display| BuildError::Case {
        index,
        message: e.to_string(),
    };
    let mut best: Option<(Solution, u64, u32)> = None;
    let mut last: Option<(Solution, u64)> = None;
    for attempt in 0..cfg.retry.attempts.max(1) {
        let mut c = cfg.clone();
        if attempt > 0 {
            c.ocp.terminal = cfg.ocp.tolerance.relaxed_box();
        }
        let problem = c.problem(index).map_err(|e| case_err(&e))?;
        let mut ga = cfg.ga.clone();
        ga.seed = case_seed(cfg.seed, index, attempt);
        let growth = cfg.retry.budget_growth.max(1).pow(attempt);
        ga.max_generations *= growth;
        ga.stall_generations *= growth;
        let mut sol = solve(&problem, &ga, &cfg.scp).map_err(|e| case_err(&e))?;
        sol.solve_seconds = 0.0;
        sol.ga_seconds = 0.0;
        let reached = sol.outcome == Outcome::Reached;
        if reached && sol.scp.status.is_converged() {
            return Ok(entry(
                cfg,
                index,
                EntryStatus::Good,
                attempt + 1,
                ga.seed,
                sol,
            ));
        }
        if reached && best.as_ref().is_none_or(|b| sol.energy < b.0.energy) {
            best = Some((sol.clone(), ga.seed, attempt + 1));
        }
        last = Some((sol, ga.seed));
    }
    let attempts = cfg.retry.attempts.max(1);
    if let Some((sol, seed, _)) = best {
        return Ok(entry(cfg, index, EntryStatus::Good, attempts, seed, sol));
    }
    let (solution, seed) = last.expect("at least one attempt");
    let e = &solution.error;
    let reason = format!(
        "missed its target: position error {:.3} m, heading {:.2} deg, speed {:.3} m/s ({})",
        e.position, e.heading_deg, e.surge, solution.scp.status
    );
    Ok(entry(
        cfg,
        index,
        EntryStatus::Failed { reason },
        attempts,
        seed,
        solution,
    ))
}

fn entry(
    cfg: &BuildConfig,
    index: usize,
    status: EntryStatus,
    attempts: u32,
    seed: u64,
    solution: Solution,
) -> Entry {
    Entry {
        index,
        key: cfg.grid.key_of(index),
        status,
        attempts,
        seed,
        solution,
    }
}

/// Build the database: all cases of the configuration in parallel (in the current rayon
/// pool; run it inside `ThreadPool::install` to choose the thread count). `on_case` is called
/// once per finished case with the entry and the wall-clock time its solve took, all attempts
/// included (for a progress bar and the summary; the time is never stored). Fails when a case
/// still misses its target after retries, unless `allow_partial`, which stores such cases
/// marked failed.
pub fn build(
    cfg: &BuildConfig,
    allow_partial: bool,
    on_case: impl Fn(&Entry, Duration) + Sync,
) -> Result<Database, BuildError> {
    cfg.validate().map_err(BuildError::Settings)?;
    let mut entries = cfg
        .indices()
        .par_iter()
        .map(|&i| {
            let t0 = Instant::now();
            let e = solve_case(cfg, i)?;
            on_case(&e, t0.elapsed());
            Ok(e)
        })
        .collect::<Result<Vec<Entry>, BuildError>>()?;
    entries.sort_by_key(|e| e.index);
    let failed: Vec<String> = entries
        .iter()
        .filter_map(|e| match &e.status {
            EntryStatus::Failed { reason } => {
                Some(format!("{} ({})", cfg.grid.key_text(&e.key), reason))
            }
            EntryStatus::Good => None,
        })
        .collect();
    if !failed.is_empty() && !allow_partial {
        return Err(BuildError::Failed(failed));
    }
    Ok(Database {
        header: cfg.header(),
        entries,
    })
}
