//! `cargo xtask fmu`: builds the fmu cdylib and packages target/fmu/AuvNavMission.fmu and
//! target/fmu/AuvNavFilter.fmu.

use std::path::PathBuf;

/// Builds and packages both FMUs; returns the paths of the .fmu files written.
pub fn build() -> Result<Vec<PathBuf>, String> {
    Err("fmu packaging not built yet".into())
}
