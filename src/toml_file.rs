//! Reading TOML input files (vehicle parameters, grids, scenarios) with errors that name the
//! file, the line and the field: one error type and one parser for every file format.

use serde::de::DeserializeOwned;
use std::path::Path;

/// Errors from loading or validating an input file.
#[derive(Debug, thiserror::Error)]
pub enum FileError {
    /// The file could not be read.
    #[error("{file}: cannot read file: {source}")]
    Io {
        /// The file.
        file: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The file is not valid TOML for its format (syntax, missing, unknown or mistyped field).
    #[error("{file}:{line}:{column}: field `{field}`: {message}")]
    Parse {
        /// The file.
        file: String,
        /// 1-based line of the error.
        line: usize,
        /// 1-based column of the error.
        column: usize,
        /// The dotted field the error is at (best effort from the span; the table if unknown).
        field: String,
        /// The parser's message.
        message: String,
    },
    /// A field has an invalid or unreachable value.
    #[error("{file}: field `{field}`: {reason}")]
    Invalid {
        /// The file.
        file: String,
        /// The dotted field name, e.g. `route.acceptance_radius` or `route.waypoints[2]`.
        field: String,
        /// What is wrong.
        reason: String,
    },
}

/// Read a file as text.
pub fn read_text(path: &Path) -> Result<String, FileError> {
    std::fs::read_to_string(path).map_err(|source| FileError::Io {
        file: path.display().to_string(),
        source,
    })
}

/// Parse TOML `text` of `file` into `T`; a parse error names the line, column and field.
pub fn parse<T: DeserializeOwned>(text: &str, file: &str) -> Result<T, FileError> {
    toml::from_str(text).map_err(|e| {
        let span = e.span().unwrap_or(0..0);
        let (line, column) = line_col(text, span.start);
        let mut field = field_at(text, span.start);
        let whole_document = span.start == 0 && span.end >= text.trim_end().len();
        if let Some(f) = field_in_message(e.message()) {
            field = if field.is_empty() || field == "<top level>" || whole_document {
                f
            } else if field.ends_with(&f) {
                field
            } else {
                // The span is on the table; the message names the key inside it.
                let table = field.split('.').next().unwrap_or("").to_string();
                if text[..span.start].trim_end().ends_with(']') || !field.contains('.') {
                    format!("{table}.{f}")
                } else {
                    format!("{field} ({f})")
                }
            };
        }
        FileError::Parse {
            file: file.to_string(),
            line,
            column,
            field,
            message: e.message().trim().to_string(),
        }
    })
}

/// The `Invalid` error of a validation result `(field, reason)` in `file`.
pub fn invalid(file: &str, (field, reason): (String, String)) -> FileError {
    FileError::Invalid {
        file: file.to_string(),
        field,
        reason,
    }
}

/// 1-based (line, column) of byte `offset` in `text`.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let col = before.rfind('\n').map_or(offset, |p| offset - p - 1) + 1;
    (line, col)
}

/// The dotted field at byte `offset`: the key on that line (if any) inside the last table header
/// above it, e.g. `route.acceptance_radius`.
fn field_at(text: &str, offset: usize) -> String {
    let offset = offset.min(text.len());
    let line_start = text[..offset].rfind('\n').map_or(0, |p| p + 1);
    let line_end = text[offset..].find('\n').map_or(text.len(), |p| offset + p);
    let line = &text[line_start..line_end];
    let mut table = String::new();
    for l in text[..line_start].lines().chain(std::iter::once(line)) {
        let t = l.trim();
        if t.starts_with('[') {
            table = t.trim_matches(|c| c == '[' || c == ']').trim().to_string();
        }
    }
    let key = line
        .split_once('=')
        .map(|(k, _)| k.trim().trim_matches('"').to_string())
        .filter(|k| !k.is_empty() && !k.starts_with('['));
    match (table.is_empty(), key) {
        (true, Some(k)) => k,
        (false, Some(k)) => format!("{table}.{k}"),
        (false, None) => table,
        (true, None) => "<top level>".into(),
    }
}

/// If the parser's message names a field (`unknown field `x``, `missing field `x``), that name.
fn field_in_message(msg: &str) -> Option<String> {
    for pat in ["unknown field `", "missing field `", "duplicate key `"] {
        if let Some(i) = msg.find(pat) {
            let rest = &msg[i + pat.len()..];
            return rest.find('`').map(|j| rest[..j].to_string());
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn field_at_finds_table_and_key() {
        let t = "[route]\nacceptance_radius = \"x\"\n";
        assert_eq!(field_at(t, 10), "route.acceptance_radius");
    }

    #[test]
    fn parse_errors_name_file_line_and_field() {
        #[derive(Debug, serde::Deserialize)]
        #[allow(dead_code)]
        struct T {
            a: f64,
        }
        let e = parse::<T>("a = \"text\"\n", "f.toml")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("f.toml:1:") && e.contains("`a`"), "{e}");
    }
}
