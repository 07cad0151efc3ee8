//! The solution database: a versioned, checksummed binary file of OCP solutions (thesis Section
//! 5.3.2), built by `rov-oc build-db` and read by the OC guidance.
//!
//! [`container`] is the integrity layer, generic over the payload: it frames any bincode 2 value
//! as magic `b"ROVOCDB\0"`, format version (u32 LE), payload length (u64 LE), payload, and a
//! SHA-256 over all of that. The byte layout and the versioning policy are in
//! `docs/database-format.md`.
//!
//! # Why the container does what it does
//!
//! - **bincode is no integrity check.** Most bit flips in a bincode payload decode silently into
//!   other values (a different float, a shorter vector, another enum variant), so a corrupted
//!   file would yield wrong guidance, not an error. The SHA-256 over header and payload catches
//!   every such change before anything is decoded.
//! - **Lengths are never trusted.** A forged or corrupted length field, in the header or inside
//!   the payload, could make a naive decoder allocate without bound and abort the process. The
//!   header length is compared with the actual file size first (saturating arithmetic, no
//!   allocation), and the payload is decoded with `with_limit::<PAYLOAD_LIMIT>()`, so no length
//!   inside it can claim more than [`container::PAYLOAD_LIMIT`] bytes. Bytes left over after the
//!   decoded value are refused too: they mean the payload was written under another schema.
//! - **The checks run in a fixed order** (magic, version, length, checksum, then decoding), so
//!   that the error names the first thing wrong: a foreign file is "not a rov-oc database", a
//!   file from another build names its version, a cut file is "truncated", and only then is a
//!   corrupted file a "bad checksum".
//! - **Writes are atomic** ([`crate::atomic::write_atomic`]): a build that fails or is killed
//!   while writing leaves the previous database byte-identical, never a half-written file.
//!
//! - **A file that decodes must also make sense** ([`check`]): every number finite, every
//!   entry in its grid cell and consistent with the header and with itself, so that a payload
//!   edited by hand (and checksummed again) is refused, naming the entry and the field.
//!
//! The payload schema (header and entries) is defined in `format`.

pub mod build;
#[doc(hidden)]
pub mod check;
#[doc(hidden)]
pub mod container;
pub mod embedded;
pub mod format;
pub mod grid;
pub mod lookup;
#[doc(hidden)]
pub mod merge;
pub mod mesh;
#[doc(hidden)]
pub mod walk;

pub use container::{DbError, Summary, FORMAT_VERSION};
