//! The database grid (Sec 5.3.2, Eq 5.27-5.30) as data.
//!
//! A grid is four lists: distances `d_db`, relative headings `psi_db`, initial speeds `u_i` and
//! final speeds `u_f`. Each combination is one case: start at the origin with heading 0 and
//! speed `u_i`; end at relative bearing `psi_db` and distance `d` with heading `psi_db` and speed
//! `u_f`. In NED the end point is `(d cos psi_db, d sin psi_db)` (docs/decisions.md, D7: the
//! thesis' Eq 5.27-5.28 write `sin` for x and `cos` for y, the same point on a plot whose axes
//! are x east, y north). Only positive headings are stored: Algorithm 2 mirrors negative
//! heading errors, and a zero error is a straight run (see [`super::lookup`]).
//!
//! Cases are numbered with the distance outermost and the final speed innermost, in the order
//! the lists are given; the thesis' grid (`database/thesis-grid.toml`, [`Grid::thesis`]) is
//! the 135 cases of Eq 5.30, the default grid (`database/default-grid.toml`) the 675 chosen by
//! measurement (docs/decisions.md, D96, D125).

use crate::input::{InputError, Validate};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Errors of grid files and case keys.
#[derive(Debug, thiserror::Error)]
pub enum GridError {
    /// The file could not be read, parsed or validated (names the file, line and field).
    #[error(transparent)]
    Input(#[from] InputError),
    /// A case key that names no case of the grid.
    #[error("no case {key:?} in this grid: {reason}")]
    BadKey {
        /// The key as given.
        key: String,
        /// Why it does not match.
        reason: String,
    },
}

/// The four lists of a grid (Eq 5.30).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, bincode::Encode, bincode::Decode)]
#[serde(deny_unknown_fields)]
pub struct Grid {
    /// Distances `d_db` (m), largest first.
    pub distances_m: Vec<f64>,
    /// Relative headings `psi_db` (deg), largest first, each in (0, 180].
    pub headings_deg: Vec<f64>,
    /// Initial speeds `u_i` (m/s); `initial_speeds` is read too.
    #[serde(rename = "initial_speeds_mps", alias = "initial_speeds")]
    pub initial_speeds: Vec<f64>,
    /// Final speeds `u_f` (m/s); `final_speeds` is read too.
    #[serde(rename = "final_speeds_mps", alias = "final_speeds")]
    pub final_speeds: Vec<f64>,
}

/// Where a case sits in the grid: one index per list.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Hash,
    Serialize,
    Deserialize,
    bincode::Encode,
    bincode::Decode,
)]
pub struct CaseKey {
    /// Index into `distances_m`.
    pub distance: usize,
    /// Index into `headings_deg`.
    pub heading: usize,
    /// Index into `initial_speeds`.
    pub initial_speed: usize,
    /// Index into `final_speeds`.
    pub final_speed: usize,
}

/// A boundary state of the yaw-plane OCP (Eq 5.14): position, surge speed, heading.
#[derive(
    Debug, Clone, Copy, PartialEq, Serialize, Deserialize, bincode::Encode, bincode::Decode,
)]
pub struct Boundary {
    /// North (m).
    pub x: f64,
    /// East (m).
    pub y: f64,
    /// Surge speed (m/s).
    pub u: f64,
    /// Heading (rad).
    pub psi: f64,
}

/// One case: its key, its values and its boundary conditions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Case {
    /// Flat index (0-based).
    pub index: usize,
    /// Position in the grid.
    pub key: CaseKey,
    /// Distance (m).
    pub distance: f64,
    /// Relative heading (rad).
    pub heading: f64,
    /// Start: origin, heading 0, speed `u_i`.
    pub start: Boundary,
    /// Target: `(d cos psi_db, d sin psi_db)`, heading `psi_db`, speed `u_f`.
    pub target: Boundary,
}

/// The largest grid `build-db` accepts in one file (a shard of a larger one is fine).
pub const MAX_CASES: usize = 10_000_000;

/// Two values of one list closer than this are the same value in a key's text
/// ([`Grid::parse_key`]); a validated grid has no such pair.
pub const KEY_RESOLUTION: f64 = 1e-9;

