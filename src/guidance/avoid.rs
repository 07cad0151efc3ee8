//! Real-time obstacle avoidance, Algorithm 3 (Sec 5.5), as a [`Guidance`] wrapper around any
//! other guidance (LOS, OC, ...).
//!
//! The wrapped guidance runs at every control step, so its waypoint bookkeeping (acceptance,
//! Eq 5.3; missed waypoints, Eq 5.4) and its speed and vertical references are always in
//! force. Algorithm 3 overrides the heading reference while it is engaged, and a played
//! trajectory's sway speed and feed-forward with it ("While avoiding" below).
//!
//! ## Decisions
//!
//! The mission runner delivers a forward-looking sonar scan ([`crate::world::sonar`]) every
//! [`AvoidConfig::period_s`] (1 s by default) through [`Guidance::sense`]; at the next control
//! step the wrapper takes one decision of Algorithm 3, with `alpha` the LOS angle to the
//! active waypoint (Eq 5.1-5.2) and the **signed** heading error `phi = wrap(psi - alpha)`
//! (docs/decisions.md, D9: the printed `phi = |psi - alpha|` can never satisfy the algorithm's own
//! `phi < -5` branch):
//!
//! ```text
//! if an obstacle is detected:                 (a return in the scan)
//!     nearest return to starboard (right):    psi = psi - 5 deg    (turn to port)
//!     nearest return to port (left):          psi = psi + 5 deg    (turn to starboard)
//!     dead ahead:                             psi = psi - 5 deg    (turn to port)
//! else if avoiding (a heading error remains):
//!     phi >  5 deg:                           psi = psi - 5 deg
//!     phi < -5 deg:                           psi = psi + 5 deg
//!     otherwise:                              psi = alpha, hand back to the wrapped guidance
//! ```
//!
//! Here `psi` is the heading *reference* the wrapper holds; it starts at the measured heading
//! when an obstacle first appears. 5 deg per 1 s period is 5 deg/s on average; the heading
//! autopilot follows each step within the period (measured: within 0.07 deg of the reference
//! before the next step, peak yaw rate 7.5 deg/s), so the reference does not run away from the
//! vehicle. "Dead ahead" is a nearest return within
//! [`AvoidConfig::ahead_deg`] of the bow.
//!
//! The wrapper's step-wise return applies only after an avoidance: while no obstacle has been
//! seen, the wrapped guidance steers on its own (its heading reference passes through), so a
//! wrapped OC guidance flies its optimal entries until the sonar sees something. While
//! avoiding, the heading is Algorithm 3's; on hand-back the wrapped guidance's heading (for
//! LOS: `alpha`) takes over again.
//!
//! ## While avoiding: the heading alone (docs/decisions.md, D65)
//!
//! Algorithm 3 steers by the heading reference. A guidance that plays a planned trajectory
//! (WPG-OC's database entries and final leg, a mission plan's legs: time-indexed surge, sway
//! and heading references with the planned thrusts as feed-forward forces,
//! [`crate::control::Feedforward::planned`]) would otherwise go on pushing the vehicle along the
//! trajectory's sway speed and forces while its heading is Algorithm 3's: in the traced
//! collisions the vehicle slid sideways at 0.2-0.3 m/s into the rock its bow pointed away from.
//! So while Algorithm 3 steers, a planned step loses its sway reference and its feed-forward
//! ([`steer_by_heading`]), whatever the guidance; and the guidance learns through
//! [`Guidance::avoiding`] that it should drop the trajectory and fly the line of sight until
//! the hand-back (WPG-OC selects a fresh entry from where the vehicle is then). A feedback
//! guidance's sway reference (LOS's lateral hold on a final straight) is kept.
//!
//! ## Holding a clear heading (docs/decisions.md, D128)
//!
//! A return is in the way when it lies within [`AvoidConfig::near_m`] of the vehicle, or within
//! [`AvoidConfig::corridor_m`] of the line ahead along the heading or along the line of sight to
//! the waypoint. Once Algorithm 3 has turned (avoiding or returning), a return that is in the way
//! of the line of sight only, not of the heading, holds the heading reference: the vehicle goes on
//! along the clear heading until the line of sight clears too, then returns in steps. Turning on
//! while the heading is already clear only widens the detour, and at a mission's fixed time a
//! longer path is flown faster, at a power that grows with the cube of the speed. For the same
//! reason the held heading steps towards the line of sight whenever the corridor along the
//! stepped heading is clear too (docs/decisions.md, D163): a heading that Algorithm 3 took up
//! in a turn (the vehicle still turning onto the next leg when the sonar first sees the rock)
//! is not held far off the leg, and the vehicle passes the rock along the clear heading nearest
//! the line of sight.
//!
//! ## What it remembers (docs/decisions.md, D165)
//!
//! The fan sees 45 deg either side of the bow, so a rock that is being passed leaves it while
//! it is still a few metres abeam; a current that sets the vehicle sideways then carries it
//! onto a rock the last scan no longer shows. So the wrapper remembers the returns of earlier
//! scans ([`ReturnMemory`]: points fixed in the north-east plane, one per 0.25 m cell,
//! forgotten beyond [`AvoidConfig::memory_m`]). Remembered returns count in the corridors, not
//! in [`AvoidConfig::near_m`] (the fan's: a rock abeam within it is no reason to turn further).
//! A step back towards the line of sight is taken only where the corridor along the stepped
//! heading is clear of what is remembered too, and the hand-back only where the wrapped
//! guidance's own heading is clear: otherwise the heading is held. `memory_m = 0` decides on
//! the last scan alone.
//!
//! ## Planned detours (docs/decisions.md, D171)
//!
//! Algorithm 3's detour is a heading stepped 5 deg a second: it goes round a rock, but not for
//! energy, and a guidance that flies a plan then re-plans the rest of its leg from wherever the
//! detour left it. So the wrapper also keeps a chart: the returns of earlier scans kept while
//! they are within [`CHART_REACH_M`] of the vehicle, and one circle fitted to each group of them
//! ([`fit_circles`]). At a decision at which a return is in the way, the wrapped guidance is
//! offered the chart ([`Guidance::keeps_clear`]); if its own path ahead keeps clear of it
//! (planned round it if need be: the plan guidance plans the rest of its leg round the circles,
//! [`super::plan`]), Algorithm 3 does not steer, and an avoidance under way hands back. Otherwise,
//! and always for a guidance that does not plan its detours (LOS, WPG-OC), Algorithm 3 decides
//! as below. [`AvoidConfig::plan_detours`] `= false` leaves every detour to Algorithm 3.
//!
//! ## What counts as detected (docs/decisions.md, D18)
//!
//! Any return in the scan, as in the thesis ("any object inside sonar beam area is detected"),
//! with one documented departure: by default ([`AvoidConfig::ignore_beyond_waypoint`]) returns
//! farther than the active waypoint are ignored, since an obstacle behind the waypoint is not in
//! the way to it (without this a final point 5 m in front of a wall could never be
//! approached).

