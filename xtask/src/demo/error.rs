//! Why `cargo xtask demo` failed: one typed error for the demo's modules, converted into
//! the xtask error at the boundary (`crate::Error::Demo`).

use std::path::PathBuf;

use auvnav_model::scenario::ScenarioError;

/// A demo failure.
#[derive(Debug, thiserror::Error)]
pub enum DemoError {
    /// `--converged-after` out of range.
    #[error("--converged-after {0} must be finite and ≥ 0")]
    ConvergedAfter(f64),
    /// A scenario file that did not load.
    #[error("{}: {source}", path.display())]
    Scenario {
        /// The file.
        path: PathBuf,
        /// Why.
        source: ScenarioError,
    },
    /// The simulation produced a sample with a NaN or an infinity.
    #[error("simulation emitted a non-finite {0}")]
    NonFiniteSample(String),
    /// A figure that could not be drawn.
    #[error("plot {}: {message}", path.display())]
    Plot {
        /// The PNG being drawn.
        path: PathBuf,
        /// The plotting library's message (its error types are generic over the backend).
        message: String,
    },
    /// The FMUs could not be packaged (`cargo xtask fmu`).
    #[error("packaging the FMUs: {0}")]
    Fmu(String),
    /// Packaging wrote no mission FMU.
    #[error("xtask fmu wrote no AuvNavMission.fmu")]
    NoMissionFmu,
    /// A step shared with the other xtask commands failed: a file or folder that could not be
    /// read or written, JSON that did not serialise or parse ([`crate::Error::io`],
    /// [`crate::Error::json`] name the path or the document), the project's Python
    /// environment.
    #[error(transparent)]
    Xtask(Box<crate::Error>),
    /// The fmpy script could not be started.
    #[error("could not run {}: {source}", script.display())]
    Spawn {
        /// The script.
        script: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The fmpy run failed.
    #[error("fmpy run of {} failed: {stderr}", fmu.display())]
    Fmpy {
        /// The FMU.
        fmu: PathBuf,
        /// Its standard error, trimmed.
        stderr: String,
    },
    /// The fmpy run's result line has no RMSE triple.
    #[error("fmpy run gave no RMSE: {0}")]
    NoRmse(String),
    /// The FMU's figures are not the in-process run's.
    #[error("the FMU's figures differ from the in-process run (relative {0:.1e})")]
    FmuDiffers(f64),
}

impl From<crate::Error> for DemoError {
    fn from(e: crate::Error) -> Self {
        Self::Xtask(Box::new(e))
    }
}
