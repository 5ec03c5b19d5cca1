//! Why an xtask command failed: one error type for the test runner, the helpers every command
//! shares and `main`, which prints it as one line.

use std::path::PathBuf;
use std::process::ExitStatus;

use auvnav_model::scenario::ScenarioError;

/// An xtask failure.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A program could not be started.
    #[error("could not start {command}: {source}")]
    Spawn {
        /// The command line, as Rust's `Command` shows it.
        command: String,
        /// Why.
        source: std::io::Error,
    },
    /// A program ran and exited unsuccessfully.
    #[error("{command} failed ({status}){}", stderr_tail(.stderr))]
    Failed {
        /// The command line.
        command: String,
        /// Its exit status.
        status: ExitStatus,
        /// Its standard error when it was captured (empty when it went to the terminal).
        stderr: String,
    },
    /// A build step finished but the file a later step needs is not there.
    #[error("{} was not built by {built_by}", path.display())]
    MissingArtifact {
        /// The file expected.
        path: PathBuf,
        /// The command that should have built it.
        built_by: String,
    },
    /// Reading or writing a file or folder.
    #[error("{}: {source}", path.display())]
    Io {
        /// The path.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// JSON that did not parse or serialise.
    #[error("{what}: {source}")]
    Json {
        /// Whose JSON (`cargo metadata`, `metrics.json`, the fmpy run's output line).
        what: String,
        /// Why.
        source: serde_json::Error,
    },
    /// A figure that could not be drawn.
    #[error("plot {}: {message}", path.display())]
    Plot {
        /// The PNG being drawn.
        path: PathBuf,
        /// The plotting library's message (its error types are generic over the backend).
        message: String,
    },
    /// A scenario file that did not load.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The FMUs could not be packaged (`cargo xtask fmu`).
    #[error("packaging the FMUs: {0}")]
    Fmu(#[from] crate::fmu::FmuError),
    /// The benchmarks (`cargo xtask bench`).
    #[error(transparent)]
    Bench(#[from] crate::bench::BenchError),
    /// The campaign package's pins could not be read or installed.
    #[error(transparent)]
    Campaign(#[from] crate::campaign::CampaignError),
    /// A workspace member and a locked dependency disagree on the minimum Rust.
    #[error(
        "rust-version {declared} is declared, but the locked {dependency} needs Rust {needed}"
    )]
    RustVersion {
        /// The workspace's `rust-version`.
        declared: String,
        /// The dependency, `name version`.
        dependency: String,
        /// What it declares.
        needed: String,
    },
    /// Workspace members declare different `rust-version`s, or none does.
    #[error("workspace rust-version: {0}")]
    RustVersionDeclaration(String),
    /// A build step needs Debian packages that are missing and cannot be installed here.
    #[error("{what} needs Debian packages that are not installed; run: sudo {command}")]
    MissingPackages {
        /// Which step needs them.
        what: String,
        /// The `apt-get install` command to run.
        command: String,
    },
    /// `cargo xtask demo` failed (its own typed error).
    #[error(transparent)]
    Demo(#[from] crate::demo::DemoError),
}

fn stderr_tail(stderr: &str) -> String {
    let s = stderr.trim();
    if s.is_empty() {
        String::new()
    } else {
        format!(": {s}")
    }
}

impl Error {
    /// A closure for `map_err` that adds `path` to an I/O error.
    pub fn io(path: impl Into<PathBuf>) -> impl Fn(std::io::Error) -> Self {
        let path = path.into();
        move |source| Self::Io {
            path: path.clone(),
            source,
        }
    }

    /// A closure for `map_err` that names whose JSON failed.
    pub fn json(what: impl Into<String>) -> impl FnOnce(serde_json::Error) -> Self {
        let what = what.into();
        move |source| Self::Json { what, source }
    }
}
