//! From a validated [`Scenario`] to the objects the lower layers take: guidance settings (the
//! route's [`RouteConfig`] with its [`FinalValues`], filled once, and the [`PathConfig`] and
//! [`OcConfig`] that embed it), Algorithm 3's wrapper ([`Avoid`]), the simulator, autopilot,
//! limits and environment of a run, and the run itself ([`run_scenario`], [`run_scenario_with`],
//! [`fly_guidance`]). Flying a scenario with a named method is [`super::fly`].
//!
//! This is the only place that knows both the file format and the guidance, control and world
//! types: the layers below never name a scenario.

use super::Scenario;
use crate::control::Autopilot;
use crate::db::lookup::Lookup;
use crate::guidance::aim::DEFAULT_AIM_FRACTION;
use crate::guidance::avoid::{Avoid, Episode};
use crate::guidance::ilos::{PathConfig, PathGuidance, Steering, DEFAULT_LOOKAHEAD};
use crate::guidance::los::LosGuidance;
use crate::guidance::mission::{
    run_mission_in, MissionEnv, MissionLimits, MissionResult, NavSetup,
};
use crate::guidance::oc::{
    OcConfig, OcGuidance, DEFAULT_FINAL_APPROACH, DEFAULT_MAX_ENTRIES, DEFAULT_STALL_PROGRESS,
};
use crate::guidance::route::{FinalValues, RouteConfig};
use crate::guidance::Guidance;
use crate::input::InputError;
use crate::nav::NavError;
use crate::sim::{Simulator, State};
use crate::vehicle::{NonlinearModel, VehicleParams};
use crate::world::sonar::Sonar;
use nalgebra::{Vector3, Vector4, Vector6};

/// How guidance and autopilots learn the vehicle's state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum NavMode {
    /// The true state.
    #[default]
    Truth,
    /// The EKF of Chapter 6 on the scenario's `[nav]` sensors (`[nav_sim]` seed and rate).
    Ekf,
}

/// Why a scenario could not be flown (only a scenario changed after validation can fail).
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// A field the run needs is invalid, e.g. `autopilot.thruster_weight` outside
    /// `0 < Gamma <= 2` (Eq 4.18).
    #[error(transparent)]
    Invalid(#[from] InputError),
    /// The navigation could not start (an invalid `[nav]`, or a non-finite initial estimate).
    #[error("{0}")]
    Nav(#[from] NavError),
}

impl Scenario {
    /// The vehicle of `[vehicle]`: its file (or the DST-R-100-4 preset) with the overrides,
    /// validated. Errors in the file name that file; errors of an override name
    /// `vehicle.<field>`.
    pub fn vehicle_params(&self) -> Result<VehicleParams, InputError> {
        let v = &self.vehicle;
        let base = match &v.file {
            Some(f) => VehicleParams::from_file(f)?,
            None => VehicleParams::dst_r100_4(),
        };
        if v.overrides.is_empty() {
            return Ok(base);
        }
        base.with_overrides(&v.overrides)
            .map_err(|e| e.within("vehicle"))
    }

    /// The `[final]` values in SI units.
    pub fn final_values(&self) -> FinalValues {
        FinalValues {
            u: self.final_values.u,
            w: self.final_values.w,
            psi: self.final_values.psi_deg.map(f64::to_radians),
        }
    }

    /// The route's settings of every guidance law, from the `[route]` and `[final]` tables.
    pub fn route_config(&self) -> RouteConfig {
        RouteConfig {
            plane: self.plane(),
            rho: self.route.acceptance_radius,
            rho_max: self.rho_max(),
            final_radius: self.final_radius(),
            cruise_speed: self.route.cruise_speed,
            heave_speed: self.route.heave_speed,
            final_values: self.final_values(),
        }
    }

    /// LOS guidance over the route, holding the start heading (pitch plane) and depth (yaw
    /// plane).
    pub fn los_guidance(&self) -> LosGuidance {
        LosGuidance::new(
            self.route_config(),
            self.waypoints_ned(),
            self.initial.position,
            self.initial.heading_deg.to_radians(),
        )
    }

    /// The path-following settings with `steering` and the default lookahead.
    pub fn path_config(&self, steering: Steering) -> PathConfig {
        PathConfig {
            route: self.route_config(),
            steering,
            lookahead: DEFAULT_LOOKAHEAD,
        }
    }

    /// Path following (ILOS, ALOS, or LOS by pursuit) over the route from the start.
    pub fn path_guidance(&self, steering: Steering) -> PathGuidance {
        PathGuidance::new(
            self.path_config(steering),
            self.waypoints_ned(),
            self.initial.position,
            self.initial.heading_deg.to_radians(),
        )
    }

    /// The OC guidance settings with distance constant `kappa` (Sec 5.3.4: 2.2); the circle of
    /// acceptance is the scenario's (`rho = 3 m` in the shipped OC scenarios).
    pub fn oc_config(&self, kappa: f64) -> OcConfig {
        OcConfig {
            route: self.route_config(),
            kappa,
            max_entries: DEFAULT_MAX_ENTRIES,
            stall_progress: DEFAULT_STALL_PROGRESS,
            final_approach: DEFAULT_FINAL_APPROACH,
            aim_fraction: DEFAULT_AIM_FRACTION,
            accelerate_on_los: true,
            current: self.current.velocity,
        }
    }

    /// OC guidance over the route with the look-up `lookup` and distance constant `kappa`.
    pub fn oc_guidance<'a>(&self, lookup: Lookup<'a>, kappa: f64) -> OcGuidance<'a> {
        OcGuidance::new(
            self.oc_config(kappa),
            lookup,
            self.waypoints_ned(),
            self.initial.position[2],
        )
    }

    /// `inner` wrapped in Algorithm 3 with the route's waypoints and the `[avoidance]` settings.
    pub fn avoid<G: Guidance>(&self, inner: G) -> Avoid<G> {
        Avoid::new(inner, self.waypoints_ned(), self.avoidance)
    }

    /// The start state: position, heading and body speeds, thrusters off.
    pub fn initial_state(&self) -> State {
        let p = self.initial.position;
        let mut st = State::at_rest(Vector6::new(
            p[0],
            p[1],
            p[2],
            0.0,
            0.0,
            self.initial.heading_deg.to_radians(),
        ));
        st.nu[0] = self.initial.speeds[0];
        st.nu[1] = self.initial.speeds[1];
        st.nu[2] = self.initial.speeds[2];
        st
    }

    /// The `[sim]` limits of a run.
    pub fn limits(&self) -> MissionLimits {
        MissionLimits {
            t_max: self.sim.t_max,
            stuck_time: self.sim.stuck_time,
            record_dt: self.sim.record_dt,
        }
    }

    /// The nonlinear 6-DOF model of `params` stepped at `[sim] dt`, in the `[current]`.
    pub fn simulator(&self, params: &VehicleParams) -> Simulator<NonlinearModel> {
        let mut sim = Simulator::new(NonlinearModel::new(params.clone()), self.sim.dt);
        sim.current = Vector3::from(self.current.velocity);
        sim
    }

    /// The autopilots of `params` with the `[autopilot]` gains and thruster weight.
    pub fn autopilot(&self, params: &VehicleParams) -> Result<Autopilot, RunError> {
        let gamma = self.autopilot.thruster_weight;
        Autopilot::new(params, self.autopilot.gains)
            .with_thruster_weight(gamma)
            .ok_or_else(|| {
                let reason = format!("{gamma} is outside 0 < Gamma <= 2 (Eq 4.18)");
                RunError::Invalid(InputError::invalid("autopilot.thruster_weight", reason))
            })
    }

    /// The environment of a run: the obstacles, the sonar (when there are obstacles) with
    /// Algorithm 3's decision period, and the navigation for `mode`.
    pub fn env(&self, mode: NavMode) -> MissionEnv {
        let obstacles = self.obstacles();
        let sonar =
            (!obstacles.is_empty()).then(|| (Sonar::new(self.sonar), self.avoidance.period_s));
        let nav = (mode == NavMode::Ekf).then(|| self.nav_setup());
        MissionEnv {
            obstacles,
            sonar,
            nav,
        }
    }

    /// The EKF in the loop: `[nav]`, the `[nav_sim]` seed, initial error and filter rate.
    pub fn nav_setup(&self) -> NavSetup {
        let p = self.initial.position;
        let e = self.nav_sim.initial_error;
        NavSetup {
            config: self.nav_config(),
            seed: self.nav_sim.seed,
            x0: Vector4::new(
                p[0] + e[0],
                p[1] + e[1],
                p[2] + e[2],
                self.initial.heading_deg.to_radians() + e[3].to_radians(),
            ),
            period: 1.0 / self.nav_sim.filter_rate_hz,
        }
    }
}

