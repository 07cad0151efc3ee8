//! The library's dependencies run one way. This test reads every file of the library (src/,
//! without the binary's `main.rs` and `cli/`), collects the `use crate::...`, `use super::...`
//! and inline `crate::`/`super::` paths of its code (comments, strings and `#[cfg(test)]`
//! modules excluded), resolves each to the file that defines the named module or item (through
//! `pub use` re-exports, which are aliases and not uses themselves), and fails on any cycle,
//! printing it:
//!
//! * between the top-level modules of src/ (`vehicle`, `guidance`, `scenario`, ...), and
//! * between the files inside one top-level module (e.g. `vehicle/params.rs` and
//!   `vehicle/dynamics.rs`).
//!
//! It also checks that the library never prints (`println!` and friends belong to the binary),
//! that no function in src/ (binary included) is longer than [`MAX_FN_LINES`] lines, that the
//! commands and the batch harnesses fly through the one entry point (`src/scenario/flight.rs`)
//! and that README.md's layout table is true.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// A module path from the crate root, e.g. `["vehicle", "params"]`.
type ModPath = Vec<String>;

/// One source file of the library.
struct File {
    /// Relative to src/, e.g. `vehicle/params.rs`.
    name: String,
    /// Its module path.
    module: ModPath,
    /// Its code: comments and string contents blanked, `#[cfg(test)]` items removed.
    code: String,
}

/// Every file of src/ (binary included), sorted: its name relative to src/ (`vehicle/params.rs`)
/// and its text.
fn src_files() -> Vec<(String, String)> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut paths = Vec::new();
    collect_rs(&src, &mut paths);
    paths.sort();
    paths
        .into_iter()
        .map(|p| {
            let name = p
                .strip_prefix(&src)
                .unwrap()
                .to_string_lossy()
                .replace('\\', "/");
            (name, std::fs::read_to_string(&p).unwrap())
        })
        .collect()
}

fn library_files() -> Vec<File> {
    src_files()
        .into_iter()
        .filter(|(name, _)| name != "main.rs" && !name.starts_with("cli/"))
        .map(|(name, text)| File {
            module: module_of(&name),
            code: without_tests(&strip_comments_and_strings(&text)),
            name,
        })
        .collect()
}

fn collect_rs(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            collect_rs(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// `vehicle/params.rs` -> `[vehicle, params]`, `vehicle/mod.rs` -> `[vehicle]`, `lib.rs` -> `[]`.
fn module_of(name: &str) -> ModPath {
    let stem = name.trim_end_matches(".rs");
    let mut parts: ModPath = stem.split('/').map(String::from).collect();
    if parts.last().is_some_and(|l| l == "mod" || l == "lib") {
        parts.pop();
    }
    parts
}

/// The text with `//` and `/* */` comments and the contents of string and char literals
/// replaced by spaces (newlines kept), so that only code is searched.
fn strip_comments_and_strings(text: &str) -> String {
    let b: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        let next = b.get(i + 1).copied();
        if c == '/' && next == Some('/') {
            while i < b.len() && b[i] != '\n' {
                i += 1;
            }
        } else if c == '/' && next == Some('*') {
            let mut depth = 0;
            while i < b.len() {
                if b[i] == '/' && b.get(i + 1) == Some(&'*') {
                    depth += 1;
                    i += 2;
                } else if b[i] == '*' && b.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    out.push(if b[i] == '\n' { '\n' } else { ' ' });
                    i += 1;
                }
            }
        } else if c == 'r' && (next == Some('"') || next == Some('#')) && !ident_before(&b, i) {
            i = skip_raw_string(&b, i, &mut out);
        } else if c == '"' {
            out.push('"');
            i += 1;
            while i < b.len() && b[i] != '"' {
                if b[i] == '\\' {
                    i += 1;
                }
                out.push(if b.get(i) == Some(&'\n') { '\n' } else { ' ' });
                i += 1;
            }
            out.push('"');
            i += 1;
        } else if c == '\'' && is_char_literal(&b, i) {
            // `'x'` or `'\x'`: blank up to the closing quote.
            let close = if b[i + 1] == '\\' { i + 3 } else { i + 2 };
            let close = (close..b.len())
                .find(|&k| b[k] == '\'')
                .unwrap_or(b.len() - 1);
            out.push_str(&" ".repeat(close + 1 - i));
            i = close + 1;
        } else {
            out.push(c);
            i += 1;
        }
    }
    out
}

