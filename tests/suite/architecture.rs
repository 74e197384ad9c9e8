//! The import direction ARCHITECTURE.md states, read from the sources: every `crate::` path (and, inside render/, every
//! `super::` sibling) a module names must be at or below its own layer, and no two modules anywhere under src/ import
//! each other.

use std::collections::BTreeMap;
use std::path::Path;

/// Top-level modules and what each may import (itself always).
const MODULES: &[(&str, &[&str])] = &[
    ("groom", &[]),
    ("gpu", &[]),
    ("twin", &["groom", "gpu"]),
    ("export", &["groom", "twin"]),
    ("reload", &["groom"]),
    ("render", &["groom", "gpu", "twin", "export"]),
    ("bench", &["render", "groom", "gpu", "twin", "export"]),
    ("farm", &["render", "groom", "gpu", "twin", "export"]),
    ("view", &["render", "groom", "gpu", "twin", "export", "reload"]),
    ("ground_truth", &["render", "groom", "gpu", "twin", "export"]),
    (
        "cli",
        &[
            "bench",
            "view",
            "farm",
            "ground_truth",
            "render",
            "groom",
            "gpu",
            "twin",
            "export",
            "reload",
        ],
    ),
];

/// render/'s own layers, bottom to top: a file may import its own layer and those below.
const RENDER_LAYERS: &[&[&str]] = &[
    &[
        "context", "camera", "targets", "shaders", "pipeline", "scene", "shadow", "uniforms", "timeline", "request",
    ],
    &["ribbon", "compute_raster", "vertex_stage"],
    &["plan", "record"],
    &["passes"],
    &["frame", "output"],
];

fn rust_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// Module names that follow `prefix` in the code (comments skipped).
fn named_after(text: &str, prefix: &str) -> Vec<String> {
    let mut out = Vec::new();
    for line in text.lines() {
        let code = line.split("//").next().unwrap_or("");
        let mut rest = code;
        while let Some(i) = rest.find(prefix) {
            rest = &rest[i + prefix.len()..];
            let name: String = rest
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect();
            if !name.is_empty() {
                out.push(name);
            }
        }
    }
    out
}

fn render_layer(name: &str) -> Option<usize> {
    RENDER_LAYERS.iter().position(|layer| layer.contains(&name))
}

#[test]
fn imports_run_one_way() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let allowed: BTreeMap<&str, &[&str]> = MODULES.iter().copied().collect();
    let mut files = Vec::new();
    rust_files(&root, &mut files);
    let mut wrong = Vec::new();
    let mut seen_render = 0;
    for file in &files {
        let rel = file.strip_prefix(&root).unwrap();
        let parts: Vec<String> = rel
            .iter()
            .map(|p| p.to_string_lossy().trim_end_matches(".rs").to_string())
            .collect();
        let top = parts[0].as_str();
        let Some(may) = allowed.get(top) else { continue };
        let text = std::fs::read_to_string(file).unwrap();
        for name in named_after(&text, "crate::") {
            if name != top && allowed.contains_key(name.as_str()) && !may.contains(&name.as_str()) {
                wrong.push(format!("{}: crate::{name}", rel.display()));
            }
        }
        // Inside render/: a file's layer bounds its sibling imports (`super::x` from render/, `crate::render::x` anywhere).
        if top == "render" && parts.len() >= 2 && parts[1] != "mod" {
            seen_render += 1;
            let Some(own) = render_layer(&parts[1]) else {
                wrong.push(format!(
                    "{}: not in RENDER_LAYERS (add it to ARCHITECTURE.md and this test)",
                    rel.display()
                ));
                continue;
            };
            let mut siblings = named_after(&text, "crate::render::");
            if parts.len() == 2 {
                siblings.extend(named_after(&text, "super::"));
            }
            for name in siblings {
                if let Some(theirs) = render_layer(&name) {
                    if theirs > own {
                        wrong.push(format!("{}: imports render::{name}, a layer above it", rel.display()));
                    }
                }
            }
        }
    }
    assert!(seen_render > 10, "read render/'s files");
    assert!(wrong.is_empty(), "imports against the layering:\n{}", wrong.join("\n"));
}

