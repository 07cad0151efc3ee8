//! Scenarios, the setup layer on top of the library: the file format (TOML: initial state,
//! route, final values, current, autopilot and simulation limits, obstacles, navigation) and,
//! in [`setup`], the objects a validated scenario gives the layers below (guidance settings,
//! simulator, autopilot, environment) and the run itself; in [`flight`], the one way to fly a
//! scenario with a named guidance method ([`fly`]). docs/scenario-format.md documents
//! every field; `scenarios/` holds the shipped ones. Nothing below this module names it.
//!
//! Every table denies unknown fields, so a typo is an error, not a silently ignored setting
//! (`[vehicle]` too: its overrides are checked against the parameter set's fields).
//! `[vehicle]` ([`VehicleSection`]) names the vehicle flown: a parameter file, overrides of its
//! fields, or both; without it the DST-R-100-4 preset flies.
//! Optional tables for obstacle avoidance (`[[obstacle]]`, `[sonar]`, `[avoidance]`, Sec 5.5)
//! and navigation (`[nav]`, the [`NavConfig`] of Chapter 6, and `[nav_sim]`) are optional
//! fields of [`Scenario`]; a scenario without them flies as before.
//!
//! Errors ([`InputError`]) name the file and the field; parse errors also the line and column
//! (from the TOML parser's span). The checks are in `validate.rs`, one step per table
//! ([`crate::input::Validate`]).

pub mod flight;
pub mod setup;
mod validate;

pub use flight::{fly, Flight, FlyError, FlySettings, MethodLog};
pub use setup::{fly_guidance, run_scenario, run_scenario_with, GuidanceFlight, NavMode, RunError};

use crate::control::AutopilotGains;
use crate::guidance::avoid::AvoidConfig;
use crate::guidance::{Plane, DEFAULT_ACCEPTANCE_RADIUS};
use crate::input::InputError;
use crate::nav::NavConfig;
use crate::world::sonar::SonarConfig;
use crate::world::{Obstacle, Shape};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Deepest waypoint or start accepted (m). The thesis gives no depth rating; 100 m is a sanity
/// bound (a mini ROV's tether and housings are rated for tens of metres, the sonar of Sec 5.5
/// for 100 m).
pub const MAX_DEPTH: f64 = 100.0;
/// Largest distance of any waypoint from the start accepted (m), a sanity bound.
pub const MAX_EXTENT: f64 = 10_000.0;
/// Most samples a run may record, `t_max / record_dt` (the final state is recorded besides).
/// Each sample is about 170 bytes in memory and 200 bytes of CSV, so a run at the limit holds
/// about 0.2 GB of samples (more with `--out` and `--plot`); a scenario that could record more
/// is refused before the run, instead of exhausting memory during it.
pub const MAX_RECORDS: f64 = 1e6;

/// `[initial]`: the start state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Initial {
    /// Position `[x, y, z]` in NED metres (z positive down).
    #[serde(default)]
    pub position: [f64; 3],
    /// Heading `psi` (deg).
    #[serde(default)]
    pub heading_deg: f64,
    /// Body speeds `[u, v, w]` (m/s).
    #[serde(default)]
    pub speeds: [f64; 3],
}

/// `[route]`: waypoints and the LOS settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Route {
    /// Waypoints in NED metres: all `[x, y]` (yaw plane, at the start depth) or all `[x, y, z]`.
    pub waypoints: Vec<Vec<f64>>,
    /// Guidance plane; default `yaw` for 2D waypoints, `3d` for 3D ones.
    #[serde(default)]
    pub plane: Option<Plane>,
    /// Radius `rho` of the circle/sphere of acceptance (m), Eq 5.3/5.7/5.8; default two vehicle
    /// lengths, 1.2 m.
    #[serde(default = "default_rho")]
    pub acceptance_radius: f64,
    /// Maximum miss distance `rho_max` (m) of missed-waypoint detection (Eq 5.4), `> rho`;
    /// default `2 rho`.
    #[serde(default)]
    pub rho_max: Option<f64>,
    /// Distance to the last waypoint below which the final values are the references (m),
    /// Sec 5.2.1 ("the same or greater than rho_max"); default `rho_max`.
    #[serde(default)]
    pub final_radius: Option<f64>,
    /// Cruise surge speed (m/s); the `u_max` of Algorithm 1. Default 0.7.
    #[serde(default = "default_cruise")]
    pub cruise_speed: f64,
    /// Heave speed limit of Algorithm 1, its `w_max` (m/s). Default 0.4.
    #[serde(default = "default_heave")]
    pub heave_speed: f64,
}

