//! Finds MAVLink 1 and 2 frames in a byte stream that may carry anything else: garbage,
//! truncated frames, bad checksums, unknown ids. Every candidate that fails is retried from its
//! second byte, so a valid frame hidden behind a false start is never lost, and every drop is
//! counted by reason.

use auvnav_mavlink_dialect::auvnav::MavMessage;
use mavlink_core::{
    MAVLinkV2MessageRaw, MavHeader, MavlinkVersion, Message, SigningConfig, SigningData,
};

const STX_V1: u8 = 0xFE;
const STX_V2: u8 = 0xFD;
const IFLAG_SIGNED: u8 = 0x01;
/// Largest possible frame (MAVLink 2, signed).
pub const MAX_FRAME: usize = 280;

/// Drop counters of one parser (or summed over all links).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct LinkCounters {
    /// Frames with a valid checksum and a known id.
    pub frames_ok: u64,
    /// Candidate frames with a bad checksum.
    pub bad_crc: u64,
    /// Candidate frames with an id not in the dialect (their checksum cannot be checked).
    pub unknown_id: u64,
    /// Valid frames whose payload did not decode (an invalid enum value).
    pub parse_error: u64,
    /// Frames refused because signing is required and they were not signed (MAVLink 1, or
    /// MAVLink 2 without a signature).
    pub unsigned_dropped: u64,
    /// Signed frames whose signature does not verify (another key, or altered).
    pub bad_signature: u64,
    /// Signed frames whose signing timestamp is not newer than the last one accepted from the
    /// same stream (link id, system, component) on this link, or a new stream's older than a
    /// minute: replays.
    pub replayed: u64,
    /// Datagrams the kernel dropped because the socket's receive buffer was full
    /// (SO_RXQ_OVFL; UDP links only).
    pub kernel_drops: u64,
    /// Bytes skipped while looking for a start marker.
    pub garbage_bytes: u64,
    /// Candidates cut off by the end of a datagram or stream.
    pub truncated: u64,
}

impl std::ops::AddAssign for LinkCounters {
    fn add_assign(&mut self, o: LinkCounters) {
        self.frames_ok += o.frames_ok;
        self.bad_crc += o.bad_crc;
        self.unknown_id += o.unknown_id;
        self.parse_error += o.parse_error;
        self.unsigned_dropped += o.unsigned_dropped;
        self.bad_signature += o.bad_signature;
        self.replayed += o.replayed;
        self.kernel_drops += o.kernel_drops;
        self.garbage_bytes += o.garbage_bytes;
        self.truncated += o.truncated;
    }
}

impl std::iter::Sum for LinkCounters {
    fn sum<I: Iterator<Item = LinkCounters>>(it: I) -> Self {
        let mut c = LinkCounters::default();
        for o in it {
            c += o;
        }
        c
    }
}

impl LinkCounters {
    /// Frames (and kernel-dropped datagrams) lost: bad CRC, unknown id, bad payload, every
    /// signing failure, truncated candidates and kernel receive drops.
    pub fn dropped(&self) -> u64 {
        self.bad_crc
            + self.unknown_id
            + self.parse_error
            + self.signing_failures()
            + self.truncated
            + self.kernel_drops
    }

    /// Frames refused by signing, all reasons.
    pub fn signing_failures(&self) -> u64 {
        self.unsigned_dropped + self.bad_signature + self.replayed
    }

    /// Frames that arrived, good or lost (`frames_ok + dropped()`).
    pub fn received(&self) -> u64 {
        self.frames_ok + self.dropped()
    }
}

/// A decoded frame.
#[derive(Debug, Clone)]
pub struct Frame {
    /// Sender and sequence.
    pub header: MavHeader,
    /// Wire version.
    pub version: MavlinkVersion,
    /// The message.
    pub msg: MavMessage,
}

/// A new signed stream more than this much older than now is refused (10 µs units: 1 min).
const SIGNING_NEW_STREAM_AGE: u64 = 60 * 100_000;

