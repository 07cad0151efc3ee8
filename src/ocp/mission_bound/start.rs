//! The SCP's first iterate and first pass nodes ([`super`], "Start"): the polyline of the
//! waypoints (routed round the obstacles, [`super::detour`]) flown at the speeds of least
//! cruise energy through the current, or a trajectory of the same mission (a flown run, a
//! plan) resampled on the mesh.

use super::{BoundError, BoundSettings, MissionBoundProblem};
use crate::ocp::mission_bound::cruise_power;
use crate::ocp::plant::{idx, PlantKind, ReducedModel, Space, NQ};
use crate::ocp::transcription::{Iterate, StateBox, Transcription};
use crate::vehicle::kinematics::wrap_pi;
use crate::vehicle::limits::U_MAX;
use crate::vehicle::thrusters::Thrusts;
use crate::vehicle::VehicleParams;

/// Heading rate of the polyline start's turns (rad/s): about half of `r_max` (20 deg/s).
const TURN_RATE: f64 = 0.15;
/// Surge acceleration of the polyline start's speed changes (m/s^2).
const ACCELERATION: f64 = 0.05;
/// The slowest ground speed the polyline start flies a leg at (m/s).
const SLOWEST: f64 = 0.02;

/// A trajectory of the mission to start from: a flown run, or a plan (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct StartTrajectory {
    /// Samples `[t, x, y, psi, u, v, r]` (s, m, rad, m/s, rad/s): `t` from the mission's start,
    /// increasing; `psi` may be wrapped.
    pub states: Vec<[f64; 7]>,
    /// The actual thrusts at each sample (N), in the vehicle's layout order (as a run logs
    /// them).
    pub thrusts: Vec<Thrusts>,
    /// When it passed each waypoint (s), in order; the last pass ends it.
    pub passes: Vec<f64>,
}

impl StartTrajectory {
    /// Its duration: the last pass (s).
    pub fn duration(&self) -> f64 {
        self.passes.last().copied().unwrap_or(0.0)
    }

    /// Checks the trajectory against a mission of `waypoints` waypoints.
    pub(super) fn check(&self, waypoints: usize) -> Result<(), BoundError> {
        let bad = |reason: String| BoundError::Invalid {
            field: "start trajectory",
            reason,
        };
        if self.states.len() < 2 || self.thrusts.len() != self.states.len() {
            return Err(bad(format!(
                "needs two or more samples, as many thrusts as states (got {} and {})",
                self.states.len(),
                self.thrusts.len()
            )));
        }
        let finite = self.states.iter().flatten().all(|v| v.is_finite())
            && self.thrusts.iter().flatten().all(|v| v.is_finite());
        let increasing = self.states.windows(2).all(|w| w[1][0] > w[0][0]);
        if !finite || !increasing {
            return Err(bad("samples must be finite, in increasing time".into()));
        }
        let (t0, t1) = (self.states[0][0], self.states[self.states.len() - 1][0]);
        let passes_ok = self.passes.len() == waypoints
            && self.passes.windows(2).all(|w| w[1] >= w[0])
            && self
                .passes
                .iter()
                .all(|&t| t.is_finite() && t > t0 && t <= t1 + 1e-9);
        if !passes_ok {
            return Err(bad(format!(
                "needs one pass time per waypoint ({waypoints}), in order, within the samples' \
                 {t0:.1}-{t1:.1} s (got {:?})",
                self.passes
            )));
        }
        Ok(())
    }

    /// The state and thrusts at time `t`, interpolated linearly (`psi` unwrapped).
    fn at(&self, unwrapped: &[f64], t: f64) -> ([f64; 7], Thrusts) {
        let s = &self.states;
        let j = s.partition_point(|x| x[0] <= t).clamp(1, s.len() - 1) - 1;
        let f = ((t - s[j][0]) / (s[j + 1][0] - s[j][0])).clamp(0.0, 1.0);
        let lerp = |a: f64, b: f64| a + f * (b - a);
        let mut q: [f64; 7] = std::array::from_fn(|i| lerp(s[j][i], s[j + 1][i]));
        q[3] = lerp(unwrapped[j], unwrapped[j + 1]);
        let (a, b) = (&self.thrusts[j], &self.thrusts[j + 1]);
        let th = Thrusts::from_fn(a.len(), |i| lerp(a[i], b.get(i).copied().unwrap_or(0.0)));
        (q, th)
    }
}