mod chart;
mod memory;

pub use chart::{fit_circles, LINK_M, MAX_FIT_RADIUS_M};
pub use memory::{ReturnMemory, CELL_M};

use super::{Guidance, GuidanceStep, WaypointOutcome};
use crate::control::{Feedforward, Measurement, YawRef};
use crate::input::{check_interval, InputError, Validate};
use crate::vehicle::kinematics::wrap_pi;
use crate::world::sonar::{Return, Scan};
use serde::{Deserialize, Serialize};

/// Settings of Algorithm 3, a scenario's `[avoidance]` table.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AvoidConfig {
    /// Wrap the guidance in Algorithm 3 when the scenario has obstacles (default true);
    /// `false` flies the plain guidance (which then may collide).
    pub enabled: bool,
    /// Heading step per decision (deg): 5 in Algorithm 3.
    pub step_deg: f64,
    /// Decision period = sonar scan period (s).
    pub period_s: f64,
    /// A nearest return within this angle of the bow is "dead ahead" (deg).
    pub ahead_deg: f64,
    /// Ignore returns farther than the active waypoint (see the module docs).
    pub ignore_beyond_waypoint: bool,
    /// Half-width of the corridors along the heading and the line of sight to the active
    /// waypoint in which a return is in the way (m; module docs).
    pub corridor_m: f64,
    /// Range within which any return in the beam is in the way (m; module docs).
    pub near_m: f64,
    /// Returns of earlier scans are remembered while they are within this distance of the
    /// vehicle (m; module docs, "What it remembers"); 0 decides on the last scan alone.
    pub memory_m: f64,
    /// Offer the wrapped guidance the chart of what the sonar has seen, so that a guidance
    /// that plans its detours goes round on its own path (default true; module docs,
    /// "Planned detours"); `false` leaves every detour to Algorithm 3.
    pub plan_detours: bool,
}

/// Returns are kept in the chart of planned detours while they are within this distance of
/// the vehicle (m; module docs, "Planned detours"): twice the sonar's default 30 m range, so
/// that a rock seen at the edge of the fan is still charted when it is passed.
pub const CHART_REACH_M: f64 = 60.0;

impl Default for AvoidConfig {
    /// Algorithm 3's 5 deg steps, one decision per second, dead ahead within 0.5 deg (half the
    /// default sonar ray spacing), returns beyond the active waypoint ignored.
    fn default() -> Self {
        Self {
            enabled: true,
            step_deg: 5.0,
            period_s: 1.0,
            ahead_deg: 0.5,
            ignore_beyond_waypoint: true,
            corridor_m: 3.0,
            near_m: 8.0,
            memory_m: 15.0,
            plan_detours: true,
        }
    }
}

