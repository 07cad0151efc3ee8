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
//! use rov_oc::report::MissionSummary;
//! use rov_oc::scenario::{run_scenario, Scenario};
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! // A scenario: start 2 m deep heading north, two waypoints, stop at 0.2 m/s.
//! let s = Scenario::from_toml_str(
//!     "[initial]\nposition = [0.0, 0.0, 2.0]\n\
//!      [route]\nwaypoints = [[15.0, 0.0], [25.0, 10.0]]\ncruise_speed = 0.6\n\
//!      [final]\nu = 0.2\n",
//!     "first.toml",
//! )?;
//! // Fly it with line-of-sight guidance on the scenario's vehicle (here the DST-R-100-4).
//! let run = run_scenario(&s, &s.vehicle_params()?, &mut s.los_guidance())?;
//! let summary = MissionSummary::new(&s, "los", &run);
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
