//! Algorithm 2 look-ups: which database entry to fly from the vehicle's state towards the
//! active waypoint, and the transform of that entry from its own frame to the world.
//!
//! ```
//! use rov_oc::db::lookup::{Lookup, Query, Selection};
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let db = rov_oc::db::embedded::default_database()?;
//! let lookup = Lookup::new(db)?;
//! // Vehicle at the origin heading north at 0.6 m/s; waypoint 60 m away, 50 deg to starboard.
//! let q = Query {
//!     x: 0.0,
//!     y: 0.0,
//!     psi: 0.0,
//!     u: 0.6,
//!     waypoint: [60.0 * 50f64.to_radians().cos(), 60.0 * 50f64.to_radians().sin()],
//!     final_speed: 0.65,
//!     kappa: 2.2,
//!     rho: 3.0,
//! };
//! match lookup.select(&q)? {
//!     Selection::Entry(e) => {
//!         assert_eq!(lookup.key_text(e.index), "d=20,psi=45,ui=0.65,uf=0.65");
//!         assert!(!e.frame.mirrored);
//!     }
//!     other => panic!("expected an entry, got {other:?}"),
//! }
//! # Ok(())
//! # }
//! ```
//!
//! ## What Algorithm 2 leaves open, and our answers (docs/decisions.md, D8)
//!
//! * **Sign and wrap of the heading error.** `psi_err = wrap(alpha - psi)` in `(-pi, pi]`: the
//!   bearing of the waypoint relative to the bow, positive to starboard. This is the sign of the
//!   database's `psi_db` (its targets lie at `+psi_db`, to starboard, Eq 5.27-5.28 in NED). The
//!   printed `psi_err = psi - alpha` is the same magnitude with the opposite sign.
//! * **Negative errors** (waypoint to port) use the entry of `|psi_err|` mirrored about the
//!   vehicle's x axis: `y -> -y`, `psi -> -psi` in the entry's frame.
//! * **Heading bin.** The printed loop takes the largest bin not above `|psi_err|` (a floor),
//!   which under-turns by up to half the gap between bins (89 deg gets the 45 deg entry). We take
//!   the *nearest* bin (ties to the smaller), which is also monotone in `|psi_err|`; errors
//!   beyond the largest bin take the largest.
//! * **Waypoints behind the largest bin** (`|psi_err| > psi_max`, 90 deg on the thesis grid):
//!   no entry ends anywhere near the waypoint. The entry of `psi_max` at distance `d_db` turns
//!   the vehicle by `psi_max` and then runs `d_db` metres across the bearing, so for a waypoint
//!   behind the beam it ends about as far away as it started, `d_db` off to the side, and a
//!   40 m entry spends a minute on it (a 158 deg error: 70 s beam-on to the waypoint, no
//!   progress). Such an error takes the `psi_max` entry of the *smallest* distance bin
//!   instead: the grid's own turn (3 m, 9 s on the thesis grid), after which the error is
//!   `|psi_err| - psi_max`, inside the grid, and the printed distance rule applies again
//!   (docs/decisions.md, D50).
//! * **`psi_com <- 0`** (error below half the smallest bin, 0.5 deg for the thesis grid): no
//!   manoeuvre is needed, and the answer is [`Selection::StraightRun`]: hold the line-of-sight
//!   heading at the cruise speed (the guidance flies it as LOS until the next look-up).
//! * **Distance bin.** As printed: the largest `d_db` with `d >= kappa d_db`. Below
//!   `kappa d_min` but at or beyond `rho`, the smallest entry is used (its end point overshoots
//!   less than `d_min`, and the acceptance circle is entered on the way); closer than `rho` is
//!   [`Selection::Arrived`].
//! * **Speed bins.** Initial speed: the bin nearest the current surge speed. Final speed: the
//!   bin nearest `final_speed`, which the guidance sets to the cruise speed for intermediate
//!   entries and to the requested `u_f` only on the final approach to the last waypoint.
//! * **Denser grids** (docs/decisions.md, D99): every rule above is over the grid's lists, so
//!   a grid with more distances, headings up to 180 deg (no waypoint is then behind the
//!   largest bin) and more speeds is used bin by bin, each the nearest, with no other change.
//! * **Missing entries** (a partial database): the nearest available final-speed bin, then the
//!   nearest initial-speed bin; if none is good, [`Selection::NoEntry`] and the guidance flies
//!   LOS instead. A failed entry is never selected.

