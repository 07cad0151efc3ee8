//! Seeded experiment harnesses: many random cases flown the way a user flies one.
//!
//! * [`random_mission`]: the seeded generator of random missions (yaw plane, pitch plane, 3D,
//!   currents, obstacles, final values);
//! * [`missions`]: those missions flown by each guidance method, with outcomes, tallies and
//!   diagnostics (`rov-oc batch-missions`).

pub mod missions;
pub mod random_mission;
