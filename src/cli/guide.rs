//! `rov-oc guide SCENARIO --method los|ilos|alos|oc [--params FILE] [--db FILE] [--kappa K]
//! [--nav truth|ekf] [--csv FILE] [--entries-csv FILE] [--plot FILE.svg] [--json]`: fly a
//! scenario (or a QGroundControl / UUV Simulator mission file) with the nonlinear 6-DOF model of
//! the vehicle as the plant and report the run.
//!
//! A scenario with `[[obstacle]]` tables is flown with the method wrapped in Algorithm 3
//! ([`rov_oc::guidance::avoid::Avoid`], unless `avoidance.enabled = false`); collisions end the
//! run. `--nav ekf` runs guidance and autopilots on the EKF estimate
//! ([`rov_oc::guidance::mission`], "Navigation in the loop").

use super::common::{load_scenario, print_json, vehicle};
use super::output::{claim_stdout, Output};
use super::output::{out, outln};
use super::CliResult;
use rov_oc::db::format::Database;
use rov_oc::db::lookup::Lookup;
use rov_oc::guidance::approach::ApproachStatus;
use rov_oc::guidance::avoid::Episode;
use rov_oc::guidance::ilos::Steering;
use rov_oc::guidance::mission::MissionResult;
use rov_oc::guidance::oc::{EntryUse, OcGuidance};
use rov_oc::guidance::Guidance;
use rov_oc::report::{
    entries_csv, mission_figure, write_mission_csv, EntryReport, Marks, MissionSummary,
};
use rov_oc::scenario::{NavMode, Scenario};
use rov_oc::vehicle::VehicleParams;
use std::path::PathBuf;

/// The guidance method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Method {
    /// Line-of-sight waypoint guidance (Sec 5.2).
    Los,
    /// Integral line-of-sight path following along the legs.
    Ilos,
    /// Adaptive line-of-sight path following along the legs.
    Alos,
    /// Optimal-control waypoint guidance on database look-ups (Sec 5.3.3-5.3.5, Algorithm 2).
    Oc,
}

impl Method {
    /// The library's method.
    pub fn method(self) -> rov_oc::guidance::method::Method {
        use rov_oc::guidance::method::Method as M;
        match self {
            Method::Los => M::Los,
            Method::Ilos => M::Ilos,
            Method::Alos => M::Alos,
            Method::Oc => M::Oc,
        }
    }

    /// The method's name as printed.
    pub fn name(self) -> &'static str {
        self.method().name()
    }
}

/// Arguments of `rov-oc guide`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:
  rov-oc guide mission.toml                                  LOS, text summary
  rov-oc guide mission.toml --method oc --plot run.svg --csv run.csv
  rov-oc guide mission.toml --method oc --params my_rov.toml --db my_rov.rovdb
  rov-oc guide mission.toml --nav ekf --json                 on the EKF estimate, JSON summary
  rov-oc guide survey.plan --method oc                       a QGroundControl mission as it is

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
    #[arg(long, value_enum, default_value = "los")]
    pub method: Method,
    /// The vehicle: a parameter file (TOML or JSON, as `rov-oc params` prints it) instead of
    /// the scenario's `[vehicle]` (default: the DST-R-100-4).
    #[arg(long, value_name = "FILE")]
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
    /// Database for `--method oc` (default: the embedded one, built for the DST-R-100-4); it
    /// must have been built for the vehicle flown.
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

/// Fly guidance `g` through scenario `s` with the vehicle `params` on the navigation `nav`:
/// wrapped in Algorithm 3 when the scenario has obstacles (unless `avoidance.enabled = false`).
/// Returns the run, Algorithm 3's episodes and the guidance (to read what it logged).
pub fn fly<G: Guidance>(
    s: &Scenario,
    params: &VehicleParams,
    g: G,
    nav: NavMode,
) -> Result<(MissionResult, Vec<Episode>, G), Box<dyn std::error::Error>> {
    let f = rov_oc::scenario::fly(s, params, g, nav)?;
    Ok((f.result, f.episodes, f.guidance))
}

/// Sec 5.3.4's kappa.
pub const DEFAULT_KAPPA: f64 = 2.2;

/// Load `--db FILE` or the embedded database.
pub fn load_database(
    path: Option<&PathBuf>,
) -> Result<std::borrow::Cow<'static, Database>, Box<dyn std::error::Error>> {
    Ok(match path {
        Some(p) => std::borrow::Cow::Owned(Database::read(p)?),
        None => std::borrow::Cow::Borrowed(rov_oc::db::embedded::default_database()?),
    })
}

/// `--kappa`, checked: Algorithm 2's distance constant must exceed 1.
pub fn check_kappa(kappa: f64) -> Result<f64, Box<dyn std::error::Error>> {
    if !(kappa.is_finite() && kappa > 1.0) {
        return Err(
            format!("--kappa {kappa}: must be a number greater than 1 (Algorithm 2)").into(),
        );
    }
    Ok(kappa)
}

