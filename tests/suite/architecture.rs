//! The import direction ARCHITECTURE.md states, read from the sources: every `crate::` path (and, inside render/, every
//! `super::` sibling) a module names must be at or below its own layer.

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
    ("reference", &["render", "groom", "gpu", "twin", "export"]),
    (
        "cli",
        &[
            "bench",
            "view",
            "farm",
            "reference",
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
        "context", "camera", "targets", "shaders", "pipeline", "scene", "shadow", "uniforms", "timeline",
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
