//! Flying a mission plan ([`crate::plan`]): each leg's planned trajectory is played as
//! time-indexed references `u(t)`, `psi(t)`, `v(t)` with its planned thrusts as feed-forward
//! forces through the autopilots (planned-heading mode), as WPG-OC plays a database entry
//! (docs/decisions.md, D26), leg after leg.
//!
//! A leg ends when its planned time is over *and* its waypoint has been reached; then the next
//! leg starts. A waypoint reached early does not cut its leg short (the next leg starts from
//! the planned state, at the planned time). A leg whose time is over before its waypoint is
//! reached, with the vehicle within `rho_max` of it, goes on along the next leg's plan on the
//! plan's clock for at most [`LATE_GRACE`] seconds if that path, carried on from where the
//! vehicle is, passes inside the circle: a vehicle a few centimetres behind its reference
//! crosses the circle a moment after the leg's planned end, on the path the plan continues on
//! (docs/decisions.md, D170). Otherwise (beside the path, farther off, no next leg, or longer)
//! it is followed by the line of sight to the waypoint until it is reached (to the waypoint,
//! not to the pass point: just outside the circle the pass point may lie behind), at the leg's
//! planned pace, braking to its planned end speed at the circle ([`late_surge`],
//! docs/decisions.md, D166: at the end speed alone a last leg planned to end nearly at rest
//! stopped short of its waypoint). With final values the last waypoint is held until the last
//! leg's time is over, so that the vehicle arrives on `psi_f` at `u_f` as planned; after it,
//! the planned final heading is flown only where its line leads into the circle
//! ([`late_heading`]).
//!
//! The references carry a position feedback ([`position_feedback`]): the planned trajectory
//! is time-indexed, and the autopilots track speeds and heading, not position, so without it
//! a position error (a current the plan did not model exactly, the EKF's estimate moving at a
//! position fix) would stay or grow. The heading is corrected towards the planned position by
//! a line of sight [`LOOKAHEAD`] ahead on the planned course, the speed by the along-track
//! error.
//!
//! With a re-planner ([`crate::plan::replan`]) the guidance compares the measured state with
//! the played reference at every step and at every waypoint switch, and when it is off by more
//! than the thresholds solves the rest of the leg again from where the vehicle is; the new
//! trajectory is played until it rejoins the plan. Every re-plan, used or not, is logged
//! ([`PlanGuidance::replans`]). While Algorithm 3 steers around an obstacle there are no
//! re-plans, and the speed has no along-track correction: the detour falls behind the plan's
//! clock by its nature, and hurrying after it (0.1 m/s faster, the correction's limit) spends
//! energy that the re-plan at the hand-back, from where the vehicle is, does not need
//! (docs/decisions.md, D127). After the detour the deviation triggers a re-plan. Far off the
//! plan (an obstacle's detour), the rest of the leg is first planned again as the plan's legs
//! are, and a used re-plan is followed by the rest of what it rejoined, so that the next one
//! rejoins what is being flown (docs/decisions.md, D110).
//!
//! Round an obstacle the sonar has seen, the rest of the leg is planned again round the circles
//! that Algorithm 3's wrapper has fitted to the returns, and Algorithm 3 does not steer while
//! the path ahead keeps clear of them ([`detour`], docs/decisions.md, D171).

pub mod detour;

use super::{Guidance, GuidanceStep, Plane, WaypointOutcome, WaypointTracker};
use crate::control::{Feedforward, Forces, Measurement, References, VerticalRef, YawRef};
use crate::ocp::plant::{idx, ReducedModel, NQ};
use crate::ocp::problem::TrajectorySample;
use crate::ocp::solve::sample_at;
use crate::plan::leg::LegSettings;
use crate::plan::leg::LegState;
use crate::plan::replan::{
    fresh_time, replan, Deviation, Fallback, Rejoin, ReplanSettings, Seed, Trigger,
    FRESH_ACCELERATION,
};
use crate::plan::{plan_rest_of_leg, FlownLeg};
use crate::vehicle::thrusters::{ThrusterSet, Thrusts};
use serde::Serialize;

/// Settings of the plan guidance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanConfig {
    /// Circle of acceptance `rho` (m).
    pub rho: f64,
    /// Maximum miss distance `rho_max` (m), Eq 5.4.
    pub rho_max: f64,
    /// Hold the last waypoint until the last leg's time is over (final values asked for).
    pub hold_last: bool,
    /// Whether the last leg ends on a planned heading and speed (`psi_f`, `u_f`).
    pub final_bound: (bool, bool),
    /// Radius (m) of the circle around a leg's planned end a re-plan must end in.
    pub pass_radius: f64,
    /// How far inside the circle of acceptance (m) the plan's pass circle lies: a re-plan to a
    /// leg's end ends within `pass_radius` of a point of that circle or inside it, as the
    /// plan's legs do (docs/decisions.md, D169).
    pub pass_margin: f64,
    /// End heading (rad) and speed (m/s) boxes of a re-plan to an intermediate pass ...
    pub pass_tolerance: (f64, f64),
    /// ... and to the last.
    pub final_tolerance: (f64, f64),
}

