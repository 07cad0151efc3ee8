//! Whether a run arrived at its last waypoint with the requested final values (`psi_f`, `u_f`),
//! and, when it did not, why.
//!
//! Met means: the last waypoint reached (not missed, not left pending) and the final heading
//! and surge speed within [`FinalTolerance::default`] (2 deg, 0.05 m/s) of the requested ones.
//! The reasons, first applicable first: the planned final approach given up after obstacle
//! detours ([`ApproachStatus::Abandoned`]); the last waypoint missed, with its closest approach;
//! the run stopped before it; the heading or speed off, with the last leg's length when it is
//! shorter than four acceptance radii (too short to turn onto `psi_f` and settle).

use super::MissionSummary;
use crate::batch::missions::FinalTolerance;
use crate::guidance::approach::ApproachStatus;
use crate::scenario::Scenario;
use crate::vehicle::kinematics::wrap_pi;
use serde::Serialize;

/// The verdict on the final values.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Arrival {
    /// `true` when the last waypoint was reached with every requested final value.
    pub met: bool,
    /// The planned final approach (with `psi_f`, outside the pitch plane), when known.
    pub approach: Option<ApproachStatus>,
    /// Why the final values were not met; `None` when they were.
    pub why: Option<String>,
}

/// The verdict for summary `r` of a run of `s` (`None` without `psi_f` or `u_f` requested),
/// with the guidance's final-approach status `approach` when it has one.
pub fn arrival(
    s: &Scenario,
    r: &MissionSummary,
    approach: Option<ApproachStatus>,
) -> Option<Arrival> {
    let fv = &s.final_values;
    if fv.psi_deg.is_none() && fv.u.is_none() {
        return None;
    }
    let why = reason(s, r, approach);
    Some(Arrival {
        met: why.is_none(),
        approach,
        why,
    })
}

/// The last leg's horizontal length (m), from the previous waypoint or the start.
fn last_leg(s: &Scenario) -> f64 {
    let w = s.waypoints_ned();
    let b = w.last().copied().unwrap_or(s.initial.position);
    let a = if w.len() >= 2 {
        w[w.len() - 2]
    } else {
        s.initial.position
    };
    (b[0] - a[0]).hypot(b[1] - a[1])
}

fn reason(s: &Scenario, r: &MissionSummary, approach: Option<ApproachStatus>) -> Option<String> {
    if let Some(ApproachStatus::Abandoned { detours }) = approach {
        return Some(format!(
            "the final approach was given up after {detours} obstacle detours took the vehicle off its plan; the last leg was flown without psi_f"
        ));
    }
    let rho = s.route.acceptance_radius;
    match r.outcomes.last().map(|o| (o.status, o.distance_m)) {
        Some(("missed", d_min)) => {
            return Some(format!(
                "the last waypoint was missed (closest approach {:.2} m, acceptance radius {rho} m)",
                d_min.unwrap_or(f64::NAN)
            ));
        }
        Some(("reached", _)) => {}
        _ => {
            return Some(format!(
                "the run stopped ({}) before the last waypoint",
                r.stop
            ));
        }
    }
    let tol = FinalTolerance::default();
    let mut off = Vec::new();
    if let Some(p) = r.psi_deg.requested {
        let e = wrap_pi((r.psi_deg.reached - p).to_radians()).to_degrees();
        if e.abs() > tol.psi_deg {
            off.push(format!(
                "psi_f missed by {e:+.1} deg (tolerance {} deg)",
                tol.psi_deg
            ));
        }
    }
    if let Some(u) = r.u.requested {
        let e = r.u.reached - u;
        if e.abs() > tol.u {
            off.push(format!(
                "u_f missed by {e:+.3} m/s (tolerance {} m/s)",
                tol.u
            ));
        }
    }
    if off.is_empty() {
        return None;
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
    Some(format!("{}{short}", off.join(", ")))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::guidance::mission::StopReason;
    use crate::guidance::WaypointOutcome;
    use crate::report::comparison::tests::{summary, M, R};

    /// A 10 m leg (below four acceptance radii of 3 m) to a waypoint with psi_f = 90 deg.
    fn short_leg() -> Scenario {
        let text = "[route]\nwaypoints = [[10.0, 0.0]]\nacceptance_radius = 3.0\n[final]\npsi_deg = 90.0\nu = 0.3\n";
        Scenario::from_toml_str(text, "s.toml").unwrap()
    }

    fn with_finals(psi: f64, u: f64) -> MissionSummary {
        let mut r = summary("ilos", StopReason::Completed, vec![R]);
        r.psi_deg.reached = psi;
        r.psi_deg.requested = Some(90.0);
        r.u.reached = u;
        r.u.requested = Some(0.3);
        r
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
        let missed = summary("ilos", StopReason::Completed, vec![M]);
        let why = arrival(&s, &missed, None).unwrap().why.unwrap();
        assert!(
            why.contains("missed (closest approach 2.00 m, acceptance radius 3 m)"),
            "{why}"
        );
        let gone = ApproachStatus::Abandoned { detours: 4 };
        let why = arrival(&s, &with_finals(90.0, 0.3), Some(gone))
            .unwrap()
            .why
            .unwrap();
        assert!(why.contains("given up after 4 obstacle detours"), "{why}");
        let stuck = summary(
            "los",
            StopReason::Stuck { waypoint: 0 },
            vec![WaypointOutcome::Pending],
        );
        let why = arrival(&s, &stuck, None).unwrap().why.unwrap();
        assert!(why.starts_with("the run stopped (stuck"), "{why}");
    }

    #[test]
    fn no_verdict_without_final_values() {
        let s = Scenario::from_toml_str("[route]\nwaypoints = [[10.0, 0.0]]\n", "s.toml").unwrap();
        assert!(arrival(&s, &with_finals(0.0, 0.0), None).is_none());
    }
}
