//! Reports of a mission run: the summary ([`MissionSummary`], text or JSON), the CSV time series
//! ([`write_csv`], with the estimate columns [`write_mission_csv`]) and the SVG figure ([`svg`],
//! [`mission_figure`]).

pub mod energy;
pub mod svg;

use crate::guidance::avoid::Episode;
use crate::guidance::mission::{MissionResult, NavTrace, Record, StopReason};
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
    /// Horizontal length of the true path (m).
    pub path_length: f64,
    /// Obstacles and collisions, when the scenario has obstacles.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub obstacles: Option<ObstacleSummary>,
    /// Navigation figures, when the run used the EKF.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub nav: Option<NavSummary>,
}

/// Obstacle figures of a run (Sec 5.5).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ObstacleSummary {
    /// Number of obstacles.
    pub count: usize,
    /// `true` if the vehicle touched an obstacle (the run then stopped, reason `collision`).
    pub collided: bool,
    /// Time of the first collision (s).
    pub first_collision_t: Option<f64>,
    /// Minimum clearance between the vehicle's 0.3 m circle and any obstacle at its depth (m);
    /// `None` if no obstacle was ever at the vehicle's depth.
    pub min_clearance: Option<f64>,
    /// Time of the minimum clearance (s).
    pub min_clearance_t: Option<f64>,
    /// Algorithm 3's avoidance episodes (empty if the guidance was not wrapped).
    pub episodes: Vec<Episode>,
}

/// Time after the start from which the estimation error is judged (s): the EKF's settling
/// time in `docs/navigation.md` is 5-6 s for x and y (1.5 m fixes at 1 Hz), 10 s leaves a margin.
pub const NAV_SETTLE_S: f64 = 10.0;

/// Navigation figures of a run with the EKF in the loop (from the recorded samples).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NavSummary {
    /// Filter errors (skipped steps).
    pub filter_errors: usize,
    /// Per component `[x, y, z, psi]`: the first time from which the error stays within
    /// 3 sigma for 10 s (s); `None` if never.
    pub settling_time: [Option<f64>; 4],
    /// Per component, the fraction of samples after [`NAV_SETTLE_S`] with the error inside
    /// 3 sigma.
    pub inside_3sigma: [f64; 4],
    /// Horizontal position error RMS after [`NAV_SETTLE_S`] (m).
    pub position_rmse: f64,
    /// Largest horizontal position error after [`NAV_SETTLE_S`] (m).
    pub position_error_max: f64,
    /// Heading error RMS after [`NAV_SETTLE_S`] (deg).
    pub heading_rmse_deg: f64,
    /// Per waypoint, the true distance (waypoint metric) at the recorded sample nearest to
    /// its acceptance; the guidance accepted on the estimate.
    pub true_distance_at_acceptance: Vec<Option<f64>>,
}

