//! The crate's layout (README, Layout): no folder of `src/` imports another that imports it back,
//! and inside a folder no file imports one that imports it back. Read from the sources: a
//! `crate::folder` or `super::file` path outside comments and test modules is an import.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

/// The code of a file without comments and without its `#[cfg(test)] mod tests` block.
fn code(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let text = match text.find("#[cfg(test)]\nmod tests {") {
        Some(i) => &text[..i],
        None => &text[..],
    };
    text.lines().filter(|l| !l.trim_start().starts_with("//")).collect::<Vec<_>>().join("\n")
}

/// Names `prefix` is followed by in `code` (`crate::lipsync::...` -> `lipsync`).
fn referenced(code: &str, prefix: &str) -> BTreeSet<String> {
    code.match_indices(prefix)
        .map(|(i, _)| code[i + prefix.len()..].chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect::<String>())
        .filter(|n| !n.is_empty())
        .collect()
}

/// A cycle of `graph`, if it has one.
fn cycle(graph: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        node: &str,
        graph: &BTreeMap<String, BTreeSet<String>>,
        path: &mut Vec<String>,
        done: &mut BTreeSet<String>,
    ) -> Option<Vec<String>> {
        if let Some(at) = path.iter().position(|n| n == node) {
            let mut found = path[at..].to_vec();
            found.push(node.to_string());
            return Some(found);
        }
        if done.contains(node) {
            return None;
        }
        path.push(node.to_string());
        for next in graph.get(node).into_iter().flatten() {
            if let Some(found) = visit(next, graph, path, done) {
                return Some(found);
            }
        }
        path.pop();
        done.insert(node.to_string());
        None
    }
    let mut done = BTreeSet::new();
    graph.keys().find_map(|n| visit(n, graph, &mut Vec::new(), &mut done))
}

fn rust_files(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "rs"))
        .collect();
    files.sort();
    files
}

fn folders() -> Vec<PathBuf> {
    let mut dirs: Vec<PathBuf> =
        std::fs::read_dir(src()).unwrap().map(|e| e.unwrap().path()).filter(|p| p.is_dir() && !p.ends_with("bin")).collect();
    dirs.sort();
    dirs
}

/// Unit-test files (`tests.rs`, `property_tests.rs`) may import anything.
fn is_test_file(path: &Path) -> bool {
    path.file_stem().is_some_and(|s| s == "tests" || s == "property_tests")
}

#[test]
fn no_folder_imports_one_that_imports_it_back() {
    let mut names: BTreeSet<String> = folders().iter().map(|d| d.file_name().unwrap().to_string_lossy().into_owned()).collect();
    names.insert("rng".into());
    let mut graph = BTreeMap::new();
    for name in &names {
        let dir = src().join(name);
        let files = if dir.is_dir() { rust_files(&dir) } else { vec![src().join(format!("{name}.rs"))] };
        let deps: BTreeSet<String> = files
            .iter()
            .filter(|f| !is_test_file(f))
            .flat_map(|f| referenced(&code(f), "crate::"))
            .filter(|d| d != name && names.contains(d))
            .collect();
        graph.insert(name.clone(), deps);
    }
    assert!(graph["face"].is_empty(), "face imports {:?}", graph["face"]);
    assert!(cycle(&graph).is_none(), "folders import each other: {:?}", cycle(&graph));
}

#[test]
fn no_file_imports_one_that_imports_it_back() {
    for dir in folders() {
        let files: Vec<PathBuf> = rust_files(&dir).into_iter().filter(|f| !is_test_file(f) && !f.ends_with("mod.rs")).collect();
        let stems: BTreeSet<String> = files.iter().map(|f| f.file_stem().unwrap().to_string_lossy().into_owned()).collect();
        let folder = dir.file_name().unwrap().to_string_lossy().into_owned();
        let mut graph = BTreeMap::new();
        for file in &files {
            let stem = file.file_stem().unwrap().to_string_lossy().into_owned();
            let code = code(file);
            let mut deps = referenced(&code, "super::");
            deps.extend(referenced(&code, &format!("crate::{folder}::")));
            deps.retain(|d| d != &stem && stems.contains(d));
            graph.insert(stem, deps);
        }
        assert!(cycle(&graph).is_none(), "files of src/{folder} import each other: {:?}", cycle(&graph));
    }
}
