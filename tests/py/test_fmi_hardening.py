"""Regressions of what a hostile importer found (10 000 random FMI call sequences per FMU under
the sanitizers, see tests/fuzz): each test reproduces one finding through fmpy on the built
FMUs. (The LDLT and CVODE-leak findings are reproduced by the C++ tests of the sanitizer
build: Data.FreshWorkspacesAreDefinedAndCopyable and CvodeIntegrator's failure tests.)"""

from __future__ import annotations

import ctypes
import random

import pytest
from fmikit import DISCARD, ERROR, OK, Probe, extract_fmu


@pytest.fixture(scope="module")
def unzip(dist_fmu, probe_fmu, tmp_path_factory):
    cache = {}

    def get(name: str):
        if name not in cache:
            fmu = probe_fmu if name == "fmi_probe" else dist_fmu(name)
            cache[name] = extract_fmu(fmu, tmp_path_factory.mktemp(name))
        return cache[name]
    return get


@pytest.fixture
def instances():
    made = []

    def make(unzipped, name="i"):
        made.append(Probe(unzipped, name))
        return made[-1]
    yield make
    for p in made:
        p.free()


def _status(p: Probe, function: str, kind: int, value) -> int:
    return p.call(function, kind, ctypes.byref(value))


@pytest.mark.parametrize("function, value", [
    ("GetStatus", ctypes.c_int()), ("GetRealStatus", ctypes.c_double()),
    ("GetIntegerStatus", ctypes.c_int()), ("GetBooleanStatus", ctypes.c_int()),
    ("GetStringStatus", ctypes.c_char_p())])
def test_status_kind_outside_the_enumeration_is_an_error(unzip, instances, function, value):
    p = instances(unzip("fmi_probe"))
    p.start()
    p.slave.doStep(0.0, 0.1)
    # Kinds 0..3 are answered (OK or Discard: no asynchronous step); 4 and -1 are no kind.
    assert _status(p, function, 2, value) in (OK, DISCARD)
    assert _status(p, function, 4, value) == ERROR
    assert "status kind 4 is not an fmi2StatusKind" in p.log.last().message
    assert p.call("Reset") == OK
    p.start()
    p.slave.doStep(0.0, 0.1)
    assert _status(p, function, -1, value) == ERROR


def _serialized(p: Probe) -> bytes:
    state = p.slave.getFMUstate()
    data = p.slave.serializeFMUstate(state)
    p.slave.freeFMUstate(state)
    return bytes(data)


def _deserialize(p: Probe, data: bytes) -> int:
    buf = ctypes.create_string_buffer(data, len(data))
    out = ctypes.c_void_p()
    status = p.call("DeSerializeFMUstate", buf, len(data), ctypes.byref(out))
    if out:
        p.call("FreeFMUstate", ctypes.byref(out))
    return status


def test_every_corrupted_byte_of_a_serialized_state_is_refused(unzip, instances):
    p = instances(unzip("controller"))
    p.start()
    data = _serialized(p)
    assert _deserialize(p, data) == OK
    # One flipped bit anywhere (header, bookkeeping, model state, checksum) must be refused:
    # the body used to be taken as it came.
    rng = random.Random(12)
    for pos in range(len(data)):
        bit = 1 << rng.randrange(8)
        bad = data[:pos] + bytes([data[pos] ^ bit]) + data[pos + 1:]
        assert _deserialize(p, bad) == ERROR, f"byte {pos} of {len(data)} flipped: accepted"
        if pos >= 104:  # past the header (magic, format, sizes, model, GUID)
            assert "checksum does not match" in p.log.last().message
        assert p.call("Reset") == OK


def test_a_state_of_one_fmu_is_refused_by_another(unzip, instances):
    # controller and controller_gj have the same State struct, hence the same state size.
    a = instances(unzip("controller"), "a")
    b = instances(unzip("controller_gj"), "b")
    a.start()
    b.start()
    state = a.slave.getFMUstate()
    assert b.call("SetFMUstate", state) == ERROR
    msg = b.log.last().message
    assert "belongs to model 'controller'" in msg and "model 'controller_gj'" in msg, msg
    assert b.call("Reset") == OK
    data = a.slave.serializeFMUstate(state)
    assert _deserialize(b, bytes(data)) == ERROR
    assert "serialized state belongs to model 'controller'" in b.log.last().message
    a.slave.freeFMUstate(state)


@pytest.mark.parametrize("name", ["controller", "controller_gj"])
def test_non_finite_controller_output_is_an_error_at_the_get(unzip, instances, name):
    p = instances(unzip(name))
    p.start()
    # A huge but finite joint rate: the command overflows to NaN/inf. It used to come back
    # from fmi2GetReal with fmi2Warning (damped pseudo-inverse).
    assert p.set_real_status("qd[3]", -1e308) == OK
    assert p.get_real_status([p.vr[f"qdd_cmd[{i}]"] for i in range(1, 8)]) == ERROR
    msg = p.log.last().message
    assert msg.startswith("fmi2GetReal (instance 'i', t = 0)") and "qdd_cmd[" in msg, msg
    assert "\n" not in msg


@pytest.mark.parametrize("actuation, inputs, named", [
    (1, {"qdd_cmd[5]": -1e20}, "qdd_cmd[5] = -1e+20"),
    (2, {"base_wrench[5]": 1e89}, "base_wrench[5] = 1e+89"),
])
def test_absurd_plant_input_fails_the_step_naming_it(unzip, instances, actuation, inputs,
                                                     named):
    p = instances(unzip("plant"))
    p.start(actuation=actuation)
    p.slave.doStep(0.0, 1e-3)  # a normal step first
    for k, v in inputs.items():
        assert p.set_real_status(k, v) == OK
    # CVODE used to grind through 200 000 internal steps (1-2 s) before CV_TOO_MUCH_WORK; the
    # budget of a 1 ms step is now 505 internal steps, and the message names the input.
    assert p.step_status(1e-3, 1e-3) == ERROR
    msg = p.log.last().message
    assert f"largest input {named}" in msg and "at most 505 internal steps" in msg, msg
    assert "\n" not in msg
