//! The speed of each leg of an exported mission (docs/decisions.md, D78): ArduSub flies one
//! horizontal speed per leg (a `DO_CHANGE_SPEED` before it), so whatever speed profile a
//! guidance law flies inside a leg becomes one number.
//!
//! * **As planned** ([`planned`]): LOS, ILOS and ALOS steer at the cruise speed on every leg
//!   and at `u_f` on the final segment.
//! * **As given**: any [`LegSpeeds`], e.g. a mission planner's speed per leg (the leg's length
//!   over its planned time).
//! * **As flown** ([`flown`]): each leg's mean speed over ground in the run's time series, its
//!   horizontal path length over its time, from the record where its waypoint became active to
//!   the one where the next did; the last leg is split at the record nearest the final
//!   segment's start, and the final segment gets the mean speed after it. Speeds are rounded
//!   to the mm/s: a flown mission takes each leg in the time the run took it, to 0.2 %.

use super::LegSpeeds;
use crate::guidance::mission::{MissionResult, Record, StopReason};
use crate::scenario::Scenario;
use crate::world::polyline_length;

/// The speeds the LOS-family methods plan: the cruise speed on every leg, `u_f` on the final
/// segment.
pub fn planned(s: &Scenario) -> LegSpeeds {
    LegSpeeds {
        legs: vec![s.route.cruise_speed; s.route.waypoints.len()],
        final_segment: s.final_values.u,
    }
}

/// The mean horizontal speed (m/s, to the mm/s) over the records `log[a..=b]`, `None` if they
/// span no time.
fn mean_speed(log: &[Record], a: usize, b: usize) -> Option<f64> {
    let path = polyline_length(
        log[a..=b]
            .iter()
            .map(|r| [r.sample.eta[0], r.sample.eta[1]]),
    );
    let time = log[b].sample.t - log[a].sample.t;
    (time > 0.0 && path > 0.0).then(|| (path / time * 1e3).round() / 1e3)
}

/// The record index where each of the `n` legs begins, and one where the last ends.
fn leg_bounds(log: &[Record], n: usize) -> Vec<usize> {
    let mut bounds = vec![0];
    for k in 1..n {
        let from = *bounds.last().expect("one bound");
        let at = log[from..]
            .iter()
            .position(|r| r.active.is_none_or(|a| a >= k))
            .map_or(log.len() - 1, |i| from + i);
        bounds.push(at);
    }
    let from = *bounds.last().expect("one bound");
    let end = log[from..]
        .iter()
        .position(|r| r.active.is_none())
        .map_or(log.len() - 1, |i| from + i);
    bounds.push(end);
    bounds
}

/// The speeds of the run `r` of scenario `s` (module docs); `segment_start` is the final
/// segment's start ([`super::final_segment_start`]). A run that did not complete, or a leg
/// that took no time, is refused with the reason.
pub fn flown(
    s: &Scenario,
    r: &MissionResult,
    segment_start: Option<[f64; 2]>,
) -> Result<LegSpeeds, String> {
    if r.stop != StopReason::Completed {
        return Err(format!(
            "the run ended {}: only a completed run gives each leg's speed",
            r.stop
        ));
    }
    let n = s.route.waypoints.len();
    let log = &r.log;
    let b = leg_bounds(log, n);
    let mut legs = Vec::with_capacity(n);
    for k in 0..n {
        legs.push(
            mean_speed(log, b[k], b[k + 1])
                .ok_or_else(|| format!("leg {k} (to route.waypoints[{k}]) took no time"))?,
        );
    }
    let Some(p) = segment_start else {
        return Ok(LegSpeeds {
            legs,
            final_segment: None,
        });
    };
    let (a, e) = (b[n - 1], b[n]);
    let near = (a..=e)
        .min_by(|&i, &j| {
            let d = |i: usize| {
                let q = &log[i].sample.eta;
                (q[0] - p[0]).hypot(q[1] - p[1])
            };
            d(i).total_cmp(&d(j))
        })
        .unwrap_or(a);
    let split = (mean_speed(log, a, near), mean_speed(log, near, e));
    if let (Some(before), Some(after)) = split {
        legs[n - 1] = before;
        return Ok(LegSpeeds {
            legs,
            final_segment: Some(after),
        });
    }
    Ok(LegSpeeds {
        final_segment: Some(legs[n - 1]),
        legs,
    })
}
