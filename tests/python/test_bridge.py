"""auvnav-bridge against real peers on 127.0.0.1: pymavlink (MAVLINK20=1) as the sensors and the
ground station. These tests exercise the link layer, the decoder's refusals and the sensor
supervision; test_bridge_e2e.py runs the navigator on the simulated mission.
"""
import math
import os
import random
import signal
import socket
import subprocess
import time

import pytest

from test_bridge_common import (BRIDGE, Bridge, Sensors, collect, connect, dialect, final_stats, free_port,
                                latest_stats, recv, write_config)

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
    # Wait until the bridge has seen everything that reached it (nothing more arrives).
    st, prev = None, -1
    while True:
        st = latest_stats(gcs, 2.0) or st
        if st is None or st.frames_ok == prev:
            break
        prev = st.frames_ok
    assert st is not None, s["bridge"].text()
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
    assert s["bridge"].alive()
    sock.close()
    assert s["bridge"].stop() == 0
    c = final_stats(s["bridge"].text())
    # Every valid frame was found unless the kernel dropped its datagram (counted); no garbage
    # was ever taken for a frame; every kind of garbage is counted by its reason.
    n_valid = len(valid) + len(flood)
    assert c["frames_ok"] <= n_valid
    assert c["frames_ok"] + c["kernel_drops"] >= n_valid, c
    if c["kernel_drops"] == 0:
        assert c["frames_ok"] == n_valid and c["truncated"] >= n_trunc, c
        assert c["bad_crc"] >= n_bad_crc and c["unknown_id"] >= n_unknown and c["parse_error"] == n_enum, c
    else:
        assert c["truncated"] <= n_trunc and c["parse_error"] <= n_enum, c
    assert c["garbage_bytes"] > 0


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
    # A clean exit on the signal (not the fixture's kill after its timeout), counters printed.
    assert b.stop(sig, timeout=30.0) == 0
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
        assert hbs and stats, [m.get_type() for m in got]
        # The bridge counts no failed send: the absent peer costs the live one nothing, and
        # every frame went to both outputs (UDP cannot know the peer is absent).
        assert stats[-1].tx_errors == 0
        assert stats[-1].tx_frames >= 2 * len(hbs)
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


def _buoy_e7(north, east, lat0=44.58, lon0=33.46):
    """degE7 of a point `north`, `east` metres from the origin (the bridge's tangent plane)."""
    a, e2 = 6378137.0, 6.694379990141316e-3
    lat = math.radians(lat0)
    w = math.sqrt(1 - e2 * math.sin(lat) ** 2)
    r_n, r_e = a * (1 - e2) / w ** 3, a / w * math.cos(lat)
    return (round((lat0 + math.degrees(north / r_n)) * 1e7), round((lon0 + math.degrees(east / r_e)) * 1e7))


BUOYS = [(1, 100.0, 0.0), (2, 0.0, 100.0)]  # beacon id, north, east (m)


def _ranges(sens, t, z):
    """Slant ranges from both buoys to a vehicle at the origin, depth z: a position fix."""
    for bid, n, e in BUOYS:
        lat, lon = _buoy_e7(n, e)
        sens.range(t, bid, math.sqrt(n * n + e * e + z * z), lat, lon)


def _depth_z(gcs, timeout=3.0, cond=None):
    """The estimate's depth (m) from LOCAL_POSITION_NED."""
    m = recv(gcs, "LOCAL_POSITION_NED", timeout, cond)
    return None if m is None else m.z


