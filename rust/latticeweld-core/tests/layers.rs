//! The crate's modules form layers: a module may use only modules below it, so the import
//! graph has no cycle. The order is the one docs/architecture.md shows; a `use crate::x`
//! edge that goes up (or a module missing from the order) fails here.

use std::fs;
use std::path::{Path, PathBuf};

/// Bottom to top.
const LAYERS: [&str; 18] = [
    "error",
    "codec",
    "names",
    "rng",
    "params",
    "plant",
    "geometry",
    "sensors",
    "supervisor",
    "control",
    "pool",
    "env",
    "policy",
    "mpc",
    "factory",
    "batch",
    "paper",
    "bench",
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

/// The env's submodules, bottom to top; the env's body (`env/mod.rs` and the modules that
/// implement `Env`'s methods) sits on top of them all.
const ENV_LAYERS: [&str; 12] = [
    "choices",
    "dims",
    "seam",
    "outcome",
    "weld",
    "metrics",
    "reward",
    "layout",
    "config",
    "tasks",
    "observation",
    "realism",
];
const ENV_BODY: [&str; 6] = [
    "mod",
    "actuation",
    "measurement",
    "episode_end",
    "substep",
    "snapshot",
];

/// The env submodules a file names: `crate::env::x`, `super::x` from `env/x.rs` or
/// `env/x/mod.rs`, `super::super::x` deeper; an item (`super::Env`) of the env's own root
/// counts as its body.
fn env_uses(text: &str, depth: usize) -> Vec<String> {
    let code = text.split("#[cfg(test)]").next().unwrap_or("");
    let mut out = Vec::new();
    let up = if depth == 1 {
        "super::"
    } else {
        "super::super::"
    };
    for line in code.lines() {
        let line = line.split("//").next().unwrap_or("");
        for prefix in ["crate::env::", up] {
            let mut rest = line;
            while let Some(i) = rest.find(prefix) {
                // `super::super::x` also contains `super::x`: skip the inner match.
                let before = &rest[..i];
                rest = &rest[i + prefix.len()..];
                if prefix == "super::" && before.ends_with("super::") {
                    continue;
                }
                let names: Vec<&str> = match rest.strip_prefix('{') {
                    Some(group) => group.split('}').next().unwrap_or("").split(',').collect(),
                    None => vec![rest],
                };
                for name in names {
                    let name: String = name
                        .trim()
                        .chars()
                        .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                        .collect();
                    match name.chars().next() {
                        _ if name == "super" => {}
                        Some(c) if c.is_ascii_lowercase() => out.push(name),
                        Some(c) if c.is_ascii_uppercase() && prefix != "crate::env::" => {
                            out.push("mod".into())
                        }
                        _ => {}
                    }
                }
            }
        }
    }
    out
}

#[test]
fn the_env_submodules_form_layers_too() {
    let env = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/env");
    let mut files = Vec::new();
    sources(&env, &mut files);
    let rank = |m: &str| {
        ENV_LAYERS
            .iter()
            .position(|l| *l == m)
            .or_else(|| ENV_BODY.contains(&m).then_some(ENV_LAYERS.len()))
    };
    let mut broken = Vec::new();
    for file in &files {
        let rel = file.strip_prefix(&env).unwrap();
        if rel.file_name().is_some_and(|n| n == "tests.rs") {
            continue; // unit tests may use any module
        }
        let parts: Vec<&str> = rel.iter().map(|p| p.to_str().unwrap()).collect();
        let module = parts[0].trim_end_matches(".rs");
        let depth = if parts.len() == 1 || parts[1] == "mod.rs" {
            1
        } else {
            2
        };
        let Some(own) = rank(module) else {
            broken.push(format!("env::{module} is not in ENV_LAYERS or ENV_BODY"));
            continue;
        };
        for used in env_uses(&fs::read_to_string(file).unwrap(), depth) {
            let Some(theirs) = rank(&used) else { continue };
            let body = own == ENV_LAYERS.len();
            if used != module && !body && theirs >= own {
                broken.push(format!("{} uses env::{used}", file.display()));
            }
        }
    }
    assert!(
        broken.is_empty(),
        "edges against the env's layer order {ENV_LAYERS:?}:\n{}",
        broken.join("\n")
    );
}

#[test]
fn the_env_check_sees_modules_groups_and_the_body() {
    let code = "use super::{weld, Env};\nuse crate::env::tasks::X; // super::seam";
    assert_eq!(env_uses(code, 1), ["weld", "mod", "tasks"]);
    assert_eq!(env_uses("use super::super::seam::P;", 2), ["seam"]);
}

#[test]
fn the_check_sees_an_upward_edge() {
    let code = "use crate::batch::X; // crate::mpc in a comment\n#[cfg(test)]\nuse crate::bench;";
    assert_eq!(uses(code), ["batch"]);
}
