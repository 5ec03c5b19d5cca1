"""auvnav-bridge's ground-station and autopilot side on 127.0.0.1, one pymavlink probe per
microservice: parameters, commands (COMMAND_LONG and COMMAND_INT), message intervals and legacy
streams, missions, TIMESYNC, PING, FTP, HOME_POSITION, SYSTEM_TIME, ESTIMATOR_STATUS, the
HEARTBEAT/SYS_STATUS a ground station reads, the one time_boot_ms clock, and companion output
(ODOMETRY / GPS_INPUT gated on the first fix, SET_GPS_GLOBAL_ORIGIN). MAVProxy reads the bridge
as a vehicle at the end.

Waits are on messages and counters with generous timeouts, never on wall-clock bounds.
"""
import os
import pathlib
import subprocess
import sys
import time

import pytest

from test_bridge_common import BRIDGE, Bridge, Sensors, collect, connect, dialect, free_port, recv, write_config

assert os.path.exists(BRIDGE), f"bridge binary {BRIDGE} not built (cargo build --release -p auvnav-mavlink-bridge)"

ORIGIN = """
[origin]
lat_deg = 44.58
lon_deg = 33.46
"""
# Top-level keys first (a mode, `identity = {...}`), then the tables.
FAST = "rates = { heartbeat = 5.0, position = 10.0, odometry = 10.0, status = 5.0, stats = 5.0 }\n" + ORIGIN
LAT, LON = 445_800_000, 334_600_000
# A buoy 10 m north of the origin (1e-7 deg of latitude is 1.111 cm there): a range of 10 m from
# the initial guess x0 = 0 is consistent, so the first range is fused and gives the first fix.
BUOY_N = (LAT + 900, LON)


@pytest.fixture
def bridge(tmp_path):
    """start(cfg_text, mode) → dict(bridge, peer, sensors): sensors in on udpin, the peer (a
    ground station, or the autopilot in companion mode) on udpout."""
    started = []

    def start(cfg=FAST, args=(), wait_heartbeat=True):
        p_in, p_out = free_port(), free_port()
        peer = connect(f"udpin:127.0.0.1:{p_out}", source_system=255, source_component=190)
        path = write_config(tmp_path / f"b{len(started)}.toml", cfg)
        b = Bridge(["--input", f"udpin:127.0.0.1:{p_in}", "--output", f"udpout:127.0.0.1:{p_out}",
                    "--config", path, "--log-level", "info", *args], tmp_path)
        started.append((b, peer))
        if wait_heartbeat:
            assert recv(peer, "HEARTBEAT", 10.0) is not None, b.text()
        return dict(bridge=b, peer=peer, sensors=Sensors(f"udpout:127.0.0.1:{p_in}"))

    yield start
    for b, peer in started:
        b.stop()
        peer.close()


def first_fix(s, t=1.0):
    """One consistent range (and a depth): the navigator starts and fuses its first position."""
    s["sensors"].depth(t, 0.0)
    s["sensors"].range(t + 0.01, 1, 10.0, *BUOY_N)


def params_all(gcs, timeout=10.0):
    got = {}
    end = time.monotonic() + timeout
    count = None
    while time.monotonic() < end and (count is None or len(got) < count):
        m = recv(gcs, "PARAM_VALUE", 1.0)
        if m is not None:
            got[m.param_index] = m
            count = m.param_count
    return got, count


