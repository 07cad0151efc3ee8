//! Batch experiments: many seeded runs in parallel, summarized. Each harness takes the vehicle
//! and its settings as arguments (nothing of the vehicle or the guidance is fixed here) and is
//! deterministic for a seed, whatever the number of threads: every run draws from its own
//! random stream and the results come back in index order.
//!
//! * [`obstacles`]: LOS wrapped in Algorithm 3 through random obstacle fields
//!   ([`crate::world::field`]), as `rov-oc obstacles-batch` reports it.

pub mod obstacles;

/// The mean of `values`, NaN for none.
pub(crate) fn mean(values: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = values.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    if n == 0 {
        f64::NAN
    } else {
        sum / n as f64
    }
}
