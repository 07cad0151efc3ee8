//! The vehicle: parameters, kinematics, nonlinear dynamics, LTI model and thrusters.
//!
//! Data flows one way: [`limits`] and [`kinematics`] -> [`params`] (with the mass matrices) ->
//! [`dynamics`] -> [`linear`]; the thruster model ([`thrusters`]: a layout as data, every
//! thruster formula once) maps the thrusts to the generalized force `tau`.

pub mod dynamics;
pub mod kinematics;
pub mod limits;
pub mod linear;
pub mod params;
pub mod thrusters;

pub use dynamics::NonlinearModel;
pub use params::VehicleParams;

use nalgebra::{Vector3, Vector6};

/// A model of the vehicle's velocity dynamics: the nonlinear 6-DOF model
/// ([`NonlinearModel`]) or the LTI model ([`linear::LinearModel`]). The simulator adds the exact
/// kinematics (Eq 2.9) and the thruster response.
pub trait Plant: Sync {
    /// The parameters of the model.
    fn params(&self) -> &VehicleParams;

    /// Body-frame acceleration `nu_dot` for state `(eta, nu)`, generalized force `tau` and
    /// earth-fixed current `current_ned` (m/s, NED).
    fn nu_dot(
        &self,
        eta: &Vector6<f64>,
        nu: &Vector6<f64>,
        tau: &Vector6<f64>,
        current_ned: &Vector3<f64>,
    ) -> Vector6<f64>;

    /// `(eta_dot, nu_dot)` together; models override it to share work such as trigonometry.
    fn derivatives(
        &self,
        eta: &Vector6<f64>,
        nu: &Vector6<f64>,
        tau: &Vector6<f64>,
        current_ned: &Vector3<f64>,
    ) -> (Vector6<f64>, Vector6<f64>) {
        (
            kinematics::eta_dot(eta, nu),
            self.nu_dot(eta, nu, tau, current_ned),
        )
    }
}

impl Plant for NonlinearModel {
    fn params(&self) -> &VehicleParams {
        &self.params
    }

    fn nu_dot(
        &self,
        eta: &Vector6<f64>,
        nu: &Vector6<f64>,
        tau: &Vector6<f64>,
        current_ned: &Vector3<f64>,
    ) -> Vector6<f64> {
        NonlinearModel::nu_dot(self, eta, nu, tau, current_ned)
    }

    fn derivatives(
        &self,
        eta: &Vector6<f64>,
        nu: &Vector6<f64>,
        tau: &Vector6<f64>,
        current_ned: &Vector3<f64>,
    ) -> (Vector6<f64>, Vector6<f64>) {
        let trig = kinematics::Trig::of(eta);
        (
            trig.eta_dot(nu),
            self.nu_dot_trig(&trig, nu, tau, current_ned),
        )
    }
}
