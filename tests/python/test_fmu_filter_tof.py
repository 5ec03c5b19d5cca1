"""Ranges by time of flight through the FMUs: the mission FMU on the field scenario (ranges
received at t_e + r/c, `range[i].emitted` = t_e) fed step by step to the filter FMU gives the
mission FMU's own estimates to the bit; the same ranges with their emission times withheld
(`range[i].emitted` = -1, unknown) give a different estimate."""
import numpy as np

from test_fmu_util import MISSION, FILTER, STATE, slave, init, vrs

H = 0.02
STEPS = 1500  # 30 s


def run(withhold_emission):
    m, mmd = slave(MISSION, name="mission")
    f, fmd = slave(FILTER, name="filter")
    mv, fv = vrs(mmd), vrs(fmd)
    sc = {"scenario.name": "field", "filter.mode": "tight"}
    init(m, strings=sc, reals={"init.sigma.pos": 0.5}, md=mmd)
    x0 = m.getReal([mv[f"est.{s}"] for s in STATE])
    init(f, strings=sc, reals={f"x0.{s}": x for s, x in zip(STATE, x0)}, md=fmd)
    reals = [v.name for v in fmd.modelVariables if v.causality == "input" and v.type == "Real"]
    bools = [v.name for v in fmd.modelVariables if v.causality == "input" and v.type == "Boolean"]
    emitted = [n for n in reals if n.endswith(".emitted")]
    assert emitted == ["range[1].emitted", "range[2].emitted"]
    assert all(n in mv for n in reals + bools)
    m_out, f_out = [mv[n] for n in reals], [fv[n] for n in reals]
    mb_out, fb_out = [mv[n] for n in bools], [fv[n] for n in bools]
    est = [f"est.{s}" for s in STATE]
    differ = 0
    travel = []
    for k in range(STEPS):
        t = k * H
        m.doStep(t, H)
        vals = m.getReal(m_out)
        e = dict(zip(reals, vals))
        for i in (1, 2):
            if e[f"range[{i}].t"] > t:  # a range received in this step
                travel.append(e[f"range[{i}].t"] - e[f"range[{i}].emitted"])
        if withhold_emission:
            vals = [-1.0 if n in emitted else x for n, x in zip(reals, vals)]
        f.setReal(f_out, vals)
        f.setBoolean(fb_out, m.getBoolean(mb_out))
        f.doStep(t, H)
        a = np.array(m.getReal([mv[n] for n in est]))
        b = np.array(f.getReal([fv[n] for n in est]))
        if withhold_emission:
            differ += int(not np.array_equal(a, b))
        else:
            assert np.array_equal(a, b), f"t = {t + H}: {np.abs(a - b).max()}"
    for x in (m, f):
        x.terminate()
        x.freeInstance()
    return travel, differ


def test_filter_fmu_fuses_time_of_flight_ranges_as_the_mission_does():
    travel, _ = run(withhold_emission=False)
    # about 30 pings per buoy, each in flight a few tens of milliseconds (off the 50 Hz grid)
    assert len(travel) > 40
    assert all(0.0 < d < 0.5 for d in travel), travel
    assert any(abs(d / H - round(d / H)) > 1e-6 for d in travel)


def test_withheld_emission_times_change_the_estimate():
    _, differ = run(withhold_emission=True)
    assert differ > 100
