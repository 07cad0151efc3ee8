//! Where a field sits in a TOML text, and whether the text's arrays have the shapes the value
//! read from it has.
//!
//! serde reads a fixed-size array (`[f64; 3]`) from TOML by taking the first elements it needs:
//! the TOML reader does not complain about the rest, so `position = [1, 2, 3, 4, 5]` would read
//! as `[1, 2, 3]` and a polygon vertex `[x, y, z]` as `[x, y]`. A struct can also be read from
//! an array, positionally. [`check_shapes`] closes both holes for every input type at once: it
//! serializes the value that was read and walks it beside the text; wherever the text has an
//! array, the value must have an array of the same length (a `Vec` has the length of its
//! array, a `[f64; N]` has `N`), and an array in the text may not stand for a table. The error
//! names the field (`initial.position`), the line and column of the first surplus element, and
//! both lengths.
//!
//! [`locate`] finds the line and column of a dotted field (`obstacle[2].radius`,
//! `route.waypoints[1][2]`) for errors found after parsing, or of its nearest ancestor present
//! in the text when the field itself is not (a default that conflicts with another field).

use super::{line_col, InputError, InputErrorKind};
use serde_json::Value;
use toml::de::{DeTable, DeValue};
use toml::Spanned;

/// One step of a dotted field: a key or an array index.
#[derive(Debug, Clone, PartialEq, Eq)]
enum Step {
    Key(String),
    Index(usize),
}

/// `obstacle[2].radius` -> `[Key(obstacle), Index(2), Key(radius)]`. Text that is not a path
/// (a field like `gains (kp)`) gives the steps before it.
fn steps(field: &str) -> Vec<Step> {
    let mut out = Vec::new();
    for part in field.split('.') {
        let (key, mut rest) = part.split_once('[').map_or((part, ""), |(k, r)| (k, r));
        if key.is_empty() && out.is_empty() {
            return out;
        }
        if !key.is_empty() {
            if !key
                .chars()
                .all(|c| c.is_alphanumeric() || c == '_' || c == '-')
            {
                return out;
            }
            out.push(Step::Key(key.to_string()));
        }
        while let Some((index, after)) = rest.split_once(']') {
            match index.parse() {
                Ok(i) => out.push(Step::Index(i)),
                Err(_) => return out,
            }
            rest = after.strip_prefix('[').unwrap_or(after);
        }
    }
    out
}

/// Unit suffixes of the keys that the readers also accept without them (`initial_speeds` for
/// `initial_speeds_mps`): a key not in the text is looked up under its short name too.
const UNIT_SUFFIXES: [&str; 4] = ["_mps", "_deg", "_m", "_s"];

