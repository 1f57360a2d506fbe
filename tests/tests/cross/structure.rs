//! The code's structure: no file of a crate uses, directly or through others, a file that uses
//! it back (a file-level import cycle), so that each file can be read after the files it uses.
//!
//! A file's module path comes from its place under `src/` (`a/mod.rs` is `a`, `lib.rs` the
//! root); its uses are the `crate::`, `super::` and `self::` paths in its code (tests left out),
//! each resolved to the deepest module file it names, through the crate root's re-exports of
//! modules (`pub use common::{ppo, gae}` makes `crate::ppo` the file `common/ppo.rs`).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

type ModPath = Vec<String>;

/// The repository's `crates/` folder.
fn crates_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../crates")
}

/// Every `.rs` file under `dir`.
fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let p = entry.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// The module path of the file `f` under `src`.
fn module_of(src: &Path, f: &Path) -> ModPath {
    let rel = f.strip_prefix(src).unwrap().with_extension("");
    let mut parts: ModPath = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    if matches!(
        parts.last().map(String::as_str),
        Some("mod" | "lib" | "main")
    ) {
        parts.pop();
    }
    parts
}

/// The code of a file without comments and without its `#[cfg(test)]` module.
fn code_of(text: &str) -> String {
    let text = text.split("#[cfg(test)]\nmod tests").next().unwrap_or(text);
    text.lines()
        .map(|l| l.split("//").next().unwrap_or(""))
        .collect::<Vec<_>>()
        .join("\n")
}

fn is_ident(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// The paths in `code` that start with `crate`, `super` or `self`, as written (with a use
/// group's items expanded one level: `crate::a::{b, c}` gives `crate::a::b` and `crate::a::c`).
fn paths_in(code: &str) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    let bytes: Vec<char> = code.chars().collect();
    let mut i = 0;
    while i < bytes.len() {
        let starts_word = i == 0 || !is_ident(bytes[i - 1]);
        let rest: String = bytes[i..bytes.len().min(i + 8)].iter().collect();
        let root = ["crate::", "super::", "self::"]
            .into_iter()
            .find(|r| rest.starts_with(r));
        let Some(root) = root.filter(|_| starts_word) else {
            i += 1;
            continue;
        };
        let mut path = vec![root.trim_end_matches(':').to_string()];
        let mut j = i + root.len();
        loop {
            let start = j;
            while j < bytes.len() && is_ident(bytes[j]) {
                j += 1;
            }
            if j > start {
                path.push(bytes[start..j].iter().collect());
            }
            if bytes.get(j) == Some(&':') && bytes.get(j + 1) == Some(&':') {
                j += 2;
                if bytes.get(j) == Some(&'{') {
                    let end = (j..bytes.len()).find(|&k| bytes[k] == '}').unwrap_or(j);
                    let group: String = bytes[j + 1..end].iter().collect();
                    for item in group.split(',') {
                        let item = item.split(" as ").next().unwrap_or("").trim();
                        let first = item.split("::").next().unwrap_or("").trim();
                        if !first.is_empty() && first != "self" {
                            let mut p = path.clone();
                            p.push(first.trim_matches(|c| c == '{' || c == '}').to_string());
                            out.push(p);
                        }
                    }
                    j = end;
                    break;
                }
                continue;
            }
            break;
        }
        out.push(path);
        i = j.max(i + 1);
    }
    out
}

/// The module aliases that the crate root re-exports: `pub use a::{b, c};` and `pub use a::b;`
/// where `a::b` is a module file.
fn root_aliases(lib: &str, files: &BTreeSet<ModPath>) -> BTreeMap<String, ModPath> {
    let mut aliases = BTreeMap::new();
    for stmt in code_of(lib).split(';') {
        let Some(rest) = stmt.trim().strip_prefix("pub use ") else {
            continue;
        };
        let Some((parent, items)) = rest.split_once("::") else {
            continue;
        };
        for item in items.trim_matches(|c| c == '{' || c == '}').split(',') {
            let item = item.trim();
            let target = vec![parent.trim().to_string(), item.to_string()];
            if files.contains(&target) {
                aliases.insert(item.to_string(), target);
            }
        }
    }
    aliases
}

