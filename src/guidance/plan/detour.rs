//! Planned detours (docs/decisions.md, D171): the rest of a leg planned round the obstacles
//! Algorithm 3's wrapper has charted from the sonar's returns
//! ([`crate::guidance::avoid::fit_circles`]), so that the vehicle goes round a rock on a path
//! planned for energy rather than on Algorithm 3's stepped headings.
//!
//! At a decision at which a return is in the way, the wrapper offers the chart
//! ([`crate::guidance::Guidance::keeps_clear`]). The reference ahead (to the leg's end) keeps
//! clear if every sample of it is at least [`DETOUR_CHECK`] from every charted circle and the
//! vehicle is within [`DETOUR_TRACKING`] of it. Otherwise (but not within [`DETOUR_COOLDOWN`]
//! seconds of a detour that could not be planned) the rest of the leg is planned again from the measured state to
//! the leg's planned end (as far off a plan, docs/decisions.md, D110, and D169's end), every node
//! kept [`DETOUR_KEEP`] from each circle ([`crate::ocp::scp::KeepOut`]), seeded along the
//! polyline that goes round them on the shorter side (the mission bound's, D162), in the
//! reference's own time for the rest of the leg, longer in the ratio of the polyline's length
//! to the reference's path (the vehicle within [`DETOUR_TRACKING`] of its reference: a rock seen
//! ahead; never shorter), or else in the time [`crate::plan::replan::fresh_time`] gives plus the polyline's
//! extra length at the leg's pace; then half as long again if that does not reach the end. The new rest is taken if it reaches
//! the end and its samples keep [`DETOUR_CHECK`]; the leg's end slips by what it takes longer.
//! The vehicle already within [`DETOUR_CHECK`] of a circle is left to Algorithm 3.
//!
//! While a detour is flown, the re-plans from the plan's reference (the bounded ones) keep out
//! of the chart too, so that a correction does not cut the corner the detour goes round.

use super::{measured_state, Patch, PlanGuidance};
use crate::control::Measurement;
use crate::ocp::mission_bound::detour::around;
use crate::ocp::plant::ReducedModel;
use crate::ocp::scp::KeepOut;
use crate::plan::leg::{
    path_seed, solve_leg, transcription, LegGoal, LegPlan, LegSettings, LegState,
};
use crate::plan::reached;
use crate::plan::replan::{Deviation, Fallback, Trigger, FRESH_MIN_SPEED};
use crate::world::{polyline_length, Obstacle, VEHICLE_RADIUS};

/// How far (m) beyond the vehicle's collision radius a planned detour keeps each node from a
/// charted circle: room for the tracking error and a current the plan models only as measured.
pub const DETOUR_MARGIN: f64 = 1.0;

/// The distance (m) from a charted circle's edge that a planned detour's nodes keep:
/// [`VEHICLE_RADIUS`] plus [`DETOUR_MARGIN`].
pub const DETOUR_KEEP: f64 = VEHICLE_RADIUS + DETOUR_MARGIN;

/// The distance (m) from a charted circle's edge at which a reference still counts as clear:
/// half the margin inside [`DETOUR_KEEP`], so that a circle that grows a little as more of the
/// rock is seen does not call for a new plan, and the chord between two nodes may cut in.
pub const DETOUR_CHECK: f64 = VEHICLE_RADIUS + 0.5 * DETOUR_MARGIN;

/// Farthest (m) the vehicle may be from its reference for the reference's clearance to stand
/// for its own.
pub const DETOUR_TRACKING: f64 = 1.0;

/// Least time (s) after a detour that could not be planned before the next is tried (one that
/// was planned is planned again at the next decision if the chart has grown into its way: the
/// sonar's first returns of a rock are the tip of it at the edge of its range).
pub const DETOUR_COOLDOWN: f64 = 2.0;

/// Longer times a detour is tried with when it does not reach the leg's end, as factors.
pub const DETOUR_TIMES: [f64; 2] = [1.0, 1.5];

/// Whether every sample of `samples` keeps `clearance` (m) from each of `obstacles`.
fn keeps(
    samples: &[crate::ocp::problem::TrajectorySample],
    obstacles: &[Obstacle],
    clearance: f64,
) -> bool {
    samples.iter().all(|s| {
        obstacles
            .iter()
            .all(|o| o.signed_distance([s.pose[0], s.pose[1]]) >= clearance)
    })
}

impl PlanGuidance {
    /// Whether the path ahead keeps clear of `obstacles` at `t`, planned round them if need be
    /// (module docs); the chart is kept for the bounded re-plans' keep-out.
    pub(super) fn keeps_clear_of(
        &mut self,
        t: f64,
        m: &Measurement,
        obstacles: &[Obstacle],
    ) -> bool {
        self.charted = obstacles.to_vec();
        if self.replanner.is_none() || self.leg >= self.legs.len() {
            return false;
        }
        let p = [m.eta[0], m.eta[1]];
        let late = t - self.t_leg >= self.leg_time();
        if self.lost || self.by_sight || late || self.late.is_some() {
            return false;
        }
        if obstacles
            .iter()
            .any(|o| o.signed_distance(p) < DETOUR_CHECK)
        {
            return false;
        }
        let ahead = self.ahead(t);
        let Some(first) = ahead.first() else {
            return false;
        };
        let on_it = (first.pose[0] - p[0]).hypot(first.pose[1] - p[1]) <= DETOUR_TRACKING;
        if on_it && keeps(&ahead, obstacles, DETOUR_CHECK) {
            return true;
        }
        if t - self.last_failed_detour < DETOUR_COOLDOWN {
            return false;
        }
        let planned = self.plan_round(t, m, &ahead, obstacles);
        if !planned {
            self.last_failed_detour = t;
        }
        planned
    }

