"""The filter FMU fed, step by step, with the mission FMU's measurement outputs gives the
mission FMU's estimates: the same Navigator, the same samples, the same order."""
import numpy as np
import pytest

from test_fmu_util import MISSION, FILTER, STATE, slave, init, vrs

# The 50 Hz step of the sensors and the controller: each step carries at most one sample per
# channel (the filter sees only the latest value of a channel per step) and always one thruster
# sample (so the mission never falls back to the held codes at the step start).
H = 0.02
STEPS = 3000  # 60 s


@pytest.mark.parametrize("mode", ["tight", "paper"])
def test_filter_fmu_reproduces_mission_estimates(mode):
    m, mmd = slave(MISSION, name="mission")
    f, fmd = slave(FILTER, name="filter")
    mv, fv = vrs(mmd), vrs(fmd)
    init(m, strings={"filter.mode": mode}, reals={"init.sigma.pos": 0.5}, md=mmd)
    x0 = m.getReal([mv[f"est.{s}"] for s in STATE])
    init(f, strings={"filter.mode": mode}, reals={f"x0.{s}": x for s, x in zip(STATE, x0)},
         md=fmd)
    # Every filter input has a mission output of the same name.
    reals = [v.name for v in fmd.modelVariables if v.causality == "input" and v.type == "Real"]
    bools = [v.name for v in fmd.modelVariables if v.causality == "input" and v.type == "Boolean"]
    assert len(reals) > 20 and all(n in mv for n in reals + bools)
    # with the bias outputs (gyro bias, vertical current): the same navigator's
    est = [f"est.{s}" for s in STATE] + [f"est.sigma.{s}" for s in STATE] + \
        [f"est.bias.gyro.{c}" for c in "pqr"] + ["est.current.d"]
    m_out, f_out = [mv[n] for n in reals], [fv[n] for n in reals]
    mb_out, fb_out = [mv[n] for n in bools], [fv[n] for n in bools]
    for k in range(STEPS):
        t = k * H
        m.doStep(t, H)
        f.setReal(f_out, m.getReal(m_out))
        f.setBoolean(fb_out, m.getBoolean(mb_out))
        f.doStep(t, H)
        a = np.array(m.getReal([mv[n] for n in est]))
        b = np.array(f.getReal([fv[n] for n in est]))
        assert np.array_equal(a, b), f"t = {t + H}: {np.abs(a - b).max()}"
    acc = m.getInteger([mv["health.accepted"], mv["health.rejected"]])
    acc_f = f.getInteger([fv["health.accepted"], fv["health.rejected"]])
    assert acc == acc_f and acc[0] > 1000
    for x in (m, f):
        x.terminate()
        x.freeInstance()
