"""The script `cargo xtask demo` runs the mission FMU with (xtask/scripts/fmu_mission.py): it
must keep working when the FMU's variables change, or the demo's last step fails."""
import json
import math
import subprocess
import sys

from test_fmu_util import MISSION, REPO


def test_demo_fmu_script_runs_the_mission_and_reports_its_rmse():
    script = REPO / "xtask" / "scripts" / "fmu_mission.py"
    done = subprocess.run(
        [sys.executable, str(script), str(MISSION), "paper", "1", "30"],
        capture_output=True, text=True, timeout=300,
    )
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    assert math.isclose(report["stop_time"], 30.0, abs_tol=1e-9)
    assert report["samples"] == 1500
    assert len(report["rmse"]) == 3
    assert all(math.isfinite(v) and 0.0 < v < 0.5 for v in report["rmse"]), report["rmse"]
