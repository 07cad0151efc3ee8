//! `rov-oc compare SCENARIO [--methods los,ilos,alos,oc] [--nav truth|ekf] [--params FILE]
//! [--db FILE] [--kappa K] [--bound] [--json] [--plot FILE.svg]`: fly the same scenario with several methods on the
//! same plant, energy meter, navigation and current, each wrapped in Algorithm 3 where the
//! scenario has obstacles (as `rov-oc guide` flies them), and print one table side by side.
//!
//! Percentages against the first method are printed only when the runs ended alike
//! ([`rov_oc::report::comparison`]); otherwise the report says how each ended. With LOS and OC
//! (or the planned method) both in the list, LOS is flown again at OC's (the plan's) mission
//! time (its cruise speed scaled), which separates what OC saves by its path and schedule from
//! what it saves by going slower.
//! `--bound` sets each run's energy against the mission bound at that run's own mission time
//! ([`rov_oc::report::bound::bound_from_run`], yaw plane); with `--plot` the top view draws each
//! bound's path (dashed), round the obstacles as the bound goes.

use super::common::{load_scenario, method_parser, print_json, vehicle};
use super::guide::{check_kappa, load_database, Nav};
use super::output::out;
use super::output::{claim_stdout, Output};
use super::CliResult;
use rov_oc::db::format::Database;
use rov_oc::guidance::method::Method;
use rov_oc::guidance::mission::MissionResult;
use rov_oc::guidance::oc::DEFAULT_DISTANCE_KAPPA;
use rov_oc::ocp::mission_bound::BoundSettings;
use rov_oc::report::bound::bound_from_run;
use rov_oc::report::comparison::{relative_change, Endings};
use rov_oc::report::svg::{Figure, Mark, Panel, Series};
use rov_oc::report::{FinalValue, MissionSummary};
use rov_oc::scenario::{fly, FlySettings, NavMode, Scenario};
use rov_oc::vehicle::limits::U_MAX;
use rov_oc::vehicle::VehicleParams;
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::PathBuf;

/// Arguments of `rov-oc compare`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:
  rov-oc compare mission.toml
  rov-oc compare mission.toml --methods los,ilos,oc --nav ekf
  rov-oc compare mission.toml --json --plot compare.svg
  rov-oc compare mission.toml --params my_rov.toml --db my_rov.rovdb
  rov-oc compare mission.toml --bound

Every method flies the same plant, energy meter, navigation and current, wrapped in Algorithm 3
where the scenario has obstacles. Percentages against the first method are printed only when the
runs ended alike; otherwise the report says how each ended. With LOS and OC (or plan), LOS is
flown again at OC's (the plan's) mission time (its cruise speed scaled), which separates what OC
saves by its path and schedule from what it saves by going slower. --bound sets each run against the mission's minimum
energy at that run's own mission time (yaw plane; seconds to tens of seconds per run).")]
pub struct Args {
    /// The scenario file (TOML), or a QGroundControl / UUV Simulator mission file.
    pub scenario: PathBuf,
    /// Methods, comma-separated (los, ilos, alos, oc); the first is the reference of the
    /// percentages.
    #[arg(long, value_delimiter = ',', default_value = "los,oc", value_parser = method_parser())]
    pub methods: Vec<Method>,
    /// Navigation of every run: the true state, or the EKF on the scenario's `[nav]` sensors.
    #[arg(long, value_enum, default_value = "truth")]
    pub nav: Nav,
    /// The vehicle: a preset (bluerov2-heavy, dst-r100-4) or a parameter file (TOML or JSON) instead of the scenario's `[vehicle]`.
    #[arg(long, value_name = "NAME|FILE")]
    pub params: Option<PathBuf>,
    /// Database for the OC run (default: the embedded one built for the vehicle, as for
    /// `guide`); built for the vehicle flown.
    #[arg(long, value_name = "FILE")]
    pub db: Option<PathBuf>,
    /// Distance constant kappa of Algorithm 2 (> 1).
    #[arg(long, default_value_t = DEFAULT_DISTANCE_KAPPA)]
    pub kappa: f64,
    /// Set each run against the mission bound at its own mission time (yaw plane).
    #[arg(long)]
    pub bound: bool,
    /// Print the comparison as JSON.
    #[arg(long)]
    pub json: bool,
    /// Write an SVG with the paths (top view), the energies and the surge speeds over time.
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
}

