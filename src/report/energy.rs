//! Where a mission's energy goes: a flown run split by leg and by what the thrust did, against
//! steady cruise and the mission's minimum energy ([`crate::ocp::mission_bound`]).
//!
//! For a leg (from one waypoint's acceptance to the next; the first from the start) of
//! duration `t` and horizontal path `s`:
//!
//! * **cruise** `P(s / t) t`: steady straight cruise at the leg's mean speed
//!   ([`cruise_power`]), what the leg would cost at an even speed on the path it flew;
//! * **excess** `E - cruise`: what speed changes and turning cost on top;
//! * **differential** `int (sum_{i in S} P_i(T_i) - P_X(X)) dt` over the thrusters `S` that push
//!   in surge, with `X` their surge force and `P_X(X)` its power as a pure surge force: the share
//!   of their energy that comes from steering with a thrust difference (zero when they push
//!   alike). On the DST-R-100-4, `xi int (|T1|^1.5 + |T2|^1.5 - 2 |(T1 + T2) / 2|^1.5) dt`;
//! * **lateral and vertical** `int sum_{i not in S} P_i(T_i) dt` (`xi int (|T3|^1.5 + |T4|^1.5) dt`
//!   on the DST-R-100-4).
//!
//! Over the mission, [`EnergyBreakdown::cruise_at_mean`] is the cruise energy at the mission's
//! mean speed on its own path; its difference to the sum of the legs' cruise energies is what
//! an uneven speed from leg to leg costs, and its difference to the bound's energy is mostly
//! the path's length (the bound is within a few percent of steady cruise on its own, shorter
//! path).

use crate::control::distribution::{Allocator, Dof};
use crate::guidance::mission::MissionResult;
use crate::guidance::Plane;
use crate::ocp::mission_bound::{cruise_power, MissionBoundProblem};
use crate::ocp::problem::OcpSettings;
use crate::scenario::Scenario;
use crate::vehicle::VehicleParams;
use serde::Serialize;

/// One leg of a flown mission (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LegEnergy {
    /// Duration (s).
    #[serde(rename = "time_s")]
    pub time: f64,
    /// Horizontal path (m).
    #[serde(rename = "path_m")]
    pub path: f64,
    /// Energy (J).
    #[serde(rename = "energy_j")]
    pub energy: f64,
    /// Steady cruise at the leg's mean speed (J).
    #[serde(rename = "cruise_j")]
    pub cruise: f64,
    /// Steering by a thrust difference of the thrusters that push in surge (J).
    #[serde(rename = "differential_j")]
    pub differential: f64,
    /// The thrusters that do not push in surge: lateral and vertical (J).
    #[serde(rename = "lateral_j")]
    pub lateral: f64,
}

/// A flown mission's energy, leg by leg (module docs).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EnergyBreakdown {
    /// Mission time (s).
    #[serde(rename = "time_s")]
    pub time: f64,
    /// Horizontal path (m).
    #[serde(rename = "path_m")]
    pub path: f64,
    /// Energy (J).
    #[serde(rename = "energy_j")]
    pub energy: f64,
    /// Steady cruise at the mission's mean speed on its path (J).
    #[serde(rename = "cruise_at_mean_j")]
    pub cruise_at_mean: f64,
    /// The legs.
    pub legs: Vec<LegEnergy>,
}

impl EnergyBreakdown {
    /// The breakdown of a run of the vehicle `params`.
    pub fn of(run: &MissionResult, params: &VehicleParams) -> Self {
        let log = &run.log;
        let mut legs = Vec::new();
        let mut start = 0;
        for i in 1..log.len() {
            if log[i].active != log[i - 1].active || i + 1 == log.len() {
                legs.push(leg(run, params, start, i));
                start = i;
            }
        }
        let (time, path, energy) = legs.iter().fold((0.0, 0.0, 0.0), |(t, p, e), l| {
            (t + l.time, p + l.path, e + l.energy)
        });
        let mean = if time > 0.0 { path / time } else { 0.0 };
        Self {
            time,
            path,
            energy,
            cruise_at_mean: cruise_power(params, mean) * time,
            legs,
        }
    }

    /// The sum of the legs' cruise energies (J).
    pub fn cruise_by_leg(&self) -> f64 {
        self.legs.iter().map(|l| l.cruise).sum()
    }
}

/// The leg between log records `a` and `b`.
fn leg(run: &MissionResult, params: &VehicleParams, a: usize, b: usize) -> LegEnergy {
    let th = params.thrusters.all();
    let unit = Allocator::new(&params.thrusters).unit(Dof::Surge);
    let (mut path, mut differential, mut lateral) = (0.0, 0.0, 0.0);
    for w in run.log[a..=b].windows(2) {
        let (s0, s1) = (&w[0].sample, &w[1].sample);
        let dt = s1.t - s0.t;
        path += (s1.eta[0] - s0.eta[0]).hypot(s1.eta[1] - s0.eta[1]);
        let t = &s1.thrust;
        let (mut pushing, mut other) = (0.0, 0.0);
        for (i, v) in t.iter().enumerate() {
            let p = th.power_map(i).power(*v);
            if th.columns()[i][0] != 0.0 {
                pushing += p;
            } else {
                other += p;
            }
        }
        let x = th.tau(t)[0];
        differential += dt * (pushing - th.power(&unit.map(|v| v * x)));
        lateral += dt * other;
    }
    let (s0, s1) = (&run.log[a].sample, &run.log[b].sample);
    let time = s1.t - s0.t;
    let mean = if time > 0.0 { path / time } else { 0.0 };
    LegEnergy {
        time,
        path,
        energy: s1.energy - s0.energy,
        cruise: cruise_power(params, mean) * time,
        differential,
        lateral,
    }
}

/// The mission bound's problem for a yaw-plane scenario flown in `time` seconds, with the final
/// values judged within the database's tolerance (0.05 m/s, 1 deg) and the obstacles that
/// exist at the start's depth kept out of; `None` outside the yaw plane.
pub fn bound_problem(s: &Scenario, time: f64) -> Option<MissionBoundProblem> {
    if s.plane() != Plane::Yaw {
        return None;
    }
    let i = &s.initial;
    Some(MissionBoundProblem {
        start: [i.position[0], i.position[1]],
        heading: i.heading_deg.to_radians(),
        speed: i.speeds[0],
        waypoints: s.waypoints_ned().iter().map(|w| [w[0], w[1]]).collect(),
        rho: s.route.acceptance_radius,
        final_speed: s.final_values.u,
        final_heading: s.final_values.psi_deg.map(f64::to_radians),
        tolerance: OcpSettings::default().tolerance,
        time,
        current: s.current.velocity,
        obstacles: s
            .obstacles()
            .into_iter()
            .filter(|o| o.at_depth(i.position[2]))
            .collect(),
    })
}
