"""Units of the campaign package: scenario overrides, metrics on known data, flat memory of a
reused instance."""
import numpy as np
import pytest
import tomllib

from auvnav_campaign import metrics, spec, worker
from auvnav_campaign.spec import effective

BASE = {
    "name": "b",
    "current": {"surface": [0.3, 0.4, 0.0]},
    "buoys": [
        {"position": [-10.0, 40.0, 0.0], "fix_sigma": 0.02},
        {"position": [90.0, 40.0, 0.0], "fix_sigma": 0.02},
    ],
    "sensors": {"range": {"sigma": 0.01}},
}


def test_separation_keeps_midpoint_and_direction():
    eff, over = effective(BASE, {"buoys.separation": 20.0})
    assert over["buoys"][0]["position"] == [30.0, 40.0, 0.0]
    assert over["buoys"][1]["position"] == [50.0, 40.0, 0.0]
    assert over["buoys"][0]["fix_sigma"] == 0.02, "arrays are sent whole"
    assert BASE["buoys"][0]["position"] == [-10.0, 40.0, 0.0], "base untouched"


def test_plain_indexed_every_element_and_current_keys():
    _, over = effective(BASE, {"sensors.range.sigma": 0.5, "vehicle.mass": 120.0})
    assert over == {"sensors": {"range": {"sigma": 0.5}}, "vehicle": {"mass": 120.0}}
    _, over = effective(BASE, {"buoys[1].fix_sigma": 1.5})
    assert [b["fix_sigma"] for b in over["buoys"]] == [0.02, 1.5]
    _, over = effective(BASE, {"buoys.fix_sigma": 2.0})
    assert [b["fix_sigma"] for b in over["buoys"]] == [2.0, 2.0]
    _, over = effective(BASE, {"current.surface_speed": 1.0, "current.at_vehicle_speed": 0.5})
    assert over["current"]["surface"] == pytest.approx([0.6, 0.8, 0.0])
    assert over["current"]["at_vehicle"] == pytest.approx([0.3, 0.4, 0.0])
    # what goes to the FMU is TOML that reads back to the same table
    import tomli_w

    assert tomllib.loads(tomli_w.dumps(over)) == over


def test_metrics_on_known_errors():
    n = 100
    t = (np.arange(n) + 1) * 0.1
    z = np.zeros(n)
    s = {"truth_x": z, "truth_y": z, "truth_z": z,
         "est_x": np.full(n, 3.0), "est_y": np.full(n, 4.0), "est_z": np.full(n, 1.0),
         "sigma_x": np.full(n, 3.0), "sigma_y": np.full(n, 4.0), "sigma_z": np.full(n, 1.0)}
    s["est_x"][:50] = 30.0  # large error before convergence
    no_range = (np.zeros(n), np.full(n, -1.0), z, z, z)
    m = metrics.compute(t, s, [no_range, no_range], 0.1, [0.0, 0.0], (7, 2), 5.05, 10.0)
    assert m["rmse_h_conv"] == pytest.approx(5.0)
    assert m["rmse_3d_conv"] == pytest.approx(np.sqrt(26.0))
    assert m["max_err_h"] == pytest.approx(np.hypot(30.0, 4.0))
    assert m["nees_pos"] == pytest.approx(3.0)
    assert np.isnan(m["nis_range"])
    assert (m["accepted"], m["rejected"], m["diverged"]) == (7, 2, False)
    assert m["err_h_quantiles"][0] == pytest.approx(5.0)
    m = metrics.compute(t, s, [no_range, no_range], 0.1, [0.0, 0.0], (7, 2), 5.05, 4.9)
    assert m["diverged"], "error above the limit"
    s["est_y"][-1] = np.nan
    m = metrics.compute(t, s, [no_range, no_range], 0.1, [0.0, 0.0], (7, 2), 5.05, 10.0)
    assert m["diverged"], "non-finite output"


def test_range_nis_of_a_consistent_measurement_is_one_on_average():
    rng = np.random.default_rng(3)
    n, h = 20000, 0.1
    t = (np.arange(n) + 1) * h
    truth = np.stack([np.linspace(0, 100, n), np.zeros(n), np.full(n, 15.0)])
    s = {"truth_x": truth[0], "truth_y": truth[1], "truth_z": truth[2]}
    # a range every 10 steps (each whole second) to a buoy at (50, 40, 0)
    b = np.array([50.0, 40.0, 0.0])
    ts = np.floor(t + 1e-9)
    r = np.linalg.norm(truth.T - b, axis=1) + rng.normal(0, 0.1, n)
    bx, by, bz = (np.full(n, c) for c in b)
    obs = (r, ts, bx, by, bz)
    # an exact prior (the truth, tiny sigma): the NIS is the range noise over its sigma, squared
    s["est_x"], s["est_y"], s["est_z"] = truth[0], truth[1], truth[2]
    s["sigma_x"] = s["sigma_y"] = s["sigma_z"] = np.full(n, 1e-12)
    m = metrics.compute(t, s, [obs, obs], 0.1, [0.0, 0.0], (0, 0), 0.0, 10.0)
    assert m["nis_range"] == pytest.approx(1.0, abs=0.15)


def test_reused_instance_memory_is_flat(fmu):
    """One FMU2Slave reset between missions: no growth over hundreds of (short) runs."""
    m = worker.Mission(fmu)
    task = {"duration": 1.0, "step": 0.1, "base": ("paper", None), "override": "",
            "seed": 1, "parameters": {}}
    first = m.run(task)[1]["est_x"]
    for seed in range(50):
        m.run(dict(task, seed=seed))
    before = worker.rss_mb()
    for seed in range(300):
        m.run(dict(task, seed=seed))
    grown = worker.rss_mb() - before
    assert np.array_equal(m.run(task)[1]["est_x"], first), "reset gives the same mission"
    print(f"RSS growth over 300 reused runs: {grown:.2f} MB")
    assert grown < 4.0, f"RSS grew {grown:.1f} MB over 300 runs"


def test_run_key_ignores_axis_order():
    assert spec.run_key({"a": 1.0, "b": 2.0}, 3) == spec.run_key({"b": 2.0, "a": 1.0}, 3)
    assert spec.run_key({"a": 1.0}, 3) != spec.run_key({"a": 1.0}, 4)


def test_worker_side_needs_no_driver_dependencies():
    """What a remote worker imports (the task function) works without pyarrow, tomli-w,
    matplotlib and tqdm: README says a worker needs only distributed, fmpy and numpy."""
    import subprocess
    import sys

    code = (
        "import sys\n"
        "for m in ('pyarrow', 'tomli_w', 'matplotlib', 'tqdm'): sys.modules[m] = None\n"
        "import auvnav_campaign.worker as w\n"
        "assert callable(w.run_task)\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)