def test_parameters_list_read_set_echo_and_errors(bridge):
    d = dialect()
    s = bridge()
    gcs = s["peer"]
    gcs.mav.param_request_list_send(1, 1)
    got, count = params_all(gcs)
    assert count and len(got) == count and sorted(got) == list(range(count)), (count, sorted(got))
    names = {m.param_id: m for m in got.values()}
    for n in ["AUVNAV_VERSION", "NAV_GATE_SIGMA", "NAV_SIG_RANGE", "NAV_USE_RANGES", "BR_RATE_POS",
              "BR_RATE_HB"]:
        assert n in names, sorted(names)
    assert names["NAV_GATE_SIGMA"].param_value == 5.0
    assert all(m.param_type == d.MAV_PARAM_TYPE_REAL32 for m in got.values())
    # READ by name and by index.
    gcs.mav.param_request_read_send(1, 1, b"NAV_SIG_RANGE", -1)
    m = recv(gcs, "PARAM_VALUE", 5.0, cond=lambda m: m.param_id == "NAV_SIG_RANGE")
    assert m is not None and abs(m.param_value - 0.01) < 1e-7
    idx = names["BR_RATE_POS"].param_index
    gcs.mav.param_request_read_send(1, 1, b"", idx)
    m = recv(gcs, "PARAM_VALUE", 5.0, cond=lambda m: m.param_index == idx)
    assert m is not None and m.param_id == "BR_RATE_POS" and m.param_value == 10.0
    # Unknown name and index: PARAM_ERROR DOES_NOT_EXIST addressed to us.
    gcs.mav.param_request_read_send(1, 1, b"NO_SUCH_PARAM", -1)
    e = recv(gcs, "PARAM_ERROR", 5.0)
    assert e is not None and e.error == d.MAV_PARAM_ERROR_DOES_NOT_EXIST and e.param_id == "NO_SUCH_PARAM"
    assert (e.target_system, e.target_component) == (255, 190)
    gcs.mav.param_request_read_send(1, 1, b"", count + 5)
    e = recv(gcs, "PARAM_ERROR", 5.0)
    assert e is not None and e.error == d.MAV_PARAM_ERROR_DOES_NOT_EXIST
    # SET with the echo, read back.
    gcs.mav.param_set_send(1, 1, b"NAV_GATE_SIGMA", 3.5, d.MAV_PARAM_TYPE_REAL32)
    m = recv(gcs, "PARAM_VALUE", 5.0, cond=lambda m: m.param_id == "NAV_GATE_SIGMA")
    assert m is not None and m.param_value == 3.5
    gcs.mav.param_request_read_send(1, 1, b"NAV_GATE_SIGMA", -1)
    assert recv(gcs, "PARAM_VALUE", 5.0, cond=lambda m: m.param_id == "NAV_GATE_SIGMA").param_value == 3.5
    # Invalid values (the config file's own checks): PARAM_ERROR and the unchanged value.
    for name, value, err in [(b"NAV_GATE_SIGMA", -1.0, d.MAV_PARAM_ERROR_VALUE_OUT_OF_RANGE),
                             (b"BR_RATE_HB", 5000.0, d.MAV_PARAM_ERROR_VALUE_OUT_OF_RANGE),
                             (b"NAV_USE_RANGES", 0.5, d.MAV_PARAM_ERROR_TYPE_MISMATCH),
                             (b"AUVNAV_VERSION", 1.0, d.MAV_PARAM_ERROR_READ_ONLY),
                             (b"NO_SUCH_PARAM", 1.0, d.MAV_PARAM_ERROR_DOES_NOT_EXIST)]:
        gcs.mav.param_set_send(1, 1, name, value, d.MAV_PARAM_TYPE_REAL32)
        e = recv(gcs, "PARAM_ERROR", 5.0)
        assert e is not None and e.error == err and e.param_id == name.decode(), (name, e)
    gcs.mav.param_request_read_send(1, 1, b"NAV_GATE_SIGMA", -1)
    assert recv(gcs, "PARAM_VALUE", 5.0, cond=lambda m: m.param_id == "NAV_GATE_SIGMA").param_value == 3.5
    assert "PARAM_SET refused" in s["bridge"].text()


