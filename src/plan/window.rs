//! The top rung of the plan (docs/decisions.md, D82): the legs solved one by one are refined
//! together, as the mission bound is solved ([`crate::ocp::mission_bound`]): one transcription
//! over the whole mission, each pass a second-order cone on its node's position
//! ([`crate::ocp::scp::PassConstraint`], the circle `rho - margin` around the waypoint: where
//! it is passed is free again, and so are the pass headings and speeds), the final values as
//! terminal boxes, solved by the SCP from the legs' trajectory (a start with no defects) with
//! the pass times of the plan held.
//!
//! If the SCP does not converge, the legs are kept as they were.
//!
//! [`pass_bound`] is the same rung by the mission bound itself ([`mission_bound`], its pass
//! times moved by Newton steps on the cones' multipliers): the bound of the mission through
//! the pass circles `rho - margin` in the plan's time, whose pass states (position, heading,
//! surge speed, time) the legs are then solved between ([`super::solve_legs_between`]; a leg
//! between two states of an optimal trajectory is that trajectory, by the principle of
//! optimality: on map 1 the legs add up to the bound within 0.04 %).

use super::leg::{resampled_seed, transcription, LegGoal, LegSettings};
use super::{FlownLeg, Mission, PlanError, PlanSettings};
use crate::ocp::mission_bound::{mission_bound, BoundSettings, MissionBound, MissionBoundProblem};
use crate::ocp::plant::{idx, PlantKind, ReducedModel, Space};
use crate::ocp::problem::Tolerance;
use crate::ocp::problem::TrajectorySample;
use crate::ocp::scp::{PassConstraint, Scp, ScpSettings};
use crate::ocp::solve::sample;
use crate::ocp::transcription::{Iterate, Transcription};
use crate::vehicle::VehicleParams;

/// The legs' trajectory end to end, in mission time.
fn joined(legs: &[FlownLeg]) -> Vec<TrajectorySample> {
    let mut out: Vec<TrajectorySample> = Vec::new();
    let mut t0 = 0.0;
    for l in legs {
        let skip = usize::from(!out.is_empty());
        out.extend(
            l.samples
                .iter()
                .skip(skip)
                .map(|s| TrajectorySample { t: s.t + t0, ..*s }),
        );
        t0 += l.time;
    }
    out
}

/// The pass node of each leg's end on a mesh of `h`, strictly increasing, the last at `n`.
fn pass_nodes(legs: &[FlownLeg], h: f64, n: usize) -> Vec<usize> {
    let mut t = 0.0;
    let mut out: Vec<usize> = Vec::with_capacity(legs.len());
    for (j, l) in legs.iter().enumerate() {
        t += l.time;
        let lo = out.last().map_or(1, |&k| k + 1);
        let k = if j + 1 == legs.len() {
            n
        } else {
            ((t / h).round() as usize).clamp(lo, n.saturating_sub(legs.len() - j))
        };
        out.push(k.max(lo));
    }
    out
}

/// Legs refined together per window (module docs): the cost of a refinement grows with its
/// length, so a long mission is refined window by window, each from where the last ended,
/// each but the last to its last leg's planned end state.
pub const WINDOW_LEGS: usize = 4;

/// A window's legs numbered by the mission's waypoints: a refined window numbers its legs from
/// 0 and is moved on by `first`, the window's first waypoint; a window kept as it was (`None`,
/// its SCP did not converge) keeps `chunk`, which is numbered already. Moving those on too
/// numbered the legs of a later window past the last waypoint, and the guidance indexed the
/// waypoints with them.
fn numbered(refined: Option<Vec<FlownLeg>>, chunk: &[FlownLeg], first: usize) -> Vec<FlownLeg> {
    match refined {
        Some(mut legs) => {
            for l in legs.iter_mut() {
                l.waypoint += first;
            }
            legs
        }
        None => chunk.to_vec(),
    }
}

