//! Reports of a mission run: the summary ([`MissionSummary`], text or JSON), the CSV time series
//! ([`write_csv`]) and the SVG figure ([`svg`], [`mission_figure`]).

pub mod svg;

use crate::guidance::mission::{MissionResult, Record, StopReason};
use crate::guidance::WaypointOutcome;
use crate::scenario::Scenario;
use serde::Serialize;
use std::fmt::Write as _;

/// A final value against the requested one.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FinalValue {
    /// Reached at the end of the run.
    pub reached: f64,
    /// Requested in the scenario (`None` if not given).
    pub requested: Option<f64>,
}

/// The summary of a mission run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MissionSummary {
    /// Scenario name.
    pub scenario: String,
    /// Guidance method.
    pub method: String,
    /// Why the run ended.
    pub stop: StopReason,
    /// Number of waypoints.
    pub waypoints: usize,
    /// Waypoints reached (Eq 5.3/5.7/5.8).
    pub reached: usize,
    /// Waypoints missed (Eq 5.4).
    pub missed: usize,
    /// Outcome per waypoint.
    pub outcomes: Vec<WaypointOutcome>,
    /// Mission time (s).
    pub time: f64,
    /// Energy from the simulator's energy meter (J), Eq 5.9-5.10.
    pub energy: f64,
    /// Final position `[x, y, z]` (m).
    pub position: [f64; 3],
    /// Final surge speed `u` (m/s) against `u_f`.
    pub u: FinalValue,
    /// Final heave speed `w` (m/s) against `w_f`.
    pub w: FinalValue,
    /// Final heading `psi` (deg, in (-180, 180]) against `psi_f`.
    pub psi_deg: FinalValue,
}

impl MissionSummary {
    /// Summarize `r`, a run of scenario `s` by `method`.
    pub fn new(s: &Scenario, method: &str, r: &MissionResult) -> Self {
        let f = &r.final_state;
        let count =
            |pred: fn(&WaypointOutcome) -> bool| r.outcomes.iter().filter(|o| pred(o)).count();
        Self {
            scenario: s.name.clone(),
            method: method.to_string(),
            stop: r.stop,
            waypoints: r.outcomes.len(),
            reached: count(|o| matches!(o, WaypointOutcome::Reached { .. })),
            missed: count(|o| matches!(o, WaypointOutcome::Missed { .. })),
            outcomes: r.outcomes.clone(),
            time: f.t,
            energy: f.energy,
            position: [f.eta[0], f.eta[1], f.eta[2]],
            u: FinalValue {
                reached: f.nu[0],
                requested: s.final_values.u,
            },
            w: FinalValue {
                reached: f.nu[2],
                requested: s.final_values.w,
            },
            psi_deg: FinalValue {
                reached: crate::vehicle::kinematics::wrap_pi(f.eta[5]).to_degrees(),
                requested: s.final_values.psi_deg,
            },
        }
    }

    /// The human-readable summary.
    pub fn to_text(&self) -> String {
        let mut o = String::new();
        let req = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.3}"));
        let _ = writeln!(o, "scenario   {}", self.scenario);
        let _ = writeln!(o, "method     {}", self.method);
        let _ = writeln!(o, "stopped    {}", self.stop);
        let _ = writeln!(
            o,
            "waypoints  {} reached, {} missed, {} pending (of {})",
            self.reached,
            self.missed,
            self.waypoints - self.reached - self.missed,
            self.waypoints
        );
        for (k, w) in self.outcomes.iter().enumerate() {
            let line = match w {
                WaypointOutcome::Pending => "pending".to_string(),
                WaypointOutcome::Reached { t, distance } => {
                    format!("reached at t = {t:.2} s ({distance:.2} m)")
                }
                WaypointOutcome::Missed { t, d_min } => {
                    format!("missed at t = {t:.2} s (closest {d_min:.2} m, Eq 5.4)")
                }
            };
            let _ = writeln!(o, "  wp {k:<3}   {line}");
        }
        let _ = writeln!(o, "time       {:.3} s", self.time);
        let _ = writeln!(o, "energy     {:.3} J", self.energy);
        let _ = writeln!(
            o,
            "position   x {:.3}  y {:.3}  z {:.3} m",
            self.position[0], self.position[1], self.position[2]
        );
        let _ = writeln!(
            o,
            "final u    {:.4} m/s (requested {})",
            self.u.reached,
            req(self.u.requested)
        );
        let _ = writeln!(
            o,
            "final w    {:.4} m/s (requested {})",
            self.w.reached,
            req(self.w.requested)
        );
        let _ = writeln!(
            o,
            "final psi  {:.3} deg (requested {})",
            self.psi_deg.reached,
            req(self.psi_deg.requested)
        );
        o
    }
}

