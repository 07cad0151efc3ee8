//! The seeded random-mission harness: [`super::random_mission`]'s missions flown by each
//! guidance method, with per-run outcomes, per-method tallies and the diagnostics that explain
//! the failures. `rov-oc batch-missions` prints it; a 50-mission version runs in `cargo test`.
//!
//! Every method flies a mission through the entry point `rov-oc guide` flies through
//! ([`crate::scenario::fly`]): the same plant (the [`MissionSettings::vehicle`], which the
//! database must have been built for), the same current, the same navigation, and wrapped in
//! Algorithm 3 when the mission has obstacles. A run that panics is caught and counted as
//! [`Ending::Panic`], so one bad run cannot hide the others.
//!
//! ## What is judged
//!
//! * The **ending** ([`Ending`]): every waypoint reached, some missed (Eq 5.4), stuck, a
//!   collision, the time limit, a non-finite state, or a panic.
//! * The **final values**: with `psi_f` or `u_f` requested, whether the last waypoint was
//!   reached with them, within [`FinalTolerance`] (the state at acceptance, which ends the run):
//!   the verdict of [`crate::report::arrival`], which `rov-oc guide` prints.
//!   [`Tally::final_ok`] counts this over the missions whose last leg is longer than four
//!   acceptance radii ([`RunOutcome::long_last_leg`]): shorter ones leave no room to turn.
//! * **Diagnostics**: per leg, the heading change the vehicle faced when the leg became active
//!   (bearing to the waypoint minus the heading then); for a stuck run, that of the leg it
//!   stuck on; the last leg's length against the acceptance radius; the gap between `psi_f` and
//!   the last leg's direction; the final-value errors.
//!
//! Results do not depend on the number of threads: each mission has its own random stream and
//! the results are sorted by mission and method.

use super::random_mission::{mission, MissionSpec};
use crate::db::format::Database;
use crate::guidance::approach::ApproachStatus;
use crate::guidance::method::Method;
use crate::guidance::mission::{MissionResult, StopReason};
use crate::guidance::oc::DEFAULT_DISTANCE_KAPPA;
use crate::guidance::Plane;
use crate::guidance::WaypointOutcome;
use crate::report::arrival::{FinalCheck, FinalTolerance};
use crate::scenario::{Flight, FlySettings, NavMode, Scenario};
use crate::vehicle::kinematics::wrap_pi;
use crate::vehicle::VehicleParams;
use rayon::prelude::*;
use serde::Serialize;

/// What a batch flies and how.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MissionSettings {
    /// The random missions.
    pub spec: MissionSpec,
    /// The vehicle flown.
    #[serde(skip)]
    pub vehicle: VehicleParams,
    /// Navigation of every run.
    pub nav: NavMode,
    /// Algorithm 2's distance constant for OC runs.
    pub kappa: f64,
    /// Final-value tolerance.
    pub tolerance: FinalTolerance,
}

impl Default for MissionSettings {
    /// The default missions on the DST-R-100-4, true-state navigation, Algorithm 2's default
    /// `kappa` ([`DEFAULT_DISTANCE_KAPPA`]).
    fn default() -> Self {
        Self {
            spec: MissionSpec::default(),
            vehicle: VehicleParams::dst_r100_4(),
            nav: NavMode::Truth,
            kappa: DEFAULT_DISTANCE_KAPPA,
            tolerance: FinalTolerance::default(),
        }
    }
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "ending", rename_all = "snake_case")]
pub enum Ending {
    /// Every waypoint reached.
    Completed,
    /// The run completed, with `count` waypoints missed (Eq 5.4).
    MissedWaypoints {
        /// Waypoints missed.
        count: usize,
    },
    /// No progress towards `waypoint` for the stuck time.
    Stuck {
        /// The active waypoint.
        waypoint: usize,
    },
    /// The vehicle touched an obstacle.
    Collision,
    /// The time limit elapsed.
    TimeLimit,
    /// The state became non-finite.
    Diverged,
    /// The run could not be set up (e.g. an invalid database).
    Failed {
        /// Why.
        reason: String,
    },
    /// The run panicked.
    Panic {
        /// The panic message.
        message: String,
    },
}

