//! Input files and their errors: the one reader of TOML inputs (scenarios, vehicle parameters,
//! grids, build settings) and of the JSON that the command line prints back
//! ([`from_json_str`]), the overlay of a partial table on defaults ([`overlay`]), and the one
//! error type, [`InputError`], of every input that can be wrong: file, line and column where
//! known, the dotted field, and the reason.
//!
//! Validation of values in memory ([`Validate::validate`]) knows no file: its errors have
//! `file: None` and name the field relative to the value (`radius`, `position.std_m`). The
//! caller that knows more adds it: [`InputError::within`] prefixes the table
//! (`obstacle[2].radius`), [`InputError::in_file`] names the file. [`from_toml_str`] and
//! [`from_file`] do both for a whole file, and give every error the line and column of its
//! field ([`shape::locate`]).
//!
//! Reading is strict: only regular files of at most [`text::MAX_TEXT_LEN`] bytes
//! ([`text::MAX_MISSION_LEN`] for a scenario or a mission file), UTF-8 text
//! (an invalid byte is located), every array exactly as long as the field it fills
//! ([`shape::check_shapes`]), every table free of unknown fields (`deny_unknown_fields` on the
//! types), and then every value checked by its type's [`Validate`].

#[doc(hidden)]
pub mod shape;
#[doc(hidden)]
pub mod text;

pub use shape::{check_shapes, locate};
pub use text::{
    read_bounded, read_mission_text, read_text, ReadError, MAX_MISSION_LEN, MAX_TEXT_LEN,
};

use serde::de::DeserializeOwned;
use std::fmt;
use std::path::Path;

/// What went wrong with an input.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InputErrorKind {
    /// The file could not be read.
    Unreadable,
    /// The bytes are not UTF-8 text (the line and column are those of the first invalid byte).
    Encoding,
    /// The text is not valid TOML for its format (syntax, missing, unknown or mistyped field).
    Parse,
    /// A field has an invalid or unreachable value.
    Invalid,
}

/// An error in an input: `file:line:column: field `f`: reason`, each part where known.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct InputError {
    /// What went wrong.
    pub kind: InputErrorKind,
    /// The file; `None` for a value checked in memory.
    pub file: Option<String>,
    /// 1-based line, where known: always for errors of a file whose field is in the text.
    pub line: Option<usize>,
    /// 1-based column (character, not byte), with the line.
    pub column: Option<usize>,
    /// The dotted field, e.g. `route.acceptance_radius` or `route.waypoints[2]`; `None` when
    /// the whole file is at fault (it cannot be read, or a syntax error outside any key).
    pub field: Option<String>,
    /// What is wrong.
    pub reason: String,
}

impl InputError {
    /// Field `field` of a value in memory has an invalid value.
    pub fn invalid(field: impl Into<String>, reason: impl Into<String>) -> Self {
        Self {
            kind: InputErrorKind::Invalid,
            file: None,
            line: None,
            column: None,
            field: Some(field.into()),
            reason: reason.into(),
        }
    }

    /// The file `path` could not be read (`e` says why).
    pub fn unreadable(path: &Path, e: &dyn fmt::Display) -> Self {
        Self {
            kind: InputErrorKind::Unreadable,
            file: Some(path.display().to_string()),
            line: None,
            column: None,
            field: None,
            reason: format!("cannot read file: {e}"),
        }
    }

    /// The file `file` as a whole is at fault (no field), e.g. its format is unknown.
    pub fn whole(file: &str, reason: impl Into<String>) -> Self {
        Self {
            kind: InputErrorKind::Invalid,
            file: Some(file.to_string()),
            line: None,
            column: None,
            field: None,
            reason: reason.into(),
        }
    }

    /// The same error in file `file` (unless it already names one).
    pub fn in_file(mut self, file: &str) -> Self {
        self.file.get_or_insert_with(|| file.to_string());
        self
    }

    /// The same error with the line and column of its field in the TOML `text` (or of the
    /// field's nearest ancestor there, [`locate`]), unless it has them already.
    pub fn located(mut self, text: &str) -> Self {
        if self.line.is_none() {
            if let Some((line, column)) = self.field.as_deref().and_then(|f| locate(text, f)) {
                (self.line, self.column) = (Some(line), Some(column));
            }
        }
        self
    }

