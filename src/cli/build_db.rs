//! `rov-oc build-db`: solve every case of a grid (or of one shard of it) in parallel and write
//! the database atomically.

use super::common::{progress_bar, thread_pool, vehicle, Workers, DEFAULT_SEED};
use super::output::outln;
use super::output::{claim_stdout, Output, Target};
use super::CliResult;
use rov_oc::db::build::{build, named_config, BuildConfig, BuildError};
use rov_oc::db::format::{Database, Entry, EntryStatus};
use rov_oc::db::grid::Grid;
use std::io::IsTerminal;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Where `build-db` writes by default (relative to the working directory).
pub const DEFAULT_OUT: &str = "database/default.rovdb";

/// Where `build-db --grid thesis` writes by default.
pub const THESIS_OUT: &str = "database/thesis.rovdb";

/// Arguments of `rov-oc build-db`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:
  rov-oc build-db                                  the default grid -> database/default.rovdb
  rov-oc build-db --grid thesis                    the thesis' 135 cases -> database/thesis.rovdb
  rov-oc build-db --grid dense.toml --jobs 8 --out dense.rovdb
  rov-oc build-db --params my_rov.toml --out my_rov.rovdb      for your own vehicle
  rov-oc build-db --grid dense.toml --shard 3/16 --out part-3.rovdb   one shard (then db merge)

A grid file lists distances_m, headings_deg, initial_speeds_mps and final_speeds_mps (TOML
arrays); every combination is one case. A settings file holds [ocp], [ga], [scp] or [retry]
tables naming only the fields to change (`rov-oc db info --json` shows them all).")]
pub struct Args {
    /// Grid file (TOML: distances_m, headings_deg, initial_speeds_mps, final_speeds_mps), or
    /// `default` (the default database's grid and settings, the default) or `thesis` (the
    /// thesis' 135 cases of Eq 5.30, default settings).
    #[arg(long, value_name = "FILE")]
    pub grid: Option<PathBuf>,
    /// Output database (`-`: stdout, not a terminal); an existing one is replaced atomically,
    /// and only if the build succeeds. Default `database/default.rovdb` (`database/thesis.rovdb`
    /// for `--grid thesis`), which needs a `database/` folder in the working directory (the
    /// repository root).
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// The vehicle: a parameter file (TOML or JSON, as `rov-oc params` prints it); default the
    /// DST-R-100-4. The database records it and refuses to guide another vehicle.
    #[arg(long, value_name = "FILE")]
    pub params: Option<PathBuf>,
    #[command(flatten)]
    pub workers: Workers,
    /// Base seed of the per-case GA seeds.
    #[arg(long, default_value_t = DEFAULT_SEED)]
    pub seed: u64,
    /// Build only shard K of N (cases with index % N == K), e.g. 0/4; join with `db merge`.
    #[arg(long, value_name = "K/N", value_parser = parse_shard, allow_hyphen_values = true)]
    pub shard: Option<(usize, usize)>,
    /// Settings overrides (TOML with optional tables [ocp], [ga], [scp], [retry] naming
    /// only the fields to change); default: the built-in defaults.
    #[arg(long, value_name = "FILE")]
    pub settings: Option<PathBuf>,
    /// Store cases that still miss their target after retries, marked failed, instead of
    /// failing the build.
    #[arg(long)]
    pub allow_partial: bool,
}

/// Parse `K/N` with `K < N`, `N >= 1`.
pub fn parse_shard(s: &str) -> Result<(usize, usize), String> {
    let (k, n) = s
        .split_once('/')
        .ok_or_else(|| format!("{s:?} is not K/N (e.g. 0/4)"))?;
    let k: usize = k
        .trim()
        .parse()
        .map_err(|_| format!("shard index {k:?} is not a non-negative integer"))?;
    let n: usize = n
        .trim()
        .parse()
        .map_err(|_| format!("shard count {n:?} is not a positive integer"))?;
    if n == 0 {
        return Err("the shard count N must be at least 1".into());
    }
    if k >= n {
        return Err(format!(
            "shard index K = {k} must be below N = {n} (shards are 0..{})",
            n - 1
        ));
    }
    Ok((k, n))
}