/// One re-plan (module docs).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReplanRecord {
    /// Mission time (s).
    #[serde(rename = "t_s")]
    pub t: f64,
    /// The leg (its waypoint).
    pub leg: usize,
    /// Why.
    pub trigger: Trigger,
    /// Position error then (m).
    #[serde(rename = "position_error_m")]
    pub position_error: f64,
    /// Heading error then (deg).
    #[serde(rename = "heading_error_deg")]
    pub heading_error_deg: f64,
    /// Surge speed error then (m/s).
    #[serde(rename = "speed_error_mps")]
    pub speed_error: f64,
    /// Horizon (s).
    #[serde(rename = "horizon_s")]
    pub horizon: f64,
    /// SCP subproblems solved.
    pub subproblems: usize,
    /// Why the plan was kept, if it was.
    pub fallback: Option<Fallback>,
    /// `true` if the rest of the leg was planned again as the plan's legs are, far off it
    /// (docs/decisions.md, D110), not re-planned on the bounded budget.
    pub rest_of_leg: bool,
}

/// What the plan guidance logged over a run.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct PlanLog {
    /// Every re-plan, in order.
    pub replans: Vec<ReplanRecord>,
    /// Legs flown by the line of sight because the plan left them unplanned.
    pub unplanned_legs: Vec<usize>,
}

impl PlanLog {
    /// How many re-plans each trigger made, and how many of them were not used (the plan was
    /// kept), in [`Trigger::ALL`]'s order.
    pub fn counts(&self) -> Vec<(Trigger, usize, usize)> {
        Trigger::ALL
            .iter()
            .map(|&t| {
                let of = self.replans.iter().filter(|r| r.trigger == t);
                let n = of.clone().count();
                (t, n, of.filter(|r| r.fallback.is_some()).count())
            })
            .collect()
    }
}

/// A re-planned stretch and the rest of the reference it rejoins, played to the leg's end.
struct Patch {
    samples: Vec<TrajectorySample>,
    t0: f64,
    time: f64,
}

/// The re-planner of a plan guidance.
pub struct Replanner {
    /// The plant legs are solved on.
    pub model: ReducedModel,
    /// Its settings.
    pub settings: ReplanSettings,
}

/// Beyond this position error (m) a re-plan starts afresh from the vehicle, not from the
/// plan, and may take longer than the plan has left (the leg's end slips).
pub const FRESH_POSITION: f64 = 3.0;

/// Beyond this heading error (rad) a re-plan starts afresh (as [`FRESH_POSITION`]).
pub const FRESH_HEADING: f64 = 30.0 * std::f64::consts::PI / 180.0;

/// How far along the reference (s) a fresh re-plan rejoins it when the leg's end is farther
/// (docs/decisions.md, D110): a fresh re-plan to the end of a leg minutes away, on the
/// re-plan's few intervals and budget, does not converge, and the vehicle is left to the line
/// of sight.
pub const FRESH_REJOIN: f64 = 40.0;

/// The guidance that flies a plan (module docs).
pub struct PlanGuidance {
    cfg: PlanConfig,
    legs: Vec<FlownLeg>,
    tracker: WaypointTracker,
    thrusters: ThrusterSet,
    hold_depth: f64,
    /// The leg being flown, when it started and how far its end has slipped (s).
    leg: usize,
    t_leg: f64,
    slip: f64,
    switched: bool,
    patch: Option<Patch>,
    /// The plan was given up on this leg (a failed re-plan far off it): line of sight.
    lost: bool,
    replanner: Option<Replanner>,
    last_replan: f64,
    replans: Vec<ReplanRecord>,
    avoiding: bool,
    /// Seconds past the current leg's end while it goes on along the next leg's plan
    /// ([`PlanGuidance::overrun`]), and whether it did at the last step.
    late: Option<f64>,
    going_on: bool,
    /// The current leg is late and flown by the line of sight (D170).
    by_sight: bool,
    /// The obstacles charted from the sonar's returns, last offered ([`detour`]).
    charted: Vec<crate::world::Obstacle>,
    /// When a detour last could not be planned (s).
    last_failed_detour: f64,
}

