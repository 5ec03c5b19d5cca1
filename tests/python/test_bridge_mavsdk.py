"""MAVSDK (PyPI `mavsdk`, whose wheel ships the MAVSDK C++ core) as a ground station of
auvnav-bridge on 127.0.0.1: it discovers the bridge as an autopilot and reads position,
attitude, health, version and the parameters, then sets a parameter (and is refused an
invalid value) — the connection sequence of the ground-station and companion apps built on it.
"""
import os
import time

import re

from mavsdk import ComponentType, Configuration, ConnectionResult, Mavsdk
from mavsdk.plugins.info import Info
from mavsdk.plugins.param import Param
from mavsdk.plugins.telemetry import Telemetry

from test_bridge_common import BRIDGE, REPO, Bridge, Sensors, free_port, write_config

assert os.path.exists(BRIDGE), f"bridge binary {BRIDGE} not built (cargo build --release -p auvnav-mavlink-bridge)"

CFG = """
[origin]
lat_deg = 44.58
lon_deg = 33.46
[rates]
status = 5.0
"""
# A buoy 10 m north of the origin: a 10 m range is consistent with the initial guess x0 = 0.
BUOY = (445_800_900, 334_600_000)


def wait_for(fn, ok, timeout=30.0):
    """fn() until ok(value), polling; the last value at the timeout."""
    end = time.monotonic() + timeout
    v = fn()
    while not ok(v) and time.monotonic() < end:
        time.sleep(0.2)
        v = fn()
    return v


def test_mavsdk_ground_station_reads_the_vehicle_and_sets_a_parameter(tmp_path):
    p_in, p_gcs = free_port(), free_port()
    cfg = write_config(tmp_path / "b.toml", CFG)
    bridge = Bridge(["--input", f"udpin:127.0.0.1:{p_in}", "--output", f"udpout:127.0.0.1:{p_gcs}",
                     "--config", cfg], tmp_path)
    mavsdk = Mavsdk(Configuration.create_with_component_type(ComponentType.GROUND_STATION))
    try:
        assert mavsdk.add_any_connection(f"udpin://127.0.0.1:{p_gcs}") == ConnectionResult.SUCCESS
        system = mavsdk.first_autopilot(20.0)
        assert system is not None, bridge.text()
        sens = Sensors(f"udpout:127.0.0.1:{p_in}")
        for k in range(20):
            t = 1.0 + 0.1 * k
            sens.depth(t, 0.3)
            sens.attitude(t, yaw=0.5)
            sens.range(t + 0.01, 1, 10.0045, *BUOY)  # √(10² + 0.3²)
            time.sleep(0.05)
        telemetry, info, param = Telemetry(system), Info(system), Param(system)
        pos = wait_for(telemetry.position, lambda p: abs(p.relative_altitude_m + 0.3) < 0.1)
        assert abs(pos.latitude_deg - 44.58) < 1e-3 and abs(pos.longitude_deg - 33.46) < 1e-3, vars(pos)
        assert abs(pos.relative_altitude_m + 0.3) < 0.1, vars(pos)  # 0.3 m deep
        att = wait_for(telemetry.attitude_euler, lambda a: abs(a.yaw_deg - 28.65) < 2.0)
        assert abs(att.yaw_deg - 28.65) < 2.0, vars(att)  # 0.5 rad
        health = wait_for(telemetry.health, lambda h: h.is_global_position_ok)
        assert health.is_local_position_ok and health.is_global_position_ok and health.is_home_position_ok, \
            vars(health)
        version = info.get_version()
        want = re.search(r'^version = "(\d+)\.(\d+)\.(\d+)"', (REPO / "Cargo.toml").read_text(), re.M)
        assert (version.flight_sw_major, version.flight_sw_minor, version.flight_sw_patch) == \
            tuple(int(g) for g in want.groups()), vars(version)
        params = param.get_all_params()
        names = {p.name: p.value for p in params.float_params}
        assert {"AUVNAV_VERSION", "NAV_GATE_SIGMA", "NAV_USE_RANGES", "BR_RATE_POS"} <= set(names), names
        assert names["NAV_GATE_SIGMA"] == 5.0
        param.set_param_float("NAV_GATE_SIGMA", 4.0)
        assert param.get_param_float("NAV_GATE_SIGMA") == 4.0
        try:
            param.set_param_float("NAV_GATE_SIGMA", -1.0)
            refused = None
        except Exception as e:  # mavsdk.plugins.param.ParamError
            refused = str(e)
        assert refused is not None and "VALUE_OUT_OF_RANGE" in refused, refused
        assert param.get_param_float("NAV_GATE_SIGMA") == 4.0
        assert "parameter NAV_GATE_SIGMA = 4" in bridge.text()
    finally:
        mavsdk.destroy()
        bridge.stop()
