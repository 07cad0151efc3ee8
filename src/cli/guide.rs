//! `rov-oc guide SCENARIO --method los|ilos|alos|oc|plan [--params FILE] [--db FILE] [--kappa K]
//! [--time T] [--rung legs|refined] [--no-replan] [--nav truth|ekf] [--csv FILE]
//! [--entries-csv FILE] [--plot FILE.svg] [--json]`: fly a
//! scenario (or a QGroundControl / UUV Simulator mission file) with the nonlinear 6-DOF model of
//! the vehicle as the plant and report the run.
//!
//! A scenario with `[[obstacle]]` tables is flown with the method wrapped in Algorithm 3
//! ([`rov_oc::guidance::avoid::Avoid`], unless `avoidance.enabled = false`); collisions end the
//! run. `--nav ekf` runs guidance and autopilots on the EKF estimate
//! ([`rov_oc::guidance::mission`], "Navigation in the loop").

use super::common::{load_scenario, method_parser, print_json, vehicle};
use super::output::{claim_stdout, Output};
use super::output::{out, outln};
use super::plan_args::{plan_lines, PlanArgs};
use super::CliResult;
use rov_oc::db::format::Database;
use rov_oc::guidance::method::Method;
use rov_oc::guidance::oc::DEFAULT_DISTANCE_KAPPA;
use rov_oc::report::{
    entries_csv, mission_figure, write_mission_csv, EntryReport, Marks, MissionSummary,
};
use rov_oc::scenario::{Flight, FlySettings, NavMode, Scenario};
use rov_oc::vehicle::VehicleParams;
use std::path::PathBuf;

/// Arguments of `rov-oc guide`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:
  rov-oc guide mission.toml                                  LOS, text summary
  rov-oc guide mission.toml --method oc --plot run.svg --csv run.csv
  rov-oc guide mission.toml --method oc --params my_rov.toml --db my_rov.rovdb
  rov-oc guide mission.toml --nav ekf --json                 on the EKF estimate, JSON summary
  rov-oc guide survey.plan --method oc                       a QGroundControl mission as it is
  rov-oc guide mission.toml --method plan --time 400         the mission planned for 400 s

A scenario is a TOML file: [initial] position = [x, y, z] (m, NED, z = depth), heading_deg;
[route] waypoints = [[x, y], ...] or [[x, y, z], ...], cruise_speed (m/s), acceptance_radius
(m); optional [final] u, w, psi_deg, [current] velocity, [[obstacle]] center/radius or
vertices, [nav], [vehicle] (file = \"my_rov.toml\" and/or fields to change). `rov-oc import`
writes one with every table. The CSV has one row per record step; its header names the unit of
every column (t_s, x_m, psi_deg, u_mps, t1_n, energy_j, ...).")]
pub struct Args {
    /// The scenario file (TOML), or a mission file: QGroundControl `.plan` or `QGC WPL`, UUV
    /// Simulator `.yaml` (imported as `rov-oc import` does).
    pub scenario: PathBuf,
    /// Guidance method.
    #[arg(long, default_value = "los", value_parser = method_parser())]
    pub method: Method,
    /// The vehicle: a preset (bluerov2-heavy, dst-r100-4) or a parameter file (TOML or JSON, as `rov-oc params` prints it) instead of
    /// the scenario's `[vehicle]` (default: the DST-R-100-4).
    #[arg(long, value_name = "NAME|FILE")]
    pub params: Option<PathBuf>,
    /// Write the time series as CSV to this file.
    #[arg(long, value_name = "FILE", alias = "out")]
    pub csv: Option<PathBuf>,
    /// Write an SVG figure (top view, depth, speeds, heading, yaw rate, thrusts) to this file.
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
    /// Database for `--method oc`: a file, or `default` (the embedded default), `thesis` (the
    /// thesis' 135 cases of Eq 5.30, embedded) or `bluerov2-heavy` (the thesis' cases built for
    /// that preset, embedded); built for the vehicle flown. Default: the embedded one built for
    /// the vehicle (`bluerov2-heavy` for that preset, else `default`).
    #[arg(long, value_name = "FILE")]
    pub db: Option<PathBuf>,
    /// Distance constant kappa of Algorithm 2 (> 1; default 2.2, Sec 5.3.4), for `--method oc`.
    #[arg(long, value_name = "K")]
    pub kappa: Option<f64>,
    /// Write the database entries used by `--method oc` (start time, key) as CSV to this file.
    #[arg(long, value_name = "FILE", alias = "entries")]
    pub entries_csv: Option<PathBuf>,
    /// Navigation: the true state, or the EKF of Chapter 6 on the scenario's `[nav]` sensors.
    #[arg(long, value_enum, default_value = "truth")]
    pub nav: Nav,
    /// The planned method's flags.
    #[command(flatten)]
    pub plan: PlanArgs,
}

/// The navigation guidance and autopilots run on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Nav {
    /// The true state.
    Truth,
    /// The EKF estimate (Chapter 6).
    Ekf,
}

