//! Waypoint guidance by line of sight (Sec 5.2).
//!
//! The lateral thruster stays idle (`References::sway = None`): the thesis' LOS steers with the
//! forward pair only, and ocean currents make the vehicle drift (Figs 5.24-5.28).
//!
//! * **Yaw plane** (Sec 5.2.1): heading reference = LOS angle `alpha = atan2(dy, dx)` (Eq 5.1-5.2,
//!   four-quadrant), surge reference = cruise speed, depth held at the start depth by the depth
//!   autopilot; next waypoint when `d_k <= rho` (Eq 5.3) or when missed (Eq 5.4).
//! * **Pitch plane** (Sec 5.2.2): heading held at the start heading; surge and heave speeds by
//!   Algorithm 1 with `u_max` = cruise speed and `w_max` = the route's heave speed (the thesis
//!   does not say which maxima; running Algorithm 1 at the vehicle's `u_max = 1.3 m/s` would fly
//!   every leg at full thrust). `dx` is the along-heading offset (with heading 0 it is Eq 5.6's
//!   `x_d - x`), so a waypoint behind gives a negative surge speed, as in Algorithm 1.
//! * **3D** (Sec 5.2.3): heading from Eq 5.1, Algorithm 1 with the horizontal distance as `dx`
//!   (always ahead after the turn) and `dz`, sphere of acceptance (Eq 5.8).
//! * **Final values** (Sec 5.2.1-5.2.3): when the last waypoint is active and closer than the final
//!   radius (default `rho_max`: "the same or greater than rho_max"), the references become `u_f`,
//!   `psi_f` (yaw plane, 3D) and `w_f` (pitch plane, 3D), each where given.
//!
//! Algorithm 1 for a leg with `dx = dz = 0` (the vehicle on the waypoint) gives `0/0`; we return
//! zero speeds there (the waypoint is then accepted anyway).

use super::ilos::{PathConfig, PathGuidance, Steering, DEFAULT_LOOKAHEAD};
use super::{Guidance, GuidanceStep, WaypointOutcome, WaypointTracker};
use crate::control::{Measurement, References, VerticalRef, YawRef};
use crate::scenario::{Plane, Scenario};

/// Final values at the last waypoint (SI units, radians).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FinalValues {
    /// `u_f` (m/s).
    pub u: Option<f64>,
    /// `w_f` (m/s).
    pub w: Option<f64>,
    /// `psi_f` (rad).
    pub psi: Option<f64>,
}

impl FinalValues {
    /// The scenario's `[final]` values in SI units.
    pub fn from_scenario(s: &Scenario) -> Self {
        Self {
            u: s.final_values.u,
            w: s.final_values.w,
            psi: s.final_values.psi_deg.map(f64::to_radians),
        }
    }

    /// Replace the references by the final values that apply in `plane` (Sec 5.2.1-5.2.3): `u_f`
    /// always, `psi_f` in the yaw plane and 3D, `w_f` in the pitch plane and 3D.
    pub fn apply(&self, refs: &mut References, plane: Plane) {
        if let Some(u) = self.u {
            refs.surge = u;
        }
        if let (Some(psi), Plane::Yaw | Plane::ThreeD) = (self.psi, plane) {
            refs.yaw = YawRef::Heading(psi);
        }
        if let (Some(w), Plane::Pitch | Plane::ThreeD) = (self.w, plane) {
            refs.vertical = VerticalRef::Heave(w);
        }
    }
}

/// Settings of the LOS guidance.
#[derive(Debug, Clone, PartialEq)]
pub struct LosConfig {
    /// Guidance plane.
    pub plane: Plane,
    /// Acceptance radius `rho` (m).
    pub rho: f64,
    /// Maximum miss distance `rho_max` (m), Eq 5.4.
    pub rho_max: f64,
    /// Distance to the last waypoint below which the final values apply (m).
    pub final_radius: f64,
    /// Cruise speed, Algorithm 1's `u_max` (m/s).
    pub cruise_speed: f64,
    /// Algorithm 1's `w_max` (m/s).
    pub heave_speed: f64,
    /// Final values.
    pub final_values: FinalValues,
}