impl Validate for AvoidConfig {
    /// Check the fields: `0.001 <= step_deg <= 90`, `0.01 <= period_s <= 60`,
    /// `0 <= ahead_deg <= 90`, `0 <= corridor_m, near_m, memory_m <= 1000`; the field is
    /// relative to the table.
    fn validate(&self) -> Result<(), InputError> {
        check_interval("step_deg", self.step_deg, 1e-3, 90.0, false)?;
        check_interval("period_s", self.period_s, 0.01, 60.0, false)?;
        check_interval("ahead_deg", self.ahead_deg, 0.0, 90.0, false)?;
        check_interval("corridor_m", self.corridor_m, 0.0, 1000.0, false)?;
        check_interval("near_m", self.near_m, 0.0, 1000.0, false)?;
        check_interval("memory_m", self.memory_m, 0.0, 1000.0, false)
    }
}

/// What Algorithm 3 is doing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum AvoidMode {
    /// The wrapped guidance steers.
    Following,
    /// An obstacle is in the beam: turning away from it.
    Avoiding,
    /// The beam is clear: stepping the heading back towards the LOS angle.
    Returning,
}

/// One avoidance episode: from the first detection to the hand-back.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Episode {
    /// First detection (s).
    pub start: f64,
    /// Hand-back (s); `None` if the run ended while avoiding.
    pub end: Option<f64>,
    /// The active waypoint at the first detection.
    pub waypoint: usize,
}

/// Algorithm 3 around the guidance `G` (see the module docs).
#[derive(Debug, Clone)]
pub struct Avoid<G> {
    inner: G,
    cfg: AvoidConfig,
    waypoints: Vec<[f64; 3]>,
    mode: AvoidMode,
    psi_ref: f64,
    scan: Scan,
    memory: ReturnMemory,
    chart: ReturnMemory,
    fresh: bool,
    episodes: Vec<Episode>,
    decisions: usize,
    cleared: usize,
}

/// Where the vehicle is at a decision: north, east (m) and the measured heading `psi` (rad).
#[derive(Debug, Clone, Copy)]
struct Pose {
    n: f64,
    e: f64,
    psi: f64,
}

impl<G: Guidance> Avoid<G> {
    /// Wrap `inner`, which flies `waypoints` (NED; the LOS angle `alpha` is taken to the one
    /// `inner` reports active).
    pub fn new(inner: G, waypoints: Vec<[f64; 3]>, cfg: AvoidConfig) -> Self {
        Self {
            inner,
            cfg,
            waypoints,
            mode: AvoidMode::Following,
            psi_ref: 0.0,
            scan: Scan::default(),
            memory: ReturnMemory::default(),
            chart: ReturnMemory::default(),
            fresh: false,
            episodes: Vec::new(),
            decisions: 0,
            cleared: 0,
        }
    }

    /// The wrapped guidance.
    pub fn inner(&self) -> &G {
        &self.inner
    }

    /// Unwrap the wrapped guidance (e.g. to read an OC guidance's entry log after a run).
    pub fn into_inner(self) -> G {
        self.inner
    }

    /// The settings.
    pub fn config(&self) -> &AvoidConfig {
        &self.cfg
    }

    /// The current mode.
    pub fn mode(&self) -> AvoidMode {
        self.mode
    }

    /// The avoidance episodes so far.
    pub fn episodes(&self) -> &[Episode] {
        &self.episodes
    }

    /// Number of heading steps taken (avoiding or returning).
    pub fn decisions(&self) -> usize {
        self.decisions
    }

    /// Number of decisions at which a return was in the way and the wrapped guidance's own
    /// path kept clear of the chart (module docs, "Planned detours").
    pub fn cleared(&self) -> usize {
        self.cleared
    }

    /// The obstacles charted so far: one circle per group of the returns kept within
    /// [`CHART_REACH_M`] (module docs, "Planned detours").
    pub fn charted(&self) -> Vec<crate::world::Obstacle> {
        fit_circles(&self.chart.points().collect::<Vec<_>>())
    }

    /// Whether the wrapped guidance's path ahead keeps clear of the chart at `t` with the
    /// measurement `m`, where [`AvoidConfig::plan_detours`] holds (module docs, "Planned
    /// detours").
    fn inner_keeps_clear(&mut self, t: f64, m: &Measurement) -> bool {
        if !self.cfg.plan_detours {
            return false;
        }
        let chart = self.charted();
        let clear = self.inner.keeps_clear(t, m, &chart);
        self.cleared += usize::from(clear);
        clear
    }

