//! The default database, embedded in the binary (`database/default.rovdb`).

use super::container::DbError;
use super::format::Database;
use std::sync::OnceLock;

/// The bytes of `database/default.rovdb` as built by `rov-oc build-db`.
pub static DEFAULT_DB_BYTES: &[u8] = include_bytes!("../../database/default.rovdb");

/// The embedded database, decoded and checked once.
pub fn default_database() -> Result<&'static Database, DbError> {
    static DB: OnceLock<Result<Database, String>> = OnceLock::new();
    DB.get_or_init(|| {
        Database::from_bytes(DEFAULT_DB_BYTES, "<embedded database/default.rovdb>")
            .map_err(|e| e.to_string())
    })
    .as_ref()
    .map_err(|message| DbError::Decode {
        file: "<embedded database/default.rovdb>".into(),
        message: message.clone(),
    })
}