/// The CSV header of [`write_csv`].
pub const CSV_HEADER: &str =
    "t,x,y,z,phi,theta,psi,u,v,w,p,q,r,T1,T2,T3,T4,power,energy,active_waypoint";

/// The mission log as CSV: time (s), eta (m, rad), nu (m/s, rad/s), actual thrusts (N), power (W),
/// energy (J) and the active waypoint index (empty when done). Full `f64` precision.
pub fn write_csv(log: &[Record]) -> String {
    let mut o = String::with_capacity(log.len() * 200 + 100);
    o.push_str(CSV_HEADER);
    o.push('\n');
    for r in log {
        let s = &r.sample;
        let _ = write!(o, "{}", s.t);
        for v in s.eta.iter().chain(&s.nu).chain(&s.thrust) {
            let _ = write!(o, ",{v}");
        }
        let _ = write!(o, ",{},{},", s.power, s.energy);
        if let Some(k) = r.active {
            let _ = write!(o, "{k}");
        }
        o.push('\n');
    }
    o
}

/// The mission figure: top view (trajectory, waypoints, acceptance and rho_max circles), depth
/// profile, speeds and thrusts over time.
pub fn mission_figure(s: &Scenario, r: &MissionResult) -> String {
    use svg::{Figure, Panel, Series};
    let t: Vec<f64> = r.log.iter().map(|x| x.sample.t).collect();
    let col = |f: &dyn Fn(&Record) -> f64| -> Vec<f64> { r.log.iter().map(f).collect() };
    let wps = s.waypoints_ned();
    let start = s.initial.position;
    // Top view: east (y) to the right, north (x) up.
    let mut top = Panel::new("Top view", "y east (m)", "x north (m)").equal_aspect();
    top.add(Series::line(
        "path",
        col(&|x| x.sample.eta[1]),
        col(&|x| x.sample.eta[0]),
    ));
    let mut route_y = vec![start[1]];
    let mut route_x = vec![start[0]];
    route_y.extend(wps.iter().map(|w| w[1]));
    route_x.extend(wps.iter().map(|w| w[0]));
    top.add(Series::line("route", route_y, route_x).dashed());
    for (k, w) in wps.iter().enumerate() {
        let missed = matches!(r.outcomes.get(k), Some(WaypointOutcome::Missed { .. }));
        top.circle(
            w[1],
            w[0],
            s.route.acceptance_radius,
            if missed { 3 } else { 2 },
        );
        top.circle(w[1], w[0], s.rho_max(), 4);
    }
    // Depth profile against distance north for the pitch plane, time otherwise.
    let mut depth = Panel::new("Depth", "t (s)", "z down (m)").inverted_y();
    depth.add(Series::line("z", t.clone(), col(&|x| x.sample.eta[2])));
    let mut speeds = Panel::new("Speeds", "t (s)", "m/s, deg/s / 10");
    speeds.add(Series::line("u", t.clone(), col(&|x| x.sample.nu[0])));
    speeds.add(Series::line("v", t.clone(), col(&|x| x.sample.nu[1])));
    speeds.add(Series::line("w", t.clone(), col(&|x| x.sample.nu[2])));
    speeds.add(Series::line(
        "r/10 (deg/s)",
        t.clone(),
        col(&|x| x.sample.nu[5].to_degrees() / 10.0),
    ));
    let mut thrusts = Panel::new("Thrusts", "t (s)", "N");
    for i in 0..4 {
        thrusts.add(Series::line(
            &format!("T{}", i + 1),
            t.clone(),
            col(&|x| x.sample.thrust[i]),
        ));
    }
    let mut fig = Figure::new(&format!("{} - LOS", s.name), 2);
    fig.add(top);
    fig.add(depth);
    fig.add(speeds);
    fig.add(thrusts);
    fig.render()
}
