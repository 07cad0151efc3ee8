//! Aim points: where WPG-OC steers inside each circle of acceptance (docs/decisions.md, D36).
//!
//! A waypoint is done when the vehicle enters its circle of acceptance of radius `rho`
//! (Eq 5.3), anywhere on it. Steering at the centres flies the polyline of the waypoints; the
//! shortest route that still enters every circle cuts each corner by up to `rho`, and at a
//! given mission time the energy of cruise grows with the cube of the path (`E ~ s^3 / T^2`):
//! on a route of 50 m legs and 3 m circles the polyline is 3 % longer, about 9 % more energy.
//! The mission's minimum energy through the circles ([`crate::ocp::mission_bound`]) passes
//! every circle at its edge on a path within 0.2 % of the shortest one.
//!
//! So WPG-OC steers at the aim points `p_j`: the vertices of the shortest path from the start
//! through the discs `|p_j - w_j| <= r_aim` in order,
//!
//! ```text
//!     min  sum_j |p_j - p_(j-1)|    s.t.  |p_j - w_j| <= r_aim,  p_0 = start,
//! ```
//!
//! with `r_aim = f rho` smaller than `rho` ([`DEFAULT_AIM_FRACTION`]): a path through `p_j`
//! enters the circle of radius `rho` with a margin of `rho - r_aim` for tracking errors. The
//! problem is convex; it is solved by block coordinate descent, each vertex in turn moved to
//! the point of its disc nearest in path to its neighbours ([`best_in_disc`]: the point of the
//! segment between them closest to the centre if the segment crosses the disc, else the point
//! of the disc's boundary, found by a safeguarded Newton search on the half of the circle that
//! faces the segment), in sweeps along the route until no vertex moves by more than 0.1 mm. The
//! last waypoint keeps its centre as the aim (the final approach steers to the final values
//! there).
//!
//! ## Work linear in the waypoints (docs/decisions.md, D68)
//!
//! A vertex depends on its two neighbours only, so after the first sweep a sweep visits only
//! the vertices next to one that moved by more than the tolerance: the vertex after it in the
//! same sweep, the one before it in the next. The route converges piece by piece, and a
//! converged stretch costs nothing more, whatever is still moving elsewhere: the work is the
//! sum of the local work, linear in the number of waypoints, where full sweeps made every
//! vertex pay for the slowest stretch of the route (up to `MAX_SWEEPS` of them). The
//! boundary search is a safeguarded Newton search, where 72 samples and 40 golden-section steps
//! were taken before (`benches/waypoints.rs` flies whole routes of up to a million waypoints).

use crate::world::{closest_point_on_segment, polyline_length};
use std::f64::consts::FRAC_PI_2;

/// `r_aim / rho` by default: the aim points lie on circles of half the radius of acceptance,
/// which leaves half the radius for tracking errors (docs/decisions.md, D36).
pub const DEFAULT_AIM_FRACTION: f64 = 0.5;

/// Sweeps of the coordinate descent at most.
const MAX_SWEEPS: usize = 200;

/// Newton steps of the boundary search at most ([`best_in_disc`]); bisection alone halves the
/// bracket of pi to below 1e-12 rad in 42.
const MAX_NEWTON: usize = 60;

/// The boundary search ends once a step moves the angle by less than this (rad).
const ANGLE_TOLERANCE: f64 = 1e-12;

/// A vertex that moves by more than this makes its neighbours move again (m); the descent ends
/// when none does. With full sweeps the tolerance was 1 mm on the largest move of a sweep, which
/// kept every vertex moving while any did; per vertex it takes a tenth of that to give paths as
/// short (to the millimetre on 1000 waypoints 0.25 m apart and on 40 000 5 m apart, where 1 mm
/// per vertex left the dense one 0.07 % longer).
const TOLERANCE: f64 = 1e-4;

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// The point of the disc `|p - c| <= r` that minimizes `|a - p| + |p - b|` (`b = a` for the
/// path's end: the point nearest `a`).
///
/// When the segment `a b` misses the disc, the minimum lies on the half of the circle facing
/// `q`, the segment's point nearest the centre: the segment lies beyond the line through `q`
/// normal to `c q`, so reflecting a point of the far half across the parallel line through
/// `c` brings it nearer to both `a` and `b`. On that half `f(theta) = |a - p| + |p - b|` is
/// unimodal, `f'` is `<= 0` at its start and `>= 0` at its end, and a Newton search on `f'`
/// kept inside the shrinking bracket (bisection where Newton would leave it or `f'' <= 0`)
/// finds the minimum.
pub fn best_in_disc(a: [f64; 2], b: [f64; 2], c: [f64; 2], r: f64) -> [f64; 2] {
    let q = closest_point_on_segment(c, a, b);
    if dist(q, c) <= r {
        return q;
    }
    let facing = (q[1] - c[1]).atan2(q[0] - c[0]);
    let (mut lo, mut hi) = (facing - FRAC_PI_2, facing + FRAC_PI_2);
    let mut theta = facing;
    for _ in 0..MAX_NEWTON {
        let (d1, d2) = path_derivatives(a, b, c, r, theta);
        if d1 > 0.0 {
            hi = theta;
        } else {
            lo = theta;
        }
        let newton = theta - d1 / d2;
        let next = if d2 > 0.0 && newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        let done = (next - theta).abs() < ANGLE_TOLERANCE;
        theta = next;
        if done {
            break;
        }
    }
    [c[0] + r * theta.cos(), c[1] + r * theta.sin()]
}

