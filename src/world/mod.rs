//! The world around the vehicle: obstacles (Sec 5.5) and the forward-looking sonar that sees
//! them ([`sonar`]).
//!
//! Obstacles are shapes in the horizontal plane, circles or simple polygons, optionally limited
//! to a depth range `[z_top, z_bottom]` (NED, positive down); without one an obstacle fills the
//! whole water column. At a depth `z` an obstacle *exists* only if `z_top <= z <= z_bottom`:
//! outside that range the sonar does not see it and the vehicle cannot collide with it.
//!
//! Everything here is pure geometry on `[x, y]` points (x north, y east): ray casting
//! ([`ray_circle`], [`ray_segment`]), signed distances ([`Obstacle::signed_distance`]) and
//! point-in-polygon tests. No allocation after construction.

pub mod field;
pub mod sonar;

use serde::Serialize;

/// Radius of the circle that stands for the vehicle in collision detection (m): half the hull
/// length of 0.6 m ([`crate::vehicle::limits::VEHICLE_LENGTH`]), so the circle holds the whole
/// hull at any heading.
pub const VEHICLE_RADIUS: f64 = 0.5 * crate::vehicle::limits::VEHICLE_LENGTH;

/// A shape in the horizontal plane.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "shape", rename_all = "lowercase")]
pub enum Shape {
    /// A circle.
    Circle {
        /// Centre `[x, y]` (m).
        center: [f64; 2],
        /// Radius (m), `> 0`.
        radius: f64,
    },
    /// A simple polygon (no self-intersections), vertices in either winding order.
    Polygon {
        /// Vertices `[x, y]` (m), at least three; the last connects back to the first.
        vertices: Vec<[f64; 2]>,
    },
}

/// An obstacle: a [`Shape`] with an optional depth range.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Obstacle {
    /// The horizontal shape.
    pub shape: Shape,
    /// `[z_top, z_bottom]` (m, NED), `z_top < z_bottom`; `None` for the whole water column.
    pub depth: Option<[f64; 2]>,
}

impl Obstacle {
    /// A circular obstacle through the whole water column.
    pub fn circle(center: [f64; 2], radius: f64) -> Self {
        Self {
            shape: Shape::Circle { center, radius },
            depth: None,
        }
    }

    /// A polygonal obstacle through the whole water column.
    pub fn polygon(vertices: Vec<[f64; 2]>) -> Self {
        Self {
            shape: Shape::Polygon { vertices },
            depth: None,
        }
    }

    /// `true` if the obstacle exists at depth `z` (m).
    pub fn at_depth(&self, z: f64) -> bool {
        self.depth
            .is_none_or(|[top, bottom]| z >= top && z <= bottom)
    }

    /// `true` if the point `p` is inside (or on) the shape.
    pub fn contains(&self, p: [f64; 2]) -> bool {
        self.signed_distance(p) <= 0.0
    }

    /// Signed distance from `p` to the shape's boundary (m): positive outside, negative inside.
    pub fn signed_distance(&self, p: [f64; 2]) -> f64 {
        match &self.shape {
            Shape::Circle { center, radius } => (p[0] - center[0]).hypot(p[1] - center[1]) - radius,
            Shape::Polygon { vertices } => {
                let n = vertices.len();
                let mut d = f64::INFINITY;
                for i in 0..n {
                    d = d.min(point_segment_distance(
                        p,
                        vertices[i],
                        vertices[(i + 1) % n],
                    ));
                }
                if point_in_polygon(p, vertices) {
                    -d
                } else {
                    d
                }
            }
        }
    }

    /// The point of the shape's boundary nearest to `p`.
    pub fn nearest_boundary_point(&self, p: [f64; 2]) -> [f64; 2] {
        match &self.shape {
            Shape::Circle { center, radius } => {
                let (dx, dy) = (p[0] - center[0], p[1] - center[1]);
                let d = dx.hypot(dy);
                let (ux, uy) = if d > 1e-12 {
                    (dx / d, dy / d)
                } else {
                    (1.0, 0.0)
                };
                [center[0] + radius * ux, center[1] + radius * uy]
            }
            Shape::Polygon { vertices } => {
                let n = vertices.len();
                (0..n)
                    .map(|i| closest_point_on_segment(p, vertices[i], vertices[(i + 1) % n]))
                    .min_by(|a, b| {
                        let da = (a[0] - p[0]).hypot(a[1] - p[1]);
                        da.total_cmp(&(b[0] - p[0]).hypot(b[1] - p[1]))
                    })
                    .unwrap_or(p)
            }
        }
    }

