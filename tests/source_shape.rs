//! The source's shape, read from the files: no two files of `src/` import
//! each other (directly or through others), no module imports one above it
//! in the layering the README's map describes, and no function is longer
//! than [`MAX_FUNCTION_LINES`].
//!
//! An import is any path that names another file's module: `use
//! crate::a::b`, `super::x`, an inline `crate::a::f()`, or a child module
//! named by a parent. Test modules (`#[cfg(test)] mod … { … }`) are left
//! out: they may reach anywhere.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The layers, lowest first: a module may import its own layer's and the
/// ones below, never one above. Each entry is a module path prefix; the
/// longest prefix names a file's layer.
const LAYERS: &[&[&str]] = &[
    // Plain data and the small shared pieces.
    &["files", "jobs"],
    &["scene"],
    // SPEC.md's lighting, in f64, for every CPU renderer.
    &["shading"],
    // Meshes built from the scene's sources, OBJ and MTL files.
    &["mesh"],
    // The scene as CPU renderers trace it: world triangles, pixel rays.
    &["geometry"],
    &["reference"],
    &["metrics"],
    // The GPU renderer: draws what it is given.
    &["render"],
    // The global methods: shared layers, then one file per method.
    &[
        "global::caster",
        "global::random",
        "global::sampler",
        "global::kdtree",
    ],
    &[
        "global::brdf",
        "global::lights",
        "global::image",
        "global::rows",
    ],
    &["global::surface", "global::world"],
    &[
        "global::radiosity",
        "global::raytrace",
        "global::pathtrace",
        "global::photon",
    ],
    &["global"],
    &["bench"],
    &["app"],
    &["cli"],
];

/// The longest a function of `src/` may be, its signature and body.
const MAX_FUNCTION_LINES: usize = 120;

/// `text` with comments, strings and char literals blanked to spaces (line
/// breaks kept), so that braces and paths are the code's own.
fn code_only(text: &str) -> String {
    let chars: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    let blank = |out: &mut String, c: char| out.push(if c == '\n' { '\n' } else { ' ' });
    while i < chars.len() {
        let c = chars[i];
        let next = chars.get(i + 1).copied();
        if c == '/' && next == Some('/') {
            while i < chars.len() && chars[i] != '\n' {
                i += 1;
            }
        } else if c == '/' && next == Some('*') {
            let mut depth = 0;
            while i < chars.len() {
                if chars[i] == '/' && chars.get(i + 1) == Some(&'*') {
                    depth += 1;
                    i += 2;
                } else if chars[i] == '*' && chars.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    blank(&mut out, chars[i]);
                    i += 1;
                }
            }
        } else if c == 'r'
            && (next == Some('"') || next == Some('#'))
            && !chars[..i]
                .last()
                .is_some_and(|p| p.is_alphanumeric() || *p == '_')
        {
            let mut hashes = 0;
            let mut j = i + 1;
            while chars.get(j) == Some(&'#') {
                hashes += 1;
                j += 1;
            }
            if chars.get(j) != Some(&'"') {
                out.push(c);
                i += 1;
                continue;
            }
            j += 1;
            while j < chars.len() {
                if chars[j] == '"' && (1..=hashes).all(|h| chars.get(j + h) == Some(&'#')) {
                    j += 1 + hashes;
                    break;
                }
                blank(&mut out, chars[j]);
                j += 1;
            }
            i = j;
        } else if c == '"' {
            i += 1;
            while i < chars.len() && chars[i] != '"' {
                if chars[i] == '\\' {
                    i += 1;
                }
                if let Some(&c) = chars.get(i) {
                    blank(&mut out, c);
                }
                i += 1;
            }
            i += 1;
        } else if c == '\'' {
            // A char literal ('x', '\n', '\u{..}') or a lifetime ('a).
            let end = if next == Some('\\') {
                (i + 2..chars.len()).find(|&j| chars[j] == '\'')
            } else if chars.get(i + 2) == Some(&'\'') {
                Some(i + 2)
            } else {
                None
            };
            match end {
                Some(end) => i = end + 1,
                None => {
                    out.push(c);
                    i += 1;
                }
            }
        } else {
            out.push(c);
            i += 1;
        }
    }
    out
}

