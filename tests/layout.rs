//! The layout promise: no source file imports a file that imports it back,
//! directly or through others (test modules aside). A file's imports are
//! the `crate::…`, `super::…` and child-module paths it names, resolved to
//! the deepest file they reach.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

type Module = Vec<String>;

/// Every library source file by module path (`src/a/mod.rs` → [a]).
fn modules(root: &Path) -> BTreeMap<Module, PathBuf> {
    let mut out = BTreeMap::new();
    let mut stack = vec![root.to_path_buf()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                if path.file_name().unwrap() != "bin" {
                    stack.push(path);
                }
                continue;
            }
            if path.extension().is_none_or(|e| e != "rs") {
                continue;
            }
            let rel = path.strip_prefix(root).unwrap().with_extension("");
            let mut m: Module = rel.iter().map(|c| c.to_string_lossy().into()).collect();
            if matches!(m.last().map(String::as_str), Some("mod" | "lib")) {
                m.pop();
            }
            out.insert(m, path);
        }
    }
    out
}

/// Source without line comments and without the test module.
fn code(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap();
    let text = text.split("#[cfg(test)]").next().unwrap();
    text.lines()
        .map(|l| l.split("//").next().unwrap())
        .collect::<Vec<_>>()
        .join("\n")
}

fn ident_len(s: &str) -> usize {
    s.bytes()
        .take_while(|b| b.is_ascii_alphanumeric() || *b == b'_')
        .count()
}

/// The paths named by `rest` (what follows `prefix::`), with `{a, b::c}`
/// groups expanded.
fn expand(prefix: &Module, rest: &str, out: &mut Vec<Module>) {
    let rest = rest.trim_start();
    if let Some(group) = rest.strip_prefix('{') {
        let (mut depth, mut item) = (0, String::new());
        for ch in group.chars() {
            match ch {
                '{' => depth += 1,
                '}' if depth == 0 => break,
                '}' => depth -= 1,
                ',' if depth == 0 => {
                    expand_item(prefix, &item, out);
                    item.clear();
                    continue;
                }
                _ => {}
            }
            item.push(ch);
        }
        expand_item(prefix, &item, out);
        return;
    }
    expand_item(prefix, rest, out);
}

fn expand_item(prefix: &Module, item: &str, out: &mut Vec<Module>) {
    let mut path = prefix.clone();
    let mut s = item.trim_start();
    loop {
        let n = ident_len(s);
        if n == 0 {
            break;
        }
        let seg = &s[..n];
        if seg != "self" {
            path.push(seg.to_string());
        }
        s = &s[n..];
        match s.strip_prefix("::") {
            Some(r) if r.trim_start().starts_with('{') => return expand(&path, r, out),
            Some(r) => s = r,
            None => break,
        }
    }
    out.push(path);
}

fn resolve(files: &BTreeMap<Module, PathBuf>, path: &Module) -> Option<Module> {
    (0..=path.len())
        .rev()
        .map(|k| path[..k].to_vec())
        .find(|m| files.contains_key(m))
}

fn imports(files: &BTreeMap<Module, PathBuf>, module: &Module, path: &Path) -> BTreeSet<Module> {
    let src = code(path);
    let is_dir = matches!(
        path.file_name().and_then(|f| f.to_str()),
        Some("mod.rs" | "lib.rs")
    );
    let mut named = Vec::new();
    let mut i = 0;
    while i < src.len() {
        let rest = &src[i..];
        let boundary = i == 0
            || !src.as_bytes()[i - 1].is_ascii_alphanumeric()
                && src.as_bytes()[i - 1] != b'_'
                && src.as_bytes()[i - 1] != b':';
        if boundary && rest.starts_with("crate::") {
            expand(&Vec::new(), &rest[7..], &mut named);
        } else if boundary && rest.starts_with("super::") {
            let mut base = module.clone();
            base.pop();
            let mut r = &rest[7..];
            while let Some(x) = r.strip_prefix("super::") {
                base.pop();
                r = x;
            }
            expand(&base, r, &mut named);
        } else if boundary && is_dir {
            // A parent naming a child module: `report::Report`, `use report::…`.
            let n = ident_len(rest);
            if n > 0 && rest[n..].starts_with("::") {
                let mut child = module.clone();
                child.push(rest[..n].to_string());
                if files.contains_key(&child) {
                    expand(module, rest, &mut named);
                }
            }
        }
        i += rest.chars().next().map_or(1, char::len_utf8);
    }
    named
        .iter()
        .filter_map(|p| resolve(files, p))
        .filter(|m| m != module)
        .collect()
}

