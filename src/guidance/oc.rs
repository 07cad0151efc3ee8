//! Waypoint guidance based on optimal control, WPG-OC (Sec 5.3.3-5.3.5): the database entries
//! that Algorithm 2 selects drive the autopilots, entry after entry, waypoint after waypoint.
//!
//! Each control step:
//!
//! 1. the waypoint bookkeeping ([`WaypointTracker`]: circle of acceptance, `rho = 3 m` by default
//!    as in Sec 5.3.4, and missed-waypoint detection, Eq 5.4) advances;
//! 2. while an entry is active (for its `t_f`), its optimal trajectory is played as
//!    time-indexed references `u(t)`, `psi(t)` (transformed to the world, [`Frame::heading`])
//!    and `v(t)`, with its optimal commands as feed-forward forces through the autopilots
//!    ([`crate::control::Autopilot::update_with_feedforward`], planned-heading mode); mirrored
//!    entries flip the sway speed, the sway force and the yaw moment (docs/decisions.md, D26);
//! 3. when it ends, or the waypoint changes, Algorithm 2 selects again ([`Lookup::select`]); a
//!    straight run (`psi_com = 0`) or a missing entry flies the line of sight at the cruise speed;
//! 4. entries and the line of sight steer at the waypoint's aim point ([`super::aim`]: the
//!    vertex of the shortest path through circles of `r_aim < rho` around the waypoints, in
//!    the yaw plane; the waypoint itself elsewhere and for the last waypoint), while the circle
//!    of acceptance stays the waypoint's;
//! 5. before the first entry, while the surge speed is in a lower initial-speed bin than the
//!    cruise speed (a start from rest) and the heading error is below [`ACCELERATE_TURN_MAX`],
//!    the line of sight is flown at the cruise speed instead of an entry (docs/decisions.md,
//!    D37): an entry from a lower bin is solved for the `t_f` of its mean
//!    speed (`ocp::problem::final_time`), far below the cruise speed (52 s for 20 m from rest
//!    against 31 s at 0.65 m/s), and the time it loses costs more energy on every later leg
//!    than the acceleration saves;
//! 6. **the final approach** (docs/decisions.md, D51): with `psi_f` (yaw plane and 3D), the
//!    last leg is planned as LOS plans it ([`super::approach::Approach`]): a turn-in point `T`
//!    on the line through the last waypoint at `psi_f`, [`FINAL_SETTLE_TIME`] at the cruise
//!    speed outside the circle of acceptance. Entries steer at `T`; once it is within
//!    [`OcConfig::final_approach`], the final leg is solved online as its own OCP (GA and SCP,
//!    the database's settings, in the mission's current, [`OcConfig::current`]:
//!    docs/decisions.md, D154) from the present state to `T`, there on `psi_f` at `u_f`, and
//!    flown like an entry; then the final straight is flown as LOS flies it (heading held at
//!    `psi_f`, the lateral thruster on the line, surge at `u_f`,
//!    [`super::approach::Approach::steer`], with the surge drag at `u_f` fed forward, which the
//!    final leg's feed-forward held until then: docs/decisions.md, D116; at the speed through
//!    the water in a current, D154). The last waypoint is held (neither accepted nor
//!    missed) until the vehicle is on the final straight, so that passing through its circle
//!    on the way round is not an arrival. The final leg is played open loop, with no position
//!    feedback, for up to a minute and a half; it is flown as planned, in 3D too, as long as
//!    the heading loop carries no moment of its own into it (docs/decisions.md, D126 and D153):
//!    the loop starts it with its integral cleared ([`Feedforward::restart`], D155). Where it
//!    ends more than [`FINAL_LEG_TOLERANCE`] `rho` beside the final straight, or past the
//!    waypoint, the
//!    approach is planned afresh from there (docs/decisions.md, D66); and once past the
//!    waypoint along the final straight, outside its circle, the waypoint is missed, as in
//!    path following (D41, D67). If the final leg's OCP fails, or an obstacle detour
//!    makes its time-indexed solution stale, the approach is planned afresh from where the
//!    vehicle is and its Dubins path flown by the line-of-sight law; it is given up, as LOS's
//!    is, after three times its planned duration plus 60 s. Without `psi_f` the final values
//!    (`u_f`, and `w_f` in the pitch plane and 3D) replace the references inside the final
//!    radius on the line of sight, as in LOS guidance (Sec 5.2.1, "u_f and psi_f can be also
//!    inserted", Sec 5.3.4).
//!
//! Heading errors beyond the grid's largest heading bin (a waypoint behind the beam) take the
//! grid's shortest turn ([`crate::db::lookup`], docs/decisions.md, D50): a 40 m entry of the
//! 90 deg bin flown for a 160-180 deg error ran beam-on to the waypoint for a minute, and the
//! run stopped `stuck`.
//!
//! **Obstacles** (the guidance wrapped in Algorithm 3, [`super::avoid`]; docs/decisions.md,
//! D65): while Algorithm 3 steers, no entry is played and none selected, and the final leg's
//! solution is dropped for the planned approach: the line of sight to the target is flown at
//! the cruise speed (its heading Algorithm 3's), as LOS flies a detour. At the hand-back an
//! entry is selected afresh from where the vehicle is, and the stall test of the termination
//! rule below starts again.
//!
//! In 3D (Sec 5.3.5) the yaw-plane database steers and Algorithm 1 sets the heave speed from the
//! horizontal and vertical distances. In the pitch plane there is nothing for a yaw-plane
//! database to do, and the guidance is LOS.
//!
//! ## Termination (docs/decisions.md, D8)
//!
//! A run always ends. Per waypoint, at most `max_entries` entries are flown, and if the distance
//! at three successive selections has not dropped by `stall_progress`, the guidance stops using
//! the database for that waypoint and flies LOS to it, and says so in [`OcGuidance::fallbacks`].
//! The mission runner's time limit and stuck detection stay in force on top.