impl Ending {
    /// The short name used in tallies.
    pub fn name(&self) -> &'static str {
        match self {
            Ending::Completed => "completed",
            Ending::MissedWaypoints { .. } => "missed",
            Ending::Stuck { .. } => "stuck",
            Ending::Collision => "collision",
            Ending::TimeLimit => "time_limit",
            Ending::Diverged => "diverged",
            Ending::Failed { .. } => "failed",
            Ending::Panic { .. } => "panic",
        }
    }

    fn of(r: &MissionResult) -> Self {
        let missed = r
            .outcomes
            .iter()
            .filter(|o| matches!(o, WaypointOutcome::Missed { .. }))
            .count();
        match r.stop {
            StopReason::Completed if missed == 0 => Ending::Completed,
            StopReason::Completed => Ending::MissedWaypoints { count: missed },
            StopReason::Stuck { waypoint } => Ending::Stuck { waypoint },
            StopReason::Collision { .. } => Ending::Collision,
            StopReason::TimeLimit => Ending::TimeLimit,
            StopReason::Diverged => Ending::Diverged,
        }
    }
}

/// One run: a mission flown by a method.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunOutcome {
    /// Mission index.
    pub mission: u64,
    /// Method.
    pub method: Method,
    /// Guidance plane.
    pub plane: Plane,
    /// Current speed (m/s).
    #[serde(rename = "current_mps")]
    pub current: f64,
    /// Number of obstacles.
    pub obstacles: usize,
    /// Number of waypoints.
    pub waypoints: usize,
    /// How it ended.
    pub ending: Ending,
    /// End time (s).
    #[serde(rename = "time_s")]
    pub time: f64,
    /// Energy (J).
    #[serde(rename = "energy_j")]
    pub energy: f64,
    /// Acceptance radius `rho` (m).
    #[serde(rename = "rho_m")]
    pub rho: f64,
    /// Length of the last leg (m), from the second-last waypoint (or the start).
    #[serde(rename = "last_leg_m")]
    pub last_leg: f64,
    /// `true` if the last leg is longer than four acceptance radii.
    pub long_last_leg: bool,
    /// `psi_f` minus the last leg's direction (deg), when `psi_f` was requested.
    pub psi_f_gap_deg: Option<f64>,
    /// Per leg, the heading change faced when it became active (deg); `None` for legs never
    /// started.
    pub leg_entry_deg: Vec<Option<f64>>,
    /// The final values, when any was requested.
    pub final_check: Option<FinalCheck>,
    /// How the final approach went (with `psi_f`, outside the pitch plane).
    pub approach: Option<ApproachStatus>,
    /// The planned method's re-plans by trigger (none for the other methods).
    pub replans: std::collections::BTreeMap<&'static str, usize>,
}

/// Per-method counts over a batch.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Tally {
    /// Runs.
    pub runs: usize,
    /// Every waypoint reached.
    pub completed: usize,
    /// Completed with missed waypoints.
    pub missed: usize,
    /// Stuck.
    pub stuck: usize,
    /// Collisions.
    pub collision: usize,
    /// Time limit.
    pub time_limit: usize,
    /// Diverged.
    pub diverged: usize,
    /// Not set up.
    pub failed: usize,
    /// Panics.
    pub panic: usize,
    /// Runs with final values requested and a last leg longer than four acceptance radii.
    pub final_eligible: usize,
    /// Of those, the last waypoint reached with the final values.
    pub final_ok: usize,
    /// Stuck runs whose stuck leg began with a heading change above 90 deg.
    pub stuck_after_big_turn: usize,
    /// Runs (with `psi_f`) whose last waypoint was missed or not reached, by the `psi_f` gap:
    /// under 30 deg, 30-90 deg, 90-180 deg, as `[misses, runs]`.
    pub last_missed_by_gap: [[usize; 2]; 3],
    /// Re-plans over every run (the planned method), and runs with at least one.
    pub replans: [usize; 2],
}

