//! The decode-to-Measurement path as one function over arbitrary bytes, shared by the
//! cargo-fuzz target (`fuzz/fuzz_targets/decode.rs`) and the stable-Rust random-input test
//! (`tests/fuzz_decode.rs`). It panics only when an invariant breaks:
//! - parsing never panics and never reads past its input;
//! - the same bytes parsed as one datagram or as a stream split anywhere give the same frames;
//! - every measurement that reaches the navigator is finite, has a finite, non-decreasing time,
//!   a depth not above the surface tolerance, and a non-negative range.

use std::time::Instant;

use auvnav_mavlink_dialect::auvnav::MavMessage;
use auvnav_model::nav::Estimate;
use auvnav_model::{Measurement, MeasurementKind, State12};
use mavlink_core::{Message, MessageData};

use crate::bridge::{Core, Estimator, LogLevel};
use crate::config::{compid, ClockMode, Config};
use crate::framing::FrameParser;

/// Message ids the decoder understands (and SET_GPS_GLOBAL_ORIGIN), for structured inputs.
#[allow(deprecated)] // SET_GPS_GLOBAL_ORIGIN: superseded, still sent by ArduSub and GCSs.
pub const SENSOR_IDS: [u32; 14] = {
    let mut ids = [auvnav_mavlink_dialect::auvnav::SET_GPS_GLOBAL_ORIGIN_DATA::ID; 14];
    let mut i = 0;
    while i < crate::decode::SENSOR_IDS.len() {
        ids[i] = crate::decode::SENSOR_IDS[i];
        i += 1;
    }
    ids
};
/// (system, component) pairs the default configuration listens to.
pub const SENDERS: [(u8, u8); 9] = [
    (1, compid::AHRS),
    (1, compid::IMU),
    (1, compid::DVL),
    (1, compid::DEPTH),
    (1, compid::MODEM),
    (1, compid::AUTOPILOT),
    (101, compid::GPS),
    (102, compid::GPS),
    (7, 7),
];

/// A MAVLink 2 frame with a correct checksum around an arbitrary payload.
pub fn frame_with_crc(msgid: u32, sys: u8, comp: u8, seq: u8, payload: &[u8]) -> Vec<u8> {
    let payload = &payload[..payload.len().min(255)];
    let mut f = vec![
        0xFD,
        payload.len() as u8,
        0,
        0,
        seq,
        sys,
        comp,
        (msgid & 0xFF) as u8,
        ((msgid >> 8) & 0xFF) as u8,
        ((msgid >> 16) & 0xFF) as u8,
    ];
    f.extend_from_slice(payload);
    let crc = mavlink_core::calculate_crc(&f[1..], MavMessage::extra_crc(msgid));
    f.extend_from_slice(&crc.to_le_bytes());
    f
}

/// Turns fuzz bytes into a mix of raw bytes and checksum-valid sensor frames with arbitrary
/// payloads (so the decoder sees NaN, infinities, huge and negative values, not only noise).
pub fn structured(data: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(data.len() * 2);
    let mut i = 0;
    let mut seq = 0u8;
    while i < data.len() {
        let op = data[i];
        i += 1;
        let n = (data.get(i).copied().unwrap_or(0) as usize).min(data.len().saturating_sub(i + 1));
        i += 1;
        let chunk = &data[i.min(data.len())..(i + n).min(data.len())];
        i += n;
        if op & 0x80 == 0 {
            out.extend_from_slice(chunk);
        } else {
            let id = SENSOR_IDS[(op & 0x0F) as usize % SENSOR_IDS.len()];
            let (s, c) = SENDERS[((op >> 4) & 0x07) as usize % SENDERS.len()];
            out.extend(frame_with_crc(id, s, c, seq, chunk));
            seq = seq.wrapping_add(1);
        }
    }
    out
}

struct Checker {
    est: Estimate,
    last_t: f64,
    tolerance: f64,
}

impl Estimator for Checker {
    fn push(
        &mut self,
        m: &Measurement,
    ) -> Result<Option<crate::bridge::Innovation>, crate::bridge::PushError> {
        assert!(
            m.t.is_finite() && m.t >= self.last_t,
            "time {} after {}",
            m.t,
            self.last_t
        );
        assert!(m.kind.is_finite(), "non-finite measurement {m:?}");
        match m.kind {
            MeasurementKind::Depth(z) => assert!(z >= -self.tolerance, "depth {z}"),
            MeasurementKind::SlantRange { range, .. } => assert!(range >= 0.0, "range {range}"),
            _ => {}
        }
        self.last_t = m.t;
        self.est.t = m.t;
        Ok(None)
    }
    fn estimate(&self) -> &Estimate {
        &self.est
    }
}

fn frames_of(parser: &mut FrameParser, chunks: &[&[u8]]) -> Vec<(u32, u8, u32)> {
    let mut v = Vec::new();
    for c in chunks {
        parser.push(c, None, &mut |f| {
            v.push((f.header.system_id, f.header.sequence, f.msg.message_id()))
        });
    }
    parser.finish(None, &mut |f| {
        v.push((f.header.system_id, f.header.sequence, f.msg.message_id()))
    });
    v
}

/// Runs the whole path over `data`; panics when an invariant breaks. Returns how many
/// measurements reached the estimator (so callers can check the input was not all noise).
pub fn decode_bytes(data: &[u8]) -> u64 {
    let bytes = if data.first().is_some_and(|b| b & 1 == 1) {
        structured(&data[1..])
    } else {
        data.to_vec()
    };
    // Datagram and split stream agree.
    let whole = frames_of(&mut FrameParser::new(), &[&bytes]);
    let split = data.get(1).map_or(0, |b| *b as usize * bytes.len() / 256);
    let parts = frames_of(&mut FrameParser::new(), &[&bytes[..split], &bytes[split..]]);
    assert_eq!(whole, parts, "split at {split} changed the frames");

    let mut pushed = 0;
    for clock in [ClockMode::Source, ClockMode::Wall] {
        let mut cfg = Config::default();
        cfg.timing.clock = clock;
        // The built-in origin, named as given: otherwise every input warns about it on
        // stderr (the brief CI fuzz run printed 930 000 such lines, a 95 MB log).
        cfg.origin.given = true;
        let tol = cfg.water.above_surface_tolerance_m;
        let start = Instant::now();
        let mut core = Core::new(
            cfg,
            Box::new(move |t0| Checker {
                est: Estimate {
                    t: t0,
                    state: State12::zeros(),
                    covariance: auvnav_model::Cov12::identity().into(),
                    health: Default::default(),
                    biases: Default::default(),
                },
                last_t: f64::NEG_INFINITY,
                tolerance: tol,
            }),
            start,
            LogLevel::Error,
            None,
        );
        let mut parser = FrameParser::new();
        let mut out = Vec::new();
        parser.push_datagram(&bytes, None, &mut |f| {
            core.on_frame(true, &f.header, &f.msg, Instant::now(), &mut out)
        });
        // Encoding what came out never panics either.
        let mut buf = [0u8; crate::framing::MAX_FRAME];
        for m in out.drain(..) {
            core.frame(&m, &mut buf);
        }
        pushed += core.counters.measurements;
    }
    pushed
}
