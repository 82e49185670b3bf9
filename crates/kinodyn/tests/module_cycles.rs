//! The library's modules form layers: no two top-level modules of
//! `crates/kinodyn/src` refer to each other, directly or around a longer
//! loop, and neither do two sibling submodules of one module.
//!
//! The check reads the source files. Every `use` tree and every path starting
//! with `crate::`, `super::` or `self::` (outside comments, strings and
//! `#[cfg(test)]` items) is resolved to the item it names, following `pub use`
//! re-exports (so `crate::Inertial` counts as a use of the module defining
//! it); a reference from module `a::b::c` to `a::d::e` is an edge `b -> d`
//! among the children of `a`. A cycle among the children of any module fails
//! the test, naming each edge and where it comes from.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

type ModPath = Vec<String>;

/// One file of the crate: its module path and its text.
struct SourceFile {
    module: ModPath,
    text: String,
}

/// Replaces comments, string and character literals by spaces (keeping line
/// breaks), so that only code is searched.
fn code_only(src: &str) -> String {
    let c: Vec<char> = src.chars().collect();
    let mut out = String::with_capacity(src.len());
    let blank = |out: &mut String, s: &[char]| {
        out.extend(s.iter().map(|&ch| if ch == '\n' { '\n' } else { ' ' }));
    };
    let starts = |i: usize, s: &str| c[i..].iter().copied().take(s.len()).eq(s.chars());
    let mut i = 0;
    while i < c.len() {
        let len = if starts(i, "//") {
            c[i..]
                .iter()
                .position(|&ch| ch == '\n')
                .unwrap_or(c.len() - i)
        } else if starts(i, "/*") {
            // block comments nest
            let (mut depth, mut j) = (0usize, i);
            while j < c.len() {
                if starts(j, "/*") {
                    depth += 1;
                    j += 2;
                } else if starts(j, "*/") {
                    depth -= 1;
                    j += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    j += 1;
                }
            }
            j - i
        } else if let Some(len) = raw_string_len(&c, i) {
            len
        } else if c[i] == '"' {
            let mut j = i + 1;
            while j < c.len() && c[j] != '"' {
                j += if c[j] == '\\' { 2 } else { 1 };
            }
            (j + 1).min(c.len()) - i
        } else if c[i] == '\'' && c.get(i + 1) == Some(&'\\') {
            // an escaped char literal: '\n', '\'', '\u{..}'
            c[i + 3..]
                .iter()
                .position(|&ch| ch == '\'')
                .map_or(1, |p| p + 4)
        } else if c[i] == '\'' && c.get(i + 2) == Some(&'\'') {
            3 // 'x' (a lifetime has no closing quote)
        } else {
            out.push(c[i]);
            i += 1;
            continue;
        };
        blank(&mut out, &c[i..i + len]);
        i += len;
    }
    out
}

/// The length of a raw (byte) string literal starting at `i`, if one does.
fn raw_string_len(c: &[char], i: usize) -> Option<usize> {
    if i > 0 && is_ident(c[i - 1]) {
        return None;
    }
    let mut j = i + usize::from(c.get(i) == Some(&'b'));
    if c.get(j) != Some(&'r') {
        return None;
    }
    j += 1;
    let hashes = c[j..].iter().take_while(|&&ch| ch == '#').count();
    j += hashes;
    if c.get(j) != Some(&'"') {
        return None;
    }
    let close: Vec<char> = std::iter::once('"')
        .chain(std::iter::repeat_n('#', hashes))
        .collect();
    let end = c[j + 1..].windows(close.len()).position(|w| w == close)?;
    Some(j + 1 + end + close.len() - i)
}

/// Blanks every item marked `#[cfg(test)]` (up to its `;` or its matching `}`).
fn without_test_items(code: &str) -> String {
    let mut s = code.as_bytes().to_vec();
    let marker = b"#[cfg(test)]";
    let mut from = 0;
    while let Some(p) = s[from..].windows(marker.len()).position(|w| w == marker) {
        let start = from + p;
        let mut k = start + marker.len();
        while k < s.len() && s[k] != b';' && s[k] != b'{' {
            k += 1;
        }
        if k < s.len() && s[k] == b'{' {
            let mut depth = 0;
            while k < s.len() {
                match s[k] {
                    b'{' => depth += 1,
                    b'}' => {
                        depth -= 1;
                        if depth == 0 {
                            break;
                        }
                    }
                    _ => {}
                }
                k += 1;
            }
        }
        let end = (k + 1).min(s.len());
        for c in &mut s[start..end] {
            if *c != b'\n' {
                *c = b' ';
            }
        }
        from = end;
    }
    String::from_utf8(s).unwrap_or_default()
}

fn is_ident(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_'
}

