//! The scenario file format (TOML): initial state, route, final values, current, autopilot and
//! simulation limits. docs/scenario-format.md documents every field; `scenarios/` holds the
//! shipped ones.
//!
//! Every table denies unknown fields, so a typo is an error, not a silently ignored setting.
//! Optional tables for obstacle avoidance (`[[obstacle]]`, `[sonar]`, `[avoidance]`, Sec 5.5)
//! and navigation (`[nav]`, the [`NavConfig`] of Chapter 6, and `[nav_sim]`) are optional
//! fields of [`Scenario`]; a scenario without them flies as before.
//!
//! Errors name the file and the field; parse errors also the line and column (from the TOML
//! parser's span).

use crate::control::AutopilotGains;
use crate::guidance::avoid::AvoidConfig;
use crate::nav::NavConfig;
use crate::vehicle::params::U_MAX;
use crate::world::sonar::SonarConfig;
use crate::world::{Obstacle, Shape};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Length of the DST-R-100-4 (m): the front and aft cylinders of Sec 3.3 (Fig 3.5) are each
/// `L = 0.3 m` long, so the hull is 0.6 m long.
pub const VEHICLE_LENGTH: f64 = 0.6;
/// Default radius of the circle (sphere) of acceptance: two vehicle lengths (Sec 5.2.1, after the thesis' reference 21).
pub const DEFAULT_ACCEPTANCE_RADIUS: f64 = 2.0 * VEHICLE_LENGTH;
/// Maximum heave speed `w_max` (m/s), Eq 4.15.
pub const W_MAX: f64 = 0.5;
/// Maximum sway speed `v_max` (m/s), Eq 4.15.
pub const V_MAX: f64 = 0.55;
/// Deepest waypoint or start accepted (m). The thesis gives no depth rating; 100 m is a sanity
/// bound (a mini ROV's tether and housings are rated for tens of metres, the sonar of Sec 5.5
/// for 100 m).
pub const MAX_DEPTH: f64 = 100.0;
/// Largest distance of any waypoint from the start accepted (m), a sanity bound.
pub const MAX_EXTENT: f64 = 10_000.0;

/// Errors from loading or validating a scenario (file, line, field).
pub type ScenarioError = crate::toml_file::FileError;