    /// The nearest known return (nearer than `limit` with
    /// [`AvoidConfig::ignore_beyond_waypoint`]), when any is in the way (module docs, "What
    /// counts as detected", "What it remembers"): a return of the last scan within
    /// [`AvoidConfig::near_m`] of the vehicle, or a return of the last scan or of the memory
    /// within [`AvoidConfig::corridor_m`] of the line ahead along the heading or along the line
    /// of sight `alpha`; and whether one is in the way of the heading, not only of the line of
    /// sight.
    fn threat(&self, limit: f64, at: Pose, alpha: f64) -> Option<(Return, bool)> {
        let near = self.seen(limit).any(|r| r.range < self.cfg.near_m);
        let heading = near || self.in_way(limit, at, at.psi);
        if !heading && !self.in_way(limit, at, alpha) {
            return None;
        }
        let nearest = self
            .known(limit, at)
            .min_by(|a, b| a.range.total_cmp(&b.range))?;
        Some((nearest, heading))
    }

    /// `limit` where [`AvoidConfig::ignore_beyond_waypoint`] holds, else no limit.
    fn reach(&self, limit: f64) -> f64 {
        if self.cfg.ignore_beyond_waypoint {
            limit
        } else {
            f64::INFINITY
        }
    }

    /// The returns of the last scan nearer than `limit` (m; every return without
    /// [`AvoidConfig::ignore_beyond_waypoint`]).
    fn seen(&self, limit: f64) -> impl Iterator<Item = &Return> + Clone {
        let limit = self.reach(limit);
        self.scan.returns.iter().filter(move |r| r.range < limit)
    }

    /// The returns of the last scan and of the memory, as seen from `at`, nearer than `limit`
    /// (as [`Self::seen`]).
    fn known(&self, limit: f64, at: Pose) -> impl Iterator<Item = Return> + '_ {
        let limit = self.reach(limit);
        let remembered = self.memory.seen_from(at.n, at.e, at.psi);
        self.scan
            .returns
            .iter()
            .copied()
            .chain(remembered)
            .filter(move |r| r.range < limit)
    }

    /// Whether a known return nearer than `limit` lies in the corridor along `dir` from `at`.
    fn in_way(&self, limit: f64, at: Pose, dir: f64) -> bool {
        self.known(limit, at)
            .any(|r| self.in_corridor(&r, at.psi, dir))
    }

    /// Whether return `r` (its bearing from the bow at the measured heading `psi`) lies ahead
    /// of the vehicle within [`AvoidConfig::corridor_m`] of the line along the direction `dir`.
    fn in_corridor(&self, r: &Return, psi: f64, dir: f64) -> bool {
        let off = psi + r.bearing - dir;
        r.range * off.cos() > 0.0 && (r.range * off.sin()).abs() < self.cfg.corridor_m
    }

    /// The held heading one step nearer the line of sight `alpha`, if the corridor along it is
    /// clear of every known return nearer than `limit` (module docs, "Holding a clear heading",
    /// "What it remembers").
    fn clear_step_towards(&self, limit: f64, at: Pose, alpha: f64) -> Option<f64> {
        let step = self.cfg.step_deg.to_radians();
        let phi = wrap_pi(self.psi_ref - alpha);
        if phi.abs() <= step {
            return None;
        }
        let next = wrap_pi(self.psi_ref - step * phi.signum());
        let clear = !self.in_way(limit, at, next);
        clear.then_some(next)
    }

    /// Take in the last scan at the decision from `at`: its returns added to the memory, those
    /// beyond [`AvoidConfig::memory_m`] forgotten.
    fn observe(&mut self, at: Pose) {
        self.memory.add(&self.scan, at.n, at.e, at.psi);
        self.memory.forget_beyond(at.n, at.e, self.cfg.memory_m);
        if self.cfg.plan_detours {
            self.chart.add(&self.scan, at.n, at.e, at.psi);
            self.chart.forget_beyond(at.n, at.e, CHART_REACH_M);
        }
    }

    /// One decision of Algorithm 3 at time `t` from `at` (measured as `m`), with the LOS angle
    /// `alpha` and distance `dist` to the active waypoint `k`, and the wrapped guidance's
    /// heading reference `inner` (if it steers by heading).
    fn decide(
        &mut self,
        (t, m): (f64, &Measurement),
        at: Pose,
        (alpha, dist, k): (f64, f64, usize),
        inner: Option<f64>,
    ) {
        self.observe(at);
        let step = self.cfg.step_deg.to_radians();
        let threat = self.threat(dist, at, alpha);
        if threat.is_some() && self.inner_keeps_clear(t, m) {
            // The wrapped guidance goes round on its own path (module docs, "Planned detours").
            if self.mode != AvoidMode::Following {
                self.hand_back(t);
            }
            return;
        }
        if let Some((_, false)) = threat {
            if self.mode != AvoidMode::Following {
                // The heading is clear, the line of sight is not: hold the heading, or step it
                // towards the line of sight where that heading is clear too (module docs,
                // "Holding a clear heading").
                if let Some(next) = self.clear_step_towards(dist, at, alpha) {
                    self.psi_ref = next;
                    self.decisions += 1;
                }
                self.mode = AvoidMode::Avoiding;
                return;
            }
        }
        if let Some((r, _)) = threat {
            if self.mode == AvoidMode::Following {
                self.psi_ref = at.psi;
                self.episodes.push(Episode {
                    start: t,
                    end: None,
                    waypoint: k,
                });
            }
            let ahead = self.cfg.ahead_deg.to_radians();
            // Right (starboard, positive bearing) -> psi - 5; left -> psi + 5; ahead -> psi - 5.
            let turn = if r.bearing < -ahead { step } else { -step };
            self.psi_ref = wrap_pi(self.psi_ref + turn);
            self.mode = AvoidMode::Avoiding;
            self.decisions += 1;
        } else if self.mode != AvoidMode::Following {
            // The way is clear: step back towards the line of sight where the stepped
            // heading's corridors are clear of what is remembered too, else hold; within a
            // step of it, hand back once the wrapped guidance's own heading is clear too.
            if wrap_pi(self.psi_ref - alpha).abs() > step {
                if let Some(next) = self.clear_step_towards(dist, at, alpha) {
                    self.psi_ref = next;
                    self.decisions += 1;
                }
                self.mode = AvoidMode::Returning;
            } else {
                self.psi_ref = alpha;
                if inner.is_some_and(|h| self.in_way(dist, at, h)) {
                    self.mode = AvoidMode::Returning;
                } else {
                    self.hand_back(t);
                }
            }
        }
    }

    fn hand_back(&mut self, t: f64) {
        self.mode = AvoidMode::Following;
        if let Some(e) = self.episodes.last_mut() {
            if e.end.is_none() {
                e.end = Some(t);
            }
        }
    }
}

