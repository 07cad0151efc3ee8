//! The pass constraints and the Newton steps on the pass times ([`super`], "Pass times").

use super::start::lagged_thrusts;
use super::MissionBoundProblem;
use crate::ocp::plant::idx;
use crate::ocp::scp::PassConstraint;
use crate::ocp::transcription::{Iterate, Transcription};

/// Each waypoint's circle at its pass node.
pub(super) fn constraints(p: &MissionBoundProblem, nodes: &[usize]) -> Vec<PassConstraint> {
    nodes
        .iter()
        .zip(&p.waypoints)
        .map(|(&node, &center)| PassConstraint {
            node,
            center,
            radius: p.rho,
        })
        .collect()
}

/// The derivative of the optimal energy with respect to each intermediate pass time (J/s),
/// from the cones' multipliers ([`super`]): `dE / dt_j = -(z_x, z_y) . v_j`, with `v_j` the
/// velocity at the pass node by central differences.
pub(super) fn time_gradient(z: &Iterate, h: f64, nodes: &[usize], mult: &[[f64; 3]]) -> Vec<f64> {
    let last = nodes.len().saturating_sub(1);
    nodes[..last]
        .iter()
        .zip(mult)
        .map(|(&k, m)| {
            let (a, b) = (&z.q[k - 1], &z.q[k + 1]);
            let v = [
                (b[idx::X] - a[idx::X]) / (2.0 * h),
                (b[idx::Y] - a[idx::Y]) / (2.0 * h),
            ];
            -(m[1] * v[0] + m[2] * v[1])
        })
        .collect()
}

/// The energy of the intervals `a..b` of `z` (J).
pub(super) fn energy_between(tr: &Transcription, z: &Iterate, a: usize, b: usize) -> f64 {
    tr.energy(&Iterate {
        q: Vec::new(),
        t: z.t[a..b].to_vec(),
        c: z.c[a..b].to_vec(),
    })
}

/// One Newton step on the pass times ([`super`]), in whole nodes: `dt = -H^-1 g` with the
/// curvature of cruise energy `E_j ~ s_j^3 / tau_j^2` in each leg's duration, `c_j = 6 E_j /
/// tau_j^2`, so that `H` is tridiagonal (`H_jj = c_j + c_j+1`, `H_j,j+1 = -c_j+1`: the leg
/// between two passes shortens when one moves later or the other earlier), each move at most
/// `cap` seconds and a quarter of the shorter of its legs, the order of the passes kept; with
/// the decrease the quadratic model predicts for the rounded moves, `-(g' dt + dt' H dt / 2)`
/// (J).
pub(super) fn moved(
    tr: &Transcription,
    z: &Iterate,
    nodes: &[usize],
    g: &[f64],
    cap: f64,
) -> (Vec<usize>, f64) {
    let h = tr.h;
    let mut bounds = vec![0];
    bounds.extend_from_slice(nodes);
    let legs: Vec<(f64, f64)> = bounds
        .windows(2)
        .map(|w| {
            let tau = (w[1] - w[0]) as f64 * h;
            (tau, 6.0 * energy_between(tr, z, w[0], w[1]) / (tau * tau))
        })
        .collect();
    let diag: Vec<f64> = (0..g.len()).map(|j| legs[j].1 + legs[j + 1].1).collect();
    let off: Vec<f64> = (1..g.len()).map(|j| -legs[j].1).collect();
    let dt = tridiagonal(&diag, &off, &g.iter().map(|v| -v).collect::<Vec<_>>());
    let mut out = nodes.to_vec();
    for (j, dt) in dt.iter().enumerate() {
        let cap = (0.25 * legs[j].0.min(legs[j + 1].0)).min(cap);
        let k = nodes[j] as f64 + (dt.clamp(-cap, cap) / h).round();
        let lo = if j == 0 { 1 } else { out[j - 1] + 1 };
        out[j] = (k.max(lo as f64) as usize).min(nodes[j + 1] - 1);
    }
    let step: Vec<f64> = (0..g.len())
        .map(|j| (out[j] as f64 - nodes[j] as f64) * h)
        .collect();
    let quad: f64 = (0..g.len())
        .map(|j| {
            let coupled = if j + 1 < g.len() {
                off[j] * step[j + 1]
            } else {
                0.0
            };
            step[j] * (0.5 * diag[j] * step[j] + coupled)
        })
        .sum();
    let linear: f64 = g.iter().zip(&step).map(|(g, s)| g * s).sum();
    (out, -(linear + quad))
}