/// What the OC run flew, and LOS flown at its mission time.
#[derive(Debug, Clone, Serialize)]
pub struct OcDetail {
    /// Database entries the OC run flew.
    pub entries: usize,
    /// When each OC entry started (s).
    #[serde(skip)]
    pub entry_starts: Vec<f64>,
    /// OC fallbacks to LOS.
    pub fallbacks: Vec<String>,
    /// LOS flown again with its cruise speed scaled by `t_los / t_oc` (when LOS is compared).
    pub los_time_matched: Option<MissionSummary>,
    /// How the time-matched LOS run and the OC run ended.
    pub time_matched_endings: Option<Endings>,
    /// Energy saved by OC relative to the time-matched LOS run (%), `None` when they ended
    /// differently.
    pub energy_saving_time_matched_percent: Option<f64>,
}

/// LOS flown again at another run's mission time (its cruise speed scaled, [`time_matched`]).
#[derive(Debug, Clone, Serialize)]
pub struct TimeMatched {
    /// The LOS run.
    pub los_time_matched: MissionSummary,
    /// How it and the other run ended.
    pub time_matched_endings: Endings,
    /// Energy the other run saves against it (%), `None` when they ended differently.
    pub energy_saving_time_matched_percent: Option<f64>,
}

/// The comparison of the runs.
#[derive(Debug, Clone, Serialize)]
pub struct Comparison {
    /// The scenario.
    pub scenario: String,
    /// The vehicle flown.
    pub vehicle: String,
    /// Navigation of every run (`truth` or `ekf`).
    pub nav: &'static str,
    /// `true` when every run was wrapped in Algorithm 3 (the scenario has obstacles).
    pub obstacle_avoidance: bool,
    /// The runs, in the order of `--methods`.
    pub runs: Vec<MissionSummary>,
    /// How the runs ended, and why they are not comparable when they are not.
    pub endings: Endings,
    /// The reference method of the percentages (the first).
    pub reference: String,
    /// Energy of each other method relative to the reference (%): `100 (E - E_ref) / E_ref`;
    /// `None` when the runs ended differently.
    pub energy_change_percent: BTreeMap<String, Option<f64>>,
    /// Mission time of each other method relative to the reference (%); `None` likewise.
    pub time_change_percent: BTreeMap<String, Option<f64>>,
    /// The OC run's details, when OC is compared.
    pub oc: Option<OcDetail>,
    /// LOS flown at the planned method's mission time, when both are compared.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub plan: Option<TimeMatched>,
    /// Each run against the mission bound at its own time, with `--bound`.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub bounds: Vec<RunBound>,
}

/// A run against the mission bound at its own mission time.
#[derive(Debug, Clone, Serialize)]
pub struct RunBound {
    /// Method.
    pub method: String,
    /// The run's mission time (s).
    #[serde(rename = "time_s")]
    pub time: f64,
    /// The bound at that time (J), if it converged.
    #[serde(rename = "bound_j")]
    pub bound: Option<f64>,
    /// `100 (E - E_bound) / E_bound`.
    pub above_bound_percent: Option<f64>,
    /// Why there is no bound.
    pub error: Option<String>,
}

/// Each run of `c` against the bound at its own time (module docs).
/// Each run against the mission bound at its own time, and the bound's path `(label, north,
/// east)` where it converged (drawn in the top view of `--plot`).
fn bounds(
    s: &Scenario,
    params: &VehicleParams,
    c: &Comparison,
    runs: &[MissionResult],
) -> (Vec<RunBound>, Vec<BoundPath>) {
    let mut paths = Vec::new();
    let rows = c
        .runs
        .iter()
        .zip(runs)
        .map(|(summary, run)| {
            let t = run.final_state.t;
            let b = bound_from_run(s, params, run, t, &BoundSettings::default());
            let (bound, error) = match b {
                Ok(b) => {
                    let label = format!("bound in {}'s {t:.1} s", summary.method.to_uppercase());
                    let (x, y) = b.nodes.iter().map(|q| (q[1], q[2])).unzip();
                    paths.push((label, x, y));
                    (Some(b.energy), None)
                }
                Err(e) => (None, Some(e.to_string())),
            };
            RunBound {
                method: summary.method.clone(),
                time: t,
                bound,
                above_bound_percent: bound.map(|b| 100.0 * (summary.energy - b) / b),
                error,
            }
        })
        .collect();
    (rows, paths)
}

