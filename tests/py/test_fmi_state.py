"""FMU state of the shared FMI layer, on the probe FMU through fmpy: reset to start values,
independent instances, get/set and serialize/deserialize round trips that are bit-identical,
and serialized data that is not ours rejected with a message."""

from __future__ import annotations

import ctypes
import math
import struct

import pytest
from fmikit import ERROR, OK, Probe

H = 0.05


@pytest.fixture
def pair(probe_dir):
    a, b = Probe(probe_dir, "a"), Probe(probe_dir, "b")
    yield a, b
    a.free()
    b.free()


def bits(values: list[float]) -> bytes:
    return struct.pack(f"{len(values)}d", *values)


def run(p: Probe, t0: float, n: int, u0: float = 0.3) -> bytes:
    """n steps from t0 with a varying input; returns the bits of every output sample."""
    out = []
    for k in range(n):
        t = t0 + k * H
        p.set(u=u0 + 0.1 * k)
        p.slave.doStep(t, H)
        out += p.reals(["x", "y"])
    return bits(out)


def start_values(p: Probe) -> dict[str, float]:
    conv = {"Real": float, "Integer": int, "Enumeration": int,
            "Boolean": lambda s: s in ("true", "1", True)}
    return {v.name: conv[v.type](v.start) for v in p.md.modelVariables if v.start is not None}


def current_values(p: Probe, names) -> dict[str, float]:
    out = {}
    for n in names:
        v = p.md.modelVariables[p.vr[n]]
        if v.type == "Real":
            out[n] = p.slave.getReal([v.valueReference])[0]
        elif v.type == "Boolean":
            out[n] = p.slave.getBoolean([v.valueReference])[0]
        else:
            out[n] = p.slave.getInteger([v.valueReference])[0]
    return out


def test_reset_returns_to_start_values(pair):
    p, _ = pair
    starts = start_values(p)
    assert set(starts) == {"tau", "k", "x0", "discard_after", "fatal_after", "method", "substeps",
                           "clip", "u"}
    p.start(tau=0.2, k=-1.0, x0=0.4, method=2, substeps=3, clip=True)
    run(p, 0.0, 5)
    p.slave.reset()
    p.slave.setupExperiment(startTime=0.0)
    p.slave.enterInitializationMode()
    assert current_values(p, starts) == starts
    p.slave.exitInitializationMode()
    assert p.real("x") == starts["x0"] and p.slave.getInteger([p.vr["steps"]]) == [0]


def test_two_instances_are_independent(pair):
    a, b = pair
    a.start(k=2.0)
    b.start(k=-1.0, x0=0.5)
    for k in range(4):
        a.set(u=1.0)
        a.slave.doStep(k * H, H)
    b.slave.doStep(0.0, H)
    # Exact update of the lag (tau = 0.5): only rounding separates these from the formulas.
    assert a.real("x") == pytest.approx(2.0 * (1 - math.exp(-4 * H / 0.5)), rel=1e-12)
    assert b.real("x") == pytest.approx(0.5 * math.exp(-H / 0.5), rel=1e-12)
    assert a.slave.getInteger([a.vr["steps"]]) == [4]
    assert b.slave.getInteger([b.vr["steps"]]) == [1]
    # An error in one leaves the other untouched.
    assert b.set_real_status("tau", 3.0) == ERROR
    assert a.step_status(4 * H, H) == OK
    assert {r.instance for r in b.log.records} == {"b"} and a.log.records == []


def test_get_set_fmu_state_replays_bit_identically(pair):
    p, _ = pair
    p.start()
    run(p, 0.0, 10)
    state = p.slave.getFMUstate()
    first = run(p, 10 * H, 10)
    p.slave.setFMUstate(state)
    assert run(p, 10 * H, 10) == first
    # Overwriting an existing state object (FMI 2.0: non-NULL *FMUstate is reused).
    p.slave.fmi2GetFMUstate(p.c, ctypes.byref(state))
    again = run(p, 20 * H, 3)
    p.slave.setFMUstate(state)
    assert run(p, 20 * H, 3) == again
    p.slave.freeFMUstate(state)
    assert not state  # set to NULL by the FMU


def test_serialized_state_round_trips_across_instances(pair):
    a, b = pair
    a.start(tau=0.3)
    run(a, 0.0, 7)
    state = a.slave.getFMUstate()
    data = a.slave.serializeFMUstate(state)
    expected = run(a, 7 * H, 5)
    # b: another instance, even still in Instantiated; the state carries the FMI state too.
    restored = b.slave.deSerializeFMUstate(data)
    assert b.slave.serializeFMUstate(restored) == data
    b.slave.setFMUstate(restored)
    assert run(b, 7 * H, 5) == expected
    b.slave.freeFMUstate(restored)
    a.slave.freeFMUstate(state)


def test_state_restores_from_the_error_state(pair):
    p, _ = pair
    p.start()
    run(p, 0.0, 3)
    state = p.slave.getFMUstate()
    expected = run(p, 3 * H, 2)
    assert p.step_status(99.0, H) == ERROR  # wrong communication point: Error state
    p.slave.setFMUstate(state)
    assert run(p, 3 * H, 2) == expected


@pytest.mark.parametrize("corrupt, fragment", [
    (lambda d: b"XX" + d[2:], "bad magic"),
    (lambda d: d[:40], "too short"),
    (lambda d: d[:-8], "wrong size"),
    (lambda d: d[:30] + bytes([d[30] ^ 1]) + d[31:], "belongs to model"),  # model identifier
    (lambda d: d[:70] + bytes([d[70] ^ 1]) + d[71:], "(GUID"),  # GUID
    (lambda d: d[:-20] + bytes([d[-20] ^ 1]) + d[-19:], "checksum does not match"),  # body
])
def test_foreign_serialized_data_is_rejected(pair, corrupt, fragment):
    p, _ = pair
    p.start()
    state = p.slave.getFMUstate()
    data = corrupt(p.slave.serializeFMUstate(state))
    buf = ctypes.create_string_buffer(data, len(data))
    out = ctypes.c_void_p()
    status = p.call("DeSerializeFMUstate", buf, len(data), ctypes.byref(out))
    assert status == ERROR
    assert fragment in p.log.last().message, p.log.last().message
    assert not out