/// Expands a `use` tree (`a::{b, c::{d as e}, f::*}`) into its paths, each
/// with the name it is imported as when renamed.
fn expand_use(tree: &str) -> Vec<(String, Option<String>)> {
    // `x as y` becomes `x@y`, then whitespace goes
    let words: Vec<&str> = tree.split_whitespace().collect();
    let mut flat = String::new();
    let mut k = 0;
    while k < words.len() {
        if words[k] == "as" && k + 1 < words.len() {
            flat.push('@');
        } else {
            flat.push_str(words[k]);
        }
        k += 1;
    }
    expand_flat(&flat)
}

fn expand_flat(tree: &str) -> Vec<(String, Option<String>)> {
    let Some(open) = tree.find('{') else {
        return vec![match tree.split_once('@') {
            Some((path, alias)) => (path.to_string(), Some(alias.to_string())),
            None => (tree.to_string(), None),
        }];
    };
    let prefix = &tree[..open];
    let inner = &tree[open + 1..tree.rfind('}').unwrap_or(tree.len())];
    let mut items = Vec::new();
    let (mut depth, mut cur) = (0, String::new());
    for ch in inner.chars() {
        match ch {
            '{' => depth += 1,
            '}' => depth -= 1,
            _ => {}
        }
        if ch == ',' && depth == 0 {
            items.push(std::mem::take(&mut cur));
        } else {
            cur.push(ch);
        }
    }
    items.push(cur);
    items
        .iter()
        .filter(|it| !it.is_empty())
        .flat_map(|it| expand_flat(it))
        .map(|(p, alias)| (format!("{prefix}{p}"), alias))
        .collect()
}

/// A `use` path or qualified path found in module `at`, with the file it is in.
struct Reference {
    at: ModPath,
    path: Vec<String>,
    /// The name a `use` imports it as, when renamed.
    alias: Option<String>,
    is_use: bool,
    public_use: bool,
    file: String,
}

/// Every reference of a file, and the inline modules (`mod x { .. }`) it declares.
fn references(
    file: &SourceFile,
    name: &str,
    inline_mods: &mut BTreeSet<ModPath>,
) -> Vec<Reference> {
    let code = without_test_items(&code_only(&file.text));
    let chars: Vec<char> = code.chars().collect();
    let word_at = |i: usize, w: &str| {
        let n = w.chars().count();
        i + n <= chars.len()
            && chars[i..i + n].iter().copied().eq(w.chars())
            && (i == 0 || !is_ident(chars[i - 1]))
            && chars.get(i + n).is_none_or(|&c| !is_ident(c))
    };
    let mut refs = Vec::new();
    // (inline module name, brace depth at which it closes)
    let mut stack: Vec<(String, usize)> = Vec::new();
    let mut depth = 0usize;
    let mut i = 0;
    let here = |stack: &[(String, usize)]| {
        let mut m = file.module.clone();
        m.extend(stack.iter().map(|(n, _)| n.clone()));
        m
    };
    while i < chars.len() {
        let c = chars[i];
        if c == '{' {
            depth += 1;
        } else if c == '}' {
            depth = depth.saturating_sub(1);
            if stack.last().is_some_and(|(_, d)| *d == depth) {
                stack.pop();
            }
        } else if word_at(i, "mod") {
            // `mod name {` opens an inline module
            let rest: String = chars[i + 3..chars.len().min(i + 80)].iter().collect();
            let trimmed = rest.trim_start();
            let ident: String = trimmed.chars().take_while(|&c| is_ident(c)).collect();
            let after = trimmed[ident.len()..].trim_start();
            if !ident.is_empty() && after.starts_with('{') {
                let mut m = here(&stack);
                m.push(ident.clone());
                inline_mods.insert(m);
                stack.push((ident, depth));
            }
        } else if word_at(i, "use") {
            let end = chars[i..]
                .iter()
                .position(|&c| c == ';')
                .map_or(chars.len(), |p| i + p);
            let tree: String = chars[i + 3..end].iter().collect();
            let before: String = chars[i.saturating_sub(12)..i].iter().collect();
            let public_use = before.trim_end().ends_with("pub") || before.trim_end().ends_with(')');
            for (p, alias) in expand_use(&tree) {
                refs.push(Reference {
                    at: here(&stack),
                    path: p.split("::").map(str::to_string).collect(),
                    alias,
                    is_use: true,
                    public_use,
                    file: name.to_string(),
                });
            }
            i = end;
            continue;
        } else if ["crate", "super", "self"].iter().any(|w| word_at(i, w)) {
            let mut j = i;
            let mut path = String::new();
            while j < chars.len() && (is_ident(chars[j]) || chars[j] == ':') {
                path.push(chars[j]);
                j += 1;
            }
            if path.contains("::") {
                refs.push(Reference {
                    at: here(&stack),
                    path: path
                        .split("::")
                        .filter(|s| !s.is_empty())
                        .map(str::to_string)
                        .collect(),
                    alias: None,
                    is_use: false,
                    public_use: false,
                    file: name.to_string(),
                });
            }
            i = j;
            continue;
        }
        i += 1;
    }
    refs
}

