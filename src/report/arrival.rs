//! The one verdict on a run's final values (`psi_f`, `u_f`; docs/decisions.md, D63): whether it
//! arrived at its last waypoint with them ([`FinalCheck`], within a [`FinalTolerance`]) and,
//! when it did not, why ([`Arrival`]). `rov-oc guide` and `compare` print it, the random-mission
//! harness ([`crate::batch::missions`]) counts it.
//!
//! Met means: the last waypoint reached (not missed, not left pending), the final heading and
//! surge speed within the tolerance ([`FinalTolerance::default`]: 2 deg, 0.05 m/s) of the
//! requested ones, and the planned final approach not given up. The reasons, first applicable
//! first: the planned final approach given up after obstacle detours
//! ([`ApproachStatus::Abandoned`]); the last waypoint missed, with its closest approach; the run
//! stopped before it; the heading or speed off, with the last leg's length when it is shorter
//! than four acceptance radii (too short to turn onto `psi_f` and settle).

use crate::guidance::approach::ApproachStatus;
use crate::guidance::mission::MissionResult;
use crate::guidance::WaypointOutcome;
use crate::scenario::Scenario;
use crate::vehicle::kinematics::wrap_pi;
use serde::Serialize;

/// How close the final values must be to count as met.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FinalTolerance {
    /// Heading (deg).
    pub psi_deg: f64,
    /// Surge speed (m/s).
    #[serde(rename = "u_mps")]
    pub u: f64,
}

impl Default for FinalTolerance {
    /// 2 deg (the compass accuracy of the default `[nav]`, and twice the optimal-control
    /// database's terminal tolerance of 1 deg) and 0.05 m/s (the database's).
    fn default() -> Self {
        Self {
            psi_deg: 2.0,
            u: 0.05,
        }
    }
}

/// The final values of a run against the requested ones (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FinalCheck {
    /// `true` if the last waypoint was reached (not missed, not pending).
    pub reached: bool,
    /// Heading error at the end (deg), when `psi_f` was requested.
    pub psi_error_deg: Option<f64>,
    /// Surge speed error at the end (m/s), when `u_f` was requested.
    #[serde(rename = "u_error_mps")]
    pub u_error: Option<f64>,
    /// Reached, every requested value within the tolerance, and the planned final approach
    /// (if any) not given up.
    pub ok: bool,
}

impl FinalCheck {
    /// The check of `r`, a run of `s` whose final approach went as `approach` says, within
    /// `tol`; `None` without `psi_f` or `u_f` requested.
    pub fn of(
        s: &Scenario,
        r: &MissionResult,
        approach: Option<ApproachStatus>,
        tol: &FinalTolerance,
    ) -> Option<Self> {
        let fv = &s.final_values;
        if fv.u.is_none() && fv.psi_deg.is_none() {
            return None;
        }
        let reached = matches!(r.outcomes.last(), Some(WaypointOutcome::Reached { .. }));
        let f = &r.final_state;
        let psi_error_deg = fv
            .psi_deg
            .map(|p| wrap_pi(f.eta[5] - p.to_radians()).to_degrees());
        let u_error = fv.u.map(|u| f.nu[0] - u);
        let abandoned = matches!(approach, Some(ApproachStatus::Abandoned { .. }));
        let ok = reached
            && !abandoned
            && psi_error_deg.is_none_or(|e| within(e, tol.psi_deg))
            && u_error.is_none_or(|e| within(e, tol.u));
        Some(Self {
            reached,
            psi_error_deg,
            u_error,
            ok,
        })
    }
}

/// `true` when the error `e` is within `tol` (a NaN is not).
fn within(e: f64, tol: f64) -> bool {
    e.abs() <= tol
}

/// The verdict on the final values, as reported.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Arrival {
    /// `true` when the last waypoint was reached with every requested final value.
    pub met: bool,
    /// The planned final approach (with `psi_f`, outside the pitch plane), when known.
    pub approach: Option<ApproachStatus>,
    /// Why the final values were not met; `None` when they were.
    pub why: Option<String>,
}

/// The verdict on `r`, a run of `s` (`None` without `psi_f` or `u_f` requested), with the
/// guidance's final-approach status `approach` when it has one, within the default tolerance.
pub fn arrival(
    s: &Scenario,
    r: &MissionResult,
    approach: Option<ApproachStatus>,
) -> Option<Arrival> {
    let tol = FinalTolerance::default();
    let check = FinalCheck::of(s, r, approach, &tol)?;
    Some(Arrival {
        met: check.ok,
        approach,
        why: (!check.ok).then(|| reason(s, r, &check, approach, &tol)),
    })
}

/// The last leg's horizontal length (m), from the previous waypoint or the start.
fn last_leg(s: &Scenario) -> f64 {
    let w = &s.route.waypoints;
    let horizontal = |p: &[f64]| [p[0], p.get(1).copied().unwrap_or(0.0)];
    let start = [s.initial.position[0], s.initial.position[1]];
    let b = w.last().map_or(start, |p| horizontal(p));
    let a = if w.len() >= 2 {
        horizontal(&w[w.len() - 2])
    } else {
        start
    };
    (b[0] - a[0]).hypot(b[1] - a[1])
}

