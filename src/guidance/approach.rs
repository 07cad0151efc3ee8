//! The final approach: a path that reaches the last waypoint with the requested final heading
//! `psi_f`.
//!
//! Steering straight at the last waypoint and switching the heading reference to `psi_f` at the
//! final radius (Sec 5.2.1) turns the vehicle away from the waypoint just before it: the further
//! `psi_f` is from the last leg's direction, the more often the waypoint is missed. Path
//! planners for a final heading instead fly a turn-in point: here
//!
//! * the **turn-in point** `T` lies `straight` metres before the waypoint on the line through it
//!   at `psi_f`; the **final straight** from `T` to the waypoint is flown with the heading held
//!   at `psi_f` and the lateral thruster holding the line, so the vehicle arrives with the
//!   final heading whatever the current;
//! * the vehicle gets from its pose to `T`, arriving on the course `psi_f`, by the shortest
//!   **Dubins path** of turn radius `radius` among the four turn-straight-turn words (right or
//!   left, straight, right or left; Dubins 1957). Two of them exist for any pair of poses, so a
//!   plan always exists; the turn-turn-turn words, shorter only for poses closer than four
//!   radii, are not needed.
//!
//! [`Approach`] holds the plan and follows the vehicle's progress along it. Any guidance law can
//! use it: LOS and the path-following laws ([`super::ilos`]) steer along its segments; the
//! optimal-control guidance can take [`Approach::turn_in`] and `psi_f` as the target of an
//! entry and fly the final straight after it.
//!
//! ## Sizes
//!
//! [`ApproachConfig::for_speed`] sizes the plan for the speed flown: the turn radius at a yaw
//! rate of [`TURN_RATE`] (half the vehicle's 20 deg/s, Eq 4.15, so that the heading loop has
//! margin to follow the arc under a current), and a final straight of the acceptance radius
//! (where the waypoint is accepted) plus [`SETTLE_TIME`] at the approach speed, at least two
//! turn radii: time for the heading loop to settle on `psi_f` (a 30 deg step settles in 2.2 s,
//! docs/autopilots.md), for the surge loop to reach `u_f` and for the lateral thruster to take
//! over the crab angle.

use super::path::{lateral_hold, wrap_two_pi, Segment, TrackPoint};
use crate::vehicle::kinematics::wrap_pi;
use serde::Serialize;
use std::f64::consts::FRAC_PI_2;

/// Yaw rate of the planned turns (rad/s): 10 deg/s, half of `r_max` (Eq 4.15).
pub const TURN_RATE: f64 = 10.0 * std::f64::consts::PI / 180.0;

/// Time allowed on the final straight to settle heading, speed and cross-track (s).
pub const SETTLE_TIME: f64 = 12.0;

/// The sizes of an approach.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ApproachConfig {
    /// Turn radius of the Dubins path (m).
    pub radius: f64,
    /// Length of the final straight (m).
    pub straight: f64,
}

impl ApproachConfig {
    /// Sizes for approach speed `speed` (m/s) and acceptance radius `rho` (m) (module docs).
    pub fn for_speed(speed: f64, rho: f64) -> Self {
        let radius = (speed.abs() / TURN_RATE).max(1.0);
        Self {
            radius,
            straight: rho + (SETTLE_TIME * speed.abs()).max(2.0 * radius),
        }
    }
}

/// A horizontal pose: position `[x, y]` (m) and course (rad).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Pose {
    /// Position `[x, y]` (m, NED).
    pub p: [f64; 2],
    /// Course (rad).
    pub course: f64,
}

/// A turn direction.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Turn {
    Right,
    Left,
}

impl Turn {
    fn sign(self) -> f64 {
        match self {
            Turn::Right => 1.0,
            Turn::Left => -1.0,
        }
    }

    /// Centre of the turning circle of radius `r` through `pose`.
    fn center(self, pose: &Pose, r: f64) -> [f64; 2] {
        let (s, c) = pose.course.sin_cos();
        let k = self.sign() * r;
        [pose.p[0] - k * s, pose.p[1] + k * c]
    }

    /// Signed sweep from course `from` to course `to` turning this way, in `(-2 pi, 2 pi)`.
    fn sweep(self, from: f64, to: f64) -> f64 {
        match self {
            Turn::Right => wrap_two_pi(to - from),
            Turn::Left => -wrap_two_pi(from - to),
        }
    }
}

/// The arc of radius `r` turning `turn` from `pose` through `sweep`.
fn arc(turn: Turn, pose: &Pose, r: f64, sweep: f64) -> Segment {
    Segment::Arc {
        center: turn.center(pose, r),
        radius: r,
        start: wrap_pi(pose.course - turn.sign() * FRAC_PI_2),
        sweep,
    }
}

