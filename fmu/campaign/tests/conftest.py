"""Fixtures of the campaign tests: the mission FMU and small campaign files."""
import os
import pathlib
import textwrap

import pytest

REPO = pathlib.Path(__file__).resolve().parents[3]
FMU_DIR = pathlib.Path(os.environ.get("AUVNAV_FMU_DIR", REPO / "target" / "fmu"))
MISSION = FMU_DIR / "AuvNavMission.fmu"
CAMPAIGNS = pathlib.Path(__file__).resolve().parents[1] / "campaigns"

# Short missions and few runs: these tests run in `cargo xtask test` on a loaded machine.
SMALL = """
name = "small"
base = "paper"
duration = 30.0
step = 0.1
seeds = {seeds}
convergence_time = 10.0

[grid]
"buoys.separation" = [40.0, 150.0]
sensors.range.sigma = {sigmas}
"""


@pytest.fixture
def fmu():
    assert MISSION.exists(), f"{MISSION} missing: run `cargo xtask fmu`"
    return MISSION


@pytest.fixture
def write(tmp_path):
    """write(text, name) -> path of a campaign file in tmp_path."""

    def _write(text, name="c.toml"):
        p = tmp_path / name
        p.write_text(textwrap.dedent(text))
        return p

    return _write


def small(seeds=2, sigmas="[0.05]"):
    return SMALL.format(seeds=seeds, sigmas=sigmas)


def comparable(rows):
    """Rows without the columns that legitimately differ between runs (timing, worker), keyed
    by run key, floats as their bit patterns."""
    import struct

    def bits(v):
        if isinstance(v, float):
            return struct.pack("<d", v)
        if isinstance(v, list):
            return tuple(bits(x) for x in v)
        return v

    return {
        r["key"]: {k: bits(v) for k, v in r.items() if k not in ("wall_time", "worker")}
        for r in rows
    }
