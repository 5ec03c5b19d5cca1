"""The Rust importer (tests/tests/fmu_importer.rs, run by `cargo test` before pytest) and fmpy
see the same figures from AuvNavMission.fmu, to the bit."""
import os
import shutil
import subprocess

import numpy as np
import pytest
from fmpy import simulate_fmu

from test_fmu_util import MISSION, REPO, unzipped

CSV = REPO / "target" / "fmu-importer" / "AuvNavMission.csv"


def test_rust_importer_figures_equal_fmpy():
    # Run the Rust importer against the FMU packaged now (release profile, as `cargo xtask
    # test` builds, so nothing is recompiled in CI).
    cargo = os.environ.get("CARGO") or shutil.which("cargo")
    if cargo:
        subprocess.run([cargo, "test", "--release", "-q", "-p", "auvnav-tests", "--test",
                        "fmu_importer"], cwd=REPO, check=True, timeout=600,
                       env={**os.environ, "AUVNAV_FMU_DIR": str(MISSION.parent)})
    if not CSV.is_file() or CSV.stat().st_mtime < MISSION.stat().st_mtime:
        pytest.fail(f"{CSV} missing or older than the FMU: the Rust importer did not run")
    rust = np.genfromtxt(CSV, delimiter=",", names=True)
    names = [n for n in rust.dtype.names if n != "time"]
    d, md = unzipped(MISSION)
    r = simulate_fmu(d, model_description=md, stop_time=20.0, output_interval=0.02,
                     output=["truth.x", "truth.y", "truth.psi", "est.x", "est.y", "est.sigma.x"])
    assert len(r) == len(rust)
    assert np.allclose(r["time"], rust["time"], atol=1e-12, rtol=0)
    for a, b in zip(names, ["truth.x", "truth.y", "truth.psi", "est.x", "est.y", "est.sigma.x"]):
        assert np.array_equal(r[b], rust[a]), b
