"""Misuse is answered with fmi2Error and a log line, never a crash (a crash would kill pytest)."""
import ctypes
import math

import pytest
from fmpy.fmi2 import FMU2Slave, fmi2Error, fmi2OK

from test_fmu_util import MISSION, FILTER, Log, slave, unzipped, vrs, init

FMUS = [MISSION, FILTER]


def status(s, fn, *args):
    """Calls the raw fmi2 function (fmpy's wrapper would raise) and returns the status."""
    return getattr(s.dll, fn)(s.component, *args)


def raw(s, name):
    f = getattr(s.dll, name)
    f.restype = ctypes.c_int
    return f


def initialising(fmu):
    """An instance of `fmu` with its log, set up at t = 0 and in initialisation mode."""
    log = Log()
    s, md = slave(fmu, log=log)
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    return s, md, log


def exit_initialisation_with(s, md, name, value):
    """Sets the String `name` to `value` and returns the status of leaving initialisation."""
    s.setString([vrs(md)[name]], [value])
    return raw(s, "fmi2ExitInitializationMode")(s.component)


def do_step(s, t, h):
    f = raw(s, "fmi2DoStep")
    return f(s.component, ctypes.c_double(t), ctypes.c_double(h), ctypes.c_int(1))


def set_real(s, vr, value):
    f = raw(s, "fmi2SetReal")
    vrs_ = (ctypes.c_uint * 1)(vr)
    vals = (ctypes.c_double * 1)(value)
    return f(s.component, vrs_, ctypes.c_size_t(1), vals)


def get_real(s, vr):
    f = raw(s, "fmi2GetReal")
    vrs_ = (ctypes.c_uint * 1)(vr)
    vals = (ctypes.c_double * 1)()
    return f(s.component, vrs_, ctypes.c_size_t(1), vals)


@pytest.mark.parametrize("fmu", FMUS, ids=lambda p: p.stem)
def test_do_step_before_initialisation(fmu):
    log = Log()
    s, md = slave(fmu, log=log)
    assert do_step(s, 0.0, 0.02) == fmi2Error
    assert any("illegal call sequence" in m for m in log.errors()), log.lines
    s.freeInstance()


@pytest.mark.parametrize("fmu", FMUS, ids=lambda p: p.stem)
def test_unknown_value_reference(fmu):
    s, md, log = initialising(fmu)
    assert set_real(s, 100000, 1.0) == fmi2Error
    assert get_real(s, 100000) == fmi2Error
    assert any("unknown value reference 100000" in m for m in log.errors()), log.lines
    s.freeInstance()


@pytest.mark.parametrize("fmu", FMUS, ids=lambda p: p.stem)
def test_wrong_guid_gives_null(fmu):
    log = Log()
    d, md = unzipped(fmu)
    s = FMU2Slave(guid="{not-the-guid}", unzipDirectory=d,
                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName="x")
    with pytest.raises(Exception, match="Failed to instantiate"):
        s.instantiate(callbacks=log.callbacks)
    assert any("GUID" in m for m in log.errors()), log.lines
    s.freeLibrary()


@pytest.mark.parametrize("fmu", FMUS, ids=lambda p: p.stem)
@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_inputs(fmu, bad):
    log = Log()
    s, md = slave(fmu, log=log)
    v = vrs(md)
    inp = next(x for x in md.modelVariables if x.causality == "input" and x.type == "Real")
    assert set_real(s, inp.valueReference, bad) == fmi2Error
    assert any("not finite" in m for m in log.errors()), log.lines
    s.freeInstance()


def test_log_messages_are_not_printf_formats_and_escape_hash():
    log = Log()
    s, md = slave(MISSION, log=log)
    f = raw(s, "fmi2SetDebugLogging")
    cats = (ctypes.c_char_p * 1)(b"100%s done #1")
    assert f(s.component, 1, ctypes.c_size_t(1), cats) == fmi2Error
    # "%s" is passed as the format: the text arrives verbatim, '#' doubled as FMI reserves it.
    assert any("`100%s done ##1`" in m for m in log.errors()), log.lines
    s.freeInstance()


