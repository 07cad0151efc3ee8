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
//! of the disc's boundary found by a sampled then golden-section search), sweeps until no
//! vertex moves by more than 1 mm. The last waypoint keeps its centre as the aim (the final
//! approach steers to the final values there).

/// `r_aim / rho` by default: the aim points lie on circles of half the radius of acceptance,
/// which leaves half the radius for tracking errors (docs/decisions.md, D36).
pub const DEFAULT_AIM_FRACTION: f64 = 0.5;

/// Sweeps of the coordinate descent at most.
const MAX_SWEEPS: usize = 200;

/// A sweep that moves no vertex by more than this ends the descent (m).
const TOLERANCE: f64 = 1e-3;

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// The point of the segment `a b` closest to `c`.
fn closest_on_segment(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> [f64; 2] {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len2 = dx * dx + dy * dy;
    let s = if len2 > 0.0 {
        (((c[0] - a[0]) * dx + (c[1] - a[1]) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    [a[0] + s * dx, a[1] + s * dy]
}

/// The point of the disc `|p - c| <= r` that minimizes `|a - p| + |p - b|` (`b = a` for the
/// path's end: the point nearest `a`).
pub fn best_in_disc(a: [f64; 2], b: [f64; 2], c: [f64; 2], r: f64) -> [f64; 2] {
    let q = closest_on_segment(a, b, c);
    if dist(q, c) <= r {
        return q;
    }
    let on = |theta: f64| [c[0] + r * theta.cos(), c[1] + r * theta.sin()];
    let f = |theta: f64| {
        let p = on(theta);
        dist(a, p) + dist(p, b)
    };
    const SAMPLES: usize = 72;
    let step = std::f64::consts::TAU / SAMPLES as f64;
    let best = (0..SAMPLES)
        .map(|i| i as f64 * step)
        .min_by(|x, y| f(*x).total_cmp(&f(*y)))
        .unwrap_or(0.0);
    // Golden-section search on the bracket around the best sample.
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut lo, mut hi) = (best - step, best + step);
    for _ in 0..40 {
        let (x1, x2) = (hi - g * (hi - lo), lo + g * (hi - lo));
        if f(x1) < f(x2) {
            hi = x2;
        } else {
            lo = x1;
        }
    }
    on(0.5 * (lo + hi))
}

/// The aim points (module docs) from `start` through the circles of radius `r_aim` around the
/// horizontal `waypoints`; the last one is its waypoint.
pub fn aim_points(start: [f64; 2], waypoints: &[[f64; 2]], r_aim: f64) -> Vec<[f64; 2]> {
    let m = waypoints.len();
    let mut p = waypoints.to_vec();
    if m < 2 || r_aim <= 0.0 || !r_aim.is_finite() {
        return p;
    }
    for _ in 0..MAX_SWEEPS {
        let mut moved: f64 = 0.0;
        for j in 0..m - 1 {
            let a = if j == 0 { start } else { p[j - 1] };
            let next = best_in_disc(a, p[j + 1], waypoints[j], r_aim);
            moved = moved.max(dist(next, p[j]));
            p[j] = next;
        }
        if moved <= TOLERANCE {
            break;
        }
    }
    p
}

/// The length of the path from `start` through `points` (m).
pub fn path_length(start: [f64; 2], points: &[[f64; 2]]) -> f64 {
    let mut prev = start;
    points
        .iter()
        .map(|&q| {
            let l = dist(prev, q);
            prev = q;
            l
        })
        .sum()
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

    /// Degenerate input is returned as given: one waypoint, or no radius.
    #[test]
    fn degenerate_routes_aim_at_the_waypoints() {
        assert_eq!(aim_points([0.0, 0.0], &[[5.0, 5.0]], 1.0), vec![[5.0, 5.0]]);
        let wps = [[5.0, 5.0], [9.0, 0.0]];
        assert_eq!(aim_points([0.0, 0.0], &wps, 0.0), wps.to_vec());
    }
}
