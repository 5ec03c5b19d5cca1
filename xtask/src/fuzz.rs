//! Brief fuzzing of the MAVLink decode-to-Measurement path (`auvnav_bridge::fuzzing`).
//!
//! With cargo-fuzz installed (`cargo install cargo-fuzz`), the libFuzzer target `fuzz/`
//! (`decode`) runs for `AUVNAV_FUZZ_SECS` seconds (default 20) on stable Rust through
//! `RUSTC_BOOTSTRAP=1` (cargo-fuzz passes nightly-only `-Z` flags; `-s none`: no sanitizer,
//! safe Rust needs none and it builds faster). Without cargo-fuzz, or if that build fails, the
//! same invariants run as the stable seeded random-input test
//! `mavlink-bridge/tests/fuzz_decode.rs` for the same time.

use std::process::Command;

use crate::{repo_root, run, Error};

fn cargo() -> String {
    std::env::var("CARGO").unwrap_or_else(|_| "cargo".into())
}

fn have_cargo_fuzz() -> bool {
    Command::new(cargo())
        .args(["fuzz", "--version"])
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false)
}

/// Runs the decoder fuzz target for a few seconds.
pub fn run_briefly() -> Result<(), Error> {
    let root = repo_root();
    let secs: u64 = std::env::var("AUVNAV_FUZZ_SECS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(20);
    if have_cargo_fuzz() {
        let built = Command::new(cargo())
            .current_dir(&root)
            .env("RUSTC_BOOTSTRAP", "1")
            .args(["fuzz", "build", "decode", "-s", "none"])
            .status()
            .map(|s| s.success())
            .unwrap_or(false);
        if built {
            println!("  cargo fuzz run decode ({secs} s, RUSTC_BOOTSTRAP=1, no sanitizer)");
            let corpus = root.join("fuzz/corpus/decode");
            std::fs::create_dir_all(&corpus).map_err(Error::io(&corpus))?;
            return run(Command::new(cargo())
                .current_dir(&root)
                .env("RUSTC_BOOTSTRAP", "1")
                .args(["fuzz", "run", "decode", "-s", "none", "--"])
                .arg(format!("-max_total_time={secs}"))
                .arg("-rss_limit_mb=2048"));
        }
        println!("  cargo fuzz build failed; running the stable random-input fuzz instead");
    } else {
        println!("  cargo-fuzz not installed; running the stable random-input fuzz ({secs} s)");
    }
    run(Command::new(cargo())
        .current_dir(&root)
        .env("AUVNAV_FUZZ_SECS", secs.to_string())
        .args([
            "test",
            "--release",
            // --workspace, not -p: the same feature resolution as the suite's test build,
            // so the fuzz test reuses its artifacts instead of compiling the dependencies
            // again.
            "--workspace",
            "--test",
            "fuzz_decode",
            "--",
            "--nocapture",
            "timed_random_run",
        ]))
}
