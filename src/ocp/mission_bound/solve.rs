//! The solves of one start ([`super`], "Pass times" and "Acceptance"): one SCP run with the
//! start's pass nodes, then, while the Newton steps move them, runs that go on from the last
//! optimum with the new nodes; a run that ends unconverged is started once more from its
//! commands re-simulated without defects.

use super::passes::{constraints, moved, retimed, time_gradient};
use super::result::{diagnosis, Solved};
use super::start::Start;
use super::{BoundSettings, MissionBoundProblem};
use crate::ocp::scp::{KeepOut, Scp, ScpReport, ScpSettings, ScpStatus};
use crate::ocp::transcription::{Iterate, Transcription};

/// The SCP settings of a mission: the defect tolerance is an l1 sum over the intervals, so it
/// is per interval as for an entry of the database's 40.
pub(super) fn scp_settings(tr: &Transcription, s: &BoundSettings) -> ScpSettings {
    ScpSettings {
        defect_tolerance: s.scp.defect_tolerance * (tr.n as f64 / 40.0).max(1.0),
        ..s.scp.clone()
    }
}

fn new_scp<'a>(
    p: &MissionBoundProblem,
    tr: &'a Transcription,
    (z, judged, weights): (Iterate, bool, Option<&[f64]>),
    nodes: &[usize],
    settings: &ScpSettings,
) -> Result<Scp<'a>, String> {
    let keep_out = KeepOut {
        obstacles: p.obstacles.clone(),
        clearance: super::CLEARANCE,
    };
    let mut scp = Scp::new(tr, z, settings)
        .and_then(|scp| scp.with_passes(&constraints(p, nodes)))
        .and_then(|scp| scp.with_keep_out(&keep_out))
        .map_err(|e| e.to_string())?;
    if let Some(w) = weights {
        scp = scp.with_weights(w);
    }
    Ok(if judged { scp.judging_the_seed() } else { scp })
}

/// The longest pass move of a Newton step, in intervals.
const MOVE_CAP: f64 = 2.0;

/// Solve from `start` (module docs); the error says why the last run failed and which
/// constraints its result misses by how much.
pub(super) fn solve(
    p: &MissionBoundProblem,
    start: &Start,
    s: &BoundSettings,
) -> Result<Solved, String> {
    let tr = &start.tr;
    let settings = scp_settings(tr, s);
    let (mut scp, mut best) = first_solve(p, start, s, &settings)?;
    while best.solves < s.pass_iterations {
        let cap = MOVE_CAP * tr.h;
        let (next, decrease) = moved(tr, &best.z, &best.nodes, &best.gradient, cap);
        if next == best.nodes || decrease <= s.stall * best.report.energy {
            break;
        }
        let z = retimed(tr, &best.z, &best.nodes, &next);
        scp.restart(z, &constraints(p, &next))
            .map_err(|e| e.to_string())?;
        let (report, mult) = run(&mut scp, tr, &settings, s.stall);
        best.solves += 1;
        best.subproblems += report.iterations;
        if !(report.status.is_converged() && report.energy < best.report.energy) {
            break;
        }
        best.gradient = time_gradient(&scp.reference, tr.h, &next, &mult);
        (best.z, best.nodes, best.report) = (scp.reference.clone(), next, report);
    }
    best.weights = scp.weights().to_vec();
    Ok(best)
}

/// The first run from the start, started once more from its commands re-simulated without
/// defects if it does not converge.
fn first_solve<'a>(
    p: &MissionBoundProblem,
    start: &'a Start,
    s: &BoundSettings,
    settings: &ScpSettings,
) -> Result<(Scp<'a>, Solved), String> {
    let (tr, nodes) = (&start.tr, &start.nodes);
    let first = (start.z.clone(), start.judged, start.weights.as_deref());
    let mut scp = new_scp(p, tr, first, nodes, settings)?;
    let mut subproblems = 0;
    for solves in 1..=2 {
        let (report, mult) = run(&mut scp, tr, settings, s.stall);
        subproblems += report.iterations;
        if report.status.is_converged() {
            let solved = Solved {
                z: scp.reference.clone(),
                gradient: time_gradient(&scp.reference, tr.h, nodes, &mult),
                nodes: nodes.clone(),
                report,
                solves,
                subproblems,
                weights: Vec::new(),
            };
            return Ok((scp, solved));
        }
        if solves == 2 {
            return Err(diagnosis(tr, p, &scp.reference, nodes, &report));
        }
        let z = tr.simulate(&scp.reference.c);
        scp = new_scp(p, tr, (z, false, None), nodes, settings)?;
    }
    unreachable!("the loop returns on its second pass")
}

/// Accepted steps over which a run that decreases its merit by less than
/// [`BoundSettings::stall`] of it has converged.
const STALL_STEPS: usize = 2;

/// Step `scp` until it ends, or until it stalls with its defects within tolerance (module
/// docs): then it has converged.
fn run(
    scp: &mut Scp,
    tr: &Transcription,
    settings: &ScpSettings,
    stall: f64,
) -> (ScpReport, Vec<[f64; 3]>) {
    loop {
        if let Some(status) = scp.step() {
            return scp.end_run(status);
        }
        let h = &scp.report().history;
        if h.len() > STALL_STEPS {
            let (a, b) = (h[h.len() - 1 - STALL_STEPS], h[h.len() - 1]);
            let flat = a - b < stall * b.abs().max(1.0);
            if flat && tr.defects(&scp.reference) <= settings.defect_tolerance {
                return scp.end_run(ScpStatus::Converged);
            }
        }
    }
}
