//! Reports of a mission run: the summary ([`MissionSummary`], text or JSON), the CSV time series
//! ([`write_csv`], with the estimate columns [`write_mission_csv`]) and the SVG figure ([`svg`],
//! [`mission_figure`]).
//!
//! ## Output schema
//!
//! What the command line prints follows one schema (docs/output-schema.md lists every key):
//! keys are snake_case with the unit in the name (`time_s`, `energy_j`, `distance_m`,
//! `u_mps`, `psi_deg`, `r_deg_s`, `thrust_n`, `power_w`); angles are degrees, as on the
//! command line and in scenario files; an enum is a snake_case string, and one that carries
//! data is an object whose tag (`status`, `reason`) names the variant; every JSON document
//! carries [`SCHEMA_VERSION`]. Times are rounded to the decimals of the simulation step
//! ([`round_to_step`]), so that 131.5 s is printed as 131.5 and not 131.50000000002538.

pub mod arrival;
pub mod bound;
pub mod comparison;
pub mod energy;
mod figure;
#[doc(hidden)]
pub mod ocp;
pub mod svg;
#[doc(hidden)]
pub mod track;

use crate::guidance::approach::ApproachStatus;
pub use figure::{draw_obstacles, mission_figure, Marks};

use crate::guidance::avoid::Episode;
use crate::guidance::mission::{MissionResult, NavTrace, Record, StopReason};
use crate::guidance::WaypointOutcome;
use crate::scenario::{Flight, Scenario};
use crate::vehicle::thrusters::Thrusts;
use serde::Serialize;
use std::fmt::Write as _;

/// The version of the output schema, `schema_version` in every JSON document the command line
/// prints. Raised when a key is renamed or removed or its meaning or unit changes (adding a key
/// does not raise it).
pub use crate::input::SCHEMA_VERSION;

/// Decimals that a step `step` (s) needs: the smallest `d <= 9` with `step * 10^d` whole.
pub fn step_decimals(step: f64) -> usize {
    (0..=9)
        .find(|&d| {
            let x = step * 10f64.powi(d as i32);
            (x - x.round()).abs() < 1e-6
        })
        .unwrap_or(9)
}

/// `t` rounded to the decimals of `step` (a time accumulated in steps of 0.01 s drifts by
/// rounding error; this gives back the multiple of the step).
pub fn round_to_step(t: f64, step: f64) -> f64 {
    let scale = 10f64.powi(step_decimals(step) as i32);
    (t * scale).round() / scale
}

/// What happened to a waypoint, as reported.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WaypointReport {
    /// `pending`, `reached` or `missed`.
    pub status: &'static str,
    /// Time of acceptance or of the miss (s).
    pub time_s: Option<f64>,
    /// Distance when accepted, or the closest approach of a miss (m).
    pub distance_m: Option<f64>,
}

impl WaypointReport {
    /// The report of `o`, times rounded to `step`.
    pub fn new(o: &WaypointOutcome, step: f64) -> Self {
        let (status, t, d) = match *o {
            WaypointOutcome::Pending => ("pending", None, None),
            WaypointOutcome::Reached { t, distance } => ("reached", Some(t), Some(distance)),
            WaypointOutcome::Missed { t, d_min } => ("missed", Some(t), Some(d_min)),
        };
        Self {
            status,
            time_s: t.map(|t| round_to_step(t, step)),
            distance_m: d,
        }
    }
}

/// One database entry flown by the OC guidance, as reported.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EntryReport {
    /// When it started (s).
    pub start_time_s: f64,
    /// Grid index.
    pub index: usize,
    /// Key (`d=40,psi=45,ui=0.65,uf=0.65`).
    pub key: String,
    /// Mirrored (waypoint to port).
    pub mirrored: bool,
    /// The active waypoint.
    pub waypoint: usize,
    /// Distance to it at the selection (m).
    pub distance_m: f64,
    /// Heading error at the selection (deg, positive to starboard).
    pub heading_error_deg: f64,
}

impl EntryReport {
    /// The report of `u`, its time rounded to `step`.
    pub fn new(u: &crate::guidance::oc::EntryUse, step: f64) -> Self {
        Self {
            start_time_s: round_to_step(u.t, step),
            index: u.index,
            key: u.key.clone(),
            mirrored: u.mirrored,
            waypoint: u.waypoint,
            distance_m: u.distance,
            heading_error_deg: u.heading_error_deg,
        }
    }
}

