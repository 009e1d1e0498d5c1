"""controller.fmu and controller_gj.fmu as FMUs: fmpy validation, identical port sets, declared
direct feedthrough, and bad input (issue 4)."""

from __future__ import annotations

import numpy as np
import pinmodel
import pytest
from fmikit import Instance, validation_problems
from fmpy import read_model_description
from test_controller_openloop import INPUTS, OUTPUTS, evaluate, open_instance, random_inputs

FMUS = ["controller", "controller_gj"]


@pytest.mark.parametrize("name", FMUS)
def test_fmpy_validate(dist_fmu, name):
    assert validation_problems(dist_fmu(name)) == []


def signature(md):
    """Everything an SSP connection or parameter binding sees of a variable."""
    return {v.name: (v.causality, v.variability, v.type, v.unit, v.start)
            for v in md.modelVariables}


def test_identical_port_sets(dist_fmu):
    a, b = (read_model_description(str(dist_fmu(n))) for n in FMUS)
    sa, sb = signature(a), signature(b)
    diff = {k: (sa.get(k), sb.get(k)) for k in set(sa) | set(sb) if sa.get(k) != sb.get(k)}
    assert not diff, diff
    # value references too, so a master that caches them per FMU type is not surprised
    assert [(v.name, v.valueReference) for v in a.modelVariables] == \
        [(v.name, v.valueReference) for v in b.modelVariables]
    ports = {c: sorted(n for n, s in sa.items() if s[0] == c) for c in ("input", "output")}
    # The law's inputs, and those of a second end-effector's task (DESIGN §18, --ee2).
    second = {"ee2.r", "ee2.quat", "ee2.twist", "ref2.r", "ref2.quat", "ref2.twist", "ref2.acc"}
    assert {n.split("[")[0] for n in ports["input"]} == set(INPUTS) | second
    assert {n.split("[")[0] for n in ports["output"]} == set(OUTPUTS)
    assert len(ports["input"]) == 7 + 7 + 3 + 4 + 6 + 3 + 4 + 6 + 6 + 10 + 3 + 4 + 6 + 3 + 4 + 6 + 6
    units = {n: s[3] for n, s in sa.items()}
    assert units["ee.twist[1]"] == "m/s" and units["ee.twist[4]"] == "rad/s"
    assert units["qdd_cmd[1]"] == "rad/s2" and units["ahat[1]"] == "kg"
    assert units["ahat[2]"] == "kg.m" and units["ahat[5]"] == "kg.m2"


@pytest.mark.parametrize("name", FMUS)
def test_direct_feedthrough_declared(dist_fmu, name):
    md = read_model_description(str(dist_fmu(name)))
    deps = {u.variable.name: {d.name for d in (u.dependencies or [])} for u in md.outputs}
    inputs = {v.name for v in md.modelVariables if v.causality == "input"}
    assert deps["qdd_cmd[1]"] == inputs  # the command reads every input
    assert deps["e_p[1]"] == {f"ee.r[{i}]" for i in (1, 2, 3)} | {f"ref.r[{i}]" for i in (1, 2, 3)}
    assert {f"ee.twist[{i}]" for i in range(1, 7)} <= deps["s[1]"]
    assert not any(n.startswith("ahat") for n in deps["s[1]"])


def test_outputs_follow_set_inputs_without_step(dist_fmu):
    """Outputs are recomputed on fmi2GetReal after fmi2SetReal (direct feedthrough)."""
    inst = open_instance(dist_fmu("controller"), {})
    try:
        rng = np.random.default_rng(3)
        x1, x2 = random_inputs(rng), random_inputs(rng)
        y1 = evaluate(inst, x1)
        y2 = evaluate(inst, x2)
        assert not np.allclose(y1["qdd_cmd"], y2["qdd_cmd"])
        assert np.allclose(evaluate(inst, x1)["qdd_cmd"], y1["qdd_cmd"], rtol=0, atol=0)
    finally:
        inst.close()


@pytest.mark.parametrize("name", FMUS)
def test_non_unit_quaternion_is_normalized_with_a_warning(dist_fmu, name):
    inst = open_instance(dist_fmu(name), {})
    try:
        x = random_inputs(np.random.default_rng(8))
        x["q"] = pinmodel.default_q0()
        want = evaluate(inst, x)
        assert not inst.warnings()
        x["ee.quat"] = 3.0 * x["ee.quat"]
        got = evaluate(inst, x)
        # normalizing 3 q costs at most a few ulps: 1e-12 relative is ample and still exact
        for k in OUTPUTS:
            np.testing.assert_allclose(got[k], want[k], rtol=1e-12, atol=1e-12)
        evaluate(inst, x)  # still non-unit: no second warning
        warned = [m for m in inst.warnings() if "ee.quat" in m]
        assert len(warned) == 1 and "normalized" in warned[0], inst.log
    finally:
        inst.close()


@pytest.mark.parametrize("name", FMUS)
@pytest.mark.parametrize("var", ["ee.quat", "ref.quat"])
def test_zero_quaternion_is_an_error_naming_it(dist_fmu, name, var):
    inst = open_instance(dist_fmu(name), {})
    try:
        x = random_inputs(np.random.default_rng(9))
        x[var] = np.zeros(4)
        with pytest.raises(Exception):
            evaluate(inst, x)
        errors = [m for status, _, m in inst.log if status >= 3]
        assert any(var in m and "zero quaternion" in m for m in errors), inst.log
    finally:
        inst.close()