use super::approach::{Approach, ApproachConfig, ApproachState, ApproachStatus, Pose};
use super::ilos::DEFAULT_LOOKAHEAD;
use super::path::{algorithm1, CrossTrackLaw, LawKind};
use super::route::RouteConfig;
use super::{Guidance, GuidanceStep, Plane, WaypointOutcome, WaypointTracker};
use crate::control::{Feedforward, Forces, Measurement, References, VerticalRef, YawRef};
use crate::db::lookup::{Frame, Lookup, Query, Selection};
use crate::ocp::problem::{Endpoint, Problem};
use crate::ocp::solve::{default_ga_settings, solve, Outcome, Solution};
use serde::Serialize;

/// Settings of the OC guidance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OcConfig {
    /// The route's settings: the circle of acceptance (`rho = 3 m` in Sec 5.3.4); the cruise
    /// speed is the final-speed bin of intermediate entries and the LOS speed, the heave speed
    /// Algorithm 1's `w_max` in 3D.
    pub route: RouteConfig,
    /// Distance constant `kappa > 1` of Algorithm 2 ([`DEFAULT_DISTANCE_KAPPA`]).
    pub kappa: f64,
    /// Entries flown per waypoint before falling back to LOS.
    pub max_entries: usize,
    /// Progress (m) three successive selections must make before falling back to LOS.
    pub stall_progress: f64,
    /// Distance to the final approach's turn-in point (m) at which the final leg is solved as
    /// its own OCP (module docs); 0 turns the OCP off, and the planned approach is flown by the
    /// line-of-sight law from the start of the last leg.
    pub final_approach: f64,
    /// `r_aim / rho`: the radius, as a fraction of `rho`, of the circles the aim points lie on
    /// ([`super::aim`]); 0 steers at the waypoints themselves.
    pub aim_fraction: f64,
    /// Start on the line of sight at the cruise speed instead of an entry, while the surge speed
    /// is nearer a lower initial-speed bin of the database than the cruise speed's (module docs).
    pub accelerate_on_los: bool,
    /// The earth-fixed current (NED, m/s) the final leg's OCP is solved in, and against which
    /// the final straight's surge trim holds `u_f` (module docs; docs/decisions.md, D154): the
    /// mission's, as the planned method's legs are solved in it; zero is still water. The
    /// database's entries stay the still-water ones they were built as.
    pub current: [f64; 3],
}

/// Algorithm 2's distance constant `kappa` by default: 2.2, as in Sec 5.3.4 (an entry of
/// distance `d_db` is flown from `kappa d_db` away). Not the ILOS integral gain,
/// [`super::ilos::DEFAULT_INTEGRAL_KAPPA`].
pub const DEFAULT_DISTANCE_KAPPA: f64 = 2.2;

/// Heading errors (rad) up to which a slow vehicle accelerates on the line of sight instead of
/// flying an entry (module docs): below the largest heading bin's midpoint to the next, 67.5 deg
/// on the default grid, where the nearest bin is a turn of 45 deg or less; larger turns from
/// rest are what the entries from rest are for (they turn on the spot).
pub const ACCELERATE_TURN_MAX: f64 = 67.5 * std::f64::consts::PI / 180.0;

/// Time at the cruise speed on WPG-OC's final straight outside the circle of acceptance (s):
/// the final leg's OCP ends on `psi_f` at `u_f`, so the loops need far less than LOS's
/// [`super::approach::SETTLE_TIME`] to settle after it. Measured (docs/optimal-control.md):
/// 3 s meets the final values in 140 of 143 random missions (as LOS), 2 s in 129, and 1 s
/// leaves map 1's `u_f` 0.08 m/s off.
pub const FINAL_SETTLE_TIME: f64 = 3.0;

/// Distance to the final approach's turn-in point at which the final leg is solved, by
/// default (m): the grid's largest distance, long enough to turn to any final heading at
/// cruise speed (with LOS's 12 s final straight, 20 m and 40 m both saved 9.6 % on map 2
/// against the time-matched LOS; the 3 s straight was measured with 40 m).
pub const DEFAULT_FINAL_APPROACH: f64 = 40.0;

/// How far beside the final straight, as a fraction of `rho`, the final leg may end for the
/// final straight to be flown from there (docs/decisions.md, D66): half the circle of
/// acceptance, the margin the aim points leave for tracking errors ([`super::aim`]), so that
/// holding `psi_f` from there enters the circle even if the lateral thruster corrected nothing.
pub const FINAL_LEG_TOLERANCE: f64 = 0.5;

/// One use of a database entry.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EntryUse {
    /// Start time (s).
    pub t: f64,
    /// Grid index.
    pub index: usize,
    /// Key text (`d=40,psi=45,ui=0.65,uf=0.65`).
    pub key: String,
    /// Mirrored (waypoint to port).
    pub mirrored: bool,
    /// Active waypoint.
    pub waypoint: usize,
    /// Distance to it at selection (m).
    pub distance: f64,
    /// Heading error at selection (deg).
    pub heading_error_deg: f64,
}

