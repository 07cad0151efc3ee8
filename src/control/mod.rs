//! Control: the PID controller (Eq 4.16), the autopilots of Sec 4.4 and the force distribution
//! law (Sec 4.4.1, Eq 4.17-4.18).
//!
//! The API the rest of the system uses: build an [`Autopilot`] from the vehicle parameters and
//! [`AutopilotGains`] (serde, tuned defaults), then call [`Autopilot::update`] with
//! [`References`] and a [`Measurement`] at every control step to get the thrust commands, one per
//! thruster of the vehicle's layout ([`distribution`]).

pub mod autopilot;
pub mod distribution;
pub mod pid;
#[doc(hidden)]
pub mod tuning;

pub use autopilot::{
    Autopilot, AutopilotGains, Feedforward, Measurement, References, VerticalRef, YawRef,
};
pub use distribution::{distribute, Forces};
pub use pid::{Pid, PidGains};
