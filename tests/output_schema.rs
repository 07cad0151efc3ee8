//! Every JSON key of every command's `--json` output matches docs/output-schema.md: each key
//! printed is documented, each documented key (not marked optional) is printed by some run,
//! every key is snake_case, every document starts with `schema_version`, and in result blocks
//! a key with a unit ends with that unit's suffix (`time_s`, `energy_j`, `psi_deg`).

mod common;

use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet};

/// A documented key.
#[derive(Debug, Clone)]
struct Doc {
    key: String,
    unit: String,
    optional: bool,
    /// In a settings block (an input format echoed): no unit suffix required.
    settings: bool,
}

/// Raw table rows `[key, type, unit]` by section name.
type Sections = BTreeMap<String, Vec<[String; 3]>>;

/// The tables of the page: blocks by name (a settings block's name ends in `!`) and command
/// sections by heading.
fn tables() -> (Sections, Sections) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/output-schema.md");
    let text = std::fs::read_to_string(path).unwrap();
    let (mut blocks, mut commands) = (BTreeMap::new(), BTreeMap::new());
    let mut current: Option<(bool, String)> = None;
    for line in text.lines() {
        if let Some(h) = line.strip_prefix("### ") {
            current = if let Some(b) = h.strip_prefix("Block `") {
                let name = b.split('`').next().unwrap().to_string();
                let settings = h.contains("(settings)");
                Some((true, format!("{name}{}", if settings { "!" } else { "" })))
            } else if h.starts_with("`rov-oc ") {
                Some((false, h.trim_matches('`').to_string()))
            } else {
                None
            };
            continue;
        }
        let Some((is_block, name)) = &current else {
            continue;
        };
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        if cells.len() < 5 || !cells[1].starts_with('`') {
            continue;
        }
        let target = if *is_block {
            &mut blocks
        } else {
            &mut commands
        };
        for key in cells[1].split(',').map(|k| k.trim().trim_matches('`')) {
            target.entry(name.clone()).or_insert_with(Vec::new).push([
                key.to_string(),
                cells[2].to_string(),
                cells[3].to_string(),
            ]);
        }
    }
    (blocks, commands)
}

/// The keys of `rows` under `prefix`, blocks expanded.
fn expand(
    rows: &[[String; 3]],
    prefix: &str,
    settings: bool,
    blocks: &Sections,
    out: &mut Vec<Doc>,
) {
    for [key, ty, unit] in rows {
        let full = match (prefix.is_empty(), key.as_str()) {
            (_, "*") => prefix.trim_end_matches('.').to_string(),
            (true, k) => k.to_string(),
            (false, k) => format!("{prefix}{k}"),
        };
        if let Some(name) = ty.strip_prefix("block ") {
            let (rows, s) = match blocks.get(name) {
                Some(r) => (r, false),
                None => (&blocks[&format!("{name}!")], true),
            };
            let p = if full.is_empty() {
                String::new()
            } else {
                format!("{full}.")
            };
            expand(rows, &p, settings || s, blocks, out);
        } else {
            out.push(Doc {
                key: normalize(&full),
                unit: unit.clone(),
                optional: ty.contains("optional"),
                settings,
            });
        }
    }
}

/// A key path without its trailing `[]`s (`position_m[]` is `position_m`).
fn normalize(p: &str) -> String {
    let mut p = p.to_string();
    while let Some(s) = p.strip_suffix("[]") {
        p = s.to_string();
    }
    p
}

/// The documented keys of command `heading`.
fn documented(heading: &str) -> Vec<Doc> {
    let (blocks, commands) = tables();
    let rows = commands
        .get(heading)
        .unwrap_or_else(|| panic!("docs/output-schema.md has no section `{heading}`"));
    let mut out = Vec::new();
    expand(rows, "", false, &blocks, &mut out);
    out
}

/// Every key path of `v` (`a.b[].c`), each segment also checked to be snake_case.
fn paths(v: &Value, prefix: &str, out: &mut BTreeSet<String>) {
    match v {
        Value::Object(m) if !m.is_empty() => {
            for (k, x) in m {
                assert!(
                    !k.is_empty()
                        && k.chars()
                            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_'),
                    "key `{k}` under `{prefix}` is not snake_case"
                );
                let p = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                paths(x, &p, out);
            }
        }
        Value::Array(a) if !a.is_empty() => {
            a.iter().for_each(|x| paths(x, &format!("{prefix}[]"), out))
        }
        _ => {
            out.insert(normalize(prefix));
        }
    }
}

/// The unit suffix of a unit column.
fn suffix(unit: &str) -> Option<&'static str> {
    Some(match unit {
        "s" => "_s",
        "m" => "_m",
        "m/s" => "_mps",
        "deg" => "_deg",
        "deg/s" => "_deg_s",
        "J" => "_j",
        "N" => "_n",
        "N/s" => "_n_per_s",
        "J/s" => "_j_per_s",
        "W" => "_w",
        "%" => "_percent",
        "fraction" => "_fraction",
        "bytes" => "_bytes",
        _ => return None,
    })
}

/// Run `rov-oc args`, parse its JSON.
fn json(args: &[&str]) -> Value {
    let out = common::bin().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("{args:?}: {e}"));
    let first = v.as_object().and_then(|m| m.keys().next().cloned());
    assert_eq!(first.as_deref(), Some("schema_version"), "{args:?}");
    assert_eq!(
        v["schema_version"],
        rov_oc::report::SCHEMA_VERSION,
        "{args:?}"
    );
    v
}

