//! `rov-oc obstacles-batch [--fields N] [--seed S] [--jobs N] [--quiet] [--json]`: fly LOS
//! wrapped in Algorithm 3
//! (Sec 5.5) through `N` seeded random obstacle fields ([`rov_oc::world::field`]) in parallel and
//! report the success rate, collisions, stuck runs and time-outs, and the mean path lengthening
//! against the obstacle-free LOS path. Deterministic for a seed, whatever the thread count.

use super::common::{print_json, progress_bar, thread_pool, vehicle, Workers, DEFAULT_SEED};
use super::output::outln;
use super::CliResult;
use rov_oc::batch::obstacles::{run_batch_with, BatchConfig, FieldOutcome};
use std::path::PathBuf;

/// Arguments of `rov-oc obstacles-batch`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:
  rov-oc obstacles-batch                          200 fields
  rov-oc obstacles-batch --fields 1000 --seed 7 --jobs 4 --json > fields.json
  rov-oc obstacles-batch --params my_rov.toml

Each field is 3-8 circles of radius 2-8 m between a start and a goal 100 m apart; the results
do not depend on --jobs.")]
pub struct Args {
    /// Number of random fields.
    #[arg(long, default_value_t = 200)]
    pub fields: usize,
    /// Seed of the fields.
    #[arg(long, default_value_t = DEFAULT_SEED)]
    pub seed: u64,
    /// The vehicle: a preset (bluerov2-heavy, dst-r100-4) or a parameter file (TOML or JSON); default the DST-R-100-4.
    #[arg(long, value_name = "NAME|FILE")]
    pub params: Option<PathBuf>,
    #[command(flatten)]
    pub workers: Workers,
    /// Print the summary and every field's result as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Run `rov-oc obstacles-batch`.
pub fn run(a: Args) -> CliResult {
    if a.fields == 0 || a.fields > 100_000 {
        return Err(format!("--fields {}: give 1 to 100000 fields", a.fields).into());
    }
    let cfg = BatchConfig::default();
    let p = vehicle(a.params.as_ref(), None)?;
    let (pool, _) = thread_pool(a.workers.jobs, a.fields, "field(s)")?;
    let bar = progress_bar(a.workers.quiet, a.fields, "fields")?;
    let (sum, fields) = pool.install(|| {
        run_batch_with(&p, &cfg, a.seed, a.fields, |f| {
            bar.inc(1);
            bar.set_message(format!("field {}: {:?}", f.index, f.outcome));
        })
    });
    bar.finish_and_clear();
    if a.json {
        return print_json(serde_json::json!({ "summary": sum, "fields": fields }));
    }
    let pct = |n: usize| 100.0 * n as f64 / sum.fields as f64;
    outln!(
        "fields          {} (seed {}; {}-{} circles of radius {}-{} m between start and goal {} m apart)",
        sum.fields,
        sum.seed,
        cfg.spec.count.0,
        cfg.spec.count.1,
        cfg.spec.radius.0,
        cfg.spec.radius.1,
        cfg.spec.length
    )?;
    outln!(
        "success         {} ({:.1}%)",
        sum.successes,
        100.0 * sum.success_rate
    )?;
    outln!(
        "collisions      {} ({:.1}%)",
        sum.collisions,
        pct(sum.collisions)
    )?;
    outln!("stuck           {} ({:.1}%)", sum.stuck, pct(sum.stuck))?;
    outln!(
        "time limit      {} ({:.1}%)",
        sum.timeouts,
        pct(sum.timeouts)
    )?;
    outln!("missed goal     {}", sum.missed)?;
    outln!("diverged        {}", sum.diverged)?;
    outln!(
        "plain LOS would collide in {} fields ({:.1}%)",
        sum.los_collision_fields,
        pct(sum.los_collision_fields)
    )?;
    outln!(
        "path length     obstacle-free {:.2} m; lengthening over successes mean {:.1}%, max {:.1}%",
        sum.baseline_path_length,
        100.0 * sum.mean_lengthening,
        100.0 * sum.max_lengthening
    )?;
    outln!(
        "clearance       smallest minimum {} m; mean minimum over successes {:.2} m",
        sum.min_clearance.map_or("-".into(), |c| format!("{c:.2}")),
        sum.mean_min_clearance
    )?;
    let bad: Vec<String> = fields
        .iter()
        .filter(|f| f.outcome != FieldOutcome::Success)
        .map(|f| format!("{}:{:?}", f.index, f.outcome))
        .collect();
    if !bad.is_empty() {
        outln!("failed fields   {}", bad.join(" "))?;
    }
    Ok(())
}
