//! The bound of a converged solve (by leg and by pass, with how far its commands drift when
//! flown without its defects), and, of a failed one, which constraints its result misses and
//! by how much.

use super::passes::energy_between;
use super::{BoundLeg, MissionBound, MissionBoundProblem, Pass};
use crate::ocp::plant::{idx, NQ};
use crate::ocp::scp::ScpReport;
use crate::ocp::transcription::{Iterate, Transcription};
use crate::vehicle::kinematics::wrap_pi;

/// A converged solve: the optimum, its pass nodes and the SCP's account.
pub(super) struct Solved {
    /// The optimal iterate.
    pub z: Iterate,
    /// Its pass nodes.
    pub nodes: Vec<usize>,
    /// The report of the run that found it.
    pub report: ScpReport,
    /// `dE / dt_j` there (J/s).
    pub gradient: Vec<f64>,
    /// SCP runs so far.
    pub solves: usize,
    /// Subproblems over every run.
    pub subproblems: usize,
    /// The penalty weights the SCP adapted.
    pub weights: Vec<f64>,
}

/// Horizontal path of the intervals `a..b` of `z` (m).
fn path(z: &Iterate, a: usize, b: usize) -> f64 {
    (a..b)
        .map(|k| {
            let (q0, q1) = (&z.q[k], &z.q[k + 1]);
            (q1[idx::X] - q0[idx::X]).hypot(q1[idx::Y] - q0[idx::Y])
        })
        .sum()
}

fn distance(q: &[f64; NQ], w: [f64; 2]) -> f64 {
    (q[idx::X] - w[0]).hypot(q[idx::Y] - w[1])
}

/// The bound of a converged solve from the start `start`.
pub(super) fn finish(
    tr: &Transcription,
    p: &MissionBoundProblem,
    start: &str,
    solved: Solved,
) -> MissionBound {
    let sim = &solved.z;
    let drift = tr
        .simulate(&sim.c)
        .q
        .iter()
        .zip(&sim.q)
        .map(|(a, b)| distance(a, [b[idx::X], b[idx::Y]]))
        .fold(0.0, f64::max);
    let nodes = &solved.nodes;
    let passes = nodes
        .iter()
        .zip(&p.waypoints)
        .enumerate()
        .map(|(j, (&k, &w))| Pass {
            waypoint: j,
            t: k as f64 * tr.h,
            distance: distance(&sim.q[k], w),
            speed: sim.q[k][idx::U],
            heading: wrap_pi(sim.q[k][idx::PSI]),
        })
        .collect();
    let mut legs = Vec::with_capacity(nodes.len());
    let mut a = 0;
    for &b in nodes {
        legs.push(BoundLeg {
            time: (b - a) as f64 * tr.h,
            path: path(sim, a, b),
            energy: energy_between(tr, sim, a, b),
        });
        a = b;
    }
    let end = &sim.q[tr.n];
    MissionBound {
        clearance: least_clearance(p, sim).map(|(d, _, _)| d),
        energy: tr.energy(sim),
        time: tr.n as f64 * tr.h,
        intervals: tr.n,
        path_length: path(sim, 0, tr.n),
        passes,
        legs,
        final_speed: end[idx::U],
        final_heading: wrap_pi(end[idx::PSI]),
        start: start.to_string(),
        resimulated_drift: drift,
        solves: solved.solves,
        subproblems: solved.subproblems,
        coarse_subproblems: 0,
        pass_time_gradient: solved.gradient,
        nodes: sim
            .q
            .iter()
            .enumerate()
            .map(|(k, q)| node(k as f64 * tr.h, q))
            .collect(),
        scp: solved.report,
    }
}

/// The least clearance of a node of `z` to an obstacle of `p` (m, its distance less
/// [`super::CLEARANCE`]), the obstacle and the node; `None` without obstacles.
fn least_clearance(p: &MissionBoundProblem, z: &Iterate) -> Option<(f64, usize, usize)> {
    let mut least: Option<(f64, usize, usize)> = None;
    for (i, o) in p.obstacles.iter().enumerate() {
        for (k, q) in z.q.iter().enumerate() {
            let d = o.signed_distance([q[idx::X], q[idx::Y]]) - super::CLEARANCE;
            if least.is_none_or(|l| d < l.0) {
                least = Some((d, i, k));
            }
        }
    }
    least
}

