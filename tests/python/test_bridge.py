"""auvnav-bridge against real peers on 127.0.0.1: pymavlink (MAVLINK20=1) as the sensors and the
ground station. These tests exercise the link layer, the decoder's refusals and the sensor
supervision; test_bridge_e2e.py runs the navigator on the simulated mission.
"""
import os
import random
import signal
import socket
import subprocess
import time

import pytest

from test_bridge_common import (BRIDGE, Bridge, Sensors, collect, connect, dialect, free_port, latest_stats,
                                recv, write_config)

# `cargo xtask test` builds the bridge first; a missing binary is a failure, not a skip.
assert os.path.exists(BRIDGE), f"bridge binary {BRIDGE} not built (cargo build --release -p auvnav-mavlink-bridge)"

FAST = """
[rates]
heartbeat = 5.0
position = 10.0
odometry = 10.0
status = 5.0
stats = 5.0
[timing]
sensor_timeout_s = {timeout}
"""


@pytest.fixture
def udp_bridge(tmp_path):
    """A bridge reading sensors on udpin:P_in and publishing to udpout:P_gcs; yields a dict."""
    started = []

    def start(extra_cfg="", timeout=30.0, args=()):
        p_in, p_gcs = free_port(), free_port()
        gcs = connect(f"udpin:127.0.0.1:{p_gcs}")
        cfg = write_config(tmp_path / "bridge.toml", FAST.format(timeout=timeout) + extra_cfg)
        b = Bridge(["--input", f"udpin:127.0.0.1:{p_in}", "--output", f"udpout:127.0.0.1:{p_gcs}",
                    "--config", cfg, "--log-level", "info", *args], tmp_path)
        started.append((b, gcs))
        assert recv(gcs, "HEARTBEAT", 5.0) is not None, b.text()
        sensors = Sensors(f"udpout:127.0.0.1:{p_in}")
        return dict(bridge=b, gcs=gcs, sensors=sensors, p_in=p_in, p_gcs=p_gcs)

    yield start
    for b, gcs in started:
        b.stop()
        gcs.close()


def test_bad_link_string_and_bad_config_give_one_line_and_nonzero_exit(tmp_path):
    for args, needle in [
        (["--input", "bogus:127.0.0.1:1"], "bogus"),
        (["--input", "udpin:127.0.0.1:notaport"], "notaport"),
        (["--input", "udpin:127.0.0.1:1", "--output", "serial:/dev/ttyNOPE:57600"], "ttyNOPE"),
        (["--input", "udpin:127.0.0.1:1", "--config", write_config(tmp_path / "b.toml", "bogus_key = 1\n")],
         "bogus_key"),
        (["--input", "udpin:127.0.0.1:1", "--config", write_config(tmp_path / "c.toml", "[water]\ndensity = -1.0\n")],
         "water.density"),
        (["--input", "udpin:127.0.0.1:1", "--config", str(tmp_path / "missing.toml")], "missing.toml"),
    ]:
        r = subprocess.run([BRIDGE, *args], capture_output=True, text=True, timeout=10)
        assert r.returncode != 0, (args, r.stderr)
        lines = [l for l in r.stderr.splitlines() if l.strip()]
        assert len(lines) == 1 and needle in lines[0], (args, r.stderr)


def test_ground_station_sees_a_submarine_with_status_and_origin(udp_bridge):
    d = dialect()
    s = udp_bridge()
    gcs = s["gcs"]
    hb = recv(gcs, "HEARTBEAT", 3.0)
    assert hb.type == d.MAV_TYPE_SUBMARINE
    assert hb.get_srcSystem() == 1 and hb.get_srcComponent() == 1
    o = recv(gcs, "GPS_GLOBAL_ORIGIN", 3.0)
    assert abs(o.latitude * 1e-7 - 44.58) < 1e-6 and abs(o.longitude * 1e-7 - 33.46) < 1e-6
    assert recv(gcs, "SYS_STATUS", 3.0) is not None
    st = latest_stats(gcs)
    assert st is not None and st.frames_ok == 0


def test_mavlink1_and_mavlink2_frames_are_both_accepted(udp_bridge):
    s = udp_bridge()
    sens, gcs = s["sensors"], s["gcs"]
    for k in range(10):
        m = sens.conn.mav.scaled_pressure2_encode(100 + k, 1013.25 + k, 0.0, 1500)
        sens.as_(1, Sensors.DEPTH)
        sens.conn.mav.send(m, force_mavlink1=(k % 2 == 0))
    st = latest_stats(gcs, 3.0, cond=lambda m: m.frames_ok >= 10)
    assert st is not None and st.frames_ok == 10 and st.bad_crc == 0


