//! The crate's modules form layers: a module may use only modules below it, so the import
//! graph has no cycle. The order is the one docs/architecture.md shows; a `use crate::x`
//! edge that goes up (or a module missing from the order) fails here.

use std::fs;
use std::path::{Path, PathBuf};

/// Bottom to top.
const LAYERS: [&str; 15] = [
    "error", "rng", "params", "plant", "geometry", "sensors", "control", "pool", "env", "policy",
    "factory", "batch", "mpc", "paper", "bench",
];

fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            sources(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The top-level module a source file belongs to (`None` for lib.rs).
fn module_of(src: &Path, file: &Path) -> Option<String> {
    let rel = file.strip_prefix(src).unwrap();
    let first = rel.components().next()?.as_os_str().to_str()?.to_string();
    match first.strip_suffix(".rs") {
        Some("lib") => None,
        Some(name) => Some(name.to_string()),
        None => Some(first),
    }
}

/// The `crate::x` modules a file's code (not its comments, not its unit tests) names.
fn uses(text: &str) -> Vec<String> {
    let code = text.split("#[cfg(test)]").next().unwrap_or("");
    let mut out = Vec::new();
    for line in code.lines() {
        let line = line.split("//").next().unwrap_or("");
        let mut rest = line;
        while let Some(i) = rest.find("crate::") {
            rest = &rest[i + "crate::".len()..];
            let name: String = rest
                .chars()
                .take_while(|c| c.is_ascii_lowercase() || *c == '_')
                .collect();
            if !name.is_empty() {
                out.push(name);
            }
        }
    }
    out
}

#[test]
fn every_module_uses_only_the_layers_below_it() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    sources(&src, &mut files);
    let rank = |m: &str| LAYERS.iter().position(|l| *l == m);
    let mut broken = Vec::new();
    for file in &files {
        let Some(module) = module_of(&src, file) else {
            continue;
        };
        let Some(own) = rank(&module) else {
            broken.push(format!("{module} is not in LAYERS"));
            continue;
        };
        for used in uses(&fs::read_to_string(file).unwrap()) {
            // Re-exports at the crate root (`crate::Result`, `crate::make_env`) are items.
            let Some(theirs) = rank(&used) else { continue };
            if theirs >= own && used != module {
                broken.push(format!("{} uses crate::{used}", file.display()));
            }
        }
    }
    assert!(
        broken.is_empty(),
        "edges against the layer order {LAYERS:?}:\n{}",
        broken.join("\n")
    );
}

#[test]
fn the_check_sees_an_upward_edge() {
    let code = "use crate::batch::X; // crate::mpc in a comment\n#[cfg(test)]\nuse crate::bench;";
    assert_eq!(uses(code), ["batch"]);
}