/// Code with its comments, string literals and character literals blanked to spaces (line breaks kept), so that
/// neither a doc comment naming `super::x` nor a `'{'` counts as code.
fn code_only(text: &str) -> String {
    let c: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len());
    let blank = |out: &mut String, ch: char| out.push(if ch == '\n' { '\n' } else { ' ' });
    let ident = |ch: char| ch.is_ascii_alphanumeric() || ch == '_';
    let mut i = 0;
    while i < c.len() {
        if c[i] == '/' && c.get(i + 1) == Some(&'/') {
            while i < c.len() && c[i] != '\n' {
                blank(&mut out, c[i]);
                i += 1;
            }
        } else if c[i] == '/' && c.get(i + 1) == Some(&'*') {
            let mut depth = 0;
            while i < c.len() {
                if c[i] == '/' && c.get(i + 1) == Some(&'*') {
                    depth += 1;
                    out.push_str("  ");
                    i += 2;
                } else if c[i] == '*' && c.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    out.push_str("  ");
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    blank(&mut out, c[i]);
                    i += 1;
                }
            }
        } else if c[i] == 'r'
            && (i == 0 || !ident(c[i - 1]) || c[i - 1] == 'b')
            && matches!(c.get(i + 1), Some('"' | '#'))
        {
            // A raw string r"..." or r#"..."# (an `r#ident` falls through as code).
            let hashes = c[i + 1..].iter().take_while(|&&ch| ch == '#').count();
            if c.get(i + 1 + hashes) != Some(&'"') {
                out.push(c[i]);
                i += 1;
                continue;
            }
            let close: Vec<char> = std::iter::once('"').chain(std::iter::repeat_n('#', hashes)).collect();
            let mut j = i + 2 + hashes;
            while j < c.len() && !c[j..].starts_with(&close) {
                j += 1;
            }
            let end = (j + close.len()).min(c.len());
            for &ch in &c[i..end] {
                blank(&mut out, ch);
            }
            i = end;
        } else if c[i] == '"' {
            blank(&mut out, c[i]);
            i += 1;
            while i < c.len() && c[i] != '"' {
                let step = if c[i] == '\\' { 2 } else { 1 };
                for &ch in &c[i..(i + step).min(c.len())] {
                    blank(&mut out, ch);
                }
                i += step;
            }
            if i < c.len() {
                blank(&mut out, c[i]);
                i += 1;
            }
        } else if c[i] == '\'' && (c.get(i + 1) == Some(&'\\') || c.get(i + 2) == Some(&'\'')) {
            // A character literal ('x', '\n', '\''); a lifetime ('a) has no closing quote after one character.
            let mut j = if c[i + 1] == '\\' { i + 3 } else { i + 2 };
            while j < c.len() && c[j] != '\'' {
                j += 1;
            }
            for &ch in &c[i..(j + 1).min(c.len())] {
                blank(&mut out, ch);
            }
            i = j + 1;
        } else {
            out.push(c[i]);
            i += 1;
        }
    }
    out
}

/// Identifiers and punctuation (`::` is one token) of blanked code.
fn tokens(code: &str) -> Vec<String> {
    let c: Vec<char> = code.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < c.len() {
        if c[i].is_whitespace() {
            i += 1;
        } else if c[i].is_ascii_alphanumeric() || c[i] == '_' {
            let start = i;
            while i < c.len() && (c[i].is_ascii_alphanumeric() || c[i] == '_') {
                i += 1;
            }
            out.push(c[start..i].iter().collect());
        } else if c[i] == ':' && c.get(i + 1) == Some(&':') {
            out.push("::".into());
            i += 2;
        } else {
            out.push(c[i].to_string());
            i += 1;
        }
    }
    out
}

/// The paths a use tree (or a plain path) starting at token `i` names, flattened (`a::{b, c::d}` is `a::b` and
/// `a::c::d`), and the token after it.
fn use_tree(toks: &[String], mut i: usize) -> (Vec<Vec<String>>, usize) {
    let is_ident = |t: &str| t.chars().all(|ch| ch.is_ascii_alphanumeric() || ch == '_');
    let mut prefix = Vec::new();
    while i < toks.len() && is_ident(&toks[i]) {
        prefix.push(toks[i].clone());
        i += 1;
        if toks.get(i).map(String::as_str) != Some("::") {
            return (vec![prefix], i);
        }
        i += 1;
    }
    if toks.get(i).map(String::as_str) != Some("{") {
        // `a::*`, a turbofish or the end: the prefix is the path.
        return (vec![prefix], i);
    }
    i += 1;
    let mut out = Vec::new();
    while i < toks.len() && toks[i] != "}" {
        let (subs, next) = use_tree(toks, i);
        out.extend(subs.into_iter().map(|s| prefix.iter().cloned().chain(s).collect()));
        i = next.max(i + 1);
        // Skip a rename (`x as y`) up to the next member.
        while i < toks.len() && toks[i] != "," && toks[i] != "}" {
            i += 1;
        }
        if toks.get(i).map(String::as_str) == Some(",") {
            i += 1;
        }
    }
    (out, i + 1)
}