    /// A half-plane `n . x >= b` (`n` a unit vector) of points at least `clearance` from the
    /// shape, touching that offset boundary at the point nearest to `p`: the convex
    /// restriction of "stay `clearance` clear of the obstacle" about `p` that a convex
    /// optimizer keeps (the mission bound, [`crate::ocp::mission_bound`]). For a circle, or a
    /// convex polygon, every point of the half-plane is clear of the shape by `clearance` or
    /// more; for a non-convex polygon only near `p`. `n` points from the nearest boundary
    /// point towards `p` if `p` is outside, away from `p` if it is inside.
    pub fn keep_out_half_plane(&self, p: [f64; 2], clearance: f64) -> ([f64; 2], f64) {
        let q = self.nearest_boundary_point(p);
        let (dx, dy) = (p[0] - q[0], p[1] - q[1]);
        let d = dx.hypot(dy);
        let inside = self.contains(p);
        let n = if d > 1e-12 {
            let s = if inside { -1.0 } else { 1.0 };
            [s * dx / d, s * dy / d]
        } else {
            // On the boundary: the outward normal, from the bounding circle's centre.
            let (c, _) = self.bounding_circle();
            let (ex, ey) = (q[0] - c[0], q[1] - c[1]);
            let e = ex.hypot(ey).max(1e-12);
            [ex / e, ey / e]
        };
        (n, n[0] * q[0] + n[1] * q[1] + clearance)
    }

    /// Distance along the ray from `origin` in the unit direction `dir` to the first point of
    /// the shape, if it is hit within `max_range`; 0 if `origin` is inside.
    pub fn ray_cast(&self, origin: [f64; 2], dir: [f64; 2], max_range: f64) -> Option<f64> {
        let t = match &self.shape {
            Shape::Circle { center, radius } => ray_circle(origin, dir, *center, *radius),
            Shape::Polygon { vertices } => {
                if point_in_polygon(origin, vertices) {
                    Some(0.0)
                } else {
                    let n = vertices.len();
                    (0..n)
                        .filter_map(|i| {
                            ray_segment(origin, dir, vertices[i], vertices[(i + 1) % n])
                        })
                        .min_by(f64::total_cmp)
                }
            }
        }?;
        (t <= max_range).then_some(t)
    }

    /// An axis-aligned bounding circle `(centre, radius)` of the shape, for quick rejection.
    pub fn bounding_circle(&self) -> ([f64; 2], f64) {
        match &self.shape {
            Shape::Circle { center, radius } => (*center, *radius),
            Shape::Polygon { vertices } => {
                let n = vertices.len().max(1) as f64;
                let c = vertices
                    .iter()
                    .fold([0.0, 0.0], |a, v| [a[0] + v[0] / n, a[1] + v[1] / n]);
                let r = vertices
                    .iter()
                    .map(|v| (v[0] - c[0]).hypot(v[1] - c[1]))
                    .fold(0.0, f64::max);
                (c, r)
            }
        }
    }
}

/// Ray-circle intersection: the smallest `t >= 0` with `|origin + t dir - center| = radius`
/// (`dir` a unit vector); `Some(0)` if `origin` is inside the circle, `None` if the ray misses.
pub fn ray_circle(origin: [f64; 2], dir: [f64; 2], center: [f64; 2], radius: f64) -> Option<f64> {
    let (ox, oy) = (origin[0] - center[0], origin[1] - center[1]);
    let c = ox * ox + oy * oy - radius * radius;
    if c <= 0.0 {
        return Some(0.0);
    }
    let b = ox * dir[0] + oy * dir[1];
    if b >= 0.0 {
        return None; // outside and pointing away
    }
    let disc = b * b - c;
    if disc < 0.0 {
        return None;
    }
    Some(-b - disc.sqrt())
}