fn ident_before(b: &[char], i: usize) -> bool {
    i > 0 && (b[i - 1].is_alphanumeric() || b[i - 1] == '_')
}

/// Skip `r"..."` or `r#"..."#` starting at `i`; returns the index after it.
fn skip_raw_string(b: &[char], mut i: usize, out: &mut String) -> usize {
    i += 1;
    let mut hashes = 0;
    while b.get(i) == Some(&'#') {
        hashes += 1;
        i += 1;
    }
    if b.get(i) != Some(&'"') {
        out.push('r');
        return i - hashes;
    }
    i += 1;
    while i < b.len() {
        if b[i] == '"' && (0..hashes).all(|k| b.get(i + 1 + k) == Some(&'#')) {
            out.push_str("\"\"");
            return i + 1 + hashes;
        }
        out.push(if b[i] == '\n' { '\n' } else { ' ' });
        i += 1;
    }
    i
}

/// `'a'`, `'\n'`, `'\''` (a char literal) rather than a lifetime `'a`.
fn is_char_literal(b: &[char], i: usize) -> bool {
    matches!(
        (b.get(i + 1), b.get(i + 2)),
        (Some('\\'), _) | (Some(_), Some('\''))
    )
}

/// The code without `#[cfg(test)]` items (the attribute and the braced item after it).
fn without_tests(code: &str) -> String {
    let mut out = String::new();
    let mut rest = code;
    while let Some(at) = rest.find("#[cfg(test)]") {
        out.push_str(&rest[..at]);
        let after = &rest[at..];
        let Some(open) = after.find(['{', ';']) else {
            rest = "";
            break;
        };
        if after.as_bytes()[open] == b';' {
            rest = &after[open + 1..];
            continue;
        }
        let mut depth = 0usize;
        let mut end = after.len();
        for (k, ch) in after[open..].char_indices() {
            match ch {
                '{' => depth += 1,
                '}' => {
                    depth -= 1;
                    if depth == 0 {
                        end = open + k + 1;
                        break;
                    }
                }
                _ => {}
            }
        }
        rest = &after[end..];
    }
    out.push_str(rest);
    out
}

/// A path named in a file.
struct Named {
    /// The module it is named in (the file's, or an inline module's inside it).
    at: ModPath,
    /// The path as written, e.g. `[super, Guidance]`.
    path: Vec<String>,
    /// Named by a `pub use` (a re-export).
    public: bool,
}

/// The paths a file names, each relative to the module it appears in: `use` trees expanded
/// (`use crate::a::{b, c::d}` gives `crate::a::b` and `crate::a::c::d`) and inline paths that
/// start with `crate::` or `super::`. Inline `mod name { ... }` blocks are tracked so that a
/// `super::` inside one means that block's parent.
fn named_paths(f: &File) -> Vec<Named> {
    let mut out = Vec::new();
    let code = &f.code;
    let bytes = code.as_bytes();
    let mut stack: Vec<(String, usize)> = Vec::new();
    let mut depth = 0usize;
    let mut i = 0;
    while i < bytes.len() {
        let rest = &code[i..];
        let at_word = i == 0 || !is_ident(bytes[i - 1] as char);
        if bytes[i] == b'{' {
            depth += 1;
        } else if bytes[i] == b'}' {
            depth = depth.saturating_sub(1);
            if stack.last().is_some_and(|(_, d)| *d == depth) {
                stack.pop();
            }
        } else if at_word && rest.starts_with("mod ") {
            let name: String = rest[4..]
                .trim_start()
                .chars()
                .take_while(|c| is_ident(*c))
                .collect();
            let after = rest[4..].trim_start()[name.len()..].trim_start();
            if after.starts_with('{') {
                stack.push((name, depth));
            }
        } else if at_word && rest.starts_with("use ") {
            let end = rest.find(';').unwrap_or(rest.len());
            let public =
                code[..i].trim_end().ends_with("pub") || code[..i].trim_end().ends_with(')');
            let mut module = f.module.clone();
            module.extend(stack.iter().map(|(n, _)| n.clone()));
            for p in expand_use(&rest[4..end]) {
                out.push(Named {
                    at: module.clone(),
                    path: p,
                    public,
                });
            }
            i += end;
            continue;
        } else if at_word && (rest.starts_with("crate::") || rest.starts_with("super::")) {
            let p: String = rest
                .chars()
                .take_while(|c| is_ident(*c) || *c == ':')
                .collect();
            let mut module = f.module.clone();
            module.extend(stack.iter().map(|(n, _)| n.clone()));
            out.push(Named {
                at: module,
                path: split_path(&p),
                public: false,
            });
            i += p.len();
            continue;
        }
        i += 1;
    }
    out
}

