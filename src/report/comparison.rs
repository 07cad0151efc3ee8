//! Comparing runs of the same scenario by different methods, fairly.
//!
//! A percentage of energy saved means something only between runs that did the same thing.
//! The runs compared are flown alike by the caller (the same wrapping: Algorithm 3 where the
//! scenario has obstacles, the same navigation, the same current and plant; see
//! [`crate::scenario::fly`]); this module says whether they also **ended** alike, and only then
//! gives percentages:
//!
//! * every run stopped [`StopReason::Completed`], and
//! * every waypoint has the same status in every run (reached in all, or missed in all), and
//! * the requested final values ([`super::arrival`]) were met in all runs or in none.
//!
//! Otherwise [`Endings::mismatch`] is a sentence naming how each run ended (a collision with
//! its time, a stop, the waypoints missed), and [`relative_change`] gives `None`: a run that
//! collided after 43 s has spent less energy than one that arrived, which is no saving.

use super::MissionSummary;
use crate::guidance::mission::StopReason;
use serde::Serialize;

/// How the runs of a comparison ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Endings {
    /// How each run ended, in words, in the order of the runs.
    pub endings: Vec<String>,
    /// `None` when the runs are comparable (module docs), else why they are not.
    pub mismatch: Option<String>,
}

impl Endings {
    /// The endings of `runs` (module docs).
    pub fn of(runs: &[MissionSummary]) -> Self {
        let endings: Vec<String> = runs.iter().map(ending).collect();
        let complete = runs.iter().all(|r| r.stop == StopReason::Completed);
        let same_waypoints = runs.windows(2).all(|w| statuses(&w[0]) == statuses(&w[1]));
        let mismatch = (!(complete && same_waypoints)).then(|| {
            let each: Vec<String> = runs
                .iter()
                .zip(&endings)
                .map(|(r, e)| format!("{} {e}", r.method))
                .collect();
            format!(
                "the runs ended differently ({}): no energy or time percentage is comparable",
                each.join("; ")
            )
        });
        Self { endings, mismatch }
    }

    /// `true` when the runs are comparable.
    pub fn comparable(&self) -> bool {
        self.mismatch.is_none()
    }
}

/// The status of each waypoint: `'r'` reached, `'m'` missed, `'p'` pending; then `'f'` when
/// the final values were not met.
fn statuses(r: &MissionSummary) -> Vec<char> {
    let mut v: Vec<char> = r
        .outcomes
        .iter()
        .map(|o| match o.status {
            "reached" => 'r',
            "missed" => 'm',
            _ => 'p',
        })
        .collect();
    if r.arrival.as_ref().is_some_and(|a| !a.met) {
        v.push('f');
    }
    v
}

/// How run `r` ended, in words: "completed, 5 of 5 waypoints reached", "collision with
/// obstacle 0 at 43.2 s, 0 of 1 waypoints reached", "completed, 4 of 5 waypoints reached,
/// missed: 2".
pub fn ending(r: &MissionSummary) -> String {
    let what = match r.stop {
        StopReason::Completed => "completed".to_string(),
        StopReason::TimeLimit => format!("time limit at {:.1} s", r.time),
        StopReason::Stuck { waypoint } => {
            format!("stuck on waypoint {waypoint} at {:.1} s", r.time)
        }
        StopReason::Diverged => format!("diverged at {:.1} s", r.time),
        StopReason::Collision { obstacle } => {
            format!("collision with obstacle {obstacle} at {:.1} s", r.time)
        }
    };
    let missed: Vec<String> = statuses(r)[..r.outcomes.len()]
        .iter()
        .enumerate()
        .filter(|(_, s)| **s == 'm')
        .map(|(i, _)| i.to_string())
        .collect();
    let mut o = format!("{what}, {} of {} waypoints reached", r.reached, r.waypoints);
    if !missed.is_empty() {
        o.push_str(&format!(", missed: {}", missed.join(", ")));
    }
    if r.arrival.as_ref().is_some_and(|a| !a.met) {
        o.push_str(", final values not met");
    }
    o
}