/// The MAVLink signing clock now: 10 µs units since 2015-01-01 00:00 UTC.
fn signing_now() -> u64 {
    const EPOCH_2015: u64 = 1_420_070_400;
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_micros() as u64 / 10)
        .saturating_sub(EPOCH_2015 * 100_000)
}

/// Why a signing key could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum KeyError {
    /// The file could not be read.
    #[error("signing key {path}: {source}")]
    Io {
        /// The key file.
        path: String,
        /// Cause.
        source: std::io::Error,
    },
    /// Neither 32 raw bytes nor 64 hex digits.
    #[error("signing key {path}: want 32 raw bytes or 64 hex digits, found {len} bytes")]
    Format {
        /// The key file.
        path: String,
        /// Its length.
        len: usize,
    },
}

/// Loads a 32-byte signing key: a file of exactly 32 raw bytes, or 64 hex digits.
pub fn load_key(path: &std::path::Path) -> Result<[u8; 32], KeyError> {
    let bytes = std::fs::read(path).map_err(|source| KeyError::Io {
        path: path.display().to_string(),
        source,
    })?;
    let mut k = [0u8; 32];
    if bytes.len() == 32 {
        k.copy_from_slice(&bytes);
        return Ok(k);
    }
    let text = String::from_utf8_lossy(&bytes);
    let hex = text.trim().as_bytes();
    let digit = |c: u8| (c as char).to_digit(16).map(|d| d as u8);
    if hex.len() == 64 {
        let mut ok = true;
        for (i, b) in k.iter_mut().enumerate() {
            match (digit(hex[2 * i]), digit(hex[2 * i + 1])) {
                (Some(h), Some(l)) => *b = h << 4 | l,
                _ => ok = false,
            }
        }
        if ok {
            return Ok(k);
        }
    }
    Err(KeyError::Format {
        path: path.display().to_string(),
        len: bytes.len(),
    })
}

/// Builds the signing state shared by the parsers and the encoder.
pub fn signing_data(key: [u8; 32], link_id: u8) -> SigningData {
    SigningData::from_config(SigningConfig::new(key, link_id, true, false))
}

/// Incremental frame finder with its own buffer and counters.
pub struct FrameParser {
    buf: Vec<u8>,
    start: usize,
    /// Last accepted signing timestamp per (link id, system, component), to tell a replay
    /// from a bad signature.
    signed_last: std::collections::HashMap<(u8, u8, u8), u64>,
    /// What this parser has seen.
    pub counters: LinkCounters,
}

impl Default for FrameParser {
    fn default() -> Self {
        Self::new()
    }
}

enum Candidate {
    /// Need more bytes.
    Incomplete,
    /// Not a frame here: skip one byte.
    Reject,
    /// A frame of this many bytes.
    Frame(usize),
}

impl FrameParser {
    /// An empty parser.
    pub fn new() -> Self {
        FrameParser {
            buf: Vec::with_capacity(4 * MAX_FRAME),
            start: 0,
            signed_last: std::collections::HashMap::new(),
            counters: LinkCounters::default(),
        }
    }

    /// Forgets buffered bytes (a new connection), keeping the counters.
    pub fn reset(&mut self) {
        self.buf.clear();
        self.start = 0;
    }

    /// Feeds bytes; calls `on_frame` for each valid frame in order.
    pub fn push(
        &mut self,
        data: &[u8],
        signing: Option<&SigningData>,
        on_frame: &mut dyn FnMut(Frame),
    ) {
        if self.start > 0 && self.start == self.buf.len() {
            self.buf.clear();
            self.start = 0;
        }
        self.buf.extend_from_slice(data);
        self.scan(false, signing, on_frame);
        // Keep the buffer small: drop what has been consumed.
        if self.start > 2 * MAX_FRAME || self.start == self.buf.len() {
            self.buf.drain(..self.start);
            self.start = 0;
        }
    }

    /// End of a datagram (or of the stream): no more bytes will complete a pending candidate.
    /// Pending candidates are counted truncated and the bytes after their marker rescanned.
    pub fn finish(&mut self, signing: Option<&SigningData>, on_frame: &mut dyn FnMut(Frame)) {
        self.scan(true, signing, on_frame);
        self.buf.clear();
        self.start = 0;
    }