def _frames(mav, n, t0):
    """n valid SCALED_PRESSURE2 frames (bytes), increasing stamps."""
    mav.srcSystem, mav.srcComponent = 1, Sensors.DEPTH
    return [mav.scaled_pressure2_encode(t0 + 10 * k, 1013.25 + 20.0 + 0.01 * k, 0.0, 1500).pack(mav)
            for k in range(n)]


def test_garbage_on_the_wire_loses_no_valid_frame_and_is_counted(udp_bridge):
    from pymavlink.generator.mavcrc import x25crc
    s = udp_bridge()
    sens, gcs = s["sensors"], s["gcs"]
    mav = sens.conn.mav
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    dst = ("127.0.0.1", s["p_in"])
    rng = random.Random(5)
    valid = _frames(mav, 200, 1000)
    n_bad_crc = n_trunc = n_unknown = n_enum = 0
    for k, f in enumerate(valid):
        kind = k % 6
        if kind == 0:  # random bytes, then the frame, in one datagram
            sock.sendto(bytes(rng.randrange(256) for _ in range(rng.randrange(1, 60))) + f, dst)
        elif kind == 1:  # a bad-CRC copy of another frame before it
            bad = bytearray(mav.scaled_pressure2_encode(1, 1.0, 0.0, 0).pack(mav))
            bad[-1] ^= 0xA5
            sock.sendto(bytes(bad) + f, dst)
            n_bad_crc += 1
        elif kind == 2:  # a truncated frame as its own datagram, then the frame
            t = mav.attitude_encode(1, 0, 0, 0, 0, 0, 0).pack(mav)
            sock.sendto(t[: len(t) // 2], dst)
            sock.sendto(f, dst)
            n_trunc += 1
        elif kind == 3:  # an unknown message id (12345) with a plausible checksum
            payload = bytes(8)
            hdr = bytes([0xFD, len(payload), 0, 0, 7, 1, 1, 12345 & 0xFF, (12345 >> 8) & 0xFF, 0])
            crc = x25crc(hdr[1:] + payload).crc
            sock.sendto(hdr + payload + bytes([crc & 0xFF, crc >> 8]), dst)
            sock.sendto(f, dst)
            n_unknown += 1
        elif kind == 4:  # a CRC-valid HEARTBEAT whose autopilot enum value does not exist
            sock.sendto(mav.heartbeat_encode(2, 250, 0, 0, 0).pack(mav) + f, dst)
            n_enum += 1
        else:
            sock.sendto(f, dst)
        if k % 20 == 0:
            time.sleep(0.002)
    st = latest_stats(gcs, 4.0, cond=lambda m: m.frames_ok >= len(valid))
    assert st is not None, s["bridge"].text()
    # Exactly the valid frames: none lost, no garbage taken for a frame.
    assert st.frames_ok == len(valid)
    assert st.bad_crc >= n_bad_crc
    assert st.unknown_id >= n_unknown
    assert st.parse_error == n_enum
    assert st.garbage_bytes > 0
    assert s["bridge"].alive()

    # A flood at ~10x a normal sensor rate (2000 frames/s for 1.5 s): still none lost.
    before = st.frames_ok
    flood = _frames(mav, 3000, 10_000_000)
    t0 = time.monotonic()
    for k, f in enumerate(flood):
        sock.sendto(f, dst)
        if k % 50 == 49:
            delay = t0 + (k + 1) / 2000.0 - time.monotonic()
            if delay > 0:
                time.sleep(delay)
    st = latest_stats(gcs, 5.0, cond=lambda m: m.frames_ok >= before + len(flood))
    assert st is not None and st.frames_ok == before + len(flood), s["bridge"].text()[-2000:]
    assert s["bridge"].alive()
    sock.close()


def test_bad_values_are_rejected_with_statustext_and_counted(udp_bridge):
    s = udp_bridge()
    sens, gcs = s["sensors"], s["gcs"]
    sens.depth(10.0, 5.0)
    time.sleep(0.3)
    base = latest_stats(gcs, 3.0, cond=lambda m: m.frames_ok >= 1)
    assert base is not None
    sens.attitude(10.1, roll=float("nan"))           # NaN field
    sens.range(10.2, 99, 50.0, 445800000, 334600000)  # unknown beacon id
    sens.depth(5.0, 5.0)                              # timestamp in the past of its stream
    sens.depth(10.3, -3.0)                            # 3 m above the surface
    texts = [m.text for m in collect(gcs, 2.0, "STATUSTEXT")]
    st = latest_stats(gcs, 3.0, cond=lambda m: m.rejected_decode >= base.rejected_decode + 4)
    assert st is not None, (texts, s["bridge"].text())
    assert st.rejected_decode == base.rejected_decode + 4
    joined = " | ".join(texts)
    assert "rejected" in joined, joined
    log = s["bridge"].text()
    for needle in ["non-finite", "unknown beacon id 99", "in the past", "above the surface"]:
        assert needle in log, (needle, log)
    assert s["bridge"].alive()


def test_sensor_silence_times_out_degrades_health_and_recovers(udp_bridge):
    d = dialect()
    bit = d.MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE
    s = udp_bridge(timeout=1.0)
    sens, gcs = s["sensors"], s["gcs"]
    t = 1.0
    for _ in range(10):
        sens.depth(t, 4.0)
        t += 0.05
        time.sleep(0.05)
    ss = recv(gcs, "SYS_STATUS", 2.0, cond=lambda m: m.onboard_control_sensors_present & bit)
    assert ss is not None and ss.onboard_control_sensors_health & bit
    # Silence: a STATUSTEXT names the sensor and the health bit drops.
    txt = recv(gcs, "STATUSTEXT", 3.0, cond=lambda m: "depth timeout" in m.text)
    assert txt is not None, s["bridge"].text()
    ss = recv(gcs, "SYS_STATUS", 2.0)
    assert ss.onboard_control_sensors_present & bit and not ss.onboard_control_sensors_health & bit
    # It comes back.
    for _ in range(5):
        sens.depth(t, 4.0)
        t += 0.05
        time.sleep(0.05)
    txt = recv(gcs, "STATUSTEXT", 3.0, cond=lambda m: "depth back" in m.text)
    assert txt is not None
    ss = recv(gcs, "SYS_STATUS", 2.0, cond=lambda m: m.onboard_control_sensors_health & bit)
    assert ss is not None


def test_tcp_ground_station_can_leave_and_come_back(tmp_path):
    p_in, p_tcp = free_port(), free_port(socket.SOCK_STREAM)
    cfg = write_config(tmp_path / "b.toml", FAST.format(timeout=30.0))
    b = Bridge(["--input", f"udpin:127.0.0.1:{p_in}", "--output", f"tcpin:127.0.0.1:{p_tcp}", "--config", cfg],
               tmp_path)
    try:
        time.sleep(0.3)
        for _ in range(2):
            g = connect(f"tcp:127.0.0.1:{p_tcp}")
            assert recv(g, "HEARTBEAT", 3.0) is not None
            g.close()
            time.sleep(0.5)
        # Two at once.
        g1, g2 = connect(f"tcp:127.0.0.1:{p_tcp}"), connect(f"tcp:127.0.0.1:{p_tcp}")
        assert recv(g1, "HEARTBEAT", 3.0) is not None and recv(g2, "HEARTBEAT", 3.0) is not None
        g1.close()
        g2.close()
        assert b.alive()
    finally:
        assert b.stop() == 0


def test_tcpout_reconnects_to_a_server_that_restarts(tmp_path):
    d = dialect()
    p_in, p_srv = free_port(), free_port(socket.SOCK_STREAM)
    cfg = write_config(tmp_path / "b.toml", FAST.format(timeout=30.0))

    def serve_one(timeout=6.0):
        srv = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        srv.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        srv.bind(("127.0.0.1", p_srv))
        srv.listen(1)
        srv.settimeout(timeout)
        conn, _ = srv.accept()
        conn.settimeout(timeout)
        parser = d.MAVLink(None)
        got = None
        end = time.monotonic() + timeout
        while got is None and time.monotonic() < end:
            for m in parser.parse_buffer(conn.recv(4096)) or []:
                if m.get_type() == "HEARTBEAT":
                    got = m
        conn.close()
        srv.close()
        return got

    # The server is not there when the bridge starts: the bridge keeps trying.
    b = Bridge(["--input", f"udpin:127.0.0.1:{p_in}", "--output", f"tcpout:127.0.0.1:{p_srv}", "--config", cfg],
               tmp_path)
    try:
        time.sleep(0.5)
        assert serve_one() is not None
        time.sleep(1.0)  # server down for a while
        assert serve_one() is not None, b.text()
        assert "reconnecting" in b.text()
    finally:
        assert b.stop() == 0


def test_signing_drops_unsigned_frames_and_signs_what_it_sends(tmp_path):
    key = bytes(range(32))
    (tmp_path / "key.bin").write_bytes(key)
    p_in, p_gcs = free_port(), free_port()
    cfg = write_config(tmp_path / "b.toml", FAST.format(timeout=30.0) +
                       f'[identity]\nsigning_key_file = "{tmp_path / "key.bin"}"\n')
    gcs = connect(f"udpin:127.0.0.1:{p_gcs}")
    gcs.setup_signing(key, sign_outgoing=False, allow_unsigned_callback=lambda mav, msgid: False)
    b = Bridge(["--input", f"udpin:127.0.0.1:{p_in}", "--output", f"udpout:127.0.0.1:{p_gcs}", "--config", cfg],
               tmp_path)
    try:
        hb = recv(gcs, "HEARTBEAT", 5.0)
        assert hb is not None, b.text()  # verified by pymavlink with the key
        unsigned = Sensors(f"udpout:127.0.0.1:{p_in}")
        for k in range(5):
            unsigned.depth(1.0 + k, 3.0)
        signed = Sensors(f"udpout:127.0.0.1:{p_in}")
        signed.conn.setup_signing(key, sign_outgoing=True)
        for k in range(7):
            signed.depth(10.0 + k, 3.0)
        st = recv(gcs, "AUVNAV_BRIDGE_STATS", 4.0, cond=lambda m: m.frames_ok >= 7 and m.unsigned_dropped >= 5)
        assert st is not None, b.text()
        assert (st.frames_ok, st.unsigned_dropped) == (7, 5)
    finally:
        b.stop()
        gcs.close()


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_signals_stop_the_bridge_cleanly(tmp_path, sig):
    p_in = free_port()
    b = Bridge(["--input", f"udpin:127.0.0.1:{p_in}"], tmp_path)
    time.sleep(0.4)
    assert b.alive()
    t0 = time.monotonic()
    assert b.stop(sig) == 0
    assert time.monotonic() - t0 < 2.0
    assert "stats:" in b.text()


def test_set_gps_global_origin_is_accepted_once(udp_bridge):
    s = udp_bridge()
    gcs = s["gcs"]
    gcs.mav.srcSystem, gcs.mav.srcComponent = 255, 190
    gcs.mav.set_gps_global_origin_send(1, 446000000, 334000000, 5000)
    o = recv(gcs, "GPS_GLOBAL_ORIGIN", 3.0, cond=lambda m: m.latitude == 446000000)
    assert o is not None and o.longitude == 334000000 and o.altitude == 5000, s["bridge"].text()
    # A second one is refused (ArduSub's rule: once per boot) and said so.
    gcs.mav.set_gps_global_origin_send(1, 100000000, 100000000, 0)
    txt = recv(gcs, "STATUSTEXT", 3.0, cond=lambda m: "origin already set" in m.text)
    assert txt is not None
    o = recv(gcs, "GPS_GLOBAL_ORIGIN", 3.0)
    assert o.latitude == 446000000


def test_companion_mode_is_an_onboard_component(tmp_path):
    d = dialect()
    p_in, p_out = free_port(), free_port()
    ap = connect(f"udpin:127.0.0.1:{p_out}")
    cfg = write_config(tmp_path / "b.toml", FAST.format(timeout=30.0))
    b = Bridge(["--mode", "companion", "--input", f"udpin:127.0.0.1:{p_in}", "--output", f"udpout:127.0.0.1:{p_out}",
                "--config", cfg], tmp_path)
    try:
        hb = recv(ap, "HEARTBEAT", 5.0)
        assert hb is not None, b.text()
        assert hb.type == d.MAV_TYPE_ONBOARD_CONTROLLER and hb.autopilot == d.MAV_AUTOPILOT_INVALID
        assert hb.get_srcComponent() == 197
        # No vehicle messages from a companion.
        assert not [m for m in collect(ap, 1.0) if m.get_type() in ("SYS_STATUS", "GLOBAL_POSITION_INT")]
    finally:
        b.stop()
        ap.close()


def test_serial_link_reads_frames_from_a_pseudo_terminal(tmp_path):
    import pty
    import tty
    master, slave = pty.openpty()
    tty.setraw(slave)
    name = os.ttyname(slave)
    p_gcs = free_port()
    gcs = connect(f"udpin:127.0.0.1:{p_gcs}")
    cfg = write_config(tmp_path / "b.toml", FAST.format(timeout=30.0))
    b = Bridge(["--input", f"serial:{name}:115200", "--output", f"udpout:127.0.0.1:{p_gcs}", "--config", cfg], tmp_path)
    try:
        assert recv(gcs, "HEARTBEAT", 5.0) is not None, b.text()
        mav = dialect().MAVLink(None, srcSystem=1, srcComponent=Sensors.DEPTH)
        data = b"".join(mav.scaled_pressure2_encode(100 + 10 * k, 1020.0, 0.0, 1500).pack(mav) for k in range(25))
        os.write(master, b"\x00garbage" + data)
        st = latest_stats(gcs, 4.0, cond=lambda m: m.frames_ok >= 25)
        assert st is not None and st.frames_ok == 25, b.text()
    finally:
        b.stop()
        gcs.close()
        os.close(master)
        os.close(slave)


def test_ground_station_connection_sequence_is_answered(udp_bridge):
    d = dialect()
    s = udp_bridge()
    gcs = s["gcs"]
    gcs.mav.srcSystem, gcs.mav.srcComponent = 255, 190
    gcs.mav.command_long_send(1, 1, d.MAV_CMD_REQUEST_MESSAGE, 0, 148, 0, 0, 0, 0, 0, 0)
    assert recv(gcs, "AUTOPILOT_VERSION", 3.0) is not None
    ack = recv(gcs, "COMMAND_ACK", 3.0)
    assert ack.result == d.MAV_RESULT_ACCEPTED and ack.target_system == 255
    gcs.mav.param_request_list_send(1, 1)
    p = recv(gcs, "PARAM_VALUE", 3.0)
    assert p.param_id == "AUVNAV_VERSION" and p.param_count > 1  # the tunables follow (test_bridge_gcs.py)
    gcs.mav.mission_request_list_send(1, 1, 0)
    assert recv(gcs, "MISSION_COUNT", 3.0).count == 0
    gcs.mav.command_long_send(1, 1, d.MAV_CMD_COMPONENT_ARM_DISARM, 0, 1, 0, 0, 0, 0, 0, 0)
    assert recv(gcs, "COMMAND_ACK", 3.0).result == d.MAV_RESULT_UNSUPPORTED


def test_udp_output_to_an_absent_peer_loses_nothing_on_the_other_links(tmp_path):
    p_in, p_dead, p_gcs = free_port(), free_port(), free_port()
    gcs = connect(f"udpin:127.0.0.1:{p_gcs}")
    cfg = write_config(tmp_path / "b.toml", FAST.format(timeout=30.0))
    # The first output has nobody listening (ICMP port unreachable on every send).
    b = Bridge(["--input", f"udpin:127.0.0.1:{p_in}", "--output", f"udpout:127.0.0.1:{p_dead}",
                "--output", f"udpout:127.0.0.1:{p_gcs}", "--config", cfg], tmp_path)
    try:
        assert recv(gcs, "HEARTBEAT", 5.0) is not None, b.text()
        got = [m for m in collect(gcs, 3.0) if m.get_srcSystem() == 1 and m.get_type() != "BAD_DATA"]
        hbs = [m for m in got if m.get_type() == "HEARTBEAT"]
        stats = [m for m in got if m.get_type() == "AUVNAV_BRIDGE_STATS"]
        # 5 Hz for 3 s: every heartbeat arrives, and every frame: sequence numbers are contiguous.
        assert len(hbs) >= 14, len(hbs)
        seqs = [m.get_seq() for m in got]
        gaps = [(b_ - a) % 256 for a, b_ in zip(seqs, seqs[1:])]
        assert all(g == 1 for g in gaps), gaps
        # Both outputs were sent every frame (UDP cannot know the peer is absent).
        assert stats and stats[-1].tx_frames >= 2 * len(hbs)
    finally:
        b.stop()
        gcs.close()


def test_one_shared_link_carries_sensors_in_and_estimates_out(tmp_path):
    p = free_port()
    cfg = write_config(tmp_path / "b.toml", FAST.format(timeout=30.0))
    b = Bridge(["--input", f"udpin:127.0.0.1:{p}", "--output", f"udpin:127.0.0.1:{p}", "--config", cfg], tmp_path)
    try:
        time.sleep(0.3)
        assert "in out" in b.text(), b.text()  # opened once, both roles
        gcs = connect(f"udpout:127.0.0.1:{p}", source_system=255, source_component=190)
        gcs.mav.heartbeat_send(6, 8, 0, 0, 0)  # a ground station's HEARTBEAT makes it a peer
        assert recv(gcs, "HEARTBEAT", 3.0, cond=lambda m: m.get_srcSystem() == 1) is not None
        sens = Sensors(f"udpout:127.0.0.1:{p}")
        for k in range(12):
            sens.depth(1.0 + 0.1 * k, 2.0)
        st = latest_stats(gcs, 3.0, cond=lambda m: m.frames_ok >= 13)
        assert st is not None and st.frames_ok == 13, b.text()  # 12 sensor frames + the GCS heartbeat
        gcs.close()
    finally:
        b.stop()
