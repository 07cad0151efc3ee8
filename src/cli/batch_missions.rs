//! `rov-oc batch-missions [--missions N] [--seed S] [--methods los,ilos,alos,oc]
//! [--nav truth|ekf] [--obstacles-3d] [--leg-max M] [--extent M] [--no-obstacles]
//! [--params NAME|FILE] [--db FILE] [--jobs N] [--quiet] [--bound] [--json]`: fly seeded random missions ([`rov_oc::batch::random_mission`])
//! with each method in parallel and report the endings, the final values and the diagnostics
//! of every failure ([`rov_oc::batch::missions`]). Deterministic for a seed, whatever the
//! thread count. `--bound`: yaw-plane missions only, each completed run against the mission
//! bound at its own time ([`rov_oc::batch::bound`]).

use super::common::{
    method_parser, print_json, progress_bar, thread_pool, vehicle, Workers, DEFAULT_SEED,
};
use super::guide::{load_database, Nav};
use super::output::out;
use super::CliResult;
use rov_oc::batch::bound::bound_batch;
use rov_oc::batch::missions::{run_batch, MissionSettings};
use rov_oc::batch::random_mission::MissionSpec;
use rov_oc::guidance::method::Method;
use std::path::PathBuf;

/// Arguments of `rov-oc batch-missions`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:
  rov-oc batch-missions --missions 200 --seed 1 --methods los,ilos,alos
  rov-oc batch-missions --missions 50 --methods los,oc --nav ekf --jobs 2 --json
  rov-oc batch-missions --seed 1 --scenario 12 > mission12.toml
  rov-oc batch-missions --params bluerov2-heavy --db bluerov2-heavy.rovdb
  rov-oc batch-missions --missions 20 --methods los,oc --bound
  rov-oc batch-missions --missions 20 --bound --leg-max 300 --extent 1500 --no-obstacles
  rov-oc batch-missions --seed 7 --bound --scenario 3 > m3.toml && rov-oc bound m3.toml

--bound draws yaw-plane missions only and measures every run that reached each waypoint against
the mission's minimum energy at that run's own time (`rov-oc bound`): per method, how many bounds
failed and the median and p90 of the energy above the bound, then each run's time, energy and
bound. A bound costs seconds to tens of seconds per run.")]
pub struct Args {
    /// Number of random missions.
    #[arg(long, default_value_t = 200)]
    pub missions: usize,
    /// Seed of the missions.
    #[arg(long, default_value_t = DEFAULT_SEED)]
    pub seed: u64,
    /// Methods, comma-separated: los, ilos, alos, oc.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "los,ilos,alos,oc",
        value_parser = method_parser()
    )]
    pub methods: Vec<Method>,
    /// Navigation of every run.
    #[arg(long, value_enum, default_value = "truth")]
    pub nav: Nav,
    /// The vehicle: a preset (bluerov2-heavy, dst-r100-4) or a parameter file (TOML or JSON,
    /// as `rov-oc params` prints it); default the DST-R-100-4.
    #[arg(long, value_name = "NAME|FILE")]
    pub params: Option<PathBuf>,
    /// Database of the OC runs: a file, or `default` (the embedded default, the default) or
    /// `thesis` (the thesis' 135 cases, embedded).
    #[arg(long, value_name = "FILE")]
    pub db: Option<std::path::PathBuf>,
    #[command(flatten)]
    pub workers: Workers,
    /// Print the settings, tallies and every run as JSON.
    #[arg(long)]
    pub json: bool,
    /// Print mission N of the seed as a scenario file (TOML) instead, to fly it with
    /// `rov-oc guide` (with `--bound`, mission N of the yaw-plane missions that `--bound`
    /// flies, to check it with `rov-oc bound`).
    #[arg(long, value_name = "N")]
    pub scenario: Option<u64>,
    /// Yaw-plane missions only, each completed run against the mission bound at its own time.
    #[arg(long)]
    pub bound: bool,
    /// Longest leg of the random missions (m, 5-1000; default 120).
    #[arg(long, value_name = "M")]
    pub leg_max: Option<f64>,
    /// Farthest a waypoint may lie from the start (m, 10-5000; default 300).
    #[arg(long, value_name = "M")]
    pub extent: Option<f64>,
    /// No obstacles in any mission.
    #[arg(long)]
    pub no_obstacles: bool,
    /// Obstacles in the 3D missions too (by default only yaw-plane missions have any); the 3D
    /// missions of a seed then differ from the default ones.
    #[arg(long)]
    pub obstacles_3d: bool,
}

