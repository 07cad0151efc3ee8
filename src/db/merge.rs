//! Joining shard files (`rov-oc build-db --shard K/N`) into one database (`rov-oc db merge`).
//!
//! Every part must have been built with the same header except `shard`; together the parts
//! must hold every case of the grid exactly once. The result has `shard = None` and, since
//! each entry depends only on the settings and its own case (seeds come from
//! [`super::format::case_seed`]), it is byte-identical to an unsharded build with the same
//! settings.

use super::format::{Database, Header};

/// Why shards cannot be merged. Each variant names the files involved.
#[derive(Debug, thiserror::Error)]
pub enum MergeError {
    /// Nothing to merge.
    #[error("no shard files given")]
    Empty,
    /// Two parts were built with different settings.
    #[error(
        "{file} and {first}: headers differ in `{field}`: they were not built with the same \
         settings"
    )]
    HeaderMismatch {
        /// The first part.
        first: String,
        /// The part that differs from it.
        file: String,
        /// The header field that differs.
        field: &'static str,
    },
    /// A part's entries are not the cases its `shard` field declares.
    #[error("{file}: its entries are not the cases of its shard {shard}")]
    ShardContents {
        /// The part.
        file: String,
        /// Its shard, `K/N` or `none`.
        shard: String,
    },
    /// Cases held by more than one part.
    #[error("{} case(s) in more than one file: {}", .0.len(), .0.join("; "))]
    Overlap(Vec<String>),
    /// Cases no part holds.
    #[error("{} case(s) missing from all files: {}", .0.len(), .0.join("; "))]
    Missing(Vec<String>),
}

/// The first header field in which `a` and `b` differ, `shard` excluded.
pub fn header_difference(a: &Header, b: &Header) -> Option<&'static str> {
    let fields: [(&'static str, bool); 11] = [
        ("crate_version", a.crate_version == b.crate_version),
        ("grid", a.grid == b.grid),
        ("ocp", a.ocp == b.ocp),
        ("ga", a.ga == b.ga),
        ("scp", a.scp == b.scp),
        ("seed", a.seed == b.seed),
        ("retry", a.retry == b.retry),
        ("gains", a.gains == b.gains),
        ("vehicle", a.vehicle == b.vehicle),
        ("vehicle_hash", a.vehicle_hash == b.vehicle_hash),
        // Header has no other field; listing them all keeps this in step (see the test).
        ("shard", true),
    ];
    fields.iter().find(|(_, same)| !same).map(|(f, _)| *f)
}

fn shard_text(s: Option<(usize, usize)>) -> String {
    match s {
        Some((k, n)) => format!("{k}/{n}"),
        None => "none".into(),
    }
}

/// Merge parts, each given with the name used in error messages (its file).
///
/// Checks: at least one part; all headers equal except `shard` (the error names the first
/// differing field); each part holds exactly the cases of its shard; no case in two parts and
/// none missing (both listed by key). Entry statuses are kept as built (a part built with
/// `--allow-partial` passes its failed entries on, still marked failed).
pub fn merge(parts: &[(String, Database)]) -> Result<Database, MergeError> {
    let Some((first_name, first)) = parts.first() else {
        return Err(MergeError::Empty);
    };
    let grid = &first.header.grid;
    for (name, db) in parts {
        if let Some(field) = header_difference(&first.header, &db.header) {
            return Err(MergeError::HeaderMismatch {
                first: first_name.clone(),
                file: name.clone(),
                field,
            });
        }
        let declared: Vec<usize> = match db.header.shard {
            Some((k, n)) => grid.shard(k, n),
            None => (0..grid.len()).collect(),
        };
        let held: Vec<usize> = db.entries.iter().map(|e| e.index).collect();
        if declared != held {
            return Err(MergeError::ShardContents {
                file: name.clone(),
                shard: shard_text(db.header.shard),
            });
        }
    }
    let mut owner: Vec<Option<usize>> = vec![None; grid.len()];
    let mut overlap = Vec::new();
    for (p, (name, db)) in parts.iter().enumerate() {
        for e in &db.entries {
            // Indices were checked against the grid by `Database::check` and above.
            match owner[e.index] {
                Some(q) => overlap.push(format!(
                    "{} (in {} and {name})",
                    grid.key_text(&e.key),
                    parts[q].0
                )),
                None => owner[e.index] = Some(p),
            }
        }
    }
    if !overlap.is_empty() {
        return Err(MergeError::Overlap(overlap));
    }
    let missing: Vec<String> = owner
        .iter()
        .enumerate()
        .filter(|(_, o)| o.is_none())
        .map(|(i, _)| grid.key_text(&grid.key_of(i)))
        .collect();
    if !missing.is_empty() {
        return Err(MergeError::Missing(missing));
    }
    let mut entries: Vec<_> = parts
        .iter()
        .flat_map(|(_, db)| db.entries.iter().cloned())
        .collect();
    entries.sort_by_key(|e| e.index);
    let mut header = first.header.clone();
    header.shard = None;
    Ok(Database { header, entries })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::db::build::BuildConfig;

    #[test]
    fn header_difference_names_the_field_and_ignores_shard() {
        let a = BuildConfig::thesis().header();
        let mut b = a.clone();
        b.shard = Some((1, 3));
        assert_eq!(header_difference(&a, &b), None);
        b.seed += 1;
        assert_eq!(header_difference(&a, &b), Some("seed"));
        let mut c = a.clone();
        c.ocp.lambda *= 2.0;
        assert_eq!(header_difference(&a, &c), Some("ocp"));
        // Every field but `shard` is compared: a header equal in all of them is equal.
        let Header {
            crate_version: _,
            grid: _,
            shard: _,
            ocp: _,
            ga: _,
            scp: _,
            seed: _,
            retry: _,
            gains: _,
            vehicle: _,
            vehicle_hash: _,
        } = a;
    }

    #[test]
    fn empty_input_is_refused() {
        assert!(matches!(merge(&[]), Err(MergeError::Empty)));
    }
}
