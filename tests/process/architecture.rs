//! The import graph, read from the source: the layers import one way (core ← store ← planning ←
//! runtime ← service, and the command line on top), the service reaches the store only through the planner,
//! no two modules import each other round a cycle, and no core module imports a service, store or
//! planning module.
//!
//! Read with a pattern over the `crate::a::b`, `super::b` and (in the binary) `tolplan::a::b` paths
//! of the code, comments and `#[cfg(test)]` modules left out (a test may fly what it checks).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The layers outside the numerical core.
const OUTER: [&str; 4] = ["store", "planning", "runtime", "service"];

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The module path of a file under `src/` (`src/flight/fly.rs` → [flight, fly]; the binary's files
/// are under `cli`).
fn module_of(src: &Path, file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(src).unwrap();
    let mut parts: Vec<String> = rel.iter().map(|p| p.to_string_lossy().trim_end_matches(".rs").to_string()).collect();
    if parts.last().is_some_and(|p| p == "mod") {
        parts.pop();
    }
    match parts.first().map(String::as_str) {
        Some("main") => vec!["cli".into()],
        Some("lib") => vec![],
        _ => parts,
    }
}

/// The code of a file: without comments, and without its `#[cfg(test)]` module (at the end of a
/// file, by this project's habit).
fn code(text: &str) -> String {
    let text = text.split("#[cfg(test)]").next().unwrap_or_default();
    text.lines().map(|l| l.split("//").next().unwrap_or_default()).collect::<Vec<_>>().join("\n")
}

/// Every module path `file` names: `crate::x::y`, `tolplan::x::y`, `super::y` (resolved against its
/// own module), and each member of a group (`use super::{a, b::C}` names `a` and `b`; `crate::{x::y,
/// z}` names `x::y` and `z`).
fn references(module: &[String], text: &str) -> BTreeSet<Vec<String>> {
    let mut out = BTreeSet::new();
    for (prefix, base) in [("crate::", vec![]), ("tolplan::", vec![]), ("super::", module[..module.len().saturating_sub(1)].to_vec())] {
        for piece in text.split(prefix).skip(1) {
            paths_of(base.clone(), piece, 2, &mut out);
        }
    }
    out
}

/// The module paths (at most `depth` more names below `base`) that `rest`, the text after a path
/// prefix, names: one path, or each member of a `{…}` group, nested groups included.
fn paths_of(mut path: Vec<String>, mut rest: &str, depth: usize, out: &mut BTreeSet<Vec<String>>) {
    let ident = |s: &str| s.chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect::<String>();
    for level in 0..depth {
        let trimmed = rest.trim_start();
        if let Some(group) = trimmed.strip_prefix('{') {
            for member in group_members(group) {
                paths_of(path.clone(), member, depth - level, out);
            }
            return;
        }
        let name = ident(trimmed);
        if name.is_empty() || name == "self" || name.chars().next().is_some_and(|c| c.is_ascii_uppercase()) {
            break;
        }
        path.push(name.clone());
        match trimmed[name.len()..].strip_prefix("::") {
            Some(r) => rest = r,
            None => break,
        }
    }
    if !path.is_empty() {
        out.insert(path);
    }
}

/// The top-level members of a group, from just after its `{` to its matching `}`.
fn group_members(group: &str) -> Vec<&str> {
    let (mut members, mut depth, mut start) = (Vec::new(), 0usize, 0);
    for (i, c) in group.char_indices() {
        match c {
            '{' => depth += 1,
            '}' if depth == 0 => {
                members.push(&group[start..i]);
                break;
            }
            '}' => depth -= 1,
            ',' if depth == 0 => {
                members.push(&group[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    members.into_iter().filter(|m| !m.trim().is_empty()).collect()
}

/// The edges between the nodes of one level: `depth` 1 for top-level modules, 2 for their children
/// (edges between siblings only: a child always sees its parent).
fn graph(depth: usize) -> BTreeMap<String, BTreeSet<String>> {
    let src = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let mut edges: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for file in files {
        let module = module_of(&src, &file);
        if module.len() < depth {
            continue;
        }
        let from = module[..depth].join("::");
        let text = code(&std::fs::read_to_string(&file).unwrap());
        for r in references(&module, &text) {
            if r.len() < depth || r[..depth - 1] != module[..depth - 1] {
                continue;
            }
            let to = r[..depth].join("::");
            if to != from {
                edges.entry(from.clone()).or_default().insert(to);
            }
        }
    }
    edges
}

/// A cycle in `edges`, if there is one (depth-first search).
fn cycle(edges: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        n: &str,
        edges: &BTreeMap<String, BTreeSet<String>>,
        path: &mut Vec<String>,
        done: &mut BTreeSet<String>,
    ) -> Option<Vec<String>> {
        if let Some(at) = path.iter().position(|p| p == n) {
            let mut c = path[at..].to_vec();
            c.push(n.to_string());
            return Some(c);
        }
        if done.contains(n) {
            return None;
        }
        path.push(n.to_string());
        for m in edges.get(n).into_iter().flatten() {
            if let Some(c) = visit(m, edges, path, done) {
                return Some(c);
            }
        }
        path.pop();
        done.insert(n.to_string());
        None
    }
    let mut done = BTreeSet::new();
    edges.keys().find_map(|n| visit(n, edges, &mut Vec::new(), &mut done))
}

#[test]
fn top_level_modules_import_one_way() {
    let edges = graph(1);
    assert!(edges.contains_key("service") && edges.contains_key("planning"), "{edges:?}");
    assert_eq!(cycle(&edges), None, "{edges:#?}");
    for (from, tos) in &edges {
        if OUTER.contains(&from.as_str()) || from == "cli" {
            continue;
        }
        for to in tos {
            assert!(!OUTER.contains(&to.as_str()) && to != "cli", "the core module {from} imports {to}");
        }
    }
    // The layers among themselves: the store sees only the core, the planner neither the loops
    // that drive it nor the service, the runtime not the service.
    let of = |m: &str| edges.get(m).cloned().unwrap_or_default();
    assert!(edges.contains_key("runtime"), "{edges:?}");
    assert!(!of("store").iter().any(|t| t == "planning" || t == "runtime" || t == "service"), "{:?}", of("store"));
    assert!(!of("planning").iter().any(|t| t == "runtime" || t == "service"), "{:?}", of("planning"));
    assert!(!of("runtime").contains("service"), "{:?}", of("runtime"));
    assert!(!of("service").contains("store"), "the service reaches the store only through the planner: {:?}", of("service"));
}

#[test]
fn sibling_modules_have_no_cycles() {
    for depth in [2, 3] {
        let edges = graph(depth);
        assert_eq!(cycle(&edges), None, "depth {depth}: {edges:#?}");
    }
    // The handlers are one file per resource, and they reach the store only through the planner.
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("src/service/handlers");
    let mut files = Vec::new();
    rust_files(&dir, &mut files);
    assert!(files.len() >= 6, "{files:?}");
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        assert!(!text.contains("store()") && !text.contains("Store"), "{} reads the store itself", f.display());
    }
}

#[test]
fn the_checker_finds_a_cycle() {
    let mut edges = BTreeMap::new();
    edges.insert("a".to_string(), BTreeSet::from(["b".to_string()]));
    edges.insert("b".to_string(), BTreeSet::from(["a".to_string()]));
    assert_eq!(cycle(&edges), Some(vec!["a".into(), "b".into(), "a".into()]));
    let refs = references(&["flight".into(), "fly".into()], "use crate::rocket::Rocket; use super::model::G6dof;");
    assert!(refs.contains(&vec!["rocket".to_string()]) && refs.contains(&vec!["flight".to_string(), "model".to_string()]), "{refs:?}");
}

/// The repository stands alone: no source, document, page or script names a file outside it
/// (the design notes and the rocket data it was started from are restated under `docs/`).
#[test]
fn nothing_points_outside_the_repository() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let mut files = vec![root.join("README.md"), root.join("openapi.yaml"), root.join("Cargo.toml"), root.join(".ci/run")];
    fn walk(dir: &std::path::Path, out: &mut Vec<PathBuf>) {
        for entry in std::fs::read_dir(dir).unwrap().flatten() {
            let path = entry.path();
            if path.is_dir() {
                walk(&path, out);
            } else if path
                .extension()
                .is_some_and(|e| ["rs", "md", "js", "html", "css", "yaml", "sql", "toml"].contains(&e.to_str().unwrap()))
            {
                out.push(path);
            }
        }
    }
    for dir in ["src", "docs", "static", "tests", "benches", "migrations"] {
        walk(&root.join(dir), &mut files);
    }
    // Built from parts, so that this list is not itself a path to somewhere else.
    let (parent, shared) = ("..", "shared");
    let outside = [format!("{parent}/{shared}"), format!("{shared}/paper"), format!("{shared}/docs"), format!("/{}/", "work")];
    let mut found = Vec::new();
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap_or_default();
        for (n, line) in text.lines().enumerate() {
            if outside.iter().any(|o| line.contains(o.as_str())) {
                found.push(format!("{}:{}: {line}", f.strip_prefix(&root).unwrap().display(), n + 1));
            }
        }
    }
    assert!(found.is_empty(), "files point outside the repository:\n{}", found.join("\n"));
    for cited in ["docs/rocket-data.md", "docs/design.md"] {
        assert!(root.join(cited).is_file(), "{cited} is cited and must be here");
    }
}

/// The reader sees grouped imports: each member of `use super::{a, b::C}` and of a nested group is
/// a path, as a plain `super::a` is.
#[test]
fn grouped_imports_are_read() {
    let module: Vec<String> = ["planning", "goals"].iter().map(|s| s.to_string()).collect();
    let text =
        "use super::{records, requests::Body};\nuse crate::{dispersion::{linear, stats::Dispersion}, store};\nuse crate::flight::Aim;";
    let got = references(&module, text);
    let want: BTreeSet<Vec<String>> = [
        ["planning", "records"].as_slice(),
        &["planning", "requests"],
        &["dispersion", "linear"],
        &["dispersion", "stats"],
        &["store"],
        &["flight"],
    ]
    .iter()
    .map(|p| p.iter().map(|s| s.to_string()).collect())
    .collect();
    assert_eq!(got, want);
}
