//! Path following along the legs between waypoints: ILOS and ALOS ([`super::path`]), and the
//! steering that LOS guidance ([`super::los`]) shares with them.
//!
//! The path is the polyline from the start through every waypoint; leg `k` runs from waypoint
//! `k - 1` (the start for `k = 0`) to waypoint `k`. Each control step:
//!
//! 1. **Waypoints.** The shared bookkeeping ([`WaypointTracker`]: acceptance, Eq 5.3/5.7/5.8;
//!    misses, Eq 5.4, with the range-rate test) advances. A path-following law crosses the
//!    waypoint's normal even when it passes outside `rho_max`: once the along-track distance
//!    reaches the leg's length, the waypoint is counted missed (with its closest approach) and
//!    the next leg starts, instead of turning back to a waypoint left behind.
//! 2. **Horizontal** (yaw plane, 3D): the heading reference is `pi_p - correction(e)`, the
//!    leg's path angle turned by the law's correction of the cross-track error `e`
//!    ([`CrossTrackLaw`]: LOS, ILOS or ALOS with lookahead `Delta`). With
//!    [`Steering::Pursuit`] (the thesis' LOS) it is the bearing to the waypoint instead.
//! 3. **Vertical** (pitch plane, 3D): the velocity in the leg's vertical plane (`along`, `z`) is
//!    steered onto the leg by the same law (vertical-track error), and Algorithm 1 scaled along
//!    that direction gives the surge and heave speeds ([`super::path::algorithm1`]); pursuit
//!    aims it at the waypoint, which is Algorithm 1 itself. The yaw plane holds the start
//!    depth.
//! 4. **Pitch plane, across it**: the heading is held along the plane, as in Sec 5.2.2, and the
//!    lateral thruster holds the vehicle on the plane ([`lateral_hold`]). The thesis' pitch
//!    plane has no lateral feedback: any side drift (a current, the sideslip of heave and yaw
//!    coupling) carries the vehicle off the plane, past the waypoints outside `rho_max`, and it
//!    never arrives.
//! 5. **Final values**: `u_f` and `w_f` on the last leg within the final radius (Sec 5.2.1);
//!    with `psi_f`, the last leg is a planned final approach ([`super::approach`]): the Dubins
//!    path to the turn-in point is followed with the law of step 2 (LOS with lookahead for
//!    pursuit), the final straight with the heading held at `psi_f`, the lateral thruster on
//!    the line and the surge speed at `u_f`. The last waypoint is accepted (or missed) only on
//!    the final straight, and the distance the guidance reports is the planned path length
//!    left, so that the turn towards the turn-in point is progress, not a stall.
//! 6. **Obstacles** (the guidance wrapped in Algorithm 3, [`super::avoid`]): while Algorithm 3
//!    steers, the laws' integral and adaptive states are frozen; when it hands back, the active
//!    leg restarts from where the vehicle is (Algorithm 3 hands back when the line of sight to
//!    the waypoint is clear, whereas the old leg still runs through the obstacle). A final
//!    approach keeps its plan, which the law returns to after the detour, and is given up after
//!    [`super::approach::APPROACH_TIME_FACTOR`] times its planned duration (plus
//!    [`super::approach::APPROACH_TIME_MARGIN`]) has passed.

use super::approach::{Approach, ApproachConfig, ApproachState, ApproachStatus, Pose};
use super::path::{algorithm1, CrossTrackLaw, LawKind, Segment, VerticalLaw};
pub use super::path::{lateral_hold, LATERAL_RAMP, LATERAL_SPEED};
use super::route::RouteConfig;
use super::{Guidance, GuidanceStep, Plane, WaypointOutcome, WaypointTracker};
use crate::control::{Measurement, References, VerticalRef, YawRef};

/// How the heading is chosen on a leg.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Steering {
    /// At the active waypoint (Eq 5.1-5.2, the thesis' LOS).
    Pursuit,
    /// Along the leg by a cross-track law.
    Follow(LawKind),
}