/// What WPG-OC logged over a run ([`OcGuidance::into_log`]).
#[derive(Debug, Clone, PartialEq)]
pub struct OcLog {
    /// Every entry flown, in order.
    pub uses: Vec<EntryUse>,
    /// Why and where the guidance fell back to LOS.
    pub fallbacks: Vec<String>,
    /// The final leg's own solution, if it was solved and reached its target.
    pub final_leg: Option<Box<Solution>>,
}

/// The references (and feed-forward) of one control step.
#[derive(Debug, Clone, Copy)]
struct Played {
    surge: f64,
    heading: f64,
    sway: Option<f64>,
    feedforward: Forces,
}

struct Active {
    /// Grid index of a database entry, or `None` for the final leg's own solution.
    index: Option<usize>,
    frame: Frame,
    t_start: f64,
    t_f: f64,
}

/// WPG-OC (see the module docs).
pub struct OcGuidance<'a> {
    cfg: OcConfig,
    lookup: Lookup<'a>,
    tracker: WaypointTracker,
    hold_depth: f64,
    active: Option<Active>,
    waypoint: Option<usize>,
    selections: Vec<f64>,
    los_only: bool,
    uses: Vec<EntryUse>,
    fallbacks: Vec<String>,
    /// The final leg solved as its own OCP, once tried.
    final_leg: Option<Box<Solution>>,
    final_tried: bool,
    /// The aim point of each waypoint, set at the first update (module docs).
    aims: Vec<[f64; 3]>,
    /// The final approach with `psi_f` (module docs), planned once the last waypoint is
    /// active; Algorithm 3's detours on it.
    approach: ApproachState,
    /// Where on the final approach.
    stage: Stage,
    /// The line-of-sight law that follows the plan.
    plan_law: CrossTrackLaw,
    /// Time of the last update (s).
    t_last: Option<f64>,
    /// A detour ended on the final approach: plan it afresh from where the vehicle is.
    rejoin: bool,
    /// Algorithm 3 steers: no trajectory is played (module docs, obstacles).
    avoiding: bool,
    /// The surge force (N) fed forward on a final straight entered from the final leg
    /// ([`OcGuidance::straight_trim`]); `None` on a final straight reached by the line of sight.
    straight_trim: Option<f64>,
    /// The final leg's solution starts at the next step played: the heading loop starts it
    /// with its integral cleared ([`Feedforward::restart`]; docs/decisions.md, D155).
    restart: bool,
}

/// Where WPG-OC is on its final approach (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Stage {
    /// Entries towards the turn-in point, until it is close enough for the final leg's OCP.
    ToTurnIn,
    /// The final leg's OCP solution, from the vehicle to the turn-in point on `psi_f`.
    FinalLeg,
    /// The final straight after the final leg; or, if its OCP failed, the plan's Dubins path
    /// by the line-of-sight law and then its final straight.
    OnPlan,
}

/// Entries flown per waypoint before falling back to LOS, by default.
pub const DEFAULT_MAX_ENTRIES: usize = 50;

/// Progress (m) three successive selections must make before falling back to LOS, by default.
pub const DEFAULT_STALL_PROGRESS: f64 = 1.0;

impl<'a> OcGuidance<'a> {
    /// OC guidance over `waypoints` (NED) with the look-up `lookup`, holding depth `z0` in the
    /// yaw plane.
    pub fn new(cfg: OcConfig, lookup: Lookup<'a>, waypoints: Vec<[f64; 3]>, z0: f64) -> Self {
        let tracker = cfg.route.tracker(waypoints);
        Self {
            cfg,
            lookup,
            tracker,
            hold_depth: z0,
            active: None,
            waypoint: None,
            selections: Vec::new(),
            los_only: false,
            uses: Vec::new(),
            fallbacks: Vec::new(),
            final_leg: None,
            final_tried: false,
            aims: Vec::new(),
            approach: ApproachState::default(),
            stage: Stage::ToTurnIn,
            plan_law: CrossTrackLaw::new(LawKind::Los, DEFAULT_LOOKAHEAD),
            t_last: None,
            rejoin: false,
            avoiding: false,
            straight_trim: None,
            restart: false,
        }
    }

    /// The aim point of each waypoint (module docs), once the guidance has started.
    pub fn aims(&self) -> &[[f64; 3]] {
        &self.aims
    }

    /// Set the aim points from the start position `start` (module docs).
    fn set_aims(&mut self, start: [f64; 2]) {
        let wps = self.tracker.waypoints();
        let fraction = if self.cfg.route.plane == Plane::Yaw {
            self.cfg.aim_fraction
        } else {
            0.0
        };
        let horizontal: Vec<[f64; 2]> = wps.iter().map(|w| [w[0], w[1]]).collect();
        let aims = super::aim::aim_points(start, &horizontal, fraction * self.cfg.route.rho);
        self.aims = wps
            .iter()
            .zip(aims)
            .map(|(w, a)| [a[0], a[1], w[2]])
            .collect();
    }

    /// Every entry flown, in order.
    pub fn uses(&self) -> &[EntryUse] {
        &self.uses
    }

    /// Why and where the guidance fell back to LOS.
    pub fn fallbacks(&self) -> &[String] {
        &self.fallbacks
    }