/// A bound's path for the figure: its label, north and east positions (m).
type BoundPath = (String, Vec<f64>, Vec<f64>);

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
        let _ = writeln!(
            o,
            "scenario {}, vehicle {}, navigation {}{}",
            self.scenario,
            self.vehicle,
            self.nav,
            if self.obstacle_avoidance {
                ", every method wrapped in Algorithm 3"
            } else {
                ""
            }
        );
        let cell = |f: &dyn Fn(&MissionSummary) -> String| -> String {
            self.runs.iter().map(|r| format!("{:>14}", f(r))).collect()
        };
        let row = |o: &mut String, name: &str, cells: String| {
            let _ = writeln!(o, "{name:<28}{cells}");
        };
        row(
            &mut o,
            "",
            cell(&|r| format!("WPG-{}", r.method.to_uppercase())),
        );
        row(&mut o, "stopped", cell(&|r| short(&r.stop)));
        row(
            &mut o,
            "mission time (s)",
            cell(&|r| format!("{:.1}", r.time)),
        );
        row(&mut o, "energy (J)", cell(&|r| format!("{:.0}", r.energy)));
        row(
            &mut o,
            "waypoints reached / missed",
            cell(&|r| format!("{} / {}", r.reached, r.missed)),
        );
        row(&mut o, "final u error (m/s)", cell(&|r| err(&r.u)));
        row(&mut o, "final w error (m/s)", cell(&|r| err(&r.w)));
        row(
            &mut o,
            "final psi error (deg)",
            cell(&|r| heading_err(&r.psi_deg)),
        );
        row(&mut o, "final values met", cell(&|r| arrived(r)));
        row(
            &mut o,
            "cross-track RMS (m)",
            cell(&|r| format!("{:.2}", r.track.cross_track_rms)),
        );
        self.relative_lines(&mut o);
        self.detail_lines(&mut o);
        for b in &self.bounds {
            let _ = match (b.bound, b.above_bound_percent) {
                (Some(e), Some(p)) => writeln!(
                    o,
                    "{}: {p:+.1} % above the mission bound in its {:.1} s ({e:.0} J)",
                    b.method, b.time
                ),
                _ => writeln!(
                    o,
                    "{}: no mission bound in {:.1} s: {}",
                    b.method,
                    b.time,
                    b.error.as_deref().unwrap_or("-")
                ),
            };
        }
        o
    }

    /// OC's details and LOS flown at OC's and at the plan's mission time.
    fn detail_lines(&self, o: &mut String) {
        if let Some(d) = &self.oc {
            oc_lines(o, d);
        }
        if let Some(m) = &self.plan {
            let how = (
                m.energy_saving_time_matched_percent,
                Some(&m.time_matched_endings),
            );
            matched_line(o, "the plan", &m.los_time_matched, how);
        }
    }

    /// The percentages against the reference, or why there are none; why final values were
    /// not met.
    fn relative_lines(&self, o: &mut String) {
        for r in &self.runs {
            if let Some(why) = r.arrival.as_ref().and_then(|a| a.why.as_ref()) {
                let _ = writeln!(o, "{}: final values not met: {why}", r.method);
            }
        }
        if let Some(why) = &self.endings.mismatch {
            let _ = writeln!(o, "not comparable: {why}");
            return;
        }
        for (m, e) in &self.energy_change_percent {
            let t = self.time_change_percent.get(m).copied().flatten();
            if let (Some(e), Some(t)) = (e, t) {
                let _ = writeln!(
                    o,
                    "{m} vs {}: energy {e:+.2} % (saving {:.2} %), time {t:+.2} %",
                    self.reference, -e
                );
            }
        }
    }
}

/// The OC lines of the table.
fn oc_lines(o: &mut String, d: &OcDetail) {
    let _ = writeln!(o, "OC: {} database entries flown", d.entries);
    if let Some(m) = &d.los_time_matched {
        let how = (
            d.energy_saving_time_matched_percent,
            d.time_matched_endings.as_ref(),
        );
        matched_line(o, "OC", m, how);
    }
    for f in &d.fallbacks {
        let _ = writeln!(o, "OC fallback: {f}");
    }
}

/// The line of LOS flown at `who`'s mission time: its time and energy and what `who` saves
/// against it, or why they are not comparable.
fn matched_line(
    o: &mut String,
    who: &str,
    m: &MissionSummary,
    how: (Option<f64>, Option<&Endings>),
) {
    let whose = if who == "OC" {
        "OC's".to_string()
    } else {
        format!("{who}'s")
    };
    match how {
        (Some(p), _) => {
            let _ = writeln!(
                o,
                "LOS at {whose} mission time (cruise scaled): {:.1} s, {:.0} J; {who} saves {p:.2} % against it",
                m.time, m.energy
            );
        }
        (None, Some(e)) => {
            let why = e.mismatch.as_deref().unwrap_or("");
            let _ = writeln!(o, "LOS at {whose} mission time: not comparable: {why}");
        }
        (None, None) => {}
    }
}

