//! Path geometry and the line-of-sight path-following laws: LOS with a lookahead distance,
//! integral LOS (ILOS) and adaptive LOS (ALOS).
//!
//! ## Geometry
//!
//! A [`Segment`] is a straight line or a circular arc in the horizontal plane (NED, x north,
//! y east). [`Segment::track`] projects a position on it: the along-track distance `s` from
//! the segment's start, the signed cross-track error `e` (positive to the right of the
//! direction of travel, Fossen's `y_e`) and the path-tangential angle `pi_p` there (Fossen,
//! Handbook of Marine Craft Hydrodynamics and Motion Control, 2nd ed., Sec 12.4).
//!
//! ## The laws ([`CrossTrackLaw`])
//!
//! Each gives the angle by which the course is turned towards the path, so that the commanded
//! direction is `pi_p - correction`:
//!
//! * **LOS** with lookahead `Delta` (Fossen Eq 12.84-12.85): `correction = atan(e / Delta)`.
//!   Under a current the vehicle crabs and the cross-track error settles at the offset that
//!   turns it by the crab angle, `e = Delta tan(beta)`.
//! * **ILOS** (Borhaug, Pavlov and Pettersen 2008, "Integral LOS control for path following of
//!   underactuated marine surface vessels in the presence of constant ocean currents"; Fossen
//!   Eq 12.108-12.110): `correction = atan((e + kappa y_int) / Delta)` with
//!   `y_int' = Delta e / ((e + kappa y_int)^2 + Delta^2)`. The integral grows until it holds the
//!   crab angle, and `e -> 0`; the denominator slows the integration while far from the path,
//!   which limits windup.
//! * **ALOS** (Fossen 2023, "An adaptive line-of-sight (ALOS) guidance law for path following of
//!   aircraft and marine craft", IEEE TCST; Handbook Eq 12.111-12.112): `correction =
//!   atan(e / Delta) + beta_hat` with `beta_hat' = gamma Delta e / sqrt(Delta^2 + e^2)`: the crab
//!   angle is estimated directly.
//!
//! The integral and adaptive states persist from leg to leg, as in Fossen's reference
//! implementations: the current is the same, and on legs in similar directions so is the crab
//! angle. They are integrated by forward Euler at the control step and clamped to a crab angle
//! of `MAX_CRAB`.
//!
//! The same laws steer in the vertical plane of a leg ([`VerticalLaw`]): with `e` the signed
//! distance from the leg in the `(along, z)` plane, the direction of the velocity in that plane
//! is turned towards the leg, and Algorithm 1's scaling gives the surge and heave speeds.

use crate::vehicle::kinematics::wrap_pi;
use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// Largest crab angle the integral and adaptive states may hold (rad): 60 deg, far beyond the
/// `asin(0.3 / 0.4) = 49 deg` of the strongest current against the slowest cruise the random
/// missions fly.
pub const MAX_CRAB: f64 = PI / 3.0;

/// A position projected on a segment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackPoint {
    /// Along-track distance from the segment's start (m); negative before it, above
    /// [`Segment::length`] past it.
    pub along: f64,
    /// Cross-track error (m), positive to the right of the direction of travel.
    pub cross: f64,
    /// Path-tangential angle at the projection (rad, NED, like a heading).
    pub course: f64,
}

/// A straight line or a circular arc in the horizontal plane.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Segment {
    /// From `a` to `b`.
    Line {
        /// Start `[x, y]` (m).
        a: [f64; 2],
        /// End `[x, y]` (m).
        b: [f64; 2],
    },
    /// Around `center` with `radius`, from the polar angle `start` (rad, measured like a
    /// heading: `atan2(y - y_c, x - x_c)`) through the signed angle `sweep`: positive turns to
    /// starboard (clockwise seen from above, positive yaw rate), negative to port.
    Arc {
        /// Centre `[x, y]` (m).
        center: [f64; 2],
        /// Radius (m), `> 0`.
        radius: f64,
        /// Polar angle of the start point (rad).
        start: f64,
        /// Signed swept angle (rad).
        sweep: f64,
    },
}

