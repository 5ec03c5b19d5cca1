//! rust-mavlink (the `mavlink` crate: its own generated dialect, encoder, parser and
//! `connect()`) as a client of the auvnav-bridge binary on 127.0.0.1: an implementation that
//! shares no code with the bridge's framing reads its HEARTBEAT and GLOBAL_POSITION_INT, reads
//! and sets a parameter, and feeds it sensors.
//!
//! The binary is `target/release/auvnav-bridge` (or `$AUVNAV_BRIDGE`); `cargo test --release
//! --workspace` builds it with the bridge's own integration tests. A missing binary fails the
//! test. Waits are on messages with generous timeouts, never on wall-clock bounds.

use std::net::UdpSocket;
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::{channel, Receiver};
use std::sync::Arc;
use std::time::{Duration, Instant};

use mavlink::dialects::development::*;
use mavlink::{MavConnection, MavHeader};

const LAT: i32 = 445_800_000;
const LON: i32 = 334_600_000;

fn bridge_binary() -> PathBuf {
    if let Some(p) = std::env::var_os("AUVNAV_BRIDGE") {
        return PathBuf::from(p);
    }
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/release/auvnav-bridge")
}

fn free_port() -> u16 {
    UdpSocket::bind("127.0.0.1:0")
        .and_then(|s| s.local_addr())
        .map(|a| a.port())
        .expect("a free UDP port on 127.0.0.1")
}

/// Kills the bridge when the test ends, however it ends.
struct Running(Child);

