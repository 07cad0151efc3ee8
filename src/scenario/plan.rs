//! A scenario's mission for the planner ([`crate::plan`]), the guidance that flies its plan
//! ([`crate::guidance::plan`]), and what the `plan` method's flight through the entry point
//! ([`super::flight::fly`], which flies it) is given and logs.
//!
//! The plan is made in the yaw plane; a pitch-plane or 3D scenario is flown by LOS (the
//! planner's log says so). The method keeps its own name, `plan`, beside the thesis' WPG-OC
//! (docs/decisions.md, D84); it reads the database for its turn energies and, on the entries
//! rung, its entries (D85).

pub use super::flight::fly_plan;
use super::{NavMode, Scenario};
use crate::guidance::plan::PlanLog;
use crate::guidance::plan::{PlanConfig, PlanGuidance, Replanner};
use crate::guidance::Plane;
use crate::ocp::plant::{PlantKind, ReducedModel, Space};
use crate::plan::leg::LegState;
use crate::plan::replan::ReplanSettings;
use crate::plan::{Mission, MissionPlan, PlanSettings};
use crate::plan::{MissionTime, Rung};
use crate::vehicle::thrusters::Thrusts;
use crate::vehicle::VehicleParams;

impl Scenario {
    /// The mission of a yaw-plane scenario as the planner sees it (`None` in the pitch plane
    /// and 3D): the start state (at rest with the thrusters off, or steady at its surge speed
    /// at the trim thrust), the waypoints, the circle of acceptance, the final values, the
    /// current and the cruise speed.
    pub fn plan_mission(&self, params: &VehicleParams) -> Option<Mission> {
        if self.plane() != Plane::Yaw {
            return None;
        }
        let i = &self.initial;
        let model = self.plan_model(params);
        let mut start = LegState::steady(
            &model,
            [i.position[0], i.position[1]],
            i.heading_deg.to_radians(),
            i.speeds[0],
        );
        if i.speeds[0] == 0.0 {
            start.thrust = Thrusts::zeros(model.thrusters.len());
        }
        start.q[crate::ocp::plant::idx::V] = i.speeds[1];
        Some(Mission {
            start,
            waypoints: self.waypoints_ned().iter().map(|w| [w[0], w[1]]).collect(),
            rho: self.route.acceptance_radius,
            final_speed: self.final_values.u,
            final_heading: self.final_values.psi_deg.map(f64::to_radians),
            current: self.current.velocity,
            cruise_speed: self.route.cruise_speed,
        })
    }

    /// The yaw-plane plant the plan's legs are solved on: the reduced nonlinear model of
    /// `params` in the scenario's current.
    pub fn plan_model(&self, params: &VehicleParams) -> ReducedModel {
        ReducedModel::new(
            PlantKind::Nonlinear,
            Space::YawPlane,
            params,
            self.current.velocity,
        )
    }

    /// The guidance that flies `plan` (made with `settings`) over the route, re-planning with
    /// `replan` if given.
    pub fn plan_guidance(
        &self,
        plan: &MissionPlan,
        params: &VehicleParams,
        settings: &PlanSettings,
        replan: Option<ReplanSettings>,
    ) -> PlanGuidance {
        let fv = &self.final_values;
        let cfg = PlanConfig {
            rho: self.route.acceptance_radius,
            rho_max: self.rho_max(),
            hold_last: fv.psi_deg.is_some() || fv.u.is_some(),
            final_bound: (fv.psi_deg.is_some(), fv.u.is_some()),
            pass_radius: settings.pass_radius,
            pass_margin: settings.route.margin,
            pass_tolerance: settings.pass_tolerance,
            final_tolerance: settings.final_tolerance,
        };
        let replanner = replan.map(|settings| Replanner {
            model: self.plan_model(params),
            settings,
        });
        PlanGuidance::new(
            cfg,
            plan.legs.clone(),
            self.waypoints_ned(),
            *params.thrusters.all(),
            self.initial.position[2],
            replanner,
        )
    }
}

/// How the `plan` method plans (the entry point's [`super::FlySettings::plan`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanOptions {
    /// The mission time.
    pub time: MissionTime,
    /// How far up the ladder.
    pub rung: Rung,
    /// Re-plan from the actual state while flying.
    pub replan: bool,
}

impl Default for PlanOptions {
    /// The cruise speed's price on time, the top rung, re-planning on.
    fn default() -> Self {
        Self {
            time: MissionTime::Cruise,
            rung: Rung::Refined,
            replan: true,
        }
    }
}

/// What the `plan` method logged: its plan and its re-plans.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PlanFlightLog {
    /// The plan's time (s), `None` if the scenario was not planned (pitch plane, 3D).
    #[serde(rename = "planned_time_s")]
    pub time: Option<f64>,
    /// The plan's energy (J).
    #[serde(rename = "planned_energy_j")]
    pub energy: Option<f64>,
    /// The rung the legs come from.
    pub rung: Option<Rung>,
    /// Why the scenario was flown by LOS instead, if it was.
    pub fallback: Option<String>,
    /// The guidance's log.
    #[serde(flatten)]
    pub guidance: PlanLog,
}

/// How much further inside the circles of acceptance (m) the plan passes when it is flown on
/// the EKF's estimate (docs/decisions.md, D86): the estimate moves at each position fix, and
/// the vehicle tracks the plan on it within about 0.4 m.
pub const EKF_MARGIN: f64 = 0.3;

/// How the `plan` method plans with the options `o` on the navigation `nav`: its rung, and the
/// pass circles [`EKF_MARGIN`] deeper on the EKF's estimate.
pub fn plan_settings(o: &PlanOptions, nav: NavMode) -> PlanSettings {
    let mut settings = PlanSettings {
        rung: o.rung,
        ..Default::default()
    };
    if nav == NavMode::Ekf {
        settings.route.margin += EKF_MARGIN;
    }
    settings
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_pass_circle_is_deeper_on_the_ekf() {
        let o = PlanOptions::default();
        let truth = plan_settings(&o, NavMode::Truth);
        let ekf = plan_settings(&o, NavMode::Ekf);
        assert!((truth.route.margin - 0.1).abs() < 1e-12);
        assert!((ekf.route.margin - truth.route.margin - EKF_MARGIN).abs() < 1e-12);
    }
}