    /// The same error with the field inside table `table`: `radius` becomes
    /// `obstacle[2].radius`; no field becomes the table.
    pub fn within(mut self, table: &str) -> Self {
        self.field = Some(match self.field.take() {
            Some(f) if f.starts_with('[') => format!("{table}{f}"),
            Some(f) => format!("{table}.{f}"),
            None => table.to_string(),
        });
        self
    }
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(file) = &self.file {
            write!(f, "{file}")?;
            if let Some(line) = self.line {
                write!(f, ":{line}")?;
                if let Some(column) = self.column {
                    write!(f, ":{column}")?;
                }
            }
            write!(f, ": ")?;
        }
        if let Some(field) = &self.field {
            write!(f, "field `{field}`: ")?;
        }
        write!(f, "{}", self.reason)
    }
}

impl std::error::Error for InputError {}

/// A value read from an input that can check itself.
pub trait Validate {
    /// Check every field; the error names the field relative to the value, with no file.
    fn validate(&self) -> Result<(), InputError>;
}

/// `Ok` if `v` is a finite number, else an error naming `field`.
pub fn check_finite(field: &str, v: f64) -> Result<(), InputError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(InputError::invalid(field, "must be a finite number"))
    }
}

/// `Ok` if `v` is finite and inside `[lo, hi]` (`(lo, hi]` with `lo_open`), else an error
/// naming `field` and the interval.
pub fn check_interval(
    field: &str,
    v: f64,
    lo: f64,
    hi: f64,
    lo_open: bool,
) -> Result<(), InputError> {
    let above_lo = if lo_open { v > lo } else { v >= lo };
    if v.is_finite() && above_lo && v <= hi {
        Ok(())
    } else {
        let b = if lo_open { "(" } else { "[" };
        Err(InputError::invalid(
            field,
            format!("{v} is outside {b}{lo}, {hi}]"),
        ))
    }
}

/// Parse TOML `text` (of `file`, if it comes from one) into `T`; an error names the line,
/// column and field.
pub fn parse<T: DeserializeOwned>(text: &str, file: Option<&str>) -> Result<T, InputError> {
    toml::from_str(text).map_err(|e| {
        let span = e.span().unwrap_or(0..0);
        let (line, column) = line_col(text, span.start);
        // The root table's errors (a missing top-level field) span nothing or everything.
        let whole_document =
            span.start == 0 && (span.end == 0 || span.end >= text.trim_end().len());
        let field = match field_in_message(e.message()) {
            Some(named) => Some(combine(
                text,
                span.start,
                field_at(text, span.start),
                named,
                whole_document,
            )),
            None => field_at(text, span.start),
        };
        InputError {
            kind: InputErrorKind::Parse,
            file: file.map(String::from),
            line: Some(line),
            column: Some(column),
            field,
            reason: e.message().trim().to_string(),
        }
    })
}

/// The field of a parse error whose message names key `named` while its span is at `at`.
fn combine(
    text: &str,
    offset: usize,
    at: Option<String>,
    named: String,
    whole_document: bool,
) -> String {
    match at {
        None => named,
        Some(_) if whole_document => named,
        Some(field) if field.ends_with(&named) => field,
        Some(field) => {
            // The span is on the table; the message names the key inside it.
            let table = field.split('.').next().unwrap_or("").to_string();
            if text[..offset].trim_end().ends_with(']') || !field.contains('.') {
                format!("{table}.{named}")
            } else {
                format!("{field} ({named})")
            }
        }
    }
}

/// Parse and validate TOML `text` of `file`: a `T` whose every array has its exact length and
/// whose every field is checked; the error names the file, the line and the field.
pub fn from_toml_str<T: DeserializeOwned + serde::Serialize + Validate>(
    text: &str,
    file: &str,
) -> Result<T, InputError> {
    let value: T = parse(text, Some(file))?;
    check_shapes(text, &value).map_err(|e| e.in_file(file))?;
    value
        .validate()
        .map_err(|e| e.located(text).in_file(file))?;
    Ok(value)
}

