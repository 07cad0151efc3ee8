//! Waypoint guidance by line of sight (Sec 5.2), flown on the path-following machinery of
//! [`super::ilos`] with [`Steering::Pursuit`]: the heading points at the active waypoint.
//!
//! * **Yaw plane** (Sec 5.2.1): heading reference = LOS angle `alpha = atan2(dy, dx)` (Eq 5.1-5.2,
//!   four-quadrant), surge reference = cruise speed, depth held at the start depth by the depth
//!   autopilot; next waypoint when `d_k <= rho` (Eq 5.3), when missed (Eq 5.4), or when the
//!   vehicle has passed the waypoint's normal outside `rho_max` (counted missed).
//! * **Pitch plane** (Sec 5.2.2): heading held at the start heading; surge and heave speeds by
//!   Algorithm 1 with `u_max` = cruise speed and `w_max` = the route's heave speed (the thesis
//!   does not say which maxima; running Algorithm 1 at the vehicle's `u_max = 1.3 m/s` would fly
//!   every leg at full thrust). `dx` is the along-heading offset (with heading 0 it is Eq 5.6's
//!   `x_d - x`), so a waypoint behind gives a negative surge speed, as in Algorithm 1. The
//!   lateral thruster holds the vehicle on the plane ([`super::ilos::lateral_hold`]); the
//!   thesis' pitch plane has none, and any side drift carries the vehicle past its waypoints.
//! * **3D** (Sec 5.2.3): heading from Eq 5.1, Algorithm 1 with the horizontal distance as `dx`
//!   (always ahead after the turn) and `dz`, sphere of acceptance (Eq 5.8).
//! * **Final values** (Sec 5.2.1-5.2.3): `u_f` (and `w_f` in the pitch plane and 3D) when the
//!   last waypoint is active and closer than the final radius ("the same or greater than
//!   rho_max"); `psi_f` by a planned final approach ([`super::approach`]) that arrives on it.
//!
//! Otherwise the lateral thruster stays idle (`References::sway = None`): the thesis' LOS steers
//! with the forward pair only, and ocean currents make the vehicle drift (Figs 5.24-5.28).
//! Algorithm 1 ([`super::path::algorithm1`]) takes the direction `atan2(dz, dx)`, so a leg with
//! `dx = dz = 0` (the vehicle on the waypoint, which is then accepted anyway) is no `0/0`.

use super::ilos::{PathConfig, PathGuidance, Steering, DEFAULT_LOOKAHEAD};
use super::route::RouteConfig;
use super::{Guidance, GuidanceStep, WaypointOutcome, WaypointTracker};
use crate::control::Measurement;

/// Settings of the LOS guidance: the route's, nothing more.
pub type LosConfig = RouteConfig;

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
            route: cfg,
            steering: Steering::Pursuit,
            lookahead: DEFAULT_LOOKAHEAD,
        };
        Self {
            inner: PathGuidance::new(path, waypoints, start, psi0),
            cfg,
        }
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
