//! The database payload: a header that says how every entry was made, and the entries.
//!
//! The framing (magic, version, length, checksum) and the codec live in [`super::container`];
//! this module defines what is inside. Everything needed to pose the same problem in another
//! tool is in the header: the grid, the OCP settings (`n`, `S`, `lambda`, `dt`, the `t_f` rule),
//! the plant, the transcription, the GA and SCP settings, the base seed, the autopilot gains and the vehicle
//! parameters with a SHA-256 of them. Wall-clock times are not stored, so that the same inputs
//! give the same bytes on any machine and any number of threads.
//!
//! Changing any type here changes the payload schema: bump
//! [`super::container::FORMAT_VERSION`].

use super::container::{self, DbError};
use super::grid::{CaseKey, Grid};
use crate::control::AutopilotGains;
use crate::ocp::ga::GaSettings;
use crate::ocp::problem::OcpSettings;
use crate::ocp::scp::ScpReport;
use crate::ocp::scp::ScpSettings;
use crate::ocp::solve::{GaReport, Solution};
use crate::vehicle::thrusters::Thrusts;
use crate::vehicle::VehicleParams;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::path::Path;

/// How failing cases are retried during a build.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RetryPolicy {
    /// Attempts per case, including the first.
    pub attempts: u32,
    /// Factor on the GA's generations and stall window per retry.
    pub budget_growth: usize,
}

impl Default for RetryPolicy {
    fn default() -> Self {
        Self {
            attempts: 3,
            budget_growth: 2,
        }
    }
}

/// How every entry of the database was made.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// `rov-oc` version that built the file.
    pub crate_version: String,
    /// The grid.
    pub grid: Grid,
    /// `Some((k, n))` for shard `k` of `n`; `None` for a whole grid.
    pub shard: Option<(usize, usize)>,
    /// OCP settings.
    pub ocp: OcpSettings,
    /// GA settings of the first attempt (its seed is replaced per case, see [`case_seed`]).
    pub ga: GaSettings,
    /// Settings of the SCP stage (the interior-point stage).
    pub scp: ScpSettings,
    /// Base seed.
    pub seed: u64,
    /// Retry policy.
    pub retry: RetryPolicy,
    /// Autopilot gains used in the closed loop.
    pub gains: AutopilotGains,
    /// Vehicle parameters; in the file as the text of their JSON form (`rov-oc params --json`,
    /// [`vehicle_text`]).
    #[serde(with = "vehicle_text")]
    pub vehicle: VehicleParams,
    /// SHA-256 (hex) of the vehicle parameters, see [`vehicle_hash`].
    pub vehicle_hash: String,
}

/// Whether an entry may be used for guidance.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub enum EntryStatus {
    /// Reached its target within tolerance.
    Good,
    /// Stored only with `--allow-partial`: never used by look-ups.
    Failed {
        /// Why.
        reason: String,
    },
}

/// One solved case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Entry {
    /// Flat index in the grid.
    pub index: usize,
    /// Key in the grid.
    pub key: CaseKey,
    /// Good or failed.
    pub status: EntryStatus,
    /// Attempts it took (1 = first try).
    pub attempts: u32,
    /// GA seed of the stored attempt.
    pub seed: u64,
    /// The solution (its `solve_seconds` is zeroed).
    pub solution: Solution,
}

/// A whole database file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Database {
    /// How it was made.
    pub header: Header,
    /// Entries, sorted by index.
    pub entries: Vec<Entry>,
}

/// What a file stores of an entry (format 4): what the replay needs and what it cannot
/// recompute. Everything else of a [`Solution`] (boundary conditions, horizon, interval
/// count, terminal state and errors, outcome and the sampled trajectory) follows from the
/// header, the grid cell and the commands, and is recomputed when the file is read
/// ([`super::check`]; docs/decisions.md, D97).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StoredEntry {
    /// Flat index in the grid.
    pub index: usize,
    /// Key in the grid.
    pub key: CaseKey,
    /// Good or failed.
    pub status: EntryStatus,
    /// Attempts it took (1 = first try).
    pub attempts: u32,
    /// GA seed of the stored attempt.
    pub seed: u64,
    /// The stored part of the solution.
    pub solution: StoredSolution,
}

