"""Both FMUs are valid FMI 2.0 for fmpy's validator and fmu-manipulation-toolbox's checker."""
import subprocess
import sys
import pathlib
import zipfile

import pytest
from fmpy.validation import validate_fmu
from fmpy import read_model_description

from test_fmu_util import MISSION, FILTER

FMUS = [MISSION, FILTER]


@pytest.mark.parametrize("fmu", FMUS, ids=lambda p: p.stem)
def test_fmpy_validate_fmu_finds_no_problem(fmu):
    assert validate_fmu(str(fmu)) == []


@pytest.mark.parametrize("fmu", FMUS, ids=lambda p: p.stem)
def test_fmutool_check_exits_zero(fmu):
    exe = pathlib.Path(sys.executable).parent / "fmutool"
    r = subprocess.run([str(exe), "-input", str(fmu), "-check"], capture_output=True, text=True,
                       timeout=120)
    out = r.stdout + r.stderr
    assert r.returncode == 0, out
    assert "compliant with FMI-2.0" in out, out
    assert "No semantic error" in out, out


@pytest.mark.parametrize("fmu", FMUS, ids=lambda p: p.stem)
def test_archive_layout(fmu):
    md = read_model_description(str(fmu))
    names = zipfile.ZipFile(fmu).namelist()
    ident = md.coSimulation.modelIdentifier
    assert ident == fmu.stem
    assert f"binaries/linux64/{ident}.so" in names
    assert "documentation/index.html" in names
    assert "resources/paper.toml" in names and "resources/field.toml" in names
    caps = md.coSimulation
    assert caps.canHandleVariableCommunicationStepSize
    assert caps.canGetAndSetFMUstate and caps.canSerializeFMUstate
    assert float(md.defaultExperiment.stopTime) == 300.0
    units = {u.name: [d.name for d in u.displayUnits] for u in md.unitDefinitions}
    assert units["rad"] == ["deg"] and units["m/s"] == ["kn"]