/// Longest time (s) a late leg goes on along the next leg's plan (module docs,
/// docs/decisions.md, D170): a lag of a few centimetres behind the reference is a fraction of a
/// second; a leg later than this is far off its plan and flown by the line of sight.
pub const LATE_GRACE: f64 = 5.0;

/// Lookahead (m) of the position feedback's cross-track correction.
pub const LOOKAHEAD: f64 = 15.0;
/// Gain (1/s) of the position feedback's along-track speed correction.
pub const ALONG_GAIN: f64 = 0.05;
/// Largest heading correction of the position feedback (rad).
pub const MAX_HEADING_CORRECTION: f64 = 20.0 * std::f64::consts::PI / 180.0;
/// Largest speed correction of the position feedback (m/s).
pub const MAX_SPEED_CORRECTION: f64 = 0.1;

/// The heading and speed corrections (rad, m/s) that steer position `p` back onto the planned
/// sample `s` (module docs): `-atan(e_cross / LOOKAHEAD)` on the heading, `-ALONG_GAIN e_along`
/// on the surge speed, in the frame of the planned course `chi = psi + atan2(v, u)`, each
/// saturated.
pub fn position_feedback(s: &TrajectorySample, p: [f64; 2]) -> (f64, f64) {
    let chi = s.pose[3] + s.vel[1].atan2(s.vel[0].max(1e-6));
    let (sn, cs) = chi.sin_cos();
    let e = [p[0] - s.pose[0], p[1] - s.pose[1]];
    let along = e[0] * cs + e[1] * sn;
    let cross = -e[0] * sn + e[1] * cs;
    let dpsi = (-(cross / LOOKAHEAD).atan()).clamp(-MAX_HEADING_CORRECTION, MAX_HEADING_CORRECTION);
    let du = (-ALONG_GAIN * along).clamp(-MAX_SPEED_CORRECTION, MAX_SPEED_CORRECTION);
    (dpsi, du)
}

/// The feed-forward forces of thrust commands `c` (one per thruster of `thrusters`, Eq 4.12):
/// surge and sway forces and the yaw moment (no heave: the depth is held).
pub fn command_forces(thrusters: &ThrusterSet, c: &[f64]) -> Forces {
    Forces {
        z: 0.0,
        ..Forces::of_tau(thrusters.tau(c).as_slice())
    }
}

/// The measured state as a leg's start, with the actual thrusts `thrust` (the guidance does
/// not see them: the played reference's, or the trim thrust).
fn measured_state(m: &Measurement, thrust: Thrusts) -> LegState {
    let mut q = [0.0; NQ];
    (q[idx::X], q[idx::Y], q[idx::PSI]) = (m.eta[0], m.eta[1], m.eta[5]);
    (q[idx::U], q[idx::V], q[idx::R]) = (m.nu[0], m.nu[1], m.nu[5]);
    LegState { q, thrust }
}

impl PlanGuidance {
    /// The guidance over `waypoints` (NED) flying `legs` (one per waypoint, in order) with the
    /// vehicle's thrusters `thrusters` (all of them, in layout order), holding depth `z0`,
    /// re-planning with `replanner` if given.
    pub fn new(
        cfg: PlanConfig,
        legs: Vec<FlownLeg>,
        waypoints: Vec<[f64; 3]>,
        thrusters: ThrusterSet,
        z0: f64,
        replanner: Option<Replanner>,
    ) -> Self {
        let mut tracker = WaypointTracker::new(waypoints, Plane::Yaw, cfg.rho, cfg.rho_max);
        tracker.hold_last(cfg.hold_last);
        Self {
            cfg,
            legs,
            tracker,
            thrusters,
            hold_depth: z0,
            leg: 0,
            t_leg: 0.0,
            slip: 0.0,
            switched: true,
            patch: None,
            lost: false,
            replanner,
            last_replan: f64::NEG_INFINITY,
            replans: Vec::new(),
            avoiding: false,
            late: None,
            going_on: false,
            by_sight: false,
            charted: Vec::new(),
            last_failed_detour: f64::NEG_INFINITY,
        }
    }

    /// The plan's legs.
    pub fn legs(&self) -> &[FlownLeg] {
        &self.legs
    }

    /// Every re-plan, in order.
    pub fn replans(&self) -> &[ReplanRecord] {
        &self.replans
    }

    /// What the guidance logged (the re-plans, the unplanned legs).
    pub fn into_log(self) -> PlanLog {
        PlanLog {
            unplanned_legs: self
                .legs
                .iter()
                .filter(|l| l.samples.is_empty())
                .map(|l| l.waypoint)
                .collect(),
            replans: self.replans,
        }
    }