def test_parameters_change_the_running_filter_and_the_rates(bridge):
    d = dialect()
    s = bridge()
    gcs, sens = s["peer"], s["sensors"]
    first_fix(s)
    base = recv(gcs, "AUVNAV_BRIDGE_STATS", 10.0, cond=lambda m: m.fused >= 2)
    assert base is not None, s["bridge"].text()
    # NAV_USE_RANGES = 0: ranges arrive (frames_ok grows) but are not pushed.
    gcs.mav.param_set_send(1, 1, b"NAV_USE_RANGES", 0.0, d.MAV_PARAM_TYPE_REAL32)
    assert recv(gcs, "PARAM_VALUE", 5.0, cond=lambda m: m.param_id == "NAV_USE_RANGES").param_value == 0.0
    before = recv(gcs, "AUVNAV_BRIDGE_STATS", 5.0)
    # Stamps close together: the wall clock refuses stamps far ahead of their arrival.
    for k in range(5):
        sens.range(1.05 + 0.01 * k, 1, 10.0, *BUOY_N)
    after = recv(gcs, "AUVNAV_BRIDGE_STATS", 10.0, cond=lambda m: m.frames_ok >= before.frames_ok + 5)
    assert after is not None and after.measurements == before.measurements, (before, after)
    assert after.rejected_decode == before.rejected_decode, (before, after)  # not refused: skipped
    gcs.mav.param_set_send(1, 1, b"NAV_USE_RANGES", 1.0, d.MAV_PARAM_TYPE_REAL32)
    assert recv(gcs, "PARAM_VALUE", 5.0, cond=lambda m: m.param_id == "NAV_USE_RANGES").param_value == 1.0
    sens.range(1.2, 1, 10.0, *BUOY_N)
    assert recv(gcs, "AUVNAV_BRIDGE_STATS", 10.0, cond=lambda m: m.measurements > after.measurements)
    # A filter tunable reaches the running navigator (no PARAM_ERROR, value echoed).
    gcs.mav.param_set_send(1, 1, b"NAV_SIG_DEPTH", 0.2, d.MAV_PARAM_TYPE_REAL32)
    m = recv(gcs, "PARAM_VALUE", 5.0, cond=lambda m: m.param_id == "NAV_SIG_DEPTH")
    assert m is not None and abs(m.param_value - 0.2) < 1e-7
    assert "parameter NAV_SIG_DEPTH = 0.2" in s["bridge"].text()
    # BR_RATE_HB changes the heartbeat interval the bridge reports.
    gcs.mav.param_set_send(1, 1, b"BR_RATE_HB", 2.0, d.MAV_PARAM_TYPE_REAL32)
    assert recv(gcs, "PARAM_VALUE", 5.0, cond=lambda m: m.param_id == "BR_RATE_HB").param_value == 2.0
    gcs.mav.command_long_send(1, 1, d.MAV_CMD_GET_MESSAGE_INTERVAL, 0, 0, 0, 0, 0, 0, 0, 0)
    iv = recv(gcs, "MESSAGE_INTERVAL", 5.0, cond=lambda m: m.message_id == 0)
    assert iv is not None and iv.interval_us == 500_000


