//! Circles fitted to the returns the sonar has seen (docs/decisions.md, D171): the obstacles a
//! planned detour keeps out of.
//!
//! Returns nearer than [`LINK_M`] to each other (through any chain of them) belong to one
//! obstacle. Each group gets the circle of the algebraic least-squares fit (Kasa's: the
//! circle `x^2 + y^2 + D x + E y + F = 0` that minimizes the sum of the squared residuals of
//! its points, a linear problem in `D`, `E`, `F`), its radius grown to hold every point of the
//! group. A group of fewer than three points, on a line, or whose fit is flatter than
//! [`MAX_FIT_RADIUS_M`] (a wall's face, not a rock's) gets the smallest circle about its
//! centroid that holds it instead. The sonar sees the side of a rock that faces it, so a fit
//! to a rock's front arc places its centre behind the arc, where a centroid would not.

use crate::world::Obstacle;
use nalgebra::{Matrix3, Vector3};

/// Returns nearer than this to each other (m) belong to one obstacle: the sonar's 1 deg rays
/// put a rock's returns at most 0.5 m apart at its 30 m range, and two rocks whose faces are
/// nearer than this leave no way between them for a 0.6 m vehicle kept clear of both.
pub const LINK_M: f64 = 1.0;

/// A fitted circle wider than this (m) is taken as a flat face: the group gets the circle
/// about its centroid instead (module docs).
pub const MAX_FIT_RADIUS_M: f64 = 25.0;

/// The obstacles, one circle per group of `points` (`[north, east]`, m; module docs), in the
/// order of each group's first point.
pub fn fit_circles(points: &[[f64; 2]]) -> Vec<Obstacle> {
    groups(points)
        .iter()
        .map(|g| {
            let pts: Vec<[f64; 2]> = g.iter().map(|&i| points[i]).collect();
            let (c, r) = fit(&pts).unwrap_or_else(|| (centroid(&pts), 0.0));
            let r = pts
                .iter()
                .map(|p| (p[0] - c[0]).hypot(p[1] - c[1]))
                .fold(r, f64::max);
            Obstacle::circle(c, r)
        })
        .collect()
}

/// The indices of `points` in groups linked within [`LINK_M`], each group in index order.
fn groups(points: &[[f64; 2]]) -> Vec<Vec<usize>> {
    use std::collections::BTreeMap;
    let key = |p: &[f64; 2]| {
        (
            (p[0] / LINK_M).floor() as i64,
            (p[1] / LINK_M).floor() as i64,
        )
    };
    let mut cells: BTreeMap<(i64, i64), Vec<usize>> = BTreeMap::new();
    for (i, p) in points.iter().enumerate() {
        cells.entry(key(p)).or_default().push(i);
    }
    let mut parent: Vec<usize> = (0..points.len()).collect();
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    for (i, p) in points.iter().enumerate() {
        let (kn, ke) = key(p);
        for dn in -1..=1 {
            for de in -1..=1 {
                for &j in cells.get(&(kn + dn, ke + de)).into_iter().flatten() {
                    let q = points[j];
                    if j < i && (p[0] - q[0]).hypot(p[1] - q[1]) < LINK_M {
                        let (a, b) = (root(&mut parent, i), root(&mut parent, j));
                        parent[a.max(b)] = a.min(b);
                    }
                }
            }
        }
    }
    let mut out: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
    for i in 0..points.len() {
        let r = root(&mut parent, i);
        out.entry(r).or_default().push(i);
    }
    out.into_values().collect()
}

/// The mean of `pts`.
fn centroid(pts: &[[f64; 2]]) -> [f64; 2] {
    let n = pts.len().max(1) as f64;
    let s = pts
        .iter()
        .fold([0.0, 0.0], |a, p| [a[0] + p[0], a[1] + p[1]]);
    [s[0] / n, s[1] / n]
}