/// The header of [`entries_csv`].
pub const ENTRIES_CSV_HEADER: &str =
    "start_time_s,key,index,mirrored,waypoint,distance_m,heading_error_deg";

/// The entries flown, as CSV ([`ENTRIES_CSV_HEADER`]).
pub fn entries_csv(entries: &[EntryReport]) -> String {
    let mut o = format!("{ENTRIES_CSV_HEADER}\n");
    for u in entries {
        let _ = writeln!(
            o,
            "{},\"{}\",{},{},{},{},{}",
            u.start_time_s,
            u.key,
            u.index,
            u.mirrored,
            u.waypoint,
            u.distance_m,
            u.heading_error_deg
        );
    }
    o
}

/// One avoidance episode of Algorithm 3, as reported.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EpisodeReport {
    /// First detection (s).
    pub start_time_s: f64,
    /// Hand-back (s); `None` if the run ended while avoiding.
    pub end_time_s: Option<f64>,
    /// The active waypoint at the first detection.
    pub waypoint: usize,
}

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
    pub outcomes: Vec<WaypointReport>,
    /// Mission time (s).
    #[serde(rename = "time_s")]
    pub time: f64,
    /// Energy from the simulator's energy meter (J), Eq 5.9-5.10.
    #[serde(rename = "energy_j")]
    pub energy: f64,
    /// Final position `[x, y, z]` (m).
    #[serde(rename = "position_m")]
    pub position: [f64; 3],
    /// Final surge speed `u` (m/s) against `u_f`.
    #[serde(rename = "final_u_mps")]
    pub u: FinalValue,
    /// Final heave speed `w` (m/s) against `w_f`.
    #[serde(rename = "final_w_mps")]
    pub w: FinalValue,
    /// Final heading `psi` (deg, in (-180, 180]) against `psi_f`.
    #[serde(rename = "final_psi_deg")]
    pub psi_deg: FinalValue,
    /// Horizontal length of the true path (m).
    #[serde(rename = "path_length_m")]
    pub path_length: f64,
    /// Thrust activity of each thruster (N/s, `T1..T4` on the DST-R-100-4): each actual
    /// thrust's total variation over the run divided by the mission time. Noise the autopilots
    /// answer shows here first; the energy meter charges it as well, since `|T|^1.5` is convex.
    #[serde(rename = "thrust_activity_n_per_s")]
    pub thrust_activity: Thrusts,
    /// Cross-track and vertical-track errors against the route ([`track`]).
    pub track: track::TrackErrors,
    /// Obstacles and collisions, when the scenario has obstacles.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub obstacles: Option<ObstacleSummary>,
    /// Navigation figures, when the run used the EKF.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub nav: Option<NavSummary>,
    /// The final values (`psi_f`, `u_f`): met or why not ([`arrival`]); absent when none was
    /// requested.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub arrival: Option<arrival::Arrival>,
    /// The simulation step (s) the times are rounded to.
    #[serde(skip)]
    pub step: f64,
}

