//! A scenario's mission for the planner ([`crate::plan`]) and the guidance that flies its plan
//! ([`crate::guidance::plan`]).

use super::Scenario;
use crate::control::distribution::Geometry;
use crate::guidance::plan::{PlanConfig, PlanGuidance, Replanner};
use crate::guidance::Plane;
use crate::ocp::plant::{PlantKind, ReducedModel, Space};
use crate::plan::leg::LegState;
use crate::plan::replan::ReplanSettings;
use crate::plan::{Mission, MissionPlan, PlanSettings};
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
            start.thrust = [0.0; 4];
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
            Geometry::from(&params.thrusters),
            self.initial.position[2],
            replanner,
        )
    }
}
