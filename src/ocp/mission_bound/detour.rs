//! The polyline start routed round the obstacles ([`super`], "Obstacles"): each leg of the
//! polyline that comes within the clearance (and a margin) of an obstacle goes round it on the
//! side away from the obstacle's centre, along the tangents from the leg's ends and an arc
//! between them, the arc drawn as a polygon that circumscribes the circle so that none of its
//! edges cuts it (docs/decisions.md, D162). The SCP then keeps each node on the side its start
//! passes on, so the side is chosen here: the shorter way round each obstacle, as met.

use crate::vehicle::kinematics::wrap_pi as wrap;
use crate::world::{point_segment_distance, Obstacle};
use std::f64::consts::{PI, TAU};

/// How much farther than the clearance the start goes round an obstacle (m): the SCP pulls
/// the path in to the clearance.
const MARGIN: f64 = 0.5;

/// The largest turn between two vertices of an arc (rad): 20 deg.
const ARC_STEP: f64 = PI / 9.0;

/// Most detours nested in one leg (a detour's own legs may meet other obstacles).
const DEPTH: usize = 6;

/// The polyline `pts` routed round `obstacles` (module docs), and the index in it of each
/// vertex of `pts`.
pub(crate) fn around(
    pts: &[[f64; 2]],
    obstacles: &[Obstacle],
    clearance: f64,
) -> (Vec<[f64; 2]>, Vec<usize>) {
    let circles: Vec<([f64; 2], f64)> = obstacles
        .iter()
        .map(|o| {
            let (c, r) = o.bounding_circle();
            (c, r + clearance + MARGIN)
        })
        .collect();
    let mut out = vec![pts[0]];
    let mut index = vec![0];
    for &b in &pts[1..] {
        let a = out[out.len() - 1];
        out.extend(route(a, b, &circles, DEPTH));
        out.push(b);
        index.push(out.len() - 1);
    }
    (out, index)
}

/// The vertices between `a` and `b` that take the leg round the first circle in its way (each
/// of the detour's own legs routed again, `depth` times more at most).
fn route(a: [f64; 2], b: [f64; 2], circles: &[([f64; 2], f64)], depth: usize) -> Vec<[f64; 2]> {
    let dist = |p: [f64; 2], c: [f64; 2]| (p[0] - c[0]).hypot(p[1] - c[1]);
    let along = |c: [f64; 2]| (c[0] - a[0]) * (b[0] - a[0]) + (c[1] - a[1]) * (b[1] - a[1]);
    let first = circles
        .iter()
        .filter(|(c, r)| {
            point_segment_distance(*c, a, b) < *r && dist(a, *c) > *r && dist(b, *c) > *r
        })
        .min_by(|x, y| along(x.0).total_cmp(&along(y.0)));
    let Some(&(c, r)) = first.filter(|_| depth > 0) else {
        return Vec::new();
    };
    let arc = arc_round(a, b, c, r);
    let mut out = route(a, arc[0], circles, depth - 1);
    out.extend(arc.iter().copied());
    out.extend(route(arc[arc.len() - 1], b, circles, depth - 1));
    out
}

/// The vertices of the way from `a` to `b` round the circle `(c, r)` (both ends outside it) on
/// the side away from `c`: from the tangent point seen from `a` to that seen from `b`, at
/// radius `r / cos(step / 2)` so that each edge touches the circle and none cuts it.
fn arc_round(a: [f64; 2], b: [f64; 2], c: [f64; 2], r: f64) -> Vec<[f64; 2]> {
    let e = [b[0] - a[0], b[1] - a[1]];
    // The side away from c: the normal of a-b that points from c's side to the other.
    let mut side = [-e[1], e[0]];
    if side[0] * (c[0] - a[0]) + side[1] * (c[1] - a[1]) > 0.0 {
        side = [-side[0], -side[1]];
    }
    let theta_side = side[1].atan2(side[0]);
    // Of the two tangent points from p, the one on the far side.
    let tangent = |p: [f64; 2]| {
        let (dx, dy) = (p[0] - c[0], p[1] - c[1]);
        let alpha = (r / dx.hypot(dy)).clamp(-1.0, 1.0).acos();
        let theta = dy.atan2(dx);
        [theta + alpha, theta - alpha]
            .into_iter()
            .min_by(|x, y| {
                wrap(x - theta_side)
                    .abs()
                    .total_cmp(&wrap(y - theta_side).abs())
            })
            .expect("two tangents")
    };
    let (ta, tb) = (tangent(a), tangent(b));
    // The sweep from ta to tb that passes the far side.
    let mut sweep = wrap(tb - ta);
    let mid = wrap(theta_side - ta);
    if mid.signum() != sweep.signum() || mid.abs() > sweep.abs() {
        sweep -= sweep.signum() * TAU;
    }
    let steps = (sweep.abs() / ARC_STEP).ceil().max(1.0);
    let radius = r / (0.5 * sweep.abs() / steps).cos();
    (0..=steps as usize)
        .map(|i| {
            let t = ta + sweep * i as f64 / steps;
            [c[0] + radius * t.cos(), c[1] + radius * t.sin()]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn clear_of(pts: &[[f64; 2]], c: [f64; 2], r: f64) -> f64 {
        pts.windows(2)
            .map(|w| point_segment_distance(c, w[0], w[1]) - r)
            .fold(f64::INFINITY, f64::min)
    }

    /// A rock on the leg: the route goes round it on the side away from its centre, every edge
    /// outside the clearance and the margin, no farther out than the arc's polygon, and the
    /// waypoints keep their places.
    #[test]
    fn a_leg_through_a_rock_goes_round_it_on_the_shorter_side() {
        let pts = [[0.0, 0.0], [40.0, 0.0], [40.0, 30.0]];
        let rock = Obstacle::circle([20.0, 1.0], 4.0);
        let (route, index) = around(&pts, std::slice::from_ref(&rock), 0.3);
        assert_eq!(index.len(), 3);
        for (i, &j) in index.iter().enumerate() {
            assert_eq!(route[j], pts[i]);
        }
        let r = 4.0 + 0.3 + MARGIN;
        let gap = clear_of(&route, [20.0, 1.0], r);
        assert!((-1e-9..0.05).contains(&gap), "{gap}: {route:?}");
        // The centre is east of the leg (y = 1): the route goes west of it.
        assert!(route[1..index[1]].iter().all(|p| p[1] < 0.0), "{route:?}");
        // The second leg is clear: no vertex added to it.
        assert_eq!(index[2], index[1] + 1);
        let length = crate::world::polyline_length(route.iter().copied());
        assert!(length < 70.0 + 2.0, "{length}");
    }

    /// Two rocks one after the other on one leg: the route clears both.
    #[test]
    fn rocks_in_a_row_are_each_gone_round() {
        let pts = [[0.0, 0.0], [80.0, 0.0]];
        let rocks = [
            Obstacle::circle([25.0, -0.5], 3.0),
            Obstacle::circle([55.0, 1.5], 5.0),
        ];
        let (route, _) = around(&pts, &rocks, 0.3);
        for (c, r) in [([25.0, -0.5], 3.0), ([55.0, 1.5], 5.0)] {
            let gap = clear_of(&route, c, r + 0.3 + MARGIN);
            assert!(gap > -1e-9, "{gap}: {route:?}");
        }
    }
}
