"""Both FMUs on any master's time grid: start times 0 … 1e6 s, steps 0.001 … 10 s (multiples
of the 0.02 s sensor period or not), irregular steps, masters that compute t = start + n·h and
masters that accumulate t += h, stopTime defined or not, and for the filter both input orders
(samples stamped <= t set before doStep(t), or the end-of-step values). Each run must finish
without an error, lose no sample, and give at every instant it shares with the reference run
(start 0, h = 0.02 s) the same truth, bit for bit, and an estimate within 1 µm."""
import numpy as np
import pytest
from fmpy import simulate_fmu

from test_fmu_util import FILTER, MISSION, STATE, Log, init, slave, vrs, unzipped

DURATION = 30.0
POS = ["x", "y", "z"]
TRUTH = [f"truth.{s}" for s in STATE]
EST = [f"est.{s}" for s in POS]


def grid(kind, h, start, duration=DURATION):
    """Communication points t_0 = start < t_1 < … as the master computes them."""
    if kind == "multiply":  # fmpy's simulate_fmu: start + n·h
        n = int(round(duration / h))
        return [start + k * h for k in range(n + 1)]
    if kind == "accumulate":  # t += h
        ts, t = [start], start
        for _ in range(int(round(duration / h))):
            t += h
            ts.append(t)
        return ts
    if kind == "irregular":
        rng = np.random.default_rng(7)
        ts, t = [start], start
        k = 0
        while t - start < duration:
            k += 1
            if k % 5 == 0:  # back onto the 0.06 s grid now and then: instants shared with 0.02
                t = start + np.ceil((t - start) / 0.06 + 1e-9) * 0.06
            else:
                t += float(rng.choice([0.001, 0.0137, 0.02, 0.05, 0.3, 1.0 / 3.0]))
            ts.append(t)
        return ts
    raise ValueError(kind)


def run_mission(ts, stop=True, log=None):
    """Steps the mission FMU along ts; returns {elapsed instant rounded to 1 µs: (truth, est)}
    and the final (accepted, rejected) counters."""
    s, md = slave(MISSION, name="mission", log=log)
    v = vrs(md)
    init(s, start=ts[0], stop=ts[-1] if stop else None, md=md)
    truth, est = [v[n] for n in TRUTH], [v[n] for n in EST]
    out = {}
    for t, t1 in zip(ts, ts[1:]):
        s.doStep(currentCommunicationPoint=t, communicationStepSize=t1 - t)
        out[round(t1 - ts[0], 6)] = (np.array(s.getReal(truth)), np.array(s.getReal(est)))
    counts = s.getInteger([v["health.accepted"], v["health.rejected"]])
    s.terminate()
    s.freeInstance()
    return out, counts


@pytest.fixture(scope="module")
def reference():
    return run_mission(grid("multiply", 0.02, 0.0))


def compare(run, ref):
    common = [t for t in run if t in ref]
    assert len(common) >= 3, sorted(run)[:5]
    worst = 0.0
    for t in common:
        (tr, e), (tr0, e0) = run[t], ref[t]
        assert np.array_equal(tr, tr0), f"truth at {t} s"
        worst = max(worst, float(np.abs(e - e0).max()))
    return worst, len(common)


@pytest.mark.parametrize("start", [0.0, 10.0, 12.34, 1000.0, 1e6])
@pytest.mark.parametrize("kind", ["multiply", "accumulate"])
@pytest.mark.parametrize("h", [0.001, 0.015, 0.02, 0.03, 0.06, 0.3, 10.0])
def test_mission_on_any_grid(reference, start, kind, h):
    if h == 0.001 and start not in (0.0, 1e6):
        pytest.skip("the 1 ms grid runs at the two extreme start times only (run time)")
    duration = DURATION if h < 10.0 else 30.0
    run, counts = run_mission(grid(kind, h, start, duration), stop=(kind == "multiply"))
    worst, n = compare(run, reference[0])
    print(f"start {start} h {h} {kind}: {n} common instants, estimate differs by {worst:.3g} m")
    assert worst < 1e-6
    assert counts == reference[1], "the same samples fused and rejected"


@pytest.mark.parametrize("start", [0.0, 12.34, 1e6])
def test_mission_on_an_irregular_grid(reference, start):
    run, counts = run_mission(grid("irregular", None, start), stop=False)
    worst, n = compare(run, reference[0])
    assert worst < 1e-6, (n, worst)


