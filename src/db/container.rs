//! The database container: framing, version, checksum and bounded decoding around a bincode 2
//! payload of any type. The layout and the order of the checks are in the [module docs](super)
//! and in `docs/database-format.md`.
//!
//! ```text
//! offset  size  field
//! 0       8     magic  b"ROVOCDB\0"
//! 8       4     format version, u32 little-endian (FORMAT_VERSION)
//! 12      8     payload length L, u64 little-endian
//! 20      L     payload: bincode 2, config::standard()
//! 20+L    32    SHA-256 over bytes [0, 20+L)
//! ```

use std::fmt;
use std::path::Path;

use sha2::{Digest, Sha256};

/// The 8 bytes every database file starts with.
pub const MAGIC: [u8; 8] = *b"ROVOCDB\0";

/// The container and payload format this build writes and the only one it reads. Bump it on any
/// change to the byte layout or to the payload schema (see `docs/database-format.md`).
pub const FORMAT_VERSION: u32 = 4;

/// Bytes before the payload: magic (8) + version (4) + payload length (8).
pub const HEADER_LEN: usize = 8 + 4 + 8;

/// Bytes of the trailing SHA-256 checksum.
pub const CHECKSUM_LEN: usize = 32;

/// The smallest possible file: header and checksum around an empty payload.
pub const MIN_FILE_LEN: usize = HEADER_LEN + CHECKSUM_LEN;

/// The largest payload this build writes or reads, 512 MiB. It is also the bincode decode limit
/// (`with_limit`), which bounds what any length field inside the payload may make the decoder
/// allocate. Chosen as far above the default 135-case database (a few MB) while staying well
/// inside the memory of a small machine.
pub const PAYLOAD_LIMIT: usize = 512 * 1024 * 1024;

/// The name used in error messages when bytes have no file name ([`checksum_hex`]).
const NO_SOURCE: &str = "<bytes>";

/// Where surplus bytes were found (see [`DbError::TrailingBytes`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TrailingRegion {
    /// After the checksum: the file is longer than its header declares.
    File,
    /// Inside a checksum-valid payload, after the decoded value: the payload was written with a
    /// different schema under the same format version.
    Payload,
}

impl fmt::Display for TrailingRegion {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TrailingRegion::File => f.write_str("after the checksum"),
            TrailingRegion::Payload => f.write_str("after the decoded payload"),
        }
    }
}

/// Everything that can go wrong reading or writing a database container. Each variant names the
/// file (or the source given to [`decode`]) and says which check failed.
#[derive(Debug, thiserror::Error)]
pub enum DbError {
    /// The file could not be read or written.
    #[error("{file}: {source}")]
    Io {
        /// The file.
        file: String,
        /// The operating-system error.
        #[source]
        source: std::io::Error,
    },
    /// The file ends before its header, payload or checksum does.
    #[error("{file}: truncated: the file has {actual} bytes, expected {expected}")]
    Truncated {
        /// The file.
        file: String,
        /// How many bytes the file should have (at least, when the header itself is cut).
        expected: u64,
        /// How many bytes it has.
        actual: u64,
    },
    /// The file does not start with [`MAGIC`].
    #[error("{file}: not a rov-oc database (wrong magic number)")]
    BadMagic {
        /// The file.
        file: String,
    },
    /// The file has a format version this build does not read.
    #[error(
        "{file}: field `format_version` (bytes 8..12): unsupported database format version \
         {found}; this build reads version {supported} (rebuild the database with `rov-oc \
         build-db`)"
    )]
    UnsupportedVersion {
        /// The file.
        file: String,
        /// The version stored in the file.
        found: u32,
        /// The version this build reads ([`FORMAT_VERSION`]).
        supported: u32,
    },
    /// The stored SHA-256 does not match the contents.
    #[error("{file}: bad checksum: the file is corrupted (SHA-256 mismatch)")]
    BadChecksum {
        /// The file.
        file: String,
    },
    /// There are bytes beyond where the data ends.
    #[error("{file}: {extra} unexpected trailing bytes {region}")]
    TrailingBytes {
        /// The file.
        file: String,
        /// How many surplus bytes.
        extra: u64,
        /// Where they are.
        region: TrailingRegion,
    },
    /// The payload is larger than [`PAYLOAD_LIMIT`].
    #[error("{file}: payload of {length} bytes exceeds the limit of {limit} bytes")]
    TooLarge {
        /// The file.
        file: String,
        /// The payload (or file) length.
        length: u64,
        /// The limit.
        limit: u64,
    },
    /// The checksum is valid but the payload does not decode as the expected type.
    #[error("{file}: payload does not decode: {message}")]
    Decode {
        /// The file.
        file: String,
        /// What bincode reported.
        message: String,
    },
    /// The payload decodes but does not make sense: a header setting or an entry's field is
    /// invalid or inconsistent with the rest ([`super::check`]).
    #[error("{file}: {place}: field `{field}`: {reason}")]
    Inconsistent {
        /// The file.
        file: String,
        /// `header`, or `entry K (key)`.
        place: String,
        /// The dotted field inside it, e.g. `solution.trajectory[17].t`.
        field: String,
        /// What is wrong.
        reason: String,
    },
    /// The value could not be encoded.
    #[error("cannot encode the database: {message}")]
    Encode {
        /// What went wrong.
        message: String,
    },
}

