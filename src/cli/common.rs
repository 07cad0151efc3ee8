//! What several commands share: the JSON printer (every document carries `schema_version`),
//! scenario and mission loading, the vehicle of `--params`, worker threads and progress bars.

use super::output::outln;
use indicatif::{ProgressBar, ProgressStyle};
use rov_oc::guidance::method::Method;
use rov_oc::import::{read_mission, ImportOptions};
use rov_oc::scenario::Scenario;
use rov_oc::vehicle::VehicleParams;
use std::io::{IsTerminal, Write as _};
use std::path::{Path, PathBuf};

/// The default seed of every seeded command (`solve`'s GA, `build-db`'s base seed,
/// `obstacles-batch`'s fields).
pub const DEFAULT_SEED: u64 = 2013;

/// The error type of a command step.
pub type Error = Box<dyn std::error::Error>;

/// `value` (a JSON object) with `schema_version` first, pretty-printed as the summary
/// ([`super::output::summary`]).
pub fn print_json(value: impl serde::Serialize) -> Result<(), Error> {
    let v = serde_json::to_value(value)?;
    let mut out = serde_json::Map::new();
    out.insert(
        "schema_version".into(),
        rov_oc::report::SCHEMA_VERSION.into(),
    );
    match v {
        serde_json::Value::Object(m) => out.extend(m),
        other => {
            out.insert("value".into(), other);
        }
    }
    outln!("{}", serde_json::to_string_pretty(&out)?)?;
    Ok(())
}

/// The parser of `--method` and `--methods`: the library's methods by name, each listed with
/// its one line in `--help` and in the shell completions.
pub fn method_parser() -> impl clap::builder::TypedValueParser<Value = Method> {
    use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser as _};
    PossibleValuesParser::new(Method::ALL.map(|m| PossibleValue::new(m.name()).help(m.about())))
        .map(|name| {
            name.parse::<Method>()
                .expect("clap passes only the names of Method::ALL")
        })
}

/// A scenario file, or a mission file of another tool (QGroundControl `.plan` or `QGC WPL`,
/// UUV Simulator `.yaml`) imported with the default options; a mission with items that are not
/// flown is refused, listing them (`rov-oc import --skip-unsupported` writes a scenario
/// without them).
pub fn load_scenario(path: &Path) -> Result<Scenario, Error> {
    let text = rov_oc::input::read_mission_text(path)?;
    if rov_oc::import::Format::detect(path, &text).is_none() {
        return Ok(Scenario::from_file(path)?);
    }
    let m = read_mission(path, None, &ImportOptions::default())?;
    if !m.unsupported.is_empty() {
        return Err(unsupported_error(&m.file, &m.unsupported).into());
    }
    Ok(m.to_scenario()?)
}

/// The message refusing the unsupported items `u` of `file`.
pub fn unsupported_error(file: &str, u: &[rov_oc::import::Unsupported]) -> String {
    let lines: Vec<String> = u
        .iter()
        .map(|x| match x.command {
            Some(c) => format!("  {} (command {c}): {}", x.item, x.reason),
            None => format!("  {}: {}", x.item, x.reason),
        })
        .collect();
    format!(
        "{file}: {} item(s) cannot be flown (rov-oc import --skip-unsupported writes a scenario \
         without them):\n{}",
        u.len(),
        lines.join("\n")
    )
}

/// The vehicle to fly: `--params FILE` (TOML or JSON), else the scenario's `[vehicle]` (the
/// DST-R-100-4 without one).
pub fn vehicle(
    params: Option<&PathBuf>,
    scenario: Option<&Scenario>,
) -> Result<VehicleParams, Error> {
    Ok(match (params, scenario) {
        (Some(p), _) => VehicleParams::from_file(p)?,
        (None, Some(s)) => s.vehicle_params()?,
        (None, None) => VehicleParams::dst_r100_4(),
    })
}

/// `--jobs` and `--quiet` of every parallel command.
#[derive(Debug, Clone, clap::Args)]
pub struct Workers {
    /// Worker threads (default: all cores), at most one per item and per core. The results do
    /// not depend on it.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=1024))]
    pub jobs: Option<u64>,
    /// No progress bar (it is also off when stderr is not a terminal).
    #[arg(long)]
    pub quiet: bool,
}

/// The worker count: `--jobs` (default: the cores), at most one per item and one per core
/// (more threads than either only contend for them); a cap is said on stderr.
fn workers(requested: Option<u64>, items: usize, unit: &str) -> usize {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let wanted = requested.map_or(cores, |j| j as usize);
    let jobs = wanted.min(items).min(cores).max(1);
    if jobs < wanted && requested.is_some() {
        let _ = writeln!(
            std::io::stderr(),
            "--jobs {wanted} capped at {jobs} ({items} {unit}, {cores} core(s))"
        );
    }
    jobs
}

/// A pool of worker threads for `items` parallel `unit`s ([`workers`]) and its size.
pub fn thread_pool(
    jobs: Option<u64>,
    items: usize,
    unit: &str,
) -> Result<(rayon::ThreadPool, usize), Error> {
    let jobs = workers(jobs, items, unit);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| format!("cannot start {jobs} worker threads: {e}"))?;
    Ok((pool, jobs))
}

/// A progress bar on stderr over `total` `unit`s (hidden with `quiet` or when stderr is not a
/// terminal): the library reports each finished item through a callback, the bar shows it.
pub fn progress_bar(quiet: bool, total: usize, unit: &str) -> Result<ProgressBar, Error> {
    if quiet || !std::io::stderr().is_terminal() {
        return Ok(ProgressBar::hidden());
    }
    let b = ProgressBar::new(total as u64);
    let template =
        format!("{{bar:30}} {{pos}}/{{len}} {unit}  {{per_sec}}  ETA {{eta}}  last: {{msg}}");
    b.set_style(
        ProgressStyle::with_template(&template)
            .map_err(|e| format!("progress bar template: {e}"))?,
    );
    Ok(b)
}
