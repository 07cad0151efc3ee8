//! The obstacles the sonar has seen, charted from its returns (docs/decisions.md, D171): what a
//! planned detour keeps out of.
//!
//! Returns nearer than [`LINK_M`] to each other (through any chain of them) belong to one
//! obstacle. Each group is charted as a circle or as a convex polygon:
//!
//! * a **circle** where the returns lie on one: the algebraic least-squares fit (Kasa's: the
//!   circle `x^2 + y^2 + D x + E y + F = 0` that minimizes the sum of the squared residuals of
//!   its points, a linear problem in `D`, `E`, `F`) of at least [`MIN_ROUND_POINTS`] returns,
//!   every one within [`ROUND_TOL_M`] of it, its radius grown to hold them all. The sonar sees the side of a rock that faces it, so a
//!   fit to a rock's front arc places its centre behind the arc, and charts the whole rock from
//!   its first few returns;
//! * else the **convex hull** of the returns (a reef's faces, rocks that touch, returns that a
//!   drifting position estimate has scattered), [`HULL_THICKNESS_M`] thick where they lie on a
//!   line (a flat face seen square on). What lies behind the faces seen is charted when the
//!   sonar sees it, before the vehicle gets there (the fan looks ahead); a circle that held every
//!   return of a face would stand far out beside it and send a detour round empty water.

use crate::world::Obstacle;
use nalgebra::{Matrix3, Vector3};

/// Returns nearer than this to each other (m) belong to one obstacle: the sonar's 1 deg rays
/// put a rock's returns at most 0.5 m apart at its 30 m range, and two rocks whose faces are
/// nearer than this leave no way between them for a 0.6 m vehicle kept clear of both.
pub const LINK_M: f64 = 1.0;

/// A fitted circle wider than this (m) is taken as a flat face, not a rock (module docs).
pub const MAX_FIT_RADIUS_M: f64 = 25.0;

/// The returns of a group charted as a circle lie within this (m) of it (module docs): the
/// sonar's returns of a round rock lie on it to rounding; a polygon's faces miss any circle by
/// decimetres.
pub const ROUND_TOL_M: f64 = 0.05;

/// Fewest returns charted as a circle (module docs): any three points lie on a circle.
pub const MIN_ROUND_POINTS: usize = 6;

/// The thickness (m) of the polygon charted for returns on a line (module docs).
pub const HULL_THICKNESS_M: f64 = 0.2;

/// The obstacles, one per group of `points` (`[north, east]`, m; module docs), in the order of
/// each group's first point.
pub fn fit_circles(points: &[[f64; 2]]) -> Vec<Obstacle> {
    groups(points)
        .iter()
        .map(|g| {
            let pts: Vec<[f64; 2]> = g.iter().map(|&i| points[i]).collect();
            let few = pts.len() < MIN_ROUND_POINTS;
            let round = fit(&pts).filter(|(c, r)| {
                !few && pts
                    .iter()
                    .all(|p| ((p[0] - c[0]).hypot(p[1] - c[1]) - r).abs() <= ROUND_TOL_M)
            });
            match round {
                Some((c, r)) => {
                    let r = pts
                        .iter()
                        .map(|p| (p[0] - c[0]).hypot(p[1] - c[1]))
                        .fold(r, f64::max);
                    Obstacle::circle(c, r)
                }
                None => Obstacle::polygon(hull(&pts)),
            }
        })
        .collect()
}