impl Segment {
    /// Length along the path (m).
    pub fn length(&self) -> f64 {
        match *self {
            Segment::Line { a, b } => (b[0] - a[0]).hypot(b[1] - a[1]),
            Segment::Arc { radius, sweep, .. } => radius * sweep.abs(),
        }
    }

    /// The end point `[x, y]`.
    pub fn end(&self) -> [f64; 2] {
        match *self {
            Segment::Line { b, .. } => b,
            Segment::Arc {
                center,
                radius,
                start,
                sweep,
            } => {
                let th = start + sweep;
                [center[0] + radius * th.cos(), center[1] + radius * th.sin()]
            }
        }
    }

    /// Project `p = [x, y]` on the segment (module docs). A degenerate line (a point) gives
    /// the course from `a` to `p` and no cross-track error.
    pub fn track(&self, p: [f64; 2]) -> TrackPoint {
        match *self {
            Segment::Line { a, b } => line_track(a, b, p),
            Segment::Arc {
                center,
                radius,
                start,
                sweep,
            } => {
                let (dx, dy) = (p[0] - center[0], p[1] - center[1]);
                let th = dy.atan2(dx);
                let dir = if sweep >= 0.0 { 1.0 } else { -1.0 };
                // Angle travelled from the start, measured around the arc's middle so that a
                // point before the start reads negative and one past the end above the sweep.
                let mid = start + 0.5 * sweep;
                let travelled = dir * wrap_pi(th - mid) + 0.5 * sweep.abs();
                let r = dx.hypot(dy);
                TrackPoint {
                    along: radius * travelled,
                    // Starboard turn: the centre is to the right, so inside is positive.
                    cross: dir * (radius - r),
                    course: wrap_pi(th + dir * FRAC_PI_2),
                }
            }
        }
    }
}

/// [`Segment::track`] for the line from `a` to `b`.
fn line_track(a: [f64; 2], b: [f64; 2], p: [f64; 2]) -> TrackPoint {
    let (lx, ly) = (b[0] - a[0], b[1] - a[1]);
    let (px, py) = (p[0] - a[0], p[1] - a[1]);
    let len = lx.hypot(ly);
    if len < 1e-9 {
        return TrackPoint {
            along: 0.0,
            cross: 0.0,
            course: py.atan2(px),
        };
    }
    let course = ly.atan2(lx);
    let (s, c) = course.sin_cos();
    TrackPoint {
        along: c * px + s * py,
        cross: -s * px + c * py,
        course,
    }
}

/// Which law steers onto the path (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "law", rename_all = "lowercase")]
pub enum LawKind {
    /// LOS with a lookahead distance, no crab compensation.
    Los,
    /// Integral LOS with integral gain `kappa` (dimensionless, `kappa > 0`).
    Ilos {
        /// Integral gain `kappa`.
        kappa: f64,
    },
    /// Adaptive LOS with adaptation gain `gamma` (1/(m s)).
    Alos {
        /// Adaptation gain `gamma`.
        gamma: f64,
    },
}

/// A cross-track law with its state (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CrossTrackLaw {
    /// The law.
    pub kind: LawKind,
    /// Lookahead distance `Delta` (m), `> 0`.
    pub lookahead: f64,
    /// ILOS integral state `y_int` (m).
    y_int: f64,
    /// ALOS crab-angle estimate `beta_hat` (rad).
    beta_hat: f64,
}

impl CrossTrackLaw {
    /// A law with lookahead `lookahead` (m) and zero state.
    pub fn new(kind: LawKind, lookahead: f64) -> Self {
        Self {
            kind,
            lookahead,
            y_int: 0.0,
            beta_hat: 0.0,
        }
    }

    /// The crab angle the state holds now (rad): `atan(kappa y_int / Delta)` for ILOS,
    /// `beta_hat` for ALOS, 0 for LOS.
    pub fn crab(&self) -> f64 {
        match self.kind {
            LawKind::Los => 0.0,
            LawKind::Ilos { kappa } => (kappa * self.y_int / self.lookahead).atan(),
            LawKind::Alos { .. } => self.beta_hat,
        }
    }