/// Read, parse and validate the TOML file `path` (a regular UTF-8 file, [`read_text`]).
pub fn from_file<T: DeserializeOwned + serde::Serialize + Validate>(
    path: &Path,
) -> Result<T, InputError> {
    let text = read_text(path)?;
    from_toml_str(&text, &path.display().to_string())
}

/// The version of the schema of the JSON documents the command line prints (and reads back,
/// such as `rov-oc params --json`): their `schema_version` field.
pub const SCHEMA_VERSION: u32 = 1;

/// Parse and validate JSON `text` of `file` (e.g. what `rov-oc params --json` prints): an error
/// names the line, the column and, where the parser's message does, the field. A top-level
/// `schema_version` is checked against [`SCHEMA_VERSION`] and is not part of `T`.
pub fn from_json_str<T: DeserializeOwned + Validate>(
    text: &str,
    file: &str,
) -> Result<T, InputError> {
    let doc: serde_json::Value = serde_json::from_str(text).map_err(|e| json_error(&e, file))?;
    let text = match doc.get("schema_version") {
        None => std::borrow::Cow::Borrowed(text),
        Some(v) if v.as_u64() == Some(u64::from(SCHEMA_VERSION)) => {
            std::borrow::Cow::Owned(blank_schema_version(text))
        }
        Some(v) => {
            let reason = format!("{v} is not this version's schema ({SCHEMA_VERSION})");
            return Err(InputError::invalid("schema_version", reason).in_file(file));
        }
    };
    let value: T = serde_json::from_str(&text).map_err(|e| json_error(&e, file))?;
    value.validate().map_err(|e| e.in_file(file))?;
    Ok(value)
}

/// `text` with its `"schema_version": N,` member replaced by as many spaces, so that the
/// value parses as the type without it and every error keeps its line and column.
fn blank_schema_version(text: &str) -> String {
    let key = "\"schema_version\"";
    let Some(start) = text.find(key) else {
        return text.to_string();
    };
    let rest = &text[start + key.len()..];
    let after_colon = rest.find(':').map_or(0, |i| i + 1);
    let value_len = rest[after_colon..]
        .find(|c: char| !(c.is_ascii_digit() || c.is_whitespace()))
        .unwrap_or(rest.len() - after_colon);
    let mut start = start;
    let mut end = start + key.len() + after_colon + value_len;
    if text[end..].starts_with(',') {
        end += 1;
    } else if let Some(comma) = text[..start].trim_end().strip_suffix(',') {
        // The last member: its separating comma goes too.
        start = comma.len();
    }
    let mut out = text.to_string();
    out.replace_range(start..end, &" ".repeat(end - start));
    out
}

/// The [`InputError`] of a JSON error `e` in `file`.
fn json_error(e: &serde_json::Error, file: &str) -> InputError {
    let reason = e.to_string();
    InputError {
        kind: InputErrorKind::Parse,
        file: Some(file.to_string()),
        line: (e.line() > 0).then_some(e.line()),
        column: (e.column() > 0).then_some(e.column()),
        field: field_in_message(&reason),
        reason: reason
            .split(" at line ")
            .next()
            .unwrap_or(&reason)
            .to_string(),
    }
}

/// `base` with the fields of `table` replaced, through TOML: nested tables merge, other values
/// replace, and a field the target type does not have is refused by its
/// `deny_unknown_fields` (the message names it).
pub fn overlay<T: serde::Serialize + DeserializeOwned>(
    base: &T,
    table: &toml::Table,
) -> Result<T, String> {
    let mut merged = toml::Table::try_from(base).map_err(|e| e.to_string())?;
    merge_tables(&mut merged, table);
    merged
        .try_into()
        .map_err(|e: toml::de::Error| e.to_string())
}

/// Merge `from` into `into`: tables recursively, other values replaced.
fn merge_tables(into: &mut toml::Table, from: &toml::Table) {
    for (k, v) in from {
        match (into.get_mut(k), v) {
            (Some(toml::Value::Table(a)), toml::Value::Table(b)) => merge_tables(a, b),
            _ => {
                into.insert(k.clone(), v.clone());
            }
        }
    }
}