    /// Convenience: one whole datagram.
    pub fn push_datagram(
        &mut self,
        data: &[u8],
        signing: Option<&SigningData>,
        on_frame: &mut dyn FnMut(Frame),
    ) {
        self.push(data, signing, on_frame);
        self.finish(signing, on_frame);
    }

    fn scan(
        &mut self,
        at_end: bool,
        signing: Option<&SigningData>,
        on_frame: &mut dyn FnMut(Frame),
    ) {
        loop {
            // Find a marker.
            let rest = &self.buf[self.start..];
            match rest.iter().position(|&b| b == STX_V1 || b == STX_V2) {
                Some(i) => {
                    self.counters.garbage_bytes += i as u64;
                    self.start += i;
                }
                None => {
                    self.counters.garbage_bytes += rest.len() as u64;
                    self.start = self.buf.len();
                    return;
                }
            }
            match self.candidate(signing, on_frame) {
                Candidate::Incomplete => {
                    if at_end {
                        self.counters.truncated += 1;
                        self.counters.garbage_bytes += 1;
                        self.start += 1;
                    } else {
                        return;
                    }
                }
                Candidate::Reject => {
                    self.counters.garbage_bytes += 1;
                    self.start += 1;
                }
                Candidate::Frame(n) => self.start += n,
            }
        }
    }

    fn candidate(
        &mut self,
        signing: Option<&SigningData>,
        on_frame: &mut dyn FnMut(Frame),
    ) -> Candidate {
        let b = &self.buf[self.start..];
        let v2 = b[0] == STX_V2;
        let hdr = if v2 { 10 } else { 6 };
        if b.len() < hdr {
            return Candidate::Incomplete;
        }
        let len = b[1] as usize;
        let (iflags, seq, sys, comp, msgid, signed) = if v2 {
            let iflags = b[2];
            if iflags & !IFLAG_SIGNED != 0 {
                // 32-bit system ids and unknown flags are not accepted (pymavlink has none).
                return Candidate::Reject;
            }
            let id = u32::from_le_bytes([b[7], b[8], b[9], 0]);
            (iflags, b[4], b[5], b[6], id, iflags & IFLAG_SIGNED != 0)
        } else {
            (0, b[2], b[3], b[4], b[5] as u32, false)
        };
        let total = hdr + len + 2 + if signed { 13 } else { 0 };
        if b.len() < total {
            return Candidate::Incomplete;
        }
        // Unknown ids cannot have their checksum checked.
        if MavMessage::default_message_from_id(msgid).is_none() {
            self.counters.unknown_id += 1;
            return Candidate::Reject;
        }
        let extra = MavMessage::extra_crc(msgid);
        let crc_calc = mavlink_core::calculate_crc(&b[1..hdr + len], extra);
        let crc_wire = u16::from_le_bytes([b[hdr + len], b[hdr + len + 1]]);
        if crc_calc != crc_wire {
            self.counters.bad_crc += 1;
            return Candidate::Reject;
        }
        if let Some(sd) = signing {
            if !(v2 && signed) {
                self.counters.unsigned_dropped += 1;
                // A whole valid frame: skip it entirely.
                return Candidate::Frame(total);
            }
            let mut raw = MAVLinkV2MessageRaw::new();
            raw.as_mut_slice()[..total].copy_from_slice(&b[..total]);
            let stream = (raw.signature_link_id(), sys, comp);
            let stamp = raw.signature_timestamp();
            if !sd.verify_signature(&raw) {
                // The verifier refuses old timestamps before it checks the signature.
                let replay = match self.signed_last.get(&stream) {
                    Some(&last) => stamp <= last,
                    None => stamp + SIGNING_NEW_STREAM_AGE < signing_now(),
                };
                if replay {
                    self.counters.replayed += 1;
                } else {
                    self.counters.bad_signature += 1;
                }
                return Candidate::Frame(total);
            }
            self.signed_last.insert(stream, stamp);
        }
        let _ = iflags;
        let version = if v2 {
            MavlinkVersion::V2
        } else {
            MavlinkVersion::V1
        };
        let payload = &b[hdr..hdr + len];
        match MavMessage::parse(version, msgid, payload) {
            Ok(msg) => {
                self.counters.frames_ok += 1;
                on_frame(Frame {
                    header: MavHeader {
                        system_id: sys as u32,
                        component_id: comp,
                        sequence: seq,
                    },
                    version,
                    msg,
                });
            }
            Err(_) => self.counters.parse_error += 1,
        }
        Candidate::Frame(total)
    }
}

