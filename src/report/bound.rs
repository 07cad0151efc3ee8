//! The mission bound of a scenario ([`crate::ocp::mission_bound`]) and of a flown run: the run
//! as the bound's start ([`start_trajectory`]), the bound of a scenario at a given time started
//! from a run of it ([`bound_from_run`], which a planner or a batch measures its runs against),
//! the bound of a flight at its own time ([`flight_bound`]), and the bound of a scenario at a given time with LOS flown as the start where the polyline
//! does not converge ([`scenario_bound`]).

use super::energy::bound_problem;
use crate::guidance::method::Method;
use crate::guidance::mission::MissionResult;
use crate::guidance::WaypointOutcome;
use crate::ocp::mission_bound::{
    mission_bound, mission_bound_from, BoundError, BoundSettings, MissionBound, StartTrajectory,
};
use crate::scenario::{fly, Flight, FlySettings, Scenario};
use crate::vehicle::limits::U_MAX;
use crate::vehicle::VehicleParams;

/// A run as the bound's start: its recorded states and thrusts, and the time it reached each
/// waypoint; `None` if it did not reach every waypoint (a miss or an unfinished run).
pub fn start_trajectory(run: &MissionResult) -> Option<StartTrajectory> {
    let passes = run
        .outcomes
        .iter()
        .map(|o| match o {
            WaypointOutcome::Reached { t, .. } => Some(*t),
            _ => None,
        })
        .collect::<Option<Vec<f64>>>()?;
    let samples = run.log.iter().map(|r| &r.sample);
    let states = samples
        .clone()
        .map(|s| [s.t, s.eta[0], s.eta[1], s.eta[5], s.nu[0], s.nu[1], s.nu[5]])
        .collect();
    let thrusts = samples.map(|s| s.thrust).collect();
    Some(StartTrajectory {
        states,
        thrusts,
        passes,
    })
}

/// `bound_problem`, or the error that the scenario is not a yaw-plane mission.
fn yaw_plane_problem(
    s: &Scenario,
    time: f64,
) -> Result<crate::ocp::mission_bound::MissionBoundProblem, BoundError> {
    bound_problem(s, time).ok_or_else(|| BoundError::Invalid {
        field: "route.plane",
        reason: format!(
            "{}: the mission bound is posed in the yaw plane only",
            s.name
        ),
    })
}

/// The bound of scenario `s` (yaw plane) in `time` seconds for the vehicle `params`, started
/// from `run` (a run of `s`) where it reached every waypoint, else from the polyline.
pub fn bound_from_run(
    s: &Scenario,
    params: &VehicleParams,
    run: &MissionResult,
    time: f64,
    settings: &BoundSettings,
) -> Result<MissionBound, BoundError> {
    let p = yaw_plane_problem(s, time)?;
    match start_trajectory(run) {
        Some(start) => mission_bound_from(&p, params, settings, &start),
        None => mission_bound(&p, params, settings),
    }
}

/// The bound of the mission that flight `f` flew (scenario `s`, yaw plane) at the flight's own
/// mission time, for the vehicle `params`: from the polyline, else from the flight itself where
/// it reached every waypoint ([`bound_from_run`]). What a method's energy is measured against.
pub fn flight_bound(
    s: &Scenario,
    params: &VehicleParams,
    f: &Flight,
    settings: &BoundSettings,
) -> Result<MissionBound, BoundError> {
    bound_from_run(s, params, &f.result, f.result.final_state.t, settings)
}

/// The bound of scenario `s` (yaw plane) in `time` seconds for the vehicle `params`: from the
/// polyline, else from LOS flown through the scenario (time-scaled to `time`), at the
/// scenario's cruise speed scaled so that it takes about that time.
pub fn scenario_bound(
    s: &Scenario,
    params: &VehicleParams,
    time: f64,
    settings: &BoundSettings,
) -> Result<MissionBound, BoundError> {
    let p = yaw_plane_problem(s, time)?;
    let polyline = match mission_bound(&p, params, settings) {
        Ok(b) => return Ok(b),
        Err(e) => e,
    };
    let Some(run) = los_near(s, params, time) else {
        return Err(polyline);
    };
    mission_bound_from(&p, params, settings, &run)
}

/// LOS flown through `s` at its cruise speed, then, if that took more than 5 % more or less
/// than `time`, once more at the speed scaled by the ratio; the run nearer `time` as a start.
fn los_near(s: &Scenario, params: &VehicleParams, time: f64) -> Option<StartTrajectory> {
    let fly = |s: &Scenario| {
        let f = fly(s, &FlySettings::new(Method::Los, params)).ok()?;
        start_trajectory(&f.result)
    };
    let first = fly(s)?;
    let ratio = first.duration() / time;
    if (ratio - 1.0).abs() <= 0.05 {
        return Some(first);
    }
    let mut scaled = s.clone();
    scaled.route.cruise_speed = (s.route.cruise_speed * ratio).clamp(0.05, U_MAX);
    let second = fly(&scaled);
    let off = |r: &StartTrajectory| (r.duration() / time - 1.0).abs();
    match second {
        Some(r) if off(&r) < off(&first) => Some(r),
        _ => Some(first),
    }
}