impl Route {
    /// A route through `waypoints` (all `[x, y]` or all `[x, y, z]`, NED metres) with the
    /// default settings of every other field.
    pub fn new(waypoints: Vec<Vec<f64>>) -> Self {
        Self {
            waypoints,
            plane: None,
            acceptance_radius: default_rho(),
            rho_max: None,
            final_radius: None,
            cruise_speed: default_cruise(),
            heave_speed: default_heave(),
        }
    }
}

fn default_rho() -> f64 {
    DEFAULT_ACCEPTANCE_RADIUS
}
fn default_cruise() -> f64 {
    0.7
}
fn default_heave() -> f64 {
    0.4
}

/// `[final]`: final values at the last waypoint (Sec 5.2.1-5.2.3). Each is optional.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Final {
    /// Final surge speed `u_f` (m/s).
    #[serde(default)]
    pub u: Option<f64>,
    /// Final heave speed `w_f` (m/s), pitch plane and 3D; its sign must match the climb or dive
    /// of the last leg (Sec 5.2.2).
    #[serde(default)]
    pub w: Option<f64>,
    /// Final heading `psi_f` (deg), yaw plane and 3D.
    #[serde(default)]
    pub psi_deg: Option<f64>,
}

/// `[current]`: the earth-fixed ocean current (Eq 5.34).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Current {
    /// `[u_c^E, v_c^E, w_c^E]` (m/s, NED), constant.
    #[serde(default)]
    pub velocity: [f64; 3],
}

/// `[autopilot]`: the force distribution law's thruster weight and optional gains.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AutopilotSection {
    /// Thruster weight `Gamma`, `0 < Gamma <= 2` (Eq 4.17-4.18); default 2 (unrestricted).
    #[serde(default = "default_gamma")]
    pub thruster_weight: f64,
    /// Gains; default the tuned ones ([`AutopilotGains::default`]).
    #[serde(default)]
    pub gains: AutopilotGains,
}

fn default_gamma() -> f64 {
    crate::control::distribution::GAMMA_UNRESTRICTED
}

impl Default for AutopilotSection {
    fn default() -> Self {
        Self {
            thruster_weight: default_gamma(),
            gains: AutopilotGains::default(),
        }
    }
}

/// `[sim]`: simulation limits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimSection {
    /// Time limit (s); the run stops with reason "time limit" after it. Default 1000.
    #[serde(default = "default_t_max")]
    pub t_max: f64,
    /// Integration and control step (s), `0 < dt <= 0.05`. Default 0.01.
    #[serde(default = "default_dt")]
    pub dt: f64,
    /// The run stops as "stuck" if the distance to the active waypoint has not dropped by
    /// 0.1 m for this long (s). Default 60.
    #[serde(default = "default_stuck")]
    pub stuck_time: f64,
    /// Interval of the recorded samples (CSV, plot) (s), at least `dt`. Default 0.1.
    #[serde(default = "default_record")]
    pub record_dt: f64,
}

fn default_t_max() -> f64 {
    1000.0
}
fn default_dt() -> f64 {
    0.01
}
fn default_stuck() -> f64 {
    60.0
}
fn default_record() -> f64 {
    0.1
}

impl Default for SimSection {
    fn default() -> Self {
        Self {
            t_max: default_t_max(),
            dt: default_dt(),
            stuck_time: default_stuck(),
            record_dt: default_record(),
        }
    }
}