fn node(t: f64, q: &[f64; NQ]) -> [f64; 7] {
    [
        t,
        q[idx::X],
        q[idx::Y],
        q[idx::PSI],
        q[idx::U],
        q[idx::V],
        q[idx::R],
    ]
}

/// The name, unit and scale (to that unit) of each active state of the yaw plane.
fn state_name(state: usize) -> (&'static str, &'static str, f64) {
    match state {
        idx::X => ("north position", "m", 1.0),
        idx::Y => ("east position", "m", 1.0),
        idx::PSI => ("heading", "deg", 1f64.to_degrees()),
        idx::U => ("surge speed", "m/s", 1.0),
        idx::V => ("sway speed", "m/s", 1.0),
        _ => ("yaw rate", "deg/s", 1f64.to_degrees()),
    }
}

/// Why a run failed, in words: its status, its dynamics defects (the total against the
/// tolerance, the largest by state and time), and what its commands, re-simulated without
/// defects, miss: circles, final speed, final heading, each by how much.
pub(super) fn diagnosis(
    tr: &Transcription,
    p: &MissionBoundProblem,
    z: &Iterate,
    nodes: &[usize],
    report: &ScpReport,
) -> String {
    let act = tr.space().active_states();
    let mut worst = (0.0, 0, act[0]);
    for k in 0..tr.n {
        let phi = tr.phi(&z.q[k], &z.t[k], &z.c[k]);
        for &s in act {
            let d = (z.q[k + 1][s] - phi[s]).abs();
            if d > worst.0 {
                worst = (d, k, s);
            }
        }
    }
    let (name, unit, scale) = state_name(worst.2);
    let mut out = format!(
        "{} after {} subproblems: dynamics defect {:.2e} in all, largest {:.3} {unit} on the \
         {name} at {:.1} s",
        report.status,
        report.iterations,
        tr.defects(z),
        worst.0 * scale,
        (worst.1 + 1) as f64 * tr.h
    );
    let misses = misses(tr, p, &tr.simulate(&z.c), nodes);
    if !misses.is_empty() {
        out += &format!("; its commands flown without defects {}", misses.join(", "));
    }
    out
}

/// What a defect-free trajectory misses (module docs of [`super`], "Acceptance").
fn misses(
    tr: &Transcription,
    p: &MissionBoundProblem,
    sim: &Iterate,
    nodes: &[usize],
) -> Vec<String> {
    let mut out = Vec::new();
    for (j, (&k, &w)) in nodes.iter().zip(&p.waypoints).enumerate() {
        let d = distance(&sim.q[k], w);
        if d > p.rho + super::PASS_SLACK {
            out.push(format!(
                "pass waypoint {j} {:.2} m outside its {:.2} m circle (at {:.1} s)",
                d - p.rho,
                p.rho,
                k as f64 * tr.h
            ));
        }
    }
    if let Some((d, i, k)) = least_clearance(p, sim).filter(|l| l.0 < -super::PASS_SLACK) {
        out.push(format!(
            "come {:.2} m inside the vehicle's clearance of obstacle {i} (at {:.1} s)",
            -d,
            k as f64 * tr.h
        ));
    }
    let end = &sim.q[tr.n];
    if let Some(u) = p.final_speed {
        let off = (end[idx::U] - u).abs() - p.tolerance.speed;
        if off > 0.0 {
            out.push(format!(
                "end at {:.3} m/s, {off:.3} m/s beyond u_f = {u:.3} +- {:.3} m/s",
                end[idx::U],
                p.tolerance.speed
            ));
        }
    }
    if let Some(psi) = p.final_heading {
        let off = wrap_pi(end[idx::PSI] - psi).abs().to_degrees() - p.tolerance.heading_deg;
        if off > 0.0 {
            out.push(format!(
                "end at heading {:.2} deg, {off:.2} deg beyond psi_f = {:.2} +- {:.2} deg",
                wrap_pi(end[idx::PSI]).to_degrees(),
                wrap_pi(psi).to_degrees(),
                p.tolerance.heading_deg
            ));
        }
    }
    out
}
