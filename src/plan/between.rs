//! Each leg solved as its own OCP between planned pass states, in order, each from where the
//! last ended ([`super::leg`]), retried with longer times when it misses its pass.

use super::error::PlanError;
use super::leg::{self, hermite_seed, solve_leg, transcription, LegGoal, LegSettings, LegState};
use super::mission::{FlownLeg, Mission, PassState, PlanSettings};
use crate::ocp::plant::{idx, PlantKind, ReducedModel, Space, NQ};
use crate::ocp::problem::TrajectorySample;
use crate::ocp::transcription::Transcription;
use crate::vehicle::kinematics::wrap_pi;
use crate::vehicle::VehicleParams;

/// Longer times a leg is retried with when its OCP does not reach its pass state in the
/// route's time, as factors of it (docs/decisions.md, D82).
pub const RETRY_TIMES: [f64; 2] = [1.5, 2.5];

/// Whether a solved leg reached its goal: [`ends_inside`], whatever the SCP's status
/// (docs/decisions.md, D159). A leg is flown as its commands re-simulated from its start, which
/// have no defects whether or not the SCP converged; an SCP that stopped a few 1e-4 of defect
/// short of its tolerance with those commands ending on the pass state has planned the leg,
/// and retrying it longer would move every later pass off the planned time.
pub fn reached(tr: &Transcription, goal: &LegGoal, plan: &leg::LegPlan) -> bool {
    ends_inside(tr, goal, plan)
}

/// Whether the re-simulated end of a solved leg is in the goal's circle and end boxes (1 mm
/// and 1e-3 of slack for the re-simulation).
pub fn ends_inside(tr: &Transcription, goal: &LegGoal, plan: &leg::LegPlan) -> bool {
    state_inside(tr, goal, &plan.end().q)
}

/// Whether the state `q` is in the goal's circle and `tr`'s end boxes (1 mm and 1e-3 of slack
/// for the re-simulation).
pub fn state_inside(tr: &Transcription, goal: &LegGoal, q: &[f64; NQ]) -> bool {
    let d = (q[idx::X] - goal.center[0]).hypot(q[idx::Y] - goal.center[1]);
    d <= goal.radius + 1e-3 && tr.terminal_violation(q) <= 1e-3
}

/// Solve one leg from `start` to `goal` in `time` seconds, seeded by `seed` if given and
/// along a Hermite curve, retried with the longer times of [`RETRY_TIMES`] only if neither
/// reaches the goal; `None` if no attempt does. Of the attempts in `time` that reach it, a
/// converged one is taken first, then the one of least energy (docs/decisions.md, D159).
fn solve_one(
    model: &ReducedModel,
    start: &LegState,
    goal: &LegGoal,
    (time, seed): (f64, Option<&[TrajectorySample]>),
    s: &LegSettings,
) -> Result<Option<leg::LegPlan>, PlanError> {
    let mut inside = Vec::with_capacity(2);
    if let Some(samples) = seed {
        let tr = transcription(model, start, goal, time, s);
        let plan = solve_leg(&tr, goal, leg::resampled_seed(&tr, samples, 0.0), s)?;
        if reached(&tr, goal, &plan) {
            if plan.report.status.is_converged() {
                return Ok(Some(plan));
            }
            inside.push(plan);
        }
    }
    let hermite = |f: f64| -> Result<Option<leg::LegPlan>, PlanError> {
        let tr = transcription(model, start, goal, f * time, s);
        let psi = goal
            .heading
            .unwrap_or_else(|| leg::end_heading(start, goal.pass, start.q[idx::PSI]));
        let plan = solve_leg(&tr, goal, hermite_seed(&tr, start, goal.pass, psi), s)?;
        Ok(reached(&tr, goal, &plan).then_some(plan))
    };
    inside.extend(hermite(1.0)?);
    let rank = |p: &leg::LegPlan| (!p.report.status.is_converged(), p.energy);
    if let Some(best) = inside.into_iter().min_by(|a, b| {
        rank(a)
            .partial_cmp(&rank(b))
            .unwrap_or(std::cmp::Ordering::Equal)
    }) {
        return Ok(Some(best));
    }
    for f in RETRY_TIMES {
        if let Some(plan) = hermite(f)? {
            return Ok(Some(plan));
        }
    }
    Ok(None)
}

/// The rest of a leg planned again from `start`, far off its plan (docs/decisions.md, D110):
/// to `goal` (its heading, if fixed, taken on the start's wrap the short way round through the
/// bearing) in `time` seconds, or the longer times of [`RETRY_TIMES`], seeded along a Hermite
/// curve and solved as the plan's own legs are; `None` if no attempt reaches the goal.
pub fn plan_rest_of_leg(
    model: &ReducedModel,
    start: &LegState,
    goal: &LegGoal,
    time: f64,
    s: &LegSettings,
) -> Result<Option<leg::LegPlan>, PlanError> {
    let mut goal = *goal;
    if let Some(h) = goal.heading.as_mut() {
        *h = leg::end_heading(start, goal.pass, *h);
    }
    solve_one(model, start, &goal, (time, None), s)
}

/// Each leg solved as its own OCP between the pass states `passes`, in order, each from where
/// the last ended (module docs of [`super::leg`]); the last leg ends on the mission's final values
/// (free heading and speed without them). A leg whose OCP reaches its pass state in none of
/// the times tried is left unplanned (no samples: it is flown by the line of sight, and the
/// next leg is planned from the steady pass state).
pub fn solve_legs_between(
    m: &Mission,
    params: &VehicleParams,
    passes: &[PassState],
    s: &PlanSettings,
) -> Result<Vec<FlownLeg>, PlanError> {
    let model = ReducedModel::new(PlantKind::Nonlinear, Space::YawPlane, params, m.current);
    let mut start = m.start;
    let mut out = Vec::with_capacity(passes.len());
    for (j, p) in passes.iter().enumerate() {
        let last = j + 1 == passes.len();
        let (tol_psi, tol_u) = if last {
            s.final_tolerance
        } else {
            s.pass_tolerance
        };
        // Each pass heading on the wrap of where this leg starts, as a re-plan takes it: the
        // route's headings are continuous along its bearings, but a leg planned before may
        // have turned the other way round, and a heading a full turn off would ask this leg
        // for an extra turn of 360 deg (docs/decisions.md, D145).
        let pass_heading = leg::end_heading(&start, p.point, p.heading);
        let (heading, speed) = if last {
            let psi_f = m
                .final_heading
                .map(|f| pass_heading + wrap_pi(f - pass_heading));
            (psi_f, m.final_speed)
        } else {
            (Some(pass_heading), Some(p.speed))
        };
        let goal = LegGoal {
            center: p.point,
            radius: s.pass_radius,
            pass: p.point,
            heading,
            speed,
            heading_tolerance: tol_psi,
            speed_tolerance: tol_u,
        };
        let solved = solve_one(&model, &start, &goal, (p.time, p.seed.as_deref()), &s.leg)?;
        let (time, energy, samples) = match solved {
            Some(plan) => {
                start = plan.end();
                (plan.time, plan.energy, plan.samples)
            }
            None => {
                start = LegState::steady(&model, p.point, p.heading, p.speed);
                (p.time, p.energy, Vec::new())
            }
        };
        out.push(FlownLeg {
            waypoint: j,
            time,
            pass: p.point,
            speed: speed.unwrap_or(p.speed),
            energy,
            samples,
        });
    }
    Ok(out)
}
