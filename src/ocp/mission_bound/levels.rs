//! Coarse, then fine ([`super`], "Two meshes"): a start is solved first on a mesh
//! [`BoundSettings::coarsening`] times coarser, whose optimum, its commands interpolated
//! between the coarse intervals' midpoints, is a trajectory of the fine mesh with defects at
//! the coarse nodes only; the fine solve goes on from there.
//!
//! The coarse mesh integrates each interval in as many RK4 substeps as a fine one (substeps
//! `coarsening` times longer), and the fine solve after it starts with a trust region that
//! shrinks with the mesh ([`refinement_radius`]): docs/decisions.md, D105. The coarse commands
//! reach the fine mesh interpolated linearly, not held (D131).

use super::result::{finish, Solved};
use super::solve::solve;
use super::start::{lagged_thrusts, transcription, Start};
use super::{BoundSettings, MissionBound, MissionBoundProblem};
use crate::ocp::plant::{idx, NQ};
use crate::ocp::transcription::Iterate;
use crate::vehicle::thrusters::{ThrusterSet, Thrusts};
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

/// The coarse optimum on the fine mesh (docs/decisions.md, D131): the fine commands
/// interpolated linearly between the coarse intervals' midpoints ([`interpolated`]), each
/// coarse interval's inner nodes flown on the fine mesh from its first node, and coarse node
/// `i` kept as fine node `m i` (so are the pass nodes): its defects sit at the coarse nodes.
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
    let c = interpolated(&z.c, m, &tr.model.thrusters);
    let t = lagged_thrusts(&tr, &c);
    let mut q: Vec<[f64; NQ]> = vec![tr.q0; tr.n + 1];
    for k in 0..tr.n {
        q[k + 1] = if (k + 1) % m == 0 {
            z.q[(k + 1) / m]
        } else {
            tr.model.advance(&q[k], &t[k], &c[k], tr.h, tr.substeps).0
        };
    }
    Start {
        name: coarse.name,
        nodes: solved.nodes.iter().map(|k| k * m).collect(),
        tr,
        z: Iterate { q, t, c },
        judged: true,
        weights: Some(solved.weights.clone()),
    }
}

/// The commands of a mesh `m` times finer than that of `coarse`: each coarse command taken at
/// its interval's midpoint, linear between midpoints and held before the first and after the
/// last, saturated. A coarse optimum's commands held piecewise constant are a staircase that
/// every fine step must smooth under one trust region over the whole mission (D131).
fn interpolated(coarse: &[Thrusts], m: usize, th: &ThrusterSet) -> Vec<Thrusts> {
    let last = coarse.len() - 1;
    (0..m * coarse.len())
        .map(|k| {
            let s = ((k as f64 + 0.5) / m as f64 - 0.5).clamp(0.0, last as f64);
            let i = (s.floor() as usize).min(last);
            let (a, b, f) = (&coarse[i], &coarse[(i + 1).min(last)], s - i as f64);
            let v: Vec<f64> = a
                .iter()
                .zip(b.iter())
                .map(|(a, b)| a + f * (b - a))
                .collect();
            th.saturate(&v)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Commands of a linear ramp are the ramp at the fine midpoints, and held at the ends:
    /// coarse `[0, 1.5, 3]` N on a mesh three times finer are `0, 0, 0.5, 1, ..., 3, 3`.
    #[test]
    fn coarse_commands_are_interpolated_between_midpoints() {
        let p = VehicleParams::dst_r100_4();
        let th = &p.thrusters.horizontal();
        let coarse: Vec<Thrusts> = [0.0, 1.5, 3.0]
            .iter()
            .map(|&v| Thrusts::from_fn(th.len(), |_| v))
            .collect();
        let fine = interpolated(&coarse, 3, th);
        let want = [0.0, 0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.0];
        assert_eq!(fine.len(), 9);
        for (k, (f, w)) in fine.iter().zip(want).enumerate() {
            assert!(
                f.iter().all(|v| (v - w).abs() < 1e-12),
                "interval {k}: {f:?}"
            );
        }
    }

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
