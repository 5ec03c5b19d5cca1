//! Brief fuzzing of the MAVLink decode-to-Measurement path (filled by the bridge work).

/// Runs the decoder fuzz target for a few seconds.
pub fn run_briefly() -> Result<(), String> {
    println!("  (no fuzz target yet)");
    Ok(())
}
