//! `rov-oc bound SCENARIO [--time T] [--params FILE] [--db FILE] [--kappa K] [--json]`: the
//! mission's minimum energy (`rov_oc::ocp::mission_bound`) and how far each guidance method is
//! above it, for the vehicle flown (`--params`, else the scenario's `[vehicle]`, else the
//! DST-R-100-4).
//!
//! With `--time T` only the bound in `T` seconds is computed. Without it, LOS, OC and LOS at
//! OC's mission time are flown as `rov-oc compare` flies them, the bound is computed at each
//! run's own mission time, and each run is broken down by leg (`rov_oc::report::energy`).

use super::common::{print_json, vehicle};
use super::compare::{compare, time_matched, Setup};
use super::guide::{check_kappa, load_database};
use super::output::out;
use super::CliResult;
use rov_oc::guidance::method::Method;
use rov_oc::guidance::oc::DEFAULT_DISTANCE_KAPPA;
use rov_oc::ocp::mission_bound::{BoundSettings, MissionBound};
use rov_oc::report::bound::{bound_from_run, scenario_bound};
use rov_oc::report::energy::EnergyBreakdown;
use rov_oc::report::ocp::ScpStageReport;
use rov_oc::report::MissionSummary;
use rov_oc::scenario::{fly, FlySettings, NavMode, Scenario};
use rov_oc::vehicle::VehicleParams;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::PathBuf;

/// Arguments of `rov-oc bound`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:
  rov-oc bound mission.toml
  rov-oc bound mission.toml --time 423
  rov-oc bound mission.toml --json
  rov-oc bound mission.toml --params my_rov.toml --db my_rov.rovdb

Without --time: LOS, OC and LOS at OC's mission time are flown as by `rov-oc compare`, and each
is set against the minimum energy through the same circles of acceptance in its own time, leg by
leg. With --time: only that minimum, in that time. Yaw plane; the vehicle of --params, else the
scenario's [vehicle], else the DST-R-100-4.")]
pub struct Args {
    /// The scenario file (TOML); yaw plane only.
    pub scenario: PathBuf,
    /// Mission time (s): compute only the bound in this time.
    #[arg(long)]
    pub time: Option<f64>,
    /// The vehicle: a preset (bluerov2-heavy, dst-r100-4) or a parameter file (TOML or JSON) instead of the scenario's `[vehicle]`.
    #[arg(long, value_name = "NAME|FILE")]
    pub params: Option<PathBuf>,
    /// Database for the OC run (default: the embedded one built for the vehicle, as for
    /// `guide`).
    #[arg(long)]
    pub db: Option<PathBuf>,
    /// Distance constant kappa of Algorithm 2 (> 1; default 2.2).
    #[arg(long)]
    pub kappa: Option<f64>,
    /// Print the result as JSON.
    #[arg(long)]
    pub json: bool,
}

/// One flown run against the bound at its mission time.
#[derive(Debug, Clone, Serialize)]
pub struct MethodGap {
    /// Method.
    pub method: String,
    /// Mission time (s) as flown.
    #[serde(rename = "time_s")]
    pub time: f64,
    /// Energy (J) as flown.
    #[serde(rename = "energy_j")]
    pub energy: f64,
    /// The bound at this mission time.
    #[serde(serialize_with = "bound_json")]
    pub bound: MissionBound,
    /// `100 (E - E_bound) / E_bound`.
    pub above_bound_percent: f64,
    /// Where the run's energy went.
    pub breakdown: EnergyBreakdown,
    /// The table `bound` prints: each leg of the run beside the bound's same leg.
    pub legs: Vec<LegRow>,
}