/// The turn-straight-turn path `first`, `second` from `a` to `b` with radius `r`, or `None`
/// if the circles are too close for the inner tangent.
fn csc(a: &Pose, b: &Pose, r: f64, first: Turn, second: Turn) -> Option<[Segment; 3]> {
    let (c1, c2) = (first.center(a, r), second.center(b, r));
    let (dx, dy) = (c2[0] - c1[0], c2[1] - c1[1]);
    let d = dx.hypot(dy);
    let alpha = dy.atan2(dx);
    // Course of the straight: along the centre line for the outer tangent, tilted by
    // asin(2r/d) for the inner one (right-left tilts to starboard).
    let (course, len) = if first == second {
        (alpha, d)
    } else if d >= 2.0 * r {
        (
            alpha + first.sign() * (2.0 * r / d).asin(),
            (d * d - 4.0 * r * r).sqrt(),
        )
    } else {
        return None;
    };
    let s1 = first.sweep(a.course, course);
    let t1 = arc(first, a, r, s1).end();
    let t2 = [t1[0] + len * course.cos(), t1[1] + len * course.sin()];
    let mid = Pose { p: t2, course };
    let s2 = second.sweep(course, b.course);
    Some([
        arc(first, a, r, s1),
        Segment::Line { a: t1, b: t2 },
        arc(second, &mid, r, s2),
    ])
}

/// The shortest turn-straight-turn path from `a` to `b` with turn radius `r` (module docs).
pub fn dubins(a: &Pose, b: &Pose, r: f64) -> Vec<Segment> {
    let words = [
        (Turn::Right, Turn::Right),
        (Turn::Left, Turn::Left),
        (Turn::Right, Turn::Left),
        (Turn::Left, Turn::Right),
    ];
    let best = words
        .iter()
        .filter_map(|&(f, s)| csc(a, b, r, f, s))
        .min_by(|x, y| total(x).total_cmp(&total(y)));
    best.map_or_else(Vec::new, |segs| {
        segs.into_iter().filter(|s| s.length() > 1e-6).collect()
    })
}

fn total(segs: &[Segment]) -> f64 {
    segs.iter().map(Segment::length).sum()
}

/// How a final approach went (for the mission summary).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum ApproachStatus {
    /// Flown on the plan, `length` metres long with its turn-in point `turn_in`, after
    /// `detours` obstacle detours.
    Planned {
        /// Obstacle detours on the approach.
        detours: usize,
        /// Length of the plan (m).
        #[serde(rename = "length_m")]
        length: f64,
        /// Its turn-in point `[x, y]` (m).
        #[serde(rename = "turn_in_m")]
        turn_in: [f64; 2],
    },
    /// Given up after `detours` obstacle detours took the vehicle off the plan: the last leg
    /// was flown without the final heading.
    Abandoned {
        /// Obstacle detours on the approach.
        detours: usize,
    },
}

/// A final approach not flown within `APPROACH_TIME_FACTOR` times its planned duration at the
/// cruise speed plus [`APPROACH_TIME_MARGIN`] is given up ([`ApproachStatus::Abandoned`]):
/// obstacle detours (which the plan, knowing no map, cannot foresee) keep taking the vehicle
/// off it, and it is better to arrive without `psi_f` than not at all.
pub const APPROACH_TIME_FACTOR: f64 = 3.0;

/// See [`APPROACH_TIME_FACTOR`] (s): the scenario default stuck time.
pub const APPROACH_TIME_MARGIN: f64 = 60.0;

/// When an approach `plan` made at time `t` and flown at `speed` is given up (s): after
/// [`APPROACH_TIME_FACTOR`] times its planned duration plus [`APPROACH_TIME_MARGIN`].
pub fn approach_deadline(t: f64, plan: &Approach, speed: f64) -> f64 {
    t + APPROACH_TIME_FACTOR * plan.length() / speed + APPROACH_TIME_MARGIN
}

/// A guidance law's final approach as it is flown, the same for every law that plans one: the
/// plan (once made), when it is given up, the obstacle detours flown on it and whether it was
/// given up; and whether Algorithm 3 steers now ([`super::Guidance::avoiding`]).
#[derive(Debug, Clone, PartialEq)]
pub struct ApproachState {
    plan: Option<Approach>,
    deadline: f64,
    detours: usize,
    abandoned: bool,
    avoiding: bool,
}

impl Default for ApproachState {
    fn default() -> Self {
        Self {
            plan: None,
            deadline: f64::INFINITY,
            detours: 0,
            abandoned: false,
            avoiding: false,
        }
    }
}

impl ApproachState {
    /// The plan being flown.
    pub fn plan(&self) -> Option<&Approach> {
        self.plan.as_ref()
    }

