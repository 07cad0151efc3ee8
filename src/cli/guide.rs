//! `rov-oc guide SCENARIO --method los [--out FILE.csv] [--plot FILE.svg] [--json]`: fly a
//! scenario with the nonlinear 6-DOF model as the plant and report the run.

use super::CliResult;
use crate::guidance::los::LosGuidance;
use crate::guidance::mission::run_scenario;
use crate::report::{mission_figure, write_csv, MissionSummary};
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
}

/// Run `rov-oc guide`.
pub fn run(a: Args) -> CliResult {
    let s = Scenario::from_file(&a.scenario)?;
    let result = match a.method {
        Method::Los => run_scenario(&s, &mut LosGuidance::from_scenario(&s)),
    };
    let summary = MissionSummary::new(&s, a.method.name(), &result);
    if let Some(p) = &a.out {
        crate::atomic::write_atomic(p, write_csv(&result.log).as_bytes())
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