    /// The keep-out of the chart for the re-plans (module docs).
    pub(super) fn chart_keep_out(&self) -> KeepOut {
        KeepOut {
            obstacles: self.charted.clone(),
            clearance: DETOUR_KEEP,
        }
    }

    /// Plan the rest of the leg from the measurement `m` at `t` round `obstacles` (module
    /// docs); `true` if the plan was taken. Logged as a re-plan either way.
    fn plan_round(
        &mut self,
        t: f64,
        m: &Measurement,
        ahead: &[crate::ocp::problem::TrajectorySample],
        obstacles: &[Obstacle],
    ) -> bool {
        let Some(rp) = self.replanner.as_ref() else {
            return false;
        };
        let model = &rp.model;
        let thrust = model.thrusters.compact(&ahead[0].thrust);
        let state = measured_state(m, thrust);
        let dev = Deviation::of(&state, &ahead[0]);
        let remaining = self.leg_time() - (t - self.t_leg);
        let end = self.end_rejoin(&state, ahead, remaining, true);
        let p0 = state.position();
        let p1 = [end.state.pose[0], end.state.pose[1]];
        let (route, length) = route_round(p0, p1, obstacles);
        let straight = (p1[0] - p0[0]).hypot(p1[1] - p0[1]);
        let pace = self.legs[self.leg].pace().max(FRESH_MIN_SPEED);
        // On the reference, its own time for the rest, longer in the ratio of the way round to
        // the reference's own way (which may already go round: a chart that has grown); off
        // it, the fresh time plus the detour's extra length at the leg's pace.
        let way = polyline_length(ahead.iter().map(|s| [s.pose[0], s.pose[1]]));
        let time = if dev.position <= DETOUR_TRACKING && way > 1.0 {
            remaining * (length / way).max(1.0)
        } else {
            end.at + (length - straight).max(0.0) / pace
        };
        let mut goal = end.goal();
        if let Some(h) = goal.heading.as_mut() {
            *h = crate::plan::leg::end_heading(&state, p1, *h);
        }
        let (plan, subproblems) = plan_detour(model, &state, &goal, (time, &route), obstacles);
        if let Some(plan) = plan {
            self.slip += (plan.time - remaining).max(0.0);
            let horizon = plan.time;
            self.patch = Some(Patch {
                time: plan.time,
                samples: plan.samples,
                t0: t,
            });
            self.lost = false;
            self.last_replan = t;
            let used = (horizon, subproblems, None);
            self.record(t, (Trigger::Obstacle, &dev), used, true);
            return true;
        }
        let fallback = Some(Fallback::Blocked);
        self.record(
            t,
            (Trigger::Obstacle, &dev),
            (time, subproblems, fallback),
            true,
        );
        false
    }
}

/// The polyline from `p0` to `p1` round `obstacles` on the shorter side of each, [`DETOUR_KEEP`]
/// and the mission bound's margin clear of them (docs/decisions.md, D162), and its length (m).
pub fn route_round(p0: [f64; 2], p1: [f64; 2], obstacles: &[Obstacle]) -> (Vec<[f64; 2]>, f64) {
    let (route, _) = around(&[p0, p1], obstacles, DETOUR_KEEP);
    let length = polyline_length(route.iter().copied());
    (route, length)
}

/// A leg from `state` to `goal` round `obstacles` (module docs), seeded along `route`
/// ([`route_round`]) in `time` seconds, then in each longer time of the detour's: the first
/// plan whose re-simulated end reaches the goal with every sample [`DETOUR_CHECK`] clear of
/// the obstacles, and the SCP subproblems spent.
pub fn plan_detour(
    model: &ReducedModel,
    state: &LegState,
    goal: &LegGoal,
    (time, route): (f64, &[[f64; 2]]),
    obstacles: &[Obstacle],
) -> (Option<LegPlan>, usize) {
    let settings = LegSettings {
        keep_out: KeepOut {
            obstacles: obstacles.to_vec(),
            clearance: DETOUR_KEEP,
        },
        ..LegSettings::default()
    };
    let mut subproblems = 0;
    for f in DETOUR_TIMES {
        let tr = transcription(model, state, goal, f * time, &settings);
        let Ok(plan) = solve_leg(&tr, goal, path_seed(&tr, route), &settings) else {
            continue;
        };
        subproblems += plan.report.iterations;
        if reached(&tr, goal, &plan) && keeps(&plan.samples, obstacles, DETOUR_CHECK) {
            return (Some(plan), subproblems);
        }
    }
    (None, subproblems)
}
