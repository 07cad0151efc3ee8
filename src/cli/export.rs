//! `rov-oc export SCENARIO --out FILE.plan|FILE.waypoints|- [--format plan|wpl]
//! [--origin LAT,LON] [--speeds U1,U2,...] [--flown [--method M] [--params F] [--db F]]
//! [--json]`: a scenario's route as a mission that ArduSub flies ([`rov_oc::export`]), with a
//! speed per leg as planned (the cruise speed and `u_f`), as given, or as flown by a method.
//! The output is checked before any flight; the summary lists what ArduSub will not fly as the
//! scenario says.

use super::common::{load_scenario, method_parser, print_json, vehicle, Error};
use super::guide::load_database;
use super::output::{claim_stdout, outln, Output};
use super::CliResult;
use rov_oc::export::{self, final_segment_start, qgc, speeds, ArduSubMission, LegSpeeds};
use rov_oc::guidance::approach::ApproachStatus;
use rov_oc::guidance::method::Method;
use rov_oc::import::{geodetic, Format};
use rov_oc::scenario::{FlySettings, Scenario};
use serde::Serialize;
use std::path::PathBuf;

/// The file formats, by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FormatArg {
    /// QGroundControl `.plan` (JSON).
    Plan,
    /// QGroundControl `QGC WPL 110` text.
    Wpl,
}

/// Arguments of `rov-oc export`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:
  rov-oc export mission.toml --out mission.plan            as planned: cruise speed, u_f on the final segment
  rov-oc export mission.toml --out mission.waypoints --origin 47.3977,8.5456
  rov-oc export mission.toml --out flown.plan --flown --method oc
  rov-oc export mission.toml --out - --format wpl --speeds 0.6,0.7,0.65
  rov-oc import mission.plan --origin 60.3946,5.3131        (read it back)

The NED origin (0, 0) is placed at --origin (default 60.3946 N, 5.3131 E); home is the start's
point on the surface, a start below the surface is a first waypoint straight below home. Depth
is a negative altitude relative to home. Each leg gets a DO_CHANGE_SPEED; the final values are
a final segment before the last waypoint (the turn-in point of the final approach at psi_f).
What ArduSub does with each item, from its code: the documentation of rov_oc::export.")]
pub struct Args {
    /// The scenario file (TOML), or a mission file (imported as `rov-oc import` does).
    pub scenario: PathBuf,
    /// Write the mission to this file (`-`: stdout, then give --format).
    #[arg(long, short)]
    pub out: PathBuf,
    /// The file format (default: from the extension, `.plan` or `.waypoints`).
    #[arg(long, value_enum)]
    pub format: Option<FormatArg>,
    /// Geodetic position `LAT,LON` (deg, WGS84) of the scenario's NED origin.
    #[arg(long, value_name = "LAT,LON", allow_hyphen_values = true)]
    pub origin: Option<String>,
    /// The speed of each leg (m/s), one per waypoint, e.g. from a mission plan; the final
    /// segment flies `u_f`.
    #[arg(long, value_name = "U1,U2,...")]
    pub speeds: Option<String>,
    /// Fly the scenario with --method and export each leg's mean speed over ground and the
    /// flown final approach.
    #[arg(long)]
    pub flown: bool,
    /// The guidance method that flies the scenario, with --flown.
    #[arg(long, value_parser = method_parser())]
    pub method: Option<Method>,
    /// The vehicle, with --flown: a preset (bluerov2-heavy) or a parameter file instead of the scenario's `[vehicle]`.
    #[arg(long, value_name = "NAME|FILE")]
    pub params: Option<PathBuf>,
    /// Database for --flown --method oc (default: the embedded one built for the vehicle, as
    /// for `guide`).
    #[arg(long, value_name = "FILE")]
    pub db: Option<PathBuf>,
    /// Print what was written (points, speeds, notes) as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Where the speeds came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
enum Source {
    Planned,
    Given,
    Flown,
}

/// What `--json` prints.
#[derive(Serialize)]
struct Report<'a> {
    file: String,
    format: Format,
    scenario: String,
    speeds: Source,
    method: Option<&'static str>,
    #[serde(flatten)]
    mission: &'a ArduSubMission,
    items: usize,
}

/// The format of `--format`, else of the extension of `--out`.
fn format_of(a: &Args) -> Result<FormatArg, String> {
    if let Some(f) = a.format {
        return Ok(f);
    }
    match a.out.extension().and_then(|e| e.to_str()) {
        Some("plan") => Ok(FormatArg::Plan),
        Some("waypoints" | "wpl" | "txt") => Ok(FormatArg::Wpl),
        _ => Err(format!(
            "--out {}: give --format plan or wpl (or a .plan / .waypoints file)",
            a.out.display()
        )),
    }
}

