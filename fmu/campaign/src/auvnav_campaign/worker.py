"""What runs on a Dask worker: one mission per task, on one FMU instance kept by the worker.

The FMU arrives on the worker as a file uploaded through the cluster (`Client.upload_file`),
named after its content hash; the worker extracts it once, instantiates one `FMU2Slave`, keeps
it as an attribute of the worker and calls `fmi2Reset` before every later mission.
"""
import ctypes
import hashlib
import os
import pathlib
import shutil
import tempfile
import time
import weakref

import numpy as np

from . import fmuvars, metrics

# logical outputs sampled at every communication point
SERIES = [
    "truth_x", "truth_y", "truth_z", "est_x", "est_y", "est_z", "sigma_x", "sigma_y", "sigma_z",
    "cov_xy", "cov_xz", "cov_yz", "nis_sum",
]


class MissionError(RuntimeError):
    """The FMU refused a mission; the message carries the FMU's own log lines."""


class Mission:
    """One instantiated FMU, reused for many missions."""

    def __init__(self, fmu_path, name="campaign"):
        from fmpy import extract, read_model_description
        from fmpy.fmi2 import FMU2Slave

        self.fmu_path = str(fmu_path)
        self.md = read_model_description(self.fmu_path)
        self.dir = extract(self.fmu_path)
        # The extracted copy goes when the Mission does (or at interpreter exit): every
        # campaign left one folder of ~3 MB per worker in the temp directory.
        self._remove_dir = weakref.finalize(self, shutil.rmtree, self.dir, True)
        self.vars = fmuvars.resolve(self.md)
        self.log = []
        self.slave = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=self.dir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self.slave.instantiate(callbacks=self._callbacks(), loggingOn=False)
        self.used = False
        self.base_files = {}
        self.params = {v.name: v for v in self.md.modelVariables if v.causality == "parameter"}
        self.series_names = SERIES
        self._vr = (ctypes.c_uint * len(SERIES))(*[self.vars[n][0] for n in SERIES])
        self._buf = (ctypes.c_double * len(SERIES))()
        ints = ("accepted", "rejected", "nis_count")
        self._ivr = (ctypes.c_uint * len(ints))(*[self.vars[n][0] for n in ints])
        self._ibuf = (ctypes.c_int * len(ints))()
        self._bvr = (ctypes.c_uint * 1)(self.vars["diverging"][0])
        self._bbuf = (ctypes.c_int * 1)()

    def _callbacks(self):
        from fmpy.fmi1 import calloc, free
        from fmpy.fmi2 import (
            fmi2CallbackAllocateMemoryTYPE,
            fmi2CallbackFreeMemoryTYPE,
            fmi2CallbackFunctions,
            fmi2CallbackLoggerTYPE,
        )
        from fmpy.logging import addLoggerProxy

        cb = fmi2CallbackFunctions()
        self._logger = fmi2CallbackLoggerTYPE(self._on_log)
        cb.logger = self._logger
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        cb.componentEnvironment = None
        addLoggerProxy(ctypes.byref(cb))
        self._cb = cb
        return cb

    def _on_log(self, env, name, status, category, message):
        if status >= 2:  # warning and worse
            self.log.append(message.decode(errors="replace"))
            del self.log[:-20]

    def _base(self, base):
        """The `scenario` parameter for a base given as (name, text): a resource name as is,
        a file's text written once to a worker-local file named after its hash."""
        name, text = base
        if text is None:
            return name
        key = hashlib.sha256(text.encode()).hexdigest()[:16]
        if key not in self.base_files:
            path = pathlib.Path(tempfile.gettempdir()) / f"auvnav-base-{key}.toml"
            if not path.exists():
                tmp = path.with_suffix(f".{os.getpid()}.tmp")
                tmp.write_text(text)
                os.replace(tmp, path)
            self.base_files[key] = str(path)
        return self.base_files[key]

    def start(self, task):
        """Resets (after the first mission), sets the parameters and initialises."""
        s = self.slave
        if self.used:
            s.reset()
        self.used = True
        self.log.clear()
        s.setupExperiment(startTime=0.0, stopTime=task["duration"])
        vr = self.vars
        s.setString([vr["scenario"][0]], [self._base(task["base"])])
        s.setString([vr["scenario_set"][0]], [task["override"]])
        s.setInteger([vr["seed"][0]], [int(task["seed"])])
        for name, value in task.get("parameters", {}).items():
            v = self.params[name]
            setter = {"Real": s.setReal, "Integer": s.setInteger, "Boolean": s.setBoolean,
                      "String": s.setString}[v.type]
            setter([v.valueReference], [value])
        s.enterInitializationMode()
        s.exitInitializationMode()

    def check(self, task):
        """Initialises with the task's settings and stops: raises MissionError with the FMU's
        message if it refuses them."""
        try:
            self.start(task)
            self.slave.terminate()
        except Exception as e:  # fmpy raises FMICallException on fmi2Error
            raise MissionError("; ".join(self.log) or str(e)) from None

    def run(self, task):
        """One mission; returns (times, series dict, (accepted, rejected, range updates)).

        The series carry, besides the outputs in SERIES, `diverging`: the FMU's divergence
        verdict at each communication point (1.0 or 0.0)."""
        try:
            self.start(task)
            h = task["step"]
            n = int(round(task["duration"] / h))
            out = np.empty((n, len(self.series_names)))
            flagged = np.empty(n)
            s = self.slave
            comp, get, get_bool = s.component, s.fmi2GetReal, s.fmi2GetBoolean
            vr, buf, m = self._vr, self._buf, len(self.series_names)
            bvr, bbuf = self._bvr, self._bbuf
            for k in range(n):
                s.doStep(k * h, h)
                get(comp, vr, m, buf)
                out[k] = buf
                get_bool(comp, bvr, 1, bbuf)
                flagged[k] = 1.0 if bbuf[0] else 0.0
            s.fmi2GetInteger(comp, self._ivr, len(self._ibuf), self._ibuf)
            counts = tuple(int(c) for c in self._ibuf)
            s.terminate()
        except Exception as e:
            raise MissionError("; ".join(self.log) or str(e)) from None
        t = (np.arange(n) + 1) * h
        series = {name: out[:, i] for i, name in enumerate(self.series_names)}
        series["diverging"] = flagged
        return t, series, counts