impl Drop for Running {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

type Conn = Arc<dyn MavConnection<MavMessage> + Send + Sync>;

/// Every message the connection receives, on a channel (recv() blocks; the thread ends with
/// the process).
fn receiver(conn: Conn) -> Receiver<(MavHeader, MavMessage)> {
    let (tx, rx) = channel();
    std::thread::spawn(move || loop {
        match conn.recv() {
            Ok(m) => {
                if tx.send(m).is_err() {
                    return;
                }
            }
            Err(mavlink::error::MessageReadError::Io(e))
                if e.kind() != std::io::ErrorKind::WouldBlock
                    && e.kind() != std::io::ErrorKind::TimedOut =>
            {
                return
            }
            Err(_) => {}
        }
    });
    rx
}

/// The first message from the bridge (system 1, component 1) that `pick` accepts.
fn wait<T>(
    rx: &Receiver<(MavHeader, MavMessage)>,
    secs: u64,
    mut pick: impl FnMut(&MavMessage) -> Option<T>,
) -> Option<T> {
    let end = Instant::now() + Duration::from_secs(secs);
    while let Some(left) = end.checked_duration_since(Instant::now()) {
        match rx.recv_timeout(left) {
            Ok((h, m)) if h.system_id == 1 && h.component_id == 1 => {
                if let Some(t) = pick(&m) {
                    return Some(t);
                }
            }
            Ok(_) => {}
            Err(_) => return None,
        }
    }
    None
}

#[test]
fn rust_mavlink_reads_heartbeat_position_and_parameters_from_the_bridge() {
    let bin = bridge_binary();
    assert!(
        bin.exists(),
        "{} not built (cargo build --release -p auvnav-mavlink-bridge)",
        bin.display()
    );
    let (p_in, p_gcs) = (free_port(), free_port());
    let dir = std::env::temp_dir().join(format!("auvnav-mavlink-client-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cfg = dir.join("bridge.toml");
    std::fs::write(
        &cfg,
        "[origin]\nlat_deg = 44.58\nlon_deg = 33.46\n[rates]\nheartbeat = 5.0\nposition = 10.0\nstatus = 5.0\n",
    )
    .unwrap();
    // The ground station listens first, so the bridge's first frames are not lost.
    let mut gcs = mavlink::connect::<MavMessage>(&format!("udpin:127.0.0.1:{p_gcs}")).unwrap();
    gcs.set_protocol_version(mavlink::MavlinkVersion::V2);
    let gcs: Conn = Arc::new(gcs);
    let rx = receiver(gcs.clone());
    let _bridge = Running(
        Command::new(&bin)
            .args(["--input", &format!("udpin:127.0.0.1:{p_in}")])
            .args(["--output", &format!("udpout:127.0.0.1:{p_gcs}")])
            .arg("--config")
            .arg(&cfg)
            .args(["--log-level", "warn"])
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .spawn()
            .expect("start the bridge"),
    );

    let hb = wait(&rx, 30, |m| match m {
        MavMessage::HEARTBEAT(h) => Some(h.clone()),
        _ => None,
    })
    .expect("a HEARTBEAT from system 1, component 1");
    assert_eq!(hb.mavtype, MavType::MAV_TYPE_SUBMARINE);
    assert_eq!(hb.autopilot, MavAutopilot::MAV_AUTOPILOT_GENERIC);
    assert!(hb.base_mode.is_empty(), "no flight mode is claimed");

    // Sensors through rust-mavlink too: a depth and a range consistent with x0 = 0 (a buoy
    // 10 m north of the origin), which gives the first position fix.
    let mut sensors = mavlink::connect::<MavMessage>(&format!("udpout:127.0.0.1:{p_in}")).unwrap();
    sensors.set_protocol_version(mavlink::MavlinkVersion::V2);
    let h = |compid: u8, seq: u8| MavHeader {
        system_id: 1,
        component_id: compid,
        sequence: seq,
    };
    for k in 0..5u8 {
        let t = 1.0 + 0.1 * k as f64;
        sensors
            .send(
                &h(158, k),
                &MavMessage::SCALED_PRESSURE2(SCALED_PRESSURE2_DATA {
                    time_boot_ms: (t * 1000.0) as u32,
                    press_abs: 1013.25,
                    ..Default::default()
                }),
            )
            .unwrap();
        sensors
            .send(
                &h(25, k),
                &MavMessage::RANGING_BEACON(RANGING_BEACON_DATA {
                    time_usec: ((t + 0.01) * 1e6) as u64,
                    beacon_id: 1,
                    range: 10_000,
                    lat: LAT + 900,
                    lon: LON,
                    hacc_est: u32::MAX,
                    vacc_est: u32::MAX,
                    range_accuracy: u32::MAX,
                    ..Default::default()
                }),
            )
            .unwrap();
    }
    let g = wait(&rx, 30, |m| match m {
        MavMessage::GLOBAL_POSITION_INT(g) => Some(g.clone()),
        _ => None,
    })
    .expect("GLOBAL_POSITION_INT after the first fix");
    // At the origin within a metre (1e-7° of latitude ≈ 1.1 cm).
    assert!(
        (g.lat - LAT).abs() < 100 && (g.lon - LON).abs() < 150,
        "{g:?}"
    );

    // Parameters: read one by name, set it, read the echo.
    let me = MavHeader {
        system_id: 255,
        component_id: 190,
        sequence: 0,
    };
    let read = MavMessage::PARAM_REQUEST_READ(PARAM_REQUEST_READ_DATA {
        param_index: -1,
        target_system: 1,
        target_component: 1,
        param_id: "NAV_GATE_SIGMA".into(),
    });
    let value_of = |m: &MavMessage| match m {
        MavMessage::PARAM_VALUE(p) if p.param_id.to_str().ok() == Some("NAV_GATE_SIGMA") => {
            Some(p.param_value)
        }
        _ => None,
    };
    // udpin answers the most recent sender: the bridge has written to us by now.
    gcs.send(&me, &read).unwrap();
    assert_eq!(wait(&rx, 30, value_of), Some(5.0));
    gcs.send(
        &me,
        &MavMessage::PARAM_SET(PARAM_SET_DATA {
            param_value: 4.5,
            target_system: 1,
            target_component: 1,
            param_id: "NAV_GATE_SIGMA".into(),
            param_type: MavParamType::MAV_PARAM_TYPE_REAL32,
        }),
    )
    .unwrap();
    assert_eq!(wait(&rx, 30, value_of), Some(4.5));
    gcs.send(&me, &read).unwrap();
    assert_eq!(wait(&rx, 30, value_of), Some(4.5));
    let _ = std::fs::remove_dir_all(&dir);
}
