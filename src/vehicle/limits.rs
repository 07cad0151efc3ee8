//! The DST-R-100-4's size and speed limits: the maximum speeds of Eq 4.15 (Sec 4.3, 22 N per
//! thruster) and its hull length. Guidance, scenario validation and the OCP bounds all take
//! them from here.

/// Maximum surge speed `u_max` (m/s), Eq 4.15.
pub const U_MAX: f64 = 1.3;
/// Maximum sway speed `v_max` (m/s), Eq 4.15.
pub const V_MAX: f64 = 0.55;
/// Maximum heave speed `w_max` (m/s), Eq 4.15 (also the heave bound of the OCP, Eq 5.25).
pub const W_MAX: f64 = 0.5;
/// Maximum yaw rate `r_max` (rad/s), Eq 4.15: 20 deg/s.
pub const R_MAX: f64 = 20.0 * std::f64::consts::PI / 180.0;
/// Length of the hull (m): the front and aft cylinders of Sec 3.3 (Fig 3.5) are each
/// `L = 0.3 m` long.
pub const VEHICLE_LENGTH: f64 = 0.6;
