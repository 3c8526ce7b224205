//! The module order of rwiv-core is a rule, so it is a test: each module uses
//! only the modules above it in the crate doc's module map (crates/rwiv-core/src/lib.rs),
//! every module is in the map, and the README's code map lists the same modules
//! in the same order. A `use crate::x` (or a path `crate::x::...`) to a module
//! further down fails here, naming the file and the edge.

use std::fs;
use std::path::{Path, PathBuf};

fn core_src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("crates/rwiv-core/src")
}

/// The module names of lib.rs's map table, in order (`//! | [`name`] ...` or
/// `//! | [`name`](mod@name) ...`).
fn map_order() -> Vec<String> {
    let lib = fs::read_to_string(core_src().join("lib.rs")).unwrap();
    lib.lines()
        .filter_map(|l| l.strip_prefix("//! | [`"))
        .filter_map(|rest| rest.split('`').next())
        .map(str::to_string)
        .collect()
}

/// The source of one file without comments and without its `#[cfg(test)]` tail.
fn code_of(path: &Path) -> String {
    let text = fs::read_to_string(path).unwrap();
    let text = text.split("#[cfg(test)]").next().unwrap_or("");
    text.lines()
        .map(|l| l.split("//").next().unwrap_or(""))
        .collect::<Vec<_>>()
        .join("\n")
}

/// The top-level modules a piece of code names as `crate::x`.
fn crate_refs(code: &str) -> Vec<String> {
    let mut out: Vec<String> = code
        .match_indices("crate::")
        .map(|(i, m)| {
            code[i + m.len()..]
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect::<String>()
        })
        .filter(|s| !s.is_empty())
        .collect();
    out.sort();
    out.dedup();
    out
}

/// `(file, its top-level module)` for every source file but lib.rs.
fn source_files() -> Vec<(PathBuf, String)> {
    let mut out = Vec::new();
    let mut stack = vec![core_src()];
    while let Some(dir) = stack.pop() {
        for entry in fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                let rel = path.strip_prefix(core_src()).unwrap();
                let top = rel.components().next().unwrap().as_os_str();
                let top = top.to_string_lossy().trim_end_matches(".rs").to_string();
                if top != "lib" {
                    out.push((path, top));
                }
            }
        }
    }
    out.sort();
    out
}

#[test]
fn every_module_uses_only_modules_above_it() {
    let order = map_order();
    let rank = |m: &str| order.iter().position(|o| o == m);
    let mut edges = 0;
    let mut wrong = Vec::new();
    for (path, top) in source_files() {
        let me = rank(&top).unwrap_or_else(|| panic!("module {top} is not in lib.rs's map"));
        for r in crate_refs(&code_of(&path)) {
            let Some(other) = rank(&r) else { continue };
            edges += 1;
            if other > me {
                let file = path.strip_prefix(core_src()).unwrap().display();
                wrong.push(format!("{file} ({top}) uses {r}, which is below it"));
            }
        }
    }
    // The parser sees the crate's real imports (system uses cable, aero, ...).
    assert!(
        edges >= 40,
        "only {edges} module edges found: the parser is broken"
    );
    assert!(
        wrong.is_empty(),
        "module order broken:\n{}",
        wrong.join("\n")
    );
}

#[test]
fn the_map_lists_every_module_once() {
    let order = map_order();
    let lib = fs::read_to_string(core_src().join("lib.rs")).unwrap();
    let declared: Vec<String> = lib
        .lines()
        .filter_map(|l| l.strip_prefix("pub mod "))
        .map(|m| m.trim_end_matches(';').to_string())
        .collect();
    let mut a = order.clone();
    let mut b = declared.clone();
    a.sort();
    b.sort();
    assert_eq!(a, b, "lib.rs's map and its `pub mod`s differ");
    assert!(order.len() >= 20, "{order:?}");
}

/// The README's code map (the block under "## Code map") names the same
/// modules in the same order (`name.rs` or `name/`).
#[test]
fn the_readme_code_map_has_the_same_order() {
    let readme =
        fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md")).unwrap();
    let section = readme
        .split("## Code map")
        .nth(1)
        .expect("README has a Code map");
    let block = section
        .split("```")
        .nth(1)
        .expect("the code map is a fenced block");
    let listed: Vec<String> = block
        .lines()
        .filter(|l| !l.starts_with(' ') && !l.trim().is_empty())
        .filter_map(|l| l.split_whitespace().next())
        .map(|w| w.trim_end_matches(".rs").trim_end_matches('/').to_string())
        .collect();
    assert_eq!(listed, map_order(), "README code map vs lib.rs map");
}
