//! The random missions against the mission bound (`rov-oc batch-missions --bound`): each
//! yaw-plane mission flown by each method through [`super::missions::fly`], and each run that
//! reached every waypoint measured against the minimum energy of the same mission at that run's
//! own mission time ([`crate::report::bound::flight_bound`], started from the run itself where
//! the polyline start does not converge). Per method: how many bounds failed on completed runs
//! (0 is the mission bound's claim: a mission some method flew in a time is feasible in it), and
//! the median and 90th percentile of `100 (E - E_bound) / E_bound`.
//!
//! The text lists each bounded run's time, energy, bound and percentage, so that a mission
//! can be checked alone: mission N of a bound batch is drawn from yaw-plane missions only,
//! and `batch-missions --bound --scenario N` prints it (docs/decisions.md, D106).
//!
//! Missions outside the yaw plane have no bound (it is posed in the yaw plane) and are counted
//! apart; obstacles are ignored by the bound, which stays a lower bound of a run that avoided
//! them (avoiding only adds constraints).

use super::missions::{fly, panic_message, tallies_as_records, MissionSettings};
use super::random_mission::mission;
use crate::db::format::Database;
use crate::guidance::method::Method;
use crate::guidance::mission::StopReason;
use crate::guidance::{Plane, WaypointOutcome};
use crate::ocp::mission_bound::BoundSettings;
use crate::report::bound::flight_bound;
use crate::scenario::Flight;
use rayon::prelude::*;
use serde::Serialize;

/// One run against its bound.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BoundRun {
    /// Mission index.
    pub mission: u64,
    /// Method.
    pub method: Method,
    /// `true` if the run reached every waypoint.
    pub completed: bool,
    /// Mission time as flown (s).
    #[serde(rename = "time_s")]
    pub time: f64,
    /// Energy as flown (J).
    #[serde(rename = "energy_j")]
    pub energy: f64,
    /// The bound at the run's time (J), for a completed run whose bound converged.
    #[serde(rename = "bound_j")]
    pub bound: Option<f64>,
    /// `100 (E - E_bound) / E_bound`.
    pub above_bound_percent: Option<f64>,
    /// Why the bound failed, or why the run has none (not flown, not completed).
    pub error: Option<String>,
}

/// Per-method figures over a batch.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct BoundTally {
    /// Yaw-plane runs.
    pub runs: usize,
    /// Of those, runs that reached every waypoint.
    pub completed: usize,
    /// Completed runs whose bound failed (module docs: 0 is the claim).
    pub bounds_failed: usize,
    /// Median of `100 (E - E_bound) / E_bound` over the bounded runs (NaN, `null`, without).
    pub median_above_percent: f64,
    /// 90th percentile of the same.
    pub p90_above_percent: f64,
}

/// A batch against the bound.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BoundBatch {
    /// Seed.
    pub seed: u64,
    /// Missions drawn.
    pub missions: usize,
    /// Missions outside the yaw plane (no bound).
    pub not_yaw_plane: usize,
    /// Per method, in the order asked (in JSON each an object with its `method`).
    #[serde(serialize_with = "tallies_as_records")]
    pub tallies: Vec<(Method, BoundTally)>,
    /// Every yaw-plane run, by mission then method.
    pub runs: Vec<BoundRun>,
}

/// Whether a flight reached every waypoint.
fn completed(f: &Flight) -> bool {
    let r = &f.result;
    matches!(r.stop, StopReason::Completed)
        && r.outcomes
            .iter()
            .all(|o| matches!(o, WaypointOutcome::Reached { .. }))
}

/// How a flight that did not complete ended: its stop and its waypoints, e.g. `not completed
/// (completed: every waypoint reached or missed; 6 of 7 waypoints reached, 1 missed)`.
fn not_completed(f: &Flight) -> String {
    let r = &f.result;
    let count = |p: fn(&WaypointOutcome) -> bool| r.outcomes.iter().filter(|o| p(o)).count();
    let reached = count(|o| matches!(o, WaypointOutcome::Reached { .. }));
    let missed = count(|o| matches!(o, WaypointOutcome::Missed { .. }));
    format!(
        "not completed ({}; {reached} of {} waypoints reached, {missed} missed)",
        r.stop,
        r.outcomes.len()
    )
}