use super::format::{vehicle_hash, Database, Entry, EntryStatus};
use super::grid::Grid;
use crate::vehicle::kinematics::wrap_pi;
use crate::vehicle::VehicleParams;

/// Errors of a look-up.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LookupError {
    /// A query field is NaN or infinite.
    #[error("look-up query field `{0}` is not a finite number")]
    NonFinite(&'static str),
    /// A query field is out of range.
    #[error("look-up query field `{field}`: {reason}")]
    Invalid {
        /// The field.
        field: &'static str,
        /// What is wrong.
        reason: &'static str,
    },
    /// The database holds no usable entry at all.
    #[error("the database has no good entries")]
    Empty,
    /// The database was built for another vehicle: its entries are optimal for that model, not
    /// for the one flown.
    #[error(
        "the database was built for vehicle \"{built_for}\" (parameters SHA-256 {built_hash}), \
         not for \"{flown}\" (SHA-256 {flown_hash}), whose coefficients differ; build a \
         database for this vehicle (`rov-oc build-db --params VEHICLE --out FILE`) and fly it \
         with `--db FILE`; a preset flies its own embedded database when no `--db` is given \
         (`--db default` is the DST-R-100-4's, `--db bluerov2-heavy` the BlueROV2 Heavy's)"
    )]
    VehicleMismatch {
        /// Name in the database header.
        built_for: String,
        /// Parameter hash in the database header.
        built_hash: String,
        /// Name of the vehicle flown.
        flown: String,
        /// Parameter hash of the vehicle flown.
        flown_hash: String,
    },
}

/// A look-up query: the vehicle's state and the active waypoint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Query {
    /// North (m).
    pub x: f64,
    /// East (m).
    pub y: f64,
    /// Heading (rad).
    pub psi: f64,
    /// Surge speed (m/s).
    pub u: f64,
    /// Active waypoint `[north, east]` (m).
    pub waypoint: [f64; 2],
    /// Speed the entry should end with (m/s): cruise, or `u_f` on the final approach.
    pub final_speed: f64,
    /// Distance constant `kappa > 1` of Algorithm 2.
    pub kappa: f64,
    /// Circle of acceptance `rho` (m).
    pub rho: f64,
}

/// The transform from an entry's frame (origin, heading 0) to the world.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// World position of the entry's origin.
    pub origin: [f64; 2],
    /// World heading of the entry's x axis (rad).
    pub psi0: f64,
    /// Whether the entry is mirrored (waypoint to port).
    pub mirrored: bool,
}

impl Frame {
    fn sign(&self) -> f64 {
        if self.mirrored {
            -1.0
        } else {
            1.0
        }
    }

    /// World position of the entry-frame point `(x, y)`.
    pub fn position(&self, x: f64, y: f64) -> [f64; 2] {
        let y = self.sign() * y;
        let (s, c) = self.psi0.sin_cos();
        [
            self.origin[0] + c * x - s * y,
            self.origin[1] + s * x + c * y,
        ]
    }

    /// World heading of the entry-frame heading `psi` (wrapped).
    pub fn heading(&self, psi: f64) -> f64 {
        wrap_pi(self.psi0 + self.sign() * psi)
    }
}

/// A selected entry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Selected {
    /// Grid index of the entry.
    pub index: usize,
    /// Its frame in the world.
    pub frame: Frame,
    /// `psi_err` (rad, signed).
    pub heading_error: f64,
    /// Distance to the waypoint (m).
    pub distance: f64,
}