@pytest.mark.parametrize("clock", ["source", "wall"])
def test_a_frame_two_days_ahead_leaves_the_estimate_where_it_was(udp_bridge, clock):
    s = udp_bridge(extra_cfg=f'clock = "{clock}"\n')  # appended to [timing]
    sens, gcs = s["sensors"], s["gcs"]
    t = 100.0
    for _ in range(20):
        sens.depth(t, 0.3)
        _ranges(sens, t, 0.3)
        t += 0.05
        time.sleep(0.05)
    z = _depth_z(gcs)
    assert z is not None and abs(z - 0.3) < 0.2, (z, s["bridge"].text())
    gpi = recv(gcs, "GLOBAL_POSITION_INT", 3.0)
    # One CRC-valid frame from the configured depth source, two days ahead, 60 m deep.
    sens.depth(t + 172_800.0, 60.0)
    for _ in range(20):
        sens.depth(t, 0.3)
        _ranges(sens, t, 0.3)
        t += 0.05
        time.sleep(0.05)
    zs = [m.z for m in collect(gcs, 1.0, "LOCAL_POSITION_NED")]
    assert zs and all(abs(z - 0.3) < 0.2 for z in zs), zs
    gpi2 = recv(gcs, "GLOBAL_POSITION_INT", 3.0)
    assert abs(gpi2.alt - gpi.alt) < 500, (gpi.alt, gpi2.alt)  # mm
    assert s["bridge"].stop() == 0
    c = final_stats(s["bridge"].text())
    assert c.get("rejected.stamp_ahead") == 1, c
    # Every other depth reached the navigator: nothing was late or "in the past" after it.
    assert c["measurements"] == c["frames_ok"] - 1 and "rejected.late" not in c and "rejected.stamp_past" not in c, c


def test_wall_clock_bad_stamps_block_no_stream(udp_bridge):
    """+2 s on one depth frame and +2 days on one IMU frame: every other frame is fused."""
    s = udp_bridge(extra_cfg='clock = "wall"\n')
    sens = s["sensors"]
    t = 1000.0  # the sensors' clock, unrelated to the bridge's
    n = 0
    for k in range(60):
        if k == 30:
            sens.depth(t + 2.0, 5.0)
            sens.gyro(t + 172_800.0, 0.01)
        else:
            sens.depth(t, 5.0)
            sens.gyro(t, 0.01)
            n += 2
        t += 0.05
        time.sleep(0.05)
    time.sleep(0.3)
    assert s["bridge"].stop() == 0
    c = final_stats(s["bridge"].text())
    assert c.get("rejected.stamp_ahead") == 2, c
    assert c["frames_ok"] + c["kernel_drops"] >= 2 * 60, c
    # Every delivered normal frame reached the navigator.
    assert c["measurements"] == c["frames_ok"] - 2, c
    assert "rejected.late" not in c and "rejected.stamp_past" not in c, c


@pytest.mark.parametrize("signed", [False, True])
def test_garbage_from_16_ports_does_not_evict_the_ground_station(tmp_path, signed):
    key = bytes(range(32))
    p = free_port()
    extra = ""
    if signed:
        (tmp_path / "key.bin").write_bytes(key)
        extra = f'[identity]\nsigning_key_file = "{tmp_path / "key.bin"}"\n'
    cfg = write_config(tmp_path / "b.toml", FAST.format(timeout=30.0) + extra)
    b = Bridge(["--input", f"udpin:127.0.0.1:{p}", "--output", f"udpin:127.0.0.1:{p}", "--config", cfg], tmp_path)
    gcs = None
    socks = []
    try:
        time.sleep(0.3)
        gcs = connect(f"udpout:127.0.0.1:{p}", source_system=255, source_component=190)
        if signed:
            gcs.setup_signing(key, sign_outgoing=True)
        gcs.mav.heartbeat_send(6, 8, 0, 0, 0)
        assert recv(gcs, "HEARTBEAT", 3.0, cond=lambda m: m.get_srcSystem() == 1) is not None, b.text()
        # 16 one-byte datagrams from 16 ports, and (signed bridge) 16 valid unsigned frames.
        mav = dialect().MAVLink(None, srcSystem=200, srcComponent=1)
        for _ in range(16):
            j = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            j.bind(("127.0.0.1", 0))
            j.sendto(b"\xfd", ("127.0.0.1", p))
            if signed:
                j.sendto(mav.heartbeat_encode(6, 8, 0, 0, 0).pack(mav), ("127.0.0.1", p))
            socks.append(j)
        time.sleep(0.3)
        for j in socks:
            j.setblocking(False)
        # The ground station is still served, and no junk sender is.
        gcs.mav.heartbeat_send(6, 8, 0, 0, 0)
        assert recv(gcs, "HEARTBEAT", 3.0, cond=lambda m: m.get_srcSystem() == 1) is not None, b.text()
        for j in socks:
            try:
                data = j.recv(4096)
            except BlockingIOError:
                data = b""
            assert data == b"", "a junk sender became a peer"
    finally:
        b.stop()
        if gcs is not None:
            gcs.close()
        for j in socks:
            j.close()
    c = final_stats(b.text())
    assert c["truncated"] >= 16 or c["kernel_drops"] > 0, c
    if signed:
        assert c["unsigned_dropped"] + c["kernel_drops"] >= 16, c


