//! The databases embedded in the binary: the default one and the thesis' one.
//!
//! - `database/default.rovdb` is built by `cargo run --release -- build-db` (the default grid,
//!   `database/default-grid.toml`, with the settings of `database/default-settings.toml`,
//!   [`super::build::BuildConfig::default_grid`]); look-ups and `rov-oc guide` use it unless
//!   told otherwise.
//! - `database/thesis.rovdb` is the thesis' grid of Eq 5.30 (135 cases,
//!   `database/thesis-grid.toml`) with the default settings, built by `rov-oc build-db --grid
//!   thesis` ([`super::build::BuildConfig::thesis`]); `--db thesis` flies it, which reproduces
//!   the thesis' method's published figures (docs/decisions.md, D95).
//!
//! Both are committed and compiled in with `include_bytes!`, so that guidance works without a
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
use std::sync::OnceLock;

/// The bytes of `database/default.rovdb`, as compiled in.
pub static DEFAULT_DB_BYTES: &[u8] = include_bytes!("../../database/default.rovdb");

/// The name the embedded default database has in error messages and in `rov-oc db info`.
pub const DEFAULT_DB_NAME: &str = "<embedded database/default.rovdb>";

/// The bytes of `database/thesis.rovdb`, as compiled in.
pub static THESIS_DB_BYTES: &[u8] = include_bytes!("../../database/thesis.rovdb");

/// The name the embedded thesis database has in error messages and in `rov-oc db info`.
pub const THESIS_DB_NAME: &str = "<embedded database/thesis.rovdb>";

/// The names `--db` takes for the embedded databases, with their bytes and error names.
pub const NAMED: [(&str, &[u8], &str); 2] = [
    ("default", DEFAULT_DB_BYTES, DEFAULT_DB_NAME),
    ("thesis", THESIS_DB_BYTES, THESIS_DB_NAME),
];

static DEFAULT_DB: OnceLock<Option<Database>> = OnceLock::new();
static THESIS_DB: OnceLock<Option<Database>> = OnceLock::new();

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

/// The embedded database `--db NAME` names (`default` or `thesis`), if it is one.
pub fn named_database(name: &str) -> Option<Result<&'static Database, DbError>> {
    match name {
        "default" => Some(default_database()),
        "thesis" => Some(thesis_database()),
        _ => None,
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