/// `100 (x - base) / base` (%), `None` when the runs are not comparable or `base` is not
/// positive.
pub fn relative_change(endings: &Endings, base: f64, x: f64) -> Option<f64> {
    (endings.comparable() && base > 0.0).then(|| 100.0 * (x - base) / base)
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::guidance::WaypointOutcome;
    use crate::report::track::TrackErrors;
    use crate::report::FinalValue;

    /// A summary of a run by `method` that stopped `stop` with `outcomes`.
    pub(in crate::report) fn summary(
        method: &str,
        stop: StopReason,
        outcomes: Vec<WaypointOutcome>,
    ) -> MissionSummary {
        let reached = outcomes
            .iter()
            .filter(|o| matches!(o, WaypointOutcome::Reached { .. }))
            .count();
        let missed = outcomes
            .iter()
            .filter(|o| matches!(o, WaypointOutcome::Missed { .. }))
            .count();
        let v = FinalValue {
            reached: 0.0,
            requested: None,
        };
        MissionSummary {
            scenario: "s".into(),
            method: method.into(),
            stop,
            waypoints: outcomes.len(),
            reached,
            missed,
            outcomes: outcomes
                .iter()
                .map(|o| crate::report::WaypointReport::new(o, 0.01))
                .collect(),
            time: 43.25,
            energy: 1000.0,
            position: [0.0; 3],
            u: v,
            w: v,
            psi_deg: v,
            path_length: 0.0,
            thrust_activity: crate::vehicle::thrusters::Thrusts::zeros(4),
            track: TrackErrors {
                cross_track_rms: 0.0,
                cross_track_max: 0.0,
                vertical_track_rms: 0.0,
                vertical_track_max: 0.0,
                leg_ends: Vec::new(),
            },
            obstacles: None,
            nav: None,
            arrival: None,
            step: 0.01,
        }
    }

    pub(in crate::report) const R: WaypointOutcome = WaypointOutcome::Reached {
        t: 1.0,
        distance: 1.0,
    };
    pub(in crate::report) const M: WaypointOutcome = WaypointOutcome::Missed { t: 1.0, d_min: 2.0 };

    #[test]
    fn runs_that_arrived_alike_are_compared() {
        let a = summary("los", StopReason::Completed, vec![R, M]);
        let b = summary("oc", StopReason::Completed, vec![R, M]);
        let e = Endings::of(&[a, b]);
        assert!(e.comparable());
        assert_eq!(
            e.endings[0],
            "completed, 1 of 2 waypoints reached, missed: 1"
        );
        assert_eq!(relative_change(&e, 1000.0, 900.0), Some(-10.0));
    }

    #[test]
    fn a_collision_or_a_different_miss_is_flagged_without_a_percentage() {
        let los = summary(
            "los",
            StopReason::Collision { obstacle: 0 },
            vec![WaypointOutcome::Pending],
        );
        let oc = summary("oc", StopReason::Completed, vec![R]);
        let e = Endings::of(&[los, oc]);
        let why = e.mismatch.clone().unwrap();
        assert!(
            why.contains("los collision with obstacle 0 at 43.2 s, 0 of 1 waypoints reached"),
            "{why}"
        );
        assert!(
            why.contains("oc completed, 1 of 1 waypoints reached"),
            "{why}"
        );
        assert_eq!(relative_change(&e, 1000.0, 900.0), None);
        let a = summary("los", StopReason::Completed, vec![R, R]);
        let b = summary("ilos", StopReason::Completed, vec![R, M]);
        assert!(!Endings::of(&[a.clone(), b]).comparable());
        // Arriving without the requested final values is a different ending too.
        let mut c = a.clone();
        c.arrival = Some(crate::report::arrival::Arrival {
            met: false,
            approach: None,
            why: Some("psi_f missed".into()),
        });
        let e = Endings::of(&[a, c]);
        assert!(!e.comparable());
        assert!(
            e.endings[1].ends_with("final values not met"),
            "{}",
            e.endings[1]
        );
    }
}
