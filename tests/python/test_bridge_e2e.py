"""The whole chain on 127.0.0.1: `auvnav-bridge simulate` (the paper mission's sensors as MAVLink)
→ auvnav-bridge (the navigator) → MAVProxy (router) → pymavlink (ground station), and
`simulate | bridge` over a pipe. The bridge's estimates are compared with the simulation's truth
and with the same navigator run in-process on the same measurements (`simulate --nav-csv`).

The simulated clock is the message clock (`timing.clock = "source"`, written by
`simulate --bridge-config`), so `--speed` only shortens the test. Estimates are read from
ODOMETRY, whose time_usec is the estimate's navigator time (here the simulation's time); every
time_boot_ms is the bridge's own clock.
"""
import csv
import math
import os
import pathlib
import shutil
import subprocess
import sys
import time

import pytest

from test_bridge_common import BRIDGE, Bridge, Sensors, collect, connect, dialect, free_port, recv, write_config

# `cargo xtask test` builds the bridge first; a missing binary is a failure, not a skip.
assert os.path.exists(BRIDGE), f"bridge binary {BRIDGE} not built (cargo build --release -p auvnav-mavlink-bridge)"

# Paper's published position RMSE (Table 7), the navigation accuracy target.
PAPER_RMSE = {"x": 0.0746, "y": 0.1167, "z": 0.1395}
BASE = """
[rates]
heartbeat = 1.0
position = 25.0
odometry = 25.0
status = 1.0
stats = 2.0
"""


def read_csv(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return [{k: float(v) for k, v in r.items()} for r in rows]


def interp(rows, t, key):
    """Linear interpolation of column `key` at time t (rows sorted by t)."""
    lo, hi = 0, len(rows) - 1
    if t <= rows[0]["t"]:
        return rows[0][key]
    if t >= rows[-1]["t"]:
        return rows[-1][key]
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if rows[mid]["t"] <= t:
            lo = mid
        else:
            hi = mid
    a, b = rows[lo], rows[hi]
    w = (t - a["t"]) / (b["t"] - a["t"])
    return a[key] + w * (b[key] - a[key])


def rmse(samples, truth, t_min):
    """Per-axis RMSE of (t, x, y, z) samples against truth, for t >= t_min."""
    out = {}
    for i, k in enumerate("xyz"):
        errs = [(s[i + 1] - interp(truth, s[0], k)) ** 2 for s in samples if s[0] >= t_min]
        assert errs, "no samples"
        out[k] = math.sqrt(sum(errs) / len(errs))
    return out


def mavproxy_cmd():
    """MAVProxy of the running Python's environment first (target/venv in `cargo xtask test`)."""
    own = pathlib.Path(sys.executable).parent / "mavproxy.py"
    exe = str(own) if own.exists() else shutil.which("mavproxy.py")
    assert exe, "mavproxy.py not found (pip install --no-deps mavproxy==1.8.75)"
    return [sys.executable, exe]


def vmrss_kb(pid):
    for line in pathlib.Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1])
    return None


def simulate(tmp, *args, **kw):
    return subprocess.run([BRIDGE, "simulate", "--log-level", "warn", *args], cwd=tmp, capture_output=True,
                          timeout=kw.pop("timeout", 120), **kw)


def start_simulate(mission, speed, seed, *args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL):
    """`auvnav-bridge simulate` of the fixture's mission in the background, writing its truth and
    the in-process navigator's estimates (`--nav-csv`) beside the fixture's files."""
    tmp = mission["tmp"]
    return subprocess.Popen([BRIDGE, "simulate", "--config", mission["base"], "--speed", str(speed), "--seed",
                             str(seed), "--truth", str(tmp / "truth.csv"), "--nav-csv", str(tmp / "inproc.csv"),
                             "--log-level", "warn", *args], cwd=tmp, stdout=stdout, stderr=stderr)


def rmse_beside_in_process(tmp, samples, t_min):
    """The samples' per-axis RMSE against the simulation's truth and the in-process navigator's
    on the same measurements, both for t >= t_min."""
    truth = read_csv(tmp / "truth.csv")
    inproc = [(r["t"], r["x"], r["y"], r["z"]) for r in read_csv(tmp / "inproc.csv")]
    return rmse(samples, truth, t_min), rmse(inproc, truth, t_min)


def assert_as_good_as_in_process(got, ref):
    """Within 1.2x the in-process RMSE plus 1 cm: MAVLink's float32/mm/degE7 quantisation and
    the ground station's sampling of the estimates."""
    for k in "xyz":
        assert got[k] <= 1.2 * ref[k] + 0.01, (k, got, ref)