/// `value` if given (else `default`), refused outside `[lo, hi]` with the flag's name.
fn in_range(
    flag: &str,
    value: Option<f64>,
    default: f64,
    (lo, hi): (f64, f64),
) -> Result<f64, String> {
    match value {
        None => Ok(default),
        Some(v) if v.is_finite() && (lo..=hi).contains(&v) => Ok(v),
        Some(v) => Err(format!("{flag} {v}: give {lo} to {hi} m")),
    }
}

/// The random missions the flags ask for.
fn spec_of(a: &Args) -> Result<MissionSpec, String> {
    let mut spec = MissionSpec {
        obstacles_in_3d: a.obstacles_3d,
        ..MissionSpec::default()
    };
    spec.leg.1 = in_range("--leg-max", a.leg_max, spec.leg.1, (spec.leg.0, 1000.0))?;
    spec.extent = in_range("--extent", a.extent, spec.extent, (10.0, 5000.0))?;
    if a.no_obstacles {
        spec.obstacle_probability = 0.0;
    }
    if a.bound {
        // Before `--scenario`: mission N of a `--bound` batch is drawn from yaw-plane missions
        // only, another mission than mission N of the default batch.
        spec.planes = [1.0, 0.0, 0.0];
    }
    Ok(spec)
}

/// Run `rov-oc batch-missions`.
pub fn run(a: Args) -> CliResult {
    if a.missions == 0 || a.missions > 100_000 {
        return Err(format!("--missions {}: give 1 to 100000 missions", a.missions).into());
    }
    let spec = spec_of(&a)?;
    if let Some(i) = a.scenario {
        let s = rov_oc::batch::random_mission::mission(&spec, a.seed, i);
        out!("{}", toml::to_string(&s)?)?;
        return Ok(());
    }
    let mut methods: Vec<Method> = Vec::new();
    for m in a.methods {
        if !methods.contains(&m) {
            methods.push(m);
        }
    }
    let db = if methods.iter().any(|m| m.uses_database()) {
        Some(load_database(a.db.as_ref())?)
    } else {
        None
    };
    let settings = MissionSettings {
        spec,
        nav: a.nav.into(),
        vehicle: vehicle(a.params.as_ref(), None)?,
        ..MissionSettings::default()
    };
    let total = a.missions * methods.len();
    let (pool, _) = thread_pool(a.workers.jobs, total, "run(s)")?;
    let bar = progress_bar(a.workers.quiet, total, "runs")?;
    if a.bound {
        let report = pool.install(|| {
            let done = || bar.inc(1);
            bound_batch(
                &settings,
                a.seed,
                a.missions,
                &methods,
                db.as_deref(),
                &done,
            )
        });
        bar.finish_and_clear();
        if a.json {
            return print_json(&report);
        }
        out!("{}", report.to_text())?;
        return Ok(());
    }
    let mut report = pool.install(|| {
        run_batch(
            &settings,
            a.seed,
            a.missions,
            &methods,
            db.as_deref(),
            &|| bar.inc(1),
        )
    });
    bar.finish_and_clear();
    // The random missions fly with the default step; times printed to its decimals.
    let dt = rov_oc::scenario::SimSection::default().dt;
    for r in &mut report.runs {
        r.time = rov_oc::report::round_to_step(r.time, dt);
    }
    if a.json {
        return print_json(&report);
    }
    out!("{}", report.to_text())?;
    Ok(())
}