def test_commands_long_and_int_are_acknowledged_alike(bridge):
    d = dialect()
    s = bridge()
    gcs = s["peer"]
    # REQUEST_MESSAGE(HOME_POSITION) as COMMAND_INT, GET_HOME_POSITION as COMMAND_LONG.
    gcs.mav.command_int_send(1, 1, 0, d.MAV_CMD_REQUEST_MESSAGE, 0, 0, 242, 0, 0, 0, 0, 0, 0)
    h = recv(gcs, "HOME_POSITION", 5.0)
    ack = recv(gcs, "COMMAND_ACK", 5.0, cond=lambda m: m.command == d.MAV_CMD_REQUEST_MESSAGE)
    assert h is not None and (h.latitude, h.longitude) == (LAT, LON) and (h.x, h.y, h.z) == (0, 0, 0)
    assert ack.result == d.MAV_RESULT_ACCEPTED and (ack.target_system, ack.target_component) == (255, 190)
    gcs.mav.command_long_send(1, 1, d.MAV_CMD_GET_HOME_POSITION, 0, 0, 0, 0, 0, 0, 0, 0)
    assert recv(gcs, "HOME_POSITION", 5.0) is not None
    assert recv(gcs, "COMMAND_ACK", 5.0, cond=lambda m: m.command == d.MAV_CMD_GET_HOME_POSITION).result == \
        d.MAV_RESULT_ACCEPTED
    for send in (lambda: gcs.mav.command_int_send(1, 1, 0, d.MAV_CMD_REQUEST_MESSAGE, 0, 0, 148, 0, 0, 0, 0, 0, 0),
                 lambda: gcs.mav.command_long_send(1, 1, d.MAV_CMD_REQUEST_MESSAGE, 0, 148, 0, 0, 0, 0, 0, 0)):
        send()
        v = recv(gcs, "AUTOPILOT_VERSION", 5.0)
        assert v is not None and v.capabilities & d.MAV_PROTOCOL_CAPABILITY_MAVLINK2
        assert v.capabilities & d.MAV_PROTOCOL_CAPABILITY_COMMAND_INT
    # Arming (nothing to arm) is unsupported, in both forms; a message we never send too.
    gcs.mav.command_int_send(1, 1, 0, d.MAV_CMD_COMPONENT_ARM_DISARM, 0, 0, 1, 0, 0, 0, 0, 0, 0)
    assert recv(gcs, "COMMAND_ACK", 5.0, cond=lambda m: m.command == d.MAV_CMD_COMPONENT_ARM_DISARM).result == \
        d.MAV_RESULT_UNSUPPORTED
    gcs.mav.command_long_send(1, 1, d.MAV_CMD_REQUEST_MESSAGE, 0, 24, 0, 0, 0, 0, 0, 0)
    assert recv(gcs, "COMMAND_ACK", 5.0, cond=lambda m: m.command == d.MAV_CMD_REQUEST_MESSAGE).result == \
        d.MAV_RESULT_UNSUPPORTED
    # A command to another system gets nothing from us.
    gcs.mav.command_long_send(7, 1, d.MAV_CMD_COMPONENT_ARM_DISARM, 0, 1, 0, 0, 0, 0, 0, 0)
    assert recv(gcs, "COMMAND_ACK", 2.0) is None


