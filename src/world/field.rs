//! Seeded random obstacle fields for batch tests of obstacle avoidance: a start and a
//! goal [`FieldSpec::length`] apart along north, and a random number of circles of random
//! radius between them, none within [`FieldSpec::margin`] of the start or the goal.
//!
//! Field `i` of seed `s` is drawn from ChaCha8 seeded with `s` on stream `i`, so it does not
//! depend on how many fields are drawn or in which order (rayon-safe).

use super::Obstacle;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

/// The distribution of the random fields.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FieldSpec {
    /// Start-goal distance (m); the start is at the origin, the goal at `(length, 0)`.
    #[serde(rename = "length_m")]
    pub length: f64,
    /// Number of circles, inclusive range.
    pub count: (usize, usize),
    /// Circle radius range (m).
    #[serde(rename = "radius_m")]
    pub radius: (f64, f64),
    /// Centres are drawn with `x` in `[along.0, along.1] * length`...
    #[serde(rename = "along_fraction")]
    pub along: (f64, f64),
    /// ... and `|y| <= lateral` (m).
    #[serde(rename = "lateral_m")]
    pub lateral: f64,
    /// Smallest distance between a circle's edge and the start or the goal (m).
    #[serde(rename = "margin_m")]
    pub margin: f64,
}

impl Default for FieldSpec {
    /// 100 m, 3-8 circles of radius 2-8 m with centres between 15% and 85% of the way and
    /// within 15 m of the straight line, at least 3 m from start and goal.
    fn default() -> Self {
        Self {
            length: 100.0,
            count: (3, 8),
            radius: (2.0, 8.0),
            along: (0.15, 0.85),
            lateral: 15.0,
            margin: 3.0,
        }
    }
}

impl FieldSpec {
    /// Field `index` of `seed`: the obstacles (whole water column).
    pub fn field(&self, seed: u64, index: u64) -> Vec<Obstacle> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(index);
        let n = rng.random_range(self.count.0..=self.count.1.max(self.count.0));
        let start = [0.0, 0.0];
        let goal = [self.length, 0.0];
        let mut out = Vec::with_capacity(n);
        let mut tries = 0;
        while out.len() < n && tries < 10_000 {
            tries += 1;
            let r = rng.random_range(self.radius.0..=self.radius.1);
            let x = rng.random_range(self.along.0..=self.along.1) * self.length;
            let y = rng.random_range(-self.lateral..=self.lateral);
            let o = Obstacle::circle([x, y], r);
            if o.signed_distance(start) >= self.margin && o.signed_distance(goal) >= self.margin {
                out.push(o);
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_are_deterministic_and_respect_the_margins() {
        let spec = FieldSpec::default();
        for i in 0..50 {
            let f = spec.field(7, i);
            assert_eq!(f, spec.field(7, i));
            assert!((3..=8).contains(&f.len()));
            for o in &f {
                assert!(o.signed_distance([0.0, 0.0]) >= 3.0);
                assert!(o.signed_distance([100.0, 0.0]) >= 3.0);
            }
        }
        assert_ne!(spec.field(7, 0), spec.field(7, 1));
        assert_ne!(spec.field(7, 0), spec.field(8, 0));
    }
}