/// What [`verify`] found in a well-formed container.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Summary {
    /// The format version (always [`FORMAT_VERSION`] for a file that verifies).
    pub version: u32,
    /// Payload length in bytes.
    pub payload_len: u64,
    /// The stored SHA-256, lowercase hex (64 characters).
    pub checksum: String,
}

/// The bincode configuration of the payload: `standard()` (little-endian, variable-length
/// integers). Decoding adds `with_limit::<PAYLOAD_LIMIT>()`.
fn config() -> bincode::config::Configuration {
    bincode::config::standard()
}

/// SHA-256 over `bytes`.
fn sha256(bytes: &[u8]) -> [u8; 32] {
    Sha256::digest(bytes).into()
}

fn hex(bytes: &[u8]) -> String {
    use fmt::Write;
    bytes
        .iter()
        .fold(String::with_capacity(2 * bytes.len()), |mut s, b| {
            let _ = write!(s, "{b:02x}");
            s
        })
}

/// Encode `value` into a complete container (header, payload, checksum). The same value always
/// gives the same bytes, provided its `Encode` is deterministic (use `Vec` or `BTreeMap` in
/// payload types, never `HashMap`).
///
/// Fails with [`DbError::Encode`] if bincode fails or the payload exceeds [`PAYLOAD_LIMIT`] (a
/// file this build could not read back is never produced).
pub fn encode<T: bincode::Encode>(value: &T) -> Result<Vec<u8>, DbError> {
    let payload = bincode::encode_to_vec(value, config()).map_err(|e| DbError::Encode {
        message: e.to_string(),
    })?;
    if payload.len() > PAYLOAD_LIMIT {
        return Err(DbError::Encode {
            message: format!(
                "payload of {} bytes exceeds the limit of {PAYLOAD_LIMIT} bytes",
                payload.len()
            ),
        });
    }
    Ok(frame(&payload))
}

/// `payload` framed as a container of this format version: magic, version, length, the
/// payload, its checksum. Any bytes; [`encode`] frames only payloads it encoded itself, tests
/// and fuzz targets frame edited ones to reach the decoder past the checksum.
pub fn frame(payload: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(MIN_FILE_LEN + payload.len());
    out.extend_from_slice(&MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(payload);
    let sum = sha256(&out);
    out.extend_from_slice(&sum);
    out
}

/// Check the framing: magic, version, declared length against the actual size, payload limit.
/// Returns the payload length. Does not look at the checksum.
///
/// A file shorter than the magic whose bytes are a prefix of [`MAGIC`] (including an empty file)
/// is [`DbError::Truncated`]; any other mismatch in the first 8 bytes is [`DbError::BadMagic`].
/// So every truncation of a real database reports `Truncated`, and foreign files `BadMagic`.
fn check_frame(bytes: &[u8], source: &str) -> Result<usize, DbError> {
    let file = || source.to_string();
    let actual = bytes.len() as u64;
    let truncated = |expected: u64| DbError::Truncated {
        file: file(),
        expected,
        actual,
    };

    let m = bytes.len().min(MAGIC.len());
    if bytes[..m] != MAGIC[..m] {
        return Err(DbError::BadMagic { file: file() });
    }
    // Bytes 8..12: the version.
    let Some(version) = bytes.get(8..12) else {
        return Err(truncated(MIN_FILE_LEN as u64));
    };
    let found = u32::from_le_bytes([version[0], version[1], version[2], version[3]]);
    if found != FORMAT_VERSION {
        return Err(DbError::UnsupportedVersion {
            file: file(),
            found,
            supported: FORMAT_VERSION,
        });
    }
    // Bytes 12..20: the payload length (only trusted after the version is known).
    let Some(len) = bytes.get(12..HEADER_LEN) else {
        return Err(truncated(MIN_FILE_LEN as u64));
    };
    let mut le = [0u8; 8];
    le.copy_from_slice(len);
    let payload_len = u64::from_le_bytes(le);
    // Saturating: a forged length near u64::MAX must not overflow.
    let expected = payload_len.saturating_add(MIN_FILE_LEN as u64);
    if actual < expected {
        return Err(truncated(expected));
    }
    if actual > expected {
        return Err(DbError::TrailingBytes {
            file: file(),
            extra: actual - expected,
            region: TrailingRegion::File,
        });
    }
    // The file really is this long, so the length fits in memory; still refuse what the decoder
    // would refuse.
    if payload_len > PAYLOAD_LIMIT as u64 {
        return Err(DbError::TooLarge {
            file: file(),
            length: payload_len,
            limit: PAYLOAD_LIMIT as u64,
        });
    }
    // payload_len <= actual, which is a usize.
    Ok(payload_len as usize)
}

/// Framing and checksum checks; returns the payload slice and the stored checksum.
fn check<'a>(bytes: &'a [u8], source: &str) -> Result<(&'a [u8], &'a [u8]), DbError> {
    let payload_len = check_frame(bytes, source)?;
    let (body, stored) = bytes.split_at(HEADER_LEN + payload_len);
    if sha256(body)[..] != *stored {
        return Err(DbError::BadChecksum {
            file: source.to_string(),
        });
    }
    Ok((&body[HEADER_LEN..], stored))
}

