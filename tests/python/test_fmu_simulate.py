"""fmpy.simulate_fmu on both FMUs: default experiment, output_interval, start values with
units, an input signal with steps, and a step size that does not divide the stop time."""
import numpy as np
import pytest
from fmpy import simulate_fmu

from test_fmu_util import MISSION, FILTER, STATE, unzipped


def sim(fmu, **kw):
    d, md = unzipped(fmu)
    return simulate_fmu(d, model_description=md, **kw)


def test_mission_default_experiment():
    r = sim(MISSION, output=["truth.x", "truth.y", "est.x", "est.y", "est.sigma.x",
                             "health.accepted"])
    # DefaultExperiment: 0..300 s; fmpy doubles stepSize 0.02 until <= 1000 intervals: 0.32 s.
    assert r["time"][0] == 0.0
    assert r["time"][-1] == pytest.approx(300.0, abs=1e-9)
    assert np.all(np.isfinite(r["est.x"])) and np.all(np.isfinite(r["truth.x"]))
    assert r["health.accepted"][-1] > 0, "the navigator fused measurements"
    moved = np.hypot(r["truth.x"][-1] - r["truth.x"][0], r["truth.y"][-1] - r["truth.y"][0])
    assert moved > 10.0, "the vehicle flies its mission"
    err = np.hypot(r["est.x"] - r["truth.x"], r["est.y"] - r["truth.y"])
    assert err[-1] < 10.0, "the estimate follows the truth"


def test_filter_default_experiment_with_no_samples_only_predicts():
    r = sim(FILTER, output=["est.x", "health.accepted", "health.rejected"])
    assert r["time"][-1] == pytest.approx(300.0, abs=1e-9)
    assert np.all(r["health.accepted"] == 0) and np.all(r["health.rejected"] == 0), \
        "inputs never stamped: nothing fused, held start values never taken for samples"
    assert np.all(np.isfinite(r["est.x"]))


@pytest.mark.parametrize("fmu", [MISSION, FILTER], ids=lambda p: p.stem)
def test_output_interval(fmu):
    r = sim(fmu, stop_time=2.0, output_interval=0.1, output=["est.x"])
    assert np.allclose(r["time"], np.arange(21) * 0.1, atol=1e-12, rtol=0)


def test_start_values_with_display_units():
    # 2 kn given in display units arrives as 2·1852/3600 m/s; 5 deg as 5·π/180 rad.
    r = sim(MISSION, stop_time=1.0, output_interval=0.5,
            start_values={"current.n": (2.0, "kn"), "current.enable": True,
                          "init.sigma.att": (5.0, "deg")},
            output=["current.n", "init.sigma.att"])
    assert r["current.n"][-1] == pytest.approx(2.0 * 1852.0 / 3600.0, rel=1e-12)
    assert r["init.sigma.att"][-1] == pytest.approx(np.deg2rad(5.0), rel=1e-12)


def test_start_values_change_the_run():
    a = sim(MISSION, stop_time=5.0, output=["est.psi"], start_values={"init.sigma.att": 0.0})
    b = sim(MISSION, stop_time=5.0, output=["est.psi"],
            start_values={"init.sigma.att": (10.0, "deg")})
    assert a["est.psi"][0] != b["est.psi"][0], "x0-hat takes the attitude noise"


def test_filter_start_values_set_initial_guess():
    r = sim(FILTER, stop_time=1.0, output=["est.x", "est.y"],
            start_values={"x0.x": 12.5, "x0.y": -3.0})
    assert r["est.x"][0] == 12.5 and r["est.y"][0] == -3.0