    /// The correction for cross-track error `e` (m), then the state advanced over `dt` (s).
    /// Non-finite inputs leave the state and give the correction of the state alone.
    pub fn correction(&mut self, e: f64, dt: f64) -> f64 {
        let d = self.lookahead;
        if !(e.is_finite() && dt.is_finite() && dt > 0.0) {
            return self.crab();
        }
        match self.kind {
            LawKind::Los => (e / d).atan(),
            LawKind::Ilos { kappa } => {
                let v = e + kappa * self.y_int;
                let out = (v / d).atan();
                let y_max = d * MAX_CRAB.tan() / kappa.max(1e-9);
                self.y_int = (self.y_int + dt * d * e / (v * v + d * d)).clamp(-y_max, y_max);
                out
            }
            LawKind::Alos { gamma } => {
                let out = (e / d).atan() + self.beta_hat;
                let step = dt * gamma * d * e / (d * d + e * e).sqrt();
                self.beta_hat = (self.beta_hat + step).clamp(-MAX_CRAB, MAX_CRAB);
                out
            }
        }
    }
}

/// Largest lateral speed the lateral thruster is asked for to hold a line (m/s), about half
/// `v_max = 0.55 m/s` (Eq 4.15), and the distance over which it ramps to it (m).
pub const LATERAL_SPEED: f64 = 0.3;
/// See [`LATERAL_SPEED`].
pub const LATERAL_RAMP: f64 = 2.0;

/// The sway speed reference that brings a lateral offset `e` (m, positive to the right of the
/// line) back to zero: `-V e / sqrt(e^2 + d^2)` with [`LATERAL_SPEED`] and [`LATERAL_RAMP`].
/// The sway loop regulates the speed over ground, so its integral takes up a cross current.
pub fn lateral_hold(e: f64) -> f64 {
    if !e.is_finite() {
        return 0.0;
    }
    -LATERAL_SPEED * e / (e * e + LATERAL_RAMP * LATERAL_RAMP).sqrt()
}

/// Algorithm 1: the surge and heave speeds `(u, w)` that reach the waypoint on both axes at
/// the same time, the slower axis at its maximum, for the direction `gamma` of the velocity in
/// the vertical plane (rad, from the plane's horizontal axis, positive down): `gamma =
/// atan2(z_d - z, x_d - x)` for the thesis' `dx`, `dz`, whose signs give Algorithm 1's "if x >
/// x_d then u = -u" and "if z > z_d then w = -w". The only Algorithm 1 of the guidance laws
/// (docs/decisions.md, D64).
pub fn algorithm1(gamma: f64, u_max: f64, w_max: f64) -> (f64, f64) {
    let (s, c) = gamma.sin_cos();
    let v = (u_max / c.abs().max(1e-12)).min(w_max / s.abs().max(1e-12));
    (v * c, v * s)
}

/// The vertical-plane guidance of one leg: the law that keeps the velocity on the leg in the
/// `(along, z)` plane (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VerticalLaw {
    /// The cross-track law in the vertical plane.
    pub law: CrossTrackLaw,
}

impl VerticalLaw {
    /// Surge and heave speed references `(u, w)` for a leg from `(0, 0)` to `(along, dz)` in
    /// the vertical plane, the vehicle at `(s, z_rel)` in the same coordinates, limits `u_max`,
    /// `w_max`, over the control step `dt`.
    pub fn speeds(
        &mut self,
        leg: [f64; 2],
        at: [f64; 2],
        u_max: f64,
        w_max: f64,
        dt: f64,
    ) -> (f64, f64) {
        let t = line_track([0.0, 0.0], leg, at);
        let gamma = t.course - self.law.correction(t.cross, dt);
        algorithm1(gamma, u_max, w_max)
    }
}

