//! The layers and the module graph, checked from the source (ARCHITECTURE.md describes them):
//!
//! - `model` names none of `render`, `app`, `cli`; `render` names neither `app` nor `cli`; `app`
//!   does not name `cli`; benches use neither `cli` nor `app`. (The Cargo features make the
//!   compiler check the first two only in builds without them; `cli` is always compiled, so
//!   this test is what keeps `model`, `render` and `app` off it.)
//! - No two sibling modules use each other, directly or through other siblings, at any depth
//!   (a parent and its own children may: that is how Rust modules share items).
//!
//! Paths are read from the code, comments left out: `crate::…` anywhere, `use` trees with
//! braces, `super::…` and `self::…`. A path resolves to the deepest module of `src/` it names.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

type Module = Vec<String>;

/// Every `.rs` file under `dir`, sorted.
fn rust_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let p = entry.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|e| e == "rs") {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

/// The module a file under `src/` defines: `src/model/mesh/mod.rs` → `[model, mesh]`.
fn module_of(src: &Path, file: &Path) -> Module {
    let rel = file.strip_prefix(src).unwrap().with_extension("");
    let mut parts: Module = rel.iter().map(|s| s.to_string_lossy().into_owned()).collect();
    if matches!(parts.last().map(String::as_str), Some("mod" | "lib" | "main")) {
        parts.pop();
    }
    parts
}

/// The text without `//` comments (doc comments included) and without string and character
/// literals, so prose and messages that mention a path do not count.
fn code_only(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut chars = text.chars().peekable();
    let mut in_block = 0;
    while let Some(c) = chars.next() {
        if in_block > 0 {
            if c == '*' && chars.peek() == Some(&'/') {
                chars.next();
                in_block -= 1;
            } else if c == '/' && chars.peek() == Some(&'*') {
                chars.next();
                in_block += 1;
            }
            continue;
        }
        match c {
            '/' if chars.peek() == Some(&'/') => {
                for c in chars.by_ref() {
                    if c == '\n' {
                        out.push('\n');
                        break;
                    }
                }
            }
            '/' if chars.peek() == Some(&'*') => {
                chars.next();
                in_block = 1;
            }
            // A character literal that holds a quote or an escape ('"', '\'', '\\'): skip it whole,
            // so the quote does not start a string.
            '\'' if matches!(chars.peek(), Some('"' | '\\')) => {
                let mut escaped = false;
                for c in chars.by_ref() {
                    if escaped {
                        escaped = false;
                    } else if c == '\\' {
                        escaped = true;
                    } else if c == '\'' {
                        break;
                    }
                }
                out.push_str("' '");
            }
            // A raw string, r"…" or r#"…"#: ends at the quote followed by as many #.
            'r' if matches!(chars.peek(), Some('"' | '#')) && !out.chars().next_back().is_some_and(is_ident) => {
                let mut hashes = 0;
                while chars.peek() == Some(&'#') {
                    chars.next();
                    hashes += 1;
                }
                if chars.next() != Some('"') {
                    // `r#ident` (a raw identifier), not a string.
                    out.push('r');
                    out.push_str(&"#".repeat(hashes));
                    continue;
                }
                let mut closing = 0;
                let mut quoted = false;
                for c in chars.by_ref() {
                    if quoted && c == '#' && closing < hashes {
                        closing += 1;
                    } else if c == '"' {
                        quoted = true;
                        closing = 0;
                    } else {
                        quoted = false;
                        closing = 0;
                    }
                    if quoted && closing == hashes {
                        break;
                    }
                }
                out.push_str("\"\"");
            }
            '"' => {
                let mut escaped = false;
                for c in chars.by_ref() {
                    if escaped {
                        escaped = false;
                    } else if c == '\\' {
                        escaped = true;
                    } else if c == '"' {
                        break;
                    }
                }
                out.push_str("\"\"");
            }
            _ => out.push(c),
        }
    }
    out
}

/// `code` without its `mod tests { … }` blocks: unit tests are not part of the structure (and
/// their `super` is the file's own module, which the reader below does not model).
fn without_unit_tests(code: &str) -> String {
    let mut out = code.to_string();
    while let Some(at) = out.find("mod tests {") {
        let open = at + "mod tests ".len();
        let mut depth = 0;
        let mut end = out.len();
        for (i, c) in out[open..].char_indices() {
            match c {
                '{' => depth += 1,
                '}' => {
                    depth -= 1;
                    if depth == 0 {
                        end = open + i + 1;
                        break;
                    }
                }
                _ => {}
            }
        }
        out.replace_range(at..end, "");
    }
    out
}

fn is_ident(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// `a::b::c` starting at `at` (identifiers joined by `::`), and where it ends.
fn path_at(text: &str, at: usize) -> (Vec<String>, usize) {
    let mut parts = Vec::new();
    let mut i = at;
    loop {
        let start = i;
        while let Some(c) = text[i..].chars().next().filter(|&c| is_ident(c)) {
            i += c.len_utf8();
        }
        if i == start {
            break;
        }
        parts.push(text[start..i].to_string());
        if text[i..].starts_with("::") && text[i + 2..].chars().next().is_some_and(is_ident) {
            i += 2;
        } else {
            break;
        }
    }
    (parts, i)
}

/// The paths a `use` tree names, braces expanded: `a::{b, c::{d, e}}` → a::b, a::c::d, a::c::e.
fn expand_use(tree: &str) -> Vec<Vec<String>> {
    let tree = tree.trim();
    let Some(open) = tree.find('{') else {
        let head = tree.split(" as ").next().unwrap_or("");
        return vec![
            head.split("::")
                .map(|s| s.trim().to_string())
                .filter(|s| !s.is_empty())
                .collect(),
        ];
    };
    let prefix: Vec<String> = tree[..open]
        .split("::")
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
        .collect();
    let inner = &tree[open + 1..tree.rfind('}').unwrap_or(tree.len())];
    let mut parts = Vec::new();
    let (mut depth, mut start) = (0, 0);
    for (i, c) in inner.char_indices() {
        match c {
            '{' => depth += 1,
            '}' => depth -= 1,
            ',' if depth == 0 => {
                parts.push(&inner[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    parts.push(&inner[start..]);
    parts
        .into_iter()
        .filter(|p| !p.trim().is_empty())
        .flat_map(|p| {
            expand_use(p).into_iter().map(|tail| {
                let mut full = prefix.clone();
                full.extend(tail.into_iter().filter(|s| s != "self"));
                full
            })
        })
        .collect()
}

/// `path` read from inside `module` (a file that is `mod.rs` owns `module` itself): `crate::`,
/// `super::` and `self::` resolved to a path from the crate root; `None` for other roots
/// (external crates, local names).
fn absolute(module: &Module, path: &[String]) -> Option<Vec<String>> {
    let (first, rest) = path.split_first()?;
    match first.as_str() {
        "crate" => Some(rest.to_vec()),
        "self" => Some(module.iter().cloned().chain(rest.iter().cloned()).collect()),
        "super" => {
            let mut base = module.clone();
            base.pop()?;
            let mut rest = rest;
            while rest.first().is_some_and(|s| s == "super") {
                base.pop()?;
                rest = &rest[1..];
            }
            Some(base.into_iter().chain(rest.iter().cloned()).collect())
        }
        _ => None,
    }
}

/// Every crate path `text` (the code of `module`) names, absolute.
fn references(module: &Module, text: &str) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    // `use` trees (they may span lines and hold braces).
    let mut rest = text;
    while let Some(at) = rest.find("use ") {
        let before_ok = at == 0 || !rest[..at].chars().next_back().is_some_and(is_ident);
        let after = &rest[at + 4..];
        if before_ok && let Some(end) = after.find(';') {
            for p in expand_use(&after[..end]) {
                out.extend(absolute(module, &p));
            }
        }
        rest = after;
    }
    // Inline paths: crate::…, super::…, self::… anywhere.
    for root in ["crate::", "super::", "self::"] {
        let mut from = 0;
        while let Some(at) = text[from..].find(root).map(|i| i + from) {
            from = at + root.len();
            if text[..at].chars().next_back().is_some_and(is_ident) || text[..at].ends_with("::") {
                continue;
            }
            let (path, end) = path_at(text, at);
            if !text[end..].starts_with("::{") {
                // (a `use` tree, read above)
                out.extend(absolute(module, &path));
            }
        }
    }
    out
}

/// The deepest known module a path names.
fn resolve(modules: &BTreeSet<Module>, path: &[String]) -> Module {
    (0..=path.len())
        .rev()
        .map(|n| path[..n].to_vec())
        .find(|m| modules.contains(m))
        .unwrap_or_default()
}

struct Graph {
    /// Module → modules it names (resolved).
    uses: BTreeMap<Module, BTreeSet<Module>>,
}

/// The files of unit-test modules: those a parent declares with `#[cfg(test)]` (and maybe a
/// `#[path = "…"]`) before `mod name;`. Like inline `mod tests { … }` blocks, they are not part
/// of the structure.
fn test_only_files(files: &[PathBuf]) -> BTreeSet<PathBuf> {
    let mut out = BTreeSet::new();
    for f in files {
        let text = std::fs::read_to_string(f).unwrap();
        let owns_folder = matches!(f.file_stem().and_then(|s| s.to_str()), Some("mod" | "lib" | "main"));
        let dir = f.parent().unwrap();
        let lines: Vec<&str> = text.lines().map(str::trim).collect();
        for (i, line) in lines.iter().enumerate() {
            if *line != "#[cfg(test)]" {
                continue;
            }
            let mut next = lines[i + 1..].iter();
            let mut item = next.next().copied().unwrap_or("");
            let mut path_attr = None;
            if let Some(rest) = item.strip_prefix("#[path = \"") {
                path_attr = rest.strip_suffix("\"]").map(str::to_string);
                item = next.next().copied().unwrap_or("");
            }
            let Some(name) = item.strip_prefix("mod ").and_then(|r| r.strip_suffix(';')) else {
                continue;
            };
            let base = if owns_folder {
                dir.to_path_buf()
            } else {
                dir.join(f.file_stem().unwrap())
            };
            match path_attr {
                Some(p) => {
                    out.insert(dir.join(p));
                }
                None => {
                    out.insert(base.join(format!("{name}.rs")));
                    out.insert(base.join(name).join("mod.rs"));
                }
            }
        }
    }
    out
}

fn graph() -> Graph {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let all = rust_files(&src);
    let tests = test_only_files(&all);
    assert!(
        tests.iter().any(|t| t.ends_with("environment/ray_tests.rs")),
        "the reader finds test modules declared in their parents: {tests:?}"
    );
    let files: Vec<PathBuf> = all.into_iter().filter(|f| !tests.contains(f)).collect();
    let modules: BTreeSet<Module> = files.iter().map(|f| module_of(&src, f)).collect();
    let mut uses: BTreeMap<Module, BTreeSet<Module>> = BTreeMap::new();
    for f in &files {
        let module = module_of(&src, f);
        if module.first().is_some_and(|m| m == "main") {
            continue; // the binary is its own crate
        }
        let code = without_unit_tests(&code_only(&std::fs::read_to_string(f).unwrap()));
        let entry = uses.entry(module.clone()).or_default();
        for path in references(&module, &code) {
            let target = resolve(&modules, &path);
            if !target.is_empty() && target != module {
                entry.insert(target);
            }
        }
    }
    Graph { uses }
}

#[test]
fn lower_layers_never_name_higher_ones() {
    let forbidden: &[(&str, &[&str])] = &[
        ("model", &["render", "app", "cli"]),
        ("render", &["app", "cli"]),
        ("app", &["cli"]),
    ];
    let g = graph();
    let mut wrong = Vec::new();
    for (from, targets) in &g.uses {
        for (layer, above) in forbidden {
            if from.first().map(String::as_str) != Some(*layer) {
                continue;
            }
            for t in targets {
                if above.contains(&t[0].as_str()) {
                    wrong.push(format!("{} names {}", from.join("::"), t.join("::")));
                }
            }
        }
    }
    assert!(wrong.is_empty(), "layer violations:\n{}", wrong.join("\n"));
    let benches = Path::new(env!("CARGO_MANIFEST_DIR")).join("benches");
    for f in rust_files(&benches) {
        let code = code_only(&std::fs::read_to_string(&f).unwrap());
        for higher in ["sylva::cli", "sylva::app"] {
            assert!(!code.contains(higher), "{} uses {higher}", f.display());
        }
    }
}

#[test]
fn no_sibling_modules_use_each_other() {
    let g = graph();
    // Edges between siblings: a reference from X to T becomes one between the children of their
    // common ancestor on each side, unless T is X's ancestor (a child using its parent's items).
    let mut edges: BTreeMap<Module, BTreeSet<Module>> = BTreeMap::new();
    for (from, targets) in &g.uses {
        for t in targets {
            let common = from.iter().zip(t).take_while(|(a, b)| a == b).count();
            if common == t.len() || common == from.len() {
                continue; // an ancestor, or a descendant of the module itself
            }
            let a = from[..=common].to_vec();
            let b = t[..=common].to_vec();
            edges.entry(a).or_default().insert(b);
        }
    }
    // A cycle is a path back to the start.
    let mut cycles = Vec::new();
    for start in edges.keys() {
        let mut stack = vec![(start.clone(), vec![start.clone()])];
        let mut seen = BTreeSet::new();
        while let Some((node, trail)) = stack.pop() {
            for next in edges.get(&node).into_iter().flatten() {
                if next == start {
                    let names: Vec<String> = trail.iter().chain([next]).map(|m| m.join("::")).collect();
                    cycles.push(names.join(" → "));
                } else if seen.insert(next.clone()) {
                    let mut t = trail.clone();
                    t.push(next.clone());
                    stack.push((next.clone(), t));
                }
            }
        }
    }
    cycles.sort();
    cycles.dedup();
    assert!(cycles.is_empty(), "module cycles:\n{}", cycles.join("\n"));
}

#[test]
fn the_reader_finds_paths_in_every_form() {
    let m: Module = vec!["model".into(), "mesh".into(), "plant".into()];
    let code = code_only(
        "use crate::model::{lod::{ViewSpec, kept_count}, seed::Seed};\n\
         use super::axes::decompose; // crate::app::nope\n\
         let s = \"crate::cli::nope\"; let x = crate::render::Thing::new();\n\
         let q = '\"'; let r = r#\"crate::app::nope \"quoted\" \"#; let e = '\\\\';\n\
         use crate::model::skeleton::Skeleton;\n\
         use self::inner::X; fn f() { super::super::skeleton::NO_NODE }",
    );
    let mut refs: Vec<String> = references(&m, &code).iter().map(|p| p.join("::")).collect();
    refs.sort();
    refs.dedup();
    assert_eq!(
        refs,
        [
            "model::lod::ViewSpec",
            "model::lod::kept_count",
            "model::mesh::axes::decompose",
            "model::mesh::plant::inner::X",
            "model::seed::Seed",
            "model::skeleton::NO_NODE",
            "model::skeleton::Skeleton",
            "render::Thing::new",
        ]
    );
}