impl NavSummary {
    /// The figures of `r`, a run of `s`; `None` without a navigation trace.
    pub fn new(s: &Scenario, r: &MissionResult) -> Option<Self> {
        let nav = r.nav.as_ref()?;
        let n = nav.records.len().min(r.log.len());
        let t: Vec<f64> = r.log[..n].iter().map(|x| x.sample.t).collect();
        let err = |k: usize, i: usize| nav_error(&r.log[k], nav, k, i);
        let sd = |k: usize, i: usize| nav.records[k].std[i];
        let settling_time = std::array::from_fn(|i| {
            crate::nav::consistency::settling_time(&t, |k| err(k, i), |k| sd(k, i), 3.0, 10.0)
        });
        let after: Vec<usize> = (0..n).filter(|&k| t[k] >= NAV_SETTLE_S).collect();
        let frac = |i: usize| {
            if after.is_empty() {
                f64::NAN
            } else {
                after
                    .iter()
                    .filter(|&&k| err(k, i).abs() <= 3.0 * sd(k, i))
                    .count() as f64
                    / after.len() as f64
            }
        };
        let pe = |k: usize| err(k, 0).hypot(err(k, 1));
        let position_rmse = crate::nav::consistency::rms(after.iter().map(|&k| pe(k)));
        let position_error_max = after.iter().map(|&k| pe(k)).fold(f64::NAN, f64::max);
        let heading_rmse_deg =
            crate::nav::consistency::rms(after.iter().map(|&k| err(k, 3))).to_degrees();
        let wps = s.waypoints_ned();
        let tracker = crate::guidance::WaypointTracker::new(wps.clone(), s.plane(), 1.0, 2.0);
        let true_distance_at_acceptance = r
            .outcomes
            .iter()
            .zip(&wps)
            .map(|(o, w)| match o {
                WaypointOutcome::Reached { t: ta, .. } => {
                    let k =
                        (0..n).min_by(|&a, &b| (t[a] - ta).abs().total_cmp(&(t[b] - ta).abs()))?;
                    let e = &r.log[k].sample.eta;
                    Some(tracker.distance(&[e[0], e[1], e[2]], w))
                }
                _ => None,
            })
            .collect();
        Some(Self {
            filter_errors: nav.errors,
            settling_time,
            inside_3sigma: std::array::from_fn(frac),
            position_rmse,
            position_error_max,
            heading_rmse_deg,
            true_distance_at_acceptance,
        })
    }
}

/// Estimation error `truth - estimate` of component `i` (`x, y, z, psi`; heading wrapped) at
/// log record `k`.
fn nav_error(rec: &Record, nav: &NavTrace, k: usize, i: usize) -> f64 {
    let e = &rec.sample.eta;
    let truth = [e[0], e[1], e[2], e[5]];
    let d = truth[i] - nav.records[k].estimate[i];
    if i == 3 {
        crate::vehicle::kinematics::wrap_pi(d)
    } else {
        d
    }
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
            path_length: r.path_length,
            obstacles: (!s.obstacles.is_empty()).then(|| ObstacleSummary {
                count: s.obstacles.len(),
                collided: r.clearance.collided,
                first_collision_t: r.clearance.first_collision_t,
                min_clearance: r.clearance.min_clearance,
                min_clearance_t: r.clearance.min_clearance_t,
                episodes: Vec::new(),
            }),
            nav: NavSummary::new(s, r),
        }
    }

    /// The same summary with Algorithm 3's avoidance episodes.
    pub fn with_episodes(mut self, episodes: &[Episode]) -> Self {
        if let Some(o) = self.obstacles.as_mut() {
            o.episodes = episodes.to_vec();
        }
        self
    }

    /// The human-readable summary.
    pub fn to_text(&self) -> String {
        let mut o = String::new();
        let _ = writeln!(o, "scenario   {}", self.scenario);
        let _ = writeln!(o, "method     {}", self.method);
        let _ = writeln!(o, "stopped    {}", self.stop);
        self.waypoints_text(&mut o);
        self.final_text(&mut o);
        if let Some(ob) = &self.obstacles {
            ob.write_text(&mut o);
        }
        if let Some(n) = &self.nav {
            n.write_text(&mut o);
        }
        o
    }

    /// The waypoint counts and each waypoint's outcome.
    fn waypoints_text(&self, o: &mut String) {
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
    }

    /// Time, energy, final position and values, path length.
    fn final_text(&self, o: &mut String) {
        let req = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.3}"));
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
        let _ = writeln!(o, "path       {:.3} m", self.path_length);
    }
}

impl ObstacleSummary {
    /// Obstacles, collision, clearance and avoidance lines of the text summary.
    fn write_text(&self, o: &mut String) {
        let opt = |v: Option<f64>, unit: &str| v.map_or("-".into(), |v| format!("{v:.3} {unit}"));
        let _ = writeln!(
            o,
            "obstacles  {}, collided: {}{}",
            self.count,
            if self.collided { "YES" } else { "no" },
            self.first_collision_t
                .map_or(String::new(), |t| format!(" at t = {t:.2} s"))
        );
        let _ = writeln!(
            o,
            "clearance  min {} at t = {}",
            opt(self.min_clearance, "m"),
            opt(self.min_clearance_t, "s")
        );
        let _ = writeln!(o, "avoidance  {} episode(s)", self.episodes.len());
    }
}