/// `path` as written in module `at`, made absolute (from the crate root);
/// `None` for a path into another crate.
fn absolute(
    at: &ModPath,
    path: &[String],
    is_use: bool,
    modules: &BTreeSet<ModPath>,
) -> Option<ModPath> {
    let mut out: ModPath = match path.first().map(String::as_str) {
        Some("crate") => Vec::new(),
        Some("self") => at.clone(),
        Some("super") => at.clone(),
        Some(first) if is_use => {
            // a `use` path relative to this module, if it names a child module
            let mut child = at.clone();
            child.push(first.to_string());
            if !modules.contains(&child) {
                return None;
            }
            at.clone()
        }
        _ => return None,
    };
    let mut rest = path;
    if matches!(
        path.first().map(String::as_str),
        Some("crate") | Some("self")
    ) {
        rest = &path[1..];
    }
    for seg in rest {
        match seg.as_str() {
            "super" => {
                out.pop();
            }
            "self" | "*" | "" => {}
            s => out.push(s.to_string()),
        }
    }
    Some(out)
}

/// An edge between two children of one module, with where it was seen.
type Edges = BTreeMap<(ModPath, String, String), BTreeSet<String>>;

fn module_edges(files: &[SourceFile]) -> Edges {
    let mut modules: BTreeSet<ModPath> = files.iter().map(|f| f.module.clone()).collect();
    let mut refs = Vec::new();
    for f in files {
        let name = if f.module.is_empty() {
            "lib.rs".to_string()
        } else {
            f.module.join("/")
        };
        refs.extend(references(f, &name, &mut modules));
    }
    // Re-exports: (module, exported name) -> absolute target.
    let mut reexports: BTreeMap<(ModPath, String), ModPath> = BTreeMap::new();
    for r in refs.iter().filter(|r| r.is_use && r.public_use) {
        if let Some(target) = absolute(&r.at, &r.path, true, &modules)
            && let Some(name) = r.alias.as_ref().or(target.last())
        {
            reexports.insert((r.at.clone(), name.clone()), target.clone());
        }
    }
    let resolve = |mut t: ModPath| {
        for _ in 0..16 {
            // the longest prefix that is a module, and the name after it
            let Some(k) = (0..t.len()).rev().find(|&k| modules.contains(&t[..k])) else {
                break;
            };
            match reexports.get(&(t[..k].to_vec(), t[k].clone())) {
                Some(target) if *target != t[..=k] => {
                    let mut n = target.clone();
                    n.extend_from_slice(&t[k + 1..]);
                    t = n;
                }
                _ => break,
            }
        }
        t
    };
    let mut edges = Edges::new();
    for r in &refs {
        let Some(t) = absolute(&r.at, &r.path, r.is_use, &modules) else {
            continue;
        };
        let t = resolve(t);
        let s = &r.at;
        let common = s.iter().zip(&t).take_while(|(a, b)| a == b).count();
        if common < s.len() && common < t.len() && modules.contains(&t[..=common]) {
            edges
                .entry((s[..common].to_vec(), s[common].clone(), t[common].clone()))
                .or_default()
                .insert(format!("{} in {}", t.join("::"), r.file));
        }
    }
    edges
}

/// Cycles among the children of each module, as `a -> b -> a` with the
/// references behind each edge: the shortest one through each module that
/// is not on a cycle reported already.
fn cycles(edges: &Edges) -> Vec<String> {
    let mut scopes: BTreeMap<&ModPath, BTreeMap<&str, BTreeSet<&str>>> = BTreeMap::new();
    for (scope, a, b) in edges.keys() {
        scopes
            .entry(scope)
            .or_default()
            .entry(a)
            .or_default()
            .insert(b);
    }
    let mut found = Vec::new();
    for (scope, graph) in scopes {
        let mut reported: BTreeSet<&str> = BTreeSet::new();
        for &start in graph.keys() {
            if reported.contains(start) {
                continue;
            }
            // shortest path from start back to itself (breadth first)
            let mut prev: BTreeMap<&str, &str> = BTreeMap::new();
            let mut queue = std::collections::VecDeque::from([start]);
            let mut closed = None;
            while let Some(v) = queue.pop_front() {
                for &w in graph.get(v).into_iter().flatten() {
                    if w == start {
                        closed = Some(v);
                        queue.clear();
                        break;
                    }
                    if !prev.contains_key(w) {
                        prev.insert(w, v);
                        queue.push_back(w);
                    }
                }
            }
            let Some(mut v) = closed else { continue };
            let mut back = Vec::new();
            while v != start {
                back.push(v);
                v = prev[v];
            }
            let loop_: Vec<&str> = std::iter::once(start)
                .chain(back.into_iter().rev())
                .chain(std::iter::once(start))
                .collect();
            let scope_name = if scope.is_empty() {
                "crate".to_string()
            } else {
                scope.join("::")
            };
            let mut msg = format!(
                "cycle among the modules of {scope_name}: {}",
                loop_.join(" -> ")
            );
            for w in loop_.windows(2) {
                let seen = &edges[&(scope.clone(), w[0].to_string(), w[1].to_string())];
                let shown: Vec<&str> = seen.iter().take(4).map(String::as_str).collect();
                msg += &format!("\n  {} -> {}: {}", w[0], w[1], shown.join(", "));
            }
            reported.extend(loop_.iter().copied());
            found.push(msg);
        }
    }
    found
}

