//! `cargo xtask test`: every test of the project, the one command a new user and CI run.
//!
//! 0. the Debian packages the build needs (libclang-dev: bindgen runs in the `fmi` crate's
//!    build), installed with apt as root, otherwise named; then the static checks: `cargo fmt --check`, `cargo clippy --workspace --all-targets
//!    --release -- -D warnings`, `cargo doc --no-deps --workspace` with `RUSTDOCFLAGS=-D
//!    warnings`, and the declared `rust-version` against every locked dependency's;
//! 1. the FMUs packaged as `cargo xtask fmu` does (the cross-crate Rust tests load them);
//! 2. `cargo test --release --workspace` (unit, property, scenario and cross-crate Rust
//!    tests), and the bridge binary in release;
//! 3. a Python virtual environment under `target/venv`, made from the pinned
//!    `tests/python/requirements.txt` and `fmu/campaign/pyproject.toml` (recreated only when
//!    one of them changes);
//! 4. fmusim (the Reference-FMUs' simulator) built when its source is beside the clone;
//! 5. pytest over `tests/python` (fmpy, fmu-manipulation-toolbox, pymavlink, MAVProxy) and
//!    `fmu/campaign/tests` (the campaign package on a LocalCluster);
//! 6. a brief run of the MAVLink decoder fuzz target.
//!
//! Each step stops the run on failure with a one-line reason. At the end (or at the failure)
//! the wall time of every step is printed and written to `target/xtask-test-times.txt`, so the
//! CI time the docs quote is a measured figure.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Mutex;
use std::time::{Duration, Instant};

use crate::{repo_root, run, Error};

/// MAVProxy is installed without its GUI dependencies (they would add ~1.3 GB).
const MAVPROXY: &str = "mavproxy==1.8.75";

/// Runs the whole suite, then reports the wall time of each step.
pub fn run_all() -> Result<(), Error> {
    let root = repo_root();
    let start = Instant::now();
    let result = steps(&root);
    report_times(&root, start.elapsed(), result.is_ok());
    result
}

/// Debian packages the workspace build needs: libclang for bindgen, which the `fmi` crate's
/// `fmi-sys` runs at build time (the second Rust importer of the FMUs, `tests/`).
const BUILD_PACKAGES: [&str; 1] = ["libclang-dev"];

fn steps(root: &Path) -> Result<(), Error> {
    let root = root.to_path_buf();
    // Before anything builds the workspace: clippy already compiles the tests crate.
    step("build packages: libclang-dev (bindgen, for the fmi crate's importer test)");
    crate::apt::ensure("the fmi crate (bindgen)", &BUILD_PACKAGES)?;
    static_checks(&root)?;
    step("packaging the FMUs (cargo xtask fmu)");
    let fmus = crate::fmu::build()?;
    for f in &fmus {
        println!("  {}", f.display());
    }

    // Release profile: the FMU, the bridge and xtask itself are built in release anyway, so
    // the tests share those artifacts instead of compiling the workspace a second time.
    step("Rust tests: cargo test --release --workspace");
    run(Command::new(cargo())
        .current_dir(&root)
        .args(["test", "--release", "--workspace", "--all-targets"])
        .env("AUVNAV_FMU_DIR", root.join("target/fmu")))?;
    run(Command::new(cargo()).current_dir(&root).args([
        "test",
        "--release",
        "--workspace",
        "--doc",
    ]))?;

    // `cargo test --all-targets` has just built the bridge binary (its integration tests
    // need it). A separate `cargo build -p auvnav-mavlink-bridge` would resolve features for
    // that one package without dev-dependencies and compile every dependency a second time:
    // 85 s and several hundred MB of target/ on a fresh clone, for the same program.
    step("the bridge binary: target/release/auvnav-bridge, from the test build");
    let bridge = root.join("target/release/auvnav-bridge");
    if !bridge.is_file() {
        return Err(Error::MissingArtifact {
            path: bridge,
            built_by: "cargo test --release --workspace --all-targets".into(),
        });
    }

    step("fmusim, a third FMI importer (built from ../shared/tools/fmusim when present)");
    let fmusim = crate::fmusim::build(&root)?;

    let python = venv(&root)?;
    let py_tests = root.join("tests/python");
    if has_python_tests(&py_tests) {
        step("Python tests: pytest tests/python");
        run(Command::new(&python)
            .current_dir(&root)
            .args(["-m", "pytest", "-q", "-p", "no:cacheprovider"])
            .arg(&py_tests)
            .arg(root.join(crate::campaign::TESTS))
            .env("AUVNAV_FMU_DIR", root.join("target/fmu"))
            .env("AUVNAV_BRIDGE", root.join("target/release/auvnav-bridge"))
            .env("AUVNAV_REPO", &root)
            .envs(fmusim.iter().map(|path| ("AUVNAV_FMUSIM", path))))?;
    } else {
        println!("  (no Python test files yet)");
    }

    step("fuzzing the MAVLink decoder briefly");
    crate::fuzz::run_briefly()?;

    Ok(())
}