/// What the summary needs of one finished case.
struct Done {
    key: String,
    good: bool,
    attempts: u32,
    position: f64,
    heading_deg: f64,
    surge: f64,
    seconds: f64,
}

impl Done {
    /// Entry `e` of `grid`, solved in `t`.
    fn of(grid: &Grid, e: &Entry, t: Duration) -> Self {
        let err = &e.solution.error;
        Self {
            key: grid.key_text(&e.key),
            good: e.status == EntryStatus::Good,
            attempts: e.attempts,
            position: err.position,
            heading_deg: err.heading_deg.abs(),
            surge: err.surge.abs().max(err.heave.abs()),
            seconds: t.as_secs_f64(),
        }
    }
}

/// The output of `--out`, checked before the build: the default only inside a folder that has
/// `database/`, `-` only when stdout is not a terminal.
fn output(a: &Args) -> Result<Output, String> {
    let default_out = match grid_name(a) {
        Some("thesis") => THESIS_OUT,
        _ => DEFAULT_OUT,
    };
    let out = match &a.out {
        Some(p) => Output::new("--out", p)?,
        None if !Path::new(default_out).parent().is_some_and(Path::is_dir) => {
            let here =
                std::env::current_dir().map_or_else(|_| ".".into(), |d| d.display().to_string());
            return Err(format!(
                "no --out given, and the default {default_out} needs a database/ folder in the \
                 working directory ({here}): run from the repository root or pass --out FILE.rovdb"
            ));
        }
        None => Output::new("--out", Path::new(default_out))?,
    };
    if out.is_stdout() && std::io::stdout().is_terminal() {
        return Err("--out -: the database is binary; redirect stdout to a file or a pipe".into());
    }
    claim_stdout(&[Some(&out)], None)?;
    Ok(out)
}

/// Run `rov-oc build-db`.
pub fn run(a: Args) -> CliResult {
    let cfg = config(&a)?;
    let out = output(&a)?;
    let total = cfg.indices().len();
    if total == 0 {
        return Err(format!(
            "shard {} holds no case of this {}-case grid",
            shard_text(cfg.shard),
            cfg.grid.len()
        )
        .into());
    }
    if let Target::File(p) = &out.target {
        rov_oc::atomic::remove_stale(p);
    }
    let (pool, jobs) = thread_pool(a.workers.jobs, total, "case(s)")?;
    let bar = progress_bar(a.workers.quiet, total, "cases")?;
    let _ = writeln!(
        std::io::stderr(),
        "building {total} of {} cases{} with {jobs} thread(s) into {}",
        cfg.grid.len(),
        match cfg.shard {
            Some(_) => format!(" (shard {})", shard_text(cfg.shard)),
            None => String::new(),
        },
        out.name()
    );
    let done: Mutex<Vec<Done>> = Mutex::new(Vec::with_capacity(total));
    let on_case = |e: &Entry, t: Duration| {
        let d = Done::of(&cfg.grid, e, t);
        bar.inc(1);
        bar.set_message(d.key.clone());
        // A poisoned lock only means another worker panicked; keep collecting.
        done.lock().unwrap_or_else(|p| p.into_inner()).push(d);
    };
    let t0 = Instant::now();
    let result = pool.install(|| build(&cfg, a.allow_partial, on_case));
    let wall = t0.elapsed().as_secs_f64();
    bar.finish_and_clear();
    let done = done.into_inner().unwrap_or_else(|p| p.into_inner());
    // The database is written even if the summary cannot be (a closed stdout).
    let printed = print_summary(&done, total, wall);
    write(result, &out, &cfg)?;
    Ok(printed?)
}

/// `--grid`'s value when it names an embedded database's grid (`default`, `thesis`); none
/// given is `default`.
fn grid_name(a: &Args) -> Option<&str> {
    match &a.grid {
        None => Some("default"),
        Some(p) => p.to_str().filter(|n| named_config(n).is_some()),
    }
}