/// `code` without its `#[cfg(test)] mod name { … }` blocks.
fn without_test_modules(code: &str) -> String {
    let mut out = String::new();
    let mut rest = code;
    while let Some(at) = rest.find("#[cfg(test)]") {
        out.push_str(&rest[..at]);
        let after = &rest[at + "#[cfg(test)]".len()..];
        let trimmed = after.trim_start();
        let is_module = trimmed.starts_with("mod ") || trimmed.starts_with("pub(crate) mod ");
        match (is_module, trimmed.find('{')) {
            (true, Some(open)) if !trimmed[..open].contains(';') => {
                let body = &trimmed[open..];
                let mut depth = 0;
                let mut end = body.len();
                for (k, c) in body.char_indices() {
                    match c {
                        '{' => depth += 1,
                        '}' => {
                            depth -= 1;
                            if depth == 0 {
                                end = k + 1;
                                break;
                            }
                        }
                        _ => {}
                    }
                }
                rest = &body[end..];
            }
            _ => {
                out.push_str("#[cfg(test)]");
                rest = after;
            }
        }
    }
    out.push_str(rest);
    out
}

fn is_ident(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// Every path of `code` that starts with one of `roots` (`crate`, `super`,
/// `self`, or a child module's name), `use` trees expanded: each as its
/// segments.
fn paths(code: &str, roots: &BTreeSet<String>) -> Vec<Vec<String>> {
    let chars: Vec<char> = code.chars().collect();
    let mut found = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let starts_word = i == 0 || !(is_ident(chars[i - 1]) || chars[i - 1] == ':');
        if !starts_word || !is_ident(chars[i]) {
            i += 1;
            continue;
        }
        let word_end = (i..chars.len())
            .find(|&j| !is_ident(chars[j]))
            .unwrap_or(chars.len());
        let word: String = chars[i..word_end].iter().collect();
        if roots.contains(&word) && chars.get(word_end) == Some(&':') {
            let (trees, end) = use_tree(&chars, i);
            found.extend(trees);
            i = end;
        } else {
            i = word_end;
        }
    }
    found
}

/// The paths of the use tree (or plain path) starting at `start`, and
/// where it ends.
fn use_tree(chars: &[char], start: usize) -> (Vec<Vec<String>>, usize) {
    let mut prefix = Vec::new();
    let mut i = start;
    loop {
        while chars.get(i).is_some_and(|c| c.is_whitespace()) {
            i += 1;
        }
        if chars.get(i) == Some(&'{') {
            let mut all = Vec::new();
            i += 1;
            loop {
                while chars.get(i).is_some_and(|c| c.is_whitespace() || *c == ',') {
                    i += 1;
                }
                match chars.get(i) {
                    None => break,
                    Some('}') => {
                        i += 1;
                        break;
                    }
                    _ => {}
                }
                let (inner, end) = use_tree(chars, i);
                for path in inner {
                    let mut full = prefix.clone();
                    full.extend(path);
                    all.push(full);
                }
                i = end;
                // Past an `as name`.
                while chars.get(i).is_some_and(|c| *c != ',' && *c != '}') {
                    i += 1;
                }
            }
            return (all, i);
        }
        let end = (i..chars.len())
            .find(|&j| !is_ident(chars[j]))
            .unwrap_or(chars.len());
        if end == i {
            return (vec![prefix], i);
        }
        prefix.push(chars[i..end].iter().collect());
        i = end;
        if chars.get(i) == Some(&':') && chars.get(i + 1) == Some(&':') {
            i += 2;
        } else {
            return (vec![prefix], i);
        }
    }
}

struct SourceFile {
    module: Vec<String>,
    code: String,
    children: BTreeSet<String>,
}

fn module_of(src: &Path, file: &Path) -> Vec<String> {
    let relative = file.strip_prefix(src).expect("under src");
    let mut parts: Vec<String> = relative
        .iter()
        .map(|p| p.to_string_lossy().trim_end_matches(".rs").to_owned())
        .collect();
    if parts
        .last()
        .is_some_and(|p| p == "mod" || p == "lib" || p == "main")
    {
        parts.pop();
    }
    parts
}

fn rust_files(dir: &Path, into: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("src readable") {
        let path = entry.expect("entry").path();
        if path.is_dir() {
            rust_files(&path, into);
        } else if path.extension().is_some_and(|e| e == "rs") {
            into.push(path);
        }
    }
}

