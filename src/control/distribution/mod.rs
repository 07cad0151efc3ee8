//! Force distribution: the autopilots' commanded forces to thrust commands, for any thruster
//! layout (over- or fully-actuated) with the thrusters' limits respected (Sec 4.4.1,
//! Eq 4.17-4.18 for the thesis' vehicle).
//!
//! ## Priorities and the loops' limits
//!
//! The autopilots ([`crate::control::Autopilot`]) run their loops in a priority order: sway,
//! heave, yaw, surge. Each loop asks the [`Allocator`] for the range of its force that the
//! thrusters can still give with the loops before it at their values and the ones after it at
//! zero ([`Distribution::range`]), limits its output to that range (so that its integral does
//! not wind up, [`crate::control::pid`]), and sets its force ([`Distribution::set`]). The forces
//! set this way are always met together, every thrust within its thruster's limits
//! ([`Distribution::thrusts`]). A saturated surge request therefore never costs heading control,
//! which is what keeps LOS guidance on its line. The thruster weight `Gamma` (Eq 4.18) narrows
//! the yaw range about its middle by the factor `Gamma / 2` (`Gamma = 2`, the default, leaves it
//! whole).
//!
//! ## Two allocators, one law (docs/decisions.md, D72-D73)
//!
//! * [`thesis`]: the thesis' law in closed form for layouts of the DST-R-100-4's shape (a
//!   symmetric forward pair, a lateral thruster, a vertical one, one limit for all): the
//!   lateral thruster takes the sway force and the forward pair cancels its yaw moment, the
//!   vertical one the heave force, the pair's differential the yaw moment and its common mode
//!   the surge force in what is left.
//! * [`general`]: any layout, by least squares with redistribution: each force moves the
//!   thrusts along the least-norm thrust change that makes that force alone (every other
//!   force, roll and pitch moments included where the layout controls them, unchanged);
//!   when a thruster reaches its limit it is held there and the rest move along the least-norm
//!   change without it, until no thruster is left that can give the force.
//!
//! On the DST-R-100-4's layout both give the same thrusts and the same ranges to rounding, in
//! every saturation regime (a test shows it): the thesis' distribution is the general one's
//! special case, kept in closed form because the optimal-control problem's closed loop runs it
//! at every step and because its numbers are the thesis' to the last bit. Both implement
//! [`Distribution`]; [`Allocator`] holds one, and the autopilots' loops are compiled for each.

pub mod general;
pub mod thesis;

use crate::vehicle::thrusters::{ThrusterLayout, Thrusts};
use serde::{Deserialize, Serialize};
pub use thesis::{distribute, Geometry};

/// Commanded generalized forces of the autopilots: surge force, sway force, heave force (N) and
/// yaw moment (N m).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Forces {
    /// Surge force `X` (N).
    pub x: f64,
    /// Sway force `Y` (N).
    pub y: f64,
    /// Heave force `Z` (N).
    pub z: f64,
    /// Yaw moment `N` (N m).
    pub n: f64,
}

impl Forces {
    /// The surge, sway and heave forces and the yaw moment of a generalized force
    /// `[X, Y, Z, K, M, N]`.
    pub fn of_tau(tau: &[f64]) -> Self {
        Self {
            x: tau[0],
            y: tau[1],
            z: tau[2],
            n: tau[5],
        }
    }

    /// The component of `dof`.
    #[inline]
    pub fn get(&self, dof: Dof) -> f64 {
        match dof {
            Dof::Surge => self.x,
            Dof::Sway => self.y,
            Dof::Heave => self.z,
            Dof::Yaw => self.n,
        }
    }

    #[inline]
    fn set(&mut self, dof: Dof, v: f64) {
        match dof {
            Dof::Surge => self.x = v,
            Dof::Sway => self.y = v,
            Dof::Heave => self.z = v,
            Dof::Yaw => self.n = v,
        }
    }
}

/// A force the autopilots command.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dof {
    /// Surge force `X`.
    Surge,
    /// Sway force `Y`.
    Sway,
    /// Heave force `Z`.
    Heave,
    /// Yaw moment `N`.
    Yaw,
}

impl Dof {
    /// The priority order of the loops (module docs).
    pub const PRIORITY: [Dof; 4] = [Dof::Sway, Dof::Heave, Dof::Yaw, Dof::Surge];

    /// Its row in `tau = [X, Y, Z, K, M, N]`.
    pub fn row(self) -> usize {
        match self {
            Dof::Surge => 0,
            Dof::Sway => 1,
            Dof::Heave => 2,
            Dof::Yaw => 5,
        }
    }
}

/// The default thruster weight: the unrestricted limit of Eq 4.18.
pub const GAMMA_UNRESTRICTED: f64 = 2.0;

/// `true` if `gamma` is a valid thruster weight, `0 < Gamma <= 2` (Eq 4.18 plus its limit 2).
pub fn valid_gamma(gamma: f64) -> bool {
    gamma.is_finite() && gamma > 0.0 && gamma <= 2.0
}

/// A force distribution (module docs): the loops' ranges in the priority order, and the
/// thrusts of the forces set. [`Allocator`] holds one of the two; the autopilots are compiled
/// for each, so that the thesis' runs as its closed form.
pub trait Distribution {
    /// A distribution in progress: what the forces set so far leave.
    type State: Copy;

    /// Nothing set yet, every thrust zero.
    fn start(&self) -> Self::State;

