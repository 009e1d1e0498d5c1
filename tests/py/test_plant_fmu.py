"""dist/plant.fmu as an importer sees it: validation, defaults, the DESIGN §5 ports, declared
feedthrough, outputs on get after set, and bad input."""

from __future__ import annotations

import math

import numpy as np
import pinmodel as pm
import pytest
from fmikit import Instance, validation_problems
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from plant_harness import Oracle, initial_state, open_plant


@pytest.fixture(scope="module")
def md(plant_fmu):
    return read_model_description(str(plant_fmu))


def test_fmpy_validate_finds_no_problems(plant_fmu):
    assert validation_problems(plant_fmu) == []


def test_simulate_fmu_runs_it_with_its_defaults(plant_fmu):
    result = simulate_fmu(str(plant_fmu))  # DefaultExperiment 0..20 s; fmpy picks the grid
    assert result["time"][0] == 0.0 and result["time"][-1] == pytest.approx(20.0)
    assert len(result) > 100
    # No input, zero initial velocities: the robot stays at q0, with zero momentum.
    q = np.column_stack([result[f"q[{i}]"] for i in range(1, 8)])
    assert np.array_equal(q, np.tile(pm.default_q0(), (len(result), 1)))
    assert max(abs(result[f"momentum[{i}]"]).max() for i in range(1, 7)) == 0.0


SCALAR_ARRAYS = {  # name: (size, causality, unit of element 1, unit of the last element)
    "qdd_cmd": (7, "input", "rad/s2", "rad/s2"),
    "tau": (7, "input", "N.m", "N.m"),
    "base_wrench": (6, "input", "N", "N.m"),
    "q": (7, "output", "rad", "rad"),
    "qd": (7, "output", "rad/s", "rad/s"),
    "ee.r": (3, "output", "m", "m"),
    "ee.quat": (4, "output", None, None),
    "ee.twist": (6, "output", "m/s", "rad/s"),
    "ee.acc": (6, "output", "m/s2", "rad/s2"),
    "base.r": (3, "output", "m", "m"),
    "base.quat": (4, "output", None, None),
    "base.twist": (6, "output", "m/s", "rad/s"),
    "ft.wrench": (6, "output", "N", "N.m"),
    "momentum": (6, "output", "kg.m/s", "kg.m2/s"),
    "q0": (7, "parameter", "rad", "rad"),
    "qd0": (7, "parameter", "rad/s", "rad/s"),
    "base.twist0": (6, "parameter", "m/s", "rad/s"),
    "target.com": (3, "parameter", "m", "m"),
    "target.inertia": (6, "parameter", "kg.m2", "kg.m2"),
    "robot.link[7].inertia": (6, "parameter", "kg.m2", "kg.m2"),
}


def test_ports_are_the_contract(md):
    variables = {v.name: v for v in md.modelVariables}
    for name, (size, causality, unit_first, unit_last) in SCALAR_ARRAYS.items():
        for i in range(1, size + 1):
            assert f"{name}[{i}]" in variables, f"{name}[{i}]"
            assert variables[f"{name}[{i}]"].causality == causality, f"{name}[{i}]"
            assert variables[f"{name}[{i}]"].description
        assert f"{name}[{size + 1}]" not in variables
        assert variables[f"{name}[1]"].unit == unit_first, name
        assert variables[f"{name}[{size}]"].unit == unit_last, name
    assert variables["kinetic_energy"].unit == "J"
    for name, unit in [("target.mass", "kg"), ("servo.gain", "N.m.s/rad")]:
        assert variables[name].causality == "parameter" and variables[name].unit == unit, name
    # ft.wrench is the true wrench: sensor models (noise, ...) live in sensor.fmu only
    assert not [n for n in variables if "noise" in n]
    # q0 in rad with the DESIGN §2 defaults, shown in degrees.
    for i, deg in enumerate(pm.Q0_DEG, 1):
        assert float(variables[f"q0[{i}]"].start) == pytest.approx(math.radians(deg), abs=1e-15)
        assert variables[f"q0[{i}]"].displayUnit == "deg"
    assert float(variables["target.mass"].start) == 87.5
    assert float(variables["target.com[3]"].start) == 0.5
    # The actuation enumeration: acceleration = 1 (default), torque = 2, servo = 3.
    act = variables["actuation"]
    assert act.type == "Enumeration" and int(act.start) == 1
    items = {t.name: [i.name for i in t.items] for t in md.typeDefinitions}[act.declaredType.name]
    assert items == ["acceleration", "torque", "servo"]
    exp = md.defaultExperiment
    assert (float(exp.startTime), float(exp.stopTime), float(exp.stepSize)) == (0.0, 20.0, 1e-3)