/// Ray-segment intersection: the `t >= 0` at which the ray `origin + t dir` (`dir` a unit
/// vector) crosses the segment `a-b` (end points included), `None` if it does not. A ray
/// running along a collinear segment hits its nearer end.
pub fn ray_segment(origin: [f64; 2], dir: [f64; 2], a: [f64; 2], b: [f64; 2]) -> Option<f64> {
    let e = [b[0] - a[0], b[1] - a[1]];
    let w = [a[0] - origin[0], a[1] - origin[1]];
    let cross = |p: [f64; 2], q: [f64; 2]| p[0] * q[1] - p[1] * q[0];
    let den = cross(dir, e);
    let scale = e[0].hypot(e[1]).max(1e-300);
    if den.abs() <= 1e-12 * scale {
        // Parallel: a hit only if collinear; then the nearer end point ahead.
        if cross(w, dir).abs() > 1e-9 * scale.max(1.0) {
            return None;
        }
        let ta = w[0] * dir[0] + w[1] * dir[1];
        let tb = ta + e[0] * dir[0] + e[1] * dir[1];
        let (lo, hi) = (ta.min(tb), ta.max(tb));
        return if hi < 0.0 { None } else { Some(lo.max(0.0)) };
    }
    let t = cross(w, e) / den;
    let s = cross(w, dir) / den;
    (t >= 0.0 && (-1e-12..=1.0 + 1e-12).contains(&s)).then_some(t)
}

/// The point of the segment `a-b` nearest to `p`.
pub fn closest_point_on_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    let e = [b[0] - a[0], b[1] - a[1]];
    let l2 = e[0] * e[0] + e[1] * e[1];
    let s = if l2 > 0.0 {
        (((p[0] - a[0]) * e[0] + (p[1] - a[1]) * e[1]) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    [a[0] + s * e[0], a[1] + s * e[1]]
}

/// Length (m) of the polyline through `points`, in the horizontal plane: the sum of its edges.
///
/// ```
/// use rov_oc::world::polyline_length;
/// assert_eq!(polyline_length([[0.0, 0.0], [3.0, 4.0], [3.0, 0.0]]), 9.0);
/// assert_eq!(polyline_length([[1.0, 2.0]]), 0.0);
/// ```
pub fn polyline_length(points: impl IntoIterator<Item = [f64; 2]>) -> f64 {
    let mut points = points.into_iter();
    let Some(mut prev) = points.next() else {
        return 0.0;
    };
    points
        .map(|q| {
            let l = (q[0] - prev[0]).hypot(q[1] - prev[1]);
            prev = q;
            l
        })
        .sum()
}

/// Distance from `p` to the segment `a-b`.
pub fn point_segment_distance(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let q = closest_point_on_segment(p, a, b);
    (p[0] - q[0]).hypot(p[1] - q[1])
}

/// Even-odd point-in-polygon test (points on the boundary may go either way; the signed
/// distance is then 0 either way).
pub fn point_in_polygon(p: [f64; 2], v: &[[f64; 2]]) -> bool {
    let n = v.len();
    let mut inside = false;
    let mut j = n.wrapping_sub(1);
    for i in 0..n {
        let (a, b) = (v[i], v[j]);
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1]);
            if p[0] < x {
                inside = !inside;
            }
        }
        j = i;
    }
    inside
}

/// Twice the signed area of a polygon (positive counter-clockwise in `x-y` coordinates).
pub fn polygon_area2(v: &[[f64; 2]]) -> f64 {
    let n = v.len();
    (0..n)
        .map(|i| {
            let (a, b) = (v[i], v[(i + 1) % n]);
            a[0] * b[1] - a[1] * b[0]
        })
        .sum()
}

/// `true` if two edges of the polygon that are not neighbours intersect (or touch).
pub fn polygon_self_intersects(v: &[[f64; 2]]) -> bool {
    let n = v.len();
    let orient = |a: [f64; 2], b: [f64; 2], c: [f64; 2]| {
        (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    };
    let on = |a: [f64; 2], b: [f64; 2], c: [f64; 2]| {
        c[0] >= a[0].min(b[0])
            && c[0] <= a[0].max(b[0])
            && c[1] >= a[1].min(b[1])
            && c[1] <= a[1].max(b[1])
    };
    let cross = |p1: [f64; 2], p2: [f64; 2], p3: [f64; 2], p4: [f64; 2]| {
        let (d1, d2) = (orient(p3, p4, p1), orient(p3, p4, p2));
        let (d3, d4) = (orient(p1, p2, p3), orient(p1, p2, p4));
        if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
            && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
        {
            return true;
        }
        (d1 == 0.0 && on(p3, p4, p1))
            || (d2 == 0.0 && on(p3, p4, p2))
            || (d3 == 0.0 && on(p1, p2, p3))
            || (d4 == 0.0 && on(p1, p2, p4))
    };
    for i in 0..n {
        for j in i + 1..n {
            // Skip neighbours (they share a vertex).
            if j == i + 1 || (i == 0 && j == n - 1) {
                continue;
            }
            if cross(v[i], v[(i + 1) % n], v[j], v[(j + 1) % n]) {
                return true;
            }
        }
    }
    false
}

/// Collision and clearance bookkeeping over a run (against the true state).
///
/// The clearance at an instant is the smallest signed distance from the vehicle's centre to
/// an obstacle existing at the vehicle's depth, minus [`VEHICLE_RADIUS`]; a clearance `<= 0`
/// is a collision.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Clearance {
    /// Minimum clearance over the run (m); `None` if no obstacle ever existed at the vehicle's
    /// depth.
    pub min_clearance: Option<f64>,
    /// Time of the minimum clearance (s).
    pub min_clearance_t: Option<f64>,
    /// `true` if the clearance ever dropped to 0 or below.
    pub collided: bool,
    /// Time of the first collision (s).
    pub first_collision_t: Option<f64>,
    /// Index of the obstacle of the first collision.
    pub first_collision_obstacle: Option<usize>,
}

