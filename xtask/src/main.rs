//! `cargo xtask demo | test | fmu`: the project's two README commands and the FMU packager.
#![forbid(unsafe_code)]

use std::path::PathBuf;
use std::process::Command;

use clap::{Parser, Subcommand};

pub use error::Error;

mod apt;
mod bench;
mod campaign;
mod demo;
mod disk;
mod error;
mod fmu;
mod fmusim;
mod fuzz;
mod test;

#[derive(Parser)]
#[command(about = "auvnav project tasks: demo, test, fmu")]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Run the paper mission (truth, sensors, both filters) and write target/demo/.
    Demo(demo::DemoArgs),
    /// Run every test of the workspace, Rust and Python (what CI runs).
    Test,
    /// Build the FMUs into target/fmu/.
    Fmu,
    /// Run the performance benchmarks and filterpy; print one table with the targets.
    Bench(bench::BenchArgs),
    /// Run a Monte Carlo / design campaign over the mission FMU on Dask (fmu/campaign/).
    Campaign(campaign::CampaignArgs),
}

fn main() {
    let cli = Cli::parse();
    let result = match cli.cmd {
        Cmd::Demo(args) => demo::run(&args).map_err(Error::Demo),
        Cmd::Test => test::run_all(),
        Cmd::Bench(args) => bench::run_all(&args).map_err(Error::from),
        Cmd::Campaign(args) => campaign::run(&args).map_err(Error::from),
        Cmd::Fmu => fmu::build().map_err(Error::from).map(|paths| {
            for p in paths {
                println!("wrote {}", p.display());
            }
        }),
    };
    if let Err(e) = result {
        eprintln!("xtask: {e}");
        std::process::exit(1);
    }
}

/// The workspace root (xtask lives one level below it).
pub fn repo_root() -> PathBuf {
    let here = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    here.parent().map(PathBuf::from).unwrap_or(here)
}

/// Runs a command to completion with inherited output; a non-zero exit becomes an error
/// naming the command.
pub fn run(cmd: &mut Command) -> Result<(), Error> {
    let command = format!("{cmd:?}");
    let status = cmd.status().map_err(|source| Error::Spawn {
        command: command.clone(),
        source,
    })?;
    if status.success() {
        Ok(())
    } else {
        Err(Error::Failed {
            command,
            status,
            stderr: String::new(),
        })
    }
}
