//! `cargo xtask test`: every test of the project, the one command a new user and CI run.
//!
//! 1. the FMUs packaged as `cargo xtask fmu` does (the cross-crate Rust tests load them);
//! 2. `cargo test --release --workspace` (unit, property, scenario and cross-crate Rust
//!    tests), and the bridge binary in release;
//! 3. a Python virtual environment under `target/venv`, made from the pinned
//!    `tests/python/requirements.txt` and `fmu/campaign/pyproject.toml` (recreated only when
//!    one of them changes);
//! 4. pytest over `tests/python` (fmpy, fmu-manipulation-toolbox, pymavlink, MAVProxy) and
//!    `fmu/campaign/tests` (the campaign package on a LocalCluster);
//! 5. a brief run of the MAVLink decoder fuzz target.
//!
//! Each step stops the run on failure with a one-line reason.

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::{repo_root, run};

/// MAVProxy is installed without its GUI dependencies (they would add ~1.3 GB).
const MAVPROXY: &str = "mavproxy==1.8.75";

/// Runs the whole suite.
pub fn run_all() -> Result<(), String> {
    let root = repo_root();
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

    step("building the bridge: cargo build --release -p auvnav-mavlink-bridge");
    run(Command::new(cargo()).current_dir(&root).args([
        "build",
        "--release",
        "-p",
        "auvnav-mavlink-bridge",
    ]))?;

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
            .env("AUVNAV_REPO", &root))?;
    } else {
        println!("  (no Python test files yet)");
    }

    step("fuzzing the MAVLink decoder briefly");
    crate::fuzz::run_briefly()?;

    println!("\nxtask test: all steps passed");
    Ok(())
}

fn step(what: &str) {
    println!("\n==> {what}");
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
pub fn venv(root: &Path) -> Result<PathBuf, String> {
    let reqs = root.join("tests/python/requirements.txt");
    let dir = root.join("target/venv");
    let python = dir.join("bin/python");
    let stamp = dir.join("requirements.installed");
    let wanted =
        std::fs::read_to_string(&reqs).map_err(|e| format!("reading {}: {e}", reqs.display()))?;
    let wanted = format!(
        "{wanted}\n{MAVPROXY} --no-deps\n{}",
        crate::campaign::pins(root)?
    );
    if python.exists() && std::fs::read_to_string(&stamp).ok().as_deref() == Some(&wanted) {
        return Ok(python);
    }
    step("creating the Python venv target/venv from tests/python/requirements.txt");
    if dir.exists() {
        std::fs::remove_dir_all(&dir).map_err(|e| format!("removing {}: {e}", dir.display()))?;
    }
    let base = std::env::var("AUVNAV_PYTHON").unwrap_or_else(|_| "python3".into());
    run(Command::new(&base).args(["-m", "venv"]).arg(&dir))?;
    run(Command::new(&python)
        .args([
            "-m",
            "pip",
            "install",
            "-q",
            "--disable-pip-version-check",
            "-r",
        ])
        .arg(&reqs))?;
    run(Command::new(&python).args([
        "-m",
        "pip",
        "install",
        "-q",
        "--disable-pip-version-check",
        "--no-deps",
        MAVPROXY,
    ]))?;
    crate::campaign::install(&python, root)?;
    std::fs::write(&stamp, wanted).map_err(|e| format!("writing {}: {e}", stamp.display()))?;
    Ok(python)
}
