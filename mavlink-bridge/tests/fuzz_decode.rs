//! Stable-Rust fuzzing of the decode-to-Measurement path: random and structured byte strings
//! through [`auvnav_bridge::fuzzing::decode_bytes`] (the same function the cargo-fuzz target
//! calls). Seeded, so a failure reproduces; `AUVNAV_FUZZ_INPUTS` sets how many inputs the
//! seeded run takes, `AUVNAV_FUZZ_SECS` runs it for a time instead (xtask uses it when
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

/// A seeded run of a counted number of inputs (`AUVNAV_FUZZ_INPUTS`, default 3000), or, when
/// `AUVNAV_FUZZ_SECS` is set, for that many seconds (xtask uses it when cargo-fuzz is not
/// installed). Either way it runs, counts what it ran and checks that inputs reached the
/// estimator.
#[test]
fn timed_random_run() {
    let secs: Option<f64> = std::env::var("AUVNAV_FUZZ_SECS")
        .ok()
        .and_then(|s| s.parse().ok())
        .filter(|s: &f64| *s > 0.0);
    let inputs: u64 = std::env::var("AUVNAV_FUZZ_INPUTS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(3000);
    let mut runner = TestRunner::new_with_rng(
        PtConfig::default(),
        TestRng::from_seed(RngAlgorithm::ChaCha, &[7u8; 32]),
    );
    let strat = proptest::collection::vec(any::<u8>(), 0..2000);
    let end = secs.map(|s| Instant::now() + Duration::from_secs_f64(s));
    let (mut n, mut pushed) = (0u64, 0u64);
    while match end {
        Some(end) => Instant::now() < end,
        None => n < inputs,
    } {
        let mut data = strat.new_tree(&mut runner).expect("strategy").current();
        if n % 2 == 1 {
            if let Some(b) = data.first_mut() {
                *b |= 1;
            }
        }
        pushed += decode_bytes(&data);
        n += 1;
    }
    println!("fuzz_decode: {n} inputs, {pushed} measurements reached the estimator");
    match secs {
        Some(_) => assert!(n > 0, "no input ran"),
        None => assert_eq!(n, inputs),
    }
    assert!(
        pushed > 0,
        "{n} inputs and no measurement reached the estimator"
    );
}