/// Formatting, lints, docs and the declared minimum Rust: cheap, so they run first.
fn static_checks(root: &Path) -> Result<(), Error> {
    step("formatting: cargo fmt --all -- --check");
    run(Command::new(cargo())
        .current_dir(root)
        .args(["fmt", "--all", "--", "--check"]))?;
    // --release shares the dependency artifacts with the release test build below.
    step("lints: cargo clippy --workspace --all-targets --release -- -D warnings");
    run(Command::new(cargo()).current_dir(root).args([
        "clippy",
        "--workspace",
        "--all-targets",
        "--release",
        "--",
        "-D",
        "warnings",
    ]))?;
    // --release: the dependencies' metadata is clippy's, not a second (debug) set.
    step("docs: RUSTDOCFLAGS=-D warnings cargo doc --no-deps --workspace --release");
    run(Command::new(cargo())
        .current_dir(root)
        .args(["doc", "--no-deps", "--workspace", "--release"])
        .env("RUSTDOCFLAGS", "-D warnings"))?;
    step("rust-version: the declared minimum against every locked dependency");
    let (declared, needed) = rust_versions(root)?;
    println!(
        "  declared {}, the locked dependencies need {}",
        show(&declared),
        show(&needed)
    );
    Ok(())
}

/// A `major.minor[.patch]` Rust version as three numbers (a missing patch is 0).
fn parse_version(v: &str) -> Option<Vec<u64>> {
    let mut n: Vec<u64> = v
        .split('.')
        .map(|p| p.parse().ok())
        .collect::<Option<_>>()?;
    n.resize(3, 0);
    Some(n)
}

fn show(v: &[u64]) -> String {
    v.iter().map(u64::to_string).collect::<Vec<_>>().join(".")
}

/// The workspace's declared `rust-version` and the highest one any locked dependency
/// declares; an error names the dependency when it needs a newer Rust than declared.
fn rust_versions(root: &Path) -> Result<(Vec<u64>, Vec<u64>), Error> {
    let mut cmd = Command::new(cargo());
    cmd.current_dir(root)
        .args(["metadata", "--format-version", "1", "--locked"]);
    let command = format!("{cmd:?}");
    let out = cmd.output().map_err(|source| Error::Spawn {
        command: command.clone(),
        source,
    })?;
    if !out.status.success() {
        return Err(Error::Failed {
            command,
            status: out.status,
            stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
        });
    }
    let meta: serde_json::Value =
        serde_json::from_slice(&out.stdout).map_err(Error::json("cargo metadata"))?;
    let members: Vec<&str> = meta["workspace_members"]
        .as_array()
        .map(|a| a.iter().filter_map(|v| v.as_str()).collect())
        .unwrap_or_default();
    let mut declared: Option<Vec<u64>> = None;
    let mut needed = (vec![0], String::new());
    for p in meta["packages"].as_array().into_iter().flatten() {
        let Some(v) = p["rust_version"].as_str().and_then(parse_version) else {
            continue;
        };
        let id = p["id"].as_str().unwrap_or("");
        let name = format!(
            "{} {}",
            p["name"].as_str().unwrap_or("?"),
            p["version"].as_str().unwrap_or("?")
        );
        if members.contains(&id) {
            match &declared {
                Some(d) if *d != v => {
                    return Err(Error::RustVersionDeclaration(format!(
                        "members declare different rust-versions ({} and {})",
                        show(d),
                        show(&v)
                    )));
                }
                _ => declared = Some(v),
            }
        } else if v > needed.0 {
            needed = (v, name);
        }
    }
    let declared = declared.ok_or_else(|| {
        Error::RustVersionDeclaration("no workspace member declares a rust-version".into())
    })?;
    if needed.0 > declared {
        return Err(Error::RustVersion {
            declared: show(&declared),
            dependency: needed.1,
            needed: show(&needed.0),
        });
    }
    Ok((declared, needed.0))
}

/// A step begun: its name, when, and the disk space free then (under the repository).
#[derive(Clone)]
struct Begun {
    name: String,
    at: Instant,
    free: Option<u64>,
}

/// The steps begun so far.
static STEPS: Mutex<Vec<Begun>> = Mutex::new(Vec::new());

