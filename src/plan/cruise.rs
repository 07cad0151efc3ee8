//! Straight runs priced for the plan: steady cruise through a constant current, and the run's
//! time that minimizes its energy plus a price `lambda` (J/s) on time.
//!
//! A run of length `L` along the unit direction `e` at ground speed `g` through the current
//! `c` moves through the water at `w = g e - c`; heading along `w` the vehicle's body speed is
//! pure surge `|w|` (it crabs into the current), so its power is the cruise power `P(|w|)`
//! ([`crate::ocp::mission_bound::cruise_power`], Eq 5.10 at the trim thrust) and the run costs
//! `E = P(|g e - c|) L / g`. With a price `lambda` on time the run minimizes
//! `(P(|g e - c|) + lambda) L / g` over `g`, a one-dimensional convex problem (golden-section
//! search). In still water its optimum is the speed where `u P'(u) - P(u) = lambda`: every run
//! of the mission at the same speed, as the mission bound's pass times show (their `dE/dt_j`
//! are within 1.5 J/s of each other on map 1).

use crate::ocp::mission_bound::cruise_power;
use crate::ocp::plant::PlantKind;
use crate::ocp::problem::{reachable_surge, Tolerance};
use crate::vehicle::VehicleParams;

/// Slowest ground speed a run is priced at (m/s).
pub const MIN_GROUND_SPEED: f64 = 0.05;

/// The steady-cruise model of a vehicle in a current.
#[derive(Debug, Clone, PartialEq)]
pub struct Cruise {
    params: VehicleParams,
    /// Constant current `[north, east]` (m/s).
    pub current: [f64; 2],
    /// The fastest water speed a run is planned at (m/s): the plant's top speed less half the
    /// speed tolerance, as the entries' boundary speeds ([`reachable_surge`]).
    pub top: f64,
}

/// A priced run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Run {
    /// Duration (s).
    pub time: f64,
    /// Energy at steady cruise (J).
    pub energy: f64,
    /// Ground speed (m/s).
    pub ground: f64,
    /// Speed through the water, the body surge speed (m/s).
    pub water: f64,
    /// Heading (rad): along the water-relative velocity.
    pub heading: f64,
}

impl Cruise {
    /// The model of `params` in the current `[north, east]`.
    pub fn new(params: &VehicleParams, current: [f64; 2]) -> Self {
        let tol = Tolerance {
            position: 0.5,
            heading_deg: 1.0,
            speed: 0.05,
        };
        Self {
            top: reachable_surge(params, PlantKind::Nonlinear, tol.speed),
            params: params.clone(),
            current,
        }
    }

    /// Cruise power at water speed `w` (W).
    pub fn power(&self, w: f64) -> f64 {
        cruise_power(&self.params, w)
    }

    /// The run of length `length` along the unit vector `e` at ground speed `g`.
    pub fn run_at(&self, length: f64, e: [f64; 2], g: f64) -> Run {
        let w = [g * e[0] - self.current[0], g * e[1] - self.current[1]];
        let water = w[0].hypot(w[1]);
        let time = length / g;
        Run {
            time,
            energy: self.power(water) * time,
            ground: g,
            water,
            heading: w[1].atan2(w[0]),
        }
    }

    /// The fastest ground speed along `e` at which the water speed stays within [`Self::top`]
    /// (m/s); at least [`MIN_GROUND_SPEED`].
    pub fn max_ground_speed(&self, e: [f64; 2]) -> f64 {
        let ec = e[0] * self.current[0] + e[1] * self.current[1];
        let cc = self.current[0].powi(2) + self.current[1].powi(2);
        let disc = ec * ec - cc + self.top * self.top;
        if disc <= 0.0 {
            return MIN_GROUND_SPEED;
        }
        (ec + disc.sqrt()).max(MIN_GROUND_SPEED)
    }

    /// The run of length `length` along `e` that minimizes `E + lambda t` (module docs).
    pub fn priced(&self, length: f64, e: [f64; 2], lambda: f64) -> Run {
        let cost = |g: f64| {
            let r = self.run_at(length, e, g);
            r.energy + lambda * r.time
        };
        let g = golden_min(cost, MIN_GROUND_SPEED, self.max_ground_speed(e), 1e-5);
        self.run_at(length, e, g)
    }

    /// The run of length `length` along `e` that takes `time` seconds (clamped to the speeds a
    /// run is planned at).
    pub fn timed(&self, length: f64, e: [f64; 2], time: f64) -> Run {
        let g = (length / time.max(1e-9)).clamp(MIN_GROUND_SPEED, self.max_ground_speed(e));
        self.run_at(length, e, g)
    }
}

/// The minimizer of a unimodal `f` on `[a, b]` to within `tol`, by golden-section search.
pub fn golden_min(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64, tol: f64) -> f64 {
    let r = 0.5 * (5f64.sqrt() - 1.0);
    let (mut c, mut d) = (b - r * (b - a), a + r * (b - a));
    let (mut fc, mut fd) = (f(c), f(d));
    while b - a > tol {
        if fc < fd {
            (b, d, fd) = (d, c, fc);
            c = b - r * (b - a);
            fc = f(c);
        } else {
            (a, c, fc) = (c, d, fd);
            d = a + r * (b - a);
            fd = f(d);
        }
    }
    0.5 * (a + b)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// In still water the priced speed solves `u P'(u) - P(u) = lambda` (module docs): checked
    /// by central differences of `P`, within 0.5 % of `lambda`, at three prices.
    #[test]
    fn the_priced_speed_balances_marginal_energy_and_price() {
        let c = Cruise::new(&VehicleParams::dst_r100_4(), [0.0, 0.0]);
        for lambda in [2.0, 8.0, 20.0] {
            let r = c.priced(100.0, [1.0, 0.0], lambda);
            let u = r.water;
            let dp = (c.power(u + 1e-5) - c.power(u - 1e-5)) / 2e-5;
            let lhs = u * dp - c.power(u);
            assert!(
                (lhs - lambda).abs() < 5e-3 * lambda,
                "lambda {lambda}: u {u:.4} gives u P' - P = {lhs:.4}"
            );
        }
    }

    /// With a current along the run the vehicle saves what the current carries: 100 m with
    /// 0.2 m/s behind at 0.6 m/s over the ground costs the still-water cruise at 0.4 m/s for
    /// the same time, and heads along the run.
    #[test]
    fn a_following_current_lowers_the_water_speed() {
        let c = Cruise::new(&VehicleParams::dst_r100_4(), [0.2, 0.0]);
        let r = c.run_at(100.0, [1.0, 0.0], 0.6);
        assert!((r.water - 0.4).abs() < 1e-12);
        assert!((r.energy - c.power(0.4) * 100.0 / 0.6).abs() < 1e-9);
        assert!(r.heading.abs() < 1e-12);
        let cross = Cruise::new(&VehicleParams::dst_r100_4(), [0.0, 0.3]);
        let r = cross.run_at(100.0, [1.0, 0.0], 0.4);
        assert!((r.water - 0.5).abs() < 1e-12, "{}", r.water);
        assert!(r.heading < 0.0, "crabs into the current: {}", r.heading);
    }
}