    /// The final leg's own solution, if it was solved and reached its target.
    pub fn final_leg(&self) -> Option<&Solution> {
        self.final_leg.as_deref()
    }

    /// The waypoint tracker.
    pub fn tracker(&self) -> &WaypointTracker {
        &self.tracker
    }

    /// What the guidance logged over the run: the entries flown, the fallbacks to LOS and the
    /// final leg's own solution.
    pub fn into_log(self) -> OcLog {
        OcLog {
            uses: self.uses,
            fallbacks: self.fallbacks,
            final_leg: self.final_leg,
        }
    }

    fn new_waypoint(&mut self, k: Option<usize>) {
        if self.waypoint != k {
            self.waypoint = k;
            self.active = None;
            self.selections.clear();
            self.los_only = self.cfg.route.plane == Plane::Pitch;
        }
    }

    /// The active entry's references at time `t` (module docs), or `None` when it is over.
    fn play(&self, t: f64) -> Option<Played> {
        let a = self.active.as_ref()?;
        let elapsed = t - a.t_start;
        if elapsed >= a.t_f {
            return None;
        }
        let sol = match a.index {
            Some(i) => &self.lookup.entry(i)?.solution,
            None => self.final_leg.as_deref()?,
        };
        let s = sol.sample_at(elapsed);
        // Mirroring (waypoint to port) flips the sway speed, the sway force and the yaw moment.
        let sign = if a.frame.mirrored { -1.0 } else { 1.0 };
        let tau = self.lookup.vehicle().thrusters.all().tau(&s.command);
        Some(Played {
            surge: s.vel[0],
            heading: a.frame.heading(s.pose[3]),
            sway: Some(sign * s.vel[1]),
            feedforward: Forces {
                x: tau[0],
                y: sign * tau[1],
                z: 0.0,
                n: sign * tau[5],
            },
        })
    }

    /// Whether the mission starts on the line of sight instead of an entry (module docs):
    /// before the first entry, the surge speed `u` in a lower initial-speed bin than the cruise
    /// speed and the heading error below [`ACCELERATE_TURN_MAX`].
    fn accelerates_on_los(&self, u: f64, heading_error: f64) -> bool {
        self.cfg.accelerate_on_los
            && self.uses.is_empty()
            && heading_error.abs() < ACCELERATE_TURN_MAX
            && self.below_cruise_bin(u)
    }

    /// Whether the surge speed `u` is in a lower initial-speed bin than the cruise speed.
    fn below_cruise_bin(&self, u: f64) -> bool {
        let bins = &self.lookup.grid().initial_speeds;
        let bin = |v: f64| {
            bins.iter()
                .copied()
                .min_by(|a, b| (a - v).abs().total_cmp(&(b - v).abs()))
                .unwrap_or(v)
        };
        bin(u) < bin(self.cfg.route.cruise_speed)
    }

    /// Algorithm 2's query from the measurement towards `wp`, `distance` from the waypoint: the
    /// final speed is `u_f` on the final approach, the cruise speed elsewhere.
    fn query(&self, m: &Measurement, wp: &[f64; 3], distance: f64) -> Query {
        let d_min = self
            .lookup
            .grid()
            .distances_m
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        let r = &self.cfg.route;
        let final_approach = self.tracker.on_last()
            && self.approach.plan().is_none()
            && distance < self.cfg.kappa * d_min;
        let final_speed = match (final_approach, r.final_values.u) {
            (true, Some(u)) => u,
            _ => r.cruise_speed,
        };
        Query {
            x: m.eta[0],
            y: m.eta[1],
            psi: m.eta[5],
            u: m.nu[0],
            waypoint: [wp[0], wp[1]],
            final_speed,
            kappa: self.cfg.kappa,
            rho: r.rho,
        }
    }

    fn select(&mut self, t: f64, m: &Measurement, k: usize, wp: &[f64; 3], distance: f64) {
        let Ok(sel) = self.lookup.select(&self.query(m, wp, distance)) else {
            self.los_only = true;
            self.fallbacks.push(format!(
                "t = {t:.1} s, waypoint {k}: non-finite look-up query, flying LOS"
            ));
            return;
        };
        if let Selection::Entry(e) = sel {
            if self.accelerates_on_los(m.nu[0], e.heading_error) {
                return;
            }
            self.selections.push(distance);
            let n = self.selections.len();
            if n > self.cfg.max_entries {
                self.los_only = true;
                self.fallbacks.push(format!(
                    "t = {t:.1} s, waypoint {k}: {} entries flown without reaching it, flying LOS",
                    self.cfg.max_entries
                ));
                return;
            }
            if n >= 4 && self.selections[n - 4] - distance < self.cfg.stall_progress {
                self.los_only = true;
                self.fallbacks.push(format!(
                    "t = {t:.1} s, waypoint {k}: no progress over three entries, flying LOS"
                ));
                return;
            }
            let Some(entry) = self.lookup.entry(e.index) else {
                return;
            };
            self.uses.push(EntryUse {
                t,
                index: e.index,
                key: self.lookup.key_text(e.index),
                mirrored: e.frame.mirrored,
                waypoint: k,
                distance,
                heading_error_deg: e.heading_error.to_degrees(),
            });
            self.active = Some(Active {
                index: Some(e.index),
                frame: e.frame,
                t_start: t,
                t_f: entry.solution.t_f,
            });
        } else if let Selection::NoEntry { .. } = sel {
            if self
                .fallbacks
                .last()
                .is_none_or(|f| !f.contains("no good entry"))
            {
                self.fallbacks.push(format!(
                    "t = {t:.1} s, waypoint {k}: no good entry for this query, flying LOS meanwhile"
                ));
            }
        }
    }
}