impl NavSummary {
    /// The navigation lines of the text summary.
    fn write_text(&self, o: &mut String) {
        let _ = writeln!(
            o,
            "nav        EKF; after {NAV_SETTLE_S} s: position RMSE {:.3} m (max {:.3} m), heading RMSE {:.3} deg",
            self.position_rmse, self.position_error_max, self.heading_rmse_deg
        );
        let _ = writeln!(
            o,
            "           inside 3 sigma: x {:.1}%  y {:.1}%  z {:.1}%  psi {:.1}%; filter errors {}",
            100.0 * self.inside_3sigma[0],
            100.0 * self.inside_3sigma[1],
            100.0 * self.inside_3sigma[2],
            100.0 * self.inside_3sigma[3],
            self.filter_errors
        );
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

/// The extra CSV columns of a run with the EKF in the loop, after [`CSV_HEADER`]'s: the
/// estimate (m, rad) and its 1-sigma standard deviations (m, rad).
pub const CSV_NAV_COLUMNS: &str = "x_hat,y_hat,z_hat,psi_hat,sx,sy,sz,spsi";

/// The CSV of a run: [`write_csv`]'s columns, and with a navigation trace the
/// [`CSV_NAV_COLUMNS`] after them.
pub fn write_mission_csv(r: &MissionResult) -> String {
    let Some(nav) = &r.nav else {
        return write_csv(&r.log);
    };
    let base = write_csv(&r.log);
    let mut o = String::with_capacity(base.len() + r.log.len() * 160);
    for (k, line) in base.lines().enumerate() {
        o.push_str(line);
        if k == 0 {
            o.push(',');
            o.push_str(CSV_NAV_COLUMNS);
        } else if let Some(n) = nav.records.get(k - 1) {
            for v in n.estimate.iter().chain(&n.std) {
                let _ = write!(o, ",{v}");
            }
        } else {
            o.push_str(",,,,,,,,");
        }
        o.push('\n');
    }
    o
}

/// The mission figure: top view (trajectory, waypoints, acceptance and rho_max circles), depth
/// profile, speeds and thrusts over time; with the EKF in the loop, its errors and bounds.
pub fn mission_figure(s: &Scenario, method: &str, r: &MissionResult) -> String {
    let t: Vec<f64> = r.log.iter().map(|x| x.sample.t).collect();
    let mut fig = svg::Figure::new(&format!("{} - {}", s.name, method.to_uppercase()), 2);
    fig.add(top_view(s, r));
    for p in time_panels(r, &t) {
        fig.add(p);
    }
    if let Some(nav) = &r.nav {
        for p in nav_panels(r, nav, &t) {
            fig.add(p);
        }
    }
    fig.render()
}

/// One column of the log.
fn column(r: &MissionResult, f: impl Fn(&Record) -> f64) -> Vec<f64> {
    r.log.iter().map(f).collect()
}

/// Top view, east (y) to the right, north (x) up: the path, the route, the circles of
/// acceptance and `rho_max`, and the obstacles.
fn top_view(s: &Scenario, r: &MissionResult) -> svg::Panel {
    use svg::{Panel, Series};
    let wps = s.waypoints_ned();
    let start = s.initial.position;
    let mut top = Panel::new("Top view", "y east (m)", "x north (m)").equal_aspect();
    top.add(Series::line(
        "path",
        column(r, |x| x.sample.eta[1]),
        column(r, |x| x.sample.eta[0]),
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
    for ob in s.obstacles() {
        match &ob.shape {
            crate::world::Shape::Circle { center, radius } => {
                top.circle(center[1], center[0], *radius, 7);
            }
            crate::world::Shape::Polygon { vertices } => {
                let mut ys: Vec<f64> = vertices.iter().map(|v| v[1]).collect();
                let mut xs: Vec<f64> = vertices.iter().map(|v| v[0]).collect();
                ys.push(vertices[0][1]);
                xs.push(vertices[0][0]);
                top.add(Series::line("obstacle", ys, xs));
            }
        }
    }
    top
}

/// Depth, speeds and thrusts against time `t`.
fn time_panels(r: &MissionResult, t: &[f64]) -> [svg::Panel; 3] {
    use svg::{Panel, Series};
    let line =
        |label: &str, f: &dyn Fn(&Record) -> f64| Series::line(label, t.to_vec(), column(r, f));
    let mut depth = Panel::new("Depth", "t (s)", "z down (m)").inverted_y();
    depth.add(line("z", &|x| x.sample.eta[2]));
    let mut speeds = Panel::new("Speeds", "t (s)", "m/s, deg/s / 10");
    speeds.add(line("u", &|x| x.sample.nu[0]));
    speeds.add(line("v", &|x| x.sample.nu[1]));
    speeds.add(line("w", &|x| x.sample.nu[2]));
    speeds.add(line("r/10 (deg/s)", &|x| {
        x.sample.nu[5].to_degrees() / 10.0
    }));
    let mut thrusts = Panel::new("Thrusts", "t (s)", "N");
    for i in 0..4 {
        thrusts.add(line(&format!("T{}", i + 1), &|x| x.sample.thrust[i]));
    }
    [depth, speeds, thrusts]
}

/// The EKF's estimation errors (true - estimate) with their 3-sigma bounds: x and y; z and psi.
fn nav_panels(r: &MissionResult, nav: &NavTrace, t: &[f64]) -> [svg::Panel; 2] {
    use svg::{Panel, Series};
    let n = nav.records.len().min(r.log.len());
    let t = &t[..n];
    let e = |i: usize, scale: f64| -> Vec<f64> {
        (0..n)
            .map(|k| scale * nav_error(&r.log[k], nav, k, i))
            .collect()
    };
    let b = |i: usize, sign: f64, scale: f64| -> Vec<f64> {
        (0..n)
            .map(|k| sign * 3.0 * scale * nav.records[k].std[i])
            .collect()
    };
    let mut pos = Panel::new("Estimation error (true - EKF)", "t (s)", "m");
    pos.add(Series::line("x error", t.to_vec(), e(0, 1.0)));
    pos.add(Series::line("y error", t.to_vec(), e(1, 1.0)));
    pos.add(Series::line("+3 sigma x", t.to_vec(), b(0, 1.0, 1.0)).dashed());
    pos.add(Series::line("-3 sigma x", t.to_vec(), b(0, -1.0, 1.0)).dashed());
    pos.add(Series::line("+3 sigma y", t.to_vec(), b(1, 1.0, 1.0)).dashed());
    pos.add(Series::line("-3 sigma y", t.to_vec(), b(1, -1.0, 1.0)).dashed());
    let mut hd = Panel::new("Depth and heading error (true - EKF)", "t (s)", "m, deg");
    let deg = 180.0 / std::f64::consts::PI;
    hd.add(Series::line("z error (m)", t.to_vec(), e(2, 1.0)));
    hd.add(Series::line("psi error (deg)", t.to_vec(), e(3, deg)));
    hd.add(Series::line("+3 sigma z", t.to_vec(), b(2, 1.0, 1.0)).dashed());
    hd.add(Series::line("-3 sigma z", t.to_vec(), b(2, -1.0, 1.0)).dashed());
    hd.add(Series::line("+3 sigma psi", t.to_vec(), b(3, 1.0, deg)).dashed());
    hd.add(Series::line("-3 sigma psi", t.to_vec(), b(3, -1.0, deg)).dashed());
    [pos, hd]
}