impl Clearance {
    /// The clearance of position `p = [x, y, z]` from `obstacles`: `(clearance, obstacle)` of
    /// the nearest obstacle existing at depth `z`, `None` if there is none.
    pub fn of(obstacles: &[Obstacle], p: [f64; 3]) -> Option<(f64, usize)> {
        obstacles
            .iter()
            .enumerate()
            .filter(|(_, o)| o.at_depth(p[2]))
            .map(|(i, o)| (o.signed_distance([p[0], p[1]]) - VEHICLE_RADIUS, i))
            .min_by(|a, b| a.0.total_cmp(&b.0))
    }

    /// Account for position `p` at time `t`; returns `true` if it is a collision.
    pub fn observe(&mut self, obstacles: &[Obstacle], t: f64, p: [f64; 3]) -> bool {
        let Some((c, i)) = Self::of(obstacles, p) else {
            return false;
        };
        if self.min_clearance.is_none_or(|m| c < m) {
            self.min_clearance = Some(c);
            self.min_clearance_t = Some(t);
        }
        if c <= 0.0 {
            if !self.collided {
                self.collided = true;
                self.first_collision_t = Some(t);
                self.first_collision_obstacle = Some(i);
            }
            return true;
        }
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SQ: [[f64; 2]; 4] = [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]];

