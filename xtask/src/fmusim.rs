//! fmusim, the FMI Reference-FMUs' command-line simulator, as a third FMI importer beside fmpy
//! and libcosim.
//!
//! Its source (Reference-FMUs v0.0.39, BSD-2-Clause) is not part of this repository: the team's
//! machines carry it in `../shared/tools/fmusim` beside the clone. When that folder exists,
//! `cargo xtask test` installs the Debian packages it links against (as root, or tells the
//! exact command otherwise), builds it into `target/fmusim/fmusim` and hands its path to
//! pytest (`AUVNAV_FMUSIM`); when it does not, it says so and the fmusim tests are skipped.

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::{run, Error};

/// Debian packages fmusim's build links against.
const DEBIAN_PACKAGES: [&str; 4] = [
    "libxml2-dev",
    "libminizip-dev",
    "zlib1g-dev",
    "libsundials-dev",
];

/// Builds fmusim when its source is beside the repository; `None` (with a printed reason) when
/// it is not.
pub fn build(root: &Path) -> Result<Option<PathBuf>, Error> {
    let source = root.join("../shared/tools/fmusim");
    if !source.join("build.sh").exists() {
        println!(
            "  fmusim: no source at {} — the fmusim tests are skipped \
             (a clone outside the team's machines has no ../shared)",
            source.display()
        );
        return Ok(None);
    }
    crate::apt::ensure("fmusim", &DEBIAN_PACKAGES)?;
    let out_dir = root.join("target/fmusim");
    std::fs::create_dir_all(&out_dir).map_err(Error::io(&out_dir))?;
    let binary = out_dir.join("fmusim");
    run(Command::new("bash")
        .arg(source.join("build.sh"))
        .arg(&source)
        .arg(&binary))?;
    println!("  built {}", binary.display());
    Ok(Some(binary))
}
