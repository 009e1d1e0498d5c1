"""FMU state of the plant: a restored run is bit-identical, the serialized state
round-trips into another instance, and instances in one process are independent."""

from __future__ import annotations

import numpy as np
import pytest
from plant_harness import ALL_OUTPUTS, open_plant, smooth_rates

H = 1e-3
START = {"target.mass": 60.0}  # not the default, so that restoring parameters counts too


def command(k: int, actuation: int) -> np.ndarray:
    """The input at step k: qdd_cmd for modes 1 and 3, tau for mode 2."""
    qdd = smooth_rates(k * H, amplitude=0.2)[1]
    return 2.0 * qdd if actuation == 2 else qdd


def advance(inst, k0: int, k1: int, actuation: int) -> np.ndarray:
    """Steps k0 .. k1-1 with the profile; all outputs after each step, shape (k1-k0, n)."""
    u = inst.port(["tau" if actuation == 2 else "qdd_cmd"])
    y = inst.port(ALL_OUTPUTS)
    rows = np.empty((k1 - k0, len(y.names)))
    for k in range(k0, k1):
        u.set(command(k, actuation))
        inst.fmu.doStep(k * H, H)
        rows[k - k0] = y.get()
    return rows


@pytest.mark.parametrize("actuation, k_get, k_end", [(1, 5000, 10000), (2, 200, 400),
                                                     (3, 200, 400)],
                         ids=["acceleration 5 s -> 10 s", "torque", "servo"])
def test_restored_state_continues_bit_identically(plant_fmu, actuation, k_get, k_end):
    inst = open_plant(plant_fmu, {**START, "actuation": actuation})
    try:
        advance(inst, 0, k_get, actuation)
        state = inst.fmu.getFMUstate()
        first = advance(inst, k_get, k_end, actuation)
        inst.fmu.setFMUstate(state)
        second = advance(inst, k_get, k_end, actuation)
        inst.fmu.freeFMUstate(state)
    finally:
        inst.close()
    assert np.array_equal(first, second)  # bit for bit
    ft = first[:, -13:-7]  # ft.wrench: the motion changes it at every step
    assert np.all(np.abs(np.diff(ft, axis=0)).max(axis=1) > 0)


def test_serialized_state_round_trips_into_another_instance(plant_fmu):
    a = open_plant(plant_fmu, START, name="a")
    b = open_plant(plant_fmu, START, name="b")
    try:
        advance(a, 0, 500, 1)
        state = a.fmu.getFMUstate()
        blob = a.fmu.serializeFMUstate(state)
        a.fmu.freeFMUstate(state)
        restored = b.fmu.deSerializeFMUstate(blob)
        assert b.fmu.serializeFMUstate(restored) == blob
        b.fmu.setFMUstate(restored)
        b.fmu.freeFMUstate(restored)
        # b now stands at t = 0.5 s exactly where a stands: both continue identically.
        np.testing.assert_array_equal(advance(a, 500, 1000, 1), advance(b, 500, 1000, 1))
    finally:
        a.close()
        b.close()


def test_two_plants_with_different_targets_stay_independent(plant_fmu):
    light = {**START, "target.mass": 20.0, "target.com": [0.0, 0.1, 0.3]}
    solo_default = open_plant(plant_fmu, START)
    try:
        alone = advance(solo_default, 0, 300, 1)
    finally:
        solo_default.close()
    solo_light = open_plant(plant_fmu, light)
    try:
        alone_light = advance(solo_light, 0, 300, 1)
    finally:
        solo_light.close()
    a = open_plant(plant_fmu, START, name="default")
    b = open_plant(plant_fmu, light, name="light")
    try:
        rows_a, rows_b = [], []
        for k in range(0, 300, 10):  # interleaved, 10 steps each in turn
            rows_a.append(advance(a, k, k + 10, 1))
            rows_b.append(advance(b, k, k + 10, 1))
    finally:
        a.close()
        b.close()
    np.testing.assert_array_equal(np.vstack(rows_a), alone)
    np.testing.assert_array_equal(np.vstack(rows_b), alone_light)
    assert np.abs(alone - alone_light).max() > 1e-3  # the targets do make a difference


def test_reset_starts_the_same_run_again(plant_fmu):
    inst = open_plant(plant_fmu, START)
    try:
        first = advance(inst, 0, 200, 1)
        inst.fmu.reset()
        inst.set_start(START)
        inst.fmu.setupExperiment(startTime=0.0)
        inst.fmu.enterInitializationMode()
        inst.fmu.exitInitializationMode()
        second = advance(inst, 0, 200, 1)
    finally:
        inst.close()
    np.testing.assert_array_equal(first, second)
