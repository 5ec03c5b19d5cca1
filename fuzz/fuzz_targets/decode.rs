//! libFuzzer target: arbitrary bytes (and checksum-valid sensor frames built from them)
//! through the bridge's framing, decoder, clock and core; see `auvnav_bridge::fuzzing`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = auvnav_bridge::fuzzing::decode_bytes(data);
});
