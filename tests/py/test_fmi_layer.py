"""The shared FMI 2.0 layer, proven on the probe FMU (tests/cpp/fmi_probe) through fmpy:
call sequences, argument checks, logging, instantiation, stepping, fmpy validate."""

from __future__ import annotations

import ctypes
import math
import subprocess
import sys

import numpy
import pytest
from fmikit import DISCARD, ENVIRONMENT, ERROR, FATAL, OK, WARNING, Probe
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import fmi2CallbackFunctions, fmi2LastSuccessfulTime

TAU, K = 0.5, 2.0  # the probe's default time constant and gain


@pytest.fixture
def probe(probe_dir):
    p = Probe(probe_dir)
    yield p
    p.free()


def test_fmpy_validate_finds_no_problems(probe_fmu):
    out = subprocess.run([sys.executable, "-m", "fmpy.cli", "validate", str(probe_fmu)],
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr
    assert "No problems found" in out.stdout


def test_steps_follow_the_exact_solution_and_feedthrough_is_immediate(probe):
    probe.start(stop_time=1.0)
    probe.set(u=1.0)
    h = 0.01
    for k in range(100):
        probe.slave.doStep(k * h, h)  # the master's clock t0 + k h
    # x(t) = k u (1 - exp(-t/tau)); the probe's update is exact for constant u, so only
    # rounding remains: ~1e-16 per step, 100 steps -> far below 1e-12.
    assert probe.real("x") == pytest.approx(K * (1 - math.exp(-1.0 / TAU)), abs=1e-12)
    x = probe.real("x")
    probe.set(u=3.0)  # y = x + k u follows the input at once, x does not
    assert probe.reals(["x", "y"]) == [x, x + K * 3.0]
    assert probe.slave.getInteger([probe.vr["steps"]]) == [100]


def test_outputs_in_initialization_mode_are_those_of_the_initial_state(probe):
    probe.slave.setupExperiment(startTime=0.0)
    probe.slave.enterInitializationMode()
    probe.set(x0=0.7, u=0.5)
    assert probe.reals(["x", "y"]) == [0.7, 0.7 + K * 0.5]
    probe.set(x0=-0.2)  # set again: the outputs follow
    assert probe.real("x") == -0.2
    probe.slave.exitInitializationMode()
    assert probe.real("x") == -0.2


def assert_error(probe: Probe, status: int, *fragments: str):
    assert status == ERROR
    record = probe.log.last()
    assert record.status == ERROR and record.category == "logStatusError"
    for f in fragments:
        assert f in record.message, record.message


def test_do_step_before_initialization_is_an_illegal_sequence(probe):
    assert_error(probe, probe.step_status(0.0, 0.1), "fmi2DoStep", "illegal call sequence",
                 "Instantiated")
    # Now in the Error state: stepping stays refused, getting is allowed, reset recovers.
    assert_error(probe, probe.step_status(0.0, 0.1), "state Error")
    assert probe.get_real_status([probe.vr["x"]]) == OK
    assert probe.call("Reset") == OK
    probe.start()
    assert probe.step_status(0.0, 0.1) == OK


@pytest.mark.parametrize("function, args", [
    ("ExitInitializationMode", ()),
    ("Terminate", ()),
    ("GetReal", ((ctypes.c_uint * 1)(0), 1, (ctypes.c_double * 1)())),  # not before init
    ("GetRealStatus", (fmi2LastSuccessfulTime, ctypes.byref(ctypes.c_double()))),
])
def test_calls_out_of_their_states_fail_with_a_message(probe, function, args):
    assert_error(probe, probe.call(function, *args), "fmi2" + function, "illegal call sequence")


def test_fixed_parameter_cannot_be_set_after_initialization(probe):
    probe.start()
    probe.set(k=3.0, u=1.0)  # tunable k and input u: allowed while stepping
    assert probe.real("y") == probe.real("x") + 3.0
    assert_error(probe, probe.set_real_status("tau", 1.0), "'tau'",
                 "before fmi2ExitInitializationMode")


def test_outputs_cannot_be_set(probe):
    probe.start()
    assert_error(probe, probe.set_real_status("x", 1.0), "'x'", "computed by the model")


def test_nan_input_names_variable_instance_and_time(probe):
    probe.start()
    probe.slave.doStep(0.0, 0.25)
    assert_error(probe, probe.set_real_status("u", float("nan")), "'u'", "instance 'probe'",
                 "t = 0.25", "not a finite number")
    probe.call("Reset")
    probe.start()
    assert_error(probe, probe.set_real_status("u", float("-inf")), "'u'", "not a finite number")


def test_wrong_value_reference_and_wrong_type(probe):
    probe.start()
    assert_error(probe, probe.get_real_status([999]), "value reference 999", "12 variables")
    probe.call("Reset")
    probe.start()
    assert_error(probe, probe.get_real_status([probe.vr["steps"]]), "'steps'", "Integer",
                 "fmi2GetReal")


def test_null_arrays_are_rejected(probe):
    probe.start()
    value = (ctypes.c_double * 1)()
    assert_error(probe, probe.call("GetReal", None, 1, value), "vr[] is NULL")


def test_wrong_communication_point_and_bad_step_size(probe):
    probe.start(stop_time=1.0)
    assert probe.step_status(0.0, 0.1) == OK
    # 0.1 + 1e-12 is within the rounding allowance; 0.2 is a skipped step.
    assert probe.step_status(0.1 + 1e-12, 0.1) == OK
    assert_error(probe, probe.step_status(0.5, 0.1), "currentCommunicationPoint 0.5",
                 "instance time 0.2")
    probe.call("Reset")
    probe.start()
    assert_error(probe, probe.step_status(0.0, 0.0), "communicationStepSize")
    probe.call("Reset")
    probe.start(stop_time=0.15)
    assert probe.step_status(0.0, 0.1) == OK
    assert_error(probe, probe.step_status(0.1, 0.1), "past stopTime")


def test_enumeration_out_of_range_and_invalid_parameter(probe):
    probe.slave.setupExperiment()
    probe.slave.enterInitializationMode()
    vr = (ctypes.c_uint * 1)(probe.vr["method"])
    assert_error(probe, probe.call("SetInteger", vr, 1, (ctypes.c_int * 1)(3)), "'method'",
                 "enumeration 'Method'")
    probe.call("Reset")
    probe.slave.setupExperiment()
    probe.slave.enterInitializationMode()
    probe.set(tau=0.0)
    assert_error(probe, probe.call("ExitInitializationMode"), "tau", "must be > 0")


def test_strings_and_unsupported_functions_fail_with_a_message(probe):
    probe.start()
    vr = (ctypes.c_uint * 1)(0)
    assert_error(probe, probe.call("GetString", vr, 1, (ctypes.c_char_p * 1)()),
                 "not a String variable")
    probe.call("Reset")
    probe.start()
    assert_error(probe, probe.call("GetRealOutputDerivatives", vr, 1, (ctypes.c_int * 1)(1),
                                   (ctypes.c_double * 1)()), "not supported")
    probe.call("Reset")
    probe.start()
    assert_error(probe, probe.call("SetRealInputDerivatives", vr, 1, (ctypes.c_int * 1)(1),
                                   (ctypes.c_double * 1)(0.0)), "not supported")


def test_discard_then_only_step_failed_calls(probe):
    probe.start(discard_after=0.25)
    assert probe.step_status(0.0, 0.2) == OK
    assert probe.step_status(0.2, 0.2) == DISCARD
    assert probe.slave.getRealStatus(fmi2LastSuccessfulTime) == 0.2
    assert_error(probe, probe.step_status(0.2, 0.2), "state StepFailed")


def test_unknown_exception_is_fatal_and_sticky(probe):
    probe.start(fatal_after=0.15)
    assert probe.step_status(0.0, 0.1) == OK
    assert probe.step_status(0.1, 0.1) == FATAL
    assert probe.log.last().category == "logStatusFatal"
    assert "unknown exception" in probe.log.last().message
    # FMI 2.0: after fmi2Fatal nothing works any more; fmi2FreeInstance still cleans up.
    assert probe.get_real_status([probe.vr["x"]]) == FATAL
    assert probe.call("Reset") == FATAL


def test_model_warning_escalates_the_status(probe_dir):
    p = Probe(probe_dir, logging_on=True)
    try:
        p.start(method=2)  # euler
        assert p.step_status(0.0, 1.0) == WARNING  # sub-step 1 s > tau
        assert p.log.last().category == "logStatusWarning"
        assert "Euler sub-step" in p.log.last().message
        assert p.step_status(1.0, 0.1) == OK
    finally:
        p.free()


def test_log_categories_follow_set_debug_logging(probe):
    probe.start()
    assert probe.log.records == []  # logging off: the model's info is not logged
    probe.slave.setDebugLogging(True, ["logEvents"])
    probe.call("Reset")
    probe.start()
    info = [r for r in probe.log.records if r.category == "logEvents"]
    assert info and "initial state" in info[0].message
    assert info[0].instance == "probe" and info[0].environment == ENVIRONMENT
    probe.slave.setDebugLogging(False, [])  # everything off, errors included
    before = len(probe.log.records)
    assert probe.step_status(5.0, 0.1) == ERROR
    assert len(probe.log.records) == before
    probe.call("Reset")
    probe.slave.setDebugLogging(True, ["logAll"])
    assert_error(probe, probe.call("SetDebugLogging", 1, 1, (ctypes.c_char_p * 1)(b"logNope")),
                 "unknown log category 'logNope'")


def test_wrong_guid_and_model_exchange_give_null_and_a_message(probe_dir):
    with pytest.raises(Exception, match="Failed to instantiate"):
        Probe(probe_dir, guid="{00000000-0000-0000-0000-000000000000}")
    p = Probe(probe_dir)
    try:
        log_before = len(p.log.records)
        c = p.slave.fmi2Instantiate(b"me", 0, p.md.guid.encode(), b"", ctypes.byref(p.callbacks),
                                    0, 0)
        assert not c
        assert "co-simulation only" in p.log.records[log_before].message
        c = p.slave.fmi2Instantiate(b"x", 1, b"{wrong}", b"", ctypes.byref(p.callbacks), 0, 0)
        assert not c
        assert "GUID '{wrong}' does not match" in p.log.last().message
        assert p.log.last().instance == "x"
        assert not p.slave.fmi2Instantiate(b"", 1, p.md.guid.encode(), b"",
                                           ctypes.byref(p.callbacks), 0, 0)
        assert "instanceName" in p.log.last().message
        # No callbacks, or no logger: NULL (there is nobody to tell why), and no crash.
        assert not p.slave.fmi2Instantiate(b"x", 1, p.md.guid.encode(), b"", None, 0, 0)
        silent = fmi2CallbackFunctions()
        assert not p.slave.fmi2Instantiate(b"x", 1, p.md.guid.encode(), b"",
                                           ctypes.byref(silent), 0, 0)
        # A NULL component: fmi2Error, nothing else happens.
        with pytest.raises(FMICallException) as failed:
            p.slave.fmi2DoStep(None, 0.0, 0.1, 1)
        assert failed.value.status == ERROR
        p.slave.fmi2FreeInstance(None)
    finally:
        p.free()


def test_fmpy_simulate_fmu_runs_the_probe_as_an_importer_would(probe_fmu):
    from fmpy import simulate_fmu
    result = simulate_fmu(str(probe_fmu), fmi_type="CoSimulation", stop_time=1.0,
                          output_interval=0.01, start_values={"u": 1.0, "tau": 0.25},
                          output=["x", "y", "steps"])
    # fmpy steps on its own clock; with an exact update only rounding remains (see above).
    t = result["time"]
    assert t[-1] == pytest.approx(1.0)
    assert result["x"] == pytest.approx(K * (1 - numpy.exp(-t / 0.25)), abs=1e-12)
    assert result["y"] == pytest.approx(result["x"] + K * 1.0, abs=1e-15)
    assert result["steps"][-1] == 100