impl From<Nav> for NavMode {
    fn from(n: Nav) -> Self {
        match n {
            Nav::Truth => NavMode::Truth,
            Nav::Ekf => NavMode::Ekf,
        }
    }
}

/// Load `--db FILE`, an embedded database by name (`--db thesis`, `--db default`, `--db
/// bluerov2-heavy`; a file of that name is `./thesis`), or without `--db` the embedded one built
/// for `vehicle` ([`rov_oc::db::embedded::database_for`]: a preset's, else the default;
/// docs/decisions.md, D115).
pub fn load_database(
    path: Option<&PathBuf>,
    vehicle: &rov_oc::vehicle::VehicleParams,
) -> Result<std::borrow::Cow<'static, Database>, Box<dyn std::error::Error>> {
    let named = path
        .and_then(|p| p.to_str())
        .and_then(rov_oc::db::embedded::named_database);
    Ok(match (named, path) {
        (Some(db), _) => std::borrow::Cow::Borrowed(db?),
        (None, Some(p)) => std::borrow::Cow::Owned(Database::read(p)?),
        (None, None) => std::borrow::Cow::Borrowed(rov_oc::db::embedded::database_for(vehicle)?),
    })
}

/// `--kappa`, checked before any work ([`rov_oc::scenario::flight::check_kappa`], the flag
/// named).
pub fn check_kappa(kappa: f64) -> Result<f64, Box<dyn std::error::Error>> {
    Ok(rov_oc::scenario::flight::check_kappa(kappa).map_err(|e| format!("--{e}"))?)
}

/// The methods that fly a database, as `--method a|b`.
fn database_methods() -> String {
    let m: Vec<&str> = Method::ALL
        .into_iter()
        .filter(|m| m.uses_database())
        .map(Method::name)
        .collect();
    format!("--method {}", m.join("|"))
}

/// The flags that apply to the methods that fly a database only (`--method oc`), refused with
/// any other method; `--method plan`'s flags with any other method.
fn check_method_flags(a: &Args) -> Result<(), String> {
    let plan = a.plan.given();
    if a.method != Method::Plan && !plan.is_empty() {
        return Err(format!(
            "{} apply to --method plan only (the method is {})",
            plan.join(", "),
            a.method.name()
        ));
    }
    if a.method.uses_database() {
        return Ok(());
    }
    let given: Vec<&str> = [
        ("--db", a.db.is_some()),
        ("--kappa", a.kappa.is_some()),
        ("--entries-csv", a.entries_csv.is_some()),
    ]
    .iter()
    .filter(|(_, on)| *on)
    .map(|(f, _)| *f)
    .collect();
    if given.is_empty() {
        return Ok(());
    }
    let (verb, them) = if given.len() == 1 {
        ("applies", "it")
    } else {
        ("apply", "them")
    };
    let db = database_methods();
    Err(format!(
        "{} {verb} to {db} only (the method is {}): drop {them} or use {db}",
        given.join(", "),
        a.method.name(),
    ))
}

/// The output flags, checked before the run (`-` is stdout, [`super::output`]).
struct Outputs {
    csv: Option<Output>,
    plot: Option<Output>,
    entries_csv: Option<Output>,
}