/// Which plane the LOS guidance works in (Sec 5.2.1-5.2.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Plane {
    /// Yaw plane (Sec 5.2.1): heading from the LOS angle (Eq 5.1), depth held at the start depth.
    Yaw,
    /// Pitch plane (Sec 5.2.2): heading held, surge and heave speeds by Algorithm 1.
    Pitch,
    /// 3D (Sec 5.2.3): heading from Eq 5.1, surge and heave speeds by Algorithm 1, sphere of
    /// acceptance (Eq 5.8).
    #[serde(rename = "3d")]
    ThreeD,
}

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

    /// Check the spec; `Err((field, reason))` with the field relative to the table.
    fn validate(&self) -> Result<(), (String, String)> {
        let fin = |f: &str, v: f64| {
            if v.is_finite() {
                Ok(())
            } else {
                Err((f.to_string(), "must be a finite number".to_string()))
            }
        };
        match (&self.vertices, self.center, self.radius) {
            (Some(_), Some(_), _) | (Some(_), _, Some(_)) => {
                return Err((
                    "vertices".into(),
                    "give either `center` and `radius` (circle) or `vertices` (polygon)".into(),
                ))
            }
            (None, None, None) => {
                return Err((
                    "center".into(),
                    "missing: give `center` and `radius` (circle) or `vertices` (polygon)".into(),
                ))
            }
            (None, None, Some(_)) => {
                return Err(("center".into(), "missing: a circle needs a centre".into()))
            }
            (None, Some(_), None) => {
                return Err(("radius".into(), "missing: a circle needs a radius".into()))
            }
            (None, Some(c), Some(r)) => {
                fin("center[0]", c[0])?;
                fin("center[1]", c[1])?;
                fin("radius", r)?;
                if r <= 0.0 {
                    return Err(("radius".into(), format!("{r} m must be > 0")));
                }
                if r > MAX_EXTENT {
                    return Err((
                        "radius".into(),
                        format!("{r} m is beyond the {MAX_EXTENT} m limit"),
                    ));
                }
            }
            (Some(v), None, None) => {
                if v.len() < 3 {
                    return Err((
                        "vertices".into(),
                        format!("has {} vertices; a polygon needs at least 3", v.len()),
                    ));
                }
                for (i, p) in v.iter().enumerate() {
                    fin(&format!("vertices[{i}][0]"), p[0])?;
                    fin(&format!("vertices[{i}][1]"), p[1])?;
                }
                if crate::world::polygon_area2(v).abs() < 1e-9 {
                    return Err(("vertices".into(), "the polygon has zero area".into()));
                }
                if crate::world::polygon_self_intersects(v) {
                    return Err((
                        "vertices".into(),
                        "the polygon intersects itself; give the vertices in order around it"
                            .into(),
                    ));
                }
            }
        }
        if let Some([top, bottom]) = self.depth {
            fin("depth[0]", top)?;
            fin("depth[1]", bottom)?;
            if top >= bottom {
                return Err((
                    "depth".into(),
                    format!("[z_top, z_bottom] = [{top}, {bottom}] needs z_top < z_bottom (z is positive down)"),
                ));
            }
        }
        Ok(())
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
    /// Parse and validate a scenario; errors name `file`, the field and (for parse errors) the
    /// line.
    pub fn from_toml_str(text: &str, file: &str) -> Result<Self, ScenarioError> {
        let s: Self = crate::toml_file::parse(text, file)?;
        s.validate()
            .map_err(|e| crate::toml_file::invalid(file, e))?;
        Ok(s)
    }

    /// Load and validate a scenario file.
    pub fn from_file(path: &Path) -> Result<Self, ScenarioError> {
        let text = crate::toml_file::read_text(path)?;
        Self::from_toml_str(&text, &path.display().to_string())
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

    /// Check every field; `Err((field, reason))`.
    pub fn validate(&self) -> Result<(), (String, String)> {
        let bad = |f: &str, r: &str| Err((f.to_string(), r.to_string()));
        let finite = |f: &str, v: f64| -> Result<(), (String, String)> {
            if v.is_finite() {
                Ok(())
            } else {
                bad(f, "must be a finite number")
            }
        };
        let in_range = |f: &str, v: f64, lo: f64, hi: f64, what: &str| {
            finite(f, v)?;
            if v < lo || v > hi {
                return Err((f.to_string(), format!("{v} is outside {what}")));
            }
            Ok(())
        };
        // Initial state.
        for (i, v) in self.initial.position.iter().enumerate() {
            finite(&format!("initial.position[{i}]"), *v)?;
        }
        in_range(
            "initial.position[2]",
            self.initial.position[2],
            0.0,
            MAX_DEPTH,
            &format!("[0, {MAX_DEPTH}] m (z is depth, positive down)"),
        )?;
        in_range(
            "initial.heading_deg",
            self.initial.heading_deg,
            -360.0,
            360.0,
            "[-360, 360] deg",
        )?;
        let [u, v, w] = self.initial.speeds;
        in_range(
            "initial.speeds[0]",
            u,
            -U_MAX,
            U_MAX,
            "+-u_max = 1.3 m/s (Eq 4.15)",
        )?;
        in_range(
            "initial.speeds[1]",
            v,
            -V_MAX,
            V_MAX,
            "+-v_max = 0.55 m/s (Eq 4.15)",
        )?;
        in_range(
            "initial.speeds[2]",
            w,
            -W_MAX,
            W_MAX,
            "+-w_max = 0.5 m/s (Eq 4.15)",
        )?;
        // Route.
        let r = &self.route;
        if r.waypoints.is_empty() {
            return bad("route.waypoints", "needs at least one waypoint");
        }
        let dim = r.waypoints[0].len();
        for (k, wp) in r.waypoints.iter().enumerate() {
            let f = format!("route.waypoints[{k}]");
            if wp.len() != 2 && wp.len() != 3 {
                return Err((
                    f,
                    format!("has {} components; give [x, y] or [x, y, z]", wp.len()),
                ));
            }
            if wp.len() != dim {
                return Err((
                    f,
                    "mixes 2D and 3D waypoints; give all [x, y] or all [x, y, z]".into(),
                ));
            }
            for (i, c) in wp.iter().enumerate() {
                finite(&format!("{f}[{i}]"), *c)?;
            }
            if let Some(z) = wp.get(2) {
                if *z < 0.0 {
                    return Err((
                        format!("{f}[2]"),
                        format!("z = {z} m is above the surface (NED: z is depth, positive down)"),
                    ));
                }
                if *z > MAX_DEPTH {
                    return Err((
                        format!("{f}[2]"),
                        format!("z = {z} m is deeper than the {MAX_DEPTH} m limit: unreachable"),
                    ));
                }
            }
            let d = ((wp[0] - self.initial.position[0]).powi(2)
                + (wp[1] - self.initial.position[1]).powi(2))
            .sqrt();
            if d > MAX_EXTENT {
                return Err((
                    f,
                    format!("is {d:.0} m from the start, beyond the {MAX_EXTENT} m limit"),
                ));
            }
        }
        in_range(
            "route.acceptance_radius",
            r.acceptance_radius,
            1e-3,
            1000.0,
            "(0, 1000] m",
        )?;
        if r.acceptance_radius <= 0.0 {
            return bad("route.acceptance_radius", "must be positive");
        }
        if let Some(m) = r.rho_max {
            finite("route.rho_max", m)?;
            if m <= r.acceptance_radius {
                return Err((
                    "route.rho_max".into(),
                    format!(
                        "{m} m must exceed acceptance_radius = {} m (Eq 5.4)",
                        r.acceptance_radius
                    ),
                ));
            }
        }
        if let Some(fr) = r.final_radius {
            finite("route.final_radius", fr)?;
            if fr < r.acceptance_radius {
                return Err((
                    "route.final_radius".into(),
                    format!(
                        "{fr} m is below acceptance_radius = {} m",
                        r.acceptance_radius
                    ),
                ));
            }
        }
        in_range(
            "route.cruise_speed",
            r.cruise_speed,
            0.01,
            U_MAX,
            "(0, 1.3] m/s (u_max, Eq 4.15)",
        )?;
        in_range(
            "route.heave_speed",
            r.heave_speed,
            0.01,
            W_MAX,
            "(0, 0.5] m/s (w_max, Eq 4.15)",
        )?;
        let plane = self.plane();
        match plane {
            Plane::Yaw if dim == 3 => {
                for (k, wp) in r.waypoints.iter().enumerate() {
                    if (wp[2] - self.initial.position[2]).abs() > 1e-9 {
                        return Err((format!("route.waypoints[{k}][2]"), "the yaw plane holds the start depth; use plane = \"3d\" for depth changes".into()));
                    }
                }
            }
            Plane::Pitch | Plane::ThreeD if dim == 2 => {
                return bad(
                    "route.plane",
                    "the pitch plane and 3D need [x, y, z] waypoints",
                );
            }
            Plane::Pitch => {
                let (s, c) = self.initial.heading_deg.to_radians().sin_cos();
                for (k, wp) in r.waypoints.iter().enumerate() {
                    let dx = wp[0] - self.initial.position[0];
                    let dy = wp[1] - self.initial.position[1];
                    if (-s * dx + c * dy).abs() > 1e-6 {
                        return Err((format!("route.waypoints[{k}]"), "is off the pitch plane (the vertical plane through the start along the initial heading)".into()));
                    }
                }
            }
            _ => {}
        }
        // Final values.
        let fv = &self.final_values;
        if let Some(u) = fv.u {
            in_range("final.u", u, -U_MAX, U_MAX, "+-1.3 m/s (u_max, Eq 4.15)")?;
        }
        if let Some(w) = fv.w {
            in_range(
                "final.w",
                w,
                -r.heave_speed,
                r.heave_speed,
                "+-route.heave_speed",
            )?;
            if plane == Plane::Yaw {
                return bad(
                    "final.w",
                    "the yaw plane holds depth; w_f needs plane = \"pitch\" or \"3d\"",
                );
            }
        }
        if let Some(p) = fv.psi_deg {
            in_range("final.psi_deg", p, -360.0, 360.0, "[-360, 360] deg")?;
            if plane == Plane::Pitch {
                return bad(
                    "final.psi_deg",
                    "the pitch plane holds the heading; psi_f needs plane = \"yaw\" or \"3d\"",
                );
            }
        }
        // Current.
        for (i, c) in self.current.velocity.iter().enumerate() {
            finite(&format!("current.velocity[{i}]"), *c)?;
        }
        let [cx, cy, cz] = self.current.velocity;
        let ch = (cx * cx + cy * cy).sqrt();
        if ch >= r.cruise_speed {
            return Err(("current.velocity".into(), format!("horizontal current {ch:.2} m/s is not below the cruise speed {} m/s: waypoints upstream are unreachable", r.cruise_speed)));
        }
        if cz.abs() >= W_MAX {
            return Err((
                "current.velocity[2]".into(),
                format!("vertical current {cz} m/s is not below w_max = 0.5 m/s"),
            ));
        }
        // Autopilot.
        let a = &self.autopilot;
        if !crate::control::distribution::valid_gamma(a.thruster_weight) {
            return Err((
                "autopilot.thruster_weight".into(),
                format!("{} is outside 0 < Gamma <= 2 (Eq 4.18)", a.thruster_weight),
            ));
        }
        if let Some(f) = a.gains.invalid_field() {
            return Err((
                format!("autopilot.gains.{f}"),
                "must be a finite, non-negative number".into(),
            ));
        }
        // Simulation.
        let s = &self.sim;
        in_range("sim.dt", s.dt, 1e-4, 0.05, "[1e-4, 0.05] s")?;
        in_range("sim.t_max", s.t_max, s.dt, 1e6, "[dt, 1e6] s")?;
        in_range("sim.stuck_time", s.stuck_time, s.dt, 1e6, "[dt, 1e6] s")?;
        in_range("sim.record_dt", s.record_dt, s.dt, 1e6, "[dt, 1e6] s")?;
        // Obstacles, sonar, avoidance.
        let start = self.initial.position;
        let wps = self.waypoints_ned();
        for (i, o) in self.obstacles.iter().enumerate() {
            o.validate()
                .map_err(|(f, r)| (format!("obstacle[{i}].{f}"), r))?;
            let ob = o.obstacle();
            if ob.at_depth(start[2]) && ob.contains([start[0], start[1]]) {
                return Err((
                    format!("obstacle[{i}]"),
                    "covers the start position (initial.position)".into(),
                ));
            }
            for (k, w) in wps.iter().enumerate() {
                if ob.at_depth(w[2]) && ob.contains([w[0], w[1]]) {
                    return Err((
                        format!("obstacle[{i}]"),
                        format!("covers waypoint route.waypoints[{k}]: unreachable"),
                    ));
                }
            }
        }
        self.sonar
            .validate()
            .map_err(|(f, r)| (format!("sonar.{f}"), r))?;
        self.avoidance
            .validate()
            .map_err(|(f, r)| (format!("avoidance.{f}"), r))?;
        if self.avoidance.period_s < s.dt {
            return Err((
                "avoidance.period_s".into(),
                format!(
                    "{} s is shorter than sim.dt = {} s",
                    self.avoidance.period_s, s.dt
                ),
            ));
        }
        // Navigation.
        if let Some(n) = &self.nav {
            n.validate().map_err(|e| match e {
                crate::nav::NavError::Invalid { field, reason } => (field, reason),
                other => ("nav".to_string(), other.to_string()),
            })?;
        }
        let ns = &self.nav_sim;
        in_range(
            "nav_sim.filter_rate_hz",
            ns.filter_rate_hz,
            0.1,
            1.0 / s.dt,
            &format!("[0.1, 1/sim.dt = {}] Hz", 1.0 / s.dt),
        )?;
        for (i, v) in ns.initial_error.iter().enumerate() {
            finite(&format!("nav_sim.initial_error[{i}]"), *v)?;
        }
        in_range(
            "nav_sim.initial_error[3]",
            ns.initial_error[3],
            -180.0,
            180.0,
            "[-180, 180] deg",
        )?;
        Ok(())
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