/// Algorithm 1: surge and heave speeds `(u, w)` that reach the waypoint on both axes at the
/// same time, the slower axis at its maximum. `dx`, `dz` are `x_d - x`, `z_d - z`.
pub fn algorithm1(dx: f64, dz: f64, u_max: f64, w_max: f64) -> (f64, f64) {
    let tx = dx.abs() / u_max;
    let tz = dz.abs() / w_max;
    let t = tx.max(tz);
    if !(t > 1e-12 && t.is_finite()) {
        return (0.0, 0.0);
    }
    // Signs: Algorithm 1's "if x > x_d then u = -u" and "if z > z_d then w = -w".
    (dx / t, dz / t)
}

/// LOS waypoint guidance (see the module docs): the path-following machinery of
/// [`super::ilos`] with [`Steering::Pursuit`].
#[derive(Debug, Clone, PartialEq)]
pub struct LosGuidance {
    cfg: LosConfig,
    inner: PathGuidance,
}

impl LosGuidance {
    /// LOS guidance over `waypoints` (NED) from the start position `start` and heading `psi0`
    /// (rad); the pitch plane holds that heading, the yaw plane the start depth.
    pub fn new(cfg: LosConfig, waypoints: Vec<[f64; 3]>, start: [f64; 3], psi0: f64) -> Self {
        let path = PathConfig {
            plane: cfg.plane,
            rho: cfg.rho,
            rho_max: cfg.rho_max,
            final_radius: cfg.final_radius,
            cruise_speed: cfg.cruise_speed,
            heave_speed: cfg.heave_speed,
            final_values: cfg.final_values,
            steering: Steering::Pursuit,
            lookahead: DEFAULT_LOOKAHEAD,
        };
        Self {
            inner: PathGuidance::new(path, waypoints, start, psi0),
            cfg,
        }
    }

    /// LOS guidance for a validated scenario.
    pub fn from_scenario(s: &Scenario) -> Self {
        let cfg = LosConfig {
            plane: s.plane(),
            rho: s.route.acceptance_radius,
            rho_max: s.rho_max(),
            final_radius: s.final_radius(),
            cruise_speed: s.route.cruise_speed,
            heave_speed: s.route.heave_speed,
            final_values: FinalValues::from_scenario(s),
        };
        Self::new(
            cfg,
            s.waypoints_ned(),
            s.initial.position,
            s.initial.heading_deg.to_radians(),
        )
    }

    /// The settings.
    pub fn config(&self) -> &LosConfig {
        &self.cfg
    }

    /// The waypoint tracker.
    pub fn tracker(&self) -> &WaypointTracker {
        self.inner.tracker()
    }

    /// The final approach, once planned.
    pub fn approach(&self) -> Option<&super::approach::Approach> {
        self.inner.approach()
    }

    /// How the final approach went.
    pub fn approach_status(&self) -> Option<super::approach::ApproachStatus> {
        self.inner.approach_status()
    }
}

impl Guidance for LosGuidance {
    fn update(&mut self, t: f64, m: &Measurement) -> GuidanceStep {
        self.inner.update(t, m)
    }

    fn outcomes(&self) -> &[WaypointOutcome] {
        self.inner.outcomes()
    }

    fn avoiding(&mut self, active: bool) {
        self.inner.avoiding(active);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn algorithm1_runs_the_slower_axis_at_its_maximum() {
        let (u, w) = algorithm1(30.0, 10.0, 0.6, 0.4);
        assert!((u - 0.6).abs() < 1e-12 && (w - 0.2).abs() < 1e-12);
        let (u, w) = algorithm1(-4.0, 20.0, 0.6, 0.4);
        assert!((w - 0.4).abs() < 1e-12 && (u + 0.08).abs() < 1e-12);
        assert_eq!(algorithm1(0.0, 0.0, 0.6, 0.4), (0.0, 0.0));
    }
}