/// The part of a [`Solution`] a file stores.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StoredSolution {
    /// The optimal commands, one per interval, in layout order.
    pub commands: Vec<Thrusts>,
    /// The energy of the commands (J): recomputed on reading and compared, so that a file whose
    /// commands the plant no longer flies the same way is refused.
    pub energy: f64,
    /// The GA stage's report (not recomputable without the GA).
    pub ga: GaReport,
    /// The SCP stage's report (not recomputable without the SCP).
    pub scp: ScpReport,
}

/// A whole file's payload (format 4).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StoredDatabase {
    /// How it was made.
    pub header: Header,
    /// Entries, sorted by index.
    pub entries: Vec<StoredEntry>,
}

impl StoredEntry {
    /// The stored part of `e`.
    pub fn of(e: &Entry) -> Self {
        let s = &e.solution;
        Self {
            index: e.index,
            key: e.key,
            status: e.status.clone(),
            attempts: e.attempts,
            seed: e.seed,
            solution: StoredSolution {
                commands: s.commands.clone(),
                energy: s.energy,
                ga: s.ga.clone(),
                scp: s.scp.clone(),
            },
        }
    }
}

impl StoredDatabase {
    /// The stored part of `db`.
    pub fn of(db: &Database) -> Self {
        Self {
            header: db.header.clone(),
            entries: db.entries.iter().map(StoredEntry::of).collect(),
        }
    }

    /// Encode to the file format (framing, checksum).
    pub fn to_bytes(&self) -> Result<Vec<u8>, DbError> {
        container::encode(&bincode::serde::Compat(self))
    }
}

/// The header's vehicle in a binary payload: the text of its JSON form, which a parameter set's
/// schema needs (optional fields with defaults, a list of thrusters: bincode, which is not
/// self-describing, cannot read them), and which reads as any `--params` file does.
/// Human-readable formats get the parameter set itself.
pub mod vehicle_text {
    use crate::vehicle::VehicleParams;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    /// Write `p` as its JSON text (binary formats) or as itself.
    pub fn serialize<S: Serializer>(p: &VehicleParams, s: S) -> Result<S::Ok, S::Error> {
        if s.is_human_readable() {
            return p.serialize(s);
        }
        let text = serde_json::to_string(p).map_err(serde::ser::Error::custom)?;
        s.serialize_str(&text)
    }

    /// Read what [`serialize`] wrote.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<VehicleParams, D::Error> {
        if d.is_human_readable() {
            return VehicleParams::deserialize(d);
        }
        let text = String::deserialize(d)?;
        serde_json::from_str(&text)
            .map_err(|e| serde::de::Error::custom(format!("vehicle parameters: {e}")))
    }
}

/// SHA-256 (hex) of the canonical JSON of a parameter set.
pub fn vehicle_hash(p: &VehicleParams) -> String {
    let json = serde_json::to_vec(p).expect("parameters serialize to JSON");
    hex(&Sha256::digest(json))
}

/// The GA seed of case `index`, attempt `attempt`: a SplitMix64 mix of the base seed, so that
/// each case has its own stream whatever order cases are solved in.
pub fn case_seed(base: u64, index: usize, attempt: u32) -> u64 {
    let mut z = base
        ^ (index as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
        ^ u64::from(attempt).wrapping_mul(0xD1B5_4A32_D192_ED03);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// Reading (`Database::from_bytes`, `Database::read`) decodes and then checks: it lives with
/// the checks, in `super::check`.
impl Database {
    /// Encode to the file format (framing, checksum): its [`StoredDatabase`].
    pub fn to_bytes(&self) -> Result<Vec<u8>, DbError> {
        StoredDatabase::of(self).to_bytes()
    }

    /// Write atomically (a failure leaves any previous file intact).
    pub fn write(&self, path: &Path) -> Result<(), DbError> {
        let bytes = self.to_bytes()?;
        crate::atomic::write_atomic(path, &bytes).map_err(|e| DbError::Io {
            file: path.display().to_string(),
            source: e,
        })
    }

    /// Entry of a grid index, if stored.
    pub fn entry(&self, index: usize) -> Option<&Entry> {
        self.entries
            .binary_search_by_key(&index, |e| e.index)
            .ok()
            .map(|i| &self.entries[i])
    }

    /// Number of entries marked good.
    pub fn good_count(&self) -> usize {
        self.entries
            .iter()
            .filter(|e| e.status == EntryStatus::Good)
            .count()
    }
}
