//! Loopback latency: a sensor message leaves a UDP socket → the bridge (a real
//! `auvnav-bridge` process with `rates.on_update = true`) decodes and fuses it → its ODOMETRY
//! arrives on another socket. Percentiles over 5000 messages at 500 Hz. Target p99 ≤ 1 ms.
//!
//! `cargo bench -p auvnav-mavlink-bridge --bench latency`
//! (under `cargo test` it does nothing: timing is measured, never asserted).

use std::net::UdpSocket;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use auvnav_bridge::dialect::{MavMessage, RANGING_BEACON_DATA, SCALED_PRESSURE2_DATA};
use auvnav_bridge::framing::{encode_v2, FrameParser, MAX_FRAME};
use mavlink_core::MavHeader;

fn main() {
    if !std::env::args().any(|a| a == "--bench") {
        println!("latency: run with `cargo bench --bench latency`");
        return;
    }
    let bridge = env!("CARGO_BIN_EXE_auvnav-bridge");
    let rx = UdpSocket::bind("127.0.0.1:0").expect("bind");
    rx.set_read_timeout(Some(Duration::from_millis(200)))
        .expect("timeout");
    let tx = UdpSocket::bind("127.0.0.1:0").expect("bind");
    let p_in = {
        let s = UdpSocket::bind("127.0.0.1:0").expect("bind");
        s.local_addr().expect("addr").port()
    };
    let dir = std::env::temp_dir().join(format!("auvnav-latency-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("tmp dir");
    let cfg = dir.join("bridge.toml");
    std::fs::write(
        &cfg,
        "[rates]\nheartbeat = 0.0\nposition = 0.0\nodometry = 0.0\nstatus = 0.0\nstats = 0.0\non_update = true\n[timing]\nclock = \"source\"\n",
    )
    .expect("write config");
    let mut child = Command::new(bridge)
        .args([
            "--config",
            cfg.to_str().expect("utf-8 path"),
            "--log-level",
            "error",
            "--input",
        ])
        .arg(format!("udpin:127.0.0.1:{p_in}"))
        .arg("--output")
        .arg(format!("udpout:{}", rx.local_addr().expect("addr")))
        .stdout(Stdio::null())
        .spawn()
        .expect("start auvnav-bridge");
    std::thread::sleep(Duration::from_millis(500));
    let pid = child.id();
    let mut frame = [0u8; MAX_FRAME];
    let mut buf = [0u8; 2048];
    let mut lat = Vec::with_capacity(5000);
    let mut lost = 0;
    // A position fix first (one range from each buoy, consistent with a vehicle at the origin):
    // the bridge sends no position output before one.
    let origin = auvnav_bridge::geo::Origin::from_deg(44.58, 33.46, 0.0);
    for (id, north, east) in [(1u16, 100.0, 0.0), (2, 0.0, 100.0)] {
        let b = nalgebra::Vector3::new(north, east, 0.0);
        let (lat_e7, lon_e7, _) = origin.e7_from_ned(&b);
        let msg = MavMessage::RANGING_BEACON(RANGING_BEACON_DATA {
            time_usec: 999_000 + id as u64,
            beacon_id: id,
            range: ((b - nalgebra::Vector3::new(0.0, 0.0, 0.5)).norm() * 1000.0).round() as u32,
            lat: lat_e7,
            lon: lon_e7,
            ..Default::default()
        });
        let h = MavHeader {
            system_id: 1,
            component_id: 25,
            sequence: id as u8,
        };
        let n = encode_v2(h, &msg, None, &mut frame);
        tx.send_to(&frame[..n], ("127.0.0.1", p_in)).expect("send");
        std::thread::sleep(Duration::from_millis(20));
    }
    while rx.recv(&mut buf).is_ok() {}
    for k in 0..5200u32 {
        let msg = MavMessage::SCALED_PRESSURE2(SCALED_PRESSURE2_DATA {
            time_boot_ms: 1000 + 2 * k,
            press_abs: 1013.25 + 50.0 + (k % 10) as f32 * 0.01,
            ..Default::default()
        });
        let h = MavHeader {
            system_id: 1,
            component_id: 158,
            sequence: k as u8,
        };
        let n = encode_v2(h, &msg, None, &mut frame);
        let t0 = Instant::now();
        tx.send_to(&frame[..n], ("127.0.0.1", p_in)).expect("send");
        let mut got = false;
        while !got {
            match rx.recv(&mut buf) {
                Ok(m) => {
                    let mut p = FrameParser::new();
                    p.push_datagram(&buf[..m], None, &mut |f| {
                        got |= matches!(f.msg, MavMessage::ODOMETRY(_))
                    });
                }
                Err(_) => break,
            }
        }
        let dt = t0.elapsed();
        if !got {
            lost += 1;
        } else if k >= 200 {
            lat.push(dt.as_secs_f64() * 1e6);
        }
        let next = t0 + Duration::from_micros(2000);
        let now = Instant::now();
        if next > now {
            std::thread::sleep(next - now);
        }
    }
    let rss = std::fs::read_to_string(format!("/proc/{pid}/status"))
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM"))
                .map(|l| l.to_string())
        })
        .unwrap_or_default();
    let _ = child.kill();
    let _ = child.wait();
    let _ = std::fs::remove_dir_all(&dir);
    if lat.is_empty() {
        println!("latency: no ODOMETRY came back ({lost} lost): is the navigator available?");
        return;
    }
    lat.sort_by(|a, b| a.total_cmp(b));
    let q = |p: f64| lat[((lat.len() - 1) as f64 * p).round() as usize];
    println!(
        "latency sensor message -> ODOMETRY over loopback, {} samples: p50 {:.0} us, p90 {:.0} us, p99 {:.0} us, max {:.0} us; {} without reply; bridge {}",
        lat.len(),
        q(0.5),
        q(0.9),
        q(0.99),
        lat[lat.len() - 1],
        lost,
        rss.split_whitespace().collect::<Vec<_>>().join(" ")
    );
}