/// Obstacle figures of a run (Sec 5.5).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ObstacleSummary {
    /// Number of obstacles.
    pub count: usize,
    /// `true` if the vehicle touched an obstacle (the run then stopped, reason `collision`).
    pub collided: bool,
    /// Time of the first collision (s).
    #[serde(rename = "first_collision_time_s")]
    pub first_collision_t: Option<f64>,
    /// Minimum clearance between the vehicle's 0.3 m circle and any obstacle at its depth (m);
    /// `None` if no obstacle was ever at the vehicle's depth.
    #[serde(rename = "min_clearance_m")]
    pub min_clearance: Option<f64>,
    /// Time of the minimum clearance (s).
    #[serde(rename = "min_clearance_time_s")]
    pub min_clearance_t: Option<f64>,
    /// Algorithm 3's avoidance episodes (empty if the guidance was not wrapped).
    pub episodes: Vec<EpisodeReport>,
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
    #[serde(rename = "settling_time_s")]
    pub settling_time: [Option<f64>; 4],
    /// Per component, the fraction of samples after [`NAV_SETTLE_S`] with the error inside
    /// 3 sigma.
    #[serde(rename = "inside_3sigma_fraction")]
    pub inside_3sigma: [f64; 4],
    /// Horizontal position error RMS after [`NAV_SETTLE_S`] (m).
    #[serde(rename = "position_rmse_m")]
    pub position_rmse: f64,
    /// Largest horizontal position error after [`NAV_SETTLE_S`] (m).
    #[serde(rename = "position_error_max_m")]
    pub position_error_max: f64,
    /// Heading error RMS after [`NAV_SETTLE_S`] (deg).
    pub heading_rmse_deg: f64,
    /// Mean NEES of the full state (4 degrees of freedom) after [`NAV_SETTLE_S`]; 4 for a
    /// consistent filter.
    pub nees_mean: f64,
    /// Fraction of the samples after [`NAV_SETTLE_S`] whose NEES is inside the two-sided 95 %
    /// chi-square band of 4 degrees of freedom, `[0.48, 11.1]`; 0.95 for a consistent filter.
    #[serde(rename = "nees_inside_95_fraction")]
    pub nees_inside_95: f64,
    /// Per waypoint, the true distance (waypoint metric) at the recorded sample nearest to
    /// its acceptance; the guidance accepted on the estimate (m).
    #[serde(rename = "true_distance_at_acceptance_m")]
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
        let (nees_mean, nees_inside_95) = nees_figures(after.iter().map(|&k| nav.records[k].nees));
        let wps = s.waypoints_ned();
        let tracker = crate::guidance::WaypointTracker::new(wps.clone(), s.plane(), 1.0, 2.0);
        let true_distance_at_acceptance = r
            .outcomes
            .iter()
            .zip(&wps)
            .map(|(o, w)| match o {
                WaypointOutcome::Reached { t: ta, .. } => {
                    let k = nearest_sample(&t, *ta)?;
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
            nees_mean,
            nees_inside_95,
            true_distance_at_acceptance,
        })
    }
}

/// The index of the sample of the ascending times `t` nearest to `ta` (the earlier one on a
/// tie), found by bisection: a summary looks one up per waypoint.
fn nearest_sample(t: &[f64], ta: f64) -> Option<usize> {
    nearest_index(t, |&x| x, ta)
}

/// The index of the item of `items`, in ascending `time`, nearest in time to `ta` (the earlier
/// one on a tie), by bisection.
fn nearest_index<T>(items: &[T], time: impl Fn(&T) -> f64, ta: f64) -> Option<usize> {
    let after = items.partition_point(|x| time(x) < ta);
    let gap = |k: usize| (time(&items[k]) - ta).abs();
    match (after.checked_sub(1), (after < items.len()).then_some(after)) {
        (Some(b), Some(a)) if gap(a) < gap(b) => Some(a),
        (Some(b), _) => Some(b),
        (None, a) => a,
    }
}

/// The record of the log of `r` nearest in time to `t` (the earlier one on a tie), found by
/// bisection: a figure marks one per database entry flown, so a scan of the log for each made
/// the work grow with the square of the route.
pub fn record_near(r: &MissionResult, t: f64) -> Option<&Record> {
    nearest_index(&r.log, |x| x.sample.t, t).map(|k| &r.log[k])
}