/// The refined legs (module docs), window by window ([`WINDOW_LEGS`]); a window whose SCP does
/// not converge keeps its legs as they were.
pub fn refine(
    m: &Mission,
    params: &VehicleParams,
    legs: &[FlownLeg],
    s: &PlanSettings,
) -> Result<Vec<FlownLeg>, PlanError> {
    if legs.iter().any(|l| l.samples.is_empty()) {
        // An unplanned leg: no trajectory to start from.
        return Ok(legs.to_vec());
    }
    let model = ReducedModel::new(PlantKind::Nonlinear, Space::YawPlane, params, m.current);
    let mut out: Vec<FlownLeg> = Vec::with_capacity(legs.len());
    let mut start = m.start;
    for (w, chunk) in legs.chunks(WINDOW_LEGS).enumerate() {
        let first = w * WINDOW_LEGS;
        let last_window = first + chunk.len() == legs.len();
        let window = Window {
            start,
            legs: chunk,
            waypoints: &m.waypoints[first..first + chunk.len()],
            last: last_window,
        };
        let refined = numbered(refine_window(m, &model, &window, s)?, chunk, first);
        if let Some(end) = refined.last().and_then(|l| l.samples.last()) {
            start = super::leg::LegState {
                q: {
                    let mut q = start.q;
                    (q[idx::X], q[idx::Y], q[idx::PSI]) = (end.pose[0], end.pose[1], end.pose[3]);
                    (q[idx::U], q[idx::V], q[idx::R]) = (end.vel[0], end.vel[1], end.vel[3]);
                    q
                },
                thrust: model.thrusters.compact(&end.thrust),
            };
        }
        out.extend(refined);
    }
    Ok(out)
}

/// A window of legs to refine together.
struct Window<'a> {
    start: super::leg::LegState,
    legs: &'a [FlownLeg],
    waypoints: &'a [[f64; 2]],
    /// Whether it ends the mission (on its final values) or at its last leg's end state.
    last: bool,
}

/// The window refined (module docs), `None` if its SCP does not converge; waypoints numbered
/// from the window's first.
fn refine_window(
    m: &Mission,
    model: &ReducedModel,
    w: &Window,
    s: &PlanSettings,
) -> Result<Option<Vec<FlownLeg>>, PlanError> {
    let Some(last) = w.legs.last() else {
        return Ok(Some(Vec::new()));
    };
    let end = last.at(last.time);
    let goal = if w.last {
        LegGoal {
            center: w.waypoints[w.waypoints.len() - 1],
            radius: m.rho - s.route.margin,
            pass: [end.pose[0], end.pose[1]],
            heading: m.final_heading,
            speed: m.final_speed,
            heading_tolerance: s.final_tolerance.0,
            speed_tolerance: s.final_tolerance.1,
        }
    } else {
        LegGoal {
            center: [end.pose[0], end.pose[1]],
            radius: s.pass_radius,
            pass: [end.pose[0], end.pose[1]],
            heading: Some(end.pose[3]),
            speed: Some(end.vel[0]),
            heading_tolerance: s.pass_tolerance.0,
            speed_tolerance: s.pass_tolerance.1,
        }
    };
    let time: f64 = w.legs.iter().map(|l| l.time).sum();
    let settings = LegSettings {
        min_intervals: w.legs.len() + 1,
        ..s.leg.clone()
    };
    let mut tr = transcription(model, &w.start, &goal, time, &settings);
    if let Some(b) = tr.terminal_boxes.iter_mut().find(|b| b.state == idx::PSI) {
        // Centre the final heading box on the legs' own wrap of the final heading.
        let half = 0.5 * (b.hi - b.lo);
        let c =
            end.pose[3] + crate::vehicle::kinematics::wrap_pi(0.5 * (b.hi + b.lo) - end.pose[3]);
        (b.lo, b.hi) = (c - half, c + half);
    }
    let nodes = pass_nodes(w.legs, tr.h, tr.n);
    let n_inner = if w.last { nodes.len() } else { nodes.len() - 1 };
    let passes: Vec<PassConstraint> = nodes[..n_inner]
        .iter()
        .zip(w.waypoints)
        .map(|(&node, &center)| PassConstraint {
            node,
            center,
            radius: m.rho - s.route.margin,
        })
        .collect();
    let scp = ScpSettings {
        defect_tolerance: settings.scp.defect_tolerance * (tr.n as f64 / 40.0).max(1.0),
        max_iterations: settings.scp.max_iterations.max(100),
        ..settings.scp.clone()
    };
    let seed = resampled_seed(&tr, &joined(w.legs), 0.0);
    let (z, report) = Scp::new(&tr, seed, &scp)
        .and_then(|x| x.with_passes(&passes))
        .map_err(|e| PlanError::Solver(e.to_string()))?
        .run();
    if !report.status.is_converged() {
        return Ok(None);
    }
    // The window is flown as its commands re-simulated from its start: taken only if they pass
    // through every circle and end on the goal, as a leg is (docs/decisions.md, D161).
    let sim = tr.simulate(&z.c);
    let through = |p: &PassConstraint| {
        let q = &sim.q[p.node];
        (q[idx::X] - p.center[0]).hypot(q[idx::Y] - p.center[1]) <= p.radius + 1e-3
    };
    if !(passes.iter().all(through) && super::between::state_inside(&tr, &goal, &sim.q[tr.n])) {
        return Ok(None);
    }
    Ok(Some(split(&tr, &sim, &nodes, settings.sample_interval)))
}