/// Serialises a message into `out` as MAVLink 2 (signed when `signing` is given) and returns
/// its length.
pub fn encode_v2(
    header: MavHeader,
    msg: &MavMessage,
    signing: Option<&SigningData>,
    out: &mut [u8; MAX_FRAME],
) -> usize {
    let mut raw = MAVLinkV2MessageRaw::new();
    match signing {
        Some(sd) => {
            raw.serialize_message_for_signing(header, msg);
            sd.sign_message(&mut raw);
        }
        None => raw.serialize_message(header, msg),
    }
    let bytes = raw.raw_bytes();
    out[..bytes.len()].copy_from_slice(bytes);
    bytes.len()
}

/// Serialises a message as MAVLink 1 (tests and old peers).
pub fn encode_v1(header: MavHeader, msg: &MavMessage) -> Vec<u8> {
    let mut raw = mavlink_core::MAVLinkV1MessageRaw::new();
    raw.serialize_message(header, msg);
    raw.raw_bytes().to_vec()
}

#[cfg(test)]
mod tests {
    use super::*;
    use auvnav_mavlink_dialect::auvnav::*;

    #[test]
    fn keys_load_from_raw_bytes_or_hex_and_bad_ones_name_the_file() {
        let dir = std::env::temp_dir().join(format!("auvnav-key-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let raw = dir.join("raw");
        std::fs::write(&raw, [7u8; 32]).unwrap();
        assert_eq!(load_key(&raw).unwrap(), [7u8; 32]);
        let hex = dir.join("hex");
        std::fs::write(&hex, format!("{}\n", "0a".repeat(32))).unwrap();
        assert_eq!(load_key(&hex).unwrap(), [10u8; 32]);
        let bad = dir.join("bad");
        std::fs::write(&bad, "zz".repeat(32)).unwrap();
        let e = load_key(&bad).unwrap_err();
        assert!(matches!(e, KeyError::Format { len: 64, .. }) && e.to_string().contains("bad"));
        assert!(matches!(
            load_key(&dir.join("none")),
            Err(KeyError::Io { .. })
        ));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    fn hb() -> MavMessage {
        MavMessage::HEARTBEAT(HEARTBEAT_DATA {
            mavtype: MavType::MAV_TYPE_SUBMARINE,
            ..Default::default()
        })
    }

    fn hdr(seq: u8) -> MavHeader {
        MavHeader {
            system_id: 1,
            component_id: 1,
            sequence: seq,
        }
    }

    fn v2(seq: u8, m: &MavMessage) -> Vec<u8> {
        let mut b = [0u8; MAX_FRAME];
        let n = encode_v2(hdr(seq), m, None, &mut b);
        b[..n].to_vec()
    }

    fn collect(p: &mut FrameParser, chunks: &[&[u8]]) -> Vec<Frame> {
        let mut v = Vec::new();
        for c in chunks {
            p.push(c, None, &mut |f| v.push(f));
        }
        v
    }

    #[test]
    fn v1_and_v2_frames_split_anywhere_are_found() {
        let mut stream = v2(1, &hb());
        stream.extend(encode_v1(hdr(2), &hb()));
        stream.extend(v2(3, &hb()));
        for split in 0..stream.len() {
            let mut p = FrameParser::new();
            let f = collect(&mut p, &[&stream[..split], &stream[split..]]);
            assert_eq!(
                f.iter().map(|f| f.header.sequence).collect::<Vec<_>>(),
                vec![1, 2, 3]
            );
            assert_eq!(f[1].version, MavlinkVersion::V1);
            assert_eq!(p.counters.garbage_bytes, 0);
        }
    }

    #[test]
    fn garbage_bad_crc_truncation_and_unknown_ids_are_counted_and_skipped() {
        let good = v2(7, &hb());
        let mut bad_crc = v2(8, &hb());
        let n = bad_crc.len();
        bad_crc[n - 1] ^= 0x55;
        let truncated = &v2(9, &hb())[..8];
        let mut unknown = v2(10, &hb());
        unknown[7] = 0x39; // id 0x39 = 57 is not defined
        unknown[8] = 0x30;
        let mut stream = vec![0x00, 0x11, 0x22];
        stream.extend(&bad_crc);
        stream.extend(truncated);
        stream.extend(&unknown);
        stream.extend(&good);
        let mut p = FrameParser::new();
        let mut got = Vec::new();
        p.push_datagram(&stream, None, &mut |f| got.push(f.header.sequence));
        assert_eq!(got, vec![7]);
        assert_eq!(p.counters.frames_ok, 1);
        assert!(p.counters.bad_crc >= 1);
        assert!(p.counters.unknown_id >= 1);
        assert!(p.counters.garbage_bytes >= 3);
    }

    #[test]
    fn truncated_frame_at_datagram_end_does_not_eat_the_next_datagram() {
        let mut p = FrameParser::new();
        let mut got = Vec::new();
        let f = v2(1, &hb());
        p.push_datagram(&f[..f.len() - 3], None, &mut |f| {
            got.push(f.header.sequence)
        });
        p.push_datagram(&v2(2, &hb()), None, &mut |f| got.push(f.header.sequence));
        assert_eq!(got, vec![2]);
        assert_eq!(p.counters.truncated, 1);
    }

    #[test]
    fn invalid_enum_value_is_a_parse_error_not_a_stop() {
        // HEARTBEAT with autopilot = 250 (not a MAV_AUTOPILOT value), valid checksum.
        let mut f = v2(1, &hb());
        let payload_len = f[1] as usize;
        // HEARTBEAT wire order: custom_mode u32, type u8, autopilot u8, ...
        f[10 + 5] = 250;
        let crc = mavlink_core::calculate_crc(&f[1..10 + payload_len], MavMessage::extra_crc(0));
        f[10 + payload_len..10 + payload_len + 2].copy_from_slice(&crc.to_le_bytes());
        f.extend(v2(2, &hb()));
        let mut p = FrameParser::new();
        let mut got = Vec::new();
        p.push_datagram(&f, None, &mut |f| got.push(f.header.sequence));
        assert_eq!(got, vec![2]);
        assert_eq!(p.counters.parse_error, 1);
    }

    #[test]
    fn signing_drops_unsigned_and_wrongly_signed_frames() {
        let sd = signing_data([7u8; 32], 0);
        let other = signing_data([8u8; 32], 0);
        let mut buf = [0u8; MAX_FRAME];
        let n = encode_v2(hdr(1), &hb(), Some(&sd), &mut buf);
        let signed = buf[..n].to_vec();
        let signed_again = signed.clone();
        let n = encode_v2(hdr(2), &hb(), Some(&other), &mut buf);
        let wrong = buf[..n].to_vec();
        let verifier = signing_data([7u8; 32], 0);
        let mut p = FrameParser::new();
        let mut got = Vec::new();
        for d in [v2(3, &hb()), encode_v1(hdr(4), &hb()), wrong, signed] {
            p.push_datagram(&d, Some(&verifier), &mut |f| got.push(f.header.sequence));
        }
        assert_eq!(got, vec![1]);
        // Unsigned v2 and v1: unsigned; another key: bad signature.
        assert_eq!(p.counters.unsigned_dropped, 2);
        assert_eq!(p.counters.bad_signature, 1);
        // The same signed frame again: a replay (old timestamp).
        p.push_datagram(&signed_again, Some(&verifier), &mut |f| {
            got.push(f.header.sequence)
        });
        assert_eq!(got, vec![1]);
        assert_eq!(p.counters.replayed, 1);
        assert_eq!(p.counters.signing_failures(), 4);
    }
}