fn is_ident(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

fn split_path(p: &str) -> Vec<String> {
    p.split("::")
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
        .collect()
}

/// Expand a `use` tree into full paths (`as` renames dropped, `self` folded into its parent).
fn expand_use(tree: &str) -> Vec<Vec<String>> {
    let tree: String = tree.split_whitespace().collect::<Vec<_>>().join(" ");
    let mut out = Vec::new();
    expand_into(&[], tree.trim(), &mut out);
    out
}

fn expand_into(prefix: &[String], tree: &str, out: &mut Vec<Vec<String>>) {
    let tree = tree.trim().trim_start_matches("::");
    if let Some(open) = tree.find('{') {
        let mut base = prefix.to_vec();
        base.extend(split_path(tree[..open].trim_end_matches(':')));
        let inner = &tree[open + 1..tree.rfind('}').unwrap_or(tree.len())];
        for part in split_top_level(inner) {
            expand_into(&base, part, out);
        }
    } else if !tree.is_empty() {
        let name = tree.split(" as ").next().unwrap_or(tree);
        let mut p = prefix.to_vec();
        for seg in split_path(name) {
            if seg != "self" {
                p.push(seg);
            }
        }
        out.push(p);
    }
}

fn split_top_level(s: &str) -> Vec<&str> {
    let mut parts = Vec::new();
    let (mut depth, mut start) = (0, 0);
    for (i, c) in s.char_indices() {
        match c {
            '{' => depth += 1,
            '}' => depth -= 1,
            ',' if depth == 0 => {
                parts.push(&s[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    parts.push(&s[start..]);
    parts.into_iter().filter(|p| !p.trim().is_empty()).collect()
}

/// A path named in module `at` as an absolute module path, or `None` if it is not a path into
/// this crate (an external crate, `std`, a local name).
fn absolute(at: &ModPath, p: &[String], modules: &BTreeSet<ModPath>) -> Option<Vec<String>> {
    let mut cur = at.clone();
    let mut segs = p;
    match segs.first().map(String::as_str) {
        Some("crate") => {
            cur.clear();
            segs = &segs[1..];
        }
        Some("super") | Some("self") => {
            while let Some(s) = segs.first().map(String::as_str) {
                match s {
                    "super" => {
                        cur.pop();
                    }
                    "self" => {}
                    _ => break,
                }
                segs = &segs[1..];
            }
        }
        Some(first) => {
            // `use name::...` of a child module declared in this one.
            let mut child = at.clone();
            child.push(first.to_string());
            if !modules.contains(&child) {
                return None;
            }
        }
        None => return None,
    }
    cur.extend(segs.iter().cloned());
    Some(cur)
}

/// The graph of files: `edges[a]` holds the files that file `a` names.
fn file_graph(files: &[File]) -> BTreeMap<String, BTreeSet<String>> {
    let file_of: BTreeMap<ModPath, String> = files
        .iter()
        .map(|f| (f.module.clone(), f.name.clone()))
        .collect();
    let modules: BTreeSet<ModPath> = file_of.keys().cloned().collect();
    let named: Vec<(String, Vec<Named>)> = files
        .iter()
        .map(|f| (f.name.clone(), named_paths(f)))
        .collect();
    // Re-exports: `pub use x::Item` in module m makes `m::Item` mean what `x::Item` means.
    let mut reexport: BTreeMap<Vec<String>, Vec<String>> = BTreeMap::new();
    for (_, paths) in &named {
        for n in paths.iter().filter(|n| n.public) {
            if let Some(abs) = absolute(&n.at, &n.path, &modules) {
                let mut alias = n.at.clone();
                alias.push(abs.last().cloned().unwrap_or_default());
                if alias != abs {
                    reexport.insert(alias, abs);
                }
            }
        }
    }
    let resolve = |abs: &[String]| -> Option<String> {
        let mut path = abs.to_vec();
        for _ in 0..8 {
            match reexport.get(&path) {
                Some(target) => path = target.clone(),
                None => break,
            }
        }
        (0..=path.len())
            .rev()
            .find_map(|n| file_of.get(&path[..n]).cloned())
    };
    let mut edges: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (name, paths) in &named {
        let entry = edges.entry(name.clone()).or_default();
        // A re-export is an alias, not a use: it counts for the files that name it.
        for n in paths.iter().filter(|n| !n.public) {
            if let Some(target) = absolute(&n.at, &n.path, &modules).and_then(|abs| resolve(&abs)) {
                if &target != name {
                    entry.insert(target);
                }
            }
        }
    }
    edges
}

/// A cycle of `edges` as the list of its nodes (first repeated at the end), if there is one.
fn find_cycle(edges: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    #[derive(Clone, Copy, PartialEq)]
    enum Mark {
        New,
        Open,
        Done,
    }
    fn visit(
        n: &str,
        edges: &BTreeMap<String, BTreeSet<String>>,
        mark: &mut BTreeMap<String, Mark>,
        stack: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        mark.insert(n.to_string(), Mark::Open);
        stack.push(n.to_string());
        for m in edges.get(n).into_iter().flatten() {
            match mark.get(m).copied().unwrap_or(Mark::New) {
                Mark::Open => {
                    let from = stack.iter().position(|s| s == m).unwrap();
                    let mut cycle = stack[from..].to_vec();
                    cycle.push(m.clone());
                    return Some(cycle);
                }
                Mark::New => {
                    if let Some(c) = visit(m, edges, mark, stack) {
                        return Some(c);
                    }
                }
                Mark::Done => {}
            }
        }
        stack.pop();
        mark.insert(n.to_string(), Mark::Done);
        None
    }
    let mut mark = BTreeMap::new();
    for n in edges.keys() {
        if mark.get(n).copied().unwrap_or(Mark::New) == Mark::New {
            if let Some(c) = visit(n, edges, &mut mark, &mut Vec::new()) {
                return Some(c);
            }
        }
    }
    None
}

/// The top-level module of a file (`vehicle/params.rs` -> `vehicle`, `atomic.rs` -> `atomic`).
fn top(file: &str) -> String {
    file.split('/')
        .next()
        .unwrap()
        .trim_end_matches(".rs")
        .to_string()
}

fn top_level_graph(
    files: &BTreeMap<String, BTreeSet<String>>,
) -> BTreeMap<String, BTreeSet<String>> {
    let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (a, targets) in files {
        if a == "lib.rs" {
            continue;
        }
        let entry = g.entry(top(a)).or_default();
        for b in targets {
            if top(b) != top(a) && b != "lib.rs" {
                entry.insert(top(b));
            }
        }
    }
    g
}

fn show(cycle: &[String]) -> String {
    cycle.join(" -> ")
}

#[test]
fn no_cycle_between_the_top_level_modules() {
    let g = top_level_graph(&file_graph(&library_files()));
    // The graph is not empty: the parser finds the layers.
    assert!(
        g["guidance"].contains("control") && g["scenario"].contains("guidance"),
        "{g:?}"
    );
    if let Some(c) = find_cycle(&g) {
        panic!(
            "import cycle between modules of src/: {}\ngraph: {g:#?}",
            show(&c)
        );
    }
}

#[test]
fn no_cycle_between_the_files_of_a_module() {
    let files = file_graph(&library_files());
    assert!(
        files["vehicle/dynamics.rs"].contains("vehicle/params.rs"),
        "{files:?}"
    );
    let mut within: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (a, targets) in &files {
        let entry = within.entry(a.clone()).or_default();
        entry.extend(targets.iter().filter(|b| top(b) == top(a)).cloned());
    }
    if let Some(c) = find_cycle(&within) {
        panic!("import cycle between files: {}", show(&c));
    }
}

#[test]
fn the_cycle_finder_finds_a_cycle_and_the_parser_reads_use_trees() {
    let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (a, b) in [("a", "b"), ("b", "c"), ("c", "a"), ("c", "d")] {
        g.entry(a.into()).or_default().insert(b.into());
    }
    assert_eq!(show(&find_cycle(&g).unwrap()), "a -> b -> c -> a");
    g.get_mut("c").unwrap().remove("a");
    assert_eq!(find_cycle(&g), None);
    let paths = expand_use("crate::a::{b, c::{self, D as E}}");
    assert_eq!(
        paths,
        vec![
            vec!["crate", "a", "b"],
            vec!["crate", "a", "c"],
            vec!["crate", "a", "c", "D"],
        ]
        .into_iter()
        .map(|p| p.into_iter().map(String::from).collect::<Vec<_>>())
        .collect::<Vec<_>>()
    );
    let code = strip_comments_and_strings("let x = \"crate::y\"; // crate::z\nuse crate::w;");
    assert!(!code.contains("crate::y") && !code.contains("crate::z") && code.contains("crate::w"));
    assert!(!without_tests("a\n#[cfg(test)]\nmod tests { use crate::q; }\nb").contains("crate::q"));
}

#[test]
fn the_library_never_prints() {
    for f in library_files() {
        for mac in ["println!", "eprintln!", "print!", "eprint!", "dbg!"] {
            let hit = f
                .code
                .match_indices(mac)
                .any(|(i, _)| i == 0 || !is_ident(f.code[..i].chars().next_back().unwrap_or(' ')));
            assert!(
                !hit,
                "{}: `{mac}` in library code (report through a callback or return values)",
                f.name
            );
        }
    }
}

/// Every file of src/ (binary included) by its name relative to src/, as code: comments and
/// strings blanked, `#[cfg(test)]` items removed.
fn all_code() -> Vec<(String, String)> {
    src_files()
        .into_iter()
        .map(|(name, text)| (name, without_tests(&strip_comments_and_strings(&text))))
        .collect()
}

/// The file of the one entry point that flies a scenario with a named method.
const ENTRY_POINT: &str = "scenario/flight.rs";

/// What builds or flies a guidance law by hand: only the guidance layer, the scenario's setup
/// layer and the entry point do, never a command or a batch harness.
const FLYING_BY_HAND: [&str; 12] = [
    "PathGuidance::new(",
    "LosGuidance::new(",
    "OcGuidance::new(",
    "Avoid::new(",
    ".path_guidance(",
    ".los_guidance(",
    ".oc_guidance(",
    "run_mission(",
    "run_mission_in(",
    "run_scenario(",
    "run_scenario_with(",
    "fly_guidance(",
];

/// The database is indexed for flying in one place, the entry point, with the vehicle check
/// (docs/decisions.md, D30): `Lookup::new` (no check) is used by nothing but
/// `Lookup::for_vehicle`, and that by nothing but the entry point. The commands and the batch
/// harnesses build no guidance and run no mission themselves, and every one of them that flies
/// names the entry point's settings.
#[test]
fn the_commands_and_the_batches_fly_through_the_one_entry_point() {
    let code = all_code();
    let mut wrong = Vec::new();
    for (name, text) in &code {
        if text.contains("Lookup::new(") && name != "db/lookup.rs" {
            wrong.push(format!(
                "src/{name}: `Lookup::new` (fly through {ENTRY_POINT})"
            ));
        }
        if text.contains("Lookup::for_vehicle(") && name != ENTRY_POINT && name != "db/lookup.rs" {
            wrong.push(format!(
                "src/{name}: `Lookup::for_vehicle` outside {ENTRY_POINT}"
            ));
        }
        if name.starts_with("cli/") || name.starts_with("batch/") {
            for by_hand in FLYING_BY_HAND.iter().filter(|f| text.contains(**f)) {
                wrong.push(format!(
                    "src/{name}: `{by_hand}` (fly through {ENTRY_POINT})"
                ));
            }
        }
    }
    let fliers = [
        "cli/guide.rs",
        "cli/compare.rs",
        "cli/bound.rs",
        "batch/missions.rs",
        "batch/obstacles.rs",
    ];
    for f in fliers {
        let text = &code.iter().find(|(n, _)| n == f).expect(f).1;
        if !text.contains("FlySettings") {
            wrong.push(format!(
                "src/{f}: flies without the entry point's FlySettings"
            ));
        }
    }
    let entry = &code.iter().find(|(n, _)| n == ENTRY_POINT).unwrap().1;
    assert!(
        entry.contains("Lookup::for_vehicle("),
        "the vehicle check left {ENTRY_POINT}"
    );
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

/// The longest function body allowed in src/ (lines from `fn` to its closing brace).
const MAX_FN_LINES: usize = 80;

/// `(file, function, first line, lines)` of every function with a body in src/.
fn function_lengths() -> Vec<(String, String, usize, usize)> {
    let mut out = Vec::new();
    for (name, text) in src_files() {
        let code = strip_comments_and_strings(&text);
        for (at, _) in code.match_indices("fn ") {
            if at > 0 && is_ident(code[..at].chars().next_back().unwrap()) {
                continue;
            }
            let fn_name: String = code[at + 3..]
                .chars()
                .take_while(|c| is_ident(*c))
                .collect();
            let rest = &code[at..];
            // A body opens before any `;` (a declaration without a body has none).
            let Some(open) = rest
                .find(['{', ';'])
                .filter(|&k| rest.as_bytes()[k] == b'{')
            else {
                continue;
            };
            let mut depth = 0usize;
            let close = rest[open..].char_indices().find_map(|(k, c)| {
                match c {
                    '{' => depth += 1,
                    '}' => {
                        depth -= 1;
                        if depth == 0 {
                            return Some(open + k);
                        }
                    }
                    _ => {}
                }
                None
            });
            let Some(close) = close else { continue };
            let first = code[..at].matches('\n').count() + 1;
            let lines = rest[..close].matches('\n').count() + 1;
            out.push((name.clone(), fn_name, first, lines));
        }
    }
    out
}

#[test]
fn no_function_is_longer_than_80_lines() {
    let all = function_lengths();
    assert!(all.len() > 500, "found only {} functions", all.len());
    let long: Vec<String> = all
        .iter()
        .filter(|(_, _, _, lines)| *lines > MAX_FN_LINES)
        .map(|(file, name, first, lines)| format!("src/{file}:{first}: fn {name}: {lines} lines"))
        .collect();
    assert!(
        long.is_empty(),
        "functions over {MAX_FN_LINES} lines (split them into named steps):\n{}",
        long.join("\n")
    );
}

/// The paths that README.md's layout table names: every backticked path in the first column
/// of the rows under `## Layout` (`src/ocp/`, `src/main.rs`, ...).
fn readme_layout_paths(readme: &str) -> Vec<String> {
    let Some(start) = readme.find("\n## Layout") else {
        return Vec::new();
    };
    let section = &readme[start + 1..];
    let end = section[3..].find("\n## ").map_or(section.len(), |k| k + 3);
    let mut out = Vec::new();
    for row in section[..end].lines().filter(|l| l.starts_with("| `")) {
        let first = row.split('|').nth(1).unwrap_or("");
        out.extend(first.split('`').skip(1).step_by(2).map(String::from));
    }
    out
}

#[test]
fn every_path_in_the_readme_layout_exists() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let paths = readme_layout_paths(&readme);
    assert!(
        paths.len() >= 10 && paths.iter().any(|p| p == "src/ocp/"),
        "the layout table was not found or is nearly empty: {paths:?}"
    );
    let missing: Vec<&String> = paths
        .iter()
        .filter(|p| {
            let path = root.join(p.trim_end_matches('/'));
            if p.ends_with('/') {
                !path.is_dir()
            } else {
                !path.exists()
            }
        })
        .collect();
    assert!(
        missing.is_empty(),
        "README.md's layout table names paths that do not exist: {missing:?}"
    );
    // A folder of src/ that the table does not name is missing from the layout.
    let unnamed: Vec<String> = std::fs::read_dir(root.join("src"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_dir())
        .map(|p| format!("src/{}/", p.file_name().unwrap().to_string_lossy()))
        .filter(|p| !paths.contains(p))
        .collect();
    assert!(
        unnamed.is_empty(),
        "folders of src/ that README.md's layout table does not name: {unnamed:?}"
    );
}

#[test]
fn the_layout_reader_finds_the_first_column_only() {
    let text = "# x\n## Layout\n\n| path | what |\n|---|---|\n| `src/a/`, `b.rs` | about `c/` |\n\n## Next\n| `d/` | e |\n";
    assert_eq!(readme_layout_paths(text), vec!["src/a/", "b.rs"]);
}