/// One leg of a run beside the bound's (a row of the printed table).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct LegRow {
    /// Leg index (to waypoint `leg`).
    pub leg: usize,
    /// The run's duration of the leg (s).
    #[serde(rename = "time_s")]
    pub time: f64,
    /// The run's path on the leg (m).
    #[serde(rename = "path_m")]
    pub path: f64,
    /// The run's energy on the leg (J).
    #[serde(rename = "energy_j")]
    pub energy: f64,
    /// Steady cruise over the leg at its mean speed (J).
    #[serde(rename = "cruise_j")]
    pub cruise: f64,
    /// `energy - cruise` (J).
    #[serde(rename = "excess_j")]
    pub excess: f64,
    /// The differential thrust's part (J).
    #[serde(rename = "differential_j")]
    pub differential: f64,
    /// The lateral thrusters' part (J).
    #[serde(rename = "lateral_j")]
    pub lateral: f64,
    /// The bound's energy on the same leg (J), `null` past its last.
    #[serde(rename = "bound_j")]
    pub bound: Option<f64>,
}

/// The rows of the run `b` beside the bound `bound`.
fn leg_rows(b: &EnergyBreakdown, bound: &MissionBound) -> Vec<LegRow> {
    b.legs
        .iter()
        .enumerate()
        .map(|(k, l)| LegRow {
            leg: k,
            time: l.time,
            path: l.path,
            energy: l.energy,
            cruise: l.cruise,
            excess: l.energy - l.cruise,
            differential: l.differential,
            lateral: l.lateral,
            bound: bound.legs.get(k).map(|x| x.energy),
        })
        .collect()
}

/// The report.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// Scenario name.
    pub scenario: String,
    /// The bound at `--time`, if given.
    #[serde(
        skip_serializing_if = "Option::is_none",
        serialize_with = "maybe_bound_json"
    )]
    pub bound: Option<MissionBound>,
    /// Each method against the bound at its own time.
    pub methods: Vec<MethodGap>,
}

/// A bound as JSON: its own keys and the last solve's SCP report in the `solve` schema.
fn bound_json<S: serde::Serializer>(b: &MissionBound, s: S) -> Result<S::Ok, S::Error> {
    #[derive(Serialize)]
    struct Json<'a> {
        #[serde(flatten)]
        bound: &'a MissionBound,
        scp: ScpStageReport,
    }
    Json {
        bound: b,
        scp: ScpStageReport::from(&b.scp),
    }
    .serialize(s)
}

fn maybe_bound_json<S: serde::Serializer>(
    b: &Option<MissionBound>,
    s: S,
) -> Result<S::Ok, S::Error> {
    match b {
        Some(b) => bound_json(b, s),
        None => s.serialize_none(),
    }
}

/// Fly the methods (as `compare`) and measure each against the bound at its time.
fn methods(
    s: &Scenario,
    params: &VehicleParams,
    a: &Args,
) -> Result<Vec<MethodGap>, Box<dyn std::error::Error>> {
    let db = load_database(a.db.as_ref(), params)?;
    let kappa = check_kappa(a.kappa.unwrap_or(DEFAULT_DISTANCE_KAPPA))?;
    let setup = Setup {
        methods: &[Method::Los, Method::Oc],
        nav: NavMode::Truth,
        db: Some(&db),
        kappa,
    };
    let (c, flown) = compare(s, params, &setup)?;
    let (los, oc) = (&c.runs[0], &c.runs[1]);
    let slower = time_matched(s, los.time, oc.time);
    let matched = fly(&slower, &FlySettings::new(Method::Los, params))?.result;
    let matched_summary = MissionSummary::new(&slower, "los (time-matched)", &matched);
    let runs = [
        ("los", los, &flown[0]),
        ("los (time-matched)", &matched_summary, &matched),
        ("oc", oc, &flown[1]),
    ];
    let mut out = Vec::new();
    for (name, summary, run) in runs {
        let bound = bound_from_run(s, params, run, summary.time, &BoundSettings::default())?;
        let breakdown = EnergyBreakdown::of(run, params);
        out.push(MethodGap {
            method: name.into(),
            time: summary.time,
            energy: summary.energy,
            above_bound_percent: 100.0 * (summary.energy - bound.energy) / bound.energy,
            legs: leg_rows(&breakdown, &bound),
            bound,
            breakdown,
        });
    }
    Ok(out)
}