/// The documents of `runs` against the section `heading`.
fn check(heading: &str, runs: &[Vec<String>]) {
    let docs = documented(heading);
    let known: BTreeSet<&str> = docs.iter().map(|d| d.key.as_str()).collect();
    let mut seen = BTreeSet::new();
    for args in runs {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let mut p = BTreeSet::new();
        paths(&json(&args), "", &mut p);
        for path in &p {
            // A null or empty value stands for the documented keys below it.
            let covered = known.contains(path.as_str())
                || known.iter().any(|k| {
                    k.starts_with(&format!("{path}.")) || k.starts_with(&format!("{path}["))
                });
            assert!(covered, "{args:?} prints `{path}`, which docs/output-schema.md does not list under `{heading}`");
        }
        seen.extend(p);
    }
    for d in &docs {
        let printed = seen.iter().any(|p| {
            p == &d.key
                || d.key.starts_with(&format!("{p}."))
                || d.key.starts_with(&format!("{p}["))
        });
        assert!(
            d.optional || printed,
            "`{}` is documented under `{heading}` but no run printed it",
            d.key
        );
        if d.settings || d.unit.is_empty() {
            continue;
        }
        let want = suffix(&d.unit).unwrap_or_else(|| {
            panic!(
                "`{}`: unit `{}` has no suffix rule; use a settings block",
                d.key, d.unit
            )
        });
        // The unit ends the key or the object holding it (`final_u_mps.reached`).
        let named = d
            .key
            .split('.')
            .any(|seg| seg.trim_end_matches("[]").ends_with(want));
        assert!(
            named,
            "`{}` is in {} but no part of it ends with `{want}`",
            d.key, d.unit
        );
    }
}

fn args(list: &[&str]) -> Vec<String> {
    list.iter().map(|s| s.to_string()).collect()
}

fn scenario(name: &str) -> String {
    common::scenario_path(name).display().to_string()
}

#[test]
fn guide_and_compare_print_the_documented_keys() {
    let obstacles = scenario("fig5_37_two_obstacles.toml");
    let yaw = scenario("fig5_4_yaw_final_values.toml");
    check(
        "rov-oc guide --json",
        &[
            args(&["guide", &obstacles, "--json"]),
            args(&["guide", &yaw, "--method", "oc", "--json"]),
            args(&["guide", &yaw, "--nav", "ekf", "--json"]),
        ],
    );
    check(
        "rov-oc compare --json",
        &[
            args(&["compare", &yaw, "--json"]),
            args(&["compare", &yaw, "--methods", "los,oc", "--bound", "--json"]),
        ],
    );
}

#[test]
fn solve_and_database_commands_print_the_documented_keys() {
    check(
        "rov-oc solve --json",
        &[args(&[
            "solve",
            "--from",
            "0,0,0,0",
            "--to",
            "6,0,0.3,0",
            "--json",
        ])],
    );
    check("rov-oc db info --json", &[args(&["db", "info", "--json"])]);
    check(
        "rov-oc db show --json",
        &[args(&["db", "show", "--case", "0", "--json"])],
    );
}

#[test]
fn batch_params_and_import_print_the_documented_keys() {
    check(
        "rov-oc obstacles-batch --json",
        &[args(&[
            "obstacles-batch",
            "--fields",
            "2",
            "--quiet",
            "--json",
        ])],
    );
    check(
        "rov-oc batch-missions --json",
        &[args(&[
            "batch-missions",
            "--missions",
            "3",
            "--methods",
            "los,ilos",
            "--quiet",
            "--json",
        ])],
    );
    check(
        "rov-oc batch-missions --bound --json",
        &[args(&[
            "batch-missions",
            "--missions",
            "2",
            "--seed",
            "7",
            "--methods",
            "los",
            "--bound",
            "--quiet",
            "--json",
        ])],
    );
    let map1 = scenario("fig5_20_map1.toml");
    check(
        "rov-oc bound --json",
        &[
            args(&["bound", &map1, "--time", "430", "--json"]),
            args(&["bound", &map1, "--json"]),
        ],
    );
    check("rov-oc params --json", &[args(&["params", "--json"])]);
    let plan = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/imported");
    let uuv = plan.join("uuv_inspection.yaml").display().to_string();
    let plan = plan.join("harbour_survey.plan").display().to_string();
    check(
        "rov-oc import --json",
        &[
            args(&["import", &plan, "--json"]),
            args(&["import", &uuv, "--json"]),
        ],
    );
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("m.plan").display().to_string();
    check(
        "rov-oc export --json",
        &[
            args(&["export", &map1, "--out", &out, "--json"]),
            args(&[
                "export",
                &scenario("fig5_24_current_x.toml"),
                "--out",
                &out,
                "--flown",
                "--json",
            ]),
        ],
    );
}

#[test]
fn params_json_reads_back_with_its_schema_version() {
    let dir = tempfile::tempdir().unwrap();
    let out = common::bin()
        .args(["params", "--json", "--as-printed"])
        .output()
        .unwrap();
    let file = dir.path().join("p.json");
    std::fs::write(&file, &out.stdout).unwrap();
    let p = rov_oc::vehicle::VehicleParams::from_file(&file).unwrap();
    assert_eq!(p, rov_oc::vehicle::VehicleParams::dst_r100_4_as_printed());
    let back = common::bin()
        .args(["params", "--json", "--file"])
        .arg(&file)
        .output()
        .unwrap();
    assert!(back.status.success());
    assert_eq!(back.stdout, out.stdout);
    // Another version is refused, naming the field.
    let text = String::from_utf8(out.stdout)
        .unwrap()
        .replace("\"schema_version\": 1", "\"schema_version\": 7");
    std::fs::write(&file, text).unwrap();
    let e = rov_oc::vehicle::VehicleParams::from_file(&file)
        .unwrap_err()
        .to_string();
    assert!(e.contains("field `schema_version`: 7 is not"), "{e}");
}
