//! `rov-oc compare SCENARIO [--params FILE] [--db FILE] [--kappa K] [--json] [--plot FILE.svg]`:
//! fly the same scenario with LOS and with OC guidance on the same plant and the same energy
//! meter, and print one table side by side.

use super::common::{load_scenario, print_json, vehicle};
use super::guide::{check_kappa, fly_oc, load_database, DEFAULT_KAPPA};
use super::output::out;
use super::output::{claim_stdout, Output};
use super::CliResult;
use rov_oc::guidance::mission::MissionResult;
use rov_oc::report::svg::{Figure, Mark, Panel, Series};
use rov_oc::report::{FinalValue, MissionSummary};
use rov_oc::scenario::{run_scenario, NavMode, Scenario};
use rov_oc::vehicle::limits::U_MAX;
use rov_oc::vehicle::VehicleParams;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::PathBuf;

/// Arguments of `rov-oc compare`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:
  rov-oc compare mission.toml
  rov-oc compare mission.toml --json --plot compare.svg
  rov-oc compare mission.toml --params my_rov.toml --db my_rov.rovdb

Three runs on the same plant and energy meter: LOS, OC, and LOS with its cruise speed scaled so
that it takes as long as OC (which separates what OC saves by its path and schedule from what
it saves by going slower).")]
pub struct Args {
    /// The scenario file (TOML), or a QGroundControl / UUV Simulator mission file.
    pub scenario: PathBuf,
    /// The vehicle: a parameter file (TOML or JSON) instead of the scenario's `[vehicle]`.
    #[arg(long, value_name = "FILE")]
    pub params: Option<PathBuf>,
    /// Database for the OC run (default: the embedded one); built for the vehicle flown.
    #[arg(long, value_name = "FILE")]
    pub db: Option<PathBuf>,
    /// Distance constant kappa of Algorithm 2 (> 1).
    #[arg(long, default_value_t = DEFAULT_KAPPA)]
    pub kappa: f64,
    /// Print the comparison as JSON.
    #[arg(long)]
    pub json: bool,
    /// Write an SVG with the paths (top view), the energies and the surge speeds over time.
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
}

/// The comparison of the two runs.
#[derive(Debug, Clone, Serialize)]
pub struct Comparison {
    /// LOS run.
    pub los: MissionSummary,
    /// OC run.
    pub oc: MissionSummary,
    /// The vehicle flown.
    pub vehicle: String,
    /// Database entries the OC run flew.
    pub oc_entries: usize,
    /// When each OC entry started (s).
    #[serde(skip)]
    pub oc_entry_starts: Vec<f64>,
    /// OC fallbacks to LOS.
    pub oc_fallbacks: Vec<String>,
    /// Energy saved by OC relative to LOS (%): `100 (E_los - E_oc) / E_los`.
    pub energy_saving_percent: f64,
    /// Mission time of OC relative to LOS (%): `100 (t_oc - t_los) / t_los`.
    pub time_change_percent: f64,
    /// LOS flown again with its cruise speed scaled by `t_los / t_oc`, so that it takes about
    /// as long as OC: separates what OC saves by its path and schedule from what it saves by
    /// simply going slower.
    pub los_time_matched: MissionSummary,
    /// Energy saved by OC relative to the time-matched LOS run (%).
    pub energy_saving_time_matched_percent: f64,
}

fn err(v: &FinalValue) -> String {
    v.requested
        .map_or("-".into(), |r| format!("{:+.3}", v.reached - r))
}

fn heading_err(v: &FinalValue) -> String {
    v.requested.map_or("-".into(), |r| {
        format!(
            "{:+.2}",
            rov_oc::vehicle::kinematics::wrap_pi((v.reached - r).to_radians()).to_degrees()
        )
    })
}

impl Comparison {
    /// The table.
    pub fn to_text(&self) -> String {
        let mut o = String::new();
        let (l, c) = (&self.los, &self.oc);
        let _ = writeln!(o, "scenario {}, vehicle {}", l.scenario, self.vehicle);
        let _ = writeln!(o, "{:<28}{:>14}{:>14}", "", "WPG-LOS", "WPG-OC");
        let row = |o: &mut String, name: &str, a: String, b: String| {
            let _ = writeln!(o, "{name:<28}{a:>14}{b:>14}");
        };
        let m = &self.los_time_matched;
        row(&mut o, "stopped", short(&l.stop), short(&c.stop));
        row(
            &mut o,
            "mission time (s)",
            format!("{:.1}", l.time),
            format!("{:.1}", c.time),
        );
        row(
            &mut o,
            "energy (J)",
            format!("{:.0}", l.energy),
            format!("{:.0}", c.energy),
        );
        row(
            &mut o,
            "waypoints reached / missed",
            format!("{} / {}", l.reached, l.missed),
            format!("{} / {}", c.reached, c.missed),
        );
        row(&mut o, "final u error (m/s)", err(&l.u), err(&c.u));
        row(&mut o, "final w error (m/s)", err(&l.w), err(&c.w));
        row(
            &mut o,
            "final psi error (deg)",
            heading_err(&l.psi_deg),
            heading_err(&c.psi_deg),
        );
        let _ = writeln!(
            o,
            "OC: {} database entries flown; energy {:+.2} % vs LOS (saving {:.2} %), time {:+.2} %",
            self.oc_entries,
            -self.energy_saving_percent,
            self.energy_saving_percent,
            self.time_change_percent
        );
        let _ = writeln!(
            o,
            "LOS at OC's mission time (cruise scaled): {:.1} s, {:.0} J; OC saves {:.2} % against it",
            m.time, m.energy, self.energy_saving_time_matched_percent
        );
        for f in &self.oc_fallbacks {
            let _ = writeln!(o, "OC fallback: {f}");
        }
        o
    }
}