/// Module path (joined by `::`) to the modules it imports.
fn import_graph() -> BTreeMap<String, BTreeSet<String>> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut paths_found = Vec::new();
    rust_files(&src, &mut paths_found);
    let files: Vec<SourceFile> = paths_found
        .iter()
        .filter(|p| !p.ends_with("main.rs"))
        .map(|path| {
            let text = std::fs::read_to_string(path).expect("readable");
            let code = without_test_modules(&code_only(&text));
            let children = code
                .lines()
                .filter_map(|line| {
                    let line = line.trim();
                    let rest = line
                        .strip_prefix("pub mod ")
                        .or_else(|| line.strip_prefix("pub(crate) mod "))
                        .or_else(|| line.strip_prefix("mod "))?;
                    rest.strip_suffix(';').map(str::to_owned)
                })
                .collect();
            SourceFile {
                module: module_of(&src, path),
                code,
                children,
            }
        })
        .collect();
    let modules: BTreeSet<Vec<String>> = files.iter().map(|f| f.module.clone()).collect();
    let mut graph = BTreeMap::new();
    for file in &files {
        let mut roots: BTreeSet<String> = ["crate", "super", "self"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        roots.extend(file.children.iter().cloned());
        let mut imports = BTreeSet::new();
        for path in paths(&file.code, &roots) {
            let mut absolute = match path[0].as_str() {
                "crate" => Vec::new(),
                "super" => file.module[..file.module.len().saturating_sub(1)].to_vec(),
                "self" => file.module.clone(),
                _ => {
                    let mut child = file.module.clone();
                    child.push(path[0].clone());
                    child
                }
            };
            let skip = usize::from(matches!(path[0].as_str(), "crate" | "super" | "self"));
            let mut segments = path[skip..].iter();
            // `super::super::…`
            while let Some(segment) = segments.clone().next().filter(|s| *s == "super") {
                let _ = segment;
                absolute.pop();
                segments.next();
            }
            absolute.extend(segments.cloned());
            let target = (0..=absolute.len())
                .rev()
                .map(|n| absolute[..n].to_vec())
                .find(|m| modules.contains(m))
                .unwrap_or_default();
            if target != file.module {
                imports.insert(target.join("::"));
            }
        }
        graph.insert(file.module.join("::"), imports);
    }
    graph
}

/// The strongly connected components of more than one module (Tarjan).
fn cycles(graph: &BTreeMap<String, BTreeSet<String>>) -> Vec<Vec<String>> {
    struct State<'a> {
        graph: &'a BTreeMap<String, BTreeSet<String>>,
        index: BTreeMap<&'a str, usize>,
        low: BTreeMap<&'a str, usize>,
        stack: Vec<&'a str>,
        on_stack: BTreeSet<&'a str>,
        found: Vec<Vec<String>>,
    }
    fn visit<'a>(s: &mut State<'a>, v: &'a str) {
        let n = s.index.len();
        s.index.insert(v, n);
        s.low.insert(v, n);
        s.stack.push(v);
        s.on_stack.insert(v);
        for w in s.graph.get(v).into_iter().flatten() {
            let w = w.as_str();
            if !s.graph.contains_key(w) {
                continue;
            }
            if !s.index.contains_key(w) {
                visit(s, w);
                let low = s.low[v].min(s.low[w]);
                s.low.insert(v, low);
            } else if s.on_stack.contains(w) {
                let low = s.low[v].min(s.index[w]);
                s.low.insert(v, low);
            }
        }
        if s.low[v] == s.index[v] {
            let mut component = Vec::new();
            while let Some(w) = s.stack.pop() {
                s.on_stack.remove(w);
                component.push(w.to_owned());
                if w == v {
                    break;
                }
            }
            if component.len() > 1 {
                component.sort();
                s.found.push(component);
            }
        }
    }
    let mut state = State {
        graph,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on_stack: BTreeSet::new(),
        found: Vec::new(),
    };
    for v in graph.keys() {
        if !state.index.contains_key(v.as_str()) {
            visit(&mut state, v);
        }
    }
    state.found
}

fn layer_of(module: &str) -> Option<usize> {
    LAYERS
        .iter()
        .enumerate()
        .flat_map(|(rank, prefixes)| prefixes.iter().map(move |p| (rank, *p)))
        .filter(|(_, p)| module == *p || module.starts_with(&format!("{p}::")))
        .max_by_key(|(_, p)| p.len())
        .map(|(rank, _)| rank)
}

#[test]
fn no_two_source_files_import_each_other() {
    let graph = import_graph();
    let found = cycles(&graph);
    assert!(
        found.is_empty(),
        "import cycles (each group reaches itself):\n{}",
        found
            .iter()
            .map(|c| c.join(" ↔ "))
            .collect::<Vec<_>>()
            .join("\n")
    );
}