/// The module path of a file under src/ (`render/passes/deep.rs` is `render::passes::deep`, a `mod.rs` its folder's,
/// `lib.rs` the crate's), or None for the binary's `main.rs`.
fn module_of(rel: &Path) -> Option<Vec<String>> {
    let mut parts: Vec<String> = rel
        .iter()
        .map(|p| p.to_string_lossy().trim_end_matches(".rs").to_string())
        .collect();
    match parts.last().map(String::as_str) {
        Some("main") if parts.len() == 1 => return None,
        Some("mod") => {
            parts.pop();
        }
        Some("lib") if parts.len() == 1 => parts.clear(),
        _ => {}
    }
    Some(parts)
}

/// Every `crate::`, `super::` and `self::` path in a file, resolved to an absolute module path (`super::` counted from
/// the file's module and the inline `mod x { .. }` blocks around it).
fn paths_in(text: &str, module: &[String]) -> Vec<Vec<String>> {
    let toks = tokens(&code_only(text));
    let mut out = Vec::new();
    // Inline modules around the current token: (name, brace depth outside it).
    let mut inline: Vec<(String, usize)> = Vec::new();
    let mut pending: Option<String> = None;
    let mut depth = 0;
    let mut i = 0;
    while i < toks.len() {
        let t = toks[i].as_str();
        let starts_path = matches!(t, "crate" | "super" | "self")
            && toks.get(i + 1).map(String::as_str) == Some("::")
            && (i == 0 || toks[i - 1] != "::");
        if starts_path {
            let (paths, next) = use_tree(&toks, i);
            let here: Vec<String> = module
                .iter()
                .cloned()
                .chain(inline.iter().map(|m| m.0.clone()))
                .collect();
            for p in paths {
                let mut abs = if p[0] == "crate" { Vec::new() } else { here.clone() };
                let mut rest = p.iter().skip(usize::from(p[0] == "crate")).peekable();
                while let Some(seg) = rest.next_if(|s| *s == "super" || *s == "self") {
                    if seg == "super" {
                        abs.pop();
                    }
                }
                abs.extend(rest.filter(|s| *s != "self").cloned());
                out.push(abs);
            }
            i = next;
            continue;
        }
        match t {
            "mod" if toks.get(i + 2).map(String::as_str) == Some("{") => pending = Some(toks[i + 1].clone()),
            "{" => {
                if let Some(name) = pending.take() {
                    inline.push((name, depth));
                }
                depth += 1;
            }
            "}" => {
                depth = depth.saturating_sub(1);
                if inline.last().is_some_and(|m| m.1 == depth) {
                    inline.pop();
                }
            }
            _ => {}
        }
        i += 1;
    }
    out
}

/// Pairs of sibling modules (files, or folders of files) that import each other, anywhere under `src`: for every
/// path a file names, the two modules it joins below their common parent (`twin::shading::dual` naming
/// `twin::hair::X` joins `twin::shading` to `twin::hair`). A file's own submodules and its parents (a `mod.rs`)
/// are not siblings. Also how many (parent, from, to) links it read.
fn mutual_imports(src: &Path) -> (usize, Vec<String>) {
    let mut files = Vec::new();
    rust_files(src, &mut files);
    let mut modules: Vec<(std::path::PathBuf, Vec<String>)> = Vec::new();
    // A `#[path = "x.rs"] mod m;` puts x.rs at `m` inside the declaring file's module.
    let mut renamed: BTreeMap<std::path::PathBuf, Vec<String>> = BTreeMap::new();
    for file in &files {
        let Some(module) = module_of(file.strip_prefix(src).unwrap()) else {
            continue;
        };
        let text = std::fs::read_to_string(file).unwrap();
        let mut lines = text.lines().map(str::trim);
        while let Some(line) = lines.next() {
            if let Some(name) = line.strip_prefix("#[path = \"").and_then(|l| l.strip_suffix("\"]")) {
                let decl = lines.find(|l| l.contains("mod ")).unwrap_or_default();
                let m = decl.split("mod ").nth(1).unwrap_or("").trim_end_matches(';').trim();
                renamed.insert(
                    file.parent().unwrap().join(name),
                    module.iter().cloned().chain([m.to_string()]).collect(),
                );
            }
        }
        modules.push((file.clone(), module));
    }
    for (file, module) in &mut modules {
        if let Some(m) = renamed.get(file) {
            *module = m.clone();
        }
    }
    let known: std::collections::BTreeSet<Vec<String>> = modules
        .iter()
        .flat_map(|(_, m)| (0..=m.len()).map(|k| m[..k].to_vec()))
        .collect();
    // (parent, from, to) -> the first file that names it and the module it names.
    let mut edges: BTreeMap<(Vec<String>, String, String), (String, String)> = BTreeMap::new();
    for (file, module) in &modules {
        let text = std::fs::read_to_string(file).unwrap();
        for path in paths_in(&text, module) {
            let k = module.iter().zip(&path).take_while(|(a, b)| a == b).count();
            if k >= module.len() || k >= path.len() || !known.contains(&path[..=k]) {
                continue; // its own submodule, a parent, or an item of the common parent (a re-export)
            }
            let target = (1..=path.len())
                .rev()
                .map(|n| &path[..n])
                .find(|p| known.contains(*p))
                .unwrap()
                .join("::");
            edges
                .entry((path[..k].to_vec(), module[k].clone(), path[k].clone()))
                .or_insert_with(|| (file.strip_prefix(src).unwrap().display().to_string(), target));
        }
    }
    let mut out = Vec::new();
    for ((parent, a, b), (file_ab, names_b)) in &edges {
        if a < b {
            if let Some((file_ba, names_a)) = edges.get(&(parent.clone(), b.clone(), a.clone())) {
                let at = |m: &str| {
                    parent
                        .iter()
                        .map(String::as_str)
                        .chain([m])
                        .collect::<Vec<_>>()
                        .join("::")
                };
                out.push(format!(
                    "{} <-> {}: src/{file_ab} names {names_b}, src/{file_ba} names {names_a}",
                    at(a),
                    at(b)
                ));
            }
        }
    }
    (edges.len(), out)
}