/// The library's source files with their module paths (`foo.rs`,
/// `foo/mod.rs` and `foo/bar.rs` beside `foo.rs` as Rust finds them).
fn library_sources() -> Vec<SourceFile> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut out = Vec::new();
    let mut stack = vec![src.clone()];
    while let Some(dir) = stack.pop() {
        for e in std::fs::read_dir(&dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "rs") {
                let rel = p.strip_prefix(&src).unwrap().with_extension("");
                let mut module: ModPath = rel
                    .iter()
                    .map(|s| s.to_string_lossy().into_owned())
                    .collect();
                if module.last().is_some_and(|m| m == "mod" || m == "lib") {
                    module.pop();
                }
                out.push(SourceFile {
                    module,
                    text: std::fs::read_to_string(&p).unwrap(),
                });
            }
        }
    }
    out
}

#[test]
fn the_librarys_modules_have_no_cycles() {
    let files = library_sources();
    assert!(files.len() > 50, "found only {} source files", files.len());
    let edges = module_edges(&files);
    // the check sees the layers it is meant to see
    let root = |a: &str, b: &str| edges.contains_key(&(Vec::new(), a.to_string(), b.to_string()));
    assert!(root("dynamics", "model") && root("io", "geometry") && root("kinematics", "data"));
    let found = cycles(&edges);
    assert!(found.is_empty(), "{}", found.join("\n"));
}

fn file(module: &str, text: &str) -> SourceFile {
    SourceFile {
        module: module
            .split("::")
            .filter(|s| !s.is_empty())
            .map(str::to_string)
            .collect(),
        text: text.to_string(),
    }
}

#[test]
fn the_cycle_check_finds_cycles_through_uses_paths_and_re_exports() {
    let lib = "pub mod a;\npub mod b;\npub mod c;\npub use c::Thing;\n";
    let acyclic = [
        file("", lib),
        file(
            "a",
            "use crate::{b::X, c};\nfn f() { let _ = crate::c::g(); }\n",
        ),
        file(
            "b",
            "pub struct X;\n// crate::a::Y in a comment\nconst S: &str = \"crate::a::Y\";\n#[cfg(test)]\nmod tests { use crate::a::Y; }\n",
        ),
        file("c", "pub struct Thing;\n"),
    ];
    assert_eq!(cycles(&module_edges(&acyclic)), Vec::<String>::new());

    // b -> c -> a -> b: the edge c -> a through the root's re-export of a's item
    let lib = "pub mod a;\npub mod b;\npub mod c;\npub use a::Thing;\n";
    let cyclic = [
        file("", lib),
        file("a", "use crate::b::X;\npub struct Thing;\n"),
        file("b", "pub struct X;\nfn f() { crate::c::g() }\n"),
        file("c", "pub fn g() { let _ = crate::Thing; }\n"),
    ];
    let found = cycles(&module_edges(&cyclic));
    assert_eq!(found.len(), 1, "{found:?}");
    assert!(
        found[0].starts_with("cycle among the modules of crate: a -> b -> c -> a"),
        "{}",
        found[0]
    );
    assert!(found[0].contains("c -> a: a::Thing in c"), "{}", found[0]);

    // siblings inside a module, through `super::`, and a child file's `use`
    let nested = [
        file("", "pub mod t;\n"),
        file("t", "mod p;\nmod q;\npub use q::lspb;\n"),
        file("t::p", "use super::lspb;\n"),
        file("t::q", "pub fn lspb() {}\nfn h() { super::p::k() }\n"),
    ];
    let found = cycles(&module_edges(&nested));
    assert_eq!(found.len(), 1, "{found:?}");
    assert!(
        found[0].starts_with("cycle among the modules of t: p -> q -> p"),
        "{}",
        found[0]
    );
}
