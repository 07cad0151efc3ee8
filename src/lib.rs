//! # rov-oc: energy-optimal guidance for the DST-R-100-4 mini ROV
//!
//! A Rust implementation of the system in "Autopilot and guidance design for a mini ROV"
//! (the thesis; equation, table and algorithm numbers in the docs are the thesis' own).
//!
//! The pipeline in five lines:
//!
//! 1. [`vehicle`]: parameters, the nonlinear 6-DOF model (Eq 2.11) and its LTI linearization
//!    (Eq 2.45-2.51), thrusters (Eq 4.12) and the energy meter (Eq 5.9-5.10);
//! 2. [`sim`]: fixed-step RK4 over the 12 states plus actuator states, producing time series;
//! 3. [`control`] and [`guidance`]: PID autopilots (Sec 4.4), line-of-sight waypoint guidance
//!    (Sec 5.2), optimal-control waypoint guidance (Algorithm 2) and obstacle avoidance
//!    (Algorithm 3);
//! 4. [`ocp`] and [`db`]: the energy-optimal control problem (Eq 5.11-5.14) solved by a genetic
//!    algorithm and an interior-point stage (sequential convex programming on clarabel), stored
//!    as a versioned binary database;
//! 5. [`nav`]: EKF navigation (Chapter 6).
//!
//! ## A first run
//!
//! ```
//! use rov_oc::prelude::*;
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! // A scenario: start 2 m deep heading north, two waypoints, stop at 0.2 m/s.
//! let s = Scenario::from_toml_str(
//!     "[initial]\nposition = [0.0, 0.0, 2.0]\n\
//!      [route]\nwaypoints = [[15.0, 0.0], [25.0, 10.0]]\ncruise_speed = 0.6\n\
//!      [final]\nu = 0.2\n",
//!     "first.toml",
//! )?;
//! // Fly it with line-of-sight guidance on the scenario's vehicle (here the DST-R-100-4).
//! let vehicle = s.vehicle_params()?;
//! let flight = fly(&s, &FlySettings::new(Method::Los, &vehicle))?;
//! let summary = MissionSummary::of_flight(&s, &flight);
//! assert_eq!(summary.reached, 2);
//! assert!((summary.u.reached - 0.2).abs() < 0.05);
//! println!("{} s, {:.0} J", summary.time, summary.energy);
//! // The same run as the command line would print it: `rov-oc guide first.toml --json`.
//! let json = serde_json::to_value(&summary)?;
//! assert!(json["energy_j"].as_f64().unwrap() > 0.0);
//! # Ok(())
//! # }
//! ```
//!
//! The same with the optimal-control guidance on the embedded database is
//! `FlySettings::new(Method::Oc, &vehicle).with_db(default_database()?)`.
//!
//! ## The API
//!
//! The stable surface is what [`prelude`] brings in and the modules this page lists; every
//! item of it is documented. Modules and items marked `#[doc(hidden)]` (the transcription's
//! kernels, the sparse and dual-number helpers, the look-up's walks, the file container's
//! framing, the command line's plumbing) are public only because the `rov-oc` binary, the
//! tests and the benches reach into them; they may change in any release.
//!
//! | to | call |
//! |---|---|
//! | read a mission | [`Scenario::from_file`], or [`import::read_mission`] for QGroundControl and UUV Simulator files |
//! | pick a vehicle | [`Scenario::vehicle_params`], [`VehicleParams::dst_r100_4`], [`VehicleParams::from_file`] |
//! | fly it with a method | [`fly`] with [`FlySettings`] and a [`Method`]: the one entry point of every command |
//! | read the result | [`Flight`], [`MissionSummary::of_flight`], [`report::svg`] for pictures |
//! | solve one energy-optimal leg | [`ocp::problem::Problem`] and [`ocp::solve::solve`] (GA, then interior point) |
//! | build or load a database | [`db::build::build`], [`Database`], [`default_database`] |
//! | look up an entry (Algorithm 2) | [`Lookup`] |
//! | the least energy of a mission | [`ocp::mission_bound::mission_bound`] |
//! | hand a mission to ArduSub | [`export::mission`] |
//! | many seeded random missions | [`batch`] |
//!
//! `examples/` holds more: flying a scenario file, a database look-up, one optimal-control
//! problem and a tiny database build (`cargo run --release --example solve_ocp`). Missions of
//! QGroundControl and UUV Simulator come in through [`import`], and go out to ArduSub through
//! [`export`]; a vehicle of your own through a
//! parameter file ([`vehicle::VehicleParams::from_file`]) or a scenario's `[vehicle]` table.
//!
//! Dependencies run one way, from the bottom: the input reader and its error ([`input`]) and
//! [`atomic`] writes; [`vehicle`]; [`sim`] and [`world`]; [`control`] and [`nav`]; [`ocp`]; [`db`];
//! [`guidance`]; [`batch`], seeded experiments over many runs; [`scenario`], the setup layer that turns a scenario file into the objects of
//! the layers below and flies it; [`import`], missions from QGroundControl and UUV Simulator as
//! scenarios; [`export`], scenarios as missions that ArduSub flies; [`report`] (summaries, CSV,
//! SVG). No module names one above
//! it (`tests/architecture.rs` checks that the import graph has no cycle). The command line
//! is the `rov-oc` binary's, not the library's: the library never prints.
//!
//! Frames and units: NED earth frame, body frame x forward / y starboard / z down, SNAME
//! notation `eta = [x y z phi theta psi]`, `nu = [u v w p q r]`, `tau = [X Y Z K M N]`; SI units
//! and radians everywhere inside the library.

#![warn(missing_docs)]

#[doc(hidden)]
pub mod atomic;
pub mod batch;
pub mod control;
pub mod db;
pub mod export;
pub mod guidance;
pub mod import;
pub mod input;
pub mod nav;
pub mod ocp;
pub mod plan;
pub mod report;
pub mod scenario;
pub mod sim;
pub mod vehicle;
pub mod world;

pub use db::embedded::default_database;
pub use db::format::Database;
pub use db::lookup::Lookup;
pub use guidance::method::Method;
pub use report::MissionSummary;
pub use scenario::{fly, Flight, FlyError, FlySettings, NavMode, Scenario};
pub use vehicle::VehicleParams;

/// The entry points in one import: `use rov_oc::prelude::*;` (the crate docs' table).
pub mod prelude {
    pub use crate::db::embedded::default_database;
    pub use crate::db::format::Database;
    pub use crate::db::lookup::Lookup;
    pub use crate::guidance::method::Method;
    pub use crate::report::MissionSummary;
    pub use crate::scenario::{fly, Flight, FlyError, FlySettings, NavMode, Scenario};
    pub use crate::vehicle::VehicleParams;
}
