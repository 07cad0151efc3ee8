//! Coarse, then fine ([`super`], "Two meshes"): a start is solved first on a mesh
//! [`BoundSettings::coarsening`] times coarser, whose optimum, each coarse interval's commands
//! held over its fine intervals, is a trajectory of the fine mesh with the coarse one's
//! defects only; the fine solve goes on from there.

use super::result::finish;
use super::solve::{solve, Solved};
use super::start::{lagged_thrusts, transcription, Start};
use super::{BoundSettings, MissionBound, MissionBoundProblem};
use crate::ocp::plant::{idx, NQ};
use crate::ocp::transcription::Iterate;
use crate::vehicle::VehicleParams;

/// Fewest coarse intervals for which the coarse mesh is solved first.
const MIN_COARSE: usize = 40;

/// The settings of the coarse mesh, if the fine one is fine enough to coarsen: intervals
/// `coarsening` times longer, not coarsened again.
fn coarse_settings(p: &MissionBoundProblem, s: &BoundSettings) -> Option<BoundSettings> {
    let m = s.coarsening.max(1);
    let coarse = BoundSettings {
        max_interval: s.max_interval * m as f64,
        coarsening: 1,
        ..s.clone()
    };
    let n = super::start::intervals(p, &coarse);
    (m > 1 && n >= MIN_COARSE && n >= p.waypoints.len()).then_some(coarse)
}

/// Solve the start that `make` builds for given settings: on the coarse mesh first where
/// there is one (module docs), else, or if that fails, on the fine mesh from the start.
pub(super) fn solve_levels(
    p: &MissionBoundProblem,
    params: &VehicleParams,
    s: &BoundSettings,
    make: &dyn Fn(&BoundSettings) -> Start,
) -> Result<MissionBound, String> {
    if let Some(cs) = coarse_settings(p, s) {
        let coarse = make(&cs);
        if let Ok(solved) = solve(p, &coarse, &cs) {
            let st = refined(p, params, s, &coarse, &solved);
            if let Ok(fine) = solve(p, &st, s) {
                let coarse_subproblems = solved.subproblems;
                let mut b = finish(&st.tr, p, st.name, fine);
                b.coarse_subproblems = coarse_subproblems;
                return Ok(b);
            }
        }
    }
    let st = make(s);
    match solve(p, &st, s) {
        Ok(solved) => Ok(finish(&st.tr, p, st.name, solved)),
        Err(why) => Err(format!("{}: {why}", st.name)),
    }
}

/// The coarse optimum on the fine mesh: fine interval `m i + r` holds coarse interval `i`'s
/// commands, its node states flown from coarse node `i` (so coarse node `i` is fine node
/// `m i`, and so are the pass nodes).
fn refined(
    p: &MissionBoundProblem,
    params: &VehicleParams,
    s: &BoundSettings,
    coarse: &Start,
    solved: &Solved,
) -> Start {
    let (ct, z) = (&coarse.tr, &solved.z);
    let m = s.coarsening;
    let tr = transcription(p, params, s, z.q[ct.n][idx::PSI]);
    debug_assert_eq!(tr.n, m * ct.n);
    let c: Vec<_> = (0..tr.n).map(|k| z.c[k / m]).collect();
    let q: Vec<[f64; NQ]> = (0..=tr.n)
        .map(|k| {
            let (i, r) = (k / m, k % m);
            if r == 0 {
                return z.q[i];
            }
            let steps = r * tr.substeps;
            ct.model
                .advance(&z.q[i], &z.t[i], &z.c[i], r as f64 * tr.h, steps)
                .0
        })
        .collect();
    let mut q = q;
    q[0] = tr.q0;
    let t = lagged_thrusts(&tr, &c);
    Start {
        name: coarse.name,
        nodes: solved.nodes.iter().map(|k| k * m).collect(),
        tr,
        z: Iterate { q, t, c },
        judged: true,
        weights: Some(solved.weights.clone()),
    }
}
