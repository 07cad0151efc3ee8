//! `rov-oc guide SCENARIO --method los|oc [--db FILE] [--kappa K] [--nav truth|ekf]
//! [--out FILE.csv] [--entries FILE.csv] [--plot FILE.svg] [--json]`: fly a scenario with the
//! nonlinear 6-DOF model as the plant and report the run.
//!
//! A scenario with `[[obstacle]]` tables is flown with the method wrapped in Algorithm 3
//! ([`rov_oc::guidance::avoid::Avoid`], unless `avoidance.enabled = false`); collisions end the
//! run. `--nav ekf` runs guidance and autopilots on the EKF estimate
//! ([`rov_oc::guidance::mission`], "Navigation in the loop").

use super::CliResult;
use rov_oc::db::format::Database;
use rov_oc::db::lookup::Lookup;
use rov_oc::guidance::avoid::Episode;
use rov_oc::guidance::ilos::Steering;
use rov_oc::guidance::mission::MissionResult;
use rov_oc::guidance::oc::{EntryUse, OcGuidance};
use rov_oc::guidance::Guidance;
use rov_oc::report::{mission_figure, write_mission_csv, MissionSummary};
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
pub struct Args {
    /// The scenario file (TOML, see docs/scenario-format.md).
    pub scenario: PathBuf,
    /// Guidance method.
    #[arg(long, value_enum, default_value = "los")]
    pub method: Method,
    /// Write the time series as CSV to this file.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Write an SVG figure (top view, depth, speeds, thrusts) to this file.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
    /// Database for `--method oc` (default: the embedded one).
    #[arg(long)]
    pub db: Option<PathBuf>,
    /// Distance constant kappa of Algorithm 2 (> 1).
    #[arg(long, default_value_t = DEFAULT_KAPPA)]
    pub kappa: f64,
    /// Write the database entries used by `--method oc` (start time, key) as CSV to this file.
    #[arg(long)]
    pub entries: Option<PathBuf>,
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
}

/// Fly `s` with the vehicle `params`, OC guidance on `db` and navigation `nav`.
pub fn fly_oc(
    s: &Scenario,
    params: &VehicleParams,
    db: &Database,
    kappa: f64,
    nav: NavMode,
) -> Result<OcRun, Box<dyn std::error::Error>> {
    let g: OcGuidance = s.oc_guidance(Lookup::new(db)?, check_kappa(kappa)?);
    let (result, episodes, g) = fly(s, params, g, nav)?;
    Ok(OcRun {
        result,
        episodes,
        uses: g.uses().to_vec(),
        fallbacks: g.fallbacks().to_vec(),
    })
}

/// The entries used, as CSV: `t,key,index,mirrored,waypoint,distance,heading_error_deg`.
pub fn entries_csv(uses: &[EntryUse]) -> String {
    let mut o = String::from("t,key,index,mirrored,waypoint,distance,heading_error_deg\n");
    for u in uses {
        o.push_str(&format!(
            "{},\"{}\",{},{},{},{},{}\n",
            u.t, u.key, u.index, u.mirrored, u.waypoint, u.distance, u.heading_error_deg
        ));
    }
    o
}

/// Run `rov-oc guide`.
pub fn run(a: Args) -> CliResult {
    let s = Scenario::from_file(&a.scenario)?;
    let params = VehicleParams::dst_r100_4();
    let nav = NavMode::from(a.nav);
    let OcRun {
        result,
        episodes,
        uses,
        fallbacks,
    } = match a.method {
        Method::Los | Method::Ilos | Method::Alos => {
            let steering = Steering::of(a.method.method()).expect("a path-following method");
            let (result, episodes, _) = fly(&s, &params, s.path_guidance(steering), nav)?;
            OcRun {
                result,
                episodes,
                uses: Vec::new(),
                fallbacks: Vec::new(),
            }
        }
        Method::Oc => {
            let db = load_database(a.db.as_ref())?;
            fly_oc(&s, &params, &db, a.kappa, nav)?
        }
    };
    let summary = MissionSummary::new(&s, a.method.name(), &result).with_episodes(&episodes);
    if let Some(p) = &a.entries {
        rov_oc::atomic::write_atomic(p, entries_csv(&uses).as_bytes())
            .map_err(|e| format!("{}: cannot write CSV: {e}", p.display()))?;
    }
    if let Some(p) = &a.out {
        rov_oc::atomic::write_atomic(p, write_mission_csv(&s, &result).as_bytes())
            .map_err(|e| format!("{}: cannot write CSV: {e}", p.display()))?;
    }
    if let Some(p) = &a.plot {
        rov_oc::atomic::write_atomic(p, mission_figure(&s, a.method.name(), &result).as_bytes())
            .map_err(|e| format!("{}: cannot write SVG: {e}", p.display()))?;
    }
    if a.json {
        let mut v = serde_json::to_value(&summary)?;
        if a.method == Method::Oc {
            v["entries_used"] = serde_json::to_value(&uses)?;
            v["fallbacks"] = serde_json::to_value(&fallbacks)?;
        }
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        print!("{}", summary.to_text());
        if a.method == Method::Oc {
            println!("entries    {} flown from the database", uses.len());
            for f in &fallbacks {
                println!("fallback   {f}");
            }
        }
    }
    Ok(())
}
