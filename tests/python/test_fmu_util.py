"""Shared helpers of the FMU tests (no tests here).

The FMUs are read from $AUVNAV_FMU_DIR (set by `cargo xtask test`), default <repo>/target/fmu.
"""
import atexit
import ctypes
import os
import pathlib
import shutil

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE
from fmpy.fmi2 import fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE
from fmpy.fmi1 import calloc, free

REPO = pathlib.Path(__file__).resolve().parents[2]
FMU_DIR = pathlib.Path(os.environ.get("AUVNAV_FMU_DIR", REPO / "target" / "fmu"))
MISSION = FMU_DIR / "AuvNavMission.fmu"
FILTER = FMU_DIR / "AuvNavFilter.fmu"

STATE = ["x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r"]

_extracted = {}


def unzipped(fmu):
    """One extraction per FMU per session (simulate_fmu then skips unzipping)."""
    fmu = str(fmu)
    if fmu not in _extracted:
        d = extract(fmu)
        # removed when the test process ends (every pytest run left two in the temp folder)
        atexit.register(shutil.rmtree, d, True)
        _extracted[fmu] = (d, read_model_description(fmu))
    return _extracted[fmu]


def vrs(md):
    return {v.name: v.valueReference for v in md.modelVariables}


class Log:
    """Callbacks whose logger records (status, category, message); fmpy's logger proxy does
    the printf formatting, so what we record is what a C importer would print."""

    def __init__(self):
        self.lines = []
        self.callbacks = fmi2CallbackFunctions()
        self._logger = fmi2CallbackLoggerTYPE(self._log)
        self.callbacks.logger = self._logger
        self.callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self.callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        self.callbacks.componentEnvironment = None
        from fmpy.logging import addLoggerProxy

        addLoggerProxy(ctypes.byref(self.callbacks))

    def _log(self, env, name, status, category, message):
        self.lines.append((status, category.decode(), message.decode()))

    def errors(self):
        return [m for s, c, m in self.lines if s == 3]


def slave(fmu, name="inst", log=None, logging_on=False):
    """An instantiated FMU2Slave (not initialised)."""
    d, md = unzipped(fmu)
    s = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier,
                  instanceName=name)
    s.instantiate(callbacks=log.callbacks if log else None, loggingOn=logging_on)
    return s, md


def init(s, start=0.0, stop=None, reals=None, ints=None, bools=None, strings=None, md=None):
    s.setupExperiment(startTime=start, stopTime=stop)
    s.enterInitializationMode()
    v = vrs(md)
    for kind, vals in (("Real", reals), ("Integer", ints), ("Boolean", bools), ("String", strings)):
        if vals:
            getattr(s, "set" + kind)([v[k] for k in vals], list(vals.values()))
    s.exitInitializationMode()


def run_steps(s, md, t0, n, h, names):
    """n steps of h from t0 (t = t0 + k·h), returning the named Reals after each step."""
    v = vrs(md)
    refs = [v[k] for k in names]
    out = np.empty((n, len(refs)))
    for k in range(n):
        s.doStep(currentCommunicationPoint=t0 + k * h, communicationStepSize=h)
        out[k] = s.getReal(refs)
    return out


def mission_outputs(md):
    return [v.name for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