def row(mission, task):
    """The result row of one task: its key, parameters, seed and metrics."""
    t0 = time.perf_counter()
    t, series, counts = mission.run(task)
    m = metrics.compute(t, series, counts, task["convergence_time"], task["divergence_error"])
    m["wall_time"] = time.perf_counter() - t0
    keep = task["metrics"]
    out = {"key": task["key"], "point": task["point"], "seed": task["seed"]}
    out.update(task["values"])
    out.update({k: m[k] for k in keep})
    return out


_LOCAL = {}


def _mission_here(fmu_file):
    """This process's Mission for the FMU file (a Dask worker keeps it on itself)."""
    try:
        from distributed import get_worker

        w = get_worker()
        holder = w.__dict__.setdefault("_auvnav_missions", {})
        base_dir = pathlib.Path(w.local_directory)
        name = w.address
    except (ImportError, ValueError):
        holder, base_dir, name = _LOCAL, None, "serial"
    m = holder.get(fmu_file)
    if m is None:
        path = pathlib.Path(fmu_file)
        if base_dir is not None and (base_dir / path.name).exists():
            path = base_dir / path.name  # uploaded to this worker
        m = Mission(path, name="campaign")
        m.where = name
        holder[fmu_file] = m
    return m


def run_task(task):
    """Dask task: one mission. `task["fmu"]` is the uploaded FMU's file name."""
    m = _mission_here(task["fmu"])
    r = row(m, task)
    r["worker"] = m.where
    return r


def rss_mb():
    """Resident memory of this process, MB (for the memory figures)."""
    import resource

    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * resource.getpagesize() / 2**20


def forget_local():
    """Drops this process's serial Mission (tests)."""
    _LOCAL.clear()


def copy_fmu(fmu_path, directory):
    """Copies the FMU under a content-addressed name (what gets uploaded)."""
    data = pathlib.Path(fmu_path).read_bytes()
    digest = hashlib.sha256(data).hexdigest()[:16]
    dst = pathlib.Path(directory) / f"{pathlib.Path(fmu_path).stem}-{digest}.fmu"
    if not dst.exists():
        shutil.copyfile(fmu_path, dst)
    return dst
