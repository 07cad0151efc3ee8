//! `rov-oc import FILE [--format plan|wpl|uuv] [--origin LAT,LON] [--start X,Y,Z]
//! [--cruise-speed U] [--skip-unsupported] [--out SCENARIO.toml] [--json]`: read a mission of
//! QGroundControl or UUV Simulator ([`rov_oc::import`]) and write it as a scenario (to stdout
//! without `--out`); with `--json`, print what was read (and write the scenario only to
//! `--out`). What cannot be flown is listed by its place in the file and its command id, and
//! refused unless `--skip-unsupported`.

use super::common::{print_json, unsupported_error, Error};
use super::output::out;
use super::output::{claim_stdout, Output};
use super::CliResult;
use rov_oc::import::{geodetic, read_mission, Format, ImportOptions};
use std::io::Write as _;
use std::path::PathBuf;

/// The file formats, by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FormatArg {
    /// QGroundControl `.plan` (JSON).
    Plan,
    /// QGroundControl `QGC WPL 110` text.
    Wpl,
    /// UUV Simulator YAML waypoints.
    Uuv,
}

/// Arguments of `rov-oc import`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:
  rov-oc import survey.plan --out survey.toml
  rov-oc import survey.waypoints --origin 60.3946,5.3131 --json
  rov-oc import inspection.yaml --start 0,0,5 --out inspection.toml
  rov-oc guide survey.plan --method oc       (fly a mission file without importing it)

QGroundControl missions give latitude, longitude and altitude: the NED origin is the home
position (or --origin), depth is minus the altitude (ArduSub). UUV Simulator waypoints are
local metres in `world` (ENU) or `world_ned`.")]
pub struct Args {
    /// The mission file.
    pub file: PathBuf,
    /// Its format (default: from the first line or the extension).
    #[arg(long, value_enum)]
    pub format: Option<FormatArg>,
    /// NED origin `LAT,LON` (deg, WGS84), instead of the mission's home position.
    #[arg(long, value_name = "LAT,LON", allow_hyphen_values = true)]
    pub origin: Option<String>,
    /// Start position `X,Y,Z` (m, NED), instead of the home position (or the frame origin) on
    /// the surface.
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    pub start: Option<String>,
    /// Cruise speed (m/s) if the mission sets none.
    #[arg(long, value_name = "M/S")]
    pub cruise_speed: Option<f64>,
    /// Write the scenario without the items that cannot be flown (listed on stderr).
    #[arg(long)]
    pub skip_unsupported: bool,
    /// Write the scenario to this file (`-` or none: stdout; with `--json`, only to a file).
    #[arg(long, short)]
    pub out: Option<PathBuf>,
    /// Print what was read (waypoints in NED, origin, items not flown, notes) as JSON instead
    /// of the scenario.
    #[arg(long)]
    pub json: bool,
}

fn parse_start(text: &str) -> Result<[f64; 3], Error> {
    let v: Vec<f64> = text
        .split(',')
        .map(|s| s.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("--start {text:?}: expected X,Y,Z in metres"))?;
    match v.as_slice() {
        [x, y, z] => Ok([*x, *y, *z]),
        _ => Err(format!("--start {text:?}: expected three numbers X,Y,Z").into()),
    }
}

/// The options of the flags.
fn options(a: &Args) -> Result<ImportOptions, Error> {
    Ok(ImportOptions {
        origin: match &a.origin {
            Some(o) => Some(geodetic::parse_origin(o).map_err(|e| format!("--origin {e}"))?),
            None => None,
        },
        start: a.start.as_deref().map(parse_start).transpose()?,
        cruise_speed: a.cruise_speed,
    })
}

/// Run `rov-oc import`.
pub fn run(a: Args) -> CliResult {
    let out = Output::optional("--out", a.out.as_ref())?;
    claim_stdout(&[out.as_ref()], a.json.then_some("--json"))?;
    let format = a.format.map(|f| match f {
        FormatArg::Plan => Format::QgcPlan,
        FormatArg::Wpl => Format::QgcWpl,
        FormatArg::Uuv => Format::UuvYaml,
    });
    let m = read_mission(&a.file, format, &options(&a)?)?;
    if !m.unsupported.is_empty() {
        if !a.skip_unsupported {
            return Err(unsupported_error(&m.file, &m.unsupported).into());
        }
        for u in &m.unsupported {
            let cmd = u
                .command
                .map_or(String::new(), |c| format!(" (command {c})"));
            let _ = writeln!(std::io::stderr(), "skipped {}{cmd}: {}", u.item, u.reason);
        }
    }
    for n in &m.notes {
        let _ = writeln!(std::io::stderr(), "note: {n}");
    }
    let scenario = m.to_scenario()?;
    let text = format!(
        "# {}\n# Scenario format: rov-oc guide --help; every table is written out.\n{}",
        scenario.description,
        scenario.to_toml()
    );
    match &out {
        Some(o) => {
            o.write(text.as_bytes(), "the scenario")?;
            if !o.is_stdout() {
                let _ = writeln!(
                    std::io::stderr(),
                    "wrote {} ({} waypoints)",
                    o.name(),
                    scenario.route.waypoints.len()
                );
            }
        }
        None if a.json => {}
        None => out!("{text}")?,
    }
    if a.json {
        return print_json(&m);
    }
    Ok(())
}