/// The flags that need --flown, refused without it; `--method oc` plans in flight.
fn check_flags(a: &Args) -> Result<(), String> {
    if a.flown && a.speeds.is_some() {
        return Err("--speeds and --flown both give the speeds: drop one".into());
    }
    if a.flown {
        return Ok(());
    }
    if let Some(m) = a.method.filter(|m| m.uses_database()) {
        return Err(format!(
            "--method {} plans each leg in flight (database look-ups): add --flown to export \
             the mission as flown",
            m.name()
        ));
    }
    let given: Vec<&str> = [("--params", a.params.is_some()), ("--db", a.db.is_some())]
        .iter()
        .filter(|(_, on)| *on)
        .map(|(f, _)| *f)
        .collect();
    match given.as_slice() {
        [] => Ok(()),
        flags => Err(format!(
            "{} need(s) --flown: a planned export flies nothing",
            flags.join(", ")
        )),
    }
}

/// `--speeds U1,U2,...`.
fn parse_speeds(text: &str) -> Result<Vec<f64>, String> {
    text.split(',')
        .map(|p| p.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("--speeds {text:?}: expected speeds in m/s, e.g. 0.6,0.7,0.65"))
}

/// The speeds and the flown turn-in point, as the flags ask.
fn leg_speeds(a: &Args, s: &Scenario) -> Result<(LegSpeeds, Option<[f64; 2]>, Source), Error> {
    if let Some(text) = &a.speeds {
        let legs = parse_speeds(text)?;
        let speeds = LegSpeeds {
            legs,
            final_segment: s.final_values.u,
        };
        return Ok((speeds, None, Source::Given));
    }
    if !a.flown {
        return Ok((speeds::planned(s), None, Source::Planned));
    }
    let method = a.method.unwrap_or(Method::Los);
    let params = vehicle(a.params.as_ref(), Some(s))?;
    let db = match method.uses_database() {
        true => Some(load_database(a.db.as_ref(), &params)?),
        false => None,
    };
    let mut how = FlySettings::new(method, &params);
    how.db = db.as_deref();
    let run = rov_oc::scenario::fly(s, &how)?;
    let turn_in = match run.approach {
        Some(ApproachStatus::Planned { turn_in, .. }) => Some(turn_in),
        _ => None,
    };
    let start = final_segment_start(s, turn_in)?;
    let flown = speeds::flown(s, &run.result, start).map_err(|e| format!("--flown: {e}"))?;
    Ok((flown, turn_in, Source::Flown))
}

/// Run `rov-oc export`.
pub fn run(a: Args) -> CliResult {
    check_flags(&a)?;
    let format = format_of(&a)?;
    let out = Output::new("--out", &a.out)?;
    claim_stdout(&[Some(&out)], a.json.then_some("--json"))?;
    let origin = match &a.origin {
        Some(o) => geodetic::parse_origin(o).map_err(|e| format!("--origin {e}"))?,
        None => export::DEFAULT_ORIGIN,
    };
    let s = load_scenario(&a.scenario)?;
    let file = a.scenario.display().to_string();
    let (speeds, turn_in, source) = leg_speeds(&a, &s)?;
    let m = export::mission(&s, origin, &speeds, turn_in).map_err(|e| {
        if e.field.as_deref().is_some_and(|f| f.starts_with("speeds")) {
            format!("--speeds: {e}")
        } else {
            e.in_file(&file).to_string()
        }
    })?;
    let text = match format {
        FormatArg::Plan => qgc::plan_json(&m),
        FormatArg::Wpl => qgc::wpl(&m),
    };
    out.write(text.as_bytes(), "the mission")?;
    let items = m.points.len() + m.points.iter().filter(|p| p.speed_mps.is_some()).count();
    if a.json {
        return print_json(Report {
            file: out.name(),
            format: match format {
                FormatArg::Plan => Format::QgcPlan,
                FormatArg::Wpl => Format::QgcWpl,
            },
            scenario: file,
            speeds: source,
            method: (source == Source::Flown).then(|| a.method.unwrap_or(Method::Los).name()),
            mission: &m,
            items,
        });
    }
    let to = if out.is_stdout() {
        "the mission to stdout".to_string()
    } else {
        out.name()
    };
    outln!(
        "wrote {to} ({items} items: {} points, each leg's speed; home {:.7} N, {:.7} E)",
        m.points.len(),
        m.home.lat_deg,
        m.home.lon_deg
    )?;
    for n in &m.notes {
        outln!("note: {n}")?;
    }
    Ok(())
}