def test_message_intervals_and_data_streams_really_change_what_is_sent(bridge):
    d = dialect()
    s = bridge()
    gcs = s["peer"]
    # SYSTEM_TIME slowed to 1 Hz. The schedule is a fixed grid (a late send does not move the
    # next one), so the rate shows in the mean gap; a single gap is short by the earlier send's
    # lateness on a loaded machine (seen: 2036, 3008, 4012 ms), never half a period.
    gcs.mav.command_long_send(1, 1, d.MAV_CMD_SET_MESSAGE_INTERVAL, 0, 2, 1_000_000, 0, 0, 0, 0, 0)
    assert recv(gcs, "COMMAND_ACK", 5.0, cond=lambda m: m.command == d.MAV_CMD_SET_MESSAGE_INTERVAL).result == \
        d.MAV_RESULT_ACCEPTED
    gcs.mav.command_int_send(1, 1, 0, d.MAV_CMD_GET_MESSAGE_INTERVAL, 0, 0, 2, 0, 0, 0, 0, 0, 0)
    assert recv(gcs, "MESSAGE_INTERVAL", 5.0, cond=lambda m: m.message_id == 2).interval_us == 1_000_000
    recv(gcs, "SYSTEM_TIME", 5.0)
    stamps = [recv(gcs, "SYSTEM_TIME", 5.0).time_boot_ms for _ in range(4)]
    # mean gap: one period less the first send's lateness spread over three gaps
    assert (stamps[-1] - stamps[0]) / (len(stamps) - 1) >= 950, stamps
    assert all(b - a >= 500 for a, b in zip(stamps, stamps[1:])), stamps
    # Disabled: while ten heartbeats arrive, no SYSTEM_TIME.
    gcs.mav.command_long_send(1, 1, d.MAV_CMD_SET_MESSAGE_INTERVAL, 0, 2, -1, 0, 0, 0, 0, 0)
    recv(gcs, "COMMAND_ACK", 5.0, cond=lambda m: m.command == d.MAV_CMD_SET_MESSAGE_INTERVAL)
    seen = []
    while sum(m.get_type() == "HEARTBEAT" for m in seen) < 10:
        m = recv(gcs, ["HEARTBEAT", "SYSTEM_TIME"], 5.0)
        assert m is not None
        seen.append(m)
    assert not [m for m in seen[1:] if m.get_type() == "SYSTEM_TIME"]
    # A message the bridge does not send, and an interval too short.
    gcs.mav.command_long_send(1, 1, d.MAV_CMD_SET_MESSAGE_INTERVAL, 0, 24, 100_000, 0, 0, 0, 0, 0)
    assert recv(gcs, "COMMAND_ACK", 5.0, cond=lambda m: m.command == d.MAV_CMD_SET_MESSAGE_INTERVAL).result == \
        d.MAV_RESULT_UNSUPPORTED
    gcs.mav.command_long_send(1, 1, d.MAV_CMD_SET_MESSAGE_INTERVAL, 0, 1, 10, 0, 0, 0, 0, 0)
    assert recv(gcs, "COMMAND_ACK", 5.0, cond=lambda m: m.command == d.MAV_CMD_SET_MESSAGE_INTERVAL).result == \
        d.MAV_RESULT_DENIED
    # REQUEST_DATA_STREAM: EXTENDED_STATUS stopped (no SYS_STATUS over ten heartbeats), restarted.
    gcs.mav.request_data_stream_send(1, 1, d.MAV_DATA_STREAM_EXTENDED_STATUS, 0, 0)
    recv(gcs, "HEARTBEAT", 5.0)
    seen = []
    while sum(m.get_type() == "HEARTBEAT" for m in seen) < 10:
        seen.append(recv(gcs, ["HEARTBEAT", "SYS_STATUS"], 5.0))
        assert seen[-1] is not None
    assert not [m for m in seen[1:] if m.get_type() == "SYS_STATUS"]
    gcs.mav.request_data_stream_send(1, 1, d.MAV_DATA_STREAM_EXTENDED_STATUS, 2, 1)
    assert recv(gcs, "SYS_STATUS", 5.0) is not None
    gcs.mav.command_long_send(1, 1, d.MAV_CMD_GET_MESSAGE_INTERVAL, 0, 1, 0, 0, 0, 0, 0, 0)
    assert recv(gcs, "MESSAGE_INTERVAL", 5.0, cond=lambda m: m.message_id == 1).interval_us == 500_000


def test_missions_timesync_ping_and_ftp_are_answered(bridge):
    d = dialect()
    s = bridge()
    gcs = s["peer"]
    for t in (d.MAV_MISSION_TYPE_MISSION, d.MAV_MISSION_TYPE_FENCE, d.MAV_MISSION_TYPE_RALLY):
        gcs.mav.mission_request_list_send(1, 1, t)
        m = recv(gcs, "MISSION_COUNT", 5.0)
        assert m is not None and m.count == 0 and m.mission_type == t
    gcs.mav.mission_count_send(1, 1, 3, d.MAV_MISSION_TYPE_MISSION)
    a = recv(gcs, "MISSION_ACK", 5.0)
    assert a is not None and a.type == d.MAV_MISSION_UNSUPPORTED and a.target_system == 255
    gcs.mav.mission_clear_all_send(1, 1, d.MAV_MISSION_TYPE_FENCE)
    a = recv(gcs, "MISSION_ACK", 5.0)
    assert a is not None and a.type == d.MAV_MISSION_UNSUPPORTED and a.mission_type == d.MAV_MISSION_TYPE_FENCE
    gcs.mav.timesync_send(0, 123456789, 1, 1)
    ts = recv(gcs, "TIMESYNC", 5.0, cond=lambda m: m.ts1 == 123456789)
    assert ts is not None and ts.tc1 > 0
    gcs.mav.ping_send(42, 7, 0, 0)
    p = recv(gcs, "PING", 5.0)
    assert p is not None and (p.time_usec, p.seq, p.target_system, p.target_component) == (42, 7, 255, 190)
    payload = bytearray(251)
    payload[0:2] = (5).to_bytes(2, "little")
    payload[3] = 3  # ListDirectory
    gcs.mav.file_transfer_protocol_send(0, 1, 1, payload)
    f = recv(gcs, "FILE_TRANSFER_PROTOCOL", 5.0)
    assert f is not None
    r = bytes(f.payload)
    assert int.from_bytes(r[0:2], "little") == 6 and r[3] == 129 and r[5] == 3 and r[4] == 1


