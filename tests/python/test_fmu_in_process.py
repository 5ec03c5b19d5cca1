"""fmpy's run of AuvNavMission.fmu equals, to the bit, the same mission run in process by
`auvnav_model::mission::Mission`, whose figures `cargo xtask fmu` writes beside the FMU it
packages (AuvNavMission.in-process.csv). The file names the FMU it was made for (GUID, byte
size, modification time): figures from another build are refused, never compared."""
import os
import re

import numpy as np
import pytest
from fmpy import simulate_fmu

from test_fmu_util import MISSION, STATE, unzipped

REFERENCE = MISSION.with_name("AuvNavMission.in-process.csv")
NAMES = [f"{p}.{s}" for p in ("truth", "est") for s in STATE]


def reference():
    """The in-process figures, after checking they were written for the FMU under test."""
    if not REFERENCE.is_file():
        pytest.fail(f"{REFERENCE} is missing: `cargo xtask fmu` writes it with the FMUs")
    with open(REFERENCE) as f:
        first = f.readline()
        header = f.readline().strip().split(",")
        rows = [[float(x) for x in line.split(",")] for line in f if line.strip()]
    m = re.match(r"# in-process run of (\S+): guid=(\S+) size=(\d+) mtime_ns=(\d+)$", first.strip())
    assert m, first
    _, md = unzipped(MISSION)
    st = os.stat(MISSION)
    made_for = (m.group(1), m.group(2), int(m.group(3)), int(m.group(4)))
    if made_for != (MISSION.name, md.guid, st.st_size, st.st_mtime_ns):
        pytest.fail(f"{REFERENCE} was written for another build ({made_for}, the FMU is "
                    f"{(MISSION.name, md.guid, st.st_size, st.st_mtime_ns)}): run `cargo xtask fmu`")
    assert header == ["time"] + NAMES, header
    return np.array(rows)


def test_fmpy_figures_equal_the_in_process_run():
    ref = reference()
    d, md = unzipped(MISSION)
    r = simulate_fmu(d, model_description=md, stop_time=20.0, output_interval=0.02,
                     output=NAMES)
    assert len(r) == len(ref) == 1001
    assert np.allclose(r["time"], ref[:, 0], atol=1e-12, rtol=0)
    for i, name in enumerate(NAMES, start=1):
        a, b = np.ascontiguousarray(r[name]), np.ascontiguousarray(ref[:, i])
        bad = np.flatnonzero(a.view(np.uint64) != b.view(np.uint64))
        assert bad.size == 0, f"{name} differs first at t = {ref[bad[0], 0]}: fmpy {a[bad[0]]!r}, in process {b[bad[0]]!r}"
    # Something moved: the figures are a mission, not a constant.
    assert np.ptp(ref[:, 1]) > 1.0 and np.ptp(ref[:, 13]) > 1.0