/// The first iterate, the first pass nodes and the transcription they are posed on.
pub(super) struct Start {
    /// Which start (for messages).
    pub name: &'static str,
    /// The transcription (its terminal heading on the start's branch).
    pub tr: Transcription,
    /// The first iterate.
    pub z: Iterate,
    /// The first pass node of each waypoint, the last `n`.
    pub nodes: Vec<usize>,
    /// Whether the first iterate meets every constraint of the subproblems but the dynamics,
    /// so that the first step is judged by the ratio test ([`crate::ocp::scp::Scp::judging_the_seed`]).
    pub judged: bool,
    /// Penalty weights to start from (those of a coarser solve), if any.
    pub weights: Option<Vec<f64>>,
}

/// The transcription of the whole mission ([`super`]), `n` intervals of `T / n`; the final
/// heading's box on the branch nearest `psi_end` (the start's heading at the end).
pub(super) fn transcription(
    p: &MissionBoundProblem,
    params: &VehicleParams,
    s: &BoundSettings,
    psi_end: f64,
) -> Transcription {
    let n = intervals(p, s);
    let h = p.time / n as f64;
    let mut q0 = [0.0; NQ];
    (q0[idx::X], q0[idx::Y], q0[idx::PSI], q0[idx::U]) =
        (p.start[0], p.start[1], p.heading, p.speed);
    let speed = StateBox {
        state: idx::U,
        lo: 0.0,
        hi: U_MAX,
    };
    let mut terminal = vec![speed];
    if let Some(u) = p.final_speed {
        let tol = p.tolerance.speed;
        terminal[0] = StateBox {
            state: idx::U,
            lo: (u - tol).max(0.0),
            hi: (u + tol).min(U_MAX),
        };
    }
    if let Some(psi) = p.final_heading {
        let (c, tol) = (
            final_heading_branch(psi, psi_end),
            p.tolerance.heading_deg.to_radians(),
        );
        terminal.push(StateBox {
            state: idx::PSI,
            lo: c - tol,
            hi: c + tol,
        });
    }
    let model = ReducedModel::new(PlantKind::Nonlinear, Space::YawPlane, params, p.current);
    Transcription {
        t0: Thrusts::zeros(model.thrusters.len()),
        model,
        n,
        h,
        substeps: (h / s.max_substep).ceil().max(1.0) as usize,
        q0,
        path_boxes: vec![speed],
        terminal_boxes: terminal,
    }
}

/// The number of intervals of the mission's transcription, `m ceil(T / (m h_max))` with `m`
/// the coarsening (a multiple of it, so that a coarse mesh nests in it).
pub(super) fn intervals(p: &MissionBoundProblem, s: &BoundSettings) -> usize {
    let m = s.coarsening.max(1);
    m * (p.time / (s.max_interval * m as f64)).ceil().max(1.0) as usize
}

/// `psi_f` written on the branch nearest `psi_end` (rad): `psi_f = -270.14 deg` and
/// `89.86 deg` are the same heading, reached by the shorter turn from where the start ends.
pub(super) fn final_heading_branch(psi_f: f64, psi_end: f64) -> f64 {
    psi_end + wrap_pi(psi_f - psi_end)
}

/// The actual thrusts that commands `c` give from the start's (the lag, exactly:
/// [`crate::vehicle::thrusters::ThrusterSet::lagged_at`]).
pub(super) fn lagged_thrusts(tr: &Transcription, c: &[Thrusts]) -> Vec<Thrusts> {
    let th = &tr.model.thrusters;
    let mut t = vec![tr.t0];
    for ck in c {
        let next = th.lagged_at(&t[t.len() - 1], ck, tr.h);
        t.push(next);
    }
    t
}

/// The pass node of each pass time: `round(t_j / h)`, strictly increasing from 1, the last `n`.
pub(super) fn nodes_at(times: &[f64], h: f64, n: usize) -> Vec<usize> {
    let m = times.len();
    let mut nodes: Vec<usize> = Vec::with_capacity(m);
    for (j, &t) in times.iter().enumerate().take(m.saturating_sub(1)) {
        let lo = nodes.last().map_or(1, |&k| k + 1);
        let hi = n - (m - 1 - j);
        nodes.push(((t / h).round() as usize).clamp(lo, hi.max(lo)));
    }
    nodes.push(n);
    nodes
}

