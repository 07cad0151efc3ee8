//! The mesh check (docs/decisions.md, D98): is each entry's mesh fine enough? The same grid
//! built again with every case's interval count doubled ([`halved`]) must give each entry's
//! energy within [`MESH_TOLERANCE`] of the coarser one. [`energy_changes`] compares two such
//! databases entry by entry; `rov-oc db mesh-check COARSE FINE` prints the comparison.

use super::format::{Database, EntryStatus};
use crate::ocp::problem::OcpSettings;

/// Largest relative energy change allowed when the intervals are halved (0.5 %).
pub const MESH_TOLERANCE: f64 = 0.005;

/// One entry's energy on the two meshes.
#[derive(Debug, Clone, PartialEq)]
pub struct EnergyChange {
    /// Grid index.
    pub index: usize,
    /// Key text (`d=3,psi=90,ui=1.3,uf=0`).
    pub key: String,
    /// Intervals of the coarse entry.
    pub intervals: usize,
    /// Energy on the coarse mesh (J).
    pub coarse: f64,
    /// Energy on the fine mesh (J).
    pub fine: f64,
}

impl EnergyChange {
    /// `(coarse - fine) / fine`: positive when the finer mesh finds less energy.
    pub fn relative(&self) -> f64 {
        (self.coarse - self.fine) / self.fine.abs().max(f64::MIN_POSITIVE)
    }
}

/// The settings of the halved mesh: every interval half as long (`max_interval / 2`) and
/// twice the fewest intervals, so that each case has twice its intervals.
pub fn halved(ocp: &OcpSettings) -> OcpSettings {
    let mut fine = ocp.clone();
    fine.shooting.max_interval *= 0.5;
    fine.shooting.min_intervals *= 2;
    fine
}

/// The energies of the entries good in both databases, by grid index. Refused (naming the
/// field) unless both have the same grid and vehicle and `fine` has twice `coarse`'s
/// intervals for every case compared (`2n - 1` where `ceil` rounds the halved horizon down).
pub fn energy_changes(coarse: &Database, fine: &Database) -> Result<Vec<EnergyChange>, String> {
    let (a, b) = (&coarse.header, &fine.header);
    if a.grid != b.grid {
        return Err("grid: the two databases have different grids".into());
    }
    if a.vehicle_hash != b.vehicle_hash {
        return Err("vehicle_hash: the two databases were built for different vehicles".into());
    }
    let mut out = Vec::new();
    for e in coarse
        .entries
        .iter()
        .filter(|e| e.status == EntryStatus::Good)
    {
        let Some(f) = fine
            .entry(e.index)
            .filter(|f| f.status == EntryStatus::Good)
        else {
            continue;
        };
        let (n, m) = (e.solution.intervals, f.solution.intervals);
        if m + 1 < 2 * n || m > 2 * n {
            return Err(format!(
                "ocp.shooting: entry {} has {m} intervals in the fine database, not twice the \
                 coarse {n}",
                a.grid.key_text(&e.key)
            ));
        }
        out.push(EnergyChange {
            index: e.index,
            key: a.grid.key_text(&e.key),
            intervals: n,
            coarse: e.solution.energy,
            fine: f.solution.energy,
        });
    }
    Ok(out)
}