impl Grid {
    /// The thesis' grid, Eq 5.30: 3 x 5 x 3 x 3 = 135 cases.
    pub fn thesis() -> Self {
        Self {
            distances_m: vec![40.0, 20.0, 3.0],
            headings_deg: vec![90.0, 45.0, 10.0, 5.0, 1.0],
            initial_speeds: vec![0.0, 0.65, 1.3],
            final_speeds: vec![0.0, 0.65, 1.3],
        }
    }

    /// Parse and validate a grid file's text; errors name `file` and the field.
    pub fn from_toml_str(text: &str, file: &str) -> Result<Self, InputError> {
        crate::input::from_toml_str(text, file)
    }

    /// Load and validate a grid file.
    pub fn from_toml_file(path: &Path) -> Result<Self, InputError> {
        crate::input::from_file(path)
    }

    /// The grid as TOML.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a grid serializes to TOML")
    }

    /// Number of cases (saturating: a grid too large to count is `usize::MAX`, which
    /// validation refuses).
    pub fn len(&self) -> usize {
        self.distances_m
            .len()
            .saturating_mul(self.headings_deg.len())
            .saturating_mul(self.initial_speeds.len())
            .saturating_mul(self.final_speeds.len())
    }

    /// Whether the grid has no cases (never true for a validated grid).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Flat index of a key.
    pub fn index_of(&self, k: &CaseKey) -> usize {
        ((k.distance * self.headings_deg.len() + k.heading) * self.initial_speeds.len()
            + k.initial_speed)
            * self.final_speeds.len()
            + k.final_speed
    }

    /// The key of a flat index (`index < len()`).
    pub fn key_of(&self, index: usize) -> CaseKey {
        let nf = self.final_speeds.len();
        let ni = self.initial_speeds.len();
        let nh = self.headings_deg.len();
        CaseKey {
            final_speed: index % nf,
            initial_speed: (index / nf) % ni,
            heading: (index / (nf * ni)) % nh,
            distance: index / (nf * ni * nh),
        }
    }

    /// Case number `index` (`index < len()`), Eq 5.27-5.28 in NED.
    pub fn case(&self, index: usize) -> Case {
        let key = self.key_of(index);
        let d = self.distances_m[key.distance];
        let psi = self.headings_deg[key.heading].to_radians();
        Case {
            index,
            key,
            distance: d,
            heading: psi,
            start: Boundary {
                x: 0.0,
                y: 0.0,
                u: self.initial_speeds[key.initial_speed],
                psi: 0.0,
            },
            target: Boundary {
                x: d * psi.cos(),
                y: d * psi.sin(),
                u: self.final_speeds[key.final_speed],
                psi,
            },
        }
    }

    /// The indices of shard `k` of `n` (`index % n == k`), for building a grid as a job array.
    pub fn shard(&self, k: usize, n: usize) -> Vec<usize> {
        (0..self.len()).filter(|i| n > 0 && i % n == k).collect()
    }

    /// The key text of a case, `d=40,psi=45,ui=0.65,uf=0`, which [`Self::parse_key`] reads.
    pub fn key_text(&self, k: &CaseKey) -> String {
        format!(
            "d={},psi={},ui={},uf={}",
            self.distances_m[k.distance],
            self.headings_deg[k.heading],
            self.initial_speeds[k.initial_speed],
            self.final_speeds[k.final_speed]
        )
    }

    /// Read a case key: a flat index (`17`) or `d=40,psi=45,ui=0.65,uf=0` (values must be grid
    /// values, matched to 1e-9).
    pub fn parse_key(&self, text: &str) -> Result<CaseKey, GridError> {
        let bad = |reason: String| GridError::BadKey {
            key: text.into(),
            reason,
        };
        let t = text.trim();
        if let Ok(i) = t.parse::<usize>() {
            if i >= self.len() {
                return Err(bad(format!("index {i} is not below {}", self.len())));
            }
            return Ok(self.key_of(i));
        }
        let mut found: [Option<usize>; 4] = [None; 4];
        for part in t.split(',') {
            let (name, value) = part
                .split_once('=')
                .ok_or_else(|| bad(format!("{part:?} is not name=value")))?;
            let v: f64 = value
                .trim()
                .parse()
                .map_err(|_| bad(format!("{value:?} is not a number")))?;
            let (slot, list) = match name.trim() {
                "d" => (0, &self.distances_m),
                "psi" => (1, &self.headings_deg),
                "ui" => (2, &self.initial_speeds),
                "uf" => (3, &self.final_speeds),
                other => return Err(bad(format!("unknown name {other:?} (use d, psi, ui, uf)"))),
            };
            let i = list
                .iter()
                .position(|x| (x - v).abs() < KEY_RESOLUTION)
                .ok_or_else(|| bad(format!("{name}={v} is not one of {list:?}")))?;
            found[slot] = Some(i);
        }
        match found {
            [Some(distance), Some(heading), Some(initial_speed), Some(final_speed)] => {
                Ok(CaseKey {
                    distance,
                    heading,
                    initial_speed,
                    final_speed,
                })
            }
            _ => Err(bad("name all four of d, psi, ui, uf".into())),
        }
    }
}