/// The convex hull of `pts` (at least one), counter-clockwise (Andrew's monotone chain); where
/// it has no area (one point, points on a line) the rectangle [`HULL_THICKNESS_M`] thick about
/// the segment between its ends (module docs).
fn hull(pts: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut p = pts.to_vec();
    p.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    p.dedup();
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let mut h: Vec<[f64; 2]> = Vec::with_capacity(2 * p.len());
    for pass in 0..2 {
        let start = h.len();
        let ordered: Box<dyn Iterator<Item = &[f64; 2]>> = if pass == 0 {
            Box::new(p.iter())
        } else {
            Box::new(p.iter().rev())
        };
        for &q in ordered {
            while h.len() >= start + 2 && cross(h[h.len() - 2], h[h.len() - 1], q) <= 1e-12 {
                h.pop();
            }
            h.push(q);
        }
        h.pop();
    }
    let area = crate::world::polygon_area2(&h).abs();
    if h.len() >= 3 && area > 1e-6 {
        return h;
    }
    // No area: the segment between the extreme points, thickened.
    let (a, b) = (p[0], p[p.len() - 1]);
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let l = dx.hypot(dy);
    let (ux, uy) = if l > 1e-9 {
        (dx / l, dy / l)
    } else {
        (1.0, 0.0)
    };
    let w = 0.5 * HULL_THICKNESS_M;
    let (nx, ny) = (-uy * w, ux * w);
    let (a, b) = (
        [a[0] - ux * w, a[1] - uy * w],
        [b[0] + ux * w, b[1] + uy * w],
    );
    vec![
        [a[0] - nx, a[1] - ny],
        [b[0] - nx, b[1] - ny],
        [b[0] + nx, b[1] + ny],
        [a[0] + nx, a[1] + ny],
    ]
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

    /// Returns of two faces of a reef (a pentagon's, as a sonar sees them from the south) are
    /// charted as their hull: every return inside or on it, and the water 3 m beside the faces
    /// clear of it (a circle that held them would reach it).
    #[test]
    fn a_reefs_faces_are_charted_as_their_hull() {
        let face = |a: [f64; 2], b: [f64; 2], n: usize| -> Vec<[f64; 2]> {
            (0..=n)
                .map(|i| {
                    let f = i as f64 / n as f64;
                    [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])]
                })
                .collect()
        };
        let mut pts = face([60.0, 18.0], [62.0, 6.0], 30);
        pts.extend(face([62.0, 6.0], [72.0, 8.0], 30));
        let obs = fit_circles(&pts);
        assert_eq!(obs.len(), 1);
        assert!(
            matches!(obs[0].shape, Shape::Polygon { .. }),
            "{:?}",
            obs[0]
        );
        for p in &pts {
            assert!(obs[0].signed_distance(*p) <= 1e-9, "{p:?}");
        }
        // 3 m out from the middle of each face.
        for p in [[58.0, 11.8], [66.4, 4.0]] {
            let d = obs[0].signed_distance(p);
            assert!(d > 2.5, "{p:?}: {d}");
        }
    }

    /// Returns on a line (a wall's face seen square on) and a single return are charted as a
    /// rectangle `HULL_THICKNESS_M` thick about them.
    #[test]
    fn a_flat_face_and_a_single_return_get_a_thin_rectangle() {
        let wall: Vec<[f64; 2]> = (0..11).map(|i| [10.0, 0.5 * i as f64]).collect();
        let obs = fit_circles(&wall);
        assert_eq!(obs.len(), 1);
        for p in &wall {
            assert!(obs[0].signed_distance(*p) < 0.0, "{p:?}");
        }
        let half = 0.5 * HULL_THICKNESS_M;
        for (p, d) in [([10.5, 2.5], 0.5 - half), ([10.0, 6.0], 1.0 - half)] {
            let got = obs[0].signed_distance(p);
            assert!((got - d).abs() < 1e-9, "{p:?}: {got} against {d}");
        }
        let one = fit_circles(&[[3.0, 4.0]]);
        assert!((one[0].signed_distance([3.0, 5.0]) - (1.0 - half)).abs() < 1e-9);
        assert!(fit_circles(&[]).is_empty());
    }

    /// Returns off a circle by 0.2 m (a position estimate that drifted between scans) are
    /// charted as their hull, which holds every one of them.
    #[test]
    fn scattered_returns_are_charted_as_a_hull_that_holds_them() {
        let mut pts = arc([0.0, 0.0], 3.0, 100.0, 260.0, 30);
        for (i, p) in pts.iter_mut().enumerate() {
            let f = 1.0 + if i % 2 == 0 { 0.2 } else { -0.2 } / 3.0;
            *p = [p[0] * f, p[1] * f];
        }
        let obs = fit_circles(&pts);
        assert_eq!(obs.len(), 1);
        assert!(matches!(obs[0].shape, Shape::Polygon { .. }));
        for p in &pts {
            assert!(obs[0].signed_distance(*p) <= 1e-9, "{p:?}");
        }
    }
}