/// The answer to a query.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Selection {
    /// Fly this entry.
    Entry(Selected),
    /// The heading error is below the smallest bin: hold the line of sight (`psi_com = 0`).
    StraightRun {
        /// `psi_err` (rad).
        heading_error: f64,
        /// Distance (m).
        distance: f64,
    },
    /// Inside the circle of acceptance.
    Arrived {
        /// Distance (m).
        distance: f64,
    },
    /// No good entry for this query (partial database): fly LOS.
    NoEntry {
        /// `psi_err` (rad).
        heading_error: f64,
        /// Distance (m).
        distance: f64,
    },
}

/// A database prepared for look-ups.
#[derive(Debug, Clone)]
pub struct Lookup<'a> {
    db: &'a Database,
    grid: Grid,
    headings: Vec<f64>,
    /// Position in `db.entries` of each grid index, if good.
    slot: Vec<Option<usize>>,
}

fn nearest(values: &[f64], v: f64) -> usize {
    let mut best = 0;
    for (i, x) in values.iter().enumerate() {
        let (d, db) = ((x - v).abs(), (values[best] - v).abs());
        if d < db || (d == db && *x < values[best]) {
            best = i;
        }
    }
    best
}

/// Indices of `values` ordered by distance from `v` (ties to the smaller value).
fn by_nearness(values: &[f64], v: f64) -> impl Iterator<Item = usize> + '_ {
    let mut order: Vec<usize> = (0..values.len()).collect();
    order.sort_by(|&a, &b| {
        let (da, db) = ((values[a] - v).abs(), (values[b] - v).abs());
        da.total_cmp(&db).then(values[a].total_cmp(&values[b]))
    });
    order.into_iter()
}

impl<'a> Lookup<'a> {
    /// Index a database for flying `vehicle`: refused with [`LookupError::VehicleMismatch`]
    /// unless the header's vehicle is the same model (every coefficient equal; the name is not
    /// compared, see [`VehicleParams::same_model`]).
    pub fn for_vehicle(db: &'a Database, vehicle: &VehicleParams) -> Result<Self, LookupError> {
        let built = &db.header.vehicle;
        if !built.same_model(vehicle) {
            return Err(LookupError::VehicleMismatch {
                built_for: built.name.clone(),
                built_hash: db.header.vehicle_hash.clone(),
                flown: vehicle.name.clone(),
                flown_hash: vehicle_hash(vehicle),
            });
        }
        Self::new(db)
    }

    /// Index a database (only good entries are ever selected), whatever vehicle it was built
    /// for ([`Self::for_vehicle`] checks).
    pub fn new(db: &'a Database) -> Result<Self, LookupError> {
        let grid = db.header.grid.clone();
        let mut slot = vec![None; grid.len()];
        for (pos, e) in db.entries.iter().enumerate() {
            if e.status == EntryStatus::Good && e.index < slot.len() {
                slot[e.index] = Some(pos);
            }
        }
        if slot.iter().all(Option::is_none) {
            return Err(LookupError::Empty);
        }
        let headings = grid.headings_deg.iter().map(|d| d.to_radians()).collect();
        Ok(Self {
            db,
            grid,
            headings,
            slot,
        })
    }