#[test]
fn no_module_imports_one_above_it() {
    let graph = import_graph();
    let mut upward = Vec::new();
    for (module, imports) in &graph {
        if module.is_empty() {
            continue;
        }
        let Some(rank) = layer_of(module) else {
            upward.push(format!("{module}: in no layer"));
            continue;
        };
        for import in imports.iter().filter(|i| !i.is_empty()) {
            let is_own_parent = module.starts_with(&format!("{import}::"));
            match layer_of(import) {
                Some(above) if above > rank && !is_own_parent => {
                    upward.push(format!("{module} -> {import}"))
                }
                None => upward.push(format!("{import}: in no layer")),
                _ => {}
            }
        }
    }
    assert!(
        upward.is_empty(),
        "imports that go up:\n{}",
        upward.join("\n")
    );
}

/// The reader itself: a path hidden in a string or a comment is no
/// import, a use tree's every leaf is, and a cycle is found.
#[test]
fn the_reader_finds_imports_and_cycles() {
    let roots: BTreeSet<String> = ["crate", "super"].iter().map(|s| s.to_string()).collect();
    let code = code_only(
        "use crate::{a::{B, c}, d};\n// crate::e::F\nlet s = \"crate::g::H\";\nsuper::h::i();",
    );
    let found = paths(&code, &roots);
    let joined: Vec<String> = found.iter().map(|p| p.join("::")).collect();
    assert_eq!(
        joined,
        ["crate::a::B", "crate::a::c", "crate::d", "super::h::i"]
    );
    let stripped = without_test_modules("fn a() {}\n#[cfg(test)]\nmod tests { use crate::x; }\n");
    assert!(!stripped.contains("crate::x"));
    let graph: BTreeMap<String, BTreeSet<String>> = [
        ("a", vec!["b"]),
        ("b", vec!["c"]),
        ("c", vec!["a"]),
        ("d", vec!["a"]),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_owned(), v.into_iter().map(str::to_owned).collect()))
    .collect();
    assert_eq!(cycles(&graph), [vec!["a", "b", "c"]]);
}

/// Each function of `code` (outside test modules) as its name and its
/// lines, from `fn` to the closing brace.
fn function_lengths(code: &str) -> Vec<(String, usize)> {
    let bytes = code.as_bytes();
    let mut found = Vec::new();
    let mut from = 0;
    while let Some(at) = code[from..].find("fn ").map(|k| k + from) {
        from = at + 3;
        if at > 0 && (bytes[at - 1].is_ascii_alphanumeric() || bytes[at - 1] == b'_') {
            continue;
        }
        let name: String = code[at + 3..]
            .chars()
            .take_while(|c| is_ident(*c))
            .collect();
        if name.is_empty() {
            continue;
        }
        // The body opens at the first `{` outside the signature's parentheses
        // and angle brackets; a `;` first is a declaration without one.
        let mut depth = 0i32;
        let mut open = None;
        for (k, c) in code[at..].char_indices() {
            match c {
                '(' | '[' => depth += 1,
                ')' | ']' => depth -= 1,
                ';' if depth == 0 => break,
                '{' if depth == 0 => {
                    open = Some(at + k);
                    break;
                }
                _ => {}
            }
        }
        let Some(open) = open else { continue };
        let mut braces = 0;
        let close = code[open..].char_indices().find_map(|(k, c)| {
            match c {
                '{' => braces += 1,
                '}' => braces -= 1,
                _ => {}
            }
            (braces == 0).then_some(open + k)
        });
        let Some(close) = close else { continue };
        found.push((name, code[at..=close].lines().count()));
    }
    found
}

#[test]
fn no_function_is_longer_than_the_limit() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let mut long = Vec::new();
    for file in files {
        let code = without_test_modules(&code_only(&std::fs::read_to_string(&file).expect("read")));
        for (name, lines) in function_lengths(&code) {
            if lines > MAX_FUNCTION_LINES {
                long.push(format!("{}: {name}, {lines} lines", file.display()));
            }
        }
    }
    assert!(
        long.is_empty(),
        "functions over {MAX_FUNCTION_LINES} lines:\n{}",
        long.join("\n")
    );
}

#[test]
fn the_function_reader_measures_bodies() {
    let code = "fn a() {\n    if x { y }\n}\nfn b<T: Fn(u8) -> u8>(f: T) -> [u8; 2] {\n}\ntrait T { fn c(); }\n";
    assert_eq!(
        function_lengths(code),
        [("a".to_owned(), 3), ("b".to_owned(), 2)]
    );
}
