//! The energy of a turn, from the database's entries (docs/decisions.md, D85): what an entry
//! that turns by `psi_db` costs beyond steady cruise over its distance in its time, less the
//! same for the entry that turns least (the straight reference), at the entries' longest
//! distance, for each speed bin that starts and ends at the same speed.
//!
//! `excess(psi, u) = [E(d, psi, u, u) - P(d / t_f) t_f] - [E(d, psi_min, u, u) - P(d / t_f') t_f']`
//!
//! with `P` the cruise power ([`crate::ocp::mission_bound::cruise_power`]) on the chord `d`
//! (the turn's extra path is part of its cost). Between heading bins the excess is linear in
//! the turn (0 at no turn); beyond the largest bin it grows with the square of the turn, as
//! it does between the thesis grid's 45 and 90 deg bins (10 and 46 J at 0.65 m/s). Between
//! speed bins it is linear in the speed; below the slowest moving bin it falls with the square
//! of the speed, above the fastest it is held. Negative excesses (the smallest turns, within
//! the solver's tolerance of straight cruise) count as 0.

use crate::db::format::Database;
use crate::ocp::mission_bound::cruise_power;

/// Turn energies by heading and speed (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct TurnModel {
    /// Turn bins (rad), ascending.
    headings: Vec<f64>,
    /// Speed bins (m/s), ascending, all > 0.
    speeds: Vec<f64>,
    /// `excess[s][h]` (J).
    excess: Vec<Vec<f64>>,
}

impl TurnModel {
    /// A model in which turns cost nothing (a database without usable entries).
    pub fn free() -> Self {
        Self {
            headings: vec![1.0],
            speeds: vec![1.0],
            excess: vec![vec![0.0]],
        }
    }

    /// The model of a database (module docs); [`TurnModel::free`] if no speed bin has an
    /// entry at every heading of the longest distance.
    pub fn from_database(db: &Database) -> Self {
        let g = &db.header.grid;
        let params = &db.header.vehicle;
        let Some(d) =
            (0..g.distances_m.len()).max_by(|&a, &b| g.distances_m[a].total_cmp(&g.distances_m[b]))
        else {
            return Self::free();
        };
        let mut order: Vec<usize> = (0..g.headings_deg.len()).collect();
        order.sort_by(|&a, &b| g.headings_deg[a].total_cmp(&g.headings_deg[b]));
        let entry = |h: usize, s: usize, f: usize| {
            db.entries.iter().find(|e| {
                e.key.distance == d
                    && e.key.heading == h
                    && e.key.initial_speed == s
                    && e.key.final_speed == f
                    && e.status == crate::db::format::EntryStatus::Good
            })
        };
        let mut speeds = Vec::new();
        let mut excess: Vec<Vec<f64>> = Vec::new();
        for (s, &u) in g.initial_speeds.iter().enumerate() {
            let Some(f) = g.final_speeds.iter().position(|&v| (v - u).abs() < 1e-9) else {
                continue;
            };
            if u <= 0.0 {
                continue;
            }
            let beyond: Option<Vec<f64>> = order
                .iter()
                .map(|&h| {
                    entry(h, s, f).map(|e| {
                        let sol = &e.solution;
                        let chord = g.distances_m[d];
                        sol.energy - cruise_power(params, chord / sol.t_f) * sol.t_f
                    })
                })
                .collect();
            let Some(beyond) = beyond else {
                continue;
            };
            let base = beyond[0];
            speeds.push(u);
            excess.push(beyond.iter().map(|b| (b - base).max(0.0)).collect());
        }
        if speeds.is_empty() {
            return Self::free();
        }
        let mut idx: Vec<usize> = (0..speeds.len()).collect();
        idx.sort_by(|&a, &b| speeds[a].total_cmp(&speeds[b]));
        Self {
            headings: order
                .iter()
                .map(|&h| g.headings_deg[h].to_radians())
                .collect(),
            speeds: idx.iter().map(|&i| speeds[i]).collect(),
            excess: idx.iter().map(|&i| excess[i].clone()).collect(),
        }
    }

    /// The excess at speed bin `s` for a turn of `|turn|` rad (module docs).
    fn at_bin(&self, s: usize, turn: f64) -> f64 {
        let (h, e) = (&self.headings, &self.excess[s]);
        let n = h.len();
        if turn >= h[n - 1] {
            return e[n - 1] * (turn / h[n - 1]).powi(2);
        }
        let k = h.partition_point(|&x| x <= turn);
        let (h0, e0) = if k == 0 {
            (0.0, 0.0)
        } else {
            (h[k - 1], e[k - 1])
        };
        e0 + (turn - h0) / (h[k] - h0) * (e[k] - e0)
    }

    /// The energy (J) of a turn by `turn` rad at speed `u` m/s (module docs).
    pub fn energy(&self, turn: f64, u: f64) -> f64 {
        let turn = turn.abs();
        let v = &self.speeds;
        let n = v.len();
        if u <= v[0] {
            return self.at_bin(0, turn) * (u / v[0]).powi(2);
        }
        if u >= v[n - 1] {
            return self.at_bin(n - 1, turn);
        }
        let k = v.partition_point(|&x| x <= u);
        let f = (u - v[k - 1]) / (v[k] - v[k - 1]);
        (1.0 - f) * self.at_bin(k - 1, turn) + f * self.at_bin(k, turn)
    }
}