/// `f'(theta)` and `f''(theta)` of `f = |p - a| + |p - b|` at `p = c + r (cos, sin)(theta)`,
/// for `a` and `b` off the circle: `d|g|/dtheta = g.p' / |g|` and `d2|g|/dtheta2 = (r^2 +
/// g.p'') / |g| - (g.p')^2 / |g|^3` with `g = p - x`, `p' = r (-sin, cos)`, `p'' = c - p`.
fn path_derivatives(a: [f64; 2], b: [f64; 2], c: [f64; 2], r: f64, theta: f64) -> (f64, f64) {
    let (s, co) = theta.sin_cos();
    let p = [c[0] + r * co, c[1] + r * s];
    let (dp, ddp) = ([-r * s, r * co], [-r * co, -r * s]);
    [a, b].iter().fold((0.0, 0.0), |(d1, d2), x| {
        let g = [p[0] - x[0], p[1] - x[1]];
        let n = g[0].hypot(g[1]);
        let gp = g[0] * dp[0] + g[1] * dp[1];
        let gpp = g[0] * ddp[0] + g[1] * ddp[1];
        (d1 + gp / n, d2 + (r * r + gpp) / n - gp * gp / (n * n * n))
    })
}

/// The aim points (module docs) from `start` through the circles of radius `r_aim` around the
/// horizontal `waypoints`; the last one is its waypoint.
pub fn aim_points(start: [f64; 2], waypoints: &[[f64; 2]], r_aim: f64) -> Vec<[f64; 2]> {
    let m = waypoints.len();
    let mut p = waypoints.to_vec();
    if m < 2 || r_aim <= 0.0 || !r_aim.is_finite() {
        return p;
    }
    // The vertices a sweep visits, in route order: all of them first, then those next to a move.
    let mut todo: Vec<usize> = (0..m - 1).collect();
    let mut next = Vec::new();
    for _ in 0..MAX_SWEEPS {
        if todo.is_empty() {
            break;
        }
        let (mut i, mut carry) = (0, None);
        loop {
            // The next vertex: the one after a move (`carry`) or the next one listed.
            let j = match (todo.get(i).copied(), carry.take()) {
                (Some(t), Some(c)) if c < t => c,
                (Some(t), Some(c)) => {
                    i += 1;
                    carry = (c > t).then_some(c);
                    t
                }
                (Some(t), None) => {
                    i += 1;
                    t
                }
                (None, Some(c)) => c,
                (None, None) => break,
            };
            let a = if j == 0 { start } else { p[j - 1] };
            let q = best_in_disc(a, p[j + 1], waypoints[j], r_aim);
            let moved = dist(q, p[j]);
            p[j] = q;
            if moved > TOLERANCE {
                next.extend(j.checked_sub(1));
                carry = (j + 2 < m).then_some(j + 1);
            }
        }
        std::mem::swap(&mut todo, &mut next);
        next.clear();
    }
    p
}