/// Fly yaw-plane mission `index` of `seed` with `method` and bound it (module docs).
fn bound_one(
    settings: &MissionSettings,
    seed: u64,
    index: u64,
    method: Method,
    db: Option<&Database>,
) -> Option<BoundRun> {
    let s = mission(&settings.spec, seed, index);
    if s.plane() != Plane::Yaw {
        return None;
    }
    let mut run = BoundRun {
        mission: index,
        method,
        completed: false,
        time: f64::NAN,
        energy: f64::NAN,
        bound: None,
        above_bound_percent: None,
        error: None,
    };
    // A panic in one run is that run's error, as in the batch without the bound, not the
    // end of the batch.
    let flown = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        fly(settings, &s, method, db)
    }));
    let f = match flown {
        Ok(Ok(f)) => f,
        Ok(Err(e)) => {
            run.error = Some(format!("not flown: {e}"));
            return Some(run);
        }
        Err(p) => {
            run.error = Some(format!("panicked: {}", panic_message(p)));
            return Some(run);
        }
    };
    (run.time, run.energy) = (f.result.final_state.t, f.result.final_state.energy);
    run.completed = completed(&f);
    if !run.completed {
        run.error = Some(not_completed(&f));
        return Some(run);
    }
    match flight_bound(&s, &settings.vehicle, &f, &BoundSettings::default()) {
        Ok(b) => {
            run.bound = Some(b.energy);
            run.above_bound_percent = Some(100.0 * (run.energy - b.energy) / b.energy);
        }
        Err(e) => run.error = Some(e.to_string()),
    }
    Some(run)
}

/// The `q` quantile (0..1) of `v` by linear interpolation between order statistics; NaN for
/// an empty `v`.
fn quantile(v: &[f64], q: f64) -> f64 {
    let mut s: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    if s.is_empty() {
        return f64::NAN;
    }
    s.sort_by(f64::total_cmp);
    let at = q.clamp(0.0, 1.0) * (s.len() - 1) as f64;
    let (i, f) = (at.floor() as usize, at.fract());
    let next = s[(i + 1).min(s.len() - 1)];
    s[i] + f * (next - s[i])
}

fn tally(runs: &[BoundRun], m: Method) -> BoundTally {
    let mine: Vec<&BoundRun> = runs.iter().filter(|r| r.method == m).collect();
    let above: Vec<f64> = mine.iter().filter_map(|r| r.above_bound_percent).collect();
    BoundTally {
        runs: mine.len(),
        completed: mine.iter().filter(|r| r.completed).count(),
        bounds_failed: mine
            .iter()
            .filter(|r| r.completed && r.bound.is_none())
            .count(),
        median_above_percent: quantile(&above, 0.5),
        p90_above_percent: quantile(&above, 0.9),
    }
}

/// Fly missions `0..missions` of `seed` with every method and bound each completed yaw-plane
/// run, in parallel; `done` is called after each mission-method pair. Deterministic whatever
/// the thread count.
pub fn bound_batch(
    settings: &MissionSettings,
    seed: u64,
    missions: usize,
    methods: &[Method],
    db: Option<&Database>,
    done: &(dyn Fn() + Sync),
) -> BoundBatch {
    let jobs = super::missions::mission_method_pairs(missions, methods);
    let runs: Vec<Option<BoundRun>> = jobs
        .par_iter()
        .map(|&(i, m)| {
            let r = bound_one(settings, seed, i, m, db);
            done();
            r
        })
        .collect();
    let not_yaw_plane = runs.iter().filter(|r| r.is_none()).count() / methods.len().max(1);
    let runs: Vec<BoundRun> = runs.into_iter().flatten().collect();
    BoundBatch {
        seed,
        missions,
        not_yaw_plane,
        tallies: methods.iter().map(|&m| (m, tally(&runs, m))).collect(),
        runs,
    }
}