/// Settings of path-following guidance: the route's, the heading law and its lookahead.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathConfig {
    /// The route's settings.
    pub route: RouteConfig,
    /// The heading law.
    pub steering: Steering,
    /// Lookahead distance `Delta` (m) of the horizontal and vertical laws.
    pub lookahead: f64,
}

/// Lookahead distance `Delta` by default (m): about 3 s of travel at the 0.7 m/s cruise speed,
/// above the heading loop's 2.2 s settling (docs/autopilots.md), so the commanded course
/// changes no faster than the autopilot follows, and short enough that the crab state converges
/// within the 28 m legs of the Sec 5.4.2 current scenarios. Chosen with [`DEFAULT_INTEGRAL_KAPPA`]
/// and [`DEFAULT_ADAPTIVE_GAMMA`] by the sweep in docs/guidance.md: with 3 m the cross-track error at a leg's
/// end reached 0.16 m after the out-and-back turn of Fig 5.28; with 2 m it stays below 0.05 m.
pub const DEFAULT_LOOKAHEAD: f64 = 2.0;

/// ILOS integral gain `kappa` by default (dimensionless; docs/guidance.md, the sweep): 0.2-0.3
/// converge on every shipped current scenario with `Delta = 2 m`, 0.7 overshoots. Not
/// Algorithm 2's distance constant, [`super::oc::DEFAULT_DISTANCE_KAPPA`].
pub const DEFAULT_INTEGRAL_KAPPA: f64 = 0.3;

/// ALOS adaptation gain `gamma` by default (1/(m s); docs/guidance.md, the sweep): 0.03 leaves
/// 0.11 m after the turn of Fig 5.28 with `Delta = 2 m`, 0.05 0.03 m. Not the force
/// distribution's thruster weight `Gamma` (Eq 4.18).
pub const DEFAULT_ADAPTIVE_GAMMA: f64 = 0.05;

/// Path-following guidance (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct PathGuidance {
    cfg: PathConfig,
    tracker: WaypointTracker,
    start: [f64; 3],
    psi0: f64,
    horizontal: CrossTrackLaw,
    vertical: VerticalLaw,
    approach: ApproachState,
    t_last: Option<f64>,
    rejoin: Option<(usize, [f64; 3])>,
    last_pos: Option<[f64; 3]>,
}

impl PathGuidance {
    /// Guidance over `waypoints` (NED) from the start position `start` and heading `psi0`
    /// (rad), which the pitch plane holds.
    pub fn new(cfg: PathConfig, waypoints: Vec<[f64; 3]>, start: [f64; 3], psi0: f64) -> Self {
        let tracker = cfg.route.tracker(waypoints);
        let kind = match cfg.steering {
            Steering::Pursuit => LawKind::Los,
            Steering::Follow(k) => k,
        };
        let law = CrossTrackLaw::new(kind, cfg.lookahead);
        Self {
            cfg,
            tracker,
            start,
            psi0,
            horizontal: law,
            vertical: VerticalLaw { law },
            approach: ApproachState::default(),
            t_last: None,
            rejoin: None,
            last_pos: None,
        }
    }

    /// The settings.
    pub fn config(&self) -> &PathConfig {
        &self.cfg
    }

    /// The waypoint tracker.
    pub fn tracker(&self) -> &WaypointTracker {
        &self.tracker
    }

    /// The final approach, once planned.
    pub fn approach(&self) -> Option<&Approach> {
        self.approach.plan()
    }

    /// The start of leg `k`: where the vehicle rejoined it after an avoidance, else waypoint
    /// `k - 1`, or the start.
    fn leg_start(&self, k: usize) -> [f64; 3] {
        if let Some((j, p)) = self.rejoin {
            if j == k {
                return p;
            }
        }
        k.checked_sub(1)
            .map_or(self.start, |j| self.tracker.waypoints()[j])
    }

    /// The leg's horizontal line, or along the pitch plane when it has no horizontal extent.
    fn leg_line(&self, k: usize) -> Segment {
        let (a, b) = (self.leg_start(k), self.tracker.waypoints()[k]);
        if (b[0] - a[0]).hypot(b[1] - a[1]) < 1e-6 {
            let (s, c) = self.psi0.sin_cos();
            return Segment::Line {
                a: [a[0], a[1]],
                b: [a[0] + c, a[1] + s],
            };
        }
        Segment::Line {
            a: [a[0], a[1]],
            b: [b[0], b[1]],
        }
    }

