//! `rov-oc guide SCENARIO --method los|oc [--db FILE] [--kappa K] [--out FILE.csv]
//! [--entries FILE.csv] [--plot FILE.svg] [--json]`: fly a scenario with the nonlinear 6-DOF model
//! as the plant and report the run.

use super::CliResult;
use crate::db::format::Database;
use crate::db::lookup::Lookup;
use crate::guidance::los::LosGuidance;
use crate::guidance::mission::{run_scenario, MissionResult};
use crate::guidance::oc::{EntryUse, OcConfig, OcGuidance};
use crate::report::{mission_figure, write_csv, MissionSummary};
use crate::scenario::Scenario;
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
}

/// Sec 5.3.4's kappa.
pub const DEFAULT_KAPPA: f64 = 2.2;

/// Load `--db FILE` or the embedded database.
pub fn load_database(
    path: Option<&PathBuf>,
) -> Result<std::borrow::Cow<'static, Database>, Box<dyn std::error::Error>> {
    Ok(match path {
        Some(p) => std::borrow::Cow::Owned(Database::read(p)?),
        None => std::borrow::Cow::Borrowed(crate::db::embedded::default_database()?),
    })
}

/// The OC guidance settings for a scenario, with `--kappa` checked.
pub fn oc_config(s: &Scenario, kappa: f64) -> Result<OcConfig, Box<dyn std::error::Error>> {
    if !(kappa.is_finite() && kappa > 1.0) {
        return Err(
            format!("--kappa {kappa}: must be a number greater than 1 (Algorithm 2)").into(),
        );
    }
    Ok(OcConfig::from_scenario(s, kappa))
}

/// An OC run: the mission, the database entries used and the fallbacks to LOS.
pub type OcRun = (MissionResult, Vec<EntryUse>, Vec<String>);

/// Fly `s` with OC guidance on `db`.
pub fn fly_oc(
    s: &Scenario,
    db: &Database,
    kappa: f64,
) -> Result<OcRun, Box<dyn std::error::Error>> {
    let lookup = Lookup::new(db)?;
    let mut g = OcGuidance::new(
        oc_config(s, kappa)?,
        lookup,
        s.waypoints_ned(),
        s.initial.position[2],
    );
    let r = run_scenario(s, &mut g);
    Ok((r, g.uses().to_vec(), g.fallbacks().to_vec()))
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
    let (result, uses, fallbacks) = match a.method {
        Method::Los => (
            run_scenario(&s, &mut LosGuidance::from_scenario(&s)),
            Vec::new(),
            Vec::new(),
        ),
        Method::Oc => {
            let db = load_database(a.db.as_ref())?;
            fly_oc(&s, &db, a.kappa)?
        }
    };
    let summary = MissionSummary::new(&s, a.method.name(), &result);
    if let Some(p) = &a.entries {
        crate::atomic::write_atomic(p, entries_csv(&uses).as_bytes())
            .map_err(|e| format!("{}: cannot write CSV: {e}", p.display()))?;
    }
    if let Some(p) = &a.out {
        crate::atomic::write_atomic(p, write_csv(&result.log).as_bytes())
            .map_err(|e| format!("{}: cannot write CSV: {e}", p.display()))?;
    }
    if let Some(p) = &a.plot {
        crate::atomic::write_atomic(p, mission_figure(&s, &result).as_bytes())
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