    /// Whether Eq 5.4's miss of the active waypoint waits (docs/decisions.md, D160): while the
    /// leg to it is planned and its planned time (with its slip) is not over, or not begun (a
    /// waypoint reached before its leg's time is over leaves the vehicle on that leg, on its
    /// way through the turn, with the next waypoint active).
    fn miss_held(&self, t: f64) -> bool {
        let (Some(k), Some(l)) = (self.tracker.active(), self.legs.get(self.leg)) else {
            return false;
        };
        let planned = |j: usize| self.legs.get(j).is_some_and(|l| !l.samples.is_empty());
        if self.lost || !planned(k) {
            return false;
        }
        match l.waypoint.cmp(&k) {
            std::cmp::Ordering::Less => true,
            std::cmp::Ordering::Equal => t - self.t_leg < self.leg_time(),
            std::cmp::Ordering::Greater => false,
        }
    }

    /// The current leg's time with its slip (s).
    fn leg_time(&self) -> f64 {
        self.legs.get(self.leg).map_or(0.0, |l| l.time + self.slip)
    }

    /// Move on to the next leg when this one's time is over and its waypoint reached.
    fn advance_leg(&mut self, t: f64) {
        while let Some(l) = self.legs.get(self.leg) {
            let over = t - self.t_leg >= self.leg_time();
            let reached = self.tracker.active().is_none_or(|k| k > l.waypoint);
            if !(over && reached) || self.leg + 1 >= self.legs.len() {
                break;
            }
            // On time, the next leg starts where the plan has it; late, when the waypoint was
            // reached or missed.
            let done = match self.tracker.outcomes()[l.waypoint] {
                WaypointOutcome::Reached { t: at, .. } | WaypointOutcome::Missed { t: at, .. } => {
                    at
                }
                WaypointOutcome::Pending => t,
            };
            // Gone on along the next leg's plan, that leg is on the plan's clock (D170).
            let end = self.t_leg + self.leg_time();
            self.t_leg = if self.going_on { end } else { end.max(done) };
            self.leg += 1;
            (self.slip, self.patch, self.lost, self.switched) = (0.0, None, false, true);
            (self.late, self.going_on, self.by_sight) = (None, false, false);
        }
    }

    /// The reference at time `t`: the patch while it lasts (then dropped), else as
    /// [`PlanGuidance::reference_at`].
    fn reference(&mut self, t: f64) -> Option<TrajectorySample> {
        if self.patch.as_ref().is_some_and(|p| t - p.t0 >= p.time) {
            self.patch = None;
        }
        self.reference_at(t)
    }

    /// The reference played at time `t` (as of the last update): the patch of a re-plan while
    /// it lasts, else the leg's plan, else while a late leg goes on (module docs,
    /// docs/decisions.md, D170) the next leg's plan; `None` where the line of sight flies:
    /// once the leg's time is over, on an unplanned leg and once the plan is given up.
    pub fn reference_at(&self, t: f64) -> Option<TrajectorySample> {
        if let Some(p) = self.patch.as_ref().filter(|p| t - p.t0 < p.time) {
            return Some(sample_at(&p.samples, t - p.t0));
        }
        let l = self.legs.get(self.leg)?;
        let e = t - self.t_leg;
        if !self.lost && !l.samples.is_empty() && e < l.time {
            return Some(l.at(e));
        }
        let late = self.late?;
        Some(self.legs[self.leg + 1].at(late))
    }

    /// How long (s) past its planned end (with its slip) the current leg has gone on along
    /// the next leg's plan (module docs, docs/decisions.md, D170), `None` unless: it is over,
    /// by less than [`LATE_GRACE`], its waypoint is still to be reached with the vehicle at
    /// `distance < rho_max` of it, it and the next leg are planned, the plan is not given up
    /// on it, the line of sight has not taken over, and the next leg's plan carried on from
    /// the vehicle at `p` passes inside the circle ([`PlanGuidance::passes_inside`]).
    fn overrun(&self, t: f64, p: [f64; 2], distance: f64) -> Option<f64> {
        let l = self.legs.get(self.leg)?;
        let next = self.legs.get(self.leg + 1)?;
        let late = t - self.t_leg - self.leg_time();
        let pending = self.tracker.active() == Some(l.waypoint);
        let planned = !l.samples.is_empty() && !next.samples.is_empty();
        let near = distance < self.cfg.rho_max;
        let going = (0.0..LATE_GRACE).contains(&late) && pending && near && planned;
        (going && !self.lost && !self.by_sight && self.passes_inside(next, late, p, l.waypoint))
            .then_some(late)
    }