/// The solution of the symmetric tridiagonal system with diagonal `d`, off-diagonal `e` and
/// right-hand side `r` (Thomas algorithm; `H` is diagonally dominant, so no pivoting).
fn tridiagonal(d: &[f64], e: &[f64], r: &[f64]) -> Vec<f64> {
    let n = d.len();
    let (mut c, mut x) = (vec![0.0; n], vec![0.0; n]);
    for i in 0..n {
        let (sub, prev_c, prev_x) = if i == 0 {
            (0.0, 0.0, 0.0)
        } else {
            (e[i - 1], c[i - 1], x[i - 1])
        };
        let m = (d[i] - sub * prev_c).max(1e-12);
        c[i] = if i + 1 < n { e[i] / m } else { 0.0 };
        x[i] = (r[i] - sub * prev_x) / m;
    }
    for i in (0..n.saturating_sub(1)).rev() {
        x[i] -= c[i] * x[i + 1];
    }
    x
}

/// `z` retimed from the pass nodes `old` to `new` (module docs of [`super`]): each leg's
/// states and commands resampled linearly from its old span of nodes onto its new one, the
/// velocities scaled by the ratio of the spans and the commands by its square (the drag's),
/// the thrusts then following the commands by the lag. Every pass keeps its state, so the
/// retimed iterate meets the moved pass constraints; its defects are those of flying each leg
/// a few percent faster or slower.
pub(super) fn retimed(tr: &Transcription, z: &Iterate, old: &[usize], new: &[usize]) -> Iterate {
    let (mut q, mut c) = (z.q.clone(), z.c.clone());
    let mut from = (0, 0);
    for (&b, &nb) in old.iter().zip(new) {
        let (a, na) = from;
        let sigma = (b - a) as f64 / (nb - na) as f64;
        let at = |k: usize| a as f64 + (k - na) as f64 * sigma;
        for (k, qk) in q.iter_mut().enumerate().take(nb + 1).skip(na + 1) {
            let o = at(k);
            let (i, f) = (o.floor() as usize, o.fract());
            let (lo, hi) = (&z.q[i.min(b)], &z.q[(i + 1).min(b)]);
            *qk = std::array::from_fn(|s| lo[s] + f * (hi[s] - lo[s]));
            for s in [idx::U, idx::V, idx::R] {
                qk[s] *= sigma;
            }
            qk[idx::U] = qk[idx::U].clamp(0.0, crate::vehicle::limits::U_MAX);
        }
        for (k, ck) in c.iter_mut().enumerate().take(nb).skip(na) {
            let i = ((at(k) + 0.5 * sigma).floor() as usize).min(b - 1);
            *ck = tr
                .model
                .thrusters
                .saturate(&z.c[i].map(|v| v * sigma * sigma));
        }
        from = (b, nb);
    }
    let t = lagged_thrusts(tr, &c);
    Iterate { q, t, c }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Thomas algorithm against the product: `H x = r` for a diagonally dominant `H`.
    #[test]
    fn tridiagonal_systems_are_solved() {
        let (d, e, r) = (
            [4.0, 5.0, 6.0, 3.0],
            [-1.0, -2.0, -0.5],
            [1.0, -2.0, 0.5, 3.0],
        );
        let x = tridiagonal(&d, &e, &r);
        for i in 0..4 {
            let mut hx = d[i] * x[i];
            if i > 0 {
                hx += e[i - 1] * x[i - 1];
            }
            if i < 3 {
                hx += e[i] * x[i + 1];
            }
            assert!((hx - r[i]).abs() < 1e-12, "row {i}: {hx} against {}", r[i]);
        }
    }
}
