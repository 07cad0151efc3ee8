//! Navigation: the extended Kalman filter of Chapter 6 and an adaptive variant.
//!
//! The submerged vehicle carries a DVL (body speeds `u`, `v`, `w`), a compass/IMU (yaw rate `r`,
//! pitch `theta`, heading `psi`) and a pressure sensor (depth `z`); a surface vessel with GPS and
//! a sonar that sees the ROV gives its horizontal position `(x, y)` (Sec 6.1). The filter state
//! is `x = [x, y, z, psi]` (NED, rad).
//!
//! - [`model`]: the kinematic model (Eq 6.1), its discrete form (Eq 6.5 with the time step `dt`
//!   restored, docs/decisions.md, D10) and the analytic Jacobians (Eq 6.4);
//! - [`ekf`]: the filter (Eq 6.3) with sequential, asynchronous per-sensor updates, the
//!   Joseph-form covariance update and an optional innovation-based adaptive estimate of each
//!   sensor's measurement covariance `R`;
//! - [`config`]: the `[nav]` configuration (sensor noises and rates, process noise, `P0`,
//!   adaptation), with documented defaults and field-named validation errors;
//! - [`sensors`]: simulated sensors that read a truth state and add seeded Gaussian noise;
//! - [`consistency`]: NEES, chi-square quantiles (Wilson-Hilferty) and the ANEES band;
//! - [`replay`]: the thesis' simulations 1 (yaw plane) and 2 (3D) as open-loop thrust schedules
//!   on the 6-DOF plant, and a harness that runs a filter over a recorded truth.
//!
//! The filter object is what guidance will plug in later: [`Ekf::predict`] with the latest
//! inputs, [`Ekf::update`] for every measurement that arrived, [`Ekf::estimate`] and
//! [`Ekf::covariance`] for the consumer. See `docs/navigation.md` for the measured figures.

pub mod config;
#[doc(hidden)]
pub mod consistency;
pub mod ekf;
pub mod model;
#[doc(hidden)]
pub mod onboard;
#[doc(hidden)]
pub mod replay;
pub mod sensors;
#[doc(hidden)]
pub mod velocity;

pub use config::NavConfig;
pub use ekf::{Ekf, Measurement, Sensor, UpdateReport};
pub use model::{Inputs, NavModel};

/// Errors of the navigation module: invalid configuration or invalid filter input.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NavError {
    /// A configuration field (or the initial covariance) has a value that makes no sense; the
    /// field is relative to the `[nav]` table, e.g. `position.std_m`.
    #[error(transparent)]
    Invalid(#[from] crate::input::InputError),
    /// A prediction step was asked for with a time step that is not finite and positive.
    #[error("prediction time step must be finite and > 0, got {dt}")]
    TimeStep {
        /// The offending time step (s).
        dt: f64,
    },
    /// An input or measurement contained NaN or infinity; the filter state is unchanged.
    #[error("non-finite {what}")]
    NonFinite {
        /// Which input or measurement.
        what: &'static str,
    },
    /// The innovation covariance of a sensor was not positive definite; the update was skipped.
    #[error("innovation covariance of the {sensor:?} sensor is not positive definite")]
    NotPositiveDefinite {
        /// The sensor.
        sensor: Sensor,
    },
}