def test_feedthrough_is_declared_for_ee_acc_and_ft_wrench_only(md):
    inputs = {v.name for v in md.modelVariables if v.causality == "input"}
    # The capture's inputs (grasp, handle.*: DESIGN §17) act only at a step's start.
    capture = {n for n in inputs if n == "grasp" or n.startswith("handle.")}
    assert len(inputs) == 20 + 14 and len(capture) == 14
    for out in md.outputs:
        deps = {d.name for d in out.dependencies}
        if out.variable.name.startswith(("ee.acc[", "ft.wrench[")):
            assert deps == inputs - capture, out.variable.name
        else:
            assert deps == set(), out.variable.name


def test_reference_values_at_q0_and_outputs_in_initialization_mode(plant_fmu):
    inst = Instance(plant_fmu, "plant")  # still in initialization mode
    try:
        ee = inst.port(["ee.r", "ee.quat", "base.quat", "kinetic_energy"]).get().copy()
    finally:
        inst.close()
    # DESIGN §2 reference values (given to 6 digits).
    np.testing.assert_allclose(ee[0:3], [-0.507806, -0.536343, 0.624681], atol=1e-6)
    np.testing.assert_allclose(ee[3:7], [0.192773, -0.116381, -0.232860, 0.946082], atol=1e-6)
    np.testing.assert_array_equal(ee[7:11], [1, 0, 0, 0])
    assert ee[11] == 0.0


def test_outputs_follow_a_set_input_without_a_step(plant_fmu):
    inst = open_plant(plant_fmu)
    try:
        qdd_cmd, out = inst.port(["qdd_cmd"]), inst.port(["ee.acc", "ft.wrench", "q"])
        before = out.get().copy()
        qdd = np.linspace(0.1, 0.7, 7)
        qdd_cmd.set(qdd)
        after = out.get().copy()
    finally:
        inst.close()
    assert np.abs(before[:12]).max() == 0.0
    np.testing.assert_array_equal(after[12:], before[12:])  # the state did not move
    # At rest a_e = J (vdot_b, qdd), with the base reaction of DESIGN §4 mode 1 (Pinocchio).
    oracle = Oracle()
    y = initial_state()
    vdot = np.concatenate([oracle.base_acceleration(oracle.pin_q(y), y[14:27], qdd), qdd])
    _, acc = oracle.ee_motion(y, vdot)
    np.testing.assert_allclose(after[:6], acc, rtol=0, atol=1e-12 * np.abs(acc).max())
    assert np.abs(after[6:12]).max() > 1.0  # the F/T sensor feels the target's inertia


def log_text(inst: Instance) -> str:
    return "\n".join(m for _, _, m in inst.log)


def test_nan_input_is_an_error_naming_the_variable(plant_fmu):
    inst = open_plant(plant_fmu)
    try:
        vr = inst.variables["qdd_cmd[3]"].valueReference
        with pytest.raises(FMICallException):
            inst.fmu.setReal([vr], [float("nan")])
        assert "qdd_cmd[3]" in log_text(inst)
    finally:
        inst.close()


