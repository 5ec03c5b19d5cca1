"""Both FMUs under fmusim, the FMI Reference-FMUs' simulator: an importer that shares no code
with fmpy, with its own time grid (start + n * interval) and its own input-file handling.

`cargo xtask test` builds fmusim and passes its path in $AUVNAV_FMUSIM when its source is
available; without it these tests are skipped, and xtask has said why.
"""
import csv
import math
import os
import subprocess
import zipfile
import xml.etree.ElementTree as ET

import pytest

from test_fmu_util import FILTER, MISSION

FMUSIM = os.environ.get("AUVNAV_FMUSIM")
pytestmark = pytest.mark.skipif(
    not FMUSIM, reason="fmusim not built (cargo xtask test builds it when its source is present)"
)

STOP = 60.0
CONVERGED_AFTER = 20.0
# Horizontal error bound after convergence. The paper scenario's position sigma after 20 s is
# about 1 cm; 0.1 m is ten times that, and a filter fed late, lost or misordered samples
# leaves it at once (the initial guess alone is 0.2-0.5 m off).
MAX_HORIZONTAL_ERROR = 0.1


def fmusim(fmu, out, *args):
    cmd = [FMUSIM, "--interface-type", "cs", "--output-file", str(out), *map(str, args), str(fmu)]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, f"{' '.join(cmd)} failed ({done.returncode}):\n{done.stdout}{done.stderr}"
    with open(out, newline="") as fh:
        return list(csv.DictReader(fh))


def inputs_of(fmu):
    md = ET.fromstring(zipfile.ZipFile(fmu).read("modelDescription.xml"))
    return [v.get("name") for v in md.iter("ScalarVariable") if v.get("causality") == "input"]


def horizontal_errors(truth_rows, est_rows, after):
    assert len(truth_rows) == len(est_rows)
    errs = []
    for a, b in zip(truth_rows, est_rows):
        assert float(a["time"]) == pytest.approx(float(b["time"]), abs=1e-9)
        if float(a["time"]) >= after:
            errs.append(
                math.hypot(
                    float(a["truth.x"]) - float(b["est.x"]), float(a["truth.y"]) - float(b["est.y"])
                )
            )
    assert errs, "no rows after convergence"
    return errs


def run_mission(tmp_path, name, start=0.0, interval=None):
    args = ["--start-time", start, "--stop-time", start + STOP]
    if interval is not None:
        args += ["--output-interval", interval]
    rows = fmusim(MISSION, tmp_path / f"{name}.csv", *args)
    assert float(rows[0]["time"]) == pytest.approx(start)
    assert float(rows[-1]["time"]) == pytest.approx(start + STOP)
    for r in rows:
        assert all(math.isfinite(float(v)) for k, v in r.items() if k != "time"), r["time"]
    return rows


@pytest.mark.parametrize(
    "name,start,interval",
    [("default", 0.0, None), ("interval_0_03", 0.0, 0.03), ("start_10", 10.0, None)],
)
def test_mission_runs_on_fmusims_grids_and_navigates(tmp_path, name, start, interval):
    rows = run_mission(tmp_path, name, start, interval)
    errs = horizontal_errors(rows, rows, start + CONVERGED_AFTER)
    assert max(errs) < MAX_HORIZONTAL_ERROR, f"max horizontal error {max(errs):.4f} m"
    assert int(rows[-1]["health.accepted"]) > 0


def test_mission_truth_is_the_same_on_every_grid(tmp_path):
    """The truth does not depend on the master's grid: at the instants the 0.02 s default grid
    and the 0.03 s grid share (every 0.06 s), every truth column agrees."""
    fine = {round(float(r["time"]), 6): r for r in run_mission(tmp_path, "fine")}
    coarse = run_mission(tmp_path, "coarse", interval=0.03)
    common = [r for r in coarse if round(float(r["time"]), 6) in fine]
    assert len(common) > STOP / 0.06 - 2
    for r in common:
        other = fine[round(float(r["time"]), 6)]
        for k in r:
            if k.startswith("truth."):
                assert float(r[k]) == pytest.approx(float(other[k]), rel=1e-12, abs=1e-12), (k, r["time"])


@pytest.mark.parametrize("name,start,interval", [("default", 0.0, None), ("start_10", 10.0, None)])
def test_filter_fed_by_fmusim_from_the_mission_loses_no_sample(tmp_path, name, start, interval):
    """The mission's sensor outputs, written by fmusim, become the filter FMU's input file.
    fmusim sets the row at t before doStep(t, h), so every sample stamped in a row before the
    stop time reaches the filter: accepted + rejected equals their count exactly."""
    mission = run_mission(tmp_path, f"mission_{name}", start, interval)
    names = inputs_of(FILTER)
    missing = [n for n in names if n not in mission[0]]
    assert not missing, f"filter inputs the mission does not output: {missing}"
    infile = tmp_path / f"inputs_{name}.csv"
    with open(infile, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["time", *names])
        for r in mission:
            w.writerow([r["time"], *(r[n] for n in names)])

    args = ["--start-time", start, "--stop-time", start + STOP, "--input-file", infile]
    est = fmusim(FILTER, tmp_path / f"filter_{name}.csv", *args)

    stamps = [n for n in names if n.endswith(".t")]
    samples = {
        (k, float(r[k]))
        for r in mission
        if float(r["time"]) < start + STOP - 1e-9
        for k in stamps
        if float(r[k]) >= 0
    }
    seen = int(est[-1]["health.accepted"]) + int(est[-1]["health.rejected"])
    assert seen == len(samples), f"filter saw {seen} samples of {len(samples)}"
    errs = horizontal_errors(mission, est, start + CONVERGED_AFTER)
    assert max(errs) < MAX_HORIZONTAL_ERROR, f"max horizontal error {max(errs):.4f} m"