impl OcGuidance<'_> {
    /// Solve the final leg as its own OCP (module docs): from the present state to the turn-in
    /// point `to`, there on course `psi_f` at `u_f` (the cruise speed without `u_f`). On
    /// success it becomes the active entry and `true` is returned; otherwise the reason is
    /// noted in [`OcGuidance::fallbacks`].
    fn solve_final_leg(&mut self, t: f64, m: &Measurement, to: [f64; 2], psi_f: f64) -> bool {
        self.final_tried = true;
        let h = self.lookup.header();
        let to = Endpoint {
            x: to[0],
            y: to[1],
            u: self
                .cfg
                .route
                .final_values
                .u
                .unwrap_or(self.cfg.route.cruise_speed),
            psi: crate::vehicle::kinematics::wrap_pi(psi_f),
            ..Endpoint::default()
        };
        let from = Endpoint {
            x: m.eta[0],
            y: m.eta[1],
            u: m.nu[0].clamp(0.0, crate::vehicle::limits::U_MAX),
            psi: crate::vehicle::kinematics::wrap_pi(m.eta[5]),
            ..Endpoint::default()
        };
        let space = crate::ocp::problem::Space::YawPlane;
        let solved = Problem::new(from, to, space, h.ocp.clone(), &h.vehicle, h.gains)
            .and_then(|p| p.with_current(self.cfg.current))
            .map_err(|e| e.to_string())
            .and_then(|p| solve(&p, &default_ga_settings(), &h.scp).map_err(|e| e.to_string()));
        let s = match solved {
            Ok(s) if s.outcome == Outcome::Reached => s,
            Ok(_) => {
                self.fallbacks.push(format!(
                    "t = {t:.1} s: the final leg's OCP missed its target, flying the planned approach"
                ));
                return false;
            }
            Err(e) => {
                self.fallbacks.push(format!(
                    "t = {t:.1} s: the final leg's OCP: {e}; flying the planned approach"
                ));
                return false;
            }
        };
        self.active = Some(Active {
            index: None,
            frame: Frame {
                origin: [0.0, 0.0],
                psi0: 0.0,
                mirrored: false,
            },
            t_start: t,
            t_f: s.t_f,
        });
        self.final_leg = Some(Box::new(s));
        self.restart = true;
        true
    }

    /// How the final approach went, `None` without `psi_f` (or in the pitch plane).
    pub fn approach_status(&self) -> Option<ApproachStatus> {
        self.approach.status()
    }

    /// The final approach from the vehicle's pose in `m` to the last waypoint at `psi_f`.
    fn plan_from(&self, m: &Measurement, psi_f: f64) -> Approach {
        let wp = self
            .tracker
            .waypoints()
            .last()
            .copied()
            .unwrap_or([m.eta[0], m.eta[1], m.eta[2]]);
        let from = Pose {
            p: [m.eta[0], m.eta[1]],
            course: m.eta[5],
        };
        let (speed, rho) = (self.cfg.route.cruise_speed, self.cfg.route.rho);
        let cfg = ApproachConfig {
            straight: rho + FINAL_SETTLE_TIME * speed,
            ..ApproachConfig::for_speed(speed, rho)
        };
        Approach::plan(&from, [wp[0], wp[1]], psi_f, cfg)
    }

    /// Plan the final approach when the last waypoint is active, with `psi_f`, outside the
    /// pitch plane; give it up once past its deadline while the waypoint is still held.
    fn start_approach(&mut self, t: f64, m: &Measurement) {
        let r = self.cfg.route;
        let Some(psi_f) = r.final_values.psi else {
            return;
        };
        if self.approach.plan().is_some() {
            if self.tracker.held() && self.approach.overdue(t) {
                self.approach.give_up();
                self.active = self.active.take().filter(|a| a.index.is_some());
                self.tracker.hold_last(false);
            }
            return;
        }
        if !self.tracker.on_last() || !self.approach.may_plan() || !r.plans_final_approach() {
            return;
        }
        let plan = self.plan_from(m, psi_f);
        self.approach.start(t, plan, r.cruise_speed);
        self.stage = Stage::ToTurnIn;
    }

    /// Move the final approach on (module docs): solve the final leg's OCP once the turn-in
    /// point is within [`OcConfig::final_approach`] (or fly the plan if it fails), and go on
    /// the final straight when the final leg is over.
    fn advance_approach(&mut self, t: f64, m: &Measurement) {
        let Some(a) = self.approach.plan() else {
            return;
        };
        let (stage, turn_in, psi_f) = (self.stage, a.turn_in, a.psi_f);
        if std::mem::take(&mut self.rejoin) && stage != Stage::ToTurnIn {
            self.replan(m);
            return;
        }
        match stage {
            Stage::ToTurnIn if self.cfg.final_approach <= 0.0 => self.replan(m),
            Stage::ToTurnIn if self.avoiding => {}
            Stage::ToTurnIn => {
                let d = (turn_in[0] - m.eta[0]).hypot(turn_in[1] - m.eta[1]);
                if d < self.cfg.final_approach && !self.solve_final_leg(t, m, turn_in, psi_f) {
                    self.replan(m);
                } else if d < self.cfg.final_approach {
                    self.set_stage(Stage::FinalLeg);
                }
            }
            Stage::FinalLeg if self.play(t).is_none() => self.end_final_leg(t, m),
            _ => {}
        }
    }

    /// The final leg's time is over (module docs): on the final straight if it ended on it,
    /// else the approach is planned afresh from where the vehicle is (docs/decisions.md, D66).
    fn end_final_leg(&mut self, t: f64, m: &Measurement) {
        self.active = None;
        let rho = self.cfg.route.rho;
        let p = [m.eta[0], m.eta[1]];
        let Some(a) = self.approach.plan_mut() else {
            return;
        };
        let at = a.final_straight().track(p);
        let wp = a.final_straight().end();
        let inside = (wp[0] - p[0]).hypot(wp[1] - p[1]) <= rho;
        if inside || (at.cross.abs() <= FINAL_LEG_TOLERANCE * rho && !a.past_waypoint(p)) {
            a.skip_to_final();
            self.stage = Stage::OnPlan;
            self.straight_trim = Some(self.straight_trim());
            return;
        }
        self.fallbacks.push(format!(
            "t = {t:.1} s: the final leg ended {:.1} m beside and {:.1} m along the final straight, flying the planned approach afresh",
            at.cross,
            at.along
        ));
        self.replan(m);
    }

    /// The surge force that holds `u_f` (the cruise speed without one) in a straight line on the
    /// database's plant, `-(X_u u_r + X_|u|u |u_r| u_r)` ([`crate::ocp::problem::surge_drag`])
    /// at the speed through the water `u_r = u_f - u_c`, `u_c` the current's component along
    /// `psi_f` ([`OcConfig::current`]; docs/decisions.md, D154), fed forward on the final
    /// straight after the final leg (docs/decisions.md, D116). The
    /// final leg's feed-forward ends at the turn-in point with about this force (its OCP ends
    /// at `u_f`), and the surge loop's integral, which the feed-forward spared, holds none of
    /// it: without it the thrust fell by the whole drag at the hand-over, and a vehicle of high
    /// drag slowed (the BlueROV2 Heavy from 0.69 to 0.49 m/s in a second, 78 N of drag at
    /// 0.7 m/s) and met the last waypoint below `u_f`. The OCP's own closed loop starts the same
    /// way, cruising with the surge drag ([`crate::control::Autopilot::start_cruising`]).
    fn straight_trim(&self) -> f64 {
        let r = self.cfg.route;
        let h = self.lookup.header();
        let u_f = r.final_values.u.unwrap_or(r.cruise_speed);
        let psi_f = r.final_values.psi.unwrap_or(0.0);
        let [c_n, c_e, _] = self.cfg.current;
        let u_c = c_n * psi_f.cos() + c_e * psi_f.sin();
        crate::ocp::problem::surge_drag(&h.vehicle, h.ocp.plant, u_f - u_c)
    }

    /// While Algorithm 3 steers (module docs, obstacles; docs/decisions.md, D65): the entry
    /// played is dropped, and the final leg's solution with it (its time-indexed references
    /// are stale after a detour), the approach then flown as planned from where the vehicle
    /// is; the line of sight is flown until the hand-back.
    fn drop_trajectory(&mut self, m: &Measurement) {
        if self.stage == Stage::FinalLeg {
            self.replan(m);
        }
        self.active = None;
        self.straight_trim = None;
    }

    /// D41's rule on the final straight (docs/decisions.md, D67): the last waypoint, released,
    /// is missed once the vehicle is past it along the straight, outside its circle.
    fn passed_final(&self, p: [f64; 2]) -> bool {
        !self.tracker.held()
            && self.tracker.on_last()
            && self.stage == Stage::OnPlan
            && self
                .approach
                .plan()
                .is_some_and(|a| a.on_final() && a.past_waypoint(p))
    }

    fn set_stage(&mut self, stage: Stage) {
        if self.approach.plan().is_some() {
            self.stage = stage;
        }
    }

    /// Plan the approach afresh from the vehicle's pose and fly it by the line-of-sight law.
    fn replan(&mut self, m: &Measurement) {
        let Some(psi_f) = self.approach.plan().map(|a| a.psi_f) else {
            return;
        };
        let plan = self.plan_from(m, psi_f);
        self.approach.replan(plan);
        self.stage = Stage::OnPlan;
        self.straight_trim = None;
        self.active = self.active.take().filter(|a| a.index.is_some());
    }

    /// The turn-in point while entries or the final leg fly towards it, and the distance the
    /// run's progress is measured by then (to it, plus the final straight).
    fn turn_in_target(&self, m: &Measurement) -> Option<([f64; 2], f64)> {
        let a = self.approach.plan()?;
        if self.stage == Stage::OnPlan {
            return None;
        }
        let t = a.turn_in;
        let d = (t[0] - m.eta[0]).hypot(t[1] - m.eta[1]);
        Some((t, d + a.final_straight().length()))
    }

    /// The step on the plan (module docs): its Dubins path by the line-of-sight law, then the
    /// final straight at `psi_f`; the last waypoint is released on the final straight.
    fn plan_step(
        &mut self,
        m: &Measurement,
        k: usize,
        distance: f64,
        dt: f64,
    ) -> Option<GuidanceStep> {
        let c = self.cfg.route;
        if self.stage != Stage::OnPlan {
            return None;
        }
        let a = self.approach.plan_mut()?;
        let at = a.follow([m.eta[0], m.eta[1]]);
        let correction = self.plan_law.correction(at.track.cross, dt);
        let steer = a.steer(&at, correction, c.cruise_speed, c.final_values.u);
        if at.on_final {
            self.tracker.hold_last(false);
        }
        let wp = self.tracker.waypoints()[k];
        let vertical = match c.plane {
            Plane::ThreeD => {
                let gamma = (wp[2] - m.eta[2]).atan2(at.remaining);
                let (_, w) = algorithm1(gamma, steer.surge, c.heave_speed);
                VerticalRef::Heave(match (at.on_final, c.final_values.w) {
                    (true, Some(w_f)) => w_f,
                    _ => w,
                })
            }
            _ => VerticalRef::Depth(self.hold_depth),
        };
        Some(GuidanceStep {
            refs: References {
                surge: steer.surge,
                sway: steer.sway,
                yaw: YawRef::Heading(steer.heading),
                vertical,
            },
            active: Some(k),
            distance: if self.tracker.held() {
                at.remaining
            } else {
                distance
            },
            feedforward: Feedforward {
                forces: Forces {
                    x: self.straight_trim.filter(|_| at.on_final).unwrap_or(0.0),
                    ..Forces::default()
                },
                planned: false,
                restart: false,
            },
        })
    }

    /// The line of sight to `wp` at the cruise speed.
    fn line_of_sight(&self, m: &Measurement, wp: &[f64; 3]) -> Played {
        let (dx, dy) = (wp[0] - m.eta[0], wp[1] - m.eta[1]);
        Played {
            surge: self.cfg.route.cruise_speed,
            heading: dy.atan2(dx),
            sway: None,
            feedforward: Forces::default(),
        }
    }

    /// Entries (Algorithm 2) or the line of sight towards `wp`, `distance` away; the final
    /// leg's solution while it is active.
    fn entry_or_los(
        &mut self,
        t: f64,
        m: &Measurement,
        k: usize,
        wp: &[f64; 3],
        distance: f64,
    ) -> Played {
        let los = self.line_of_sight(m, wp);
        let los_now = self.los_only || self.avoiding;
        if los_now && self.active.as_ref().is_none_or(|a| a.index.is_some()) {
            return los;
        }
        match self.play(t) {
            Some(r) => r,
            None => {
                self.active = None;
                self.select(t, m, k, wp, distance);
                self.play(t).unwrap_or(los)
            }
        }
    }
}

