//! `rov-oc db info|show|verify|merge`: inspect, check and join database files. `FILE` defaults
//! to the database embedded in the binary.

use super::common::print_json;
use super::output::{claim_stdout, Output};
use super::output::{out, outln};
use super::CliResult;
use rov_oc::db::container;
use rov_oc::db::embedded::NAMED;
use rov_oc::db::format::{Database, Entry, EntryStatus, Header};
use rov_oc::db::{merge, mesh, DbError};
use rov_oc::ocp::describe::describe;
use rov_oc::ocp::problem::OcpSettings;
use rov_oc::ocp::solve::Solution;
use rov_oc::report::ocp::{ProblemReport, SolutionReport};
use serde_json::json;
use std::borrow::Cow;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Arguments of `rov-oc db`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:
  rov-oc db info                                   the embedded database
  rov-oc db info my_rov.rovdb --json
  rov-oc db show --case d=40,psi=45,ui=0.65,uf=0   one entry (or --case 17, a flat index)
  rov-oc db verify part-3.rovdb
  rov-oc db merge --out dense.rovdb part-*.rovdb   join the shards of build-db --shard")]
pub struct Args {
    /// What to do.
    #[command(subcommand)]
    pub command: DbCommand,
}

/// The `db` subcommands.
#[derive(Debug, clap::Subcommand)]
pub enum DbCommand {
    /// Print the header (settings, grid, vehicle), the counts by status and the checksum.
    Info(InfoArgs),
    /// Print one entry: boundary conditions, schedule, costs, terminal state.
    Show(ShowArgs),
    /// Check framing, checksum, decoding and consistency; exit code 1 on failure.
    Verify(VerifyArgs),
    /// Join shard files (`build-db --shard K/N`) into one database.
    Merge(MergeArgs),
    /// The mesh check: each entry's energy against the same grid built with its intervals
    /// halved; exit code 1 if any changes by 0.5 % or more.
    MeshCheck(MeshCheckArgs),
}

/// Arguments of `rov-oc db mesh-check`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:
  rov-oc build-db --grid thesis --settings halved.toml --out halved.rovdb
  rov-oc db mesh-check thesis halved.rovdb

where halved.toml halves the thesis database's mesh:
  [ocp.shooting]
  max_interval = 1.0
  min_intervals = 80