/// Mean NEES and the fraction inside the per-sample 95 % band of chi-square with 4 degrees of
/// freedom; NaN for no samples.
fn nees_figures(nees: impl Iterator<Item = f64>) -> (f64, f64) {
    use crate::nav::consistency::chi2_quantile;
    let (lo, hi) = (chi2_quantile(0.025, 4.0), chi2_quantile(0.975, 4.0));
    let (mut sum, mut inside, mut n) = (0.0, 0usize, 0usize);
    for v in nees {
        sum += v;
        inside += usize::from((lo..=hi).contains(&v));
        n += 1;
    }
    (sum / n as f64, inside as f64 / n as f64)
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
        Self::judged(s, method, r, None)
    }

    /// The summary of `f`, a flight of `s`, as the commands print it: Algorithm 3's episodes,
    /// and the verdict on the final values with the final approach's status.
    pub fn of_flight(s: &Scenario, f: &Flight) -> Self {
        Self::judged(s, f.method.name(), &f.result, f.approach).with_episodes(&f.episodes)
    }

    /// [`Self::new`], the final values judged with the final approach's status `approach`.
    fn judged(
        s: &Scenario,
        method: &str,
        r: &MissionResult,
        approach: Option<ApproachStatus>,
    ) -> Self {
        let f = &r.final_state;
        let count =
            |pred: fn(&WaypointOutcome) -> bool| r.outcomes.iter().filter(|o| pred(o)).count();
        let step = s.sim.dt;
        let at = |t: Option<f64>| t.map(|t| round_to_step(t, step));
        Self {
            scenario: s.name.clone(),
            method: method.to_string(),
            stop: r.stop,
            waypoints: r.outcomes.len(),
            reached: count(|o| matches!(o, WaypointOutcome::Reached { .. })),
            missed: count(|o| matches!(o, WaypointOutcome::Missed { .. })),
            outcomes: r
                .outcomes
                .iter()
                .map(|o| WaypointReport::new(o, step))
                .collect(),
            time: round_to_step(f.t, step),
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
            thrust_activity: r.thrust_variation.map(|v| v / f.t.max(1e-9)),
            track: track::track_errors(s, r),
            obstacles: (!s.obstacles.is_empty()).then(|| ObstacleSummary {
                count: s.obstacles.len(),
                collided: r.clearance.collided,
                first_collision_t: at(r.clearance.first_collision_t),
                min_clearance: r.clearance.min_clearance,
                min_clearance_t: at(r.clearance.min_clearance_t),
                episodes: Vec::new(),
            }),
            nav: NavSummary::new(s, r),
            arrival: arrival::arrival(s, r, approach),
            step,
        }
    }

    /// The same summary with Algorithm 3's avoidance episodes.
    pub fn with_episodes(mut self, episodes: &[Episode]) -> Self {
        let at = |t: f64| round_to_step(t, self.step);
        if let Some(o) = self.obstacles.as_mut() {
            o.episodes = episodes
                .iter()
                .map(|e| EpisodeReport {
                    start_time_s: at(e.start),
                    end_time_s: e.end.map(at),
                    waypoint: e.waypoint,
                })
                .collect();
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
        if let Some(a) = &self.arrival {
            let _ = match &a.why {
                None => writeln!(o, "arrival    final values met at the last waypoint"),
                Some(why) => writeln!(o, "arrival    final values not met: {why}"),
            };
        }
        self.track_text(&mut o);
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
            let (t, d) = (
                w.time_s.unwrap_or(f64::NAN),
                w.distance_m.unwrap_or(f64::NAN),
            );
            let line = match w.status {
                "reached" => format!("reached at t = {t:.2} s ({d:.2} m)"),
                "missed" => format!("missed at t = {t:.2} s (closest {d:.2} m, Eq 5.4)"),
                other => other.to_string(),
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

    /// Cross-track and vertical-track errors, leg ends and thrust activity.
    fn track_text(&self, o: &mut String) {
        let tr = &self.track;
        let _ = writeln!(
            o,
            "track      cross-track RMS {:.3} m, max {:.3} m; vertical-track RMS {:.3} m, max {:.3} m",
            tr.cross_track_rms, tr.cross_track_max, tr.vertical_track_rms, tr.vertical_track_max
        );
        let ends: Vec<String> = tr
            .leg_ends
            .iter()
            .map(|l| {
                format!(
                    "{}: {:+.3}/{:+.3}",
                    l.waypoint, l.cross_track, l.vertical_track
                )
            })
            .collect();
        let _ = writeln!(o, "leg ends   cross/vertical-track (m) {}", ends.join("  "));
        let a: Vec<String> = (self.thrust_activity.iter().enumerate())
            .map(|(i, v)| format!("T{} {v:.3}", i + 1))
            .collect();
        let _ = writeln!(
            o,
            "activity   {} N/s (total variation per second)",
            a.join("  ")
        );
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
            "           NEES mean {:.2} (4 if consistent), {:.1}% of samples inside its 95% band",
            self.nees_mean,
            100.0 * self.nees_inside_95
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

/// The CSV header of [`write_csv`] for a four-thruster vehicle (the DST-R-100-4):
/// [`csv_header`]`(4)`.
pub const CSV_HEADER: &str = "t_s,x_m,y_m,z_m,phi_deg,theta_deg,psi_deg,u_mps,v_mps,w_mps,\
                              p_deg_s,q_deg_s,r_deg_s,t1_n,t2_n,t3_n,t4_n,power_w,energy_j,\
                              active_waypoint";

/// The CSV header of [`write_csv`] for a vehicle of `thrusters` thrusters: the unit in every
/// column name, angles in degrees, one column `t<i>_n` per thruster.
pub fn csv_header(thrusters: usize) -> String {
    let t: String = (1..=thrusters).map(|i| format!("t{i}_n,")).collect();
    format!(
        "t_s,x_m,y_m,z_m,phi_deg,theta_deg,psi_deg,u_mps,v_mps,w_mps,p_deg_s,q_deg_s,r_deg_s,\
         {t}power_w,energy_j,active_waypoint"
    )
}

/// The mission log as CSV: time (s, with the decimals of the simulation step `step`), eta (m,
/// deg; `psi` continuous, not wrapped), nu (m/s, deg/s), actual thrusts (N), power (W), energy
/// (J) and the active waypoint index (empty when done). Other values at full `f64` precision.
pub fn write_csv(log: &[Record], step: f64) -> String {
    let decimals = step_decimals(step);
    let mut o = String::with_capacity(log.len() * 200 + 100);
    o.push_str(&csv_header(
        log.first().map_or(0, |r| r.sample.thrust.len()),
    ));
    o.push('\n');
    for r in log {
        let s = &r.sample;
        let _ = write!(o, "{:.decimals$}", s.t);
        for (i, v) in s.eta.iter().chain(&s.nu).enumerate() {
            let angle = matches!(i, 3..=5 | 9..=11);
            let _ = write!(o, ",{}", if angle { v.to_degrees() } else { *v });
        }
        for v in &s.thrust {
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
/// estimate (m, deg) and its 1-sigma standard deviations (m, deg).
pub const CSV_NAV_COLUMNS: &str =
    "x_hat_m,y_hat_m,z_hat_m,psi_hat_deg,sigma_x_m,sigma_y_m,sigma_z_m,sigma_psi_deg";

/// The last CSV columns of every run: the cross-track and vertical-track errors against the
/// route (m, [`track`]), empty where no leg is active.
pub const CSV_TRACK_COLUMNS: &str = "cross_track_m,vertical_track_m";

/// The CSV of a run of `s` stepped at `step` (s): [`write_csv`]'s columns, with a navigation
/// trace the [`CSV_NAV_COLUMNS`], then the [`CSV_TRACK_COLUMNS`].
pub fn write_mission_csv(s: &Scenario, r: &MissionResult, step: f64) -> String {
    let base = write_csv(&r.log, step);
    let errors = track::sample_errors(s, r);
    let mut o = String::with_capacity(base.len() + r.log.len() * 200);
    for (k, line) in base.lines().enumerate() {
        o.push_str(line);
        if k == 0 {
            if r.nav.is_some() {
                o.push(',');
                o.push_str(CSV_NAV_COLUMNS);
            }
            o.push(',');
            o.push_str(CSV_TRACK_COLUMNS);
            o.push('\n');
            continue;
        }
        if let Some(nav) = &r.nav {
            match nav.records.get(k - 1) {
                Some(n) => {
                    let deg = |i: usize, v: f64| if i == 3 { v.to_degrees() } else { v };
                    for (i, v) in n.estimate.iter().enumerate() {
                        let _ = write!(o, ",{}", deg(i, *v));
                    }
                    for (i, v) in n.std.iter().enumerate() {
                        let _ = write!(o, ",{}", deg(i, *v));
                    }
                }
                None => o.push_str(",,,,,,,,"),
            }
        }
        match errors.get(k - 1).copied().flatten() {
            Some((c, v)) => {
                let _ = write!(o, ",{c},{v}");
            }
            None => o.push_str(",,"),
        }
        o.push('\n');
    }
    o
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_csv_header_has_a_column_per_thruster() {
        assert_eq!(super::csv_header(4), super::CSV_HEADER);
        let eight = super::csv_header(8);
        assert!(
            eight.contains(",t1_n,") && eight.contains(",t8_n,power_w,"),
            "{eight}"
        );
    }

    /// The nearest sample by bisection is the one a scan of every sample finds, ties to the
    /// earlier one, before the first and past the last sample included.
    #[test]
    fn the_nearest_sample_is_the_one_a_scan_finds() {
        let t: Vec<f64> = (0..50)
            .map(|k| 0.5 * k as f64 + 0.1 * (k % 3) as f64)
            .collect();
        for i in 0..=600 {
            let ta = -2.0 + 0.05 * i as f64;
            let scan =
                (0..t.len()).min_by(|&a, &b| (t[a] - ta).abs().total_cmp(&(t[b] - ta).abs()));
            assert_eq!(super::nearest_sample(&t, ta), scan, "{ta}");
        }
        assert_eq!(super::nearest_sample(&[], 1.0), None);
    }
}