/// Fly the validated scenario `s` with `guidance` on the nonlinear 6-DOF model of `params`,
/// with the scenario's current, autopilot gains, thruster weight and limits, and its obstacles
/// (collision detection; sonar scans for a guidance that uses them, such as [`Avoid`]).
/// Guidance and autopilots see the true state.
pub fn run_scenario<G: Guidance>(
    s: &Scenario,
    params: &VehicleParams,
    guidance: &mut G,
) -> Result<MissionResult, RunError> {
    run_scenario_with(s, params, guidance, NavMode::Truth)
}

/// [`run_scenario`] with the navigation `mode`.
pub fn run_scenario_with<G: Guidance>(
    s: &Scenario,
    params: &VehicleParams,
    guidance: &mut G,
    mode: NavMode,
) -> Result<MissionResult, RunError> {
    let sim = s.simulator(params);
    let mut autopilot = s.autopilot(params)?;
    let env = s.env(mode);
    run_mission_in(
        &sim,
        &mut autopilot,
        guidance,
        s.initial_state(),
        &s.limits(),
        &env,
    )
    .map_err(|e| match e {
        NavError::Invalid(e) => RunError::Invalid(e.within("nav")),
        other => RunError::Nav(other),
    })
}

/// A scenario flown by a guidance: the run, Algorithm 3's avoidance episodes (none without
/// obstacles) and the guidance, to read what it logged.
pub struct GuidanceFlight<G> {
    /// The run.
    pub result: MissionResult,
    /// Algorithm 3's episodes.
    pub episodes: Vec<Episode>,
    /// The guidance after the run.
    pub guidance: G,
}

/// Fly guidance `g` through `s` with the vehicle `params` on the navigation `mode`, as
/// [`super::fly`] flies a method: wrapped in Algorithm 3 when the scenario has obstacles (unless
/// `avoidance.enabled = false`). For a guidance of one's own (or one with settings other than
/// the scenario's); a named method flies through [`super::fly`].
pub fn fly_guidance<G: Guidance>(
    s: &Scenario,
    params: &VehicleParams,
    g: G,
    mode: NavMode,
) -> Result<GuidanceFlight<G>, RunError> {
    if !s.obstacles.is_empty() && s.avoidance.enabled {
        let mut w = s.avoid(g);
        let result = run_scenario_with(s, params, &mut w, mode)?;
        Ok(GuidanceFlight {
            result,
            episodes: w.episodes().to_vec(),
            guidance: w.into_inner(),
        })
    } else {
        let mut guidance = g;
        let result = run_scenario_with(s, params, &mut guidance, mode)?;
        Ok(GuidanceFlight {
            result,
            episodes: Vec::new(),
            guidance,
        })
    }
}
