"""The plant's joint limits (URDF <limit>): torque saturation in the torque and servo modes
(limits.mode = saturate), and the counts of steps beyond the torque and position limits.

The check of saturation is an identity, not a number typed here: a run whose torque input
exceeds the limit, clipped, is bit for bit the run whose input is the limit itself.
"""

from __future__ import annotations

import numpy as np
import pytest
from plant_harness import STATE_OUTPUTS, open_plant

from freefloat.robot import read_robot

H = 1e-3
STEPS = 20
IGNORE, SATURATE = 1, 2


def _run(plant_fmu, params, tau=None, qdd=None, steps=STEPS):
    """(state outputs, limits.clipped_steps, limits.position_steps) after `steps` steps."""
    inst = open_plant(plant_fmu, params)
    try:
        if tau is not None:
            inst.port(["tau"]).set(tau)
        if qdd is not None:
            inst.port(["qdd_cmd"]).set(qdd)
        for k in range(steps):
            inst.fmu.doStep(k * H, H)
        state = inst.port(STATE_OUTPUTS).get().copy()
        vr = [inst.variables[n].valueReference
              for n in ("limits.clipped_steps", "limits.position_steps")]
        clipped, beyond = inst.fmu.getInteger(vr)
    finally:
        inst.close()
    return state, clipped, beyond


def test_defaults_are_the_chapter_urdfs(plant_fmu):
    """The plant's compiled limits are robots/chapter.urdf's (one robot, two places)."""
    import fmikit
    from robotkit import SHIPPED
    path, ee, _ = SHIPPED["chapter"]
    starts = {v.name: float(v.start) for v in fmikit.model_description(plant_fmu).modelVariables
              if v.name.startswith("limits.") and v.start is not None and "[" in v.name}
    assert starts == read_robot(path, ee).limit_parameters()


def test_saturated_torque_is_the_limit_itself(plant_fmu):
    effort = np.full(7, 5.0)
    tau = np.array([9.0, -7.0, 1.0, 0.0, -0.5, 12.0, 3.0])  # joints 1, 2, 6 beyond 5 N.m
    params = {"actuation": 2, "limits.effort": effort}
    clipped, n_clipped, _ = _run(plant_fmu, {**params, "limits.mode": SATURATE}, tau=tau)
    at_limit, n_at, _ = _run(plant_fmu, {**params, "limits.mode": IGNORE},
                             tau=np.clip(tau, -effort, effort))
    free, n_free, _ = _run(plant_fmu, {**params, "limits.mode": IGNORE}, tau=tau)
    np.testing.assert_array_equal(clipped, at_limit)
    assert np.abs(free - clipped).max() > 1e-6  # the limit changed the motion
    assert (n_clipped, n_at, n_free) == (STEPS, 0, STEPS)  # ignore counts, does not clip


def test_servo_mode_saturates_the_servo_torque(plant_fmu):
    """A large acceleration command makes the servo ask for more than 1 N.m."""
    qdd = np.full(7, 50.0)
    params = {"actuation": 3, "limits.effort": np.full(7, 1.0)}
    sat, n_sat, _ = _run(plant_fmu, {**params, "limits.mode": SATURATE}, qdd=qdd)
    free, n_free, _ = _run(plant_fmu, {**params, "limits.mode": IGNORE}, qdd=qdd)
    assert n_sat == STEPS and n_free == STEPS
    # Joint rates (the last 7 state outputs) grow less when the torque is held at 1 N.m.
    assert np.abs(sat[-7:]).max() < np.abs(free[-7:]).max()


def test_acceleration_mode_counts_no_torque_and_position_steps_count(plant_fmu):
    q0 = np.radians([9, -122, -63, 81, 69, 46, 72])
    upper = np.full(7, 2 * np.pi)
    upper[1] = q0[1] - 0.01  # joint 2 starts beyond its upper limit
    _, n_clipped, n_beyond = _run(plant_fmu, {"limits.upper": upper,
                                              "limits.effort": np.full(7, 1e-9)})
    assert n_clipped == 0 and n_beyond == STEPS


@pytest.mark.parametrize("params, message", [
    ({"limits.effort": np.r_[1.0, 0.0, np.ones(5)]}, "limits.effort[2]: must be finite and > 0"),
    ({"limits.lower": np.r_[np.zeros(6), 1.0], "limits.upper": np.zeros(7)},
     "limits.lower[7]: must be <= limits.upper[7]"),
    ({"limits.mode_code": 3}, "limits.mode: must be 1 (ignore) or 2 (saturate), got 3"),
])
def test_bad_limits_are_refused(plant_fmu, params, message):
    from fmikit import Instance
    inst = Instance(plant_fmu, "plant", params)
    with pytest.raises(Exception):
        inst.fmu.exitInitializationMode()
    assert any(message in m for _, _, m in inst.log), inst.log
    inst.close()
