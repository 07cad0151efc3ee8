//! The sonar returns Algorithm 3 remembers (docs/decisions.md, D165).
//!
//! The forward-looking sonar sees only its fan (90 deg about the bow): a rock the vehicle is
//! passing leaves the fan while it is still a few metres abeam. Algorithm 3 as printed decides
//! on the last scan alone, so it steps the heading back towards the waypoint as soon as the fan
//! is clear, and a current that sets the vehicle sideways then carries it into the rock it no
//! longer sees. [`ReturnMemory`] keeps the returns of earlier scans as points fixed in the
//! north-east plane (where the vehicle's own position and heading put them when they were
//! seen), one per [`CELL_M`] square, and forgets those farther than a reach from the vehicle.
//! [`super::Avoid`] reads them back as returns seen from the present pose.

use crate::world::sonar::{Return, Scan};
use std::collections::BTreeMap;

/// Side of the square cells in which one remembered return is kept (m): a 1 deg ray spacing
/// puts a rock's returns 0.05-0.5 m apart at 3-30 m, and the 3 m corridors that read them need
/// no finer map.
pub const CELL_M: f64 = 0.25;

/// A remembered return: where it was seen (north, east; m) and the obstacle it belongs to.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Point {
    n: f64,
    e: f64,
    obstacle: usize,
}

/// The returns of earlier scans, one per [`CELL_M`] cell (module docs).
///
/// A `BTreeMap` keeps the iteration order, and so every decision, the same from run to run.
#[derive(Debug, Clone, Default)]
pub struct ReturnMemory {
    cells: BTreeMap<(i64, i64), Point>,
}

impl ReturnMemory {
    /// Remember the returns of `scan`, seen from position `(n, e)` (m) at heading `psi` (rad).
    /// A cell that already holds a return keeps it.
    pub fn add(&mut self, scan: &Scan, n: f64, e: f64, psi: f64) {
        for r in &scan.returns {
            let (s, c) = (psi + r.bearing).sin_cos();
            let p = Point {
                n: n + r.range * c,
                e: e + r.range * s,
                obstacle: r.obstacle,
            };
            if !(p.n.is_finite() && p.e.is_finite()) {
                continue;
            }
            let key = ((p.n / CELL_M).floor() as i64, (p.e / CELL_M).floor() as i64);
            self.cells.entry(key).or_insert(p);
        }
    }

    /// Forget the returns farther than `reach` (m) from `(n, e)`.
    pub fn forget_beyond(&mut self, n: f64, e: f64, reach: f64) {
        self.cells.retain(|_, p| (p.n - n).hypot(p.e - e) <= reach);
    }

    /// The number of remembered returns.
    pub fn len(&self) -> usize {
        self.cells.len()
    }

    /// `true` if nothing is remembered.
    pub fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }

    /// Where the remembered returns were seen: `[north, east]` (m), in the cells' order.
    pub fn points(&self) -> impl Iterator<Item = [f64; 2]> + '_ {
        self.cells.values().map(|p| [p.n, p.e])
    }

    /// The remembered returns as seen from position `(n, e)` at heading `psi`: bearing from the
    /// bow (rad, positive to starboard, within `[-pi, pi]`) and range (m).
    pub fn seen_from(&self, n: f64, e: f64, psi: f64) -> impl Iterator<Item = Return> + '_ {
        self.cells.values().map(move |p| {
            let (dn, de) = (p.n - n, p.e - e);
            Return {
                bearing: crate::vehicle::kinematics::wrap_pi(de.atan2(dn) - psi),
                range: dn.hypot(de),
                obstacle: p.obstacle,
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scan(returns: &[(f64, f64)]) -> Scan {
        Scan {
            t: 0.0,
            returns: returns
                .iter()
                .map(|&(bearing_deg, range)| Return {
                    bearing: bearing_deg.to_radians(),
                    range,
                    obstacle: 3,
                })
                .collect(),
        }
    }

    /// A return seen 10 m dead ahead from (0, 0) heading east is at (0, 10); seen again from
    /// (0, 5) heading north it lies 5 m abeam to starboard (bearing +90 deg).
    #[test]
    fn a_return_stays_where_it_was_seen() {
        let mut m = ReturnMemory::default();
        m.add(&scan(&[(0.0, 10.0)]), 0.0, 0.0, 90f64.to_radians());
        let r: Vec<Return> = m.seen_from(0.0, 5.0, 0.0).collect();
        assert_eq!(r.len(), 1);
        assert!((r[0].range - 5.0).abs() < 1e-9, "{}", r[0].range);
        assert!((r[0].bearing.to_degrees() - 90.0).abs() < 1e-9);
        assert_eq!(r[0].obstacle, 3);
    }

    /// Returns of the same spot seen twice are kept once; the far ones are forgotten.
    #[test]
    fn one_return_a_cell_and_the_far_ones_forgotten() {
        let mut m = ReturnMemory::default();
        m.add(&scan(&[(0.0, 10.0), (0.0, 20.0)]), 0.0, 0.0, 0.0);
        m.add(&scan(&[(0.0, 10.1)]), 0.0, 0.0, 0.0);
        assert_eq!(m.len(), 2, "10 m and 10.1 m share a 0.25 m cell");
        m.forget_beyond(0.0, 0.0, 15.0);
        assert_eq!(m.len(), 1);
        m.forget_beyond(100.0, 0.0, 15.0);
        assert!(m.is_empty());
    }
}