@pytest.mark.parametrize("start,interval", [(0.0, 0.03), (10.0, 0.02), (0.0, 0.015), (0.0, 0.3),
                                            (12.34, 0.06)])
def test_simulate_fmu_at_ordinary_intervals(start, interval):
    d, md = unzipped(MISSION)
    r = simulate_fmu(d, model_description=md, start_time=start, stop_time=start + 20.0,
                     output_interval=interval, output=["est.x", "truth.x", "health.rejected"])
    assert len(r) > 10 and abs(r["time"][-1] - (start + 20.0)) < 1e-6
    assert np.all(np.abs(r["est.x"] - r["truth.x"]) < 5.0)


def step(s, t, h, log):
    try:
        s.doStep(currentCommunicationPoint=t, communicationStepSize=h)
    except Exception as e:
        raise AssertionError(f"doStep({t}, {h}): {e}: {log.errors()}") from e


def mission_samples(start, h=0.02, duration=DURATION):
    """The mission's channel outputs after each step of h from `start`: one row per step."""
    m, mmd = slave(MISSION, name="mission")
    _, fmd = unzipped(FILTER)
    mv = vrs(mmd)
    reals = [v.name for v in fmd.modelVariables if v.causality == "input" and v.type == "Real"]
    bools = [v.name for v in fmd.modelVariables if v.causality == "input" and v.type == "Boolean"]
    init(m, start=start, md=mmd)
    x0 = m.getReal([mv[f"est.{s}"] for s in STATE])
    rows = []
    ts = grid("multiply", h, start, duration)
    for t, t1 in zip(ts, ts[1:]):
        m.doStep(t, t1 - t)
        rows.append((t1, m.getReal([mv[n] for n in reals]), m.getBoolean([mv[n] for n in bools])))
    counts = m.getInteger([mv["health.accepted"], mv["health.rejected"]])
    est = np.array(m.getReal([mv[n] for n in EST]))
    m.terminate()
    m.freeInstance()
    return x0, reals, bools, rows, counts, est


@pytest.mark.parametrize("start", [0.0, 10.0, 1e6])
@pytest.mark.parametrize("order", ["stamped-before-t", "end-of-step"])
@pytest.mark.parametrize("clock", ["multiply", "accumulate"])
@pytest.mark.parametrize("sub", [1, 2])
def test_filter_loses_no_sample_in_either_order(start, order, clock, sub):
    """The filter FMU fed the mission's samples at the mission's 0.02 s grid (sub = 1) or with
    two filter steps per sample period (sub = 2, every other step brings nothing new)."""
    x0, reals, bools, rows, counts, est_m = mission_samples(start)
    log = Log()
    f, fmd = slave(FILTER, name="filter", log=log)
    fv = vrs(fmd)
    init(f, start=start, reals={f"x0.{s}": x for s, x in zip(STATE, x0)}, md=fmd)
    fr, fb = [fv[n] for n in reals], [fv[n] for n in bools]
    h = 0.02 / sub
    ts = grid(clock, h, start, DURATION)
    # sample row k (stamped <= start + (k+1)·0.02) becomes visible at the step ending there
    # (end-of-step) or at the communication point at or after it (stamped-before-t)
    for i, (t, t1) in enumerate(zip(ts, ts[1:])):
        due = (i + 1) // sub - 1 if order == "end-of-step" else i // sub - 1
        if (i + (1 if order == "end-of-step" else 0)) % sub == 0 and 0 <= due < len(rows):
            _, r, b = rows[due]
            f.setReal(fr, r)
            f.setBoolean(fb, b)
        step(f, t, t1 - t, log)
    if order == "stamped-before-t":
        # the last row arrives at the last communication point: one more step takes it
        _, r, b = rows[-1]
        f.setReal(fr, r)
        f.setBoolean(fb, b)
        step(f, ts[-1], h, log)
    counts_f = f.getInteger([fv["health.accepted"], fv["health.rejected"]])
    assert counts_f == counts, (counts_f, counts, log.errors())
    est_f = np.array(f.getReal([fv[n] for n in EST]))
    f.terminate()
    f.freeInstance()
    if order == "end-of-step":
        # the same samples in the same order, read at the same instant
        assert np.abs(est_f - est_m).max() < 1e-6
    else:
        # one step later: the estimate moved on by one prediction
        assert np.abs(est_f - est_m).max() < 0.1