def test_a_silent_udpin_peer_expires(tmp_path):
    p = free_port()
    cfg = write_config(tmp_path / "b.toml", FAST.format(timeout=30.0) + "peer_timeout_s = 1.0\n")
    b = Bridge(["--input", f"udpin:127.0.0.1:{p}", "--output", f"udpin:127.0.0.1:{p}", "--config", cfg], tmp_path)
    try:
        time.sleep(0.3)
        gcs = connect(f"udpout:127.0.0.1:{p}", source_system=255, source_component=190)
        gcs.mav.heartbeat_send(6, 8, 0, 0, 0)
        assert recv(gcs, "HEARTBEAT", 3.0, cond=lambda m: m.get_srcSystem() == 1) is not None, b.text()
        # Silent for longer than the timeout: the bridge stops sending to it.
        time.sleep(1.5)
        collect(gcs, 0.3)  # what was in flight
        assert not [m for m in collect(gcs, 1.5) if m.get_type() == "HEARTBEAT"]
        # Talking again makes it a peer again.
        gcs.mav.heartbeat_send(6, 8, 0, 0, 0)
        assert recv(gcs, "HEARTBEAT", 3.0, cond=lambda m: m.get_srcSystem() == 1) is not None
        gcs.close()
    finally:
        b.stop()


def test_every_input_rejection_is_counted_by_reason(udp_bridge):
    """One message per reason; the exit counters name each reason once."""
    d = dialect()
    s = udp_bridge(extra_cfg='clock = "source"\n[sources]\ndepth = { sysid = 1 }\n')
    sens = s["sensors"]
    lat, lon = 445800000, 334600000
    sens.depth(10.0, 5.0)                                   # fused: starts the navigator
    time.sleep(0.2)
    sens.attitude(10.1, roll=float("nan"))                  # non_finite
    sens.range(10.2, 99, 50.0, lat, lon)                    # unknown_beacon
    sens.range(10.3, 1, 0.0, lat, lon)                      # invalid_range
    sens.range(10.4, 1, 50.0, 0x7FFFFFFF, 0x7FFFFFFF)       # no_beacon_position
    sens.depth(10.5, -3.0)                                  # above_surface
    sens.as_(1, Sensors.AHRS).attitude_quaternion_send(10_600, 2.0, 0, 0, 0, 0, 0, 0)  # bad_quaternion
    sens.as_(1, Sensors.DVL).vision_position_delta_send(10_700_000, 0, [0, 0, 0], [0.1, 0, 0], 100.0)  # bad_delta
    sens.as_(1, Sensors.IMU).odometry_send(10_800_000, d.MAV_FRAME_LOCAL_NED, d.MAV_FRAME_LOCAL_NED,
                                           0, 0, 0, [1, 0, 0, 0], 0, 0, 0, 0, 0, 0, [0] * 21, [0] * 21)  # bad_frame
    sens.as_(101, Sensors.GPS).gps_raw_int_send(10_900_000, 2, lat, lon, 0, 0, 0, 0, 0, 10)  # no_fix (2D)
    sens.as_(102, Sensors.GPS).global_position_int_send(11_000, 0, 0, 0, 0, 0, 0, 0, 0)     # no_fix (0/0)
    sens.as_(1, 1).scaled_pressure2_send(11_100, 1020.0, 0.0, 1500)   # own_ids (the bridge is 1/1)
    sens.depth(11.2 + 172_800.0, 5.0)                       # stamp_ahead
    sens.depth(9.0, 5.0)                                    # stamp_past
    sens.attitude(5.0)                                      # late (attitude and rates)
    time.sleep(0.5)
    assert s["bridge"].stop() == 0
    c = final_stats(s["bridge"].text())
    want = dict(non_finite=1, unknown_beacon=1, invalid_range=1, no_beacon_position=1, above_surface=1,
                bad_quaternion=1, bad_delta=1, bad_frame=1, no_fix=2, own_ids=1, stamp_ahead=1, stamp_past=1,
                late=2)
    if c["kernel_drops"] == 0:
        got = {k.split(".", 1)[1]: v for k, v in c.items() if k.startswith("rejected.")}
        assert got == want, c
        assert c["rejected_decode"] == sum(want.values()), c
