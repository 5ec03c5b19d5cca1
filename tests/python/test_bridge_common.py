"""Shared helpers of the auvnav-bridge tests (pymavlink as sensors and ground station).

Not a test module itself; it is named test_bridge_* only because that is the bridge's file
pattern in tests/python. Every peer talks to 127.0.0.1 on random free ports; every process is
stopped by the fixture that started it.
"""
import os

os.environ["MAVLINK20"] = "1"  # before pymavlink is imported

import atexit
import importlib.util
import pathlib
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time

from pymavlink import mavutil
from pymavlink.generator import mavgen

REPO = pathlib.Path(__file__).resolve().parents[2]
XML = REPO / "xml" / "mavlink" / "auvnav.xml"
BRIDGE = os.environ.get("AUVNAV_BRIDGE", str(REPO / "target" / "release" / "auvnav-bridge"))

_dialect = None


def dialect():
    """The pymavlink module generated from xml/mavlink/auvnav.xml (same XML as the Rust side)."""
    global _dialect
    if _dialect is None:
        tmp = tempfile.mkdtemp(prefix="auvnav-pymav-")
        # Removed when the test process ends: every pytest run made one and left it in /tmp.
        atexit.register(shutil.rmtree, tmp, True)
        out = pathlib.Path(tmp) / "auvnav.py"
        opts = mavgen.Opts(str(out), wire_protocol="2.0", language="Python", validate=False)
        assert mavgen.mavgen(opts, [str(XML)]), "mavgen failed"
        spec = importlib.util.spec_from_file_location("auvnav_dialect", out)
        mod = importlib.util.module_from_spec(spec)
        sys.modules["auvnav_dialect"] = mod
        spec.loader.exec_module(mod)
        _dialect = mod
    # mavutil builds its parsers from this module global.
    mavutil.mavlink = _dialect
    mavutil.current_dialect = "auvnav"
    return _dialect


def free_port(kind=socket.SOCK_DGRAM):
    s = socket.socket(socket.AF_INET, kind)
    s.bind(("127.0.0.1", 0))
    p = s.getsockname()[1]
    s.close()
    return p


def connect(link, **kw):
    dialect()
    return mavutil.mavlink_connection(link, **kw)


def write_config(path, text):
    path = pathlib.Path(path)
    path.write_text(text)
    return str(path)


class Bridge:
    """A running auvnav-bridge process; stderr goes to a log file."""

    def __init__(self, args, tmp, stdin=None):
        self.log_path = pathlib.Path(tmp) / f"bridge-{time.monotonic_ns()}.log"
        self.log = open(self.log_path, "w")
        self.proc = subprocess.Popen([BRIDGE, *args], stdin=stdin or subprocess.DEVNULL,
                                     stdout=subprocess.DEVNULL, stderr=self.log)

    def alive(self):
        return self.proc.poll() is None

    def stop(self, sig=signal.SIGTERM, timeout=5.0):
        if self.proc.poll() is None:
            self.proc.send_signal(sig)
            try:
                self.proc.wait(timeout)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self.log.close()
        return self.proc.returncode

    def text(self):
        if not self.log.closed:
            self.log.flush()
        return self.log_path.read_text()


def final_stats(text):
    """The counters of the bridge's last `stats:` log line (printed at exit) as a dict."""
    line = [l for l in text.splitlines() if "stats:" in l][-1]
    out = {}
    for tok in line.split("stats:", 1)[1].split():
        k, _, v = tok.partition("=")
        out[k] = int(v)
    return out


def recv(conn, types, timeout=5.0, cond=None):
    """Next message of one of `types` satisfying `cond`, or None at the timeout."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        m = conn.recv_match(type=types, blocking=True, timeout=min(0.2, max(0.01, end - time.monotonic())))
        if m is not None and (cond is None or cond(m)):
            return m
    return None


def collect(conn, seconds, types=None):
    out = []
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        m = conn.recv_match(type=types, blocking=True, timeout=0.05)
        if m is not None:
            out.append(m)
    return out


def latest_stats(conn, timeout=3.0, cond=None):
    return recv(conn, "AUVNAV_BRIDGE_STATS", timeout, cond)


class Sensors:
    """A pymavlink sender standing in for the vehicle's sensors (ids = the bridge defaults)."""

    AHRS, IMU, DVL, DEPTH, MODEM, AUTOPILOT, GPS = 201, 200, 191, 158, 25, 1, 220

    def __init__(self, link, sysid=1):
        self.conn = connect(link, source_system=sysid, source_component=1)
        self.mav = self.conn.mav
        self.sent = 0

    def as_(self, sysid, compid):
        self.mav.srcSystem = sysid
        self.mav.srcComponent = compid
        return self.mav

    def depth(self, t, z, rho=1025.0, p0=1013.25, g=9.80665):
        self.as_(1, self.DEPTH).scaled_pressure2_send(int(round(t * 1000)) & 0xFFFFFFFF,
                                                      p0 + z * rho * g / 100.0, 0.0, 1500)
        self.sent += 1

    def gyro(self, t, p=0.0, q=0.0, r=0.0):
        """HIGHRES_IMU with the three gyro fields flagged (time_usec is 64-bit)."""
        self.as_(1, self.IMU).highres_imu_send(int(round(t * 1e6)), 0, 0, 0, p, q, r, 0, 0, 0, 0, 0, 0, 0,
                                               0b111000, 0)
        self.sent += 1

    def attitude(self, t, roll=0.0, pitch=0.0, yaw=0.0, rates=(0.0, 0.0, 0.0)):
        self.as_(1, self.AHRS).attitude_send(int(round(t * 1000)), roll, pitch, yaw, *rates)
        self.sent += 1

    def dvl(self, t, u, v, w, dt=0.2):
        self.as_(1, self.DVL).vision_position_delta_send(int(round(t * 1e6)), int(dt * 1e6), [0, 0, 0],
                                                           [u * dt, v * dt, w * dt], 100.0)
        self.sent += 1

    def range(self, t, beacon_id, r, lat_e7, lon_e7, alt=0.0):
        m = self.as_(1, self.MODEM)
        m.ranging_beacon_send(int(round(t * 1e6)), 0, 0, beacon_id, int(round(r * 1000)), lat_e7, lon_e7, alt,
                              0, 0xFFFFFFFF, 0xFFFFFFFF, 0, 0xFFFFFFFF, 0, 0)
        self.sent += 1