    /// `true` once the along-track distance passes leg `k`'s end (step 1 of the module docs);
    /// on a planned final approach, the end of its final straight, and never while the last
    /// waypoint is held.
    fn passed(&self, k: usize, pos: &[f64; 3]) -> bool {
        if self.tracker.held() {
            return false;
        }
        if let (Some(ap), true) = (self.approach.plan(), self.tracker.on_last()) {
            return ap.past_waypoint([pos[0], pos[1]]);
        }
        let (a, b) = (self.leg_start(k), self.tracker.waypoints()[k]);
        let l = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let len2 = l[0] * l[0] + l[1] * l[1] + l[2] * l[2];
        let along = (0..3).map(|i| (pos[i] - a[i]) * l[i]).sum::<f64>();
        len2 > 0.0 && along >= len2
    }

    /// Leg references for leg `k` (steps 2-4 of the module docs).
    fn leg_refs(&mut self, k: usize, pos: &[f64; 3], dt: f64) -> References {
        let (c, r) = (self.cfg, self.cfg.route);
        let wp = self.tracker.waypoints()[k];
        let a = self.leg_start(k);
        let line = self.leg_line(k);
        let t = line.track([pos[0], pos[1]]);
        let (dx, dy, dz) = (wp[0] - pos[0], wp[1] - pos[1], wp[2] - pos[2]);
        // +1 when the leg runs along the held pitch-plane heading, -1 when it runs back.
        let dir = (t.course - self.psi0).cos().signum();
        let leg_h = line.track([wp[0], wp[1]]).along;
        let (heading, (u, w)) = match c.steering {
            Steering::Pursuit => {
                let (s, co) = self.psi0.sin_cos();
                let ahead = match r.plane {
                    Plane::Pitch => co * dx + s * dy,
                    _ => dx.hypot(dy),
                };
                let gamma = dz.atan2(ahead);
                (
                    dy.atan2(dx),
                    algorithm1(gamma, r.cruise_speed, r.heave_speed),
                )
            }
            Steering::Follow(_) => {
                let heading = t.course - self.horizontal.correction(t.cross, dt);
                let (u, w) = self.vertical.speeds(
                    [leg_h, wp[2] - a[2]],
                    [t.along, pos[2] - a[2]],
                    r.cruise_speed,
                    r.heave_speed,
                    dt,
                );
                let u = if r.plane == Plane::Pitch { dir * u } else { u };
                (heading, (u, w))
            }
        };
        match r.plane {
            Plane::Yaw => References {
                surge: r.cruise_speed,
                sway: None,
                yaw: YawRef::Heading(heading),
                vertical: VerticalRef::Depth(self.start[2]),
            },
            Plane::Pitch => References {
                surge: u,
                sway: Some(lateral_hold(dir * t.cross)),
                yaw: YawRef::Heading(self.psi0),
                vertical: VerticalRef::Heave(w),
            },
            Plane::ThreeD => References {
                surge: u,
                sway: None,
                yaw: YawRef::Heading(heading),
                vertical: VerticalRef::Heave(w),
            },
        }
    }

    /// After an avoidance: the active leg restarts from the vehicle's last position (by
    /// Algorithm 3's hand-back, the line of sight from there to the waypoint is clear), and a
    /// final approach is planned anew from there.
    fn rejoin_here(&mut self) {
        if let (Some(k), Some(p)) = (self.tracker.active(), self.last_pos) {
            self.rejoin = Some((k, p));
        }
    }

    /// How the final approach went, `None` without `psi_f` (or in the pitch plane).
    pub fn approach_status(&self) -> Option<ApproachStatus> {
        self.approach.status()
    }

