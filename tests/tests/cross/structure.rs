//! The code's structure: no file of a crate uses, directly or through others, a file that uses
//! it back (a file-level import cycle), and no folder does either (a folder-level cycle: a file
//! anywhere under one folder uses a file under a sibling folder or file, which uses back), so
//! that each file, and each folder, can be read after the ones it uses.
//!
//! A file's module path comes from its place under `src/` (`a/mod.rs` is `a`, `lib.rs` the
//! root); its uses are the `crate::`, `super::` and `self::` paths in its code (tests left out),
//! each resolved to the deepest module file it names, through the crate root's re-exports of
//! modules (`pub use common::{buffer, gae}` makes `crate::gae` the file `common/gae.rs`).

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

/// The modules declared only for tests (`#[cfg(test)]` before `mod name;`): their files are test
/// code, left out like the `tests` modules.
fn test_only_modules(files: &BTreeMap<ModPath, PathBuf>) -> BTreeSet<ModPath> {
    let mut out = BTreeSet::new();
    for (module, file) in files {
        let text = std::fs::read_to_string(file).unwrap();
        let mut lines = text.lines().map(str::trim);
        while let Some(line) = lines.next() {
            if line != "#[cfg(test)]" {
                continue;
            }
            let next = lines.next().unwrap_or("");
            let name = next.strip_prefix("pub ").unwrap_or(next);
            if let Some(name) = name.strip_prefix("mod ").and_then(|n| n.strip_suffix(';')) {
                let mut m = module.clone();
                m.push(name.trim().to_string());
                out.insert(m);
            }
        }
    }
    out
}

