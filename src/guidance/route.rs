//! The settings every guidance law takes from the route: the plane, the circle of acceptance
//! and the miss distance (Eq 5.3-5.4, 5.7-5.8), the final-values radius, the cruise and heave
//! speeds of Algorithm 1 and the final values (Sec 5.2.1-5.2.3). [`RouteConfig`] holds them
//! once; LOS flies it as it is ([`super::los`]), the path-following and optimal-control
//! settings embed it ([`super::ilos::PathConfig`], [`super::oc::OcConfig`]).

use super::{Plane, WaypointTracker};
use crate::control::{References, VerticalRef, YawRef};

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

    /// The final values without `psi_f`: what replaces the references inside the final radius
    /// when the heading is left to a planned final approach ([`super::approach`]).
    pub fn without_heading(&self) -> Self {
        Self { psi: None, ..*self }
    }
}

/// The route's settings of a guidance law (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RouteConfig {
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
    /// Final values at the last waypoint.
    pub final_values: FinalValues,
}

impl RouteConfig {
    /// `true` when the last waypoint is flown by a planned final approach: `psi_f` requested,
    /// outside the pitch plane (which holds its heading). Its circle of acceptance is then
    /// held until the vehicle is on the final straight ([`super::WaypointTracker::hold_last`]).
    pub fn plans_final_approach(&self) -> bool {
        self.final_values.psi.is_some() && self.plane != Plane::Pitch
    }

    /// The waypoint bookkeeping over `waypoints` (NED) in this route's plane with its `rho`
    /// and `rho_max`, the last waypoint held when a final approach is planned.
    pub fn tracker(&self, waypoints: Vec<[f64; 3]>) -> WaypointTracker {
        let mut t = WaypointTracker::new(waypoints, self.plane, self.rho, self.rho_max);
        t.hold_last(self.plans_final_approach());
        t
    }
}