    /// Whether the path of `next` from `late` seconds into it to [`LATE_GRACE`], moved by the
    /// vehicle's offset at `p` from its sample at `late`, comes inside the circle of waypoint
    /// `k` (D170): a vehicle beside the plan's path, not behind it on it, is left to the line
    /// of sight, which turns it in.
    fn passes_inside(&self, next: &FlownLeg, late: f64, p: [f64; 2], k: usize) -> bool {
        let w = self.tracker.waypoints()[k];
        let r0 = next.at(late);
        let e = [p[0] - r0.pose[0], p[1] - r0.pose[1]];
        let steps = ((LATE_GRACE - late) / 0.1).ceil() as usize;
        (0..=steps).any(|i| {
            let r = next.at(late + 0.1 * i as f64);
            (r.pose[0] + e[0] - w[0]).hypot(r.pose[1] + e[1] - w[1]) <= self.cfg.rho
        })
    }

    /// The references and feed-forward of the planned sample `s`, with the position feedback
    /// of the measurement `m` (module docs).
    fn planned(&self, s: &TrajectorySample, m: &Measurement) -> (References, Feedforward) {
        let (dpsi, mut du) = position_feedback(s, [m.eta[0], m.eta[1]]);
        if self.avoiding {
            // Algorithm 3 steers (module docs): the detour's lag is no reason to hurry.
            du = 0.0;
        }
        let refs = References {
            surge: (s.vel[0] + du).max(0.0),
            sway: Some(s.vel[1]),
            yaw: YawRef::Heading(s.pose[3] + dpsi),
            vertical: VerticalRef::Depth(self.hold_depth),
        };
        let ff = Feedforward {
            forces: command_forces(&self.thrusters, &s.command),
            planned: true,
            restart: false,
        };
        (refs, ff)
    }

    /// The line of sight to the current leg's waypoint at [`late_surge`], in planned-heading
    /// mode without forces; on the last leg once its time is over, the planned final heading
    /// instead where the line along it passes within half the circle's radius of the waypoint
    /// ahead (docs/decisions.md, D166).
    fn line_of_sight(&self, t: f64, m: &Measurement) -> (References, Feedforward) {
        let l = &self.legs[self.leg];
        let w = self.tracker.waypoints()[l.waypoint];
        let (dn, de) = (w[0] - m.eta[0], w[1] - m.eta[1]);
        let last = self.leg + 1 == self.legs.len();
        let psi_f = (last && !l.samples.is_empty() && t - self.t_leg >= self.leg_time())
            .then(|| l.at(l.time).pose[3]);
        let heading = late_heading([dn, de], psi_f, self.cfg.rho);
        let to_circle = (w[0] - m.eta[0]).hypot(w[1] - m.eta[1]) - self.cfg.rho;
        let refs = References {
            surge: late_surge(l.speed, l.pace(), to_circle),
            sway: None,
            yaw: YawRef::Heading(heading),
            vertical: VerticalRef::Depth(self.hold_depth),
        };
        let ff = Feedforward {
            planned: true,
            ..Feedforward::default()
        };
        (refs, ff)
    }

    /// The leg's end as a re-plan's goal: the planned end sample, or on an unplanned leg the
    /// pass point on the bearing to it at the planned speed.
    fn leg_end(&self, m: &Measurement) -> TrajectorySample {
        let l = &self.legs[self.leg];
        if let Some(s) = l.samples.last() {
            return *s;
        }
        let psi = (l.pass[1] - m.eta[1]).atan2(l.pass[0] - m.eta[0]);
        TrajectorySample {
            t: l.time,
            pose: [l.pass[0], l.pass[1], m.eta[2], psi],
            vel: [l.speed, 0.0, 0.0, 0.0],
            thrust: Thrusts::zeros(self.thrusters.len()),
            command: Thrusts::zeros(self.thrusters.len()),
        }
    }