impl Guidance for OcGuidance<'_> {
    fn update(&mut self, t: f64, m: &Measurement) -> GuidanceStep {
        let dt = self.t_last.map_or(0.0, |t0| t - t0);
        self.t_last = Some(t);
        let pos = [m.eta[0], m.eta[1], m.eta[2]];
        if self.aims.is_empty() {
            self.set_aims([pos[0], pos[1]]);
        }
        let mut distance = self.tracker.advance(t, m);
        if self.passed_final([pos[0], pos[1]]) {
            self.tracker.pass(t);
            distance = self.tracker.advance(t, m);
        }
        let active = self.tracker.active();
        self.new_waypoint(active);
        let Some(k) = active else {
            return GuidanceStep::finished(m);
        };
        self.start_approach(t, m);
        if self.avoiding {
            self.drop_trajectory(m);
        }
        self.advance_approach(t, m);
        if let Some(step) = self.plan_step(m, k, distance, dt) {
            return step;
        }
        let mut wp = self.aims[k];
        let (mut target_distance, mut reported) = (distance, distance);
        if let Some((turn_in, progress)) = self.turn_in_target(m) {
            wp = [turn_in[0], turn_in[1], wp[2]];
            target_distance = (turn_in[0] - pos[0]).hypot(turn_in[1] - pos[1]);
            reported = progress;
        }
        let c = self.cfg.route;
        let (dx, dy, dz) = (wp[0] - pos[0], wp[1] - pos[1], wp[2] - pos[2]);
        // Without a planned approach, the final values apply near the last waypoint as in LOS
        // guidance (u_f, and w_f in the pitch plane and 3D), flown on the line of sight.
        let final_values =
            self.approach.plan().is_none() && self.tracker.on_last() && distance < c.final_radius;
        let played = if final_values {
            self.active = None;
            self.line_of_sight(m, &wp)
        } else {
            self.entry_or_los(t, m, k, &wp, target_distance)
        };
        let mut surge = played.surge;
        let vertical = match c.plane {
            Plane::Yaw => VerticalRef::Depth(self.hold_depth),
            Plane::Pitch | Plane::ThreeD => {
                let (u, w) = algorithm1(dz.atan2(dx.hypot(dy)), c.cruise_speed, c.heave_speed);
                if c.plane == Plane::Pitch {
                    surge = u;
                }
                VerticalRef::Heave(w)
            }
        };
        let mut refs = References {
            surge,
            sway: played.sway,
            yaw: YawRef::Heading(played.heading),
            vertical,
        };
        if final_values {
            c.final_values.without_heading().apply(&mut refs, c.plane);
        }
        GuidanceStep {
            refs,
            active: Some(k),
            distance: reported,
            feedforward: Feedforward {
                forces: played.feedforward,
                planned: played.sway.is_some(),
                restart: std::mem::take(&mut self.restart) && played.sway.is_some(),
            },
        }
    }

    fn outcomes(&self) -> &[WaypointOutcome] {
        self.tracker.outcomes()
    }

    /// While Algorithm 3 steers no trajectory is played (docs/decisions.md, D65); at the
    /// hand-back an entry is selected afresh, the stall test starts again (a detour is no lack
    /// of progress) and a final approach is planned afresh from where the vehicle is.
    fn avoiding(&mut self, active: bool) {
        if self.approach.avoiding(active) {
            self.selections.clear();
            self.rejoin |= self.approach.plan().is_some();
        }
        self.avoiding = active;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::guidance::route::FinalValues;
    use nalgebra::Vector6;

    /// One waypoint 50 m north with `psi_f = 0`, `rho = 2 m`: the final straight runs from
    /// (46.2, 0) to (50, 0) (`rho + 3 s` at 0.6 m/s).
    fn guidance() -> OcGuidance<'static> {
        let db = crate::db::embedded::default_database().unwrap();
        let route = RouteConfig {
            plane: Plane::Yaw,
            rho: 2.0,
            rho_max: 4.0,
            final_radius: 4.0,
            cruise_speed: 0.6,
            heave_speed: 0.4,
            final_values: FinalValues {
                psi: Some(0.0),
                ..FinalValues::default()
            },
        };
        let cfg = OcConfig {
            route,
            kappa: DEFAULT_DISTANCE_KAPPA,
            max_entries: DEFAULT_MAX_ENTRIES,
            stall_progress: DEFAULT_STALL_PROGRESS,
            final_approach: DEFAULT_FINAL_APPROACH,
            aim_fraction: crate::guidance::aim::DEFAULT_AIM_FRACTION,
            accelerate_on_los: true,
            current: [0.0; 3],
        };
        let mut g = OcGuidance::new(cfg, Lookup::new(db).unwrap(), vec![[50.0, 0.0, 5.0]], 5.0);
        g.update(0.0, &at(0.0, 0.0));
        assert!(g.approach.plan().is_some() && g.stage == Stage::ToTurnIn);
        g
    }

    fn at(x: f64, y: f64) -> Measurement {
        Measurement {
            eta: Vector6::new(x, y, 5.0, 0.0, 0.0, 0.0),
            nu: Vector6::new(0.6, 0.0, 0.0, 0.0, 0.0, 0.0),
        }
    }

    /// D66: a final leg that ends within `rho / 2` of the final straight (or inside the
    /// circle) goes on the straight; one that ends farther beside it, or past the waypoint
    /// outside the circle, is planned afresh from there, and says so.
    #[test]
    fn a_final_leg_ending_off_the_final_straight_is_planned_afresh() {
        for (x, y, on) in [
            (46.0, 0.9, true),
            (49.0, -1.5, true),
            (46.0, 1.1, false),
            (46.0, -4.9, false),
            (53.0, 0.2, false),
        ] {
            let mut g = guidance();
            g.stage = Stage::FinalLeg;
            g.end_final_leg(100.0, &at(x, y));
            let plan = g.approach.plan().unwrap();
            assert_eq!(g.stage, Stage::OnPlan, "({x}, {y})");
            assert_eq!(plan.on_final(), on, "({x}, {y})");
            if !on {
                let start = plan.segments[0].track([x, y]);
                assert!(start.along.abs() < 1e-9 && start.cross.abs() < 1e-9);
                assert!(g
                    .fallbacks()
                    .last()
                    .unwrap()
                    .contains("planned approach afresh"));
            }
        }
    }

    /// D154: the final straight's surge trim holds `u_f` through the water: a current along
    /// `psi_f` takes its speed off the drag's, one across it changes nothing, one against adds.
    #[test]
    fn the_final_straight_trims_the_drag_at_the_speed_through_the_water() {
        let drag = |u: f64| {
            let g = guidance();
            let h = g.lookup.header();
            crate::ocp::problem::surge_drag(&h.vehicle, h.ocp.plant, u)
        };
        for (current, u_r) in [
            ([0.0, 0.0, 0.0], 0.6),
            ([0.2, 0.0, 0.0], 0.4),
            ([-0.2, 0.0, 0.0], 0.8),
            ([0.0, 0.3, 0.0], 0.6),
        ] {
            let mut g = guidance();
            g.cfg.current = current;
            let (got, want) = (g.straight_trim(), drag(u_r));
            assert!(
                want > 0.0 && (got - want).abs() < 1e-12,
                "{current:?}: {got} N against {want} N"
            );
        }
    }

    /// D67: on the final straight, the released last waypoint is missed once the vehicle is
    /// past it outside its circle (here 4.5 m beside it, beyond `rho_max`), and not before.
    #[test]
    fn the_last_waypoint_passed_on_the_final_straight_is_missed() {
        let mut g = guidance();
        g.approach.plan_mut().unwrap().skip_to_final();
        g.stage = Stage::OnPlan;
        g.tracker.hold_last(false);
        let before = g.update(10.0, &at(49.0, 4.5));
        assert_eq!(before.active, Some(0));
        assert_eq!(g.outcomes()[0], WaypointOutcome::Pending);
        let after = g.update(10.5, &at(50.1, 4.5));
        assert!(after.done());
        assert!(
            matches!(g.outcomes()[0], WaypointOutcome::Missed { t, .. } if t == 10.5),
            "{:?}",
            g.outcomes()
        );
    }
}