impl Tally {
    fn add(&mut self, r: &RunOutcome) {
        self.runs += 1;
        match r.ending {
            Ending::Completed => self.completed += 1,
            Ending::MissedWaypoints { .. } => self.missed += 1,
            Ending::Stuck { waypoint } => {
                self.stuck += 1;
                if r.leg_entry_deg
                    .get(waypoint)
                    .copied()
                    .flatten()
                    .is_some_and(|d| d.abs() > 90.0)
                {
                    self.stuck_after_big_turn += 1;
                }
            }
            Ending::Collision => self.collision += 1,
            Ending::TimeLimit => self.time_limit += 1,
            Ending::Diverged => self.diverged += 1,
            Ending::Failed { .. } => self.failed += 1,
            Ending::Panic { .. } => self.panic += 1,
        }
        let n: usize = r.replans.values().sum();
        self.replans[0] += n;
        self.replans[1] += usize::from(n > 0);
        if let (Some(f), true) = (r.final_check, r.long_last_leg) {
            self.final_eligible += 1;
            self.final_ok += usize::from(f.ok);
        }
        if let (Some(gap), Some(f)) = (r.psi_f_gap_deg, r.final_check) {
            let bin = match gap.abs() {
                g if g < 30.0 => 0,
                g if g < 90.0 => 1,
                _ => 2,
            };
            self.last_missed_by_gap[bin][0] += usize::from(!f.reached);
            self.last_missed_by_gap[bin][1] += 1;
        }
    }

    /// `final_ok / final_eligible`, NaN without eligible runs.
    pub fn final_rate(&self) -> f64 {
        self.final_ok as f64 / self.final_eligible as f64
    }
}

/// The tallies as records `{ method, runs, completed, .. }` (one per method, in order); also
/// the tallies of a batch against the bound ([`super::bound`]).
pub(super) fn tallies_as_records<T: Serialize, S: serde::Serializer>(
    t: &[(Method, T)],
    s: S,
) -> Result<S::Ok, S::Error> {
    #[derive(Serialize)]
    struct Record<'a, T> {
        method: Method,
        #[serde(flatten)]
        tally: &'a T,
    }
    s.collect_seq(t.iter().map(|(method, tally)| Record {
        method: *method,
        tally,
    }))
}

/// A batch: its settings, every run and the tallies per method.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BatchReport {
    /// Seed.
    pub seed: u64,
    /// Missions flown.
    pub missions: usize,
    /// Settings.
    pub settings: MissionSettings,
    /// Tallies, one per method in the order asked.
    #[serde(serialize_with = "tallies_as_records")]
    pub tallies: Vec<(Method, Tally)>,
    /// Every run, by mission then method.
    pub runs: Vec<RunOutcome>,
}

/// Fly mission `s` with `method` through [`crate::scenario::fly`], as `rov-oc guide` does;
/// `db` is needed for OC.
pub fn fly(
    settings: &MissionSettings,
    s: &Scenario,
    method: Method,
    db: Option<&Database>,
) -> Result<Flight, String> {
    let mut how = FlySettings::new(method, &settings.vehicle)
        .with_nav(settings.nav)
        .with_kappa(settings.kappa);
    how.db = db;
    crate::scenario::fly(s, &how).map_err(|e| e.to_string())
}

/// The heading change faced at the start of each leg of the route `wps` of `s`, from the log
/// (deg): at the first record on the leg, found in one pass over the log.
fn leg_entries(s: &Scenario, wps: &[[f64; 3]], r: &MissionResult) -> Vec<Option<f64>> {
    let mut first = vec![None; wps.len()];
    for rec in &r.log {
        if let Some(slot) = rec.active.and_then(|k| first.get_mut(k)) {
            slot.get_or_insert(&rec.sample.eta);
        }
    }
    first
        .iter()
        .zip(wps)
        .map(|(e, wp)| {
            let e = (*e)?;
            let bearing = (wp[1] - e[1]).atan2(wp[0] - e[0]);
            let reverse = s.plane() == Plane::Pitch && along(s, e, wp) < 0.0;
            let target = if reverse {
                bearing + std::f64::consts::PI
            } else {
                bearing
            };
            Some(wrap_pi(target - e[5]).to_degrees())
        })
        .collect()
}

/// Offset of `wp` from `eta` along the pitch plane's direction.
fn along(s: &Scenario, eta: &[f64; 6], wp: &[f64; 3]) -> f64 {
    let (sn, c) = s.initial.heading_deg.to_radians().sin_cos();
    c * (wp[0] - eta[0]) + sn * (wp[1] - eta[1])
}