    /// The keep-out half-plane holds no point nearer than the clearance to a circle or a
    /// convex polygon, and touches that offset boundary where it is nearest to the point it
    /// was taken at, outside the shape or inside it.
    #[test]
    fn keep_out_half_planes_clear_convex_shapes() {
        let shapes = [
            Obstacle::circle([5.0, -2.0], 3.0),
            Obstacle::polygon(SQ.to_vec()),
        ];
        let clearance = 0.3;
        for o in &shapes {
            for p in [
                [12.0, 1.0],
                [-4.0, -7.0],
                [1.5, 1.2],
                [5.2, -2.4],
                [1.0, 3.1],
            ] {
                let (n, b) = o.keep_out_half_plane(p, clearance);
                assert!((n[0].hypot(n[1]) - 1.0).abs() < 1e-12);
                // The half-plane's nearest point to the shape is at `clearance` from it.
                let q = o.nearest_boundary_point(p);
                let touch = [q[0] + clearance * n[0], q[1] + clearance * n[1]];
                assert!((n[0] * touch[0] + n[1] * touch[1] - b).abs() < 1e-9);
                assert!(
                    (o.signed_distance(touch) - clearance).abs() < 1e-9,
                    "{o:?} {p:?}"
                );
                // Sample the half-plane's edge and beyond: all clear of the shape.
                for s in -40..=40 {
                    for out in [0.0, 0.5, 3.0] {
                        let t = 0.5 * s as f64;
                        let x = [
                            touch[0] - t * n[1] + out * n[0],
                            touch[1] + t * n[0] + out * n[1],
                        ];
                        assert!(
                            o.signed_distance(x) >= clearance - 1e-9,
                            "{o:?} {p:?} {x:?}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn ray_circle_hits_misses_and_starts_inside() {
        // From the origin along +x to a unit circle at (5, 0): hit at 4.
        assert!((ray_circle([0.0, 0.0], [1.0, 0.0], [5.0, 0.0], 1.0).unwrap() - 4.0).abs() < 1e-12);
        // Tangent at y = 1: hit at 5 (double root).
        let t = ray_circle([0.0, 1.0], [1.0, 0.0], [5.0, 0.0], 1.0).unwrap();
        assert!((t - 5.0).abs() < 1e-6, "{t}");
        // Just outside the tangent: miss.
        assert!(ray_circle([0.0, 1.001], [1.0, 0.0], [5.0, 0.0], 1.0).is_none());
        // Pointing away: miss.
        assert!(ray_circle([0.0, 0.0], [-1.0, 0.0], [5.0, 0.0], 1.0).is_none());
        // Inside: 0.
        assert_eq!(
            ray_circle([5.2, 0.0], [1.0, 0.0], [5.0, 0.0], 1.0),
            Some(0.0)
        );
        // Diagonal: circle at (3, 3) radius 1 from the origin at 45 deg: sqrt(18) - 1.
        let d = std::f64::consts::FRAC_1_SQRT_2;
        let t = ray_circle([0.0, 0.0], [d, d], [3.0, 3.0], 1.0).unwrap();
        assert!((t - (18f64.sqrt() - 1.0)).abs() < 1e-12);
    }

    #[test]
    fn ray_segment_hits_misses_ends_and_collinear() {
        let (a, b) = ([3.0, -1.0], [3.0, 1.0]);
        assert!((ray_segment([0.0, 0.0], [1.0, 0.0], a, b).unwrap() - 3.0).abs() < 1e-12);
        // Through the end point.
        assert!((ray_segment([0.0, 1.0], [1.0, 0.0], a, b).unwrap() - 3.0).abs() < 1e-12);
        // Past the end: miss.
        assert!(ray_segment([0.0, 1.1], [1.0, 0.0], a, b).is_none());
        // Behind: miss.
        assert!(ray_segment([4.0, 0.0], [1.0, 0.0], a, b).is_none());
        // Parallel, not collinear: miss.
        assert!(ray_segment([0.0, 0.0], [0.0, 1.0], a, b).is_none());
        // Collinear ahead: the nearer end.
        let t = ray_segment([3.0, -5.0], [0.0, 1.0], a, b).unwrap();
        assert!((t - 4.0).abs() < 1e-12);
        // Collinear, origin on the segment: 0.
        assert_eq!(ray_segment([3.0, 0.0], [0.0, 1.0], a, b), Some(0.0));
    }

    #[test]
    fn polygon_ray_cast_distance_and_containment() {
        let o = Obstacle::polygon(SQ.to_vec());
        // From (-3, 1) along +x: hits the x = 0 edge at 3.
        assert!((o.ray_cast([-3.0, 1.0], [1.0, 0.0], 30.0).unwrap() - 3.0).abs() < 1e-12);
        assert!(
            o.ray_cast([-3.0, 1.0], [1.0, 0.0], 2.0).is_none(),
            "beyond range"
        );
        assert!(o.ray_cast([-3.0, 3.0], [1.0, 0.0], 30.0).is_none());
        assert_eq!(o.ray_cast([1.0, 1.0], [1.0, 0.0], 30.0), Some(0.0));
        assert!(o.contains([1.0, 1.0]) && !o.contains([3.0, 1.0]));
        assert!((o.signed_distance([1.0, 1.0]) + 1.0).abs() < 1e-12);
        assert!((o.signed_distance([5.0, 1.0]) - 3.0).abs() < 1e-12);
        assert!(
            (o.signed_distance([5.0, 6.0]) - 5.0).abs() < 1e-12,
            "corner"
        );
        assert!((polygon_area2(&SQ) - 8.0).abs() < 1e-12);
        assert!(!polygon_self_intersects(&SQ));
        let bow = [[0.0, 0.0], [2.0, 2.0], [2.0, 0.0], [0.0, 2.0]];
        assert!(polygon_self_intersects(&bow));
    }

    #[test]
    fn depth_range_and_clearance() {
        let mut o = Obstacle::circle([10.0, 0.0], 2.0);
        o.depth = Some([4.0, 8.0]);
        assert!(o.at_depth(4.0) && o.at_depth(8.0) && !o.at_depth(3.9));
        let obs = [o];
        assert!(Clearance::of(&obs, [0.0, 0.0, 2.0]).is_none());
        let (c, i) = Clearance::of(&obs, [5.0, 0.0, 5.0]).unwrap();
        assert!((c - (3.0 - VEHICLE_RADIUS)).abs() < 1e-12 && i == 0);
        let mut cl = Clearance::default();
        assert!(!cl.observe(&obs, 0.0, [5.0, 0.0, 5.0]));
        assert!(cl.observe(&obs, 1.0, [7.8, 0.0, 5.0]));
        assert!(cl.observe(&obs, 2.0, [8.0, 0.0, 5.0]));
        assert!(cl.collided && cl.first_collision_t == Some(1.0));
        assert!((cl.min_clearance.unwrap() - (-0.3)).abs() < 1e-12);
    }
}
