//! The default database, embedded in the binary.
//!
//! `database/default.rovdb` is built by `cargo run --release -- build-db` (the thesis grid of
//! Eq 5.30 with the default settings, [`super::build::BuildConfig::thesis`]), committed, and
//! compiled in with `include_bytes!`, so that look-ups and `rov-oc guide` work without a file.
//! It is decoded and checked once, on first use.
//!
//! ```
//! # fn main() -> Result<(), rov_oc::db::DbError> {
//! let db = rov_oc::db::embedded::default_database()?;
//! assert_eq!(db.entries.len(), 135);
//! # Ok(())
//! # }
//! ```

use super::container::DbError;
use super::format::Database;
use std::sync::OnceLock;

/// The bytes of `database/default.rovdb`, as compiled in.
pub static DEFAULT_DB_BYTES: &[u8] = include_bytes!("../../database/default.rovdb");

/// The name the embedded database has in error messages and in `rov-oc db info`.
pub const DEFAULT_DB_NAME: &str = "<embedded database/default.rovdb>";

static DEFAULT_DB: OnceLock<Option<Database>> = OnceLock::new();

/// The embedded default database, decoded and checked on first use.
///
/// An error means the committed `database/default.rovdb` is broken (a build problem, not a user
/// error; rebuild it with `cargo run --release -- build-db`). It names [`DEFAULT_DB_NAME`] and
/// the failed check, as for any file ([`DbError`]); every call reports it again.
pub fn default_database() -> Result<&'static Database, DbError> {
    if let Some(db) = DEFAULT_DB
        .get_or_init(|| Database::from_bytes(DEFAULT_DB_BYTES, DEFAULT_DB_NAME).ok())
        .as_ref()
    {
        return Ok(db);
    }
    // Decoding is deterministic: decoding again gives the same error, owned.
    Err(
        match Database::from_bytes(DEFAULT_DB_BYTES, DEFAULT_DB_NAME) {
            Err(e) => e,
            Ok(_) => DbError::Decode {
                file: DEFAULT_DB_NAME.to_string(),
                message: "decoded on the second try only".into(),
            },
        },
    )
}
