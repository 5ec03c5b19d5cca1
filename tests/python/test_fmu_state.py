"""FMU state: get/set and serialize/deserialize at t = 100 s continue exactly, into a fresh
instance and into another process; fmi2Reset then a rerun is identical."""
import subprocess
import sys

import numpy as np
import pytest
from fmpy import simulate_fmu

from test_fmu_util import MISSION, FILTER, STATE, slave, init, run_steps, unzipped, vrs

H = 0.02
N100 = 5000  # 100 s
N_AFTER = 1000  # 20 s more
NAMES = [f"truth.{s}" for s in STATE] + [f"est.{s}" for s in STATE] + ["range[1].r", "imu.u"]


def fresh(seed=7):
    s, md = slave(MISSION)
    init(s, ints={"seed": seed}, reals={"init.sigma.pos": 0.5}, md=md)
    return s, md


def test_get_set_state_at_100s_continues_exactly():
    s, md = fresh()
    run_steps(s, md, 0.0, N100, H, NAMES[:1])
    st = s.getFMUstate()
    ref = run_steps(s, md, 100.0, N_AFTER, H, NAMES)
    s.setFMUstate(st)
    again = run_steps(s, md, 100.0, N_AFTER, H, NAMES)
    assert np.array_equal(ref, again)
    # Into a fresh, never initialised instance.
    t, _ = slave(MISSION, name="fresh")
    t.setFMUstate(st)
    other = run_steps(t, md, 100.0, N_AFTER, H, NAMES)
    assert np.array_equal(ref, other)
    s.freeFMUstate(st)
    s.freeInstance()
    t.freeInstance()


SCRIPT = r"""
import sys, numpy as np
sys.path.insert(0, sys.argv[1])
from test_fmu_util import MISSION, slave, run_steps
from test_fmu_state import NAMES, N_AFTER, H
s, md = slave(MISSION, name="other-process")
st = s.deSerializeFMUstate(open(sys.argv[2], "rb").read())
s.setFMUstate(st)
np.save(sys.argv[3], run_steps(s, md, 100.0, N_AFTER, H, NAMES))
"""


def test_serialized_state_at_100s_continues_exactly_in_another_process(tmp_path):
    s, md = fresh()
    run_steps(s, md, 0.0, N100, H, NAMES[:1])
    st = s.getFMUstate()
    blob = bytes(s.serializeFMUstate(st))
    assert blob[:8] == b"AUVNAVFS"
    ref = run_steps(s, md, 100.0, N_AFTER, H, NAMES)
    # Same process, fresh instance.
    t, _ = slave(MISSION, name="fresh")
    st2 = t.deSerializeFMUstate(blob)
    t.setFMUstate(st2)
    assert np.array_equal(run_steps(t, md, 100.0, N_AFTER, H, NAMES), ref)
    # Another process.
    (tmp_path / "state.bin").write_bytes(blob)
    import pathlib
    here = str(pathlib.Path(__file__).parent)
    subprocess.run([sys.executable, "-c", SCRIPT, here, str(tmp_path / "state.bin"),
                    str(tmp_path / "out.npy")], check=True, timeout=120)
    assert np.array_equal(np.load(tmp_path / "out.npy"), ref)
    for x in (s, t):
        x.freeInstance()


def test_simulate_fmu_from_serialized_state_skips_initialisation():
    d, md = unzipped(MISSION)
    full = simulate_fmu(d, model_description=md, stop_time=4.0, output_interval=0.02,
                        output=NAMES)
    s, _ = slave(MISSION)
    init(s, md=md)  # the default start values, as simulate_fmu uses them
    run_steps(s, md, 0.0, 100, H, NAMES[:1])  # to t = 2 s
    blob = bytes(s.serializeFMUstate(s.getFMUstate()))
    s.freeInstance()
    part = simulate_fmu(d, model_description=md, start_time=2.0, stop_time=4.0,
                        output_interval=0.02, output=NAMES, fmu_state=blob)
    tail = full[full["time"] >= 2.0 - 1e-9]
    assert len(part) == len(tail) == 101
    for n in NAMES:
        assert np.array_equal(part[n], tail[n]), n


def test_default_start_values_match_explicit_seed_one():
    d, md = unzipped(MISSION)
    a = simulate_fmu(d, model_description=md, stop_time=3.0, output=["est.x"])
    b = simulate_fmu(d, model_description=md, stop_time=3.0, output=["est.x"],
                     start_values={"seed": 1})
    c = simulate_fmu(d, model_description=md, stop_time=3.0, output=["est.x"],
                     start_values={"seed": 2})
    assert np.array_equal(a["est.x"], b["est.x"])
    assert not np.array_equal(a["est.x"], c["est.x"]), "the seed matters"


@pytest.mark.parametrize("fmu", [MISSION, FILTER], ids=lambda p: p.stem)
def test_reset_then_rerun_is_identical(fmu):
    s, md = slave(fmu)
    names = [n for n in ["truth.x", "est.x", "est.sigma.x", "est.psi"] if n in vrs(md)]
    init(s, md=md)
    first = run_steps(s, md, 0.0, 500, H, names)
    s.reset()
    init(s, md=md)
    second = run_steps(s, md, 0.0, 500, H, names)
    assert np.array_equal(first, second)
    s.terminate()
    s.freeInstance()