    /// The range `(lo, hi)` of `dof` with the forces set in `a` kept and the others zero, the
    /// yaw range narrowed by the thruster weight `gamma` (module docs).
    fn range(&self, a: &Self::State, dof: Dof, gamma: f64) -> (f64, f64);

    /// Set `dof` to `value` (within its [`Self::range`]).
    fn set(&self, a: &mut Self::State, dof: Dof, value: f64);

    /// The thrust commands of the forces set in `a`, each within its thruster's limits.
    fn thrusts(&self, a: &Self::State, gamma: f64) -> Thrusts;

    /// The stand-alone law: `f` taken in the priority order, each force clamped to its range,
    /// to thrust commands.
    fn distribute(&self, gamma: f64, f: &Forces) -> Thrusts {
        let clean = |v: f64| if v.is_finite() { v } else { 0.0 };
        let mut a = self.start();
        for dof in Dof::PRIORITY {
            let (lo, hi) = self.range(&a, dof, gamma);
            self.set(&mut a, dof, clean(f.get(dof)).clamp(lo, hi));
        }
        self.thrusts(&a, gamma)
    }

    /// The range of `dof` alone, every other force zero.
    fn range_alone(&self, dof: Dof, gamma: f64) -> (f64, f64) {
        self.range(&self.start(), dof, gamma)
    }
}

impl Distribution for Geometry {
    type State = Forces;

    #[inline]
    fn start(&self) -> Forces {
        Forces::default()
    }

    #[inline]
    fn range(&self, f: &Forces, dof: Dof, gamma: f64) -> (f64, f64) {
        Geometry::range(self, f, dof, gamma)
    }

    #[inline]
    fn set(&self, f: &mut Forces, dof: Dof, value: f64) {
        f.set(dof, value);
    }

    #[inline]
    fn thrusts(&self, f: &Forces, gamma: f64) -> Thrusts {
        Thrusts::from(distribute(self, gamma, f))
    }

    /// The closed form in one go: the same clamps in the same order, without rounding the
    /// ranges first.
    fn distribute(&self, gamma: f64, f: &Forces) -> Thrusts {
        Thrusts::from(distribute(self, gamma, f))
    }
}

/// A force distribution for one layout (module docs).
// The general allocator is a few kilobytes of fixed-size arrays (the layout's columns, its
// least-norm directions and null-space projector) held inline, so that the autopilots stay
// `Copy` and the GA's closed loop copies them per evaluation without allocating.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Allocator {
    /// The thesis' closed form.
    Thesis(Geometry),
    /// Least squares with redistribution.
    General(general::General),
}

/// `$body` with `$d` the [`Distribution`] of `$alloc`, compiled for each.
macro_rules! with_distribution {
    ($alloc:expr, $d:ident => $body:expr) => {
        match $alloc {
            $crate::control::distribution::Allocator::Thesis($d) => $body,
            $crate::control::distribution::Allocator::General($d) => $body,
        }
    };
}
pub(crate) use with_distribution;

impl Allocator {
    /// The thesis' closed form if `layout` has the DST-R-100-4's shape ([`Geometry::of`]), else
    /// the general allocator.
    pub fn new(layout: &ThrusterLayout) -> Self {
        match Geometry::of(layout) {
            Some(g) => Allocator::Thesis(g),
            None => Self::general(layout),
        }
    }

    /// The general allocator, whatever the layout.
    pub fn general(layout: &ThrusterLayout) -> Self {
        Allocator::General(general::General::new(layout.all()))
    }

    /// The stand-alone law ([`Distribution::distribute`]).
    pub fn distribute(&self, gamma: f64, f: &Forces) -> Thrusts {
        with_distribution!(self, d => d.distribute(gamma, f))
    }

    /// The range of `dof` alone, every other force zero ([`Distribution::range_alone`]).
    pub fn range_alone(&self, dof: Dof, gamma: f64) -> (f64, f64) {
        with_distribution!(self, d => d.range_alone(dof, gamma))
    }

    /// The thrusts of one newton (newton metre) along `dof` alone, unsaturated: the pattern of
    /// a trim force (the forward pair's halves for surge on the DST-R-100-4).
    pub fn unit(&self, dof: Dof) -> Thrusts {
        match self {
            Allocator::Thesis(g) => {
                let mut f = Forces::default();
                f.set(dof, 1.0);
                Thrusts::from(distribute(g, GAMMA_UNRESTRICTED, &f))
            }
            Allocator::General(g) => g.unit(dof.row()),
        }
    }

    /// The largest force (moment) along `dof` alone, every other force zero:
    /// `2 T_max` in surge on the DST-R-100-4.
    pub fn max_force(&self, dof: Dof) -> f64 {
        self.range_alone(dof, GAMMA_UNRESTRICTED).1
    }
}

/// The power (W) of a pure surge force `x` (N) on `layout`: the thrusts of
/// [`Allocator::unit`] times `x` through the thrusters' power maps (`xi 2 |x / 2|^1.5` on the
/// DST-R-100-4's forward pair).
pub fn surge_power(layout: &ThrusterLayout, x: f64) -> f64 {
    let t = Allocator::new(layout).unit(Dof::Surge).map(|v| v * x);
    layout.all().power(&t)
}

/// `[lo, hi]` narrowed about its middle by `gamma / 2` (`gamma` clamped to `[0, 2]`).
pub(crate) fn narrowed(lo: f64, hi: f64, gamma: f64) -> (f64, f64) {
    let mid = 0.5 * (lo + hi);
    let half = 0.5 * (hi - lo) * (0.5 * gamma.clamp(0.0, 2.0));
    (mid - half, mid + half)
}