    /// Plan the final approach at the start of the last leg, from the vehicle's pose.
    fn plan_approach(&mut self, t: f64, m: &Measurement) {
        let r = self.cfg.route;
        let (Some(psi_f), true) = (r.final_values.psi, self.tracker.on_last()) else {
            return;
        };
        if !self.approach.may_plan() || !r.plans_final_approach() {
            return;
        }
        let wp = *self.tracker.waypoints().last().expect("on the last leg");
        let from = Pose {
            p: [m.eta[0], m.eta[1]],
            course: m.eta[5],
        };
        let cfg = ApproachConfig::for_speed(r.cruise_speed, r.rho);
        let plan = Approach::plan(&from, [wp[0], wp[1]], psi_f, cfg);
        self.approach.start(t, plan, r.cruise_speed);
    }

    /// Give the approach up once past its deadline while the waypoint is still held (module
    /// docs, step 6).
    fn check_deadline(&mut self, t: f64) {
        if self.tracker.held() && self.approach.overdue(t) {
            self.approach.give_up();
            self.tracker.hold_last(false);
        }
    }

    /// References on the planned final approach (step 5 of the module docs), and the planned
    /// path length left.
    fn approach_refs(&mut self, pos: &[f64; 3], z_from: f64, dt: f64) -> (References, f64) {
        let c = self.cfg.route;
        let ap = self.approach.plan_mut().expect("planned");
        let at = ap.follow([pos[0], pos[1]]);
        let total = ap.length();
        let wp = *self.tracker.waypoints().last().expect("on the last leg");
        let correction = self.horizontal.correction(at.track.cross, dt);
        let steer = ap.steer(&at, correction, c.cruise_speed, c.final_values.u);
        let mut refs = References {
            surge: steer.surge,
            sway: steer.sway,
            yaw: YawRef::Heading(steer.heading),
            vertical: VerticalRef::Depth(self.start[2]),
        };
        if at.on_final {
            self.tracker.hold_last(false);
        }
        if c.plane == Plane::ThreeD {
            let (u, w) = self.vertical.speeds(
                [total, wp[2] - z_from],
                [total - at.remaining, pos[2] - z_from],
                refs.surge,
                c.heave_speed,
                dt,
            );
            refs.surge = u;
            refs.vertical = VerticalRef::Heave(match (at.on_final, c.final_values.w) {
                (true, Some(w_f)) => w_f,
                _ => w,
            });
        }
        (refs, at.remaining)
    }
}

impl Guidance for PathGuidance {
    fn update(&mut self, t: f64, m: &Measurement) -> GuidanceStep {
        // While Algorithm 3 steers, the laws' states are frozen (dt = 0).
        let dt = match (self.approach.is_avoiding(), self.t_last) {
            (false, Some(t0)) => t - t0,
            _ => 0.0,
        };
        self.t_last = Some(t);
        let pos = [m.eta[0], m.eta[1], m.eta[2]];
        self.last_pos = Some(pos);
        let mut distance = self.tracker.advance(t, m);
        while let Some(k) = self.tracker.active() {
            if !self.passed(k, &pos) {
                break;
            }
            self.tracker.pass(t);
            distance = self.tracker.advance(t, m);
        }
        let Some(k) = self.tracker.active() else {
            return GuidanceStep::finished(m);
        };
        self.plan_approach(t, m);
        self.check_deadline(t);
        let (mut refs, distance) = if self.approach.plan().is_some() {
            let z_from = self.leg_start(k)[2];
            let (refs, left) = self.approach_refs(&pos, z_from, dt);
            (refs, if self.tracker.held() { left } else { distance })
        } else {
            (self.leg_refs(k, &pos, dt), distance)
        };
        let r = self.cfg.route;
        if self.tracker.on_last() && distance < r.final_radius {
            r.final_values.without_heading().apply(&mut refs, r.plane);
        }
        GuidanceStep {
            refs,
            active: Some(k),
            distance,
            feedforward: crate::control::Feedforward::default(),
        }
    }

    fn outcomes(&self) -> &[WaypointOutcome] {
        self.tracker.outcomes()
    }

    fn avoiding(&mut self, active: bool) {
        if self.approach.avoiding(active) {
            self.rejoin_here();
        }
    }
}