/// Strongly connected components of more than one file (Tarjan).
fn cycles(graph: &BTreeMap<Module, BTreeSet<Module>>) -> Vec<Vec<Module>> {
    struct State<'a> {
        graph: &'a BTreeMap<Module, BTreeSet<Module>>,
        index: BTreeMap<&'a Module, usize>,
        low: BTreeMap<&'a Module, usize>,
        stack: Vec<&'a Module>,
        next: usize,
        found: Vec<Vec<Module>>,
    }
    fn visit<'a>(st: &mut State<'a>, v: &'a Module) {
        st.index.insert(v, st.next);
        st.low.insert(v, st.next);
        st.next += 1;
        st.stack.push(v);
        for w in st.graph.get(v).into_iter().flatten() {
            if !st.index.contains_key(w) {
                visit(st, w);
                let lw = st.low[w];
                st.low.entry(v).and_modify(|l| *l = (*l).min(lw));
            } else if st.stack.contains(&w) {
                let iw = st.index[w];
                st.low.entry(v).and_modify(|l| *l = (*l).min(iw));
            }
        }
        if st.low[v] == st.index[v] {
            let mut comp = Vec::new();
            while let Some(w) = st.stack.pop() {
                comp.push(w.clone());
                if w == v {
                    break;
                }
            }
            if comp.len() > 1 {
                st.found.push(comp);
            }
        }
    }
    let mut st = State {
        graph,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        next: 0,
        found: Vec::new(),
    };
    for v in graph.keys() {
        if !st.index.contains_key(v) {
            visit(&mut st, v);
        }
    }
    st.found
}

fn graph_of(root: &Path) -> BTreeMap<Module, BTreeSet<Module>> {
    let files = modules(root);
    files
        .iter()
        .map(|(m, p)| (m.clone(), imports(&files, m, p)))
        .collect()
}

#[test]
fn no_source_file_imports_a_file_that_imports_it_back() {
    let graph = graph_of(&Path::new(env!("CARGO_MANIFEST_DIR")).join("src"));
    assert!(graph.len() > 50, "found only {} files", graph.len());
    let found = cycles(&graph);
    assert!(found.is_empty(), "import cycles: {found:?}");
}

#[test]
fn the_cycle_finder_finds_a_parent_child_cycle() {
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path();
    std::fs::create_dir(src.join("a")).unwrap();
    std::fs::write(src.join("lib.rs"), "pub mod a;\n").unwrap();
    std::fs::write(
        src.join("a/mod.rs"),
        "mod b;\npub use b::Thing;\npub const K: u32 = 1;\n",
    )
    .unwrap();
    std::fs::write(src.join("a/b.rs"), "use super::K;\npub struct Thing;\n").unwrap();
    std::fs::write(src.join("a/c.rs"), "use crate::a::{b::{self, Thing}};\n").unwrap();
    let graph = graph_of(src);
    let found = cycles(&graph);
    assert_eq!(found.len(), 1, "{found:?}");
    assert_eq!(found[0].len(), 2, "{found:?}");
    // c imports b without being imported back: no cycle of its own.
    assert!(
        graph[&vec!["a".to_string(), "c".to_string()]]
            .contains(&vec!["a".to_string(), "b".to_string()])
    );
}