    /// The plan being flown, to follow it ([`Approach::follow`]).
    pub fn plan_mut(&mut self) -> Option<&mut Approach> {
        self.plan.as_mut()
    }

    /// `true` while no plan is flown and none was given up: one may be made.
    pub fn may_plan(&self) -> bool {
        self.plan.is_none() && !self.abandoned
    }

    /// Fly `plan`, made at time `t` for `speed`; it is given up at [`approach_deadline`].
    pub fn start(&mut self, t: f64, plan: Approach, speed: f64) {
        self.deadline = approach_deadline(t, &plan, speed);
        self.plan = Some(plan);
    }

    /// Fly `plan` instead of the present one, by the same deadline.
    pub fn replan(&mut self, plan: Approach) {
        self.plan = Some(plan);
    }

    /// `true` when a plan is flown and time `t` is past its deadline.
    pub fn overdue(&self, t: f64) -> bool {
        self.plan.is_some() && t > self.deadline
    }

    /// Give the plan up: the last leg is flown without `psi_f`.
    pub fn give_up(&mut self) {
        self.plan = None;
        self.abandoned = true;
    }

    /// Note whether Algorithm 3 steers (`active`); `true` when it has just handed back, which
    /// counts an obstacle detour if a plan is flown.
    pub fn avoiding(&mut self, active: bool) -> bool {
        let handed_back = self.avoiding && !active;
        if handed_back && self.plan.is_some() {
            self.detours += 1;
        }
        self.avoiding = active;
        handed_back
    }

    /// `true` while Algorithm 3 steers.
    pub fn is_avoiding(&self) -> bool {
        self.avoiding
    }

    /// How the approach went; `None` while none was planned.
    pub fn status(&self) -> Option<ApproachStatus> {
        if self.abandoned {
            return Some(ApproachStatus::Abandoned {
                detours: self.detours,
            });
        }
        self.plan.as_ref().map(|a| ApproachStatus::Planned {
            detours: self.detours,
            length: a.length(),
            turn_in: a.turn_in,
        })
    }
}

/// Where the vehicle is on an [`Approach`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ApproachPoint {
    /// The projection on the active segment.
    pub track: TrackPoint,
    /// `true` on the final straight.
    pub on_final: bool,
    /// Path length left to the waypoint (m), along the plan.
    pub remaining: f64,
}

/// A planned final approach and the vehicle's progress along it (module docs).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Approach {
    /// The Dubins path to the turn-in point, then the final straight (last).
    pub segments: Vec<Segment>,
    /// The turn-in point `[x, y]` (m).
    pub turn_in: [f64; 2],
    /// The final heading `psi_f` (rad).
    pub psi_f: f64,
    /// The sizes used.
    pub config: ApproachConfig,
    active: usize,
}

impl Approach {
    /// Plan from `from` to the waypoint `wp = [x, y]` with final heading `psi_f` (module docs).
    pub fn plan(from: &Pose, wp: [f64; 2], psi_f: f64, config: ApproachConfig) -> Self {
        let (s, c) = psi_f.sin_cos();
        let turn_in = [wp[0] - config.straight * c, wp[1] - config.straight * s];
        let target = Pose {
            p: turn_in,
            course: psi_f,
        };
        let mut segments = dubins(from, &target, config.radius);
        segments.push(Segment::Line { a: turn_in, b: wp });
        Self {
            segments,
            turn_in,
            psi_f,
            config,
            active: 0,
        }
    }

    /// Total planned length (m).
    pub fn length(&self) -> f64 {
        total(&self.segments)
    }

    /// The final straight: from the turn-in point to the waypoint.
    pub fn final_straight(&self) -> Segment {
        *self
            .segments
            .last()
            .expect("a plan ends on its final straight")
    }

    /// `true` while the vehicle is on the final straight (the last segment followed).
    pub fn on_final(&self) -> bool {
        self.active + 1 == self.segments.len()
    }

    /// `true` once `p` is past the waypoint along the final straight (its along-track distance
    /// beyond the straight's length): the waypoint was passed (docs/decisions.md, D41).
    pub fn past_waypoint(&self, p: [f64; 2]) -> bool {
        let last = self.final_straight();
        last.track(p).along >= last.length()
    }

    /// Go on the final straight now, whatever part of the plan the vehicle was on: a guidance
    /// that brings the vehicle to the turn-in point on course `psi_f` by other means (the
    /// optimal-control guidance's final-leg OCP) flies the final straight after it.
    pub fn skip_to_final(&mut self) {
        self.active = self.segments.len() - 1;
    }