def test_heartbeat_and_status_tell_the_truth(bridge):
    from pymavlink import mavutil
    d = dialect()
    s = bridge()
    gcs = s["peer"]
    hb = recv(gcs, "HEARTBEAT", 5.0)
    assert hb.type == d.MAV_TYPE_SUBMARINE and hb.autopilot == d.MAV_AUTOPILOT_GENERIC
    assert hb.base_mode == 0 and hb.custom_mode == 0
    assert mavutil.mode_string_v10(hb) != "STABILIZE"
    assert hb.system_status == d.MAV_STATE_STANDBY  # no fix yet
    st = recv(gcs, "SYS_STATUS", 5.0)
    assert st.onboard_control_sensors_present == 0  # nothing heard yet
    assert (st.onboard_control_sensors_present_extended, st.onboard_control_sensors_enabled_extended) == (0, 0)
    # Health is "no error": set for everything but a present sensor that timed out.
    assert st.onboard_control_sensors_health & d.MAV_SYS_STATUS_GEOFENCE
    first_fix(s)
    s["sensors"].attitude(1.02)
    st = recv(gcs, "SYS_STATUS", 5.0, cond=lambda m: m.onboard_control_sensors_present & d.MAV_SYS_STATUS_AHRS)
    assert st is not None
    assert not st.onboard_control_sensors_present & d.MAV_SYS_STATUS_GEOFENCE
    assert st.onboard_control_sensors_present == st.onboard_control_sensors_enabled
    assert st.onboard_control_sensors_health & st.onboard_control_sensors_present == \
        st.onboard_control_sensors_present
    assert recv(gcs, "HEARTBEAT", 5.0, cond=lambda m: m.system_status == d.MAV_STATE_ACTIVE) is not None
    es = recv(gcs, "ESTIMATOR_STATUS", 5.0, cond=lambda m: m.flags & d.ESTIMATOR_POS_HORIZ_ABS)
    assert es is not None, s["bridge"].text()
    assert es.flags & d.ESTIMATOR_ATTITUDE and es.flags & d.ESTIMATOR_POS_VERT_ABS
    assert 0 < es.pos_horiz_accuracy < 1.0 and 0 < es.pos_vert_accuracy < 1.0
    assert 0 <= es.pos_horiz_ratio < 1.0  # the fused range was inside the gate
    x = recv(gcs, "EXTENDED_SYS_STATE", 5.0)
    assert x is not None and x.landed_state == d.MAV_LANDED_STATE_UNDEFINED
    t = recv(gcs, "SYSTEM_TIME", 5.0)
    assert abs(t.time_unix_usec / 1e6 - time.time()) < 60.0