/// A scenario file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// A short name.
    #[serde(default)]
    pub name: String,
    /// What the scenario shows (free text).
    #[serde(default)]
    pub description: String,
    /// Start state.
    #[serde(default = "default_initial")]
    pub initial: Initial,
    /// Waypoints and LOS settings.
    pub route: Route,
    /// Final values at the last waypoint.
    #[serde(default, rename = "final")]
    pub final_values: Final,
    /// Ocean current.
    #[serde(default)]
    pub current: Current,
    /// Autopilot settings.
    #[serde(default)]
    pub autopilot: AutopilotSection,
    /// Simulation limits.
    #[serde(default)]
    pub sim: SimSection,
    /// Obstacles, `[[obstacle]]` tables (Sec 5.5).
    #[serde(default, rename = "obstacle", skip_serializing_if = "Vec::is_empty")]
    pub obstacles: Vec<ObstacleSpec>,
    /// The forward-looking sonar (Sec 5.5, Fig 5.32).
    #[serde(default)]
    pub sonar: SonarConfig,
    /// Algorithm 3's settings.
    #[serde(default)]
    pub avoidance: AvoidConfig,
    /// Navigation sensors and filter (Chapter 6), used by `rov-oc guide --nav ekf`; `None`
    /// means the defaults of [`NavConfig`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub nav: Option<NavConfig>,
    /// How the navigation is simulated (noise seed, filter rate, initial estimate).
    #[serde(default)]
    pub nav_sim: NavSim,
    /// The vehicle flown; absent: the DST-R-100-4 preset.
    #[serde(default, skip_serializing_if = "VehicleSection::is_preset")]
    pub vehicle: VehicleSection,
}

/// `[vehicle]`: the vehicle a scenario flies. `file` names a parameter set (TOML or JSON, as
/// `rov-oc params` and `rov-oc params --json` print it; a relative path is relative to the
/// scenario's directory); every other field overrides the file's (or, without a file, the
/// DST-R-100-4 preset's), e.g. `mass = 16.2` or `thrusters = { t_max = 30.0 }`. The result is
/// validated like any parameter file ([`VehicleParams`](crate::vehicle::VehicleParams)).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct VehicleSection {
    /// A parameter file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub file: Option<PathBuf>,
    /// Fields of the parameter set to replace (unknown ones are an error).
    #[serde(flatten)]
    pub overrides: toml::Table,
}

impl VehicleSection {
    /// No file and no override: the preset.
    pub fn is_preset(&self) -> bool {
        self.file.is_none() && self.overrides.is_empty()
    }
}

/// `[[obstacle]]`: a circle (`center` and `radius`) or a polygon (`vertices`) in the
/// horizontal plane, optionally limited to a depth range.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleSpec {
    /// A label (free text).
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub name: String,
    /// Circle centre `[x, y]` (m, NED).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub center: Option<[f64; 2]>,
    /// Circle radius (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// Polygon vertices `[[x, y], ...]` (m, NED), at least 3, simple (not self-intersecting).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vertices: Option<Vec<[f64; 2]>>,
    /// `[z_top, z_bottom]` (m, positive down), `z_top < z_bottom`; absent: the whole water
    /// column.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub depth: Option<[f64; 2]>,
}

impl ObstacleSpec {
    /// The obstacle (for a validated spec; an invalid one gives a degenerate circle).
    pub fn obstacle(&self) -> Obstacle {
        let shape = match (&self.vertices, self.center, self.radius) {
            (Some(v), _, _) => Shape::Polygon {
                vertices: v.clone(),
            },
            (None, c, r) => Shape::Circle {
                center: c.unwrap_or([0.0; 2]),
                radius: r.unwrap_or(0.0),
            },
        };
        Obstacle {
            shape,
            depth: self.depth,
        }
    }
}

/// `[nav_sim]`: how `--nav ekf` simulates the navigation (the sensor and filter settings are
/// `[nav]`, [`NavConfig`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NavSim {
    /// Seed of the sensor noise (every reading is fixed by it).
    pub seed: u64,
    /// Filter rate (Hz): prediction with the DVL/IMU inputs, and the rate at which the
    /// estimate and the input readings reach guidance and autopilots. Default 10 Hz, the rate
    /// `[nav]`'s defaults were tuned at (`docs/navigation.md`).
    pub filter_rate_hz: f64,
    /// Initial estimate minus the true start `[dx, dy, dz, dpsi_deg]` (m, m, m, deg); the
    /// thesis' worst guess against a start at the origin was `[5, 5, 5, 57.3]`.
    pub initial_error: [f64; 4],
}

impl Default for NavSim {
    fn default() -> Self {
        Self {
            seed: 1,
            filter_rate_hz: 10.0,
            initial_error: [0.0; 4],
        }
    }
}

fn default_initial() -> Initial {
    Initial {
        position: [0.0; 3],
        heading_deg: 0.0,
        speeds: [0.0; 3],
    }
}

