//! Coarse, then fine ([`super`], "Two meshes"): a start is solved first on a mesh
//! [`BoundSettings::coarsening`] times coarser, whose optimum, each coarse interval's commands
//! held over its fine intervals, is a trajectory of the fine mesh with the coarse one's
//! defects only; the fine solve goes on from there.
//!
//! The coarse mesh integrates each interval in as many RK4 substeps as a fine one (substeps
//! `coarsening` times longer), and the fine solve after it starts with a trust region that
//! shrinks with the mesh ([`refinement_radius`]): docs/decisions.md, D105.

use super::result::{finish, Solved};
use super::solve::solve;
use super::start::{lagged_thrusts, transcription, Start};
use super::{BoundSettings, MissionBound, MissionBoundProblem};
use crate::ocp::plant::{idx, NQ};
use crate::ocp::transcription::Iterate;
use crate::vehicle::VehicleParams;

/// Fewest coarse intervals for which the coarse mesh is solved first.
const MIN_COARSE: usize = 40;

/// The trust region of the fine solve from the coarse optimum, for the first step it judges
/// with the exact Jacobians but not yet a Hessian (D105): `0.05 sqrt(500 / n)` of the
/// commands' range for `n` fine intervals, within `[0.01, initial]`. The ratio test is over the
/// whole mission, so a step of the same size everywhere strays further from its linearization
/// the more intervals it moves; the region then grows by the SCP's own rule.
pub(super) fn refinement_radius(n: usize, initial: f64) -> f64 {
    (0.05 * (500.0 / n.max(1) as f64).sqrt()).clamp(0.01, initial.max(0.01))
}

/// The settings of the coarse mesh, if the fine one is fine enough to coarsen: intervals and
/// RK4 substeps `coarsening` times longer (as many substeps per interval as on the fine
/// mesh), not coarsened again.
fn coarse_settings(p: &MissionBoundProblem, s: &BoundSettings) -> Option<BoundSettings> {
    let m = s.coarsening.max(1);
    let coarse = BoundSettings {
        max_interval: s.max_interval * m as f64,
        max_substep: s.max_substep * m as f64,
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
            let mut fs = s.clone();
            fs.scp.initial_radius = refinement_radius(st.tr.n, s.scp.initial_radius);
            if let Ok(fine) = solve(p, &st, &fs) {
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The fine solve's first region: the SCP's own 0.2 on short missions, 0.05 at 500
    /// intervals, half that at 2000, never below 0.01.
    #[test]
    fn the_refinement_region_shrinks_with_the_mesh() {
        assert_eq!(refinement_radius(20, 0.2), 0.2);
        assert!((refinement_radius(500, 0.2) - 0.05).abs() < 1e-12);
        assert!((refinement_radius(2000, 0.2) - 0.025).abs() < 1e-12);
        assert_eq!(refinement_radius(1_000_000, 0.2), 0.01);
    }
}
