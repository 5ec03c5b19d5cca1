//! Stable-Rust fuzzing of the decode-to-Measurement path: random and structured byte strings
//! through [`auvnav_bridge::fuzzing::decode_bytes`] (the same function the cargo-fuzz target
//! calls). Seeded, so a failure reproduces; `AUVNAV_FUZZ_SECS` runs longer (xtask uses it when
//! cargo-fuzz is not installed).

use std::time::{Duration, Instant};

use auvnav_bridge::fuzzing::decode_bytes;
use proptest::prelude::*;
use proptest::strategy::ValueTree;
use proptest::test_runner::{Config as PtConfig, RngAlgorithm, TestRng, TestRunner};

proptest! {
    #![proptest_config(PtConfig { cases: 2000, ..PtConfig::default() })]

    #[test]
    fn random_bytes_never_break_an_invariant(data in proptest::collection::vec(any::<u8>(), 0..1200)) {
        let _ = decode_bytes(&data);
    }

    #[test]
    fn structured_frames_never_break_an_invariant(mut data in proptest::collection::vec(any::<u8>(), 0..1200)) {
        if let Some(b) = data.first_mut() {
            *b |= 1;
        }
        let _ = decode_bytes(&data);
    }
}

/// The structured generator reaches the estimator (the fuzz is not only exercising the framer).
#[test]
fn structured_inputs_produce_measurements() {
    let mut total = 0;
    for seed in 0..200u32 {
        let mut data = vec![1u8];
        for k in 0..40u32 {
            let x = seed
                .wrapping_mul(2_654_435_761)
                .wrapping_add(k.wrapping_mul(40_503));
            data.extend_from_slice(&[0x80 | (x as u8 & 0x7F), 40]);
            data.extend((0..40).map(|i| (x >> (i % 24)) as u8));
        }
        total += decode_bytes(&data);
    }
    assert!(
        total > 100,
        "only {total} measurements from structured inputs"
    );
}

/// Runs for `AUVNAV_FUZZ_SECS` seconds (default 0: skipped) with a fixed seed.
#[test]
fn timed_random_run() {
    let secs: f64 = std::env::var("AUVNAV_FUZZ_SECS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0.0);
    if secs <= 0.0 {
        return;
    }
    let mut runner = TestRunner::new_with_rng(
        PtConfig::default(),
        TestRng::from_seed(RngAlgorithm::ChaCha, &[7u8; 32]),
    );
    let strat = proptest::collection::vec(any::<u8>(), 0..2000);
    let end = Instant::now() + Duration::from_secs_f64(secs);
    let (mut n, mut pushed) = (0u64, 0u64);
    while Instant::now() < end {
        let mut data = strat.new_tree(&mut runner).expect("strategy").current();
        if n % 2 == 1 {
            if let Some(b) = data.first_mut() {
                *b |= 1;
            }
        }
        pushed += decode_bytes(&data);
        n += 1;
    }
    println!("fuzz_decode: {n} inputs in {secs} s, {pushed} measurements reached the estimator");
}