/// The build configuration: the named grid's (`default` unless `--grid` says otherwise), or the
/// thesis' settings with a grid file; then `--settings`, `--seed` and `--shard`.
fn config(a: &Args) -> Result<BuildConfig, Box<dyn std::error::Error>> {
    let mut cfg = match (grid_name(a).and_then(named_config), &a.grid) {
        (Some(named), _) => named,
        (None, Some(path)) => BuildConfig {
            grid: Grid::from_toml_file(path)?,
            ..BuildConfig::thesis()
        },
        (None, None) => BuildConfig::default_grid(),
    };
    if let Some(path) = &a.settings {
        let text = rov_oc::input::read_text(path)?;
        cfg = cfg.with_settings_toml(&text, &path.display().to_string())?;
    }
    cfg.seed = a.seed;
    cfg.shard = a.shard;
    cfg.vehicle = vehicle(a.params.as_ref(), None)?;
    Ok(cfg)
}

/// Write the database if the build succeeded; otherwise say why nothing was written.
fn write(result: Result<Database, BuildError>, out: &Output, cfg: &BuildConfig) -> CliResult {
    match result {
        Ok(db) => {
            out.write(&db.to_bytes()?, "the database")?;
            outln!(
                "wrote {} ({} entries, {} good)",
                out.name(),
                db.entries.len(),
                db.good_count()
            )?;
            Ok(())
        }
        Err(BuildError::Failed(list)) => Err(format!(
            "{} case(s) still miss their target after {} attempt(s); {} not written \
             (use --allow-partial to store them marked failed):\n  {}",
            list.len(),
            cfg.retry.attempts,
            out.name(),
            list.join("\n  ")
        )
        .into()),
        Err(e) => Err(format!("{e}; {} not written", out.name()).into()),
    }
}

fn shard_text(s: Option<(usize, usize)>) -> String {
    s.map_or_else(|| "none".into(), |(k, n)| format!("{k}/{n}"))
}

/// Cases by status, worst terminal errors of the good cases, wall and median solve time.
fn print_summary(done: &[Done], total: usize, wall: f64) -> std::io::Result<()> {
    let good = done.iter().filter(|d| d.good).count();
    let retried = done.iter().filter(|d| d.good && d.attempts > 1).count();
    outln!(
        "cases: {} of {total} solved: {good} good ({retried} after a retry), {} failed",
        done.len(),
        done.len() - good
    )?;
    let worst = |f: fn(&Done) -> f64| {
        done.iter()
            .filter(|d| d.good)
            .max_by(|a, b| f(a).total_cmp(&f(b)))
            .map(|d| (f(d), d.key.as_str()))
    };
    if let (Some(p), Some(h), Some(s)) = (
        worst(|d| d.position),
        worst(|d| d.heading_deg),
        worst(|d| d.surge),
    ) {
        outln!(
            "worst terminal error of the good cases: position {:.4} m ({}), heading {:.4} deg \
             ({}), speed {:.4} m/s ({})",
            p.0,
            p.1,
            h.0,
            h.1,
            s.0,
            s.1
        )?;
    }
    let mut times: Vec<f64> = done.iter().map(|d| d.seconds).collect();
    times.sort_by(f64::total_cmp);
    let median = match times.len() {
        0 => 0.0,
        n if n % 2 == 1 => times[n / 2],
        n => 0.5 * (times[n / 2 - 1] + times[n / 2]),
    };
    outln!(
        "time: {wall:.1} s wall, median {median:.2} s per case (all attempts; not stored in \
         the file)"
    )
}

#[cfg(test)]
mod tests {
    use super::parse_shard;

    #[test]
    fn shards_parse_and_bad_ones_are_refused() {
        assert_eq!(parse_shard("0/4"), Ok((0, 4)));
        assert_eq!(parse_shard("3/4"), Ok((3, 4)));
        assert_eq!(parse_shard("0/1"), Ok((0, 1)));
        for bad in ["4/4", "1/0", "0/0", "a/2", "2", "-1/3", "1/-3"] {
            assert!(parse_shard(bad).is_err(), "{bad}");
        }
    }
}