    /// The entry at a grid index.
    pub fn entry(&self, index: usize) -> Option<&'a Entry> {
        self.slot
            .get(index)
            .copied()
            .flatten()
            .map(|p| &self.db.entries[p])
    }

    /// The key text of a grid index (`d=40,psi=45,ui=0.65,uf=0`).
    pub fn key_text(&self, index: usize) -> String {
        self.grid.key_text(&self.grid.key_of(index))
    }

    /// The header of the database (how its entries were made).
    pub fn header(&self) -> &'a super::format::Header {
        &self.db.header
    }

    /// The vehicle the database was built for.
    pub fn vehicle(&self) -> &'a crate::vehicle::VehicleParams {
        &self.db.header.vehicle
    }

    /// The grid.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// Algorithm 2 (module docs for every case it leaves open).
    pub fn select(&self, q: &Query) -> Result<Selection, LookupError> {
        check(q)?;
        let (dx, dy) = (q.waypoint[0] - q.x, q.waypoint[1] - q.y);
        let distance = dx.hypot(dy);
        if distance < q.rho {
            return Ok(Selection::Arrived { distance });
        }
        let alpha = dy.atan2(dx);
        let heading_error = wrap_pi(alpha - q.psi);
        let abs_err = heading_error.abs();
        let smallest = self.headings.iter().copied().fold(f64::INFINITY, f64::min);
        if abs_err < 0.5 * smallest {
            return Ok(Selection::StraightRun {
                heading_error,
                distance,
            });
        }
        let heading = nearest(&self.headings, abs_err);
        let distance_bin = self.distance_bin(distance, abs_err, q.kappa);
        let Some(index) = self.stored_entry(distance_bin, heading, q) else {
            return Ok(Selection::NoEntry {
                heading_error,
                distance,
            });
        };
        Ok(Selection::Entry(Selected {
            index,
            frame: Frame {
                origin: [q.x, q.y],
                psi0: q.psi,
                mirrored: heading_error < 0.0,
            },
            heading_error,
            distance,
        }))
    }

    /// Algorithm 2's distance bin for `distance` and `|psi_err|` `abs_err` (module docs): the
    /// largest `d_db` with `distance >= kappa d_db`, the smallest below `kappa d_min`, and the
    /// smallest for a waypoint behind the largest heading bin.
    fn distance_bin(&self, distance: f64, abs_err: f64, kappa: f64) -> usize {
        let d = &self.grid.distances_m;
        let smallest = (0..d.len())
            .min_by(|&a, &b| d[a].total_cmp(&d[b]))
            .unwrap_or(0);
        let psi_max = self.headings.iter().copied().fold(0.0, f64::max);
        if abs_err > psi_max {
            return smallest;
        }
        d.iter()
            .position(|db| distance >= kappa * db)
            .unwrap_or(smallest)
    }

    /// The index of a good entry in distance bin `distance_bin` and heading bin `heading`: the
    /// nearest speed bins if stored, else every final speed (nearest first) with the nearest
    /// initial speed, then with the next nearest, and so on; `None` if none is stored.
    fn stored_entry(&self, distance_bin: usize, heading: usize, q: &Query) -> Option<usize> {
        let pick = |initial_speed, final_speed| {
            self.grid.index_of(&super::grid::CaseKey {
                distance: distance_bin,
                heading,
                initial_speed,
                final_speed,
            })
        };
        // Fast path (no allocation): the nearest speed bins.
        let index = pick(
            nearest(&self.grid.initial_speeds, q.u),
            nearest(&self.grid.final_speeds, q.final_speed),
        );
        if self.slot[index].is_some() {
            return Some(index);
        }
        by_nearness(&self.grid.initial_speeds, q.u)
            .flat_map(|i| by_nearness(&self.grid.final_speeds, q.final_speed).map(move |f| (i, f)))
            .map(|(i, f)| pick(i, f))
            .find(|&index| self.slot[index].is_some())
    }
}

/// A query that Algorithm 2 can answer: finite values, `kappa > 1`, `rho > 0`.
fn check(q: &Query) -> Result<(), LookupError> {
    for (name, v) in [
        ("x", q.x),
        ("y", q.y),
        ("psi", q.psi),
        ("u", q.u),
        ("waypoint[0]", q.waypoint[0]),
        ("waypoint[1]", q.waypoint[1]),
        ("final_speed", q.final_speed),
        ("kappa", q.kappa),
        ("rho", q.rho),
    ] {
        if !v.is_finite() {
            return Err(LookupError::NonFinite(name));
        }
    }
    if q.kappa <= 1.0 {
        return Err(LookupError::Invalid {
            field: "kappa",
            reason: "must be greater than 1 (Algorithm 2)",
        });
    }
    if q.rho <= 0.0 {
        return Err(LookupError::Invalid {
            field: "rho",
            reason: "must be positive",
        });
    }
    Ok(())
}
