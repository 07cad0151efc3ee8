//! `rov-oc guide SCENARIO --method los|oc [--params FILE] [--db FILE] [--kappa K]
//! [--nav truth|ekf] [--csv FILE] [--entries-csv FILE] [--plot FILE.svg] [--json]`: fly a
//! scenario (or a QGroundControl / UUV Simulator mission file) with the nonlinear 6-DOF model of
//! the vehicle as the plant and report the run.
//!
//! A scenario with `[[obstacle]]` tables is flown with the method wrapped in Algorithm 3
//! ([`rov_oc::guidance::avoid::Avoid`], unless `avoidance.enabled = false`); collisions end the
//! run. `--nav ekf` runs guidance and autopilots on the EKF estimate
//! ([`rov_oc::guidance::mission`], "Navigation in the loop").

use super::common::{load_scenario, print_json, vehicle};
use super::CliResult;
use rov_oc::db::format::Database;
use rov_oc::db::lookup::Lookup;
use rov_oc::guidance::avoid::Episode;
use rov_oc::guidance::mission::MissionResult;
use rov_oc::guidance::oc::{EntryUse, OcGuidance};
use rov_oc::guidance::Guidance;
use rov_oc::report::{
    entries_csv, mission_figure, write_mission_csv, EntryReport, Marks, MissionSummary,
};
use rov_oc::scenario::{run_scenario_with, NavMode, Scenario};
use rov_oc::vehicle::VehicleParams;
use std::path::PathBuf;

/// The guidance method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Method {
    /// Line-of-sight waypoint guidance (Sec 5.2).
    Los,
    /// Optimal-control waypoint guidance on database look-ups (Sec 5.3.3-5.3.5, Algorithm 2).
    Oc,
}

impl Method {
    /// The method's name as printed.
    pub fn name(self) -> &'static str {
        match self {
            Method::Los => "los",
            Method::Oc => "oc",
        }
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
    /// Distance constant kappa of Algorithm 2 (> 1).
    #[arg(long, default_value_t = DEFAULT_KAPPA)]
    pub kappa: f64,
    /// Write the database entries used by `--method oc` as CSV to this file.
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
    if !s.obstacles.is_empty() && s.avoidance.enabled {
        let mut w = s.avoid(g);
        let r = run_scenario_with(s, params, &mut w, nav)?;
        let episodes = w.episodes().to_vec();
        Ok((r, episodes, w.into_inner()))
    } else {
        let mut g = g;
        let r = run_scenario_with(s, params, &mut g, nav)?;
        Ok((r, Vec::new(), g))
    }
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
    })
}

/// Write `text` to `path` atomically; the error names the file and what it was.
pub fn write_output(path: &std::path::Path, text: &str, what: &str) -> CliResult {
    rov_oc::atomic::write_atomic(path, text.as_bytes())
        .map_err(|e| format!("{}: cannot write {what}: {e}", path.display()).into())
}

/// Fly the method of `a` on `s` with vehicle `params`.
fn fly_method(
    a: &Args,
    s: &Scenario,
    params: &VehicleParams,
) -> Result<OcRun, Box<dyn std::error::Error>> {
    let nav = NavMode::from(a.nav);
    Ok(match a.method {
        Method::Los => {
            let (result, episodes, _) = fly(s, params, s.los_guidance(), nav)?;
            OcRun {
                result,
                episodes,
                uses: Vec::new(),
                fallbacks: Vec::new(),
            }
        }
        Method::Oc => {
            let db = load_database(a.db.as_ref())?;
            fly_oc(s, params, &db, a.kappa, nav)?
        }
    })
}

/// Run `rov-oc guide`.
pub fn run(a: Args) -> CliResult {
    let s = load_scenario(&a.scenario)?;
    let params = vehicle(a.params.as_ref(), Some(&s))?;
    let run = fly_method(&a, &s, &params)?;
    let step = s.sim.dt;
    let summary =
        MissionSummary::new(&s, a.method.name(), &run.result).with_episodes(&run.episodes);
    let entries: Vec<EntryReport> = run.uses.iter().map(|u| EntryReport::new(u, step)).collect();
    if let Some(p) = &a.entries_csv {
        write_output(p, &entries_csv(&entries), "the entries CSV")?;
    }
    if let Some(p) = &a.csv {
        write_output(p, &write_mission_csv(&run.result, step), "the CSV")?;
    }
    if let Some(p) = &a.plot {
        let marks = Marks {
            entry_starts: run.uses.iter().map(|u| u.t).collect(),
        };
        write_output(
            p,
            &mission_figure(&s, a.method.name(), &run.result, &marks),
            "the SVG",
        )?;
    }
    if a.json {
        let mut v = serde_json::to_value(&summary)?;
        v["vehicle"] = params.name.clone().into();
        if a.method == Method::Oc {
            v["entries_used"] = serde_json::to_value(&entries)?;
            v["fallbacks"] = serde_json::to_value(&run.fallbacks)?;
        }
        return print_json(v);
    }
    print!("{}", summary.to_text());
    println!("vehicle    {}", params.name);
    if a.method == Method::Oc {
        println!("entries    {} flown from the database", entries.len());
        for f in &run.fallbacks {
            println!("fallback   {f}");
        }
    }
    Ok(())
}