/// Kasa's fit of a circle to `pts` (module docs): its centre and radius, `None` for fewer than
/// three points, points on a line or a fit wider than [`MAX_FIT_RADIUS_M`]. Solved about the
/// centroid, so that the normal equations do not lose digits to the mission's coordinates.
fn fit(pts: &[[f64; 2]]) -> Option<([f64; 2], f64)> {
    if pts.len() < 3 {
        return None;
    }
    let c0 = centroid(pts);
    let mut a = Matrix3::<f64>::zeros();
    let mut b = Vector3::<f64>::zeros();
    for p in pts {
        let (x, y) = (p[0] - c0[0], p[1] - c0[1]);
        let row = Vector3::new(x, y, 1.0);
        a += row * row.transpose();
        b -= row * (x * x + y * y);
    }
    // Points on a line make the normal equations singular; scale the test by the spread.
    let spread = a[(0, 0)] + a[(1, 1)];
    if a.determinant().abs() <= 1e-12 * spread.powi(2) * pts.len() as f64 {
        return None;
    }
    let s = a.lu().solve(&b)?;
    let c = [-0.5 * s[0], -0.5 * s[1]];
    let r2 = c[0] * c[0] + c[1] * c[1] - s[2];
    let r = r2.max(0.0).sqrt();
    (r.is_finite() && r <= MAX_FIT_RADIUS_M).then_some(([c0[0] + c[0], c0[1] + c[1]], r))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::Shape;

    fn arc(c: [f64; 2], r: f64, from_deg: f64, to_deg: f64, n: usize) -> Vec<[f64; 2]> {
        (0..n)
            .map(|i| {
                let a = (from_deg + (to_deg - from_deg) * i as f64 / (n - 1) as f64).to_radians();
                [c[0] + r * a.cos(), c[1] + r * a.sin()]
            })
            .collect()
    }

    /// Assert that `o` is the circle about `c` of radius `r`, within `tol` (m).
    fn assert_circle(o: &Obstacle, c: [f64; 2], r: f64, tol: f64) {
        let Shape::Circle { center, radius } = o.shape else {
            panic!("a circle: {o:?}");
        };
        let off = (center[0] - c[0]).hypot(center[1] - c[1]);
        assert!(off < tol && (radius - r).abs() < tol, "{center:?} {radius}");
    }

    /// The front arc of a 4 m rock 1 km out (90 deg of it, as a sonar sees it from 30 m) gives
    /// the rock back, centre and radius within a millimetre; a second rock apart from it is a
    /// group of its own.
    #[test]
    fn a_rocks_front_arc_gives_the_rock_back() {
        let mut pts = arc([1000.0, 500.0], 4.0, 135.0, 225.0, 40);
        pts.extend(arc([1000.0, 520.0], 2.0, 150.0, 210.0, 12));
        let obs = fit_circles(&pts);
        assert_eq!(obs.len(), 2);
        assert_circle(&obs[0], [1000.0, 500.0], 4.0, 1e-3);
        assert_circle(&obs[1], [1000.0, 520.0], 2.0, 1e-3);
    }

    /// Points on a line (a wall's face) and a pair of points get the circle about their
    /// centroid that holds them; every point is inside or on each circle.
    #[test]
    fn a_flat_face_and_a_pair_get_the_circle_that_holds_them() {
        let wall: Vec<[f64; 2]> = (0..11).map(|i| [10.0, 0.5 * i as f64]).collect();
        let obs = fit_circles(&wall);
        assert_eq!(obs.len(), 1);
        assert_circle(&obs[0], [10.0, 2.5], 2.5, 1e-9);
        assert_circle(
            &fit_circles(&[[0.0, 0.0], [0.0, 0.6]])[0],
            [0.0, 0.3],
            0.3,
            1e-12,
        );
        assert!(fit_circles(&[]).is_empty());
    }

    /// A fit that does not pass through every point still holds them all: points off a
    /// circle by up to 0.2 m.
    #[test]
    fn the_fitted_circle_holds_every_point() {
        let mut pts = arc([0.0, 0.0], 3.0, 100.0, 260.0, 30);
        for (i, p) in pts.iter_mut().enumerate() {
            let f = 1.0 + if i % 2 == 0 { 0.2 } else { -0.2 } / 3.0;
            *p = [p[0] * f, p[1] * f];
        }
        let obs = fit_circles(&pts);
        assert_eq!(obs.len(), 1);
        for p in &pts {
            assert!(obs[0].signed_distance(*p) <= 1e-9, "{p:?}");
        }
        let (_, r) = obs[0].bounding_circle();
        assert!((3.0..3.3).contains(&r), "{r}");
    }
}