/// `yes`, `no` or `-` (none requested).
fn arrived(r: &MissionSummary) -> String {
    r.arrival
        .as_ref()
        .map_or("-", |a| if a.met { "yes" } else { "no" })
        .to_string()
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

/// What a comparison flies: the methods, the navigation, OC's database and kappa.
#[derive(Debug, Clone, Copy)]
pub struct Setup<'a> {
    /// The methods, the first the reference.
    pub methods: &'a [Method],
    /// Navigation of every run.
    pub nav: NavMode,
    /// OC's database (needed when OC is compared).
    pub db: Option<&'a Database>,
    /// Algorithm 2's kappa.
    pub kappa: f64,
}

impl Setup<'_> {
    /// How `method` is flown on the vehicle `params`.
    fn fly_settings<'a>(&'a self, method: Method, params: &'a VehicleParams) -> FlySettings<'a> {
        let mut how = FlySettings::new(method, params)
            .with_nav(self.nav)
            .with_kappa(self.kappa);
        how.db = self.db;
        how
    }
}

/// Fly every method of `setup` on `s` with the vehicle `params`, alike (module docs).
pub fn compare(
    s: &Scenario,
    params: &VehicleParams,
    setup: &Setup,
) -> Result<(Comparison, Vec<MissionResult>), Box<dyn std::error::Error>> {
    let mut runs = Vec::new();
    let (mut summaries, mut oc, mut plan) = (Vec::new(), None, None);
    for &m in setup.methods {
        let f = fly(s, &setup.fly_settings(m, params))?;
        let summary = MissionSummary::of_flight(s, &f);
        if m == Method::Plan {
            plan = Some(summary.clone());
        }
        if m == Method::Oc {
            oc = Some((
                summary.clone(),
                f.log.entries().iter().map(|u| u.t).collect(),
                f.log.fallbacks().to_vec(),
            ));
        }
        summaries.push(summary);
        runs.push(f.result);
    }
    let endings = Endings::of(&summaries);
    let base = &summaries[0];
    let los_time = summaries.iter().find(|r| r.method == "los").map(|r| r.time);
    let change = |f: fn(&MissionSummary) -> f64| -> BTreeMap<String, Option<f64>> {
        summaries[1..]
            .iter()
            .map(|r| (r.method.clone(), relative_change(&endings, f(base), f(r))))
            .collect()
    };
    let c = Comparison {
        scenario: s.name.clone(),
        vehicle: params.name.clone(),
        nav: nav_name(setup.nav),
        obstacle_avoidance: !s.obstacles.is_empty() && s.avoidance.enabled,
        energy_change_percent: change(|r| r.energy),
        time_change_percent: change(|r| r.time),
        reference: base.method.clone(),
        oc: oc
            .map(|(cs, starts, fallbacks)| {
                oc_detail(s, params, setup, &cs, los_time, (starts, fallbacks))
            })
            .transpose()?,
        plan: match (plan, los_time) {
            (Some(p), Some(t)) => los_at(s, params, setup, &p, t)?,
            _ => None,
        },
        runs: summaries,
        endings,
        bounds: Vec::new(),
    };
    Ok((c, runs))
}

fn nav_name(n: NavMode) -> &'static str {
    match n {
        NavMode::Truth => "truth",
        NavMode::Ekf => "ekf",
    }
}

/// The OC details, with LOS flown at OC's mission time when LOS is compared (`los_time`, its
/// mission time).
fn oc_detail(
    s: &Scenario,
    params: &VehicleParams,
    setup: &Setup,
    oc: &MissionSummary,
    los_time: Option<f64>,
    (entry_starts, fallbacks): (Vec<f64>, Vec<String>),
) -> Result<OcDetail, Box<dyn std::error::Error>> {
    let mut d = OcDetail {
        entries: entry_starts.len(),
        entry_starts,
        fallbacks,
        los_time_matched: None,
        time_matched_endings: None,
        energy_saving_time_matched_percent: None,
    };
    let Some(los_time) = los_time else {
        return Ok(d);
    };
    if let Some(m) = los_at(s, params, setup, oc, los_time)? {
        d.energy_saving_time_matched_percent = m.energy_saving_time_matched_percent;
        d.los_time_matched = Some(m.los_time_matched);
        d.time_matched_endings = Some(m.time_matched_endings);
    }
    Ok(d)
}