def test_one_time_boot_ms_clock_and_no_wrap_with_unix_stamps(bridge):
    """`clock = "source"` with UNIX-time stamps (1.8e9 s): every time_boot_ms is the bridge's
    own clock (SYSTEM_TIME's), never the stamp cut to 32 bits."""
    s = bridge(FAST + '[timing]\nclock = "source"\n')
    gcs, sens = s["peer"], s["sensors"]
    t0 = 1_800_000_000.0
    for k in range(3):
        sens.range(t0 + k, 1, 10.0, *BUOY_N)
    g = recv(gcs, "GLOBAL_POSITION_INT", 10.0)
    assert g is not None, s["bridge"].text()
    now = recv(gcs, "SYSTEM_TIME", 5.0).time_boot_ms
    assert 0 < g.time_boot_ms <= now, (g.time_boot_ms, now)
    l = recv(gcs, "LOCAL_POSITION_NED", 5.0)
    a = recv(gcs, "ATTITUDE", 5.0)
    for m in (l, a):
        assert 0 < m.time_boot_ms <= now + 2000, (m, now)
    o = recv(gcs, "ODOMETRY", 5.0)
    # ODOMETRY.time_usec is the navigator's (here the senders') time, in full.
    assert abs(o.time_usec / 1e6 - (t0 + 2)) < 1.0, o.time_usec


def test_companion_sends_nothing_before_the_first_fix_then_gateable_odometry(bridge):
    d = dialect()
    s = bridge('mode = "companion"\n' + FAST)
    ap, sens = s["peer"], s["sensors"]
    for k in range(5):
        sens.depth(0.5 + 0.1 * k, 1.0)
        sens.attitude(0.55 + 0.1 * k)
    seen = []
    while sum(m.get_type() == "HEARTBEAT" for m in seen) < 5:
        seen.append(recv(ap, ["HEARTBEAT", "ODOMETRY", "GPS_INPUT"], 5.0))
        assert seen[-1] is not None
    assert not [m for m in seen if m.get_type() != "HEARTBEAT"], seen
    assert all(m.system_status == d.MAV_STATE_STANDBY for m in seen)
    sens.range(1.2, 1, 10.0, *BUOY_N)
    o = recv(ap, "ODOMETRY", 10.0)
    assert o is not None, s["bridge"].text()
    assert o.frame_id == d.MAV_FRAME_LOCAL_FRD and o.child_frame_id == d.MAV_FRAME_BODY_FRD
    assert o.estimator_type == d.MAV_ESTIMATOR_TYPE_GPS_INS
    assert 1 <= o.quality <= 100, o.quality