    /// Re-plan if the vehicle is off the reference `r` (or has none, `r = None`: an unplanned
    /// leg or a given-up plan), as the module docs say.
    fn check_replan(&mut self, t: f64, m: &Measurement, r: Option<&TrajectorySample>) {
        let switched = std::mem::take(&mut self.switched);
        let Some(rp) = &self.replanner else {
            return;
        };
        let s = &rp.settings;
        let remaining = self.leg_time() - (t - self.t_leg);
        if self.avoiding || t - self.last_replan < s.cooldown {
            return;
        }
        let end = self.leg_end(m);
        let th = &rp.model.thrusters;
        let thrust = r.map_or(Thrusts::zeros(th.len()), |r| th.compact(&r.thrust));
        let state = measured_state(m, thrust);
        let dev = Deviation::of(&state, r.unwrap_or(&end));
        let Some((trigger, fresh)) = trigger_of(&dev, &s.thresholds, r.is_some(), switched) else {
            return;
        };
        if !fresh && remaining < s.min_horizon {
            return;
        }
        let ahead = self.ahead(t);
        let again = if fresh {
            self.plan_again(&state, &ahead, t)
        } else {
            None
        };
        if let Some((horizon, subproblems)) = again {
            self.last_replan = t;
            self.record(t, (trigger, &dev), (horizon, subproblems, None), true);
            return;
        }
        let Some(rp) = &self.replanner else {
            return;
        };
        let s = &rp.settings;
        let (rejoin, at_ref) = self.rejoin(&state, &ahead, remaining, fresh);
        if rejoin.at < s.min_horizon {
            return;
        }
        self.last_replan = t;
        let seed = if fresh || ahead.is_empty() {
            Seed::Fresh
        } else {
            Seed::Plan {
                samples: &ahead,
                offset: 0.0,
            }
        };
        // From the reference, the correction keeps out of what the sonar has seen ([`detour`]).
        let keep_out = match seed {
            Seed::Plan { .. } => self.chart_keep_out(),
            Seed::Fresh => Default::default(),
        };
        let solved = replan(&rp.model, &state, &rejoin, seed, s, &keep_out);
        let subproblems = s.subproblems;
        let (subproblems, fallback) = match solved {
            Ok(plan) => {
                let n = plan.report.iterations;
                if fresh {
                    self.slip += (rejoin.at - at_ref).max(0.0);
                }
                self.patch = Some(Patch::joined(plan.samples, rejoin.at, &ahead, at_ref, t));
                self.lost = false;
                (n, None)
            }
            Err(f) => {
                self.lost |= fresh;
                (subproblems, Some(f))
            }
        };
        self.record(
            t,
            (trigger, &dev),
            (rejoin.at, subproblems, fallback),
            false,
        );
    }

    /// Log a re-plan at `t` on the current leg: why and how far off, its horizon, subproblems
    /// and fallback, and whether it planned the rest of the leg again.
    fn record(
        &mut self,
        t: f64,
        (trigger, dev): (Trigger, &Deviation),
        (horizon, subproblems, fallback): (f64, usize, Option<Fallback>),
        rest_of_leg: bool,
    ) {
        self.replans.push(ReplanRecord {
            t,
            leg: self.legs[self.leg].waypoint,
            trigger,
            position_error: dev.position,
            heading_error_deg: dev.heading.to_degrees(),
            speed_error: dev.speed,
            horizon,
            subproblems,
            fallback,
            rest_of_leg,
        });
    }

    /// The reference from `t` to the leg's end, timed from 0 at `t`: the patch if one is being
    /// played (it runs to the leg's end, [`Patch::joined`]), else the leg's plan; empty on an
    /// unplanned leg.
    fn ahead(&self, t: f64) -> Vec<TrajectorySample> {
        let (samples, from) = match &self.patch {
            Some(p) if t - p.t0 < p.time => (&p.samples[..], t - p.t0),
            _ => (&self.legs[self.leg].samples[..], t - self.t_leg),
        };
        tail(samples, from)
    }

    /// Where a re-plan from `state` ends (module docs), and how far along the reference `ahead`
    /// that is (s): the reference's state [`ReplanSettings::horizon`] ahead, or
    /// [`FRESH_REJOIN`] ahead for a fresh re-plan (which may take longer: the leg's end slips,
    /// docs/decisions.md, D110); the leg's end if that is nearer or the leg is unplanned.
    fn rejoin(
        &self,
        state: &LegState,
        ahead: &[TrajectorySample],
        remaining: f64,
        fresh: bool,
    ) -> (Rejoin, f64) {
        let s = &self.replanner.as_ref().expect("re-planning").settings;
        let reach = if fresh { FRESH_REJOIN } else { s.horizon };
        if remaining > reach && !ahead.is_empty() {
            let state_end = sample_at(ahead, reach);
            let at = if fresh {
                reach.max(fresh_time(state, &state_end, self.legs[self.leg].pace()))
            } else {
                reach
            };
            let rejoin = Rejoin {
                at,
                state: state_end,
                radius: s.rejoin_radius,
                tolerance: self.cfg.pass_tolerance,
                bound: (true, true),
            };
            return (rejoin, reach);
        }
        (self.end_rejoin(state, ahead, remaining, fresh), remaining)
    }

