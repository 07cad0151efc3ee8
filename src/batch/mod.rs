//! Batch experiments: many seeded runs in parallel, summarized. Each harness takes the vehicle
//! and its settings as arguments (nothing of the vehicle or the guidance is fixed here) and is
//! deterministic for a seed, whatever the number of threads: every run draws from its own
//! random stream and the results come back in index order.
//!
//! * [`obstacles`]: LOS wrapped in Algorithm 3 through random obstacle fields
//!   ([`crate::world::field`]), as `rov-oc obstacles-batch` reports it;
//! * [`random_mission`]: the seeded generator of random missions (yaw plane, pitch plane, 3D,
//!   currents, obstacles, final values);
//! * [`missions`]: those missions flown by each guidance method, with outcomes, tallies and
//!   diagnostics (`rov-oc batch-missions`);
//! * [`bound`]: the same missions' runs against the mission bound at each run's own time
//!   (`rov-oc batch-missions --bound`).

pub mod bound;
pub mod missions;
pub mod obstacles;
pub mod random_mission;

/// The mean of `values`, NaN for none.
pub(crate) fn mean(values: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = values.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    if n == 0 {
        f64::NAN
    } else {
        sum / n as f64
    }
}