/// The field a message of [`overlay`] names, if any: the path of the value at fault
/// (`...\nin `added_mass.diagonal``), else a field it names (`unknown field `masss``).
pub fn field_named_in(message: &str) -> Option<String> {
    match message.rsplit_once("\nin `") {
        Some((_, path)) => Some(path.trim_end().trim_end_matches('`').to_string()),
        None => field_in_message(message),
    }
}

/// The largest character boundary of `text` at or below byte `offset`.
fn char_boundary(text: &str, offset: usize) -> usize {
    let mut o = offset.min(text.len());
    while !text.is_char_boundary(o) {
        o -= 1;
    }
    o
}

/// 1-based (line, column) of byte `offset` in `text`; the column counts characters.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let offset = char_boundary(text, offset);
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let col = before[before.rfind('\n').map_or(0, |p| p + 1)..]
        .chars()
        .count()
        + 1;
    (line, col)
}

/// The dotted field at byte `offset`: the key on that line (if any) inside the last table header
/// above it, e.g. `route.acceptance_radius`; `None` at the top level outside any key.
fn field_at(text: &str, offset: usize) -> Option<String> {
    let offset = char_boundary(text, offset);
    let line_start = text[..offset].rfind('\n').map_or(0, |p| p + 1);
    let line_end = text[offset..].find('\n').map_or(text.len(), |p| offset + p);
    let line = &text[line_start..line_end];
    let mut table = String::new();
    for l in text[..line_start].lines().chain(std::iter::once(line)) {
        let t = l.trim();
        if t.starts_with('[') {
            // The header alone, without a comment after it (`[[thrusters.unit]]   # motor 1`).
            let header = t.split('#').next().unwrap_or(t).trim();
            table = header
                .trim_matches(|c| c == '[' || c == ']')
                .trim()
                .to_string();
        }
    }
    let key = line
        .split_once('=')
        .map(|(k, _)| k.trim().trim_matches('"').to_string())
        .filter(|k| !k.is_empty() && !k.starts_with('['));
    match (table.is_empty(), key) {
        (true, Some(k)) => Some(k),
        (false, Some(k)) => Some(format!("{table}.{k}")),
        (false, None) => Some(table),
        (true, None) => None,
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
        assert_eq!(field_at(t, 10).as_deref(), Some("route.acceptance_radius"));
    }

    #[test]
    fn a_table_header_with_a_comment_names_the_table_alone() {
        let t = "[[thrusters.unit]]   # motor 1, front right\nposition = \"x\"\n";
        let at = t.find("position").unwrap();
        assert_eq!(field_at(t, at).as_deref(), Some("thrusters.unit.position"));
        assert_eq!(field_at(t, 3).as_deref(), Some("thrusters.unit"));
    }

    #[test]
    fn parse_errors_name_file_line_and_field() {
        #[derive(Debug, serde::Deserialize)]
        #[allow(dead_code)]
        struct T {
            a: f64,
        }
        let e = parse::<T>("a = \"text\"\n", Some("f.toml")).unwrap_err();
        assert_eq!(e.kind, InputErrorKind::Parse);
        assert_eq!((e.line, e.field.as_deref()), (Some(1), Some("a")));
        let e = e.to_string();
        assert!(e.starts_with("f.toml:1:") && e.contains("`a`"), "{e}");
    }

    #[test]
    fn errors_in_memory_name_no_file_and_take_their_context() {
        let e = InputError::invalid("radius", "must be > 0");
        assert_eq!(e.to_string(), "field `radius`: must be > 0");
        let e = e.within("obstacle[2]").in_file("s.toml");
        assert_eq!(
            e.to_string(),
            "s.toml: field `obstacle[2].radius`: must be > 0"
        );
        let e = InputError::invalid("[1]", "bad").within("route.waypoints");
        assert_eq!(e.field.as_deref(), Some("route.waypoints[1]"));
        // A file already named is kept.
        assert_eq!(e.in_file("a").in_file("b").file.as_deref(), Some("a"));
    }
}