    /// The horizontal references at `at` (module docs): on the final straight the heading held
    /// at `psi_f`, the lateral thruster holding the line ([`lateral_hold`]) and the surge speed
    /// at `u_f` when requested; before it, `cruise` along the plan's course less the cross-track
    /// law's `correction`.
    pub fn steer(
        &self,
        at: &ApproachPoint,
        correction: f64,
        cruise: f64,
        u_f: Option<f64>,
    ) -> Steer {
        if at.on_final {
            Steer {
                surge: u_f.unwrap_or(cruise),
                heading: self.psi_f,
                sway: Some(lateral_hold(at.track.cross)),
            }
        } else {
            Steer {
                surge: cruise,
                heading: at.track.course - correction,
                sway: None,
            }
        }
    }
}

/// The horizontal references of a step on an [`Approach`] ([`Approach::steer`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Steer {
    /// Surge speed (m/s).
    pub surge: f64,
    /// Heading (rad).
    pub heading: f64,
    /// Sway speed, on the final straight (m/s).
    pub sway: Option<f64>,
}

impl Approach {
    /// Advance to the segment the vehicle at `p` is on and project it there: a segment is left
    /// once its along-track distance reaches its length (the final straight never is).
    pub fn follow(&mut self, p: [f64; 2]) -> ApproachPoint {
        let last = self.segments.len() - 1;
        let mut t = self.segments[self.active].track(p);
        while self.active < last && t.along >= self.segments[self.active].length() {
            self.active += 1;
            t = self.segments[self.active].track(p);
        }
        let seg = &self.segments[self.active];
        let rest: f64 = self.segments[self.active + 1..]
            .iter()
            .map(Segment::length)
            .sum();
        ApproachPoint {
            track: t,
            on_final: self.active == last,
            remaining: (seg.length() - t.along).max(0.0) + rest,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// Walk along the segments and check that they join with continuous course and end at `b`.
    fn check_path(a: &Pose, b: &Pose, segs: &[Segment]) {
        let mut p = a.p;
        let mut course = a.course;
        for s in segs {
            let t = s.track(p);
            assert!(
                t.along.abs() < 1e-6 && t.cross.abs() < 1e-6,
                "{s:?} starts at {p:?}"
            );
            assert!(wrap_pi(t.course - course).abs() < 1e-6, "{s:?}");
            p = s.end();
            course = s.track(p).course;
        }
        assert!((p[0] - b.p[0]).hypot(p[1] - b.p[1]) < 1e-6, "ends at {p:?}");
        assert!(wrap_pi(course - b.course).abs() < 1e-6);
    }

    #[test]
    fn dubins_paths_join_and_arrive_on_course() {
        let a = Pose {
            p: [0.0, 0.0],
            course: 0.0,
        };
        for (x, y, c) in [
            (30.0, 10.0, 0.5),
            (-20.0, 5.0, PI),
            (2.0, 1.0, -2.5),
            (0.0, 0.0, PI),
            (50.0, -40.0, 3.0),
        ] {
            let b = Pose {
                p: [x, y],
                course: c,
            };
            let segs = dubins(&a, &b, 4.0);
            check_path(&a, &b, &segs);
        }
    }

    #[test]
    fn straight_ahead_is_a_line_and_a_u_turn_a_half_circle_pair() {
        let a = Pose {
            p: [0.0, 0.0],
            course: 0.0,
        };
        let b = Pose {
            p: [20.0, 0.0],
            course: 0.0,
        };
        let segs = dubins(&a, &b, 4.0);
        assert_eq!(segs.len(), 1);
        assert!((total(&segs) - 20.0).abs() < 1e-9);
        // Back to the start reversed, 8 m to the east: one half circle of radius 4.
        let c = Pose {
            p: [0.0, 8.0],
            course: PI,
        };
        assert!((total(&dubins(&a, &c, 4.0)) - 4.0 * PI).abs() < 1e-9);
    }

    #[test]
    fn the_approach_ends_on_a_final_straight_at_psi_f() {
        let from = Pose {
            p: [0.0, 0.0],
            course: 0.0,
        };
        let cfg = ApproachConfig::for_speed(0.7, 1.2);
        let mut ap = Approach::plan(&from, [10.0, 0.0], PI, cfg);
        let last = ap.segments.last().copied().unwrap();
        assert_eq!(last.end(), [10.0, 0.0]);
        assert!((last.length() - cfg.straight).abs() < 1e-9);
        assert!(wrap_pi(last.track([10.0, 0.0]).course - PI).abs() < 1e-9);
        let start = ap.follow([0.0, 0.0]);
        assert!(!start.on_final && (start.remaining - ap.length()).abs() < 1e-6);
        // Walking the plan reaches the final straight.
        let mut p = [0.0, 0.0];
        for s in ap.segments.clone() {
            p = s.end();
            ap.follow(p);
        }
        let end = ap.follow(p);
        assert!(end.on_final && end.remaining < 1e-6, "{end:?}");
    }
}