/// Why `check` is not met (module docs).
fn reason(
    s: &Scenario,
    r: &MissionResult,
    check: &FinalCheck,
    approach: Option<ApproachStatus>,
    tol: &FinalTolerance,
) -> String {
    if let Some(ApproachStatus::Abandoned { detours }) = approach {
        return format!(
            "the final approach was given up after {detours} obstacle detours took the vehicle off its plan; the last leg was flown without psi_f"
        );
    }
    let rho = s.route.acceptance_radius;
    match r.outcomes.last() {
        Some(WaypointOutcome::Missed { d_min, .. }) => {
            return format!(
                "the last waypoint was missed (closest approach {d_min:.2} m, acceptance radius {rho} m)"
            );
        }
        Some(WaypointOutcome::Reached { .. }) => {}
        _ => return format!("the run stopped ({}) before the last waypoint", r.stop),
    }
    let mut off = Vec::new();
    if let Some(e) = check.psi_error_deg.filter(|&e| !within(e, tol.psi_deg)) {
        off.push(format!(
            "psi_f missed by {e:+.1} deg (tolerance {} deg)",
            tol.psi_deg
        ));
    }
    if let Some(e) = check.u_error.filter(|&e| !within(e, tol.u)) {
        off.push(format!(
            "u_f missed by {e:+.3} m/s (tolerance {} m/s)",
            tol.u
        ));
    }
    let l = last_leg(s);
    let short = if l < 4.0 * rho {
        format!(
            ": the last leg ({l:.1} m) is shorter than four acceptance radii ({:.1} m), too short to turn onto the final values and settle",
            4.0 * rho
        )
    } else {
        " at the last waypoint".to_string()
    };
    format!("{}{short}", off.join(", "))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::guidance::mission::StopReason;
    use crate::sim::State;
    use crate::world::Clearance;
    use nalgebra::Vector6;

    /// A 10 m leg (below four acceptance radii of 3 m) to a waypoint with psi_f = 90 deg.
    fn short_leg() -> Scenario {
        let text = "[route]\nwaypoints = [[10.0, 0.0]]\nacceptance_radius = 3.0\n[final]\npsi_deg = 90.0\nu = 0.3\n";
        Scenario::from_toml_str(text, "s.toml").unwrap()
    }

    const REACHED: WaypointOutcome = WaypointOutcome::Reached {
        t: 1.0,
        distance: 1.0,
    };

    /// A run that stopped `stop` with `last` as the last waypoint's outcome, heading `psi_deg`
    /// and surge speed `u` at the end.
    fn run(stop: StopReason, last: WaypointOutcome, psi_deg: f64, u: f64) -> MissionResult {
        let mut f = State::at_rest(Vector6::new(10.0, 0.0, 0.0, 0.0, 0.0, psi_deg.to_radians()));
        f.nu[0] = u;
        MissionResult {
            stop,
            final_state: f,
            outcomes: vec![last],
            log: Vec::new(),
            clearance: Clearance::default(),
            path_length: 10.0,
            thrust_variation: crate::vehicle::thrusters::Thrusts::zeros(4),
            nav: None,
        }
    }

    fn with_finals(psi: f64, u: f64) -> MissionResult {
        run(StopReason::Completed, REACHED, psi, u)
    }

    #[test]
    fn met_within_tolerance_and_each_failure_says_why() {
        let s = short_leg();
        let a = arrival(&s, &with_finals(91.5, 0.32), None).unwrap();
        assert!(a.met && a.why.is_none());
        let a = arrival(&s, &with_finals(80.0, 0.3), None).unwrap();
        let why = a.why.unwrap();
        assert!(!a.met);
        assert!(why.starts_with("psi_f missed by -10.0 deg"), "{why}");
        assert!(
            why.contains("last leg (10.0 m) is shorter than four acceptance radii (12.0 m)"),
            "{why}"
        );
        let why = arrival(&s, &with_finals(90.0, 0.4), None)
            .unwrap()
            .why
            .unwrap();
        assert!(why.starts_with("u_f missed by +0.100 m/s"), "{why}");
        let missed = WaypointOutcome::Missed { t: 1.0, d_min: 2.0 };
        let why = arrival(&s, &run(StopReason::Completed, missed, 90.0, 0.3), None)
            .unwrap()
            .why
            .unwrap();
        assert!(
            why.contains("missed (closest approach 2.00 m, acceptance radius 3 m)"),
            "{why}"
        );
        let gone = ApproachStatus::Abandoned { detours: 4 };
        let a = arrival(&s, &with_finals(90.0, 0.3), Some(gone)).unwrap();
        assert!(
            !a.met,
            "a given-up approach is not met, whatever the values"
        );
        let why = a.why.unwrap();
        assert!(why.contains("given up after 4 obstacle detours"), "{why}");
        let stuck = run(
            StopReason::Stuck { waypoint: 0 },
            WaypointOutcome::Pending,
            90.0,
            0.3,
        );
        let why = arrival(&s, &stuck, None).unwrap().why.unwrap();
        assert!(why.starts_with("the run stopped (stuck"), "{why}");
    }

    /// The check the random-mission harness counts is the verdict's: the same errors, and a
    /// non-finite value is off, never met.
    #[test]
    fn the_check_carries_the_errors_and_refuses_a_non_finite_value() {
        let s = short_leg();
        let tol = FinalTolerance::default();
        let c = FinalCheck::of(&s, &with_finals(91.5, 0.32), None, &tol).unwrap();
        assert!(c.ok && c.reached);
        assert!((c.psi_error_deg.unwrap() - 1.5).abs() < 1e-9, "{c:?}");
        assert!((c.u_error.unwrap() - 0.02).abs() < 1e-12, "{c:?}");
        let nan = arrival(&s, &with_finals(90.0, f64::NAN), None).unwrap();
        assert!(!nan.met);
        assert!(nan.why.unwrap().starts_with("u_f missed by NaN"));
    }

    #[test]
    fn no_verdict_without_final_values() {
        let s = Scenario::from_toml_str("[route]\nwaypoints = [[10.0, 0.0]]\n", "s.toml").unwrap();
        assert!(arrival(&s, &with_finals(0.0, 0.0), None).is_none());
    }
}