    /// The leg's end as a re-plan's rejoin: the end of the reference `ahead`, or on an
    /// unplanned leg the pass point on the bearing from `state` at the planned speed, in the
    /// `remaining` seconds (at least [`fresh_time`] for a `fresh` re-plan); its position drawn
    /// into the pass circle `rho - margin` if it lies outside (docs/decisions.md, D169).
    fn end_rejoin(
        &self,
        state: &LegState,
        ahead: &[TrajectorySample],
        remaining: f64,
        fresh: bool,
    ) -> Rejoin {
        let l = &self.legs[self.leg];
        let last = self.leg + 1 == self.legs.len();
        let end = ahead.last().copied();
        let mut state_end = end.unwrap_or_else(|| {
            let mut e = TrajectorySample {
                t: l.time,
                pose: [l.pass[0], l.pass[1], 0.0, 0.0],
                vel: [l.speed, 0.0, 0.0, 0.0],
                thrust: Thrusts::zeros(self.thrusters.len()),
                command: Thrusts::zeros(self.thrusters.len()),
            };
            e.pose[3] = (l.pass[1] - state.q[idx::Y]).atan2(l.pass[0] - state.q[idx::X]);
            e
        });
        // Within the pass circle, as the plan's legs end: a re-plan's end is not a next one's
        // centre a pass radius further out (docs/decisions.md, D169).
        let w = self.tracker.waypoints()[l.waypoint];
        let inner = (self.cfg.rho - self.cfg.pass_margin).max(0.0);
        let p = within([state_end.pose[0], state_end.pose[1]], [w[0], w[1]], inner);
        (state_end.pose[0], state_end.pose[1]) = (p[0], p[1]);
        let at = if fresh {
            remaining.max(fresh_time(state, &state_end, l.pace()))
        } else {
            remaining
        };
        Rejoin {
            at,
            state: state_end,
            radius: self.cfg.pass_radius,
            tolerance: if last {
                self.cfg.final_tolerance
            } else {
                self.cfg.pass_tolerance
            },
            bound: if last {
                self.cfg.final_bound
            } else {
                (end.is_some(), true)
            },
        }
    }

    /// Far off a planned leg, its rest planned again from `state` to its end as the plan's legs
    /// are ([`plan_rest_of_leg`], docs/decisions.md, D110): if that reaches the end, the new
    /// rest is played to the leg's end (which slips by what it takes longer), and its time and
    /// SCP subproblems are returned.
    fn plan_again(
        &mut self,
        state: &LegState,
        ahead: &[TrajectorySample],
        t: f64,
    ) -> Option<(f64, usize)> {
        let rp = self.replanner.as_ref()?;
        let remaining = self.leg_time() - (t - self.t_leg);
        if ahead.is_empty() {
            return None;
        }
        let end = self.end_rejoin(state, ahead, remaining, true);
        let goal = end.goal();
        let solved = plan_rest_of_leg(&rp.model, state, &goal, end.at, &LegSettings::default());
        let Ok(Some(plan)) = solved else {
            return None;
        };
        self.slip += (plan.time - remaining).max(0.0);
        let done = (plan.time, plan.report.iterations);
        self.patch = Some(Patch {
            time: plan.time,
            samples: plan.samples,
            t0: t,
        });
        self.lost = false;
        Some(done)
    }
}

/// Why to re-plan with the deviation `dev` from the reference (`planned`: there is one; at a
/// waypoint `switched` to), and whether afresh; `None` inside the thresholds `th`.
fn trigger_of(
    dev: &Deviation,
    th: &crate::plan::replan::Thresholds,
    planned: bool,
    switched: bool,
) -> Option<(Trigger, bool)> {
    if !planned {
        return Some((Trigger::OffPlan, true));
    }
    let trigger = dev.trigger(th)?;
    let trigger = if switched {
        Trigger::WaypointSwitch
    } else {
        trigger
    };
    let fresh = dev.position > FRESH_POSITION || dev.heading.abs() > FRESH_HEADING;
    Some((trigger, fresh))
}

/// The point `p` drawn straight towards `w` until it is at most `r` from it (itself if it is).
fn within(p: [f64; 2], w: [f64; 2], r: f64) -> [f64; 2] {
    let d = (p[0] - w[0]).hypot(p[1] - w[1]);
    if d <= r {
        return p;
    }
    let f = r / d;
    [w[0] + f * (p[0] - w[0]), w[1] + f * (p[1] - w[1])]
}

/// The samples of `samples` from `from` seconds on, timed from 0 there (the first interpolated
/// at `from`); empty if there are none.
fn tail(samples: &[TrajectorySample], from: f64) -> Vec<TrajectorySample> {
    let Some(last) = samples.last() else {
        return Vec::new();
    };
    if from >= last.t {
        return Vec::new();
    }
    let first = TrajectorySample {
        t: 0.0,
        ..sample_at(samples, from)
    };
    std::iter::once(first)
        .chain(
            samples
                .iter()
                .filter(|s| s.t > from)
                .map(|s| TrajectorySample {
                    t: s.t - from,
                    ..*s
                }),
        )
        .collect()
}