/// Check framing and checksum of a container without decoding the payload.
///
/// Checks, in order: magic, version, declared length against the actual size (truncated or
/// trailing bytes), payload limit, SHA-256. `source` names the file in error messages.
pub fn verify(bytes: &[u8], source: &str) -> Result<Summary, DbError> {
    let (payload, stored) = check(bytes, source)?;
    Ok(Summary {
        version: FORMAT_VERSION,
        payload_len: payload.len() as u64,
        checksum: hex(stored),
    })
}

/// The checksum stored in a container, lowercase hex. Checks the framing (so that the checksum
/// can be located) but does not recompute it; use [`verify`] for that, and for errors that name
/// the file.
pub fn checksum_hex(bytes: &[u8]) -> Result<String, DbError> {
    let payload_len = check_frame(bytes, NO_SOURCE)?;
    Ok(hex(&bytes[HEADER_LEN + payload_len..]))
}

/// Decode a container: every check of [`verify`], then the payload with bincode under
/// `with_limit::<PAYLOAD_LIMIT>()`, refusing bytes left over in the payload. `source` names the
/// file in error messages.
pub fn decode<T: bincode::Decode<()>>(bytes: &[u8], source: &str) -> Result<T, DbError> {
    let (payload, _) = check(bytes, source)?;
    let limited = config().with_limit::<PAYLOAD_LIMIT>();
    let (value, used) = bincode::decode_from_slice::<T, _>(payload, limited).map_err(|e| {
        let message = match e {
            bincode::error::DecodeError::LimitExceeded => format!(
                "a length inside the payload exceeds the decode limit of {PAYLOAD_LIMIT} bytes"
            ),
            e => e.to_string(),
        };
        DbError::Decode {
            file: source.to_string(),
            message,
        }
    })?;
    if used != payload.len() {
        return Err(DbError::TrailingBytes {
            file: source.to_string(),
            extra: (payload.len() - used.min(payload.len())) as u64,
            region: TrailingRegion::Payload,
        });
    }
    Ok(value)
}

/// Decode a container held in memory, e.g. the database embedded with `include_bytes!`. The same
/// as [`decode`]; `source` names it in error messages.
pub fn read_bytes<T: bincode::Decode<()>>(bytes: &[u8], source: &str) -> Result<T, DbError> {
    decode(bytes, source)
}

/// The bytes of the database file `path`. Only a regular file is read (a named pipe would
/// block the read forever, a device such as `/dev/zero` never ends), and a file larger than any
/// valid container is refused from its size, before it is read into memory
/// ([`crate::input::read_bounded`]).
pub fn read_file_bytes(path: &Path) -> Result<Vec<u8>, DbError> {
    use crate::input::ReadError;
    let file = path.display().to_string();
    let limit = (MIN_FILE_LEN + PAYLOAD_LIMIT) as u64;
    crate::input::read_bounded(path, limit).map_err(|e| match e {
        ReadError::Io(source) => DbError::Io { file, source },
        ReadError::TooLarge { size, limit } => DbError::TooLarge {
            file,
            length: size,
            limit,
        },
        e @ ReadError::NotRegular(_) => DbError::Io {
            file,
            source: std::io::Error::new(std::io::ErrorKind::InvalidInput, e.to_string()),
        },
    })
}

/// Read and decode a database file ([`read_file_bytes`], then [`decode`]).
pub fn read_file<T: bincode::Decode<()>>(path: &Path) -> Result<T, DbError> {
    decode(&read_file_bytes(path)?, &path.display().to_string())
}

/// Encode `value` and write it to `path` atomically ([`crate::atomic::write_atomic`]): a reader
/// sees the previous file or the new one, never a mix, and on any error (encoding included) the
/// previous file is left untouched.
pub fn write_file<T: bincode::Encode>(path: &Path, value: &T) -> Result<(), DbError> {
    let bytes = encode(value)?;
    crate::atomic::write_atomic(path, &bytes).map_err(|source| DbError::Io {
        file: path.display().to_string(),
        source,
    })
}