@pytest.mark.parametrize("params, name", [
    ({"robot.base.mass": 0.0}, "robot.base.mass"),
    ({"robot.link[3].mass": -1.0}, "robot.link[3].mass"),
    ({"robot.base.inertia": [18, 20, -22, 0, 0, 0]}, "robot.base.inertia"),
    ({"robot.link[2].inertia": [1, 1, 3, 0, 0, 0]}, "robot.link[2].inertia"),  # l1 + l2 < l3
    ({"target.mass": -87.5}, "target.mass"),
    ({"target.inertia": [1, 1, 5, 0, 0, 0]}, "target.inertia"),
    ({"base.quat0": [0, 0, 0, 0]}, "base.quat0"),
    ({"actuation": 3, "servo.gain": 0.0}, "servo.gain"),
    ({"rtol": 0.0}, "rtol"),
], ids=lambda v: v if isinstance(v, str) else None)
def test_non_physical_parameter_is_an_error_at_exit_initialization(plant_fmu, params, name):
    inst = Instance(plant_fmu, "plant", params)
    try:
        with pytest.raises(FMICallException) as info:
            inst.fmu.exitInitializationMode()
        assert info.value.function == "fmi2ExitInitializationMode"
        assert f"parameter {name}:" in log_text(inst), log_text(inst)
    finally:
        inst.close()


def test_cvode_failure_is_an_error_with_cvodes_message(plant_fmu):
    # rtol = 1e-20 is far below the unit roundoff: CVODE refuses it at its first step. Torque
    # mode: CVODE integrates it (acceleration mode takes fixed explicit steps, no tolerance).
    inst = open_plant(plant_fmu, {"rtol": 1e-20, "atol": 1e-22, "qd0": [0.1] * 7,
                                  "actuation": 2})
    try:
        with pytest.raises(FMICallException) as info:
            inst.fmu.doStep(0.0, 1e-3)
        assert info.value.function == "fmi2DoStep"
        text = log_text(inst)
        assert "CV_TOO_MUCH_ACC" in text and "too much accuracy requested" in text, text
    finally:
        inst.close()


def test_absurd_torque_is_an_error_not_a_nan(plant_fmu):
    """A finite but absurd torque passes the layer's input check; what it implies must not come
    back as NaN/Inf or as a silently wrong step."""
    inst = open_plant(plant_fmu, {"actuation": 2})
    try:
        # 1e308 N.m: the accelerations overflow; the get is an error naming the output.
        inst.fmu.setReal([inst.variables["tau[1]"].valueReference], [1e308])
        with pytest.raises(FMICallException):
            inst.port(["ee.acc"]).get()
        assert "plant: output " in log_text(inst) and "is not finite" in log_text(inst)
    finally:
        inst.close()
    inst = open_plant(plant_fmu, {"actuation": 2})
    try:
        # 1e300 N.m: finite accelerations ~1e299 rad/s2, for which CVODE's first step underflows
        # to 0 (it logs an error yet returns success without advancing): the step fails.
        inst.fmu.setReal([inst.variables["tau[1]"].valueReference], [1e300])
        with pytest.raises(FMICallException) as info:
            inst.fmu.doStep(0.0, 1e-3)
        assert info.value.function == "fmi2DoStep"
        text = log_text(inst)
        assert "CVODE failed in the step from t = 0 to 0.001" in text, text
        assert "t + h = t" in text, text
    finally:
        inst.close()


def test_ee_quaternion_sign_stays_continuous(plant_fmu):
    """Turning joint 7 (about the end-effector z axis) by 1 rad takes the attitude through
    w = 0 (w0 = 0.19 = cos of a 0.39 rad half-turn offset); the output must not flip to -q."""
    inst = open_plant(plant_fmu)
    try:
        u, quat = inst.port(["qdd_cmd"]), inst.port(["ee.quat"])
        u.set([0, 0, 0, 0, 0, 0, 2.0])
        rows = [quat.get().copy()]
        for k in range(1000):
            inst.fmu.doStep(k * 1e-3, 1e-3)
            rows.append(quat.get().copy())
    finally:
        inst.close()
    rows = np.array(rows)
    assert rows[:, 0].min() < -0.02  # w did cross zero
    dots = np.sum(rows[1:] * rows[:-1], axis=1)
    assert dots.min() > 0.999  # 1 ms apart: consecutive attitudes are nearly equal
    np.testing.assert_allclose(np.linalg.norm(rows, axis=1), 1.0, atol=1e-12)
