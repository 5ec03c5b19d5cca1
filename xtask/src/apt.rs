//! Debian packages a build step needs, installed the one way every step does it: with apt
//! when running as root (CI, the team's machines), otherwise the step fails naming the exact
//! `apt-get install` command. A fresh machine has only the Rust toolchain, Python and apt.

use std::process::Command;

use crate::{run, Error};

/// Makes sure `packages` are installed for `what` (named in the error): installs the missing
/// ones with apt as root, or fails with the command to run.
pub fn ensure(what: &str, packages: &[&str]) -> Result<(), Error> {
    let missing: Vec<&str> = packages.iter().copied().filter(|p| !installed(p)).collect();
    if missing.is_empty() {
        return Ok(());
    }
    let command = format!("apt-get install -y {}", missing.join(" "));
    if !is_root() {
        return Err(Error::MissingPackages {
            what: what.to_string(),
            command,
        });
    }
    println!("  {what}: installing {}", missing.join(" "));
    run(Command::new("apt-get").args(["update", "-qq"]))?;
    run(Command::new("apt-get")
        .args(["install", "-y", "-qq"])
        .args(&missing)
        .env("DEBIAN_FRONTEND", "noninteractive"))
}

fn installed(package: &str) -> bool {
    Command::new("dpkg-query")
        .args(["-W", "-f=${Status}", package])
        .output()
        .map(|o| String::from_utf8_lossy(&o.stdout).contains("install ok installed"))
        .unwrap_or(false)
}

fn is_root() -> bool {
    Command::new("id")
        .arg("-u")
        .output()
        .map(|o| String::from_utf8_lossy(&o.stdout).trim() == "0")
        .unwrap_or(false)
}