/// Every crate's file graph: for each file, the files it uses.
fn file_graph() -> BTreeMap<FileNode, BTreeSet<FileNode>> {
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
        let test_only = test_only_modules(&files);
        let files: BTreeMap<ModPath, PathBuf> = files
            .into_iter()
            .filter(|(m, _)| !test_only.contains(m))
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

type FileNode = (String, ModPath);

/// The graph between sibling entries of each folder: an entry (a file or a folder, named by its
/// module path) uses a sibling when some file under it uses some file under the sibling. A file's
/// use of one of its own folders (their `mod.rs`, the folder's face) joins no two siblings.
fn sibling_graph(
    files: &BTreeMap<FileNode, BTreeSet<FileNode>>,
) -> BTreeMap<FileNode, BTreeSet<FileNode>> {
    let mut graph: BTreeMap<FileNode, BTreeSet<FileNode>> = BTreeMap::new();
    for ((krate, from), targets) in files {
        for (_, to) in targets {
            let shared = from.iter().zip(to).take_while(|(a, b)| a == b).count();
            if shared == from.len() || shared == to.len() {
                continue;
            }
            let entry = |m: &ModPath| (krate.clone(), m[..=shared].to_vec());
            graph.entry(entry(from)).or_default().insert(entry(to));
        }
    }
    graph
}

/// `crate/a/b` for a node, `crate/lib` for the root.
fn node_name((k, m): &FileNode) -> String {
    if m.is_empty() {
        format!("{k}/lib")
    } else {
        format!("{k}/{}", m.join("/"))
    }
}

/// Every cycle of `graph`, one line each.
fn cycles_of(graph: &BTreeMap<FileNode, BTreeSet<FileNode>>) -> Vec<String> {
    graph
        .keys()
        .filter_map(|n| cycle_through(graph, n))
        .map(|c| c.iter().map(node_name).collect::<Vec<_>>().join(" -> "))
        .collect()
}

#[test]
fn no_folder_uses_a_folder_that_uses_it_back() {
    let cycles = cycles_of(&sibling_graph(&file_graph()));
    assert!(
        cycles.is_empty(),
        "folder-level import cycles (between entries of one folder):\n{}",
        cycles.join("\n")
    );
}

#[test]
fn the_checker_sees_a_folder_cycle_that_no_file_cycle_shows() {
    let node = |m: &[&str]| ("k".to_string(), m.iter().map(|s| s.to_string()).collect());
    let mut files: BTreeMap<FileNode, BTreeSet<FileNode>> = BTreeMap::new();
    files.insert(node(&["a", "x"]), [node(&["b", "y"]), node(&["a"])].into());
    files.insert(node(&["b", "z"]), [node(&["a", "w"])].into());
    assert!(cycles_of(&files).is_empty(), "no file-level cycle");
    let folders = sibling_graph(&files);
    assert_eq!(
        cycles_of(&folders),
        vec!["k/a -> k/b".to_string(), "k/b -> k/a".to_string()]
    );
    files.remove(&node(&["b", "z"]));
    assert!(cycles_of(&sibling_graph(&files)).is_empty());
}

#[test]
fn no_file_uses_a_file_that_uses_it_back() {
    let graph = file_graph();
    assert!(graph.len() > 50, "found only {} files", graph.len());
    let cycles = cycles_of(&graph);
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

/// Lines of `text` before its `#[cfg(test)] mod tests` (the file's code, comments included).
fn code_lines(text: &str) -> usize {
    text.split("#[cfg(test)]\nmod tests")
        .next()
        .unwrap_or(text)
        .lines()
        .count()
}

/// The functions of `code` longer than `limit` lines, as `name (lines)`: each from its `fn`
/// line to the closing brace at that line's indentation (rustfmt's layout).
fn long_functions(code: &str, limit: usize) -> Vec<String> {
    let lines: Vec<&str> = code.lines().collect();
    let mut out = Vec::new();
    for (k, line) in lines.iter().enumerate() {
        let trimmed = line.trim_start();
        let indent = &line[..line.len() - trimmed.len()];
        let rest = [
            "pub(crate) ",
            "pub(super) ",
            "pub ",
            "const ",
            "async ",
            "unsafe ",
        ]
        .iter()
        .fold(trimmed, |t, p| t.strip_prefix(p).unwrap_or(t));
        let Some(name) = rest.strip_prefix("fn ") else {
            continue;
        };
        if line.trim_end().ends_with(';') || line.trim_end().ends_with('}') {
            continue;
        }
        let close = format!("{indent}}}");
        let end = (k..lines.len()).find(|&j| lines[j] == close).unwrap_or(k);
        if end - k + 1 > limit {
            let name: String = name.chars().take_while(|c| is_ident(*c)).collect();
            out.push(format!("{name} ({} lines)", end - k + 1));
        }
    }
    out
}

/// Every `.rs` file under a crate's `src/`, with its text.
fn src_files() -> Vec<(PathBuf, String)> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(crates_dir()).unwrap() {
        let src = entry.unwrap().path().join("src");
        if src.is_dir() {
            let mut paths = Vec::new();
            rust_files(&src, &mut paths);
            out.extend(paths.into_iter().map(|p| {
                let text = std::fs::read_to_string(&p).unwrap();
                (p, text)
            }));
        }
    }
    out
}

#[test]
fn no_source_file_is_over_500_code_lines() {
    let long: Vec<String> = src_files()
        .iter()
        .filter(|(_, t)| code_lines(t) > 500)
        .map(|(p, t)| format!("{} ({} lines)", p.display(), code_lines(t)))
        .collect();
    assert!(
        long.is_empty(),
        "files over 500 code lines:\n{}",
        long.join("\n")
    );
}

#[test]
fn no_function_is_over_80_lines() {
    let long: Vec<String> = src_files()
        .iter()
        .flat_map(|(p, t)| {
            let code = t.split("#[cfg(test)]\nmod tests").next().unwrap_or(t);
            long_functions(code, 80)
                .into_iter()
                .map(move |f| format!("{}: {f}", p.display()))
        })
        .collect();
    assert!(
        long.is_empty(),
        "functions over 80 lines:\n{}",
        long.join("\n")
    );
}

#[test]
fn the_length_checks_see_long_code() {
    let body = "    x();\n".repeat(81);
    let code = format!("pub fn short() {{}}\n\nfn long(a: u8) {{\n{body}}}\n");
    assert_eq!(
        long_functions(&code, 80),
        vec!["long (83 lines)".to_string()]
    );
    assert!(long_functions(&code, 83).is_empty());
    let text = format!("{code}#[cfg(test)]\nmod tests {{\n{body}}}\n");
    assert_eq!(code_lines(&text), code.lines().count());
}

#[test]
fn the_algorithms_page_stays_a_reference() {
    let page = Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/ALGORITHMS.md");
    let lines = std::fs::read_to_string(page).unwrap().lines().count();
    assert!(
        lines <= 400,
        "docs/ALGORITHMS.md has {lines} lines: a reference of what is built stays within 400 (the log of what was tried is docs/EXPERIMENTS.md)"
    );
}