/// Algorithm 3's heading `psi_ref` in the step `g` (module docs, "While avoiding"): the heading
/// reference replaced, and a played trajectory's sway speed and feed-forward forces dropped.
pub fn steer_by_heading(g: &mut GuidanceStep, psi_ref: f64) {
    g.refs.yaw = YawRef::Heading(psi_ref);
    if g.feedforward.planned {
        g.refs.sway = None;
        g.feedforward = Feedforward::default();
    }
}

impl<G: Guidance> Guidance for Avoid<G> {
    fn update(&mut self, t: f64, m: &Measurement) -> GuidanceStep {
        self.inner
            .avoiding(self.cfg.enabled && self.mode != AvoidMode::Following);
        let mut g = self.inner.update(t, m);
        let fresh = std::mem::take(&mut self.fresh);
        let Some(k) = g.active else {
            if self.mode != AvoidMode::Following {
                self.hand_back(t);
            }
            return g;
        };
        if !self.cfg.enabled {
            return g;
        }
        if fresh {
            if let Some(wp) = self.waypoints.get(k) {
                let (dx, dy) = (wp[0] - m.eta[0], wp[1] - m.eta[1]);
                if dx.is_finite() && dy.is_finite() && m.eta[5].is_finite() {
                    let at = Pose {
                        n: m.eta[0],
                        e: m.eta[1],
                        psi: m.eta[5],
                    };
                    let inner = match g.refs.yaw {
                        YawRef::Heading(h) => Some(h),
                        YawRef::Rate(_) => None,
                    };
                    self.decide((t, m), at, (dy.atan2(dx), dx.hypot(dy), k), inner);
                }
            }
        }
        if self.mode != AvoidMode::Following {
            steer_by_heading(&mut g, self.psi_ref);
        }
        g
    }

    fn outcomes(&self) -> &[WaypointOutcome] {
        self.inner.outcomes()
    }

    fn detouring(&self) -> bool {
        self.cfg.enabled && self.mode != AvoidMode::Following
    }

