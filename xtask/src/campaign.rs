//! `cargo xtask campaign FILE [--scheduler ADDRESS] [--workers N] [--out DIR]`: a Monte Carlo or
//! design campaign over `AuvNavMission.fmu` on dask.distributed.
//!
//! The work is done by the Python package in `fmu/campaign/` (fmpy on Dask); this command
//! packages the FMU, makes sure the package is installed in `target/venv` and hands over.
//! `cargo xtask test` installs the same package ([`install`]) and runs its tests ([`TESTS`]).

use std::path::{Path, PathBuf};
use std::process::Command;

use clap::Args;

use crate::repo_root;

/// The campaign package, relative to the repository root.
const PACKAGE: &str = "fmu/campaign";
/// Its pytest directory, relative to the repository root.
pub const TESTS: &str = "fmu/campaign/tests";

/// Arguments of `cargo xtask campaign`.
#[derive(Args)]
pub struct CampaignArgs {
    /// Campaign TOML, e.g. fmu/campaign/campaigns/baseline-vs-noise.toml.
    pub file: PathBuf,
    /// Address of a running Dask scheduler (tcp://host:8786); default: a LocalCluster here.
    #[arg(long)]
    pub scheduler: Option<String>,
    /// Workers of the LocalCluster (one process, one thread each).
    #[arg(long, default_value_t = 2)]
    pub workers: usize,
    /// Output directory; default target/campaign/NAME.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Why a campaign did not run.
#[derive(Debug, thiserror::Error)]
pub enum CampaignError {
    /// The campaign file does not exist.
    #[error("campaign file {0}: not found")]
    NoFile(PathBuf),
    /// `--workers 0`.
    #[error("--workers must be at least 1")]
    NoWorkers,
    /// A build step (FMU, venv, pip) failed.
    #[error("{0}")]
    Setup(String),
    /// The package's pyproject.toml could not be read.
    #[error("reading {path}: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The campaign itself failed (its message is on stderr above).
    #[error("campaign {0} failed")]
    Failed(PathBuf),
}

impl From<CampaignError> for String {
    fn from(e: CampaignError) -> Self {
        e.to_string()
    }
}

/// Runs a campaign.
pub fn run(args: &CampaignArgs) -> Result<(), CampaignError> {
    let root = repo_root();
    let file = absolute(&args.file);
    if !file.is_file() {
        return Err(CampaignError::NoFile(args.file.clone()));
    }
    if args.workers == 0 {
        return Err(CampaignError::NoWorkers);
    }
    crate::fmu::build().map_err(|e| CampaignError::Setup(e.to_string()))?;
    let python = crate::test::venv(&root).map_err(|e| CampaignError::Setup(e.to_string()))?;
    let mut cmd = Command::new(python);
    cmd.current_dir(&root)
        .args(["-m", "auvnav_campaign"])
        .arg(&file)
        .arg("--fmu")
        .arg(root.join("target/fmu/AuvNavMission.fmu"))
        .args(["--workers", &args.workers.to_string()]);
    if let Some(s) = &args.scheduler {
        cmd.args(["--scheduler", s]);
    }
    if let Some(out) = &args.out {
        cmd.arg("--out").arg(absolute(out));
    }
    crate::run(&mut cmd).map_err(|_| CampaignError::Failed(args.file.clone()))
}

/// The package's pinned requirements as they enter the venv's stamp (a change rebuilds it).
pub fn pins(root: &Path) -> Result<String, CampaignError> {
    let path = root.join(PACKAGE).join("pyproject.toml");
    std::fs::read_to_string(&path).map_err(|source| CampaignError::Read { path, source })
}

/// Installs the package (editable, so its tests and the workers see the checkout) with its
/// pinned dependencies into the venv whose Python is `python`.
pub fn install(python: &Path, root: &Path) -> Result<(), CampaignError> {
    crate::run(
        crate::test::pip_install(python)
            .arg("-e")
            .arg(root.join(PACKAGE)),
    )
    .map_err(|e| CampaignError::Setup(e.to_string()))
}

fn absolute(p: &Path) -> PathBuf {
    std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf())
}