/// The polyline start (module docs of [`super`]).
pub(super) fn polyline(
    p: &MissionBoundProblem,
    params: &VehicleParams,
    s: &BoundSettings,
) -> Start {
    let (pts, vertex) = super::detour::around(&p.polyline(), &p.obstacles, super::CLEARANCE);
    let legs = Legs::of(p, params, &pts);
    let psi_end = legs.heading.last().copied().unwrap_or(p.heading);
    let tr = transcription(p, params, s, psi_end);
    let psi_final = p
        .final_heading
        .map_or(psi_end, |f| final_heading_branch(f, psi_end));
    let last_speed = legs.speed.last().copied().unwrap_or(p.speed);
    let u_final = p.final_speed.unwrap_or(last_speed);
    let psi = profile(
        &legs.times,
        &legs.heading,
        (p.heading, psi_final),
        TURN_RATE,
    );
    let u = profile(&legs.times, &legs.speed, (p.speed, u_final), ACCELERATION);
    let q: Vec<[f64; NQ]> = (0..=tr.n)
        .map(|k| {
            let t = k as f64 * tr.h;
            let mut q = tr.q0;
            if k > 0 {
                let [x, y] = legs.position(&pts, t);
                let (psi, r) = sample(&psi, t);
                (q[idx::X], q[idx::Y], q[idx::PSI]) = (x, y, psi);
                (q[idx::U], q[idx::R]) = (sample(&u, t).0.clamp(0.0, U_MAX), r);
            }
            q
        })
        .collect();
    let c: Vec<Thrusts> = (0..tr.n)
        .map(|k| tr.model.surge_trim(0.5 * (q[k][idx::U] + q[k + 1][idx::U])))
        .collect();
    let pass_times: Vec<f64> = vertex[1..].iter().map(|&i| legs.times[i]).collect();
    let nodes = nodes_at(&pass_times, tr.h, tr.n);
    let t = lagged_thrusts(&tr, &c);
    Start {
        name: "the polyline",
        tr,
        z: Iterate { q, t, c },
        nodes,
        judged: false,
        weights: None,
    }
}

/// The polyline's legs as the start flies them: ground speeds of least cruise energy through
/// the current for the mission time, the heading and surge speed through the water that give
/// them (crabbing into a cross current), and the time at each vertex.
struct Legs {
    /// Time at each vertex (s), from 0 to `T`.
    times: Vec<f64>,
    /// Heading of each leg (rad), unwrapped from the start's.
    heading: Vec<f64>,
    /// Surge speed through the water on each leg (m/s).
    speed: Vec<f64>,
}

impl Legs {
    fn of(p: &MissionBoundProblem, params: &VehicleParams, pts: &[[f64; 2]]) -> Self {
        let c = [p.current[0], p.current[1]];
        let legs: Vec<(f64, [f64; 2])> = pts
            .windows(2)
            .map(|w| {
                let (dx, dy) = (w[1][0] - w[0][0], w[1][1] - w[0][1]);
                let s = dx.hypot(dy);
                (
                    s,
                    if s > 1e-9 {
                        [dx / s, dy / s]
                    } else {
                        [1.0, 0.0]
                    },
                )
            })
            .collect();
        let g = ground_speeds(params, &legs, c, p.time);
        let mut times = vec![0.0];
        for ((s, _), g) in legs.iter().zip(&g) {
            times.push(times[times.len() - 1] + s / g);
        }
        let scale = p.time / times[times.len() - 1].max(1e-9);
        times.iter_mut().for_each(|t| *t *= scale);
        let mut prev = p.heading;
        let (mut heading, mut speed) = (Vec::new(), Vec::new());
        for ((_, d), g) in legs.iter().zip(&g) {
            let w = [g / scale * d[0] - c[0], g / scale * d[1] - c[1]];
            if w[0].hypot(w[1]) > 1e-6 {
                prev += wrap_pi(w[1].atan2(w[0]) - prev);
            }
            heading.push(prev);
            speed.push(w[0].hypot(w[1]).min(U_MAX));
        }
        Self {
            times,
            heading,
            speed,
        }
    }

    /// The position at time `t` along the polyline `pts`.
    fn position(&self, pts: &[[f64; 2]], t: f64) -> [f64; 2] {
        let tv = &self.times;
        let j = tv.partition_point(|&v| v <= t).clamp(1, tv.len() - 1) - 1;
        let f = ((t - tv[j]) / (tv[j + 1] - tv[j]).max(1e-9)).clamp(0.0, 1.0);
        let (a, b) = (pts[j], pts[j + 1]);
        [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])]
    }
}