    fn sense(&mut self, scan: &Scan) {
        self.scan.t = scan.t;
        self.scan.returns.clone_from(&scan.returns);
        self.fresh = true;
        self.inner.sense(scan);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::{References, VerticalRef};
    use crate::guidance::{Plane, WaypointTracker};
    use nalgebra::Vector6;

    /// LOS-like stand-in: heading to the waypoint, 0.7 m/s.
    struct Los(WaypointTracker);

    impl Guidance for Los {
        fn update(&mut self, t: f64, m: &Measurement) -> GuidanceStep {
            let p = [m.eta[0], m.eta[1], m.eta[2]];
            let d = self.0.update(t, &p);
            let a = self.0.active();
            let wp = a.map_or([0.0; 3], |k| self.0.waypoints()[k]);
            GuidanceStep {
                refs: References {
                    surge: 0.7,
                    sway: None,
                    yaw: YawRef::Heading((wp[1] - p[1]).atan2(wp[0] - p[0])),
                    vertical: VerticalRef::Depth(p[2]),
                },
                active: a,
                distance: d,
                feedforward: crate::control::Feedforward::default(),
            }
        }
        fn outcomes(&self) -> &[WaypointOutcome] {
            self.0.outcomes()
        }
    }

    /// A wrapped guidance that steers a fixed heading (a planned leg's), 0.7 m/s.
    struct Steer(WaypointTracker, f64);

    impl Guidance for Steer {
        fn update(&mut self, t: f64, m: &Measurement) -> GuidanceStep {
            let d = self.0.update(t, &[m.eta[0], m.eta[1], m.eta[2]]);
            GuidanceStep {
                refs: References {
                    surge: 0.7,
                    sway: None,
                    yaw: YawRef::Heading(self.1),
                    vertical: VerticalRef::Depth(m.eta[2]),
                },
                active: self.0.active(),
                distance: d,
                feedforward: crate::control::Feedforward::default(),
            }
        }
        fn outcomes(&self) -> &[WaypointOutcome] {
            self.0.outcomes()
        }
    }

    /// A wrapped guidance that goes round on its own path if `clears` (a plan guidance with
    /// a planned detour), and notes the charts it is offered.
    struct Planner(Los, bool, Vec<Vec<crate::world::Obstacle>>);

    impl Guidance for Planner {
        fn update(&mut self, t: f64, m: &Measurement) -> GuidanceStep {
            self.0.update(t, m)
        }
        fn outcomes(&self) -> &[WaypointOutcome] {
            self.0.outcomes()
        }
        fn keeps_clear(&mut self, _t: f64, _m: &Measurement, o: &[crate::world::Obstacle]) -> bool {
            self.2.push(o.to_vec());
            self.1
        }
    }

    fn planner(clears: bool, plan_detours: bool) -> Avoid<Planner> {
        let wps = vec![[100.0, 0.0, 0.0]];
        let los = Los(WaypointTracker::new(wps.clone(), Plane::Yaw, 1.0, 2.0));
        let cfg = AvoidConfig {
            plan_detours,
            ..AvoidConfig::default()
        };
        Avoid::new(Planner(los, clears, Vec::new()), wps, cfg)
    }

    /// D171: a rock dead ahead, seen as an arc of 21 returns of a 3 m circle 20 m out. A
    /// guidance whose own path keeps clear of the chart is not steered (its heading passes
    /// through, no episode), and is offered the rock as charted (centre and radius within a
    /// millimetre); one whose path does not, or with `plan_detours = false`, is steered by
    /// Algorithm 3 as before. An avoidance under way hands back once the path keeps clear.
    #[test]
    fn a_guidance_that_keeps_clear_of_the_chart_is_not_steered() {
        let arc = Scan {
            t: 0.0,
            returns: (-10..=10)
                .map(|i| {
                    let b = (i as f64 * 0.5f64).to_radians();
                    // The ray at bearing b from the origin meets the circle about (20, 0).
                    let range = 20.0 * b.cos() - (9.0 - (20.0 * b.sin()).powi(2)).sqrt();
                    Return {
                        bearing: b,
                        range,
                        obstacle: 0,
                    }
                })
                .collect(),
        };
        let mut a = planner(true, true);
        a.sense(&arc);
        let g = a.update(0.0, &at(0.0));
        assert_eq!(a.mode(), AvoidMode::Following);
        assert!(heading(&g).abs() < 1e-9, "{}", heading(&g));
        assert!(a.episodes().is_empty());
        assert_eq!(a.cleared(), 1);
        let offered = &a.inner().2[0];
        assert_eq!(offered.len(), 1);
        let (c, r) = offered[0].bounding_circle();
        assert!((c[0] - 20.0).abs() < 1e-3 && c[1].abs() < 1e-3 && (r - 3.0).abs() < 1e-3);
        for (clears, plan_detours) in [(false, true), (true, false)] {
            let mut b = planner(clears, plan_detours);
            b.sense(&arc);
            let g = b.update(0.0, &at(0.0));
            assert_eq!(b.mode(), AvoidMode::Avoiding, "{clears} {plan_detours}");
            assert!((heading(&g) + 5.0).abs() < 1e-9, "{}", heading(&g));
            assert_eq!(b.cleared(), 0);
        }
        // Steered first, then the path keeps clear: handed back at the next decision.
        let mut c = planner(false, true);
        c.sense(&arc);
        c.update(0.0, &at(0.0));
        c.inner.1 = true;
        c.sense(&arc);
        c.update(1.0, &at(-5.0));
        assert_eq!(c.mode(), AvoidMode::Following);
        assert_eq!(c.episodes()[0].end, Some(1.0));
    }

    fn wrapper() -> Avoid<Los> {
        with_config(AvoidConfig::default())
    }

    fn with_config(cfg: AvoidConfig) -> Avoid<Los> {
        let wps = vec![[100.0, 0.0, 0.0]];
        Avoid::new(
            Los(WaypointTracker::new(wps.clone(), Plane::Yaw, 1.0, 2.0)),
            wps,
            cfg,
        )
    }

    /// Algorithm 3 as printed, on the last scan alone (`memory_m = 0`): these tests keep the
    /// vehicle at the origin, where a remembered return would stay ahead.
    fn forgetful() -> Avoid<Los> {
        with_config(AvoidConfig {
            memory_m: 0.0,
            ..AvoidConfig::default()
        })
    }

    fn at(psi_deg: f64) -> Measurement {
        let mut eta = Vector6::zeros();
        eta[5] = psi_deg.to_radians();
        Measurement {
            eta,
            nu: Vector6::zeros(),
        }
    }

    fn scan(bearing_deg: f64, range: f64) -> Scan {
        Scan {
            t: 0.0,
            returns: vec![Return {
                bearing: bearing_deg.to_radians(),
                range,
                obstacle: 0,
            }],
        }
    }

    fn heading(g: &GuidanceStep) -> f64 {
        match g.refs.yaw {
            YawRef::Heading(h) => h.to_degrees(),
            YawRef::Rate(_) => panic!("rate"),
        }
    }

    #[test]
    fn right_turns_left_left_turns_right_ahead_turns_left() {
        for (bearing, expect) in [(10.0, -5.0), (-10.0, 5.0), (0.0, -5.0)] {
            let mut a = wrapper();
            a.sense(&scan(bearing, 10.0));
            let g = a.update(0.0, &at(0.0));
            assert!(
                (heading(&g) - expect).abs() < 1e-9,
                "{bearing}: {}",
                heading(&g)
            );
            assert_eq!(a.mode(), AvoidMode::Avoiding);
            assert!((g.refs.surge - 0.7).abs() < 1e-12, "speed kept");
            // Without a new scan the reference holds.
            let g = a.update(0.01, &at(-2.0));
            assert!((heading(&g) - expect).abs() < 1e-9);
        }
    }

    #[test]
    fn returns_in_steps_with_a_signed_error_then_hands_back() {
        let mut a = forgetful();
        // Turn to starboard three times (obstacle to port): +15 deg.
        for _ in 0..3 {
            a.sense(&scan(-10.0, 10.0));
            a.update(0.0, &at(0.0));
        }
        a.sense(&Scan::default());
        let g = a.update(1.0, &at(15.0));
        // phi = +15 - 0 > 5: psi - 5 = 10.
        assert!((heading(&g) - 10.0).abs() < 1e-9);
        assert_eq!(a.mode(), AvoidMode::Returning);
        a.sense(&Scan::default());
        assert!((heading(&a.update(2.0, &at(10.0))) - 5.0).abs() < 1e-9);
        a.sense(&Scan::default());
        let g = a.update(3.0, &at(5.0));
        assert!(heading(&g).abs() < 1e-9, "within 5 deg: psi = alpha");
        assert_eq!(a.mode(), AvoidMode::Following);
        assert_eq!(a.episodes().len(), 1);
        assert_eq!(a.episodes()[0].end, Some(3.0));

        // Negative error (the branch |psi - alpha| never reaches): steps up.
        let mut b = forgetful();
        for _ in 0..4 {
            b.sense(&scan(10.0, 10.0));
            b.update(0.0, &at(0.0));
        }
        b.sense(&Scan::default());
        assert!((heading(&b.update(1.0, &at(-20.0))) + 15.0).abs() < 1e-9);
    }

    #[test]
    fn only_returns_in_the_way_start_an_avoidance() {
        // 20 m out at the beam's edge: 14 m off the line ahead and off the line of sight.
        let mut a = wrapper();
        a.sense(&scan(45.0, 20.0));
        a.update(0.0, &at(0.0));
        assert_eq!(a.mode(), AvoidMode::Following);
        // The same bearing within the near range is in the way.
        a.sense(&scan(45.0, 7.0));
        a.update(1.0, &at(0.0));
        assert_eq!(a.mode(), AvoidMode::Avoiding);
        // Off the heading but on the line of sight to the waypoint (heading 40 deg, the
        // waypoint due north): in the way.
        let mut b = wrapper();
        b.sense(&scan(-40.0, 20.0));
        b.update(0.0, &at(40.0));
        assert_eq!(b.mode(), AvoidMode::Avoiding);
    }

    /// D163: while only the line of sight is blocked, the held heading steps back towards it
    /// as long as the corridor along the stepped heading stays clear. A return 20 m due north
    /// (on the line of sight to the waypoint) seen at a heading of 40 deg: the first decision
    /// turns to 45 deg; then the heading steps back to 10 deg, the nearest to the line of
    /// sight whose 3 m corridor misses the return (5 deg passes it at 1.7 m), and holds there.
    /// Before D163 it held 45 deg.
    #[test]
    fn the_held_heading_steps_back_towards_the_line_of_sight_where_clear() {
        let mut a = wrapper();
        let mut psi: f64 = 40.0;
        for k in 0..12 {
            // The return stays due north: its bearing from the bow is -psi.
            a.sense(&scan(-psi, 20.0));
            psi = heading(&a.update(k as f64, &at(psi)));
            if k == 0 {
                assert!((psi - 45.0).abs() < 1e-9, "first turn: {psi}");
            }
        }
        assert!((psi - 10.0).abs() < 1e-9, "held at {psi} deg");
        assert_eq!(a.mode(), AvoidMode::Avoiding);
        assert_eq!(a.episodes().len(), 1);
    }

    #[test]
    fn returns_beyond_the_waypoint_are_ignored_by_default() {
        let mut a = wrapper();
        a.sense(&scan(0.0, 150.0));
        a.update(0.0, &at(0.0));
        assert_eq!(a.mode(), AvoidMode::Following);
        let mut b = with_config(AvoidConfig {
            ignore_beyond_waypoint: false,
            ..AvoidConfig::default()
        });
        b.sense(&scan(0.0, 150.0));
        b.update(0.0, &at(0.0));
        assert_eq!(b.mode(), AvoidMode::Avoiding);
    }

    /// While Algorithm 3 steers, a planned step (a played trajectory) keeps its surge speed
    /// and loses its sway speed and feed-forward forces; a feedback step's sway reference (a
    /// lateral hold) is kept. Following, both pass through unchanged.
    #[test]
    fn a_played_trajectory_loses_its_sway_and_feedforward_while_avoiding() {
        let step = |planned: bool| GuidanceStep {
            refs: References {
                surge: 0.4,
                sway: Some(0.25),
                yaw: YawRef::Heading(1.0),
                vertical: VerticalRef::Depth(5.0),
            },
            active: Some(0),
            distance: 10.0,
            feedforward: Feedforward {
                forces: crate::control::Forces {
                    x: 3.0,
                    y: -6.0,
                    z: 0.0,
                    n: 0.5,
                },
                planned,
                restart: false,
            },
        };
        let mut played = step(true);
        steer_by_heading(&mut played, -0.5);
        assert_eq!(played.refs.yaw, YawRef::Heading(-0.5));
        assert_eq!(played.refs.sway, None);
        assert_eq!(played.feedforward, Feedforward::default());
        assert_eq!(played.refs.surge, 0.4);
        let mut held = step(false);
        steer_by_heading(&mut held, -0.5);
        assert_eq!(held.refs.sway, Some(0.25), "a lateral hold is kept");
        assert_eq!(held.feedforward, step(false).feedforward);
    }

    fn at_pose(n: f64, e: f64, psi_deg: f64) -> Measurement {
        let mut m = at(psi_deg);
        (m.eta[0], m.eta[1]) = (n, e);
        m
    }

    /// D165: the hand-back waits until the wrapped guidance's own heading is clear of what is
    /// remembered. The wrapped guidance steers 30 deg (a planned leg) while the waypoint lies
    /// north. A return dead ahead 7 m starts an avoidance; a second one, seen 14.4 m out at the
    /// same time, lies 8 m along the 30 deg line from where the vehicle is when the line of
    /// sight is clear again. With the memory the wrapper holds the line of sight (returning);
    /// on the last scan alone it hands back, and the wrapped guidance turns towards the rock.
    #[test]
    fn the_hand_back_waits_until_the_wrapped_heading_is_clear() {
        for (memory_m, handed_back) in [(15.0, false), (0.0, true)] {
            let wps = vec![[100.0, 0.0, 0.0]];
            let tracker = WaypointTracker::new(wps.clone(), Plane::Yaw, 1.0, 2.0);
            let cfg = AvoidConfig {
                memory_m,
                ..AvoidConfig::default()
            };
            let mut a = Avoid::new(Steer(tracker, 30f64.to_radians()), wps, cfg);
            let two = Scan {
                t: 0.0,
                returns: vec![
                    Return {
                        bearing: 0.0,
                        range: 7.0,
                        obstacle: 0,
                    },
                    Return {
                        bearing: 1f64.to_radians(),
                        range: 14.43,
                        obstacle: 1,
                    },
                ],
            };
            a.sense(&two);
            a.update(0.0, &at(0.0));
            assert_eq!(a.mode(), AvoidMode::Avoiding);
            // Past the first return: clear, one step back to the line of sight, then within a
            // step of it.
            for t in [1.0, 2.0] {
                a.sense(&Scan::default());
                a.update(t, &at_pose(7.5, -4.0, -5.0));
            }
            let following = a.mode() == AvoidMode::Following;
            assert_eq!(following, handed_back, "memory {memory_m}: {:?}", a.mode());
        }
    }

    #[test]
    fn following_passes_the_inner_references_through() {
        let mut a = wrapper();
        let m = at(30.0);
        let g = a.update(0.0, &m);
        a.sense(&Scan::default());
        let g2 = a.update(0.0, &m);
        assert_eq!(g, g2);
        assert!(heading(&g).abs() < 1e-9, "LOS heading to (100, 0)");
    }
}