/// The surge speed of a leg flown by the line of sight (late, unplanned or given up;
/// docs/decisions.md, D166): the leg's planned `pace` far from the waypoint, slowing at
/// [`FRESH_ACCELERATION`] to its planned end `speed` at the circle of acceptance, `to_circle`
/// metres ahead: `u = sqrt(speed^2 + 2 a to_circle)` within `[lo, max(pace, lo)]`, where
/// `lo = max(speed, LATE_MIN_SPEED)`, so that a leg planned to end at rest (or nearly: a free
/// final speed) still gets there.
pub fn late_surge(speed: f64, pace: f64, to_circle: f64) -> f64 {
    let lo = speed.max(LATE_MIN_SPEED);
    let braking = (speed * speed + 2.0 * FRESH_ACCELERATION * to_circle.max(0.0)).sqrt();
    braking.clamp(lo, pace.max(lo))
}

/// The heading of a leg flown by the line of sight (docs/decisions.md, D166): the bearing of
/// the waypoint `to` (north, east from the vehicle; m), or the planned final heading `psi_f`
/// (the last leg once its time is over) where the line along it passes within half the
/// acceptance radius `rho` of the waypoint ahead: a vehicle that a detour left far off the
/// leg's end first goes to the waypoint.
pub fn late_heading(to: [f64; 2], psi_f: Option<f64>, rho: f64) -> f64 {
    let [dn, de] = to;
    match psi_f {
        Some(psi_f) => {
            let (sf, cf) = psi_f.sin_cos();
            let ahead = dn * cf + de * sf > 0.0;
            if ahead && (de * cf - dn * sf).abs() < 0.5 * rho {
                psi_f
            } else {
                de.atan2(dn)
            }
        }
        None => de.atan2(dn),
    }
}

/// The least surge speed of a leg flown by the line of sight (m/s; [`late_surge`]).
pub const LATE_MIN_SPEED: f64 = 0.1;

impl Patch {
    /// A re-plan's `samples` (`at` seconds long) from `t0`, then the reference `ahead` after
    /// the `at_ref` seconds of it the re-plan rejoins, so that the patch runs to the leg's end
    /// and a later re-plan rejoins the patch, not the plan it left (docs/decisions.md, D110).
    fn joined(
        samples: Vec<TrajectorySample>,
        at: f64,
        ahead: &[TrajectorySample],
        at_ref: f64,
        t0: f64,
    ) -> Self {
        let mut samples: Vec<TrajectorySample> =
            samples.into_iter().filter(|s| s.t <= at).collect();
        samples.extend(
            ahead
                .iter()
                .filter(|s| s.t > at_ref + 1e-9)
                .map(|s| TrajectorySample {
                    t: s.t - at_ref + at,
                    ..*s
                }),
        );
        let time = samples.last().map_or(at, |s| s.t.max(at));
        Self { samples, t0, time }
    }
}

impl Guidance for PlanGuidance {
    fn update(&mut self, t: f64, m: &Measurement) -> GuidanceStep {
        self.tracker.hold_misses(self.miss_held(t));
        let distance = self.tracker.advance(t, m);
        self.advance_leg(t);
        if self.leg >= self.legs.len() {
            return GuidanceStep::finished(m);
        }
        let last = self.leg + 1 == self.legs.len();
        if last && t - self.t_leg >= self.leg_time() {
            self.tracker.hold_last(false);
        }
        let Some(k) = self.tracker.active() else {
            return GuidanceStep::finished(m);
        };
        self.late = self.overrun(t, [m.eta[0], m.eta[1]], distance);
        self.going_on = self.late.is_some();
        // Once a late leg is left to the line of sight it stays there (no switching back).
        self.by_sight |= t - self.t_leg >= self.leg_time() && !self.going_on;
        let reference = self.reference(t);
        let late = t - self.t_leg >= self.leg_time();
        // Going on along the next leg's plan is a second or two: no re-plan of a leg that is over.
        if self.late.is_none() && (reference.is_some() || !late) {
            self.check_replan(t, m, reference.as_ref());
        }
        let (refs, feedforward) = match self.reference(t) {
            Some(r) => self.planned(&r, m),
            None => self.line_of_sight(t, m),
        };
        GuidanceStep {
            refs,
            active: Some(k),
            distance,
            feedforward,
        }
    }

    fn outcomes(&self) -> &[WaypointOutcome] {
        self.tracker.outcomes()
    }

    fn avoiding(&mut self, active: bool) {
        self.avoiding = active;
    }

    fn keeps_clear(
        &mut self,
        t: f64,
        m: &Measurement,
        obstacles: &[crate::world::Obstacle],
    ) -> bool {
        self.keeps_clear_of(t, m, obstacles)
    }
}