/// The last leg's start (second-last waypoint, or the start) and end, on the route `wps` of `s`.
fn last_leg(s: &Scenario, wps: &[[f64; 3]]) -> ([f64; 3], [f64; 3]) {
    let n = wps.len();
    let a = if n >= 2 {
        wps[n - 2]
    } else {
        s.initial.position
    };
    (a, wps[n - 1])
}

fn outcome(
    settings: &MissionSettings,
    s: &Scenario,
    index: u64,
    method: Method,
    flown: Result<Flight, Ending>,
) -> RunOutcome {
    let wps = s.waypoints_ned();
    let (a, b) = last_leg(s, &wps);
    let last = (b[0] - a[0]).hypot(b[1] - a[1]).hypot(b[2] - a[2]);
    let rho = s.route.acceptance_radius;
    let c = s.current.velocity;
    let gap = s.final_values.psi_deg.map(|p| {
        let dir = (b[1] - a[1]).atan2(b[0] - a[0]);
        wrap_pi(p.to_radians() - dir).to_degrees()
    });
    let (ending, time, energy, entries, fc) = match &flown {
        Ok(f) => (
            Ending::of(&f.result),
            f.result.final_state.t,
            f.result.final_state.energy,
            leg_entries(s, &wps, &f.result),
            FinalCheck::of(s, &f.result, f.approach, &settings.tolerance),
        ),
        Err(e) => (e.clone(), f64::NAN, f64::NAN, Vec::new(), None),
    };
    let approach = flown.as_ref().ok().and_then(|f| f.approach);
    let replans = match flown.as_ref().map(|f| &f.log) {
        Ok(crate::scenario::MethodLog::Plan(l)) => l
            .guidance
            .counts()
            .into_iter()
            .filter(|c| c.1 > 0)
            .map(|(t, n, _)| (t.name(), n))
            .collect(),
        _ => Default::default(),
    };
    RunOutcome {
        mission: index,
        method,
        plane: s.plane(),
        current: c[0].hypot(c[1]),
        obstacles: s.obstacles.len(),
        waypoints: s.route.waypoints.len(),
        ending,
        time,
        energy,
        rho,
        last_leg: last,
        long_last_leg: last > 4.0 * rho,
        psi_f_gap_deg: gap,
        leg_entry_deg: entries,
        final_check: fc,
        approach,
        replans,
    }
}

pub(super) fn panic_message(p: Box<dyn std::any::Any + Send>) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "panic".into())
}

/// Fly mission `index` of `seed` with `method`, catching panics.
pub fn run_one(
    settings: &MissionSettings,
    seed: u64,
    index: u64,
    method: Method,
    db: Option<&Database>,
) -> RunOutcome {
    let s = mission(&settings.spec, seed, index);
    let flown = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        fly(settings, &s, method, db)
    }));
    let flown = match flown {
        Ok(Ok(r)) => Ok(r),
        Ok(Err(reason)) => Err(Ending::Failed { reason }),
        Err(p) => Err(Ending::Panic {
            message: panic_message(p),
        }),
    };
    outcome(settings, &s, index, method, flown)
}

/// Every (mission index, method) pair of a batch, missions first: the order its runs are
/// reported in.
pub(crate) fn mission_method_pairs(missions: usize, methods: &[Method]) -> Vec<(u64, Method)> {
    (0..missions as u64)
        .flat_map(|i| methods.iter().map(move |&m| (i, m)))
        .collect()
}

/// Fly missions `0..missions` of `seed` with every method in `methods`, in parallel; `done` is
/// called after each run (for a progress bar). Deterministic whatever the thread count.
pub fn run_batch(
    settings: &MissionSettings,
    seed: u64,
    missions: usize,
    methods: &[Method],
    db: Option<&Database>,
    done: &(dyn Fn() + Sync),
) -> BatchReport {
    let jobs = mission_method_pairs(missions, methods);
    let runs: Vec<RunOutcome> = jobs
        .par_iter()
        .map(|&(i, m)| {
            let r = run_one(settings, seed, i, m, db);
            done();
            r
        })
        .collect();
    let tallies = methods
        .iter()
        .map(|&m| {
            let mut t = Tally::default();
            runs.iter().filter(|r| r.method == m).for_each(|r| t.add(r));
            (m, t)
        })
        .collect();
    BatchReport {
        seed,
        missions,
        settings: settings.clone(),
        tallies,
        runs,
    }
}