fn short(s: &rov_oc::guidance::mission::StopReason) -> String {
    serde_json::to_value(s)
        .ok()
        .and_then(|v| v["reason"].as_str().map(String::from))
        .unwrap_or_default()
}

/// The scenario LOS flies to take about `oc_time` instead of `los_time`: its cruise speed
/// scaled by `los_time / oc_time`.
pub fn time_matched(s: &Scenario, los_time: f64, oc_time: f64) -> Scenario {
    let mut slower = s.clone();
    slower.route.cruise_speed = (s.route.cruise_speed * los_time / oc_time).clamp(0.05, U_MAX);
    slower
}

/// Fly both methods on `s` with the vehicle `params`.
pub fn compare(
    s: &Scenario,
    params: &VehicleParams,
    db: &rov_oc::db::format::Database,
    kappa: f64,
) -> Result<(Comparison, MissionResult, MissionResult), Box<dyn std::error::Error>> {
    let los = run_scenario(s, params, &mut s.los_guidance())?;
    let super::guide::OcRun {
        result: oc,
        uses,
        fallbacks,
        ..
    } = fly_oc(s, params, db, kappa, NavMode::Truth)?;
    let (ls, cs) = (
        MissionSummary::new(s, "los", &los),
        MissionSummary::new(s, "oc", &oc),
    );
    let slower = time_matched(s, ls.time, cs.time);
    let matched = MissionSummary::new(
        &slower,
        "los (time-matched)",
        &run_scenario(&slower, params, &mut slower.los_guidance())?,
    );
    let c = Comparison {
        energy_saving_time_matched_percent: 100.0 * (matched.energy - cs.energy) / matched.energy,
        los_time_matched: matched,
        energy_saving_percent: 100.0 * (ls.energy - cs.energy) / ls.energy,
        time_change_percent: 100.0 * (cs.time - ls.time) / ls.time,
        los: ls,
        oc: cs,
        vehicle: params.name.clone(),
        oc_entries: uses.len(),
        oc_entry_starts: uses.iter().map(|u| u.t).collect(),
        oc_fallbacks: fallbacks,
    };
    Ok((c, los, oc))
}

/// The comparison figure: both paths with the route, waypoints and acceptance circles and
/// where OC entries started; both energies and surge speeds over time.
fn figure(s: &Scenario, c: &Comparison, los: &MissionResult, oc: &MissionResult) -> String {
    let mut top = Panel::new("Top view", "y east (m)", "x north (m)").equal_aspect();
    let mut energy = Panel::new("Energy", "t (s)", "energy (J)");
    let mut speed = Panel::new("Surge speed", "t (s)", "u (m/s)");
    for (name, r) in [("WPG-LOS", los), ("WPG-OC", oc)] {
        let col = |f: &dyn Fn(&rov_oc::sim::Sample) -> f64| -> Vec<f64> {
            r.log.iter().map(|x| f(&x.sample)).collect()
        };
        let t = col(&|x| x.t);
        top.add(Series::line(name, col(&|x| x.eta[1]), col(&|x| x.eta[0])));
        energy.add(Series::line(name, t.clone(), col(&|x| x.energy)));
        speed.add(Series::line(name, t, col(&|x| x.nu[0])));
    }
    let start = s.initial.position;
    top.marker(start[1], start[0], "start", Mark::Dot);
    let rho = format!("acceptance circle (rho = {} m)", s.route.acceptance_radius);
    for w in s.waypoints_ned() {
        top.marker(w[1], w[0], "waypoint", Mark::Square);
        top.circle(w[1], w[0], s.route.acceptance_radius, &rho);
    }
    for &t in &c.oc_entry_starts {
        if let Some(x) = oc
            .log
            .iter()
            .min_by(|a, b| (a.sample.t - t).abs().total_cmp(&(b.sample.t - t).abs()))
        {
            top.marker(
                x.sample.eta[1],
                x.sample.eta[0],
                "OC entry start",
                Mark::Triangle,
            );
        }
    }
    let mut fig = Figure::new(&format!("{}: WPG-LOS vs WPG-OC", s.name), 2);
    fig.add(top);
    fig.add(energy);
    fig.add(speed);
    fig.render()
}

/// Run `rov-oc compare`.
pub fn run(a: Args) -> CliResult {
    let plot = Output::optional("--plot", a.plot.as_ref())?;
    claim_stdout(&[plot.as_ref()], a.json.then_some("--json"))?;
    check_kappa(a.kappa)?;
    let s = load_scenario(&a.scenario)?;
    let params = vehicle(a.params.as_ref(), Some(&s))?;
    let db = load_database(a.db.as_ref())?;
    let (c, los, oc) = compare(&s, &params, &db, a.kappa)?;
    if let Some(o) = &plot {
        o.write(figure(&s, &c, &los, &oc).as_bytes(), "SVG")?;
    }
    if a.json {
        return print_json(&c);
    }
    out!("{}", c.to_text())?;
    Ok(())
}