/// The ground speed of each leg `(length, direction)` that minimizes the cruise energy
/// `sum_j P(|g_j d_j - c|) s_j / g_j` through the current `c` subject to
/// `sum_j s_j / g_j = T`: each leg minimizes `(P + lambda) / g` (quasi-convex in `g`, golden
/// section), `lambda` by bisection on the total time. Legs too fast for `U_MAX` are at it.
fn ground_speeds(
    params: &VehicleParams,
    legs: &[(f64, [f64; 2])],
    c: [f64; 2],
    time: f64,
) -> Vec<f64> {
    let fastest = |d: [f64; 2]| {
        let dc = d[0] * c[0] + d[1] * c[1];
        let disc = dc * dc - (c[0] * c[0] + c[1] * c[1]) + U_MAX * U_MAX;
        (dc + disc.max(0.0).sqrt()).max(SLOWEST)
    };
    let best = |d: [f64; 2], lambda: f64| {
        let f =
            |g: f64| (cruise_power(params, (g * d[0] - c[0]).hypot(g * d[1] - c[1])) + lambda) / g;
        golden_section(f, SLOWEST, fastest(d))
    };
    let speeds = |lambda: f64| -> Vec<f64> { legs.iter().map(|(_, d)| best(*d, lambda)).collect() };
    let total = |g: &[f64]| -> f64 { legs.iter().zip(g).map(|((s, _), g)| s / g).sum() };
    let p_max = cruise_power(params, U_MAX);
    let (mut lo, mut hi) = (-p_max, 100.0 * p_max);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if total(&speeds(mid)) > time {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    speeds(0.5 * (lo + hi))
}

/// The minimizer of a unimodal `f` on `[a, b]` by golden section (to 1e-6 of the interval).
fn golden_section(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    const INV_PHI: f64 = 0.618_033_988_749_894_8;
    let (mut x1, mut x2) = (b - INV_PHI * (b - a), a + INV_PHI * (b - a));
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..40 {
        if f1 <= f2 {
            (b, x2, f2) = (x2, x1, f1);
            x1 = b - INV_PHI * (b - a);
            f1 = f(x1);
        } else {
            (a, x1, f1) = (x1, x2, f2);
            x2 = a + INV_PHI * (b - a);
            f2 = f(x2);
        }
    }
    0.5 * (a + b)
}

/// A piecewise-linear profile `(t, value)` through the legs' values `v` (leg `j` between
/// vertex times `tv[j]` and `tv[j + 1]`), from `ends.0` at 0 to `ends.1` at `T`, each change
/// ramped at `rate` and centred on its vertex, each ramp within half of the legs it spans.
fn profile(tv: &[f64], v: &[f64], ends: (f64, f64), rate: f64) -> Vec<(f64, f64)> {
    let m = v.len();
    let half = |j: usize| 0.5 * (tv[j + 1] - tv[j]);
    let ramp = |a: f64, b: f64| (a - b).abs() / rate;
    let mut keys = vec![(0.0, ends.0)];
    keys.push((ramp(ends.0, v[0]).min(half(0)), v[0]));
    for j in 1..m {
        let d = 0.5 * ramp(v[j - 1], v[j]);
        keys.push((tv[j] - d.min(half(j - 1)), v[j - 1]));
        keys.push((tv[j] + d.min(half(j)), v[j]));
    }
    let end = tv[m];
    keys.push((end - ramp(v[m - 1], ends.1).min(half(m - 1)), v[m - 1]));
    keys.push((end, ends.1));
    keys
}

/// The value and slope of a profile at `t`.
fn sample(keys: &[(f64, f64)], t: f64) -> (f64, f64) {
    let j = keys.partition_point(|k| k.0 <= t).clamp(1, keys.len() - 1) - 1;
    let (a, b) = (keys[j], keys[j + 1]);
    let dt = b.0 - a.0;
    if dt <= 1e-9 {
        return (b.1, 0.0);
    }
    let slope = (b.1 - a.1) / dt;
    (a.1 + slope * (t - a.0).clamp(0.0, dt), slope)
}

/// The start from a trajectory of the mission, resampled on the mesh (module docs of
/// [`super`]); time-scaled by `T / duration` when it took another time.
pub(super) fn trajectory(
    p: &MissionBoundProblem,
    params: &VehicleParams,
    s: &BoundSettings,
    run: &StartTrajectory,
) -> Start {
    let sigma = run.duration() / p.time;
    let unwrapped = unwrap(run.states.iter().map(|x| x[3]));
    let shift = p.heading - unwrapped[0];
    let shift = shift - wrap_pi(shift);
    let n = intervals(p, s);
    let h = p.time / n as f64;
    let (q, thrust): (Vec<[f64; NQ]>, Vec<Thrusts>) = (0..=n)
        .map(|k| {
            let (x, th) = run.at(&unwrapped, (k as f64 * h * sigma).min(run.duration()));
            let mut q = [0.0; NQ];
            (q[idx::X], q[idx::Y], q[idx::PSI]) = (x[1], x[2], x[3] + shift);
            (q[idx::U], q[idx::V], q[idx::R]) =
                ((x[4] * sigma).clamp(0.0, U_MAX), x[5] * sigma, x[6] * sigma);
            (q, th.map(|t| t * sigma * sigma))
        })
        .unzip();
    let tr = transcription(p, params, s, q[n][idx::PSI]);
    let mut q = q;
    q[0] = tr.q0;
    let thrust: Vec<Thrusts> = thrust
        .iter()
        .map(|t| tr.model.thrusters.compact(t))
        .collect();
    let nt = tr.nt();
    let c: Vec<Thrusts> = thrust
        .windows(2)
        .map(|w| {
            // The command that the lag turns from `w[0]` into `w[1]` over one interval.
            let raw = Thrusts::from_fn(nt, |i| {
                let a = tr.lag_h(i);
                (w[1][i] - a * w[0][i]) / (1.0 - a).max(1e-12)
            });
            tr.model.thrusters.saturate(&raw)
        })
        .collect();
    let passes: Vec<f64> = run.passes.iter().map(|t| t / sigma).collect();
    let nodes = nodes_at(&passes, tr.h, tr.n);
    let t = lagged_thrusts(&tr, &c);
    Start {
        name: "the trajectory",
        tr,
        z: Iterate { q, t, c },
        nodes,
        judged: false,
        weights: None,
    }
}

/// Continuous angles from wrapped ones.
fn unwrap(psi: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::new();
    for a in psi {
        let next = match out.last() {
            Some(&prev) => prev + wrap_pi(a - prev),
            None => a,
        };
        out.push(next);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Through a cross current the polyline start crabs: its heading is turned into the
    /// current so that the ground track follows the leg, and its surge speed through the water
    /// exceeds the ground speed; in still water the speed is the same on legs alike.
    #[test]
    fn the_polyline_start_crabs_into_a_cross_current() {
        let params = VehicleParams::dst_r100_4();
        let mut p = super::super::tests::straight(100.0);
        p.current = [0.0, 0.2, 0.0];
        let pts = p.polyline();
        let legs = Legs::of(&p, &params, &pts);
        for (psi, u) in legs.heading.iter().zip(&legs.speed) {
            // Ground velocity along +x: u (cos psi, sin psi) + (0, 0.2) has no y part.
            assert!((u * psi.sin() + 0.2).abs() < 1e-6, "psi {psi} u {u}");
            assert!(*psi < -0.1);
        }
        let g = (legs.times[1] - legs.times[0]).recip() * (pts[1][0] - pts[0][0]);
        assert!(legs.speed[0] > g);
        p.current = [0.0; 3];
        let legs = Legs::of(&p, &params, &pts);
        assert!(
            (legs.speed[0] - legs.speed[1]).abs() < 1e-6,
            "{:?}",
            legs.speed
        );
        let total: f64 = pts.windows(2).map(|w| (w[1][0] - w[0][0]).abs()).sum();
        assert!((legs.speed[0] - total / 100.0).abs() < 1e-4);
    }

    /// `-270.14 deg` is `89.86 deg`: the terminal box is put on the branch of the shorter turn
    /// from where the start ends.
    #[test]
    fn final_headings_beyond_180_deg_are_the_nearest_branch() {
        let psi = final_heading_branch((-270.14f64).to_radians(), 0.5);
        assert!(
            (psi.to_degrees() - 89.86).abs() < 1e-9,
            "{}",
            psi.to_degrees()
        );
        let psi = final_heading_branch(89.86f64.to_radians(), 2.0 * std::f64::consts::PI);
        assert!(
            (psi.to_degrees() - 449.86).abs() < 1e-9,
            "{}",
            psi.to_degrees()
        );
    }

    #[test]
    fn pass_nodes_are_increasing_and_end_at_n() {
        assert_eq!(nodes_at(&[3.0, 3.2, 3.3, 10.0], 1.0, 10), vec![3, 4, 5, 10]);
        assert_eq!(nodes_at(&[9.9, 9.9, 10.0], 1.0, 10), vec![8, 9, 10]);
    }
}