FINE must be the same grid built with every interval halved: max_interval halved and
min_intervals doubled (on top of COARSE's own settings, `rov-oc db info --json`).")]
pub struct MeshCheckArgs {
    /// The database (a file, `default`, `thesis` or `bluerov2-heavy`).
    pub coarse: PathBuf,
    /// The same grid built on the halved mesh.
    pub fine: PathBuf,
    /// Print every entry's energies as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `rov-oc db info`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:
  rov-oc db info                       the embedded database
  rov-oc db info my_rov.rovdb --json   settings, grid and vehicle as JSON")]
pub struct InfoArgs {
    /// Database file, or `default` / `thesis` / `bluerov2-heavy` for an embedded one (default:
    /// the default).
    pub file: Option<PathBuf>,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `rov-oc db show`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:
  rov-oc db show --case d=40,psi=45,ui=0.65,uf=0          by its grid values
  rov-oc db show my_rov.rovdb --case 17 --json            by its flat index, as JSON")]
pub struct ShowArgs {
    /// Database file, or `default` / `thesis` / `bluerov2-heavy` for an embedded one (default:
    /// the default).
    pub file: Option<PathBuf>,
    /// The case: `d=40,psi=45,ui=0.65,uf=0` or a flat index.
    #[arg(long = "case", value_name = "KEY")]
    pub case: String,
    /// Print JSON with everything needed to pose the same problem in another tool.
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `rov-oc db verify`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:
  rov-oc db verify                     the embedded database
  rov-oc db verify part-3.rovdb        a shard before merging it")]
pub struct VerifyArgs {
    /// Database file, or `default` / `thesis` / `bluerov2-heavy` for an embedded one (default:
    /// the default).
    pub file: Option<PathBuf>,
}

/// Arguments of `rov-oc db merge`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:
  rov-oc db merge --out dense.rovdb part-*.rovdb     the shards of build-db --shard K/N

The shards must come from the same grid, settings, seed and vehicle and not overlap; the
result is byte-identical to a single build.")]
pub struct MergeArgs {
    /// Output file (written atomically; `-`: stdout).
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
    /// The shard files.
    #[arg(required = true, value_name = "SHARD")]
    pub shards: Vec<PathBuf>,
}

/// Run `rov-oc db ...`.
pub fn run(a: Args) -> CliResult {
    match a.command {
        DbCommand::Info(a) => info(a),
        DbCommand::Show(a) => show(a),
        DbCommand::Verify(a) => verify(a),
        DbCommand::Merge(a) => merge_files(a),
        DbCommand::MeshCheck(a) => mesh_check(a),
    }
}

/// A database's bytes and the name errors use.
struct Source {
    name: String,
    bytes: Cow<'static, [u8]>,
}

/// `FILE`, an embedded database by name ([`NAMED`]), or the embedded default.
fn source(file: Option<&Path>) -> Result<Source, DbError> {
    let path = file.unwrap_or(Path::new("default"));
    if let Some((_, bytes, name)) = NAMED.iter().find(|(n, _, _)| path.to_str() == Some(*n)) {
        return Ok(Source {
            name: (*name).into(),
            bytes: Cow::Borrowed(bytes),
        });
    }
    Ok(Source {
        name: path.display().to_string(),
        bytes: Cow::Owned(container::read_file_bytes(path)?),
    })
}

/// Entries by status: `(good, failed, missing)`.
fn counts(db: &Database) -> (usize, usize, usize) {
    let good = db.good_count();
    let failed = db.entries.len() - good;
    let expected = match db.header.shard {
        Some((k, n)) => db.header.grid.shard(k, n).len(),
        None => db.header.grid.len(),
    };
    (good, failed, expected.saturating_sub(db.entries.len()))
}

fn shard_text(s: Option<(usize, usize)>) -> String {
    s.map_or_else(|| "none (whole grid)".into(), |(k, n)| format!("{k}/{n}"))
}

fn list(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|x| x.to_string()).collect();
    format!("[{}]", items.join(", "))
}

fn info(a: InfoArgs) -> CliResult {
    let src = source(a.file.as_deref())?;
    let summary = container::verify(&src.bytes, &src.name)?;
    let db = Database::from_bytes(&src.bytes, &src.name)?;
    if a.json {
        print_json(info_json(&src, &summary, &db))?;
    } else {
        out!("{}", info_text(&src, &summary, &db))?;
    }
    Ok(())
}

/// `db info --json`: the file, its framing and every header setting.
fn info_json(src: &Source, summary: &container::Summary, db: &Database) -> serde_json::Value {
    let h = &db.header;
    let (good, failed, missing) = counts(db);
    json!({
        "file": src.name,
        "file_size_bytes": src.bytes.len(),
        "format_version": summary.version,
        "payload_bytes": summary.payload_len,
        "checksum_sha256": summary.checksum,
        "crate_version": h.crate_version,
        "grid": h.grid,
        "cases": h.grid.len(),
        "shard": h.shard,
        "ocp": h.ocp,
        "ga": h.ga,
        "scp": h.scp,
        "seed": h.seed,
        "retry": h.retry,
        "gains": h.gains,
        "vehicle_name": h.vehicle.name,
        "vehicle_hash": h.vehicle_hash,
        "vehicle": h.vehicle,
        "counts": {
            "entries": db.entries.len(),
            "good": good,
            "failed": failed,
            "missing": missing,
        },
    })
}

/// `db info`: the file, the grid, every setting that made the database and the counts.
fn info_text(src: &Source, summary: &container::Summary, db: &Database) -> String {
    let h = &db.header;
    let (good, failed, missing) = counts(db);
    let mut out = String::new();
    let g = &h.grid;
    let _ = writeln!(
        out,
        "file:           {} ({} bytes)",
        src.name,
        src.bytes.len()
    );
    let _ = writeln!(
        out,
        "format:         version {}, payload {} bytes, SHA-256 {}",
        summary.version, summary.payload_len, summary.checksum
    );
    let _ = writeln!(out, "built by:       rov-oc {}", h.crate_version);
    let _ = writeln!(
        out,
        "grid:           {} cases = distances {} m x headings {} deg x initial speeds {} m/s \
         x final speeds {} m/s",
        g.len(),
        list(&g.distances_m),
        list(&g.headings_deg),
        list(&g.initial_speeds),
        list(&g.final_speeds)
    );
    let _ = writeln!(out, "shard:          {}", shard_text(h.shard));
    ocp_text(&mut out, &h.ocp);
    optimizer_text(&mut out, h);
    let _ = writeln!(
        out,
        "seed:           {} (per case and attempt: SplitMix64 of seed, index, attempt)",
        h.seed
    );
    let _ = writeln!(
        out,
        "retry:          {} attempt(s), GA generations and stall window x{} per retry",
        h.retry.attempts, h.retry.budget_growth
    );
    let _ = writeln!(out, "gains:          {}", gains_summary(h));
    let _ = writeln!(
        out,
        "vehicle:        {} (SHA-256 {})",
        h.vehicle.name, h.vehicle_hash
    );
    let _ = writeln!(
        out,
        "entries:        {}: {good} good, {failed} failed, {missing} missing",
        db.entries.len()
    );
    out
}

/// The OCP lines of `db info`: intervals, step, weights, the `t_f` rule, the tolerance.
fn ocp_text(out: &mut String, o: &OcpSettings) {
    let t = &o.time;
    let _ = writeln!(
        out,
        "OCP:            n = {} intervals, dt = {} s, lambda = {}, S = diag(x {}, y {}, u {}, \
         psi {}), trajectory samples every {} s",
        o.intervals,
        o.dt,
        o.lambda,
        o.weights.position,
        o.weights.position,
        o.weights.speed,
        o.weights.heading,
        o.sample_interval
    );
    let _ = writeln!(
        out,
        "t_f rule:       max(d (1 + {} |turn| / pi) / clamp((u_i + u_f) / 2, {}, {}) m/s, |turn| \
         / {} deg/s) + {} s |u_f - u_i| / u_max, rounded to dt (ocp::problem::final_time)",
        t.turn_allowance,
        t.cruise_min,
        t.cruise_max,
        t.turn_rate.to_degrees(),
        t.accel_time
    );
    let _ = writeln!(
        out,
        "tolerance:      position {} m, heading {} deg, speed {} m/s",
        o.tolerance.position, o.tolerance.heading_deg, o.tolerance.speed
    );
}

/// The optimizer lines of `db info`: the GA and the SCP (interior-point) stage.
fn optimizer_text(out: &mut String, h: &Header) {
    let ga = &h.ga;
    let ip = &h.scp;
    let o = &h.ocp;
    let _ = writeln!(
        out,
        "GA:             population {}, elites {}, crossover fraction {} ({:?}), mutation rate \
         {} scale {} shrink {}, tournament {}, generations <= {}, stall {} at {:e}, fitness \
         limit {:?}",
        ga.population_size,
        ga.elite_count,
        ga.crossover_fraction,
        ga.crossover,
        ga.mutation_rate,
        ga.mutation_scale,
        ga.mutation_shrink,
        ga.tournament_size,
        ga.max_generations,
        ga.stall_generations,
        ga.function_tolerance,
        ga.fitness_limit
    );
    let _ = writeln!(
        out,
        "SCP:            plant {}, h <= {} s, RK4 substeps <= {} s, terminal box {} m / {} deg / \
         {} m/s / {} deg/s, subproblems <= {}, trust radius {} (x T_max, 1 rad, 1 m/s), virtual-control weight {}, \
         tolerance {:e}, defects <= {:e}",
        o.plant.name(),
        o.shooting.max_interval,
        o.shooting.max_substep,
        o.terminal.position,
        o.terminal.heading_deg,
        o.terminal.speed,
        o.terminal.yaw_rate_deg,
        ip.max_iterations,
        ip.initial_radius,
        ip.virtual_weight,
        ip.tolerance,
        ip.defect_tolerance
    );
}

fn gains_summary(h: &Header) -> String {
    let g = &h.gains;
    let one = |name: &str, p: &rov_oc::control::PidGains| {
        format!("{name} kp {} ki {} kd {}", p.kp, p.ki, p.kd)
    };
    [
        one("surge", &g.surge),
        one("sway", &g.sway),
        one("heave", &g.heave),
        one("yaw rate", &g.yaw_rate),
        one("heading", &g.heading),
        one("depth", &g.depth),
    ]
    .join("; ")
}

/// The entry `text` names, or an error listing the valid keys.
fn find_entry<'a>(db: &'a Database, text: &str, file: &str) -> Result<&'a Entry, String> {
    let g = &db.header.grid;
    let key = g.parse_key(text).map_err(|e| {
        format!(
            "{file}: {e}\nvalid keys: d in {}, psi in {}, ui in {}, uf in {} (as \
             d=40,psi=45,ui=0.65,uf=0), or an index 0..={}",
            list(&g.distances_m),
            list(&g.headings_deg),
            list(&g.initial_speeds),
            list(&g.final_speeds),
            g.len().saturating_sub(1)
        )
    })?;
    db.entry(g.index_of(&key)).ok_or_else(|| {
        format!(
            "{file}: case {} is not stored in this file (shard {})",
            g.key_text(&key),
            shard_text(db.header.shard)
        )
    })
}

fn status_text(s: &EntryStatus) -> String {
    match s {
        EntryStatus::Good => "good".into(),
        EntryStatus::Failed { reason } => format!("FAILED ({reason}); never used by look-ups"),
    }
}

fn show(a: ShowArgs) -> CliResult {
    let src = source(a.file.as_deref())?;
    let db = Database::from_bytes(&src.bytes, &src.name)?;
    let e = find_entry(&db, &a.case, &src.name)?;
    if a.json {
        print_json(show_json(&src, &db.header, e))?;
    } else {
        let mut out = String::new();
        show_case(&mut out, &db.header, e);
        show_schedule(&mut out, &e.solution);
        show_result(&mut out, &db.header, &e.solution);
        out!("{out}")?;
    }
    Ok(())
}

/// `db show --json`: the entry with everything needed to pose the same problem elsewhere.
fn show_json(src: &Source, h: &Header, e: &Entry) -> serde_json::Value {
    let g = &h.grid;
    let s = &e.solution;
    let key = g.key_text(&e.key);
    let o = &h.ocp;
    json!({
        "file": src.name,
        "key": key,
        "index": e.index,
        "case": {
            "distance_m": g.distances_m[e.key.distance],
            "heading_deg": g.headings_deg[e.key.heading],
            "initial_speed_mps": g.initial_speeds[e.key.initial_speed],
            "final_speed_mps": g.final_speeds[e.key.final_speed],
        },
        "status": match &e.status {
            EntryStatus::Good => "good",
            EntryStatus::Failed { .. } => "failed",
        },
        "failure_reason": match &e.status {
            EntryStatus::Good => None,
            EntryStatus::Failed { reason } => Some(reason.as_str()),
        },
        "attempts": e.attempts,
        "seed": e.seed,
        "problem": ProblemReport::from(&describe(o, h.vehicle.thrusters.all().thrust_bounds(), s)),
        "built_with": {
            "gains": h.gains,
            "vehicle": h.vehicle,
            "vehicle_hash": h.vehicle_hash,
            "ga": h.ga,
            "scp": h.scp,
            "ga_schedule": {
                "intervals": o.intervals,
                "dt_s": o.dt,
                "lambda": o.lambda,
                "weights": o.weights,
                "layout": "[u_1..u_n (m/s), psi_1..psi_n (rad)], linear between the interval centres",
            },
            "time_rule": o.time,
        },
        "solution": SolutionReport::from(s),
    })
}

/// The case, its status and its boundary conditions.
fn show_case(out: &mut String, h: &Header, e: &Entry) {
    let g = &h.grid;
    let s = &e.solution;
    let key = g.key_text(&e.key);
    let _ = writeln!(out, "case:       {key} (index {} of {})", e.index, g.len());
    let _ = writeln!(out, "status:     {}", status_text(&e.status));
    let _ = writeln!(out, "attempts:   {}, GA seed {}", e.attempts, e.seed);
    let _ = writeln!(
        out,
        "from:       x {:.3} m, y {:.3} m, u {:.3} m/s, psi {:.3} deg",
        s.from.x,
        s.from.y,
        s.from.u,
        s.from.psi.to_degrees()
    );
    let _ = writeln!(
        out,
        "to:         x {:.3} m, y {:.3} m, u {:.3} m/s, psi {:.3} deg",
        s.to.x,
        s.to.y,
        s.to.u,
        s.to.psi.to_degrees()
    );
}

/// The horizon and the optimal commands, each held over its interval.
fn show_schedule(out: &mut String, s: &Solution) {
    let _ = writeln!(
        out,
        "t_f:        {:.2} s, n = {} intervals of {:.3} s, plant {}",
        s.t_f,
        s.intervals,
        s.interval,
        s.plant.name()
    );
    let _ = writeln!(out, "optimal commands (each held over its interval):");
    let n = s.commands.first().map_or(0, |c| c.len());
    let names: String = (1..=n)
        .map(|i| format!("  {:>8}", format!("T{i} (N)")))
        .collect();
    let _ = writeln!(out, "  {:>4}  {:>8}{names}", "k", "t (s)");
    for (k, c) in s.commands.iter().enumerate() {
        let values: String = c.iter().map(|v| format!("  {v:>8.3}")).collect();
        let _ = writeln!(out, "  {:>4}  {:>8.2}{values}", k, k as f64 * s.interval);
    }
}

/// Costs, energy, terminal state and error against the tolerance.
fn show_result(out: &mut String, h: &Header, s: &Solution) {
    let _ = writeln!(
        out,
        "energy:     {:.3} J; GA closed loop {:.3} J (cost {:.4}, {} generations, {} \
         evaluations, {:?}); SCP {} in {} subproblems ({} accepted, {} clarabel iterations)",
        s.energy,
        s.ga.energy,
        s.ga.cost,
        s.ga.generations,
        s.ga.evaluations,
        s.ga.stop,
        s.scp.status,
        s.scp.iterations,
        s.scp.accepted,
        s.scp.qp_iterations
    );
    let _ = writeln!(
        out,
        "terminal:   x {:.4} m, y {:.4} m, u {:.4} m/s, psi {:.4} deg",
        s.terminal.x,
        s.terminal.y,
        s.terminal.u,
        s.terminal.psi.to_degrees()
    );
    let _ = writeln!(
        out,
        "error:      position {:.4} m, heading {:.4} deg, speed {:.4} m/s ({:?}; tolerance {} m, \
         {} deg, {} m/s)",
        s.error.position,
        s.error.heading_deg,
        s.error.surge,
        s.outcome,
        h.ocp.tolerance.position,
        h.ocp.tolerance.heading_deg,
        h.ocp.tolerance.speed
    );
}

fn verify(a: VerifyArgs) -> CliResult {
    let src = source(a.file.as_deref())?;
    let summary = container::verify(&src.bytes, &src.name)?;
    let db = Database::from_bytes(&src.bytes, &src.name)?;
    let (good, failed, missing) = counts(&db);
    outln!(
        "OK {}: format version {}, SHA-256 {}, {} entries ({good} good, {failed} failed, \
         {missing} missing) of a {}-case grid, shard {}",
        src.name,
        summary.version,
        summary.checksum,
        db.entries.len(),
        db.header.grid.len(),
        shard_text(db.header.shard)
    )?;
    Ok(())
}

fn merge_files(a: MergeArgs) -> CliResult {
    let out = Output::new("--out", &a.out)?;
    claim_stdout(&[Some(&out)], None)?;
    let mut parts = Vec::with_capacity(a.shards.len());
    for p in &a.shards {
        parts.push((p.display().to_string(), Database::read(p)?));
    }
    let db = merge::merge(&parts)?;
    out.write(&db.to_bytes()?, "the database")?;
    let (good, failed, _) = counts(&db);
    outln!(
        "merged {} file(s) into {}: {} entries ({good} good, {failed} failed)",
        parts.len(),
        out.name(),
        db.entries.len()
    )?;
    Ok(())
}

/// `db mesh-check`: the relative energy change of each entry when its intervals are halved,
/// the median, the largest and how many reach [`mesh::MESH_TOLERANCE`].
fn mesh_check(a: MeshCheckArgs) -> CliResult {
    let load = |p: &Path| -> Result<Database, DbError> {
        let src = source(Some(p))?;
        Database::from_bytes(&src.bytes, &src.name)
    };
    let (coarse, fine) = (load(&a.coarse)?, load(&a.fine)?);
    let changes = mesh::energy_changes(&coarse, &fine)?;
    let mut rel: Vec<f64> = changes.iter().map(|c| c.relative().abs()).collect();
    rel.sort_by(f64::total_cmp);
    let median = rel.get(rel.len() / 2).copied().unwrap_or(0.0);
    let worst = changes
        .iter()
        .max_by(|x, y| x.relative().abs().total_cmp(&y.relative().abs()));
    let over: Vec<&mesh::EnergyChange> = (changes.iter())
        .filter(|c| c.relative().abs() >= mesh::MESH_TOLERANCE)
        .collect();
    if a.json {
        let rows: Vec<serde_json::Value> = (changes.iter())
            .map(|c| {
                json!({"index": c.index, "key": c.key, "intervals": c.intervals,
                "coarse_energy_j": c.coarse, "fine_energy_j": c.fine, "relative": c.relative()})
            })
            .collect();
        print_json(
            json!({"compared": changes.len(), "median_abs_relative": median,
            "over_tolerance": over.len(), "tolerance": mesh::MESH_TOLERANCE, "entries": rows}),
        )?;
    } else {
        outln!(
            "{} entries compared: |dE/E| median {:.3} %, {} at or above {} %",
            changes.len(),
            100.0 * median,
            over.len(),
            100.0 * mesh::MESH_TOLERANCE
        )?;
        if let Some(w) = worst {
            outln!(
                "largest: {} ({} intervals): {:.2} J -> {:.2} J ({:+.3} %)",
                w.key,
                w.intervals,
                w.coarse,
                w.fine,
                100.0 * w.relative()
            )?;
        }
    }
    if over.is_empty() {
        Ok(())
    } else {
        let keys: Vec<&str> = over.iter().map(|c| c.key.as_str()).collect();
        Err(format!("the mesh is too coarse for: {}", keys.join(", ")).into())
    }
}