fn bound_text(o: &mut String, b: &MissionBound) {
    let _ = writeln!(
        o,
        "minimum energy in {:.1} s: {:.0} J (path {:.1} m, {} intervals; from {}, {} solves, {} \
         subproblems)",
        b.time, b.energy, b.path_length, b.intervals, b.start, b.solves, b.subproblems
    );
    let g: Vec<String> = b
        .pass_time_gradient
        .iter()
        .map(|g| format!("{g:+.2}"))
        .collect();
    let _ = writeln!(o, "  dE/dt of the pass times (J/s): [{}]", g.join(", "));
    if let Some(c) = b.clearance {
        let _ = writeln!(
            o,
            "  keeps out of the obstacles: its nodes {c:.2} m clear at the least (beyond the \
             vehicle's {:.2} m)",
            rov_oc::ocp::mission_bound::CLEARANCE
        );
    }
    for (p, l) in b.passes.iter().zip(&b.legs) {
        let _ = writeln!(
            o,
            "  leg to wp {}: {:6.1} s {:6.1} m {:7.1} J, passes at {:6.1} s, {:.2} m off, {:.2} m/s, \
             {:6.1} deg",
            p.waypoint,
            l.time,
            l.path,
            l.energy,
            p.t,
            p.distance,
            p.speed,
            p.heading.to_degrees()
        );
    }
}

fn method_text(o: &mut String, m: &MethodGap) {
    let b = &m.breakdown;
    let _ = writeln!(
        o,
        "{}: {:.1} s, {:.0} J, {:+.1} % above the bound ({:.0} J); path {:.1} m; cruise at the \
         mean speed {:.0} J, by leg {:.0} J",
        m.method,
        m.time,
        m.energy,
        m.above_bound_percent,
        m.bound.energy,
        b.path,
        b.cruise_at_mean,
        b.cruise_by_leg()
    );
    let _ = writeln!(
        o,
        "  leg   time(s)  path(m)  energy(J)  cruise(J)  excess(J)  differential(J)  lateral(J)  bound(J)"
    );
    for l in &m.legs {
        let _ = writeln!(
            o,
            "  {:3} {:9.1} {:8.1} {:10.1} {:10.1} {:10.1} {:16.1} {:11.1} {:9.1}",
            l.leg,
            l.time,
            l.path,
            l.energy,
            l.cruise,
            l.excess,
            l.differential,
            l.lateral,
            l.bound.unwrap_or(f64::NAN)
        );
    }
}

/// `--db` and `--kappa` set up the OC run, which `--time` skips: refused with it.
fn check_flags(a: &Args) -> Result<(), String> {
    let given: Vec<&str> = [("--db", a.db.is_some()), ("--kappa", a.kappa.is_some())]
        .iter()
        .filter(|(_, on)| *on)
        .map(|(f, _)| *f)
        .collect();
    if a.time.is_none() || given.is_empty() {
        return Ok(());
    }
    Err(format!(
        "{} set up the flown OC run, which --time skips: drop --time or {}",
        given.join(", "),
        given.join(" and ")
    ))
}

/// Run `rov-oc bound`.
pub fn run(a: Args) -> CliResult {
    check_flags(&a)?;
    let s = Scenario::from_file(&a.scenario)?;
    let params = vehicle(a.params.as_ref(), Some(&s))?;
    let report = match a.time {
        Some(t) => Report {
            scenario: s.name.clone(),
            bound: Some(scenario_bound(&s, &params, t, &BoundSettings::default())?),
            methods: Vec::new(),
        },
        None => Report {
            scenario: s.name.clone(),
            bound: None,
            methods: methods(&s, &params, &a)?,
        },
    };
    if a.json {
        return print_json(&report);
    }
    let mut o = format!("scenario {}\n", report.scenario);
    if let Some(b) = &report.bound {
        bound_text(&mut o, b);
    }
    for m in &report.methods {
        method_text(&mut o, m);
        bound_text(&mut o, &m.bound);
    }
    out!("{o}")?;
    Ok(())
}