/// The span of the deepest value along `path` that the document holds (a unit-suffixed key
/// also under its short name, [`UNIT_SUFFIXES`]).
fn deepest_span(root: &Spanned<DeTable<'_>>, path: &[Step]) -> Option<std::ops::Range<usize>> {
    let mut table = Some(root.get_ref());
    let mut array: Option<&[Spanned<DeValue<'_>>]> = None;
    let mut span = None;
    for step in path {
        let next = match (step, table, array) {
            (Step::Key(k), Some(t), _) => t.get(k.as_str()).or_else(|| {
                let short = UNIT_SUFFIXES.iter().find_map(|u| k.strip_suffix(u))?;
                t.get(short)
            }),
            (Step::Index(i), _, Some(a)) => a.get(*i),
            _ => None,
        };
        let Some(v) = next else { break };
        span = Some(v.span());
        (table, array) = match v.get_ref() {
            DeValue::Table(t) => (Some(t), None),
            DeValue::Array(a) => (None, Some(&a[..])),
            _ => (None, None),
        };
    }
    span
}

/// The 1-based (line, column) of `field` in the TOML `text`, or of its nearest ancestor the
/// text holds; `None` if the text does not parse or holds none of it.
pub fn locate(text: &str, field: &str) -> Option<(usize, usize)> {
    let root = DeTable::parse(text).ok()?;
    let span = deepest_span(&root, &steps(field))?;
    Some(line_col(text, span.start))
}

/// `Ok` if every array of the TOML `text` has the length of the same field of `value` (the
/// value read from it, serialized); else the error of the first array that does not, with
/// line, column and field (module docs). A text that does not parse passes: the parser has
/// reported it already.
pub fn check_shapes<T: serde::Serialize>(text: &str, value: &T) -> Result<(), InputError> {
    let (Ok(root), Ok(read)) = (DeTable::parse(text), serde_json::to_value(value)) else {
        return Ok(());
    };
    compare_tables(text, &mut String::new(), root.get_ref(), &read)
}

/// Compare the entries of the text's table `t` at `path`, in file order, with the value read.
fn compare_tables(
    text: &str,
    path: &mut String,
    t: &DeTable<'_>,
    read: &Value,
) -> Result<(), InputError> {
    let mut entries: Vec<_> = t.iter().collect();
    entries.sort_by_key(|(_, v)| v.span().start);
    for (k, v) in entries {
        if let Some(r) = read.get(k.get_ref().as_ref()) {
            with_key(path, k.get_ref(), |p| compare(text, p, v, r))?;
        }
    }
    Ok(())
}

/// Run `f` with `key` appended to the dotted `path`, then restore it.
fn with_key<R>(path: &mut String, key: &str, f: impl FnOnce(&mut String) -> R) -> R {
    let len = path.len();
    if !path.is_empty() {
        path.push('.');
    }
    path.push_str(key);
    let r = f(path);
    path.truncate(len);
    r
}

/// Compare the text's value `v` at `path` with the value read, `read`.
fn compare(
    text: &str,
    path: &mut String,
    v: &Spanned<DeValue<'_>>,
    read: &Value,
) -> Result<(), InputError> {
    match (v.get_ref(), read) {
        (DeValue::Array(items), Value::Array(got)) => {
            if items.len() != got.len() {
                let at = items
                    .get(got.len())
                    .map_or(v.span().start, |s| s.span().start);
                return Err(shape_error(text, path, at, items.len(), got.len()));
            }
            for (i, (item, r)) in items.iter().zip(got).enumerate() {
                let len = path.len();
                path.push_str(&format!("[{i}]"));
                compare(text, path, item, r)?;
                path.truncate(len);
            }
            Ok(())
        }
        (DeValue::Array(_), Value::Object(_)) => {
            let reason = "is an array here; give a table (`[name]` or `{ key = value }`)";
            Err(error_at(text, path, v.span().start, reason.to_string()))
        }
        (DeValue::Table(t), Value::Object(_)) => compare_tables(text, path, t, read),
        _ => Ok(()),
    }
}

/// `n` elements in words: "1 element", "3 elements".
pub fn elements(n: usize) -> String {
    if n == 1 {
        "1 element".to_owned()
    } else {
        format!("{n} elements")
    }
}

fn shape_error(text: &str, path: &str, at: usize, given: usize, read: usize) -> InputError {
    let reason = format!("has {}; expected {}", elements(given), elements(read));
    error_at(text, path, at, reason)
}

fn error_at(text: &str, path: &str, at: usize, reason: String) -> InputError {
    let (line, column) = line_col(text, at);
    InputError {
        kind: InputErrorKind::Invalid,
        file: None,
        line: Some(line),
        column: Some(column),
        field: Some(path.to_string()),
        reason,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(serde::Serialize, serde::Deserialize)]
    struct Inner {
        p: [f64; 2],
    }

    #[derive(serde::Serialize, serde::Deserialize)]
    struct Outer {
        a: [f64; 3],
        list: Vec<[f64; 2]>,
        inner: Inner,
    }

    fn check(text: &str) -> Result<(), InputError> {
        let v: Outer = toml::from_str(text).unwrap();
        check_shapes(text, &v)
    }

    #[test]
    fn paths_split_into_keys_and_indices() {
        use Step::*;
        assert_eq!(
            steps("route.waypoints[1][2]"),
            vec![
                Key("route".into()),
                Key("waypoints".into()),
                Index(1),
                Index(2)
            ]
        );
        assert_eq!(
            steps("obstacle[2].radius"),
            vec![Key("obstacle".into()), Index(2), Key("radius".into())]
        );
        assert_eq!(steps("gains (kp)"), vec![]);
    }

    #[test]
    fn surplus_elements_are_refused_where_they_are() {
        let ok = "a = [1.0, 2.0, 3.0]\nlist = [[1.0, 2.0]]\n[inner]\np = [0.0, 1.0]\n";
        assert!(check(ok).is_ok());
        let e =
            check("a = [1.0, 2.0, 3.0, 4.0]\nlist = []\n[inner]\np = [0.0, 1.0]\n").unwrap_err();
        assert_eq!(
            (e.field.as_deref(), e.line, e.column),
            (Some("a"), Some(1), Some(21))
        );
        assert_eq!(e.reason, "has 4 elements; expected 3 elements");
        let e = check(
            "a = [1.0, 2.0, 3.0]\nlist = [[1.0, 2.0], [1.0, 2.0, 3.0]]\n[inner]\np = [0.0, 1.0]\n",
        )
        .unwrap_err();
        assert_eq!((e.field.as_deref(), e.line), (Some("list[1]"), Some(2)));
        let e = check("a = [1.0, 2.0, 3.0]\nlist = []\ninner = [[0.0, 1.0], 5]\n").unwrap_err();
        assert_eq!((e.field.as_deref(), e.line), (Some("inner"), Some(3)));
    }

    #[test]
    fn a_field_given_under_its_short_name_is_located() {
        let text = "distances_m = [3.0]\ninitial_speeds = [0.0, 5.0]\n";
        assert_eq!(locate(text, "initial_speeds_mps[1]"), Some((2, 24)));
    }

    #[test]
    fn fields_are_located_or_their_ancestor() {
        let t = "[route]\nwaypoints = [[1.0, 2.0],\n  [3.0, 4.0, -5.0]]\n[[obstacle]]\nradius = 1.0\n[[obstacle]]\nradius = -1.0\n";
        assert_eq!(locate(t, "route.waypoints[1][2]"), Some((3, 14)));
        assert_eq!(locate(t, "obstacle[1].radius"), Some((7, 10)));
        assert_eq!(locate(t, "route.rho_max").map(|l| l.0), Some(1));
        assert_eq!(locate(t, "sim.dt"), None);
    }
}