#[test]
fn no_two_modules_import_each_other() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let (links, found) = mutual_imports(&src);
    assert!(links > 100, "read the links between src/'s modules ({links})");
    assert!(
        found.is_empty(),
        "modules that import each other (make one of them the lower):\n{}",
        found.join("\n")
    );
}

#[test]
fn the_mutual_scan_finds_siblings_and_modules_in_other_folders() {
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path();
    for (path, text) in [
        ("lib.rs", "pub mod a;\npub mod b;\npub mod x;\npub mod y;\npub mod p;\n"),
        // Sibling files, through `super::`.
        ("a.rs", "use super::b::B;\npub struct A;\n"),
        ("b.rs", "pub struct B(super::a::A);\n"),
        // A file and a file in a sibling folder, through `crate::` and `super::super::`.
        ("x.rs", "pub const T: u32 = crate::y::z::f();\n"),
        ("y/mod.rs", "pub mod z;\n"),
        (
            "y/z.rs",
            "pub const fn f() -> u32 { 1 }\nfn g() -> u32 { super::super::x::T }\n",
        ),
        // A parent and its children, an item re-exported by the parent: no pair; q's tests (a `#[path]` file) are q's.
        (
            "p/mod.rs",
            "pub mod q;\npub mod r;\npub use r::R;\npub fn h() { q::f() }\n",
        ),
        (
            "p/q.rs",
            "pub fn f() { let _ = super::R; }\n#[cfg(test)]\n#[path = \"q_tests.rs\"]\nmod tests;\n",
        ),
        ("p/r.rs", "pub struct R;\nfn k() { super::h(); super::q::f() }\n"),
        ("p/q_tests.rs", "use super::*;\nuse super::super::r::R;\n"),
    ] {
        std::fs::create_dir_all(src.join(path).parent().unwrap()).unwrap();
        std::fs::write(src.join(path), text).unwrap();
    }
    let (_, found) = mutual_imports(src);
    assert_eq!(
        found,
        [
            "a <-> b: src/a.rs names b, src/b.rs names a",
            "x <-> y: src/x.rs names y::z, src/y/z.rs names x",
            "p::q <-> p::r: src/p/q_tests.rs names p::r, src/p/r.rs names p::q",
        ]
    );
}

#[test]
fn the_import_scan_resolves_paths_past_comments_and_strings() {
    let here: Vec<String> = ["render", "passes", "deep"].map(String::from).to_vec();
    let text = r##"//! super::not_code
use super::fragment_lists::{self, FragmentLists};
use crate::render::{camera, record::{Pass, PassId}};
fn f<'a>(x: &'a str) { let s = "super::no {"; let c = '{'; let q = '\''; let r = r#"crate::no"#; super::peel::run(); }
#[cfg(test)]
mod tests {
    use super::super::scalp;
}
fn g() { crate::twin::hair::f(); super::shade::run(); }
"##;
    let names: Vec<String> = paths_in(text, &here).iter().map(|p| p.join("::")).collect();
    assert_eq!(
        names,
        [
            "render::passes::fragment_lists",
            "render::passes::fragment_lists::FragmentLists",
            "render::camera",
            "render::record::Pass",
            "render::record::PassId",
            "render::passes::peel::run",
            "render::passes::scalp",
            "twin::hair::f",
            "render::passes::shade::run",
        ]
    );
}