def test_companion_gps_input_and_the_autopilots_origin(bridge):
    d = dialect()
    cfg = 'mode = "companion"\nidentity = { companion_output = "gps_input" }\n' + FAST
    s = bridge(cfg)
    ap, sens = s["peer"], s["sensors"]
    # SET_GPS_GLOBAL_ORIGIN to our system until the autopilot answers with its origin.
    so = recv(ap, "SET_GPS_GLOBAL_ORIGIN", 5.0)
    assert so is not None and so.target_system == 1 and (so.latitude, so.longitude) == (LAT, LON)
    ap.mav.srcSystem, ap.mav.srcComponent = 1, 1  # the autopilot
    ap.mav.gps_global_origin_send(LAT + 1000, LON, 0)
    txt = recv(ap, "STATUSTEXT", 5.0, cond=lambda m: "origin taken from the autopilot" in m.text)
    assert txt is not None, s["bridge"].text()
    seen = []
    while sum(m.get_type() == "HEARTBEAT" for m in seen) < 5:
        seen.append(recv(ap, ["HEARTBEAT", "SET_GPS_GLOBAL_ORIGIN"], 5.0))
        assert seen[-1] is not None
    assert not [m for m in seen[1:] if m.get_type() == "SET_GPS_GLOBAL_ORIGIN"]
    # The autopilot's origin is 11 m north of ours: the buoy 10 m north of ours is 1.1 m south
    # of it; a range of 1.1 m from x0 = 0 is the consistent first fix in its frame.
    sens.depth(1.0, 0.0)
    sens.range(1.01, 1, 1.111, *BUOY_N)
    g = recv(ap, "GPS_INPUT", 10.0)
    assert g is not None, s["bridge"].text()
    assert g.fix_type == d.GPS_FIX_TYPE_3D_FIX
    assert g.satellites_visible == 1  # one buoy heard
    assert 0 < g.horiz_accuracy < 1.0 and 0 < g.vert_accuracy < 1.0
    assert g.hdop > 0 and g.vdop > 0
    # GPS time from the system clock: UTC + 18 leap seconds since 1980-01-06.
    gps_s = time.time() + 18 - 315_964_800
    assert g.time_week == int(gps_s // 604_800) or abs(g.time_week * 604_800 - gps_s) < 120
    assert abs(g.time_week * 604_800 + g.time_week_ms / 1000 - gps_s) < 60.0
    assert abs(g.lat - (LAT + 1000)) < 200  # about the autopilot's origin


def test_a_missing_origin_is_warned_about_loudly(bridge, tmp_path):
    s = bridge(FAST.replace(ORIGIN, ""), wait_heartbeat=False)
    t = recv(s["peer"], "STATUSTEXT", 10.0, cond=lambda m: "no [origin]" in m.text)
    assert t is not None and t.severity == dialect().MAV_SEVERITY_WARNING
    assert "no [origin] configured" in s["bridge"].text()
    s = bridge(FAST, wait_heartbeat=False)
    seen = []
    while sum(m.get_type() == "HEARTBEAT" for m in seen) < 3:
        seen.append(recv(s["peer"], ["HEARTBEAT", "STATUSTEXT"], 10.0))
        assert seen[-1] is not None
    assert not [m for m in seen if m.get_type() == "STATUSTEXT" and "origin" in m.text], seen
    assert "no [origin]" not in s["bridge"].text()


def mavproxy_cmd():
    own = pathlib.Path(sys.executable).parent / "mavproxy.py"
    assert own.exists(), "mavproxy.py not in the test environment (pip install --no-deps mavproxy==1.8.75)"
    return [sys.executable, str(own)]


def test_mavproxy_shows_no_invented_mode_and_no_fence_breach(tmp_path):
    """MAVProxy as the ground station: the mode it derives from the HEARTBEAT is not an
    ArduSub mode and it announces nothing about a fence."""
    p_in, p_mp = free_port(), free_port()
    cfg = write_config(tmp_path / "b.toml", FAST)
    b = Bridge(["--input", f"udpin:127.0.0.1:{p_in}", "--output", f"udpout:127.0.0.1:{p_mp}", "--config", cfg],
               tmp_path)
    log = open(tmp_path / "mavproxy.out", "w")
    mp = subprocess.Popen([*mavproxy_cmd(), f"--master=udpin:127.0.0.1:{p_mp}", "--non-interactive",
                           "--nowait", "--state-basedir", str(tmp_path)],
                          cwd=tmp_path, stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT)
    try:
        sens = Sensors(f"udpout:127.0.0.1:{p_in}")
        end = time.monotonic() + 60.0
        text = ""
        k = 0
        # Feed sensors (SYS_STATUS bits change) until MAVProxy has seen the vehicle and its
        # sensors come and go through several SYS_STATUS messages.
        while time.monotonic() < end:
            sens.depth(1.0 + 0.1 * k, 0.0)
            sens.attitude(1.0 + 0.1 * k)
            k += 1
            time.sleep(0.1)
            log.flush()
            text = (tmp_path / "mavproxy.out").read_text()
            if "Detected vehicle" in text and k > 40:
                break
        assert "Detected vehicle" in text, text
        assert "STABILIZE" not in text and "fence" not in text.lower(), text
    finally:
        mp.terminate()
        try:
            mp.wait(10)
        except subprocess.TimeoutExpired:
            mp.kill()
        log.close()
        b.stop()
