//! Reading an input file: regular files only, a bounded size, and text that is UTF-8.
//!
//! * Only a regular file is opened. A named pipe would block the read until a writer appears
//!   (forever, for a pipe nobody writes to) and a device such as `/dev/zero` has size 0 but
//!   never ends; both are refused from the file's metadata, before it is opened.
//! * The size is checked against a limit before anything is read, and the read itself stops
//!   one byte past the limit, so a file that grows while it is read cannot exhaust memory.
//! * Text inputs are UTF-8 (TOML requires it). An invalid byte is reported with its line,
//!   column and byte offset; a UTF-16 file (recognised by its byte-order mark) is named as
//!   such, since the usual cause is an editor's "Unicode" encoding.

use super::{InputError, InputErrorKind};
use std::io::Read;
use std::path::Path;

/// The largest text input accepted (grid, vehicle parameters, build settings), 16 MiB: the
/// shipped files are below 2 KiB.
pub const MAX_TEXT_LEN: u64 = 16 * 1024 * 1024;

/// The largest mission accepted (a scenario, or a mission file of another tool), 128 MiB: a
/// scenario of a million 3D waypoints written at full precision is about 64 MiB, and the work
/// of a mission grows linearly with its waypoints (docs/decisions.md, D68).
pub const MAX_MISSION_LEN: u64 = 128 * 1024 * 1024;

/// Why a file could not be read.
#[derive(Debug)]
pub enum ReadError {
    /// The operating system refused (missing file, permissions, ...).
    Io(std::io::Error),
    /// The path names something other than a regular file (a directory, a named pipe, a
    /// device, a socket); the text says which.
    NotRegular(&'static str),
    /// The file is larger than the limit (bytes).
    TooLarge {
        /// Its size, or the limit plus one when it grew while being read.
        size: u64,
        /// The limit.
        limit: u64,
    },
}

impl std::fmt::Display for ReadError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ReadError::Io(e) => write!(f, "{e}"),
            ReadError::NotRegular(what) => write!(f, "is {what}, not a regular file"),
            ReadError::TooLarge { size, limit } => {
                write!(f, "is {size} bytes, above the limit of {limit} bytes")
            }
        }
    }
}

impl std::error::Error for ReadError {}

/// What a non-regular file type is, for messages: "a directory", "a named pipe (FIFO)", ...
pub fn file_kind(t: std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return "a named pipe (FIFO)";
        }
        if t.is_char_device() || t.is_block_device() {
            return "a device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    if t.is_dir() {
        "a directory"
    } else {
        "not a regular file"
    }
}

/// Check that `path` is a regular file (symbolic links followed) of at most `limit` bytes,
/// without opening it; returns its size.
pub fn check_regular(path: &Path, limit: u64) -> Result<u64, ReadError> {
    let meta = std::fs::metadata(path).map_err(ReadError::Io)?;
    if !meta.is_file() {
        return Err(ReadError::NotRegular(file_kind(meta.file_type())));
    }
    if meta.len() > limit {
        return Err(ReadError::TooLarge {
            size: meta.len(),
            limit,
        });
    }
    Ok(meta.len())
}

/// The bytes of the regular file `path`, at most `limit` of them (module docs).
pub fn read_bounded(path: &Path, limit: u64) -> Result<Vec<u8>, ReadError> {
    let size = check_regular(path, limit)?;
    let file = std::fs::File::open(path).map_err(ReadError::Io)?;
    let mut bytes = Vec::with_capacity(size as usize);
    file.take(limit.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(ReadError::Io)?;
    if bytes.len() as u64 > limit {
        return Err(ReadError::TooLarge {
            size: limit + 1,
            limit,
        });
    }
    Ok(bytes)
}

/// The UTF-8 text of `bytes` (of `file`), without a leading byte-order mark; an error names
/// the line, column and byte offset of the first invalid byte.
pub fn utf8<'a>(bytes: &'a [u8], file: &str) -> Result<&'a str, InputError> {
    let error = |line, column, reason: String| InputError {
        kind: InputErrorKind::Encoding,
        file: Some(file.to_string()),
        line,
        column,
        field: None,
        reason,
    };
    if bytes.starts_with(&[0xFF, 0xFE]) || bytes.starts_with(&[0xFE, 0xFF]) {
        let reason = "the file is UTF-16 text (it starts with a UTF-16 byte-order mark); \
                      save it as UTF-8"
            .to_string();
        return Err(error(Some(1), Some(1), reason));
    }
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    std::str::from_utf8(bytes).map_err(|e| {
        let at = e.valid_up_to();
        let valid = std::str::from_utf8(&bytes[..at]).unwrap_or_default();
        let line = valid.matches('\n').count() + 1;
        let column = valid[valid.rfind('\n').map_or(0, |p| p + 1)..]
            .chars()
            .count()
            + 1;
        let reason = format!(
            "invalid UTF-8: byte 0x{:02X} at byte offset {at} (the file must be UTF-8 text)",
            bytes[at]
        );
        error(Some(line), Some(column), reason)
    })
}

/// Read the text input `path`: a regular file of at most [`MAX_TEXT_LEN`] bytes, UTF-8.
pub fn read_text(path: &Path) -> Result<String, InputError> {
    read_text_up_to(path, MAX_TEXT_LEN)
}

/// Read the mission `path` (a scenario, or a mission file of another tool): a regular file of
/// at most [`MAX_MISSION_LEN`] bytes, UTF-8.
pub fn read_mission_text(path: &Path) -> Result<String, InputError> {
    read_text_up_to(path, MAX_MISSION_LEN)
}

fn read_text_up_to(path: &Path, limit: u64) -> Result<String, InputError> {
    let file = path.display().to_string();
    let bytes = read_bounded(path, limit).map_err(|e| InputError::unreadable(path, &e))?;
    utf8(&bytes, &file).map(str::to_string)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn invalid_bytes_are_located() {
        let e = utf8(b"a = 1\n# caf\xE9\n", "f.toml").unwrap_err();
        assert_eq!((e.line, e.column), (Some(2), Some(6)));
        assert!(e
            .to_string()
            .starts_with("f.toml:2:6: invalid UTF-8: byte 0xE9 at byte offset 11"));
        let e = utf8(b"\xFF\xFEa\0", "f.toml").unwrap_err();
        assert!(e.reason.contains("UTF-16"), "{e}");
        assert_eq!(utf8(b"\xEF\xBB\xBFa = 1", "f").unwrap(), "a = 1");
    }

    #[test]
    fn only_regular_files_within_the_limit_are_read() {
        let dir = tempfile::tempdir().unwrap();
        let e = read_bounded(dir.path(), 10).unwrap_err();
        assert!(matches!(e, ReadError::NotRegular("a directory")), "{e}");
        let p = dir.path().join("a");
        std::fs::write(&p, b"0123456789x").unwrap();
        assert!(matches!(
            read_bounded(&p, 10),
            Err(ReadError::TooLarge { size: 11, .. })
        ));
        assert_eq!(read_bounded(&p, 11).unwrap().len(), 11);
        #[cfg(unix)]
        {
            let e = read_bounded(Path::new("/dev/zero"), 10).unwrap_err();
            assert_eq!(e.to_string(), "is a device, not a regular file");
        }
    }
}