/// Every crate's file graph: for each file, the files it uses.
fn file_graph() -> BTreeMap<(String, ModPath), BTreeSet<(String, ModPath)>> {
    let mut graph = BTreeMap::new();
    for entry in std::fs::read_dir(crates_dir()).unwrap() {
        let src = entry.unwrap().path().join("src");
        if !src.is_dir() {
            continue;
        }
        let krate = src.parent().unwrap().file_name().unwrap();
        let krate = krate.to_string_lossy().into_owned();
        let mut paths = Vec::new();
        rust_files(&src, &mut paths);
        let files: BTreeMap<ModPath, PathBuf> = paths
            .iter()
            .map(|f| (module_of(&src, f), f.clone()))
            .collect();
        let known: BTreeSet<ModPath> = files.keys().cloned().collect();
        let lib = std::fs::read_to_string(src.join("lib.rs")).unwrap_or_default();
        let aliases = root_aliases(&lib, &known);
        for (module, file) in &files {
            let code = code_of(&std::fs::read_to_string(file).unwrap());
            let mut uses = BTreeSet::new();
            for path in paths_in(&code) {
                let mut full: ModPath = match path[0].as_str() {
                    "crate" => Vec::new(),
                    "super" => module[..module.len().saturating_sub(1)].to_vec(),
                    _ => module.clone(),
                };
                full.extend(path[1..].iter().cloned());
                if let Some(target) = full.first().and_then(|f| aliases.get(f)) {
                    let mut t = target.clone();
                    t.extend(full[1..].iter().cloned());
                    full = t;
                }
                let target = (0..=full.len())
                    .rev()
                    .map(|k| full[..k].to_vec())
                    .find(|p| known.contains(p));
                if let Some(t) = target.filter(|t| t != module) {
                    uses.insert((krate.clone(), t));
                }
            }
            graph.insert((krate.clone(), module.clone()), uses);
        }
    }
    graph
}

/// A cycle through `start` in `graph`, if there is one (depth-first search).
fn cycle_through<N: Ord + Clone>(graph: &BTreeMap<N, BTreeSet<N>>, start: &N) -> Option<Vec<N>> {
    let mut stack = vec![(start.clone(), vec![start.clone()])];
    let mut seen = BTreeSet::new();
    while let Some((node, path)) = stack.pop() {
        for next in graph.get(&node).into_iter().flatten() {
            if next == start {
                return Some(path);
            }
            if seen.insert(next.clone()) {
                let mut p = path.clone();
                p.push(next.clone());
                stack.push((next.clone(), p));
            }
        }
    }
    None
}

#[test]
fn no_file_uses_a_file_that_uses_it_back() {
    let graph = file_graph();
    assert!(graph.len() > 50, "found only {} files", graph.len());
    let name = |(k, m): &(String, ModPath)| {
        format!(
            "{k}/{}",
            if m.is_empty() {
                "lib".into()
            } else {
                m.join("/")
            }
        )
    };
    let cycles: Vec<String> = graph
        .keys()
        .filter_map(|n| cycle_through(&graph, n))
        .map(|c| c.iter().map(name).collect::<Vec<_>>().join(" -> "))
        .collect();
    assert!(
        cycles.is_empty(),
        "file-level import cycles:\n{}",
        cycles.join("\n")
    );
}

#[test]
fn the_checker_sees_a_cycle() {
    let code = "use crate::a::{b, c::D};\nfn f() { super::x::Y::new(); }";
    let paths = paths_in(&code_of(code));
    assert!(paths.contains(&vec!["crate".into(), "a".into(), "b".into()]));
    assert!(paths.contains(&vec!["crate".into(), "a".into(), "c".into()]));
    assert!(paths.contains(&vec!["super".into(), "x".into(), "Y".into(), "new".into()]));
    let mut g: BTreeMap<u8, BTreeSet<u8>> = BTreeMap::new();
    g.insert(1, [2].into());
    g.insert(2, [3].into());
    g.insert(3, [1].into());
    assert_eq!(cycle_through(&g, &1), Some(vec![1, 2, 3]));
    g.insert(3, BTreeSet::new());
    assert_eq!(cycle_through(&g, &1), None);
}