impl BatchReport {
    /// One line a method that re-planned: its re-plans and the runs with one.
    fn replan_lines(&self) -> String {
        self.tallies
            .iter()
            .filter(|(_, t)| t.replans[0] > 0)
            .map(|(m, t)| {
                format!(
                    "{}: {} re-plans in {} of {} runs\n",
                    m.name(),
                    t.replans[0],
                    t.replans[1],
                    t.runs
                )
            })
            .collect()
    }

    /// The tallies as a table, then the failed runs with their diagnostics.
    pub fn to_text(&self) -> String {
        use std::fmt::Write as _;
        let mut o = String::new();
        let _ = writeln!(
            o,
            "{} random missions, seed {}, navigation {:?}; final values within {} deg / {} m/s",
            self.missions,
            self.seed,
            self.settings.nav,
            self.settings.tolerance.psi_deg,
            self.settings.tolerance.u
        );
        let _ = writeln!(
            o,
            "{:<6}{:>6}{:>10}{:>8}{:>7}{:>10}{:>7}{:>7}{:>7}{:>16}{:>12}",
            "method",
            "runs",
            "completed",
            "missed",
            "stuck",
            "collision",
            "t_max",
            "diverg",
            "panic",
            "final ok/elig.",
            "stuck>90deg"
        );
        for (m, t) in &self.tallies {
            let _ = writeln!(
                o,
                "{:<6}{:>6}{:>10}{:>8}{:>7}{:>10}{:>7}{:>7}{:>7}{:>16}{:>12}",
                m.name(),
                t.runs,
                t.completed,
                t.missed,
                t.stuck,
                t.collision,
                t.time_limit,
                t.diverged,
                t.panic + t.failed,
                format!(
                    "{}/{} ({:.1}%)",
                    t.final_ok,
                    t.final_eligible,
                    100.0 * t.final_rate()
                ),
                t.stuck_after_big_turn
            );
        }
        let _ = writeln!(
            o,
            "last waypoint not reached, by |psi_f - last leg direction|:"
        );
        for (m, t) in &self.tallies {
            let g = &t.last_missed_by_gap;
            let _ = writeln!(
                o,
                "  {:<6} <30 deg {}/{}   30-90 deg {}/{}   90-180 deg {}/{}",
                m.name(),
                g[0][0],
                g[0][1],
                g[1][0],
                g[1][1],
                g[2][0],
                g[2][1]
            );
        }
        o += &self.replan_lines();
        for r in self.runs.iter().filter(|r| failed(r)) {
            let _ = writeln!(o, "{}", r.diagnosis());
        }
        o
    }
}

/// `true` if the run did not end completed with its final values met.
fn failed(r: &RunOutcome) -> bool {
    r.ending != Ending::Completed || r.final_check.is_some_and(|f| !f.ok && r.long_last_leg)
}

impl RunOutcome {
    /// One line: mission, method, ending, and the diagnostics that explain it.
    pub fn diagnosis(&self) -> String {
        let opt = |v: Option<f64>, unit: &str| v.map_or("-".into(), |v| format!("{v:.1}{unit}"));
        let stuck_entry = match self.ending {
            Ending::Stuck { waypoint } => format!(
                " leg-entry turn {}",
                opt(self.leg_entry_deg.get(waypoint).copied().flatten(), " deg")
            ),
            _ => String::new(),
        };
        let fc = self.final_check.map_or(String::new(), |f| {
            format!(
                " final: reached {} psi err {} u err {}",
                f.reached,
                opt(f.psi_error_deg, " deg"),
                f.u_error.map_or("-".into(), |e| format!("{e:+.3} m/s"))
            )
        });
        format!(
            "  mission {:>4} {:<5} {:<5?} current {:.2} m/s obstacles {}: {}{} last leg {:.1} m (rho {:.1} m) psi_f gap {}{}",
            self.mission,
            self.method.name(),
            self.plane,
            self.current,
            self.obstacles,
            self.ending.name(),
            stuck_entry,
            self.last_leg,
            self.rho,
            opt(self.psi_f_gap_deg, " deg"),
            fc
        )
    }
}