impl Scenario {
    /// A scenario named `name` flying `route` from the start `initial`, every other table at
    /// its default (not validated: [`crate::input::Validate::validate`] checks it).
    pub fn new(name: &str, initial: Initial, route: Route) -> Self {
        Self {
            name: name.to_string(),
            description: String::new(),
            initial,
            route,
            final_values: Final::default(),
            current: Current::default(),
            autopilot: AutopilotSection::default(),
            sim: SimSection::default(),
            obstacles: Vec::new(),
            sonar: SonarConfig::default(),
            avoidance: AvoidConfig::default(),
            nav: None,
            nav_sim: NavSim::default(),
            vehicle: VehicleSection::default(),
        }
    }

    /// Parse and validate a scenario; errors name `file`, the field and (for parse errors) the
    /// line.
    pub fn from_toml_str(text: &str, file: &str) -> Result<Self, InputError> {
        crate::input::from_toml_str(text, file)
    }

    /// Load and validate a scenario file; a relative `[vehicle] file` is taken relative to the
    /// scenario's directory.
    pub fn from_file(path: &Path) -> Result<Self, InputError> {
        use crate::input::Validate;
        let text = crate::input::read_mission_text(path)?;
        let file = path.display().to_string();
        let mut s: Self = crate::input::parse(&text, Some(&file))?;
        // As `crate::input::from_toml_str` reads: exact array lengths, errors at their line.
        crate::input::check_shapes(&text, &s).map_err(|e| e.in_file(&file))?;
        if let (Some(f), Some(dir)) = (&s.vehicle.file, path.parent()) {
            if f.is_relative() {
                s.vehicle.file = Some(dir.join(f));
            }
        }
        s.validate().map_err(|e| e.located(&text).in_file(&file))?;
        Ok(s)
    }

    /// The scenario as TOML text, every table written out (round-trips through
    /// [`Self::from_toml_str`]).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a scenario serializes to TOML")
    }

    /// The guidance plane (explicit, or inferred from the waypoints' dimension).
    pub fn plane(&self) -> Plane {
        self.route.plane.unwrap_or(
            if self.route.waypoints.first().is_some_and(|w| w.len() == 3) {
                Plane::ThreeD
            } else {
                Plane::Yaw
            },
        )
    }

    /// The waypoints as NED `[x, y, z]`; 2D ones at the start depth.
    pub fn waypoints_ned(&self) -> Vec<[f64; 3]> {
        let z0 = self.initial.position[2];
        self.route
            .waypoints
            .iter()
            .map(|w| {
                [
                    w[0],
                    w.get(1).copied().unwrap_or(0.0),
                    w.get(2).copied().unwrap_or(z0),
                ]
            })
            .collect()
    }

    /// `rho_max` (explicit or `2 rho`).
    pub fn rho_max(&self) -> f64 {
        self.route
            .rho_max
            .unwrap_or(2.0 * self.route.acceptance_radius)
    }

    /// The final-values radius: explicit, or `rho_max` or, when larger, the acceptance radius
    /// plus [`crate::guidance::approach::SETTLE_TIME`] at the cruise speed, so that the surge
    /// loop has settled on `u_f` when the waypoint is accepted (Sec 5.2.1 asks for a radius
    /// "the same or greater than rho_max").
    pub fn final_radius(&self) -> f64 {
        let settle = self.route.acceptance_radius
            + crate::guidance::approach::SETTLE_TIME * self.route.cruise_speed;
        self.route
            .final_radius
            .unwrap_or(self.rho_max().max(settle))
    }

    /// The obstacles of the `[[obstacle]]` tables.
    pub fn obstacles(&self) -> Vec<Obstacle> {
        self.obstacles.iter().map(ObstacleSpec::obstacle).collect()
    }

    /// The `[nav]` configuration, or the defaults.
    pub fn nav_config(&self) -> NavConfig {
        self.nav.unwrap_or_default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MIN: &str = "[route]\nwaypoints = [[10.0, 0.0]]\n";

    #[test]
    fn minimal_scenario_gets_the_defaults() {
        let s = Scenario::from_toml_str(MIN, "m.toml").unwrap();
        assert_eq!(s.route.acceptance_radius, 1.2);
        assert_eq!(s.rho_max(), 2.4);
        assert_eq!(s.plane(), Plane::Yaw);
        assert_eq!(s.waypoints_ned(), vec![[10.0, 0.0, 0.0]]);
    }
}