/// The length of the path from `start` through `points` (m).
pub fn path_length(start: [f64; 2], points: &[[f64; 2]]) -> f64 {
    polyline_length(std::iter::once(start).chain(points.iter().copied()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A disc off a straight segment: the best point is on the boundary, where the two path
    /// pieces make equal angles with the normal (the law of reflection), and the path through
    /// it is no longer than through any of 3600 boundary points.
    #[test]
    fn the_best_point_of_a_disc_beside_the_segment_is_optimal() {
        let (a, b, c, r) = ([0.0, 0.0], [40.0, 0.0], [20.0, 10.0], 3.0);
        let p = best_in_disc(a, b, c, r);
        assert!((dist(p, c) - r).abs() < 1e-9);
        let len = dist(a, p) + dist(p, b);
        let brute = (0..3600)
            .map(|i| {
                let t = i as f64 * std::f64::consts::TAU / 3600.0;
                let q = [c[0] + r * t.cos(), c[1] + r * t.sin()];
                dist(a, q) + dist(q, b)
            })
            .fold(f64::INFINITY, f64::min);
        assert!(len <= brute + 1e-9, "{len} against {brute}");
        // Symmetric case: the point faces the segment's middle.
        assert!(
            (p[0] - 20.0).abs() < 1e-6 && (p[1] - 7.0).abs() < 1e-6,
            "{p:?}"
        );
    }

    /// A disc the segment crosses costs nothing: the aim is on the segment.
    #[test]
    fn a_disc_on_the_segment_leaves_the_path_straight() {
        let p = best_in_disc([0.0, 0.0], [40.0, 0.0], [20.0, 1.0], 3.0);
        assert!((p[0] - 20.0).abs() < 1e-12 && p[1].abs() < 1e-12, "{p:?}");
    }

    /// A right-angle corner of 50 m legs with an aim circle of 1.5 m: by symmetry the aim is
    /// on the corner's bisector at `r` from the corner, `h = r / sqrt 2` off each leg, and the
    /// path is `2 sqrt((50 - h)^2 + h^2)`; the last aim is its waypoint.
    #[test]
    fn a_right_angle_corner_is_cut_inside_its_circle() {
        let wps = [[50.0, 0.0], [50.0, 50.0]];
        let r = 1.5;
        let p = aim_points([0.0, 0.0], &wps, r);
        assert!(dist(p[0], wps[0]) <= r + 1e-9);
        assert_eq!(p[1], wps[1]);
        // The optimum is on the corner's bisector, at r from the corner.
        let h = r * std::f64::consts::FRAC_1_SQRT_2;
        assert!(dist(p[0], [50.0 - h, h]) < 0.01, "{p:?}");
        let l = path_length([0.0, 0.0], &p);
        let expected = 2.0 * (50.0 - h).hypot(h);
        assert!((l - expected).abs() < 1e-3, "{l} against {expected}");
    }

    /// A random route of `n` legs of `leg` m, turning by up to 0.5 rad a leg.
    fn route(n: usize, leg: f64, seed: u64) -> Vec<[f64; 2]> {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let (mut p, mut h) = ([0.0, 0.0], 0.0f64);
        (0..n)
            .map(|_| {
                h += rng.random_range(-0.5..0.5);
                p = [p[0] + leg * h.cos(), p[1] + leg * h.sin()];
                p
            })
            .collect()
    }

    /// The boundary search finds the best point of the circle, within 1e-9 m of path of the
    /// best of 20 000 points around it, for discs beside segments and beside a path's end.
    #[test]
    fn the_newton_search_finds_the_best_point_of_the_circle() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let mut checked = 0;
        while checked < 300 {
            let r = rng.random_range(0.1..3.0);
            let a = [rng.random_range(-10.0..10.0), rng.random_range(-10.0..10.0)];
            let b = if checked % 5 == 0 {
                a
            } else {
                [rng.random_range(-10.0..10.0), rng.random_range(-10.0..10.0)]
            };
            let c = [0.0, 0.0];
            if dist(closest_point_on_segment(c, a, b), c) <= r {
                continue;
            }
            checked += 1;
            let p = best_in_disc(a, b, c, r);
            assert!((dist(p, c) - r).abs() < 1e-9, "{p:?} off the circle");
            let len = dist(a, p) + dist(p, b);
            let brute = (0..20_000)
                .map(|i| {
                    let t = i as f64 * std::f64::consts::TAU / 20_000.0;
                    let q = [r * t.cos(), r * t.sin()];
                    dist(a, q) + dist(q, b)
                })
                .fold(f64::INFINITY, f64::min);
            assert!(
                len <= brute + 1e-9,
                "{a:?} {b:?} r {r}: {len} against {brute}"
            );
        }
    }

    /// Sweeping only the vertices next to a move gives paths as short as full sweeps (each
    /// vertex every sweep until no move exceeds 1 mm) to the millimetre, and within 0.01 %: on
    /// 5 m legs, and on legs of 0.25 m inside circles of 0.6 m, where the descent converges
    /// slowly (there 1.8 mm shorter, 85.414 m).
    #[test]
    fn sweeping_next_to_the_moves_gives_the_paths_of_full_sweeps() {
        let full = |w: &[[f64; 2]], r: f64| {
            let mut p = w.to_vec();
            for _ in 0..MAX_SWEEPS {
                let mut moved: f64 = 0.0;
                for j in 0..w.len() - 1 {
                    let a = if j == 0 { [0.0, 0.0] } else { p[j - 1] };
                    let q = best_in_disc(a, p[j + 1], w[j], r);
                    moved = moved.max(dist(q, p[j]));
                    p[j] = q;
                }
                if moved <= 1e-3 {
                    break;
                }
            }
            p
        };
        for (leg, r) in [(5.0, 1.5), (0.25, 0.6)] {
            let w = route(400, leg, 3);
            let (fast, slow) = (aim_points([0.0, 0.0], &w, r), full(&w, r));
            let (lf, ls) = (
                path_length([0.0, 0.0], &fast),
                path_length([0.0, 0.0], &slow),
            );
            assert!(
                lf <= ls + 1e-3 && lf >= ls * (1.0 - 1e-4),
                "legs {leg} m: {lf} against {ls}"
            );
            for (j, (p, wp)) in fast.iter().zip(&w).enumerate() {
                assert!(dist(*p, *wp) <= r + 1e-9, "aim {j} outside its circle");
            }
        }
    }

    /// Degenerate input is returned as given: one waypoint, or no radius.
    #[test]
    fn degenerate_routes_aim_at_the_waypoints() {
        assert_eq!(aim_points([0.0, 0.0], &[[5.0, 5.0]], 1.0), vec![[5.0, 5.0]]);
        let wps = [[5.0, 5.0], [9.0, 0.0]];
        assert_eq!(aim_points([0.0, 0.0], &wps, 0.0), wps.to_vec());
    }
}
