//! `rov-oc guide SCENARIO --method los [--nav truth|ekf] [--out FILE.csv] [--plot FILE.svg]
//! [--json]`: fly a scenario with the nonlinear 6-DOF model as the plant and report the run.
//!
//! A scenario with `[[obstacle]]` tables is flown with the method wrapped in Algorithm 3
//! ([`crate::guidance::avoid::Avoid`], unless `avoidance.enabled = false`); collisions end the
//! run. `--nav ekf` runs guidance and autopilots on the EKF estimate
//! ([`crate::guidance::mission`], "Navigation in the loop").

use super::CliResult;
use crate::guidance::avoid::{Avoid, Episode};
use crate::guidance::los::LosGuidance;
use crate::guidance::mission::{run_scenario_with, MissionResult, NavMode};
use crate::guidance::Guidance;
use crate::report::{mission_figure, write_mission_csv, MissionSummary};
use crate::scenario::Scenario;
use std::path::PathBuf;

/// The guidance method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Method {
    /// Line-of-sight waypoint guidance (Sec 5.2).
    Los,
}

impl Method {
    /// The method's name as printed.
    pub fn name(self) -> &'static str {
        match self {
            Method::Los => "los",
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

/// Fly guidance `g` through scenario `s` on the navigation `nav`: wrapped in Algorithm 3 when
/// the scenario has obstacles (unless `avoidance.enabled = false`). Returns the run, Algorithm
/// 3's episodes and the guidance (to read what it logged).
pub fn fly<G: Guidance>(
    s: &Scenario,
    g: G,
    nav: NavMode,
) -> Result<(MissionResult, Vec<Episode>, G), Box<dyn std::error::Error>> {
    if !s.obstacles.is_empty() && s.avoidance.enabled {
        let mut w = Avoid::from_scenario(g, s);
        let r = run_scenario_with(s, &mut w, nav)?;
        let episodes = w.episodes().to_vec();
        Ok((r, episodes, w.into_inner()))
    } else {
        let mut g = g;
        let r = run_scenario_with(s, &mut g, nav)?;
        Ok((r, Vec::new(), g))
    }
}

/// Run `rov-oc guide`.
pub fn run(a: Args) -> CliResult {
    let s = Scenario::from_file(&a.scenario)?;
    let nav = NavMode::from(a.nav);
    let (result, episodes, _) = match a.method {
        Method::Los => fly(&s, LosGuidance::from_scenario(&s), nav)?,
    };
    let summary = MissionSummary::new(&s, a.method.name(), &result).with_episodes(&episodes);
    if let Some(p) = &a.out {
        crate::atomic::write_atomic(p, write_mission_csv(&result).as_bytes())
            .map_err(|e| format!("{}: cannot write CSV: {e}", p.display()))?;
    }
    if let Some(p) = &a.plot {
        crate::atomic::write_atomic(p, mission_figure(&s, &result).as_bytes())
            .map_err(|e| format!("{}: cannot write SVG: {e}", p.display()))?;
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        print!("{}", summary.to_text());
    }
    Ok(())
}