@pytest.fixture
def mission(tmp_path):
    base = write_config(tmp_path / "base.toml", BASE)
    r = simulate(tmp_path, "--config", base, "--duration", "0", "--bridge-config", str(tmp_path / "bridge.toml"))
    assert r.returncode == 0, r.stderr.decode()
    return dict(tmp=tmp_path, base=base, cfg=str(tmp_path / "bridge.toml"))


def test_simulated_mission_through_mavproxy_reaches_the_ground_station_within_targets(mission):
    d = dialect()
    tmp = mission["tmp"]
    p_in, p_mp, p_gcs = free_port(), free_port(), free_port()
    mp = subprocess.Popen([*mavproxy_cmd(), f"--master=udpin:127.0.0.1:{p_mp}", f"--out=udpout:127.0.0.1:{p_gcs}",
                           "--daemon", "--non-interactive", "--nowait", "--state-basedir", str(tmp)],
                          cwd=tmp, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    gcs = connect(f"udpin:127.0.0.1:{p_gcs}")
    bridge = Bridge(["--config", mission["cfg"], "--input", f"udpin:127.0.0.1:{p_in}",
                     "--output", f"udpout:127.0.0.1:{p_mp}"], tmp)
    sim = None
    try:
        hb = recv(gcs, "HEARTBEAT", 15.0, cond=lambda m: m.get_srcSystem() == 1 and m.get_srcComponent() == 1)
        assert hb is not None, "no HEARTBEAT through MAVProxy\n" + bridge.text()
        assert hb.type == d.MAV_TYPE_SUBMARINE
        sim = start_simulate(mission, 25, 3, "--output", f"udpout:127.0.0.1:{p_in}", stderr=subprocess.PIPE)
        local, glob, rss = [], [], []
        t_end = time.monotonic() + 60.0
        while time.monotonic() < t_end:
            m = gcs.recv_match(type=["ODOMETRY", "GLOBAL_POSITION_INT"], blocking=True, timeout=0.2)
            if m is not None and m.get_srcSystem() == 1 and m.get_srcComponent() == 1:
                if m.get_type() == "ODOMETRY":
                    local.append((m.time_usec / 1e6, m.x, m.y, m.z))
                else:
                    glob.append((m.lat * 1e-7, m.lon * 1e-7))
            if len(rss) < 50 and bridge.alive():
                rss.append(vmrss_kb(bridge.proc.pid))
            if sim.poll() is not None:
                # The last estimates after the last message.
                for m in collect(gcs, 1.0, "ODOMETRY"):
                    local.append((m.time_usec / 1e6, m.x, m.y, m.z))
                break
        assert sim.returncode == 0, sim.stderr.read().decode()
        assert bridge.alive()
    finally:
        if sim is not None and sim.poll() is None:
            sim.kill()
        bridge.stop()
        mp.terminate()
        mp.wait(5)
        gcs.close()
    assert len(local) > 100, bridge.text()[-3000:]
    # Positions near the origin (lat 44.58, lon 33.46): within ~1 km.
    assert glob and all(abs(la - 44.58) < 0.01 and abs(lo - 33.46) < 0.015 for la, lo in glob)
    # The first 10 s are the filter's convergence from x0; Table 7's figures are over the mission.
    bridge_rmse, ref = rmse_beside_in_process(tmp, local, 10.0)
    print("bridge RMSE", bridge_rmse, "in-process RMSE", ref)
    for k in "xyz":
        assert bridge_rmse[k] <= PAPER_RMSE[k], (k, bridge_rmse, ref)
    assert_as_good_as_in_process(bridge_rmse, ref)
    assert max(rss) <= 20 * 1024, f"VmRSS {max(rss)} kB"


def test_simulate_piped_into_the_bridge_matches_the_in_process_navigator(mission):
    tmp = mission["tmp"]
    p_gcs = free_port()
    gcs = connect(f"udpin:127.0.0.1:{p_gcs}")
    sim = start_simulate(mission, 30, 5, "--duration", "90", stdout=subprocess.PIPE)
    bridge = Bridge(["--config", mission["cfg"], "--input", "stdin", "--output", f"udpout:127.0.0.1:{p_gcs}"], tmp,
                    stdin=sim.stdout)
    sim.stdout.close()
    local = []
    try:
        t_end = time.monotonic() + 30.0
        while time.monotonic() < t_end and bridge.alive():
            m = gcs.recv_match(type="ODOMETRY", blocking=True, timeout=0.2)
            if m is not None:
                local.append((m.time_usec / 1e6, m.x, m.y, m.z))
        # The bridge leaves by itself when its only input ends.
        bridge.proc.wait(10)
        assert bridge.proc.returncode == 0
        assert sim.wait(10) == 0
    finally:
        if sim.poll() is None:
            sim.kill()
        bridge.stop()
        gcs.close()
    log = bridge.text()
    assert "end of input" in log and "rejected_nav=" in log, log[-2000:]
    assert len(local) > 50, log[-2000:]
    got, ref = rmse_beside_in_process(tmp, local, 10.0)
    print("pipe RMSE", got, "in-process", ref)
    assert_as_good_as_in_process(got, ref)


def test_bad_values_during_a_mission_leave_the_estimate_unharmed(mission):
    tmp = mission["tmp"]
    p_in, p_gcs = free_port(), free_port()
    gcs = connect(f"udpin:127.0.0.1:{p_gcs}")
    bridge = Bridge(["--config", mission["cfg"], "--input", f"udpin:127.0.0.1:{p_in}",
                     "--output", f"udpout:127.0.0.1:{p_gcs}"], tmp)
    sim = start_simulate(mission, 20, 7, "--duration", "60", "--output", f"udpout:127.0.0.1:{p_in}")
    bad = Sensors(f"udpout:127.0.0.1:{p_in}")
    local, texts, injected = [], [], False
    try:
        t_end = time.monotonic() + 30.0
        while time.monotonic() < t_end and sim.poll() is None:
            m = gcs.recv_match(type=["ODOMETRY", "STATUSTEXT"], blocking=True, timeout=0.2)
            if m is None:
                continue
            if m.get_type() == "STATUSTEXT":
                texts.append(m.text)
                continue
            t = m.time_usec / 1e6
            local.append((t, m.x, m.y, m.z))
            if not injected and t > 30.0:
                injected = True
                base = recv(gcs, "AUVNAV_BRIDGE_STATS", 3.0)
                bad.attitude(t + 0.5, roll=float("nan"))
                bad.range(t + 0.5, 99, 40.0, 445800000, 334600000)
                bad.depth(t - 5.0, 2.0)
                bad.depth(t + 0.5, -3.0)
        for m in collect(gcs, 1.0, "ODOMETRY"):
            local.append((m.time_usec / 1e6, m.x, m.y, m.z))
        st = recv(gcs, "AUVNAV_BRIDGE_STATS", 3.0)
    finally:
        if sim.poll() is None:
            sim.kill()
        bridge.stop()
        gcs.close()
    assert injected, bridge.text()[-2000:]
    assert st.rejected_decode >= base.rejected_decode + 4
    assert any("rejected" in t for t in texts), texts
    assert_as_good_as_in_process(*rmse_beside_in_process(tmp, local, 10.0))
    # No jump: consecutive estimates 40 ms apart move less than the vehicle can.
    after = [s for s in local if s[0] > 29.0]
    for a, b in zip(after, after[1:]):
        dt = max(b[0] - a[0], 0.04)
        assert math.dist(a[1:], b[1:]) <= 0.5 + 3.0 * dt, (a, b)


def test_real_time_on_the_wall_clock_matches_the_in_process_navigator(mission):
    """`timing.clock = "wall"`: the bridge maps the simulator's stamps onto its own clock by the
    minimum transport delay. The unknown constant offset between the two clocks is recovered by
    a 1-D fit (it does not change the shape of the error), then the error is compared with the
    in-process navigator's on the same measurements."""
    import numpy as np
    tmp = mission["tmp"]
    text = pathlib.Path(mission["cfg"]).read_text().replace('clock = "source"', 'clock = "wall"')
    cfg = write_config(tmp / "wall.toml", text)
    p_in, p_gcs = free_port(), free_port()
    gcs = connect(f"udpin:127.0.0.1:{p_gcs}")
    bridge = Bridge(["--config", cfg, "--input", f"udpin:127.0.0.1:{p_in}", "--output", f"udpout:127.0.0.1:{p_gcs}"],
                    tmp)
    sim = start_simulate(mission, 1, 11, "--duration", "25", "--output", f"udpout:127.0.0.1:{p_in}")
    local = []
    try:
        t_end = time.monotonic() + 40.0
        while time.monotonic() < t_end and sim.poll() is None:
            m = gcs.recv_match(type="ODOMETRY", blocking=True, timeout=0.2)
            if m is not None:
                local.append((m.time_usec / 1e6, m.x, m.y, m.z))
        assert sim.wait(10) == 0
    finally:
        if sim.poll() is None:
            sim.kill()
        bridge.stop()
        gcs.close()
    assert 'clock = "wall"' in text
    truth = read_csv(tmp / "truth.csv")
    inproc = read_csv(tmp / "inproc.csv")
    assert len(local) > 100, bridge.text()[-2000:]
    tt = np.array([r["t"] for r in truth])
    tr = np.array([[r["x"], r["y"], r["z"]] for r in truth])
    ts = np.array([s[0] for s in local])
    ps = np.array([s[1:] for s in local])

    def err(offset):
        t = ts - offset
        keep = (t >= 8.0) & (t <= tt[-1])
        if keep.sum() < 50:
            return np.full(3, np.inf), 0
        ref = np.stack([np.interp(t[keep], tt, tr[:, i]) for i in range(3)], axis=1)
        return np.sqrt(np.mean((ps[keep] - ref) ** 2, axis=0)), keep.sum()

    lo, hi = ts[0] - tt[-1], ts[-1]
    grid = np.arange(lo, hi, 0.05)
    best = min(grid, key=lambda o: err(o)[0].sum())
    fine = np.arange(best - 0.06, best + 0.06, 0.001)
    best = min(fine, key=lambda o: err(o)[0].sum())
    got, n = err(best)
    ref = rmse([(r["t"], r["x"], r["y"], r["z"]) for r in inproc], truth, 8.0)
    print("wall-clock RMSE", got, "over", n, "samples, offset", best, "in-process", ref)
    for i, k in enumerate("xyz"):
        assert got[i] <= 1.5 * ref[k] + 0.02, (k, got, ref)


def test_a_silent_sensor_source_degrades_health_and_the_estimate_recovers(mission):
    """The whole sensor stream stops for 30 s of mission time (`simulate --blackout 40,30`; at
    --speed 20 that is 1.5 s of wall time, against a 1 s sensor timeout)."""
    d = dialect()
    tmp = mission["tmp"]
    text = pathlib.Path(mission["cfg"]).read_text().replace("sensor_timeout_s = 30.0", "sensor_timeout_s = 1.0")
    assert "sensor_timeout_s = 1.0" in text
    cfg = write_config(tmp / "silence.toml", text)
    p_in, p_gcs = free_port(), free_port()
    gcs = connect(f"udpin:127.0.0.1:{p_gcs}")
    bridge = Bridge(["--config", cfg, "--input", f"udpin:127.0.0.1:{p_in}", "--output", f"udpout:127.0.0.1:{p_gcs}"],
                    tmp)
    sim = start_simulate(mission, 20, 13, "--duration", "120", "--blackout", "40,30",
                         "--output", f"udpout:127.0.0.1:{p_in}")
    local, texts, states = [], [], []
    try:
        t_end = time.monotonic() + 30.0
        while time.monotonic() < t_end and sim.poll() is None:
            m = gcs.recv_match(type=["ODOMETRY", "STATUSTEXT", "HEARTBEAT"], blocking=True, timeout=0.2)
            if m is None:
                continue
            if m.get_type() == "STATUSTEXT":
                texts.append(m.text)
            elif m.get_type() == "HEARTBEAT":
                states.append(m.system_status)
            else:
                local.append((m.time_usec / 1e6, m.x, m.y, m.z))
        for m in collect(gcs, 1.5, ["ODOMETRY", "HEARTBEAT"]):
            if m.get_type() == "HEARTBEAT":
                states.append(m.system_status)
            else:
                local.append((m.time_usec / 1e6, m.x, m.y, m.z))
        assert sim.wait(10) == 0
    finally:
        if sim.poll() is None:
            sim.kill()
        bridge.stop()
        gcs.close()
    joined = " | ".join(texts)
    assert "timeout" in joined and "buoy 1 lost" in joined and "back" in joined, joined
    # Health: CRITICAL while silent, ACTIVE again afterwards.
    assert d.MAV_STATE_CRITICAL in states, states
    crit = states.index(d.MAV_STATE_CRITICAL)
    assert d.MAV_STATE_ACTIVE in states[crit:], states
    after = [s for s in local if s[0] >= 90.0]
    assert len(after) > 50, bridge.text()[-2000:]
    got, ref = rmse_beside_in_process(tmp, after, 90.0)
    print("after the silence: bridge RMSE", got, "in-process", ref)
    assert_as_good_as_in_process(got, ref)