impl Outputs {
    fn of(a: &Args) -> Result<Self, String> {
        let o = Self {
            csv: Output::optional("--csv", a.csv.as_ref())?,
            plot: Output::optional("--plot", a.plot.as_ref())?,
            entries_csv: Output::optional("--entries-csv", a.entries_csv.as_ref())?,
        };
        claim_stdout(
            &[o.csv.as_ref(), o.plot.as_ref(), o.entries_csv.as_ref()],
            a.json.then_some("--json"),
        )?;
        Ok(o)
    }

    /// Write every requested output of the flight `f` of `s`; the first error, after trying
    /// them all.
    fn write(&self, s: &Scenario, f: &Flight) -> std::io::Result<()> {
        let step = s.sim.dt;
        let mut first = Ok(());
        if let Some(o) = &self.entries_csv {
            first = first.and(o.write(entries_csv(&entry_reports(s, f)).as_bytes(), "CSV"));
        }
        if let Some(o) = &self.csv {
            let csv = write_mission_csv(s, &f.result, step);
            first = first.and(o.write(csv.as_bytes(), "CSV"));
        }
        if let Some(o) = &self.plot {
            let marks = Marks {
                entry_starts: f.log.entries().iter().map(|u| u.t).collect(),
            };
            let svg = mission_figure(s, f.method.name(), &f.result, &marks);
            first = first.and(o.write(svg.as_bytes(), "SVG"));
        }
        first
    }
}

/// The database entries the flight `f` of `s` flew, as reported.
fn entry_reports(s: &Scenario, f: &Flight) -> Vec<EntryReport> {
    let step = s.sim.dt;
    f.log
        .entries()
        .iter()
        .map(|u| EntryReport::new(u, step))
        .collect()
}

/// Print the summary of the flight `f` of `s` with the vehicle `params` (text, or JSON with
/// `json`).
fn print_summary(s: &Scenario, params: &VehicleParams, f: &Flight, json: bool) -> CliResult {
    let summary = MissionSummary::of_flight(s, f);
    let with_db = f.method.uses_database();
    if json {
        let mut v = serde_json::to_value(&summary)?;
        v["vehicle"] = params.name.clone().into();
        if let rov_oc::scenario::MethodLog::Plan(l) = &f.log {
            v["plan"] = serde_json::to_value(l)?;
        } else if with_db {
            v["entries_used"] = serde_json::to_value(entry_reports(s, f))?;
            v["fallbacks"] = serde_json::to_value(f.log.fallbacks())?;
        }
        return print_json(v);
    }
    out!("{}", summary.to_text())?;
    outln!("vehicle    {}", params.name)?;
    if let rov_oc::scenario::MethodLog::Plan(l) = &f.log {
        for line in plan_lines(l) {
            outln!("{line}")?;
        }
    } else if with_db {
        outln!(
            "entries    {} flown from the database",
            f.log.entries().len()
        )?;
        for line in f.log.fallbacks() {
            outln!("fallback   {line}")?;
        }
    }
    Ok(())
}

/// Run `rov-oc guide`: arguments and outputs are checked before the run; the outputs are
/// written before the summary is printed, so a closed stdout cannot lose them.
pub fn run(a: Args) -> CliResult {
    check_method_flags(&a)?;
    let outputs = Outputs::of(&a)?;
    let s = load_scenario(&a.scenario)?;
    let params = vehicle(a.params.as_ref(), Some(&s))?;
    let kappa = check_kappa(a.kappa.unwrap_or(DEFAULT_DISTANCE_KAPPA))?;
    let db = match a.method.uses_database() {
        true => Some(load_database(a.db.as_ref(), &params)?),
        false => None,
    };
    let mut how = FlySettings::new(a.method, &params)
        .with_nav(NavMode::from(a.nav))
        .with_kappa(kappa)
        .with_plan(a.plan.options()?);
    how.db = db.as_deref();
    let f = rov_oc::scenario::fly(&s, &how)?;
    let written = outputs.write(&s, &f);
    let printed = print_summary(&s, &params, &f, a.json);
    written?;
    printed
}