@pytest.mark.parametrize("name", FMUS)
def test_nan_input_is_rejected(dist_fmu, name):
    inst = open_instance(dist_fmu(name), {})
    try:
        vr = inst.variables["qd[3]"].valueReference
        with pytest.raises(Exception):
            inst.fmu.setReal([vr], [float("nan")])
        assert any("qd[3]" in m for status, _, m in inst.log if status >= 3), inst.log
    finally:
        inst.close()


@pytest.mark.parametrize("name", FMUS)
def test_singular_pose_keeps_outputs_finite_and_logs_it(dist_fmu, name):
    """q = 0 stretches the arm (singular): the damped inverse keeps qdd_cmd finite."""
    inst = open_instance(dist_fmu(name), {})
    try:
        x = random_inputs(np.random.default_rng(10))
        x["q"] = np.zeros(7)
        y = evaluate(inst, x)
        # A A^T resolves no singular value below sqrt(eps) sigma_max: cond saturates at
        # 1 / sqrt(eps) ~ 6.7e7 there (far above cond_max = 500), a finite output.
        assert y["cond"][0] > 1e7
        assert np.all(np.isfinite(y["qdd_cmd"]))
        # the damping bounds the gain by 1 / (2 lambda_max), lambda_max = 1e-3 sigma_max: the
        # command stays within a few thousand times the undamped scale, far from blowing up
        assert np.linalg.norm(y["qdd_cmd"]) < 1e8
        assert any("damped" in m and "near-singular" in m for m in inst.warnings()), inst.log
        inst.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-3)
    finally:
        inst.close()


@pytest.mark.parametrize("name", FMUS)
@pytest.mark.parametrize("param,value", [("Kv[4]", 0.0), ("Lambda[1]", -1.0),
                                         ("k_null", -1.0), ("cond_max", 1.0),
                                         ("robot.base.mass", 0.0)])
def test_bad_parameter_is_an_error_at_initialization(dist_fmu, name, param, value):
    inst = Instance(dist_fmu(name), "ctrl", {param: value})
    try:
        with pytest.raises(Exception):
            inst.fmu.exitInitializationMode()
        stem = param.split(".")[0] if param.startswith("robot") else param
        assert any(stem in m for status, _, m in inst.log if status >= 3), inst.log
    finally:
        inst.close()


@pytest.mark.parametrize("name", FMUS)
def test_fmu_state_restores_inputs_and_outputs(dist_fmu, name):
    """get/set FMU state: the restored instance gives the outputs of the saved inputs."""
    inst = open_instance(dist_fmu(name), {})
    try:
        rng = np.random.default_rng(12)
        x1, x2 = random_inputs(rng), random_inputs(rng)
        y1 = evaluate(inst, x1)
        state = inst.fmu.getFMUstate()
        evaluate(inst, x2)
        inst.fmu.setFMUstate(state)
        y = inst.port(OUTPUTS).get()
        np.testing.assert_array_equal(y, np.concatenate([y1[k] for k in OUTPUTS]))
        inst.fmu.freeFMUstate(state)
    finally:
        inst.close()


def test_log_messages_reach_their_own_instance(dist_fmu):
    """fmikit.Instance routes log messages by instance name (fmpy's C proxy keeps one logger)."""
    a = open_instance(dist_fmu("controller"), {})
    b = Instance(dist_fmu("controller"), "other", {})
    b.fmu.exitInitializationMode()
    try:
        x = random_inputs(np.random.default_rng(13))
        x["ref.quat"] = 2.0 * x["ref.quat"]
        evaluate(a, x)
        assert any("ref.quat" in m for m in a.warnings()), a.log
        assert b.log == []
    finally:
        a.close()
        b.close()


@pytest.mark.parametrize("name", FMUS)
def test_two_instances_are_independent_and_reset_restarts(dist_fmu, name):
    """Standards: instances with different gains in one process do not share them; fmi2Reset
    returns an instance to its start values (the defaults), so it then answers as a fresh one."""
    gains = {"Kv": [8.0, 9.0, 11.0, 900.0, 1000.0, 1100.0], "k_null": 3.0}
    a = open_instance(dist_fmu(name), gains)
    b = Instance(dist_fmu(name), "fresh", {})
    b.fmu.exitInitializationMode()
    try:
        x = random_inputs(np.random.default_rng(14))
        ya = inst_outputs(a, x)
        yb = inst_outputs(b, x)
        assert not np.array_equal(ya, yb)  # the gains reach the law ...
        np.testing.assert_array_equal(inst_outputs(a, x), ya)  # ... and stay a's own
        a.fmu.reset()
        a.fmu.setupExperiment(startTime=0.0)
        a.fmu.enterInitializationMode()
        a.fmu.exitInitializationMode()
        np.testing.assert_array_equal(inst_outputs(a, x), yb)
    finally:
        a.close()
        b.close()


def inst_outputs(inst, x):
    y = evaluate(inst, x)
    return np.concatenate([y[k] for k in OUTPUTS])
