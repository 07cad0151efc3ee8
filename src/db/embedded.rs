//! The databases embedded in the binary: the default one, the thesis' one and the BlueROV2
//! Heavy's.
//!
//! - `database/default.rovdb` is built by `cargo run --release -- build-db` (the default grid,
//!   `database/default-grid.toml`, with the settings of `database/default-settings.toml`,
//!   [`super::build::BuildConfig::default_grid`]); look-ups and `rov-oc guide` use it unless
//!   told otherwise.
//! - `database/thesis.rovdb` is the thesis' grid of Eq 5.30 (135 cases,
//!   `database/thesis-grid.toml`) with the default settings, built by `rov-oc build-db --grid
//!   thesis` ([`super::build::BuildConfig::thesis`]); `--db thesis` flies it, which reproduces
//!   the thesis' method's published figures (docs/decisions.md, D95).
//! - `database/bluerov2-heavy.rovdb` is the thesis' grid with the default settings built for
//!   the BlueROV2 Heavy preset (`rov-oc build-db --params bluerov2-heavy --grid thesis`);
//!   `--db bluerov2-heavy` names it, and [`database_for`] picks it when that vehicle flies
//!   without a `--db` (docs/decisions.md, D115).
//!
//! All three are committed and compiled in with `include_bytes!`, so that guidance works without a
//! file, and each is decoded and checked once, on first use.
//!
//! ```
//! # fn main() -> Result<(), rov_oc::db::DbError> {
//! let db = rov_oc::db::embedded::thesis_database()?;
//! assert_eq!(db.entries.len(), 135);
//! # Ok(())
//! # }
//! ```

use super::container::DbError;
use super::format::Database;
use crate::vehicle::presets::Preset;
use crate::vehicle::VehicleParams;
use std::sync::OnceLock;

/// The bytes of `database/default.rovdb`, as compiled in.
pub static DEFAULT_DB_BYTES: &[u8] = include_bytes!("../../database/default.rovdb");

/// The name the embedded default database has in error messages and in `rov-oc db info`.
pub const DEFAULT_DB_NAME: &str = "<embedded database/default.rovdb>";

/// The bytes of `database/thesis.rovdb`, as compiled in.
pub static THESIS_DB_BYTES: &[u8] = include_bytes!("../../database/thesis.rovdb");

/// The name the embedded thesis database has in error messages and in `rov-oc db info`.
pub const THESIS_DB_NAME: &str = "<embedded database/thesis.rovdb>";

/// The bytes of `database/bluerov2-heavy.rovdb`, as compiled in.
pub static BLUEROV2_HEAVY_DB_BYTES: &[u8] = include_bytes!("../../database/bluerov2-heavy.rovdb");

/// The name the embedded BlueROV2 Heavy database has in error messages and in `rov-oc db info`.
pub const BLUEROV2_HEAVY_DB_NAME: &str = "<embedded database/bluerov2-heavy.rovdb>";

/// The names `--db` takes for the embedded databases, with their bytes and error names.
pub const NAMED: [(&str, &[u8], &str); 3] = [
    ("default", DEFAULT_DB_BYTES, DEFAULT_DB_NAME),
    ("thesis", THESIS_DB_BYTES, THESIS_DB_NAME),
    (
        "bluerov2-heavy",
        BLUEROV2_HEAVY_DB_BYTES,
        BLUEROV2_HEAVY_DB_NAME,
    ),
];

static DEFAULT_DB: OnceLock<Option<Database>> = OnceLock::new();
static THESIS_DB: OnceLock<Option<Database>> = OnceLock::new();
static BLUEROV2_HEAVY_DB: OnceLock<Option<Database>> = OnceLock::new();

/// The embedded default database, decoded and checked on first use.
///
/// An error means the committed `database/default.rovdb` is broken (a build problem, not a user
/// error; rebuild it with `cargo run --release -- build-db`). It names [`DEFAULT_DB_NAME`] and
/// the failed check, as for any file ([`DbError`]); every call reports it again.
pub fn default_database() -> Result<&'static Database, DbError> {
    decoded(&DEFAULT_DB, DEFAULT_DB_BYTES, DEFAULT_DB_NAME)
}

/// The embedded thesis database (Eq 5.30's 135 cases), decoded and checked on first use;
/// errors as for [`default_database`] (rebuild with `rov-oc build-db --grid thesis`).
pub fn thesis_database() -> Result<&'static Database, DbError> {
    decoded(&THESIS_DB, THESIS_DB_BYTES, THESIS_DB_NAME)
}

/// The embedded BlueROV2 Heavy database (the thesis' grid, built for
/// [`Preset::Bluerov2Heavy`]), decoded and checked on first use; errors as for
/// [`default_database`] (rebuild with `rov-oc build-db --params bluerov2-heavy --grid thesis
/// --out database/bluerov2-heavy.rovdb`).
pub fn bluerov2_heavy_database() -> Result<&'static Database, DbError> {
    decoded(
        &BLUEROV2_HEAVY_DB,
        BLUEROV2_HEAVY_DB_BYTES,
        BLUEROV2_HEAVY_DB_NAME,
    )
}

/// The embedded database `--db NAME` names (`default`, `thesis` or `bluerov2-heavy`), if it is
/// one.
pub fn named_database(name: &str) -> Option<Result<&'static Database, DbError>> {
    match name {
        "default" => Some(default_database()),
        "thesis" => Some(thesis_database()),
        "bluerov2-heavy" => Some(bluerov2_heavy_database()),
        _ => None,
    }
}

/// The name of the embedded database built for preset `p` (docs/decisions.md, D115).
pub fn preset_database_name(p: Preset) -> &'static str {
    match p {
        Preset::DstR100_4 => "default",
        Preset::Bluerov2Heavy => "bluerov2-heavy",
    }
}

/// The embedded database a vehicle flies when no database is named (docs/decisions.md, D115):
/// the one built for the preset that `vehicle` is the same model of, else the default one
/// (which [`crate::db::lookup::Lookup::for_vehicle`] then refuses for another vehicle, with
/// how to get the right database). Only the vehicle's coefficients are compared, as that check
/// compares them, so a renamed copy of a preset gets the preset's database.
pub fn database_for(vehicle: &VehicleParams) -> Result<&'static Database, DbError> {
    match Preset::of(vehicle) {
        Some(p) => named_database(preset_database_name(p)).unwrap_or_else(default_database),
        None => default_database(),
    }
}

fn decoded(
    cell: &'static OnceLock<Option<Database>>,
    bytes: &'static [u8],
    name: &str,
) -> Result<&'static Database, DbError> {
    if let Some(db) = cell
        .get_or_init(|| Database::from_bytes(bytes, name).ok())
        .as_ref()
    {
        return Ok(db);
    }
    // Decoding is deterministic: decoding again gives the same error, owned.
    Err(match Database::from_bytes(bytes, name) {
        Err(e) => e,
        Ok(_) => DbError::Decode {
            file: name.to_string(),
            message: "decoded on the second try only".into(),
        },
    })
}
