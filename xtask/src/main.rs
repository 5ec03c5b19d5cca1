//! `cargo xtask demo | test | fmu`.
use clap::{Parser, Subcommand};

mod fmu;

#[derive(Parser)]
#[command(about = "auvnav project tasks")]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Run the paper mission and write target/demo/.
    Demo,
    /// Run every test of the workspace, Rust and Python.
    Test,
    /// Build the FMUs into target/fmu/.
    Fmu,
}

fn main() {
    let cli = Cli::parse();
    match cli.cmd {
        Cmd::Fmu => match fmu::build() {
            Ok(paths) => {
                for p in paths {
                    println!("wrote {}", p.display());
                }
            }
            Err(e) => {
                eprintln!("xtask fmu: {e}");
                std::process::exit(1);
            }
        },
        Cmd::Demo | Cmd::Test => {
            eprintln!("xtask: not built yet");
            std::process::exit(2);
        }
    }
}