/// Starts a step: prints its name and records when it began (it ends where the next begins)
/// and how much disk was free, so a step that fills the disk is seen in the report.
fn step(what: &str) {
    println!("\n==> {what}");
    let free = crate::disk::free_bytes(&repo_root());
    if let Ok(mut steps) = STEPS.lock() {
        steps.push(Begun {
            name: what.to_string(),
            at: Instant::now(),
            free,
        });
    }
}

/// Prints the wall time of each step and the total, and writes the same table to
/// `target/xtask-test-times.txt`.
fn report_times(root: &Path, total: Duration, passed: bool) {
    let end = Instant::now();
    let steps = STEPS.lock().map(|s| s.clone()).unwrap_or_default();
    let mut table = String::new();
    table.push_str("    wall   disk free at start  step\n");
    for (i, begun) in steps.iter().enumerate() {
        let until = steps.get(i + 1).map_or(end, |next| next.at);
        let secs = until.duration_since(begun.at).as_secs_f64();
        let free = crate::disk::show(begun.free);
        table.push_str(&format!("{secs:8.1} s  {free:>9}  {}\n", begun.name));
    }
    let verdict = if passed {
        "all steps passed"
    } else {
        "FAILED in the last step"
    };
    table.push_str(&format!(
        "{:8.1} s  {:>9}  total ({verdict}; load average {}; disk free at the end)\n",
        total.as_secs_f64(),
        crate::disk::show(crate::disk::free_bytes(root)),
        crate::bench::load_average()
    ));
    println!("\nxtask test: wall time per step\n{table}");
    let path = root.join("target/xtask-test-times.txt");
    if let Err(e) = std::fs::write(&path, &table) {
        eprintln!("xtask test: could not write {}: {e}", path.display());
    }
}

fn cargo() -> String {
    std::env::var("CARGO").unwrap_or_else(|_| "cargo".into())
}

fn has_python_tests(dir: &Path) -> bool {
    std::fs::read_dir(dir)
        .map(|entries| {
            entries.flatten().any(|e| {
                let name = e.file_name();
                let name = name.to_string_lossy();
                name.starts_with("test_") && name.ends_with(".py")
            })
        })
        .unwrap_or(false)
}

/// Creates (or reuses) `target/venv` and returns its Python. The venv is rebuilt when the
/// requirements file differs from the copy stored inside it at creation.
pub fn venv(root: &Path) -> Result<PathBuf, Error> {
    let reqs = root.join("tests/python/requirements.txt");
    let dir = root.join("target/venv");
    let python = dir.join("bin/python");
    let stamp = dir.join("requirements.installed");
    let wanted = std::fs::read_to_string(&reqs).map_err(Error::io(&reqs))?;
    let wanted = format!(
        "{wanted}\n{MAVPROXY} --no-deps\n{}",
        crate::campaign::pins(root)?
    );
    if python.exists() && std::fs::read_to_string(&stamp).ok().as_deref() == Some(&wanted) {
        return Ok(python);
    }
    step("creating the Python venv target/venv from tests/python/requirements.txt");
    if dir.exists() {
        std::fs::remove_dir_all(&dir).map_err(Error::io(&dir))?;
    }
    let base = std::env::var("AUVNAV_PYTHON").unwrap_or_else(|_| "python3".into());
    run(Command::new(&base).args(["-m", "venv"]).arg(&dir))?;
    run(pip_install(&python).arg("-r").arg(&reqs))?;
    run(pip_install(&python).args(["--no-deps", MAVPROXY]))?;
    crate::campaign::install(&python, root)?;
    std::fs::write(&stamp, wanted).map_err(Error::io(&stamp))?;
    Ok(python)
}

/// `python -m pip install -q` without the version nag: the start of every install the venv gets.
pub fn pip_install(python: &Path) -> Command {
    let mut cmd = Command::new(python);
    cmd.args(["-m", "pip", "install", "-q", "--disable-pip-version-check"]);
    cmd
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn declared_rust_version_covers_every_locked_dependency() {
        let (declared, needed) = rust_versions(&repo_root()).unwrap();
        assert!(needed <= declared, "{needed:?} > {declared:?}");
        assert!(
            needed > vec![1],
            "no dependency declared a rust-version: {needed:?}"
        );
    }

    #[test]
    fn versions_compare_numerically() {
        assert!(parse_version("1.89").unwrap() > parse_version("1.9").unwrap());
        assert_eq!(parse_version("1.89.0"), parse_version("1.89"));
        assert!(parse_version("1.89.1").unwrap() > parse_version("1.89").unwrap());
        assert_eq!(parse_version("1.x"), None);
    }
}