/// `angle` wrapped to `[0, 2 pi)`.
pub fn wrap_two_pi(angle: f64) -> f64 {
    let a = angle.rem_euclid(TAU);
    if a >= TAU {
        0.0
    } else {
        a
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_tracking_signs_follow_fossen() {
        let s = Segment::Line {
            a: [0.0, 0.0],
            b: [10.0, 0.0],
        };
        // East of a north-going line is to its right: positive cross-track.
        let t = s.track([4.0, 2.0]);
        assert!((t.along - 4.0).abs() < 1e-12 && (t.cross - 2.0).abs() < 1e-12);
        assert_eq!(t.course, 0.0);
        assert!((s.length() - 10.0).abs() < 1e-12);
    }

    #[test]
    fn arc_tracking_for_both_turn_directions() {
        // Starboard quarter circle from (0, 0) heading north, centre to the east.
        let r = Segment::Arc {
            center: [0.0, 5.0],
            radius: 5.0,
            start: -FRAC_PI_2,
            sweep: FRAC_PI_2,
        };
        let e = r.end();
        assert!(
            (e[0] - 5.0).abs() < 1e-9 && (e[1] - 5.0).abs() < 1e-9,
            "{e:?}"
        );
        let t = r.track([0.0, 0.5]);
        assert!(t.along.abs() < 1e-9, "{t:?}");
        assert!(
            (t.cross - 0.5).abs() < 1e-9,
            "inside a starboard turn is to the right"
        );
        assert!(t.course.abs() < 1e-9);
        let t = r.track(e);
        assert!((t.along - r.length()).abs() < 1e-9);
        assert!((t.course - FRAC_PI_2).abs() < 1e-9);
        // Port quarter circle from (0, 0) heading north, centre to the west.
        let l = Segment::Arc {
            center: [0.0, -5.0],
            radius: 5.0,
            start: 0.0_f64.atan2(1.0) + FRAC_PI_2,
            sweep: -FRAC_PI_2,
        };
        let t = l.track([0.0, 0.5]);
        assert!(
            t.along.abs() < 1e-9 && (t.cross - 0.5).abs() < 1e-9,
            "{t:?}"
        );
        assert!((l.end()[0] - 5.0).abs() < 1e-9 && (l.end()[1] + 5.0).abs() < 1e-9);
    }

    /// A kinematic vehicle at speed 1 crabbing under a cross current of 0.3 to its right: LOS
    /// keeps the offset `Delta tan(beta)` downstream, ILOS and ALOS remove it.
    fn settle(kind: LawKind) -> f64 {
        let mut law = CrossTrackLaw::new(kind, 5.0);
        let (mut y, dt, v_c) = (3.0, 0.01, 0.3);
        for _ in 0..60_000 {
            let psi = -law.correction(y, dt);
            y += dt * (psi.sin() + v_c);
        }
        y
    }

    #[test]
    fn integral_and_adaptive_laws_remove_the_crab_offset() {
        let beta = 0.3f64.asin();
        assert!((settle(LawKind::Los) - 5.0 * beta.tan()).abs() < 0.01);
        assert!(settle(LawKind::Ilos { kappa: 1.0 }).abs() < 1e-3);
        assert!(settle(LawKind::Alos { gamma: 0.02 }).abs() < 1e-3);
    }

    #[test]
    fn algorithm_1_runs_the_slower_axis_at_its_maximum() {
        let (u, w) = algorithm1((10.0f64).atan2(30.0), 0.6, 0.4);
        assert!((u - 0.6).abs() < 1e-12 && (w - 0.2).abs() < 1e-12);
        let (u, w) = algorithm1(20.0f64.atan2(-4.0), 0.6, 0.4);
        assert!((w - 0.4).abs() < 1e-12 && (u + 0.08).abs() < 1e-12);
        let (u, w) = algorithm1(FRAC_PI_2, 0.6, 0.4);
        assert!(u.abs() < 1e-9 && (w - 0.4).abs() < 1e-12);
        let (u, _) = algorithm1(PI, 0.6, 0.4);
        assert!((u + 0.6).abs() < 1e-12, "backwards along the plane");
    }
}