def test_log_categories_are_honoured():
    log = Log()
    s, md = slave(FILTER, log=log, logging_on=False)
    s.setupExperiment(startTime=0.0)
    assert not any(c == "logCalls" for _, c, _ in log.lines)
    s.setDebugLogging(True, ["logCalls"])
    s.enterInitializationMode()
    assert any(c == "logCalls" and "fmi2EnterInitializationMode" in m for _, c, m in log.lines)
    s.setDebugLogging(False, [])
    n = len(log.lines)
    assert set_real(s, 99999, 0.0) == fmi2Error
    assert len(log.lines) == n, "logging switched off for every category"
    s.freeInstance()


@pytest.mark.parametrize("fmu", FMUS, ids=lambda p: p.stem)
def test_negative_step_and_step_past_stop_time(fmu):
    log = Log()
    s, md = slave(fmu, log=log)
    init(s, stop=1.0, md=md)
    assert do_step(s, 0.0, -0.02) == fmi2Error
    assert do_step(s, 0.0, 0.0) == fmi2Error
    assert do_step(s, 0.0, 2.0) == fmi2Error
    assert do_step(s, 0.5, 0.02) == fmi2Error, "communication point not the FMU's time"
    errs = log.errors()
    assert any("must be finite and > 0" in m for m in errs), errs
    assert any("past stopTime" in m for m in errs), errs
    # The refused calls changed nothing: the run goes on.
    assert do_step(s, 0.0, 0.5) == fmi2OK
    s.terminate()
    s.freeInstance()


@pytest.mark.parametrize("fmu", FMUS, ids=lambda p: p.stem)
def test_truncated_or_foreign_serialized_state(fmu):
    log = Log()
    s, md = slave(fmu, log=log)
    init(s, md=md)
    s.doStep(0.0, 0.1)
    st = s.getFMUstate()
    good = s.serializeFMUstate(st)
    s.freeFMUstate(st)
    f = raw(s, "fmi2DeSerializeFMUstate")

    def deserialize(data):
        """fmi2DeSerializeFMUstate called directly (fmpy's wrapper raises before the status can be
        seen): its status and the state pointer it wrote."""
        out = ctypes.c_void_p()
        buf = ctypes.create_string_buffer(data, len(data))
        return f(s.component, buf, ctypes.c_size_t(len(data)), ctypes.byref(out)), out.value

    for bad in [good[:-1], good[:10], b"", b"PK\x03\x04" + good[4:], bytes(len(good))]:
        assert deserialize(bad) == (fmi2Error, None)
    assert len(log.errors()) >= 5
    # A state of the other model is foreign too.
    other, omd = slave(FILTER if fmu == MISSION else MISSION)
    init(other, md=omd)
    ost = other.getFMUstate()
    obytes = other.serializeFMUstate(ost)
    assert deserialize(obytes) == (fmi2Error, None)
    other.freeFMUstate(ost)
    other.freeInstance()
    s.freeInstance()


@pytest.mark.parametrize("fmu", FMUS, ids=lambda p: p.stem)
def test_fixed_parameter_after_initialisation_and_outputs_are_read_only(fmu):
    log = Log()
    s, md = slave(fmu, log=log)
    init(s, md=md)
    v = vrs(md)
    f = raw(s, "fmi2SetString")
    refs = (ctypes.c_uint * 1)(v["scenario.name"])
    vals = (ctypes.c_char_p * 1)(b"field")
    assert f(s.component, refs, ctypes.c_size_t(1), vals) == fmi2Error
    assert set_real(s, v["est.x"], 1.0) == fmi2Error
    assert any("cannot be set" in m for m in log.errors())
    s.freeInstance()


def test_unknown_scenario_fails_initialisation_with_reason():
    s, md, log = initialising(MISSION)
    assert exit_initialisation_with(s, md, "scenario.name", "no-such-scenario") == fmi2Error
    assert any("no-such-scenario" in m for m in log.errors()), log.lines
    s.freeInstance()


@pytest.mark.parametrize("fmu", FMUS, ids=lambda p: p.stem)
def test_scenario_set_merges_toml_and_names_a_bad_key(fmu):
    s, md, log = initialising(fmu)
    assert exit_initialisation_with(s, md, "scenario.set", "no_such_key = 1") == fmi2Error
    assert any("no_such_key" in m for m in log.errors()), log.lines
    s.reset()
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    assert exit_initialisation_with(s, md, "scenario.set", "duration = 50.0") == fmi2OK
    s.freeInstance()