/// An OC run: the mission, Algorithm 3's episodes, the database entries used and the fallbacks
/// to LOS.
pub struct OcRun {
    /// The mission.
    pub result: MissionResult,
    /// Obstacle-avoidance episodes.
    pub episodes: Vec<Episode>,
    /// Database entries flown.
    pub uses: Vec<EntryUse>,
    /// Fallbacks to LOS.
    pub fallbacks: Vec<String>,
    /// The final approach's status (with `psi_f`, outside the pitch plane).
    pub approach: Option<ApproachStatus>,
}

/// Fly `s` with the vehicle `params`, OC guidance on `db` and navigation `nav`.
pub fn fly_oc(
    s: &Scenario,
    params: &VehicleParams,
    db: &Database,
    kappa: f64,
    nav: NavMode,
) -> Result<OcRun, Box<dyn std::error::Error>> {
    let g: OcGuidance = s.oc_guidance(Lookup::for_vehicle(db, params)?, check_kappa(kappa)?);
    let (result, episodes, g) = fly(s, params, g, nav)?;
    Ok(OcRun {
        result,
        episodes,
        uses: g.uses().to_vec(),
        fallbacks: g.fallbacks().to_vec(),
        approach: g.approach_status(),
    })
}

/// Fly `s` with `method` as `rov-oc guide` does (wrapped in Algorithm 3 where the scenario has
/// obstacles, on navigation `nav`); OC flies the database `db` with distance constant `kappa`.
pub fn fly_method(
    s: &Scenario,
    params: &VehicleParams,
    method: rov_oc::guidance::method::Method,
    db: Option<&Database>,
    kappa: f64,
    nav: NavMode,
) -> Result<OcRun, Box<dyn std::error::Error>> {
    if let Some(steering) = Steering::of(method) {
        let (result, episodes, g) = fly(s, params, s.path_guidance(steering), nav)?;
        return Ok(OcRun {
            result,
            episodes,
            uses: Vec::new(),
            fallbacks: Vec::new(),
            approach: g.approach_status(),
        });
    }
    let db = db.ok_or("the OC method needs a database")?;
    fly_oc(s, params, db, kappa, nav)
}

/// The flags that apply to `--method oc` only, refused with any other method.
fn check_method_flags(a: &Args) -> Result<(), String> {
    if a.method == Method::Oc {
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
    Err(format!(
        "{} {verb} to --method oc only (the method is {}): drop {them} or use --method oc",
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

    /// Write every requested output of the run on `s`; the first error, after trying them all.
    fn write(&self, s: &Scenario, method: Method, run: &OcRun) -> std::io::Result<()> {
        let step = s.sim.dt;
        let mut first = Ok(());
        if let Some(o) = &self.entries_csv {
            let entries: Vec<EntryReport> =
                run.uses.iter().map(|u| EntryReport::new(u, step)).collect();
            first = first.and(o.write(entries_csv(&entries).as_bytes(), "CSV"));
        }
        if let Some(o) = &self.csv {
            let csv = write_mission_csv(s, &run.result, step);
            first = first.and(o.write(csv.as_bytes(), "CSV"));
        }
        if let Some(o) = &self.plot {
            let marks = Marks {
                entry_starts: run.uses.iter().map(|u| u.t).collect(),
            };
            let svg = mission_figure(s, method.name(), &run.result, &marks);
            first = first.and(o.write(svg.as_bytes(), "SVG"));
        }
        first
    }
}

/// Print the summary of `run` of `s` with the vehicle `params` (text, or JSON with `json`).
fn print_summary(
    s: &Scenario,
    params: &VehicleParams,
    method: Method,
    run: &OcRun,
    json: bool,
) -> CliResult {
    let summary = MissionSummary::new(s, method.name(), &run.result)
        .with_episodes(&run.episodes)
        .with_approach(s, run.approach);
    if json {
        let mut v = serde_json::to_value(&summary)?;
        v["vehicle"] = params.name.clone().into();
        if method == Method::Oc {
            let entries: Vec<EntryReport> = run
                .uses
                .iter()
                .map(|u| EntryReport::new(u, s.sim.dt))
                .collect();
            v["entries_used"] = serde_json::to_value(&entries)?;
            v["fallbacks"] = serde_json::to_value(&run.fallbacks)?;
        }
        return print_json(v);
    }
    out!("{}", summary.to_text())?;
    outln!("vehicle    {}", params.name)?;
    if method == Method::Oc {
        outln!("entries    {} flown from the database", run.uses.len())?;
        for f in &run.fallbacks {
            outln!("fallback   {f}")?;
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
    let nav = NavMode::from(a.nav);
    let kappa = a.kappa.unwrap_or(DEFAULT_KAPPA);
    let db = match a.method {
        Method::Oc => Some(check_kappa(kappa).and_then(|_| load_database(a.db.as_ref()))?),
        _ => None,
    };
    let run = fly_method(&s, &params, a.method.method(), db.as_deref(), kappa, nav)?;
    let written = outputs.write(&s, a.method, &run);
    let printed = print_summary(&s, &params, a.method, &run, a.json);
    written?;
    printed
}