impl Validate for Grid {
    /// Check the lists: non-empty, finite, no value twice, distances in (0, 10000] m and
    /// headings in (0, 180] deg, both strictly decreasing, speeds in [0, `u_max`]; at most
    /// [`MAX_CASES`] cases.
    fn validate(&self) -> Result<(), InputError> {
        let bad = |field: &str, reason: String| Err(InputError::invalid(field, reason));
        for (name, list) in self.lists() {
            check_list(name, list)?;
        }
        let u_max = crate::vehicle::limits::U_MAX;
        let speed = |v: f64| (0.0..=u_max).contains(&v);
        let speed_why = format!("m/s is outside [0, {u_max}]");
        let checks: [RangeCheck; 4] = [
            (
                "distances_m",
                &self.distances_m,
                &|v| v > 0.0 && v <= 10_000.0,
                "m is outside (0, 10000]",
            ),
            (
                "headings_deg",
                &self.headings_deg,
                &|v| v > 0.0 && v <= 180.0,
                "deg is outside (0, 180]: negative errors are mirrored and 0 is a straight run",
            ),
            (
                "initial_speeds_mps",
                &self.initial_speeds,
                &speed,
                &speed_why,
            ),
            ("final_speeds_mps", &self.final_speeds, &speed, &speed_why),
        ];
        for (name, list, ok, why) in checks {
            if let Some(i) = list.iter().position(|v| !ok(*v)) {
                return bad(&format!("{name}[{i}]"), format!("{} {why}", list[i]));
            }
        }
        for (name, list) in [
            ("distances_m", &self.distances_m),
            ("headings_deg", &self.headings_deg),
        ] {
            if let Some(i) = (1..list.len()).find(|&i| list[i] >= list[i - 1]) {
                let (v, w) = (list[i], list[i - 1]);
                let reason = format!(
                    "must be strictly decreasing ({v} is not below entry {}, {w})",
                    i - 1
                );
                return bad(&format!("{name}[{i}]"), reason);
            }
        }
        if self.len() > MAX_CASES {
            let n = self.len();
            return bad(
                "distances_m",
                format!("{n} cases exceed {MAX_CASES}: build shards instead"),
            );
        }
        Ok(())
    }
}