impl BoundBatch {
    /// The per-method table, then every completed run whose bound failed, with why.
    pub fn to_text(&self) -> String {
        use std::fmt::Write as _;
        let mut o = String::new();
        let _ = writeln!(
            o,
            "{} random missions, seed {} ({} outside the yaw plane, not bounded); energy above \
             the mission bound at each run's own time:",
            self.missions, self.seed, self.not_yaw_plane
        );
        let _ = writeln!(
            o,
            "{:<6}{:>6}{:>11}{:>15}{:>13}{:>10}",
            "method", "runs", "completed", "bounds failed", "median (%)", "p90 (%)"
        );
        for (m, t) in &self.tallies {
            let _ = writeln!(
                o,
                "{:<6}{:>6}{:>11}{:>15}{:>13.1}{:>10.1}",
                m.name(),
                t.runs,
                t.completed,
                t.bounds_failed,
                t.median_above_percent,
                t.p90_above_percent
            );
        }
        for r in self
            .runs
            .iter()
            .filter(|r| r.completed && r.bound.is_none())
        {
            let why = r.error.as_deref().unwrap_or("-");
            let _ = writeln!(
                o,
                "  mission {:>4} {:<5} {:.1} s: {why}",
                r.mission,
                r.method.name(),
                r.time
            );
        }
        self.bounded_rows(&mut o);
        o
    }

    /// Each run with a bound: its time, energy, bound and the percentage above it, so that one
    /// mission can be checked alone (`batch-missions --bound --scenario N`, `rov-oc bound`).
    fn bounded_rows(&self, o: &mut String) {
        use std::fmt::Write as _;
        let _ = writeln!(
            o,
            "{:>7} {:<6}{:>10}{:>12}{:>11}{:>10}",
            "mission", "method", "time (s)", "energy (J)", "bound (J)", "above (%)"
        );
        for r in &self.runs {
            if let (Some(b), Some(pct)) = (r.bound, r.above_bound_percent) {
                let _ = writeln!(
                    o,
                    "{:>7} {:<6}{:>10.1}{:>12.1}{:>11.1}{:>10.1}",
                    r.mission,
                    r.method.name(),
                    r.time,
                    r.energy,
                    b,
                    pct
                );
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(mission: u64, completed: bool, bound: Option<f64>) -> BoundRun {
        let energy = 150.0;
        BoundRun {
            mission,
            method: Method::Los,
            completed,
            time: 100.0,
            energy,
            bound,
            above_bound_percent: bound.map(|b| 100.0 * (energy - b) / b),
            error: None,
        }
    }

    /// A failed bound counts only on a completed run (an unfinished one has none to fail);
    /// the percentages are of the bounded runs alone.
    #[test]
    fn failed_bounds_are_counted_on_completed_runs_only() {
        let runs = [
            run(0, true, Some(100.0)),
            run(1, true, None),
            run(2, false, None),
            run(3, true, Some(120.0)),
        ];
        let t = tally(&runs, Method::Los);
        assert_eq!((t.runs, t.completed, t.bounds_failed), (4, 3, 1));
        assert!((t.median_above_percent - 37.5).abs() < 1e-12, "{t:?}");
        assert_eq!(tally(&runs, Method::Oc).runs, 0);
    }

    #[test]
    fn quantiles_interpolate_between_order_statistics() {
        let v = [4.0, 1.0, 3.0, 2.0, f64::NAN];
        assert_eq!(quantile(&v, 0.5), 2.5);
        assert!((quantile(&v, 0.9) - 3.7).abs() < 1e-12);
        assert_eq!(quantile(&v, 0.0), 1.0);
        assert!(quantile(&[], 0.5).is_nan());
    }
}
