//! The crate's modules import one way: each only from the layers below it. This test reads
//! every source file under `src/`, resolves each `crate::…` and `super::…` path outside the
//! test code (`#[cfg(test)]` to the end of a file, and `tests.rs` files) to the module it names,
//! and fails on any path that points up or sideways in [`LAYERS`], or into a module the table
//! does not place.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Bottom-up. A module may use what is listed before it and its own entry; the longest entry
/// that prefixes a module path is the one it belongs to (so `nav::config` is not `nav`).
const LAYERS: &[&str] = &[
    // leaf: plain types and the validation helpers
    "validate",
    "angle",
    // the run-time dispatch to the AVX copies of the simulator's kernels
    "simd",
    // the inlined standard normal sampler the sensors, the buoys and the truth noise draw with
    "normal",
    "state",
    "channel",
    "measurement",
    "disturbance",
    // configuration is plain data: the vehicle's parameters sit below its model
    "vehicle::params",
    "vehicle",
    "controller",
    "buoy",
    "sensors",
    // the filter's configuration, which the scenario holds as `[filter]`
    "nav::config",
    "scenario",
    "sim",
    "nav",
    "metrics",
    "stepper",
    "mission",
];

fn entry(path: &str) -> Option<usize> {
    LAYERS
        .iter()
        .enumerate()
        .filter(|(_, e)| path == **e || path.starts_with(&format!("{e}::")))
        .max_by_key(|(_, e)| e.len())
        .map(|(i, _)| i)
}

/// `src/nav/config.rs` → `nav::config`; `src/nav/mod.rs` → `nav`.
fn module_of(src: &Path, file: &Path) -> String {
    let rel = file.strip_prefix(src).unwrap().with_extension("");
    let mut parts: Vec<String> = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    if parts.last().is_some_and(|p| p == "mod") {
        parts.pop();
    }
    parts.join("::")
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The names `lib.rs` re-exports at the crate root, mapped to their module
/// (`pub use channel::{Channel, PerChannel};` → Channel → channel).
fn root_reexports(lib: &str) -> BTreeMap<String, String> {
    let mut map = BTreeMap::new();
    for line in lib.lines() {
        let Some(rest) = line.trim().strip_prefix("pub use ") else {
            continue;
        };
        let rest = rest.trim_end_matches(';');
        let Some((module, names)) = rest.split_once("::") else {
            continue;
        };
        for name in names.trim_matches(|c| c == '{' || c == '}').split(',') {
            map.insert(name.trim().to_string(), module.to_string());
        }
    }
    map
}

/// Every path a line names after `crate::` or `super::`, as written (`nav::config::NavConfig`,
/// or one path per item of a `{…}` group's first level).
fn paths_in(line: &str, anchor: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = line;
    while let Some(i) = rest.find(anchor) {
        let before = rest[..i].chars().last();
        rest = &rest[i + anchor.len()..];
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == '$') {
            continue;
        }
        let head: String = rest
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_' || *c == ':')
            .collect();
        let head = head.trim_end_matches(':');
        let after = &rest[head.len()..];
        if after.starts_with("::{") || (head.is_empty() && after.starts_with('{')) {
            let group = after.trim_start_matches("::").trim_start_matches('{');
            let group = group.split('}').next().unwrap_or("");
            for item in group.split(',') {
                let item: String = item
                    .trim()
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_' || *c == ':')
                    .collect();
                let item = item.trim_end_matches(':');
                match (head.is_empty(), item) {
                    (_, "") => {}
                    (true, _) => out.push(item.to_string()),
                    (false, "self") => out.push(head.to_string()),
                    (false, _) => out.push(format!("{head}::{item}")),
                }
            }
        } else if !head.is_empty() {
            out.push(head.to_string());
        }
    }
    out
}

#[test]
fn modules_import_only_from_the_layers_below() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let roots = root_reexports(&std::fs::read_to_string(src.join("lib.rs")).unwrap());
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files.sort();
    let mut violations = Vec::new();
    let mut checked = 0;
    for file in &files {
        let module = module_of(&src, file);
        if module == "lib" || file.file_name().is_some_and(|f| f == "tests.rs") {
            continue;
        }
        let Some(own) = entry(&module) else {
            violations.push(format!("{module}: not placed in LAYERS"));
            continue;
        };
        let text = std::fs::read_to_string(file).unwrap();
        let parent = module.rsplit_once("::").map_or("", |(p, _)| p).to_string();
        for (n, line) in text.lines().enumerate() {
            let code = line.trim_start();
            if code.starts_with("#[cfg(test)]") {
                break;
            }
            if code.starts_with("//") {
                continue;
            }
            let crate_paths = paths_in(code, "crate::");
            let super_paths = paths_in(code, "super::").into_iter().map(|p| {
                if parent.is_empty() {
                    p
                } else {
                    format!("{parent}::{p}")
                }
            });
            for path in crate_paths.into_iter().chain(super_paths) {
                let first = path.split("::").next().unwrap_or("");
                let resolved = match roots.get(first) {
                    Some(m) => format!("{m}::{path}"),
                    None => path.clone(),
                };
                checked += 1;
                match entry(&resolved) {
                    Some(to) if to <= own => {}
                    Some(to) => violations.push(format!(
                        "{}:{}: `{module}` ({}) uses `{resolved}` ({}), a layer at or above it",
                        file.strip_prefix(&src).unwrap().display(),
                        n + 1,
                        LAYERS[own],
                        LAYERS[to]
                    )),
                    None => violations.push(format!(
                        "{}:{}: `{resolved}` is not placed in LAYERS",
                        file.strip_prefix(&src).unwrap().display(),
                        n + 1
                    )),
                }
            }
        }
    }
    assert!(
        checked > 100,
        "only {checked} paths found: is the scan broken?"
    );
    assert!(violations.is_empty(), "{}", violations.join("\n"));
}

/// The scan itself: it sees a path that points up, through a group and through `super`.
#[test]
fn the_scan_resolves_groups_and_super() {
    assert_eq!(
        paths_in("use crate::nav::{self, Navigator};", "crate::"),
        ["nav", "nav::Navigator"]
    );
    assert_eq!(
        paths_in("fn f(s: &crate::scenario::Scenario) {", "crate::"),
        ["scenario::Scenario"]
    );
    assert_eq!(
        paths_in("use super::{config::NavConfig, FilterMode};", "super::"),
        ["config::NavConfig", "FilterMode"]
    );
    assert!(paths_in("$crate::x", "crate::").is_empty());
    assert!(entry("nav::config::NavConfig") < entry("scenario"));
    assert!(entry("nav::Navigator") > entry("scenario"));
    assert!(entry("vehicle::thrusters") > entry("vehicle::params"));
    assert_eq!(entry("no_such_module"), None);
}