/// The refined trajectory `z` cut into legs at the pass nodes.
fn split(tr: &Transcription, z: &Iterate, nodes: &[usize], dt: f64) -> Vec<FlownLeg> {
    let per = (tr.h / dt).ceil().max(1.0) as usize;
    let samples = sample(tr, z, dt);
    let mut a = 0;
    nodes
        .iter()
        .enumerate()
        .map(|(j, &b)| {
            let t0 = a as f64 * tr.h;
            let leg: Vec<TrajectorySample> = samples[a * per..=b * per]
                .iter()
                .map(|s| TrajectorySample { t: s.t - t0, ..*s })
                .collect();
            let part = Iterate {
                q: Vec::new(),
                t: z.t[a..b].to_vec(),
                c: z.c[a..b].to_vec(),
            };
            let q = &z.q[b];
            let out = FlownLeg {
                waypoint: j,
                time: (b - a) as f64 * tr.h,
                pass: [q[idx::X], q[idx::Y]],
                speed: q[idx::U],
                energy: tr.energy(&part),
                samples: leg,
            };
            a = b;
            out
        })
        .collect()
}

/// The mission bound through the pass circles in `time` seconds (module docs), `None` if it
/// does not converge.
pub fn pass_bound(
    m: &Mission,
    params: &VehicleParams,
    time: f64,
    s: &PlanSettings,
) -> Option<MissionBound> {
    let q = &m.start.q;
    let p = MissionBoundProblem {
        start: m.start.position(),
        heading: q[idx::PSI],
        speed: q[idx::U],
        waypoints: m.waypoints.clone(),
        rho: m.rho - s.route.margin,
        final_speed: m.final_speed,
        final_heading: m.final_heading,
        tolerance: Tolerance {
            position: s.pass_radius,
            heading_deg: s.final_tolerance.0.to_degrees(),
            speed: s.final_tolerance.1,
        },
        time,
        current: m.current,
        // The plan does not know the obstacles: the sonar finds them in flight (Algorithm 3).
        obstacles: Vec::new(),
    };
    mission_bound(&p, params, &BoundSettings::default()).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn leg(waypoint: usize) -> FlownLeg {
        FlownLeg {
            waypoint,
            time: 10.0,
            pass: [0.0; 2],
            speed: 0.5,
            samples: vec![],
            energy: 1.0,
        }
    }

    /// The second window of eight legs (waypoints 4-7): refined, its legs come numbered 0-3 and
    /// are moved on to 4-7; kept as it was, they are 4-7 already (they were moved on to 8-11,
    /// past the last waypoint).
    #[test]
    fn a_window_kept_as_it_was_keeps_its_numbers() {
        let chunk: Vec<FlownLeg> = (4..8).map(leg).collect();
        let ids = |v: Vec<FlownLeg>| v.iter().map(|l| l.waypoint).collect::<Vec<_>>();
        assert_eq!(ids(numbered(None, &chunk, 4)), [4, 5, 6, 7]);
        let local: Vec<FlownLeg> = (0..4).map(leg).collect();
        assert_eq!(ids(numbered(Some(local), &chunk, 4)), [4, 5, 6, 7]);
    }
}