impl Grid {
    /// The four lists with their field names, in key order.
    fn lists(&self) -> [(&'static str, &Vec<f64>); 4] {
        [
            ("distances_m", &self.distances_m),
            ("headings_deg", &self.headings_deg),
            ("initial_speeds_mps", &self.initial_speeds),
            ("final_speeds_mps", &self.final_speeds),
        ]
    }
}

/// A list, the test of its values and what a failing value is (after the value).
type RangeCheck<'a> = (&'a str, &'a Vec<f64>, &'a dyn Fn(f64) -> bool, &'a str);

/// List `name` is non-empty, finite and has no value twice.
fn check_list(name: &str, list: &[f64]) -> Result<(), InputError> {
    let bad = |field: String, reason: String| Err(InputError::invalid(field, reason));
    if list.is_empty() {
        return bad(name.into(), "must list at least one value".into());
    }
    if let Some(i) = list.iter().position(|v| !v.is_finite()) {
        return bad(format!("{name}[{i}]"), "is not a finite number".into());
    }
    if let Some((i, j)) = repeated(list) {
        let reason = format!(
            "{} repeats entry {j} ({}): each value once (two equal values make two cases \
             with one key)",
            list[i], list[j]
        );
        return bad(format!("{name}[{i}]"), reason);
    }
    Ok(())
}

/// The first value of `list` (by position) within [`KEY_RESOLUTION`] of an earlier one, and
/// that earlier one: `(i, j)`, `j < i`. Sorted once, so a long list costs `n log n`.
fn repeated(list: &[f64]) -> Option<(usize, usize)> {
    let mut order: Vec<usize> = (0..list.len()).collect();
    order.sort_by(|&a, &b| list[a].total_cmp(&list[b]).then(a.cmp(&b)));
    order
        .windows(2)
        .filter(|w| (list[w[1]] - list[w[0]]).abs() < KEY_RESOLUTION)
        .map(|w| (w[0].max(w[1]), w[0].min(w[1])))
        .min()
}

impl Default for Grid {
    fn default() -> Self {
        Self::thesis()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thesis_grid_has_135_cases_with_round_trip_keys() {
        let g = Grid::thesis();
        assert_eq!(g.len(), 135);
        for i in 0..g.len() {
            let k = g.key_of(i);
            assert_eq!(g.index_of(&k), i);
            assert_eq!(g.parse_key(&g.key_text(&k)).unwrap(), k);
            assert_eq!(g.parse_key(&i.to_string()).unwrap(), k);
        }
    }

    #[test]
    fn targets_are_at_bearing_psi_in_ned() {
        let g = Grid::thesis();
        let k = g.parse_key("d=40,psi=90,ui=0,uf=0.65").unwrap();
        let c = g.case(g.index_of(&k));
        assert!(c.target.x.abs() < 1e-12 && (c.target.y - 40.0).abs() < 1e-12);
        assert!((c.target.psi - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert_eq!((c.start.u, c.target.u), (0.0, 0.65));
    }

    #[test]
    fn shards_partition_the_grid() {
        let g = Grid::thesis();
        let mut all: Vec<usize> = (0..4).flat_map(|k| g.shard(k, 4)).collect();
        all.sort();
        assert_eq!(all, (0..135).collect::<Vec<_>>());
    }

    #[test]
    fn bad_grids_and_keys_are_rejected_with_the_field() {
        let e = Grid::from_toml_str(
            "distances_m = [20.0, 40.0]\nheadings_deg = [90.0]\ninitial_speeds = [0.0]\nfinal_speeds = [0.0]\n",
            "g.toml",
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("g.toml") && e.contains("distances_m") && e.contains("decreasing"),
            "{e}"
        );
        let e = Grid::from_toml_str(
            "distances_m = [20.0]\nheadings_deg = [0.0]\ninitial_speeds = [0.0]\nfinal_speeds = [0.0]\n",
            "g.toml",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("headings_deg"), "{e}");
        let e = Grid::from_toml_str(
            "distances_m = [20.0]\nheadings_deg = [10.0]\ninitial_speeds = [2.0]\nfinal_speeds = [0.0]\n",
            "g.toml",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("initial_speeds") && e.contains("outside"), "{e}");
        let g = Grid::thesis();
        assert!(g.parse_key("d=41,psi=90,ui=0,uf=0").is_err());
        assert!(g.parse_key("135").is_err());
        assert!(g.parse_key("d=40,psi=90").is_err());
    }
}

#[cfg(test)]
mod shipped {
    /// The default grid is the dense one (docs/decisions.md, D125) and the thesis' grid file
    /// is Eq 5.30's.
    #[test]
    fn shipped_grids_are_the_dense_default_and_the_thesis_grid() {
        let text = include_str!("../../database/default-grid.toml");
        let g = super::Grid::from_toml_str(text, "database/default-grid.toml").unwrap();
        assert_eq!(g.len(), 675);
        assert_eq!(g.headings_deg[0], 180.0);
        assert_eq!(g.initial_speeds, [0.0, 0.3, 0.65, 1.0, 1.3]);
        let text = include_str!("../../database/thesis-grid.toml");
        let t = super::Grid::from_toml_str(text, "database/thesis-grid.toml").unwrap();
        assert_eq!(t, super::Grid::thesis());
    }
}