/// LOS (which took `los_time`) flown again at the mission time of `run`, and what `run` saves
/// against it; `None` if `run` took no time.
fn los_at(
    s: &Scenario,
    params: &VehicleParams,
    setup: &Setup,
    run: &MissionSummary,
    los_time: f64,
) -> Result<Option<TimeMatched>, Box<dyn std::error::Error>> {
    if run.time <= 0.0 {
        return Ok(None);
    }
    let slower = time_matched(s, los_time, run.time);
    let r = fly(&slower, &setup.fly_settings(Method::Los, params))?;
    let matched =
        MissionSummary::new(&slower, "los (time-matched)", &r.result).with_episodes(&r.episodes);
    let e = Endings::of(&[matched.clone(), run.clone()]);
    Ok(Some(TimeMatched {
        energy_saving_time_matched_percent: relative_change(&e, matched.energy, run.energy)
            .map(|p| -p),
        los_time_matched: matched,
        time_matched_endings: e,
    }))
}

/// The comparison figure: every path with the route, waypoints, acceptance circles, obstacles
/// and where OC entries started; every energy and surge speed over time.
fn figure(s: &Scenario, c: &Comparison, runs: &[MissionResult], bounds: &[BoundPath]) -> String {
    let mut top = Panel::new("Top view", "y east (m)", "x north (m)").equal_aspect();
    let mut energy = Panel::new("Energy", "t (s)", "energy (J)");
    let mut speed = Panel::new("Surge speed", "t (s)", "u (m/s)");
    for (summary, r) in c.runs.iter().zip(runs) {
        let name = format!("WPG-{}", summary.method.to_uppercase());
        let col = |f: &dyn Fn(&rov_oc::sim::Sample) -> f64| -> Vec<f64> {
            r.log.iter().map(|x| f(&x.sample)).collect()
        };
        let t = col(&|x| x.t);
        top.add(Series::line(&name, col(&|x| x.eta[1]), col(&|x| x.eta[0])));
        energy.add(Series::line(&name, t.clone(), col(&|x| x.energy)));
        speed.add(Series::line(&name, t, col(&|x| x.nu[0])));
    }
    for (label, north, east) in bounds {
        top.add(Series::line(label, east.clone(), north.clone()).dashed());
    }
    let start = s.initial.position;
    top.marker(start[1], start[0], "start", Mark::Dot);
    let rho = format!("acceptance circle (rho = {} m)", s.route.acceptance_radius);
    for w in s.waypoints_ned() {
        top.marker(w[1], w[0], "waypoint", Mark::Square);
        top.circle(w[1], w[0], s.route.acceptance_radius, &rho);
    }
    rov_oc::report::draw_obstacles(&mut top, s);
    let oc = c.runs.iter().position(|r| r.method == "oc");
    if let (Some(d), Some(k)) = (&c.oc, oc) {
        for &t in &d.entry_starts {
            if let Some(x) = rov_oc::report::record_near(&runs[k], t) {
                top.marker(
                    x.sample.eta[1],
                    x.sample.eta[0],
                    "OC entry start",
                    Mark::Triangle,
                );
            }
        }
    }
    let names: Vec<String> = c.runs.iter().map(|r| r.method.to_uppercase()).collect();
    let mut fig = Figure::new(&format!("{}: {}", s.name, names.join(" vs ")), 2);
    fig.add(top);
    fig.add(energy);
    fig.add(speed);
    fig.render()
}

/// Run `rov-oc compare`.
pub fn run(a: Args) -> CliResult {
    let plot = Output::optional("--plot", a.plot.as_ref())?;
    claim_stdout(&[plot.as_ref()], a.json.then_some("--json"))?;
    let mut methods: Vec<Method> = Vec::new();
    for m in a.methods {
        if !methods.contains(&m) {
            methods.push(m);
        }
    }
    if methods.len() < 2 {
        return Err("--methods: give at least two different methods to compare".into());
    }
    let s = load_scenario(&a.scenario)?;
    let params = vehicle(a.params.as_ref(), Some(&s))?;
    let db = if methods.iter().any(|m| m.uses_database()) {
        check_kappa(a.kappa)?;
        Some(load_database(a.db.as_ref(), &params)?)
    } else {
        None
    };
    let setup = Setup {
        methods: &methods,
        nav: a.nav.into(),
        db: db.as_deref(),
        kappa: a.kappa,
    };
    let (mut c, runs) = compare(&s, &params, &setup)?;
    let mut paths = Vec::new();
    if a.bound {
        (c.bounds, paths) = bounds(&s, &params, &c, &runs);
    }
    if let Some(o) = &plot {
        o.write(figure(&s, &c, &runs, &paths).as_bytes(), "SVG")?;
    }
    if a.json {
        return print_json(&c);
    }
    out!("{}", c.to_text())?;
    Ok(())
}