def test_input_signal_with_steps():
    """Thruster override switched on at 5 s with all codes 0: the vehicle coasts."""
    dt = np.dtype([("time", np.float64), ("thruster.override", np.bool_)])
    inp = np.array([(0.0, False), (5.0, False), (5.0, True), (20.0, True)], dtype=dt)
    base = sim(MISSION, stop_time=20.0, output_interval=0.1, output=["truth.u"])
    coast = sim(MISSION, stop_time=20.0, output_interval=0.1, input=inp, output=["truth.u"])
    before = base["time"] <= 5.0 + 1e-9
    assert np.array_equal(base["truth.u"][before], coast["truth.u"][before]), \
        "identical until the step"
    assert abs(coast["truth.u"][-1]) < abs(base["truth.u"][-1]), "coasting slows the vehicle"


def test_input_csv_file_with_steps(tmp_path):
    from fmpy.util import read_csv
    csv = tmp_path / "input.csv"
    csv.write_text('"time","target.enable","target.x","target.y","target.z"\n'
                   "0,0,0,0,0\n2,0,0,0,0\n2,1,-50,40,5\n10,1,-50,40,5\n")
    inp = read_csv(str(csv))
    base = sim(MISSION, stop_time=10.0, output_interval=0.1, output=["truth.psi"])
    moved = sim(MISSION, stop_time=10.0, output_interval=0.1, input=inp, output=["truth.psi"])
    before = base["time"] <= 2.0 + 1e-9
    assert np.array_equal(base["truth.psi"][before], moved["truth.psi"][before])
    assert not np.array_equal(base["truth.psi"], moved["truth.psi"]), "the new target steers"


@pytest.mark.parametrize("fmu", [MISSION, FILTER], ids=lambda p: p.stem)
def test_step_size_not_dividing_stop_time(fmu):
    r = sim(fmu, stop_time=1.05, output_interval=0.1, output=["est.x"])
    assert r["time"][-1] == pytest.approx(1.05, abs=1e-12), "last step shortened, not skipped"
    assert np.all(np.diff(r["time"]) > 0)


def test_tunable_parameter_changes_between_steps():
    """nav.use_ranges switched off at 5 s: no slant range fused afterwards."""
    from test_fmu_util import slave, init, vrs
    runs = []
    for switch in (False, True):
        s, md = slave(MISSION)
        v = vrs(md)
        init(s, md=md)
        for k in range(500):
            if switch and k == 250:
                s.setBoolean([v["nav.use_ranges"]], [False])
            s.doStep(k * 0.02, 0.02)
        runs.append(s.getInteger([v["health.accepted"]])[0])
        s.freeInstance()
    assert runs[1] < runs[0], runs


def test_filter_fuses_a_held_value_once():
    from test_fmu_util import slave, init, vrs
    s, md = slave(FILTER)
    v = vrs(md)
    init(s, md=md)
    acc = lambda: s.getInteger([v["health.accepted"]])[0]
    s.setReal([v["depth.z"], v["depth.t"]], [0.0, 0.01])
    s.doStep(0.0, 0.02)
    once = acc()
    assert once == 1
    s.doStep(0.02, 0.02)  # depth.t unchanged: the held sample is not fused again
    assert acc() == once
    s.setReal([v["depth.t"]], [0.05])  # a new sample inside the next step
    s.doStep(0.04, 0.02)
    assert acc() == once + 1
    s.freeInstance()


def test_scenario_from_resources_equals_builtin_and_field_runs():
    """`paper.toml` is read from the FMU's resources/ (fmuResourceLocation) and equals the
    built-in `paper`; the field scenario initialises and runs."""
    a = sim(MISSION, stop_time=3.0, output=["truth.x", "est.x", "range[1].r"])
    b = sim(MISSION, stop_time=3.0, output=["truth.x", "est.x", "range[1].r"],
            start_values={"scenario.name": "paper.toml"})
    for n in ["truth.x", "est.x", "range[1].r"]:
        assert np.array_equal(a[n], b[n]), n
    f = sim(MISSION, stop_time=3.0, output=["truth.x", "est.x"],
            start_values={"scenario.name": "field"})
    assert np.all(np.isfinite(f["est.x"]))
