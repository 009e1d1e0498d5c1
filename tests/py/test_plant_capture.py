"""The plant's capture mode through fmpy (DESIGN §17): a grasp out of tolerance is refused
(counted once a command, one log line saying by how much, no impulse), a grasp held from t = 0
captures exactly once, bad handle inputs are errors naming them, the FMU state holds across a
capture, and a capture without pose or velocity error leaves the plant that held the target
from t = 0. The impulse itself is checked against Pinocchio in test_capture_pinocchio.py."""

import numpy as np
import pinmodel as pm
import pytest
from fmikit import ERROR
from plant_harness import open_plant, smooth_rates

H = 1e-3
N = pm.N_JOINTS


def vref(inst, name):
    return inst.variables[name].valueReference


def at_hand(inst, offset=(0.0, 0.0, 0.0)):
    """The handle inputs: the end-effector's pose moved by `offset` (m, world), its twist."""
    ee = inst.port(["ee.r", "ee.quat", "held.twist"]).get().copy()
    inst.port(["handle.r", "handle.quat", "handle.twist"]).set(
        np.concatenate([ee[:3] + offset, ee[3:7], ee[7:13]]))


def grasp(inst, value):
    inst.fmu.setReal([vref(inst, "grasp")], [float(value)])


def capture_outputs(inst):
    captured = inst.fmu.getReal([vref(inst, "captured")])[0] == 1.0
    misses = inst.fmu.getReal([vref(inst, "capture.misses")])[0]
    return captured, misses, inst.port(["capture.time", "capture.impulse"]).get().copy()


def test_grasps_out_of_tolerance_are_refused_counted_and_logged(plant_fmu):
    inst = open_plant(plant_fmu, {"capture": True}, "refused")
    free = open_plant(plant_fmu, {"capture": True}, "free")
    try:
        for k in range(30):
            t = k * H
            at_hand(inst, (0.10, 0.0, 0.0))  # 10 cm off: capture.tol_r is 2 cm
            grasp(inst, k % 10 < 5)  # three commands of 5 steps each
            for p in (inst, free):
                p.fmu.setReal([vref(p, f"qdd_cmd[{i}]") for i in range(1, N + 1)],
                              list(smooth_rates(t)[1]))
                p.fmu.doStep(t, H)
        captured, misses, rest = capture_outputs(inst)
        assert not captured and misses == 3 and not np.any(rest)
        lines = [m for _, _, m in inst.log if "refused" in m]
        assert len(lines) == 3, inst.log
        assert "distance 0.1 m > 0.02 m" in lines[0], lines[0]
        assert [m.split("grasp at ")[1].split(" s ")[0] for m in lines] == ["t = 0", "t = 0.01",
                                                                            "t = 0.02"]
        # No impulse was ever applied: the run is the one without any grasp, bit for bit.
        names = ["q", "qd", "base.twist", "momentum"]
        np.testing.assert_array_equal(inst.port(names).get(), free.port(names).get())
    finally:
        inst.close()
        free.close()


def test_grasp_held_from_the_start_captures_exactly_once(plant_fmu):
    inst = open_plant(plant_fmu, {"capture": True, "grasp": True}, "held")
    try:
        k_in = None
        for k in range(40):
            # The handle comes 5 mm closer every step, from 10.25 cm: inside 2 cm at step 17
            # (1.75 cm; no step lands on the boundary, where rounding would decide).
            d = max(20 - k, 0) * 0.005 + 0.0025
            at_hand(inst, (d, 0.0, 0.0))
            if k_in is None and d <= 0.02:
                k_in = k
            inst.fmu.doStep(k * H, H)
            captured, misses, c = capture_outputs(inst)
            assert captured == (k >= k_in if k_in is not None else False), k
        assert k_in == 17
        captured, misses, c = capture_outputs(inst)
        # Refused once (the command at t = 0), captured at the first point inside.
        assert captured and misses == 1
        assert c[0] == pytest.approx(k_in * H, abs=1e-15)
        assert len([m for _, _, m in inst.log if "captured at" in m]) == 1
        # Held: the handle follows the hand with the relative pose of the capture (1.75 cm off).
        held = inst.port(["held.r", "ee.r"]).get()
        assert np.linalg.norm(held[:3] - held[3:]) == pytest.approx(0.0175, abs=1e-9)
    finally:
        inst.close()


def test_capture_without_error_is_the_plant_that_held_the_target_from_the_start(plant_fmu):
    """At rest and with the handle exactly on the hand, the weld has nothing to remove (zero
    impulse), and the plant then moves as the default plant (target lumped from t = 0)."""
    cap = open_plant(plant_fmu, {"capture": True, "grasp": True}, "cap")
    ref = open_plant(plant_fmu, {}, "ref")
    try:
        at_hand(cap)
        for k in range(300):
            t = k * H
            for p in (cap, ref):
                p.fmu.setReal([vref(p, f"qdd_cmd[{i}]") for i in range(1, N + 1)],
                              list(smooth_rates(t)[1]))
                p.fmu.doStep(t, H)
        captured, misses, c = capture_outputs(cap)
        assert captured and misses == 0 and c[0] == 0.0
        assert np.abs(c[1:]).max() < 1e-12
        # The relative pose comes from ee outputs (rounded to doubles): the lumped target's
        # numbers agree to ~1e-16, the motion to rounding over 300 steps.
        names = ["q", "base.r", "base.quat", "ee.r", "momentum", "ft.wrench"]
        np.testing.assert_allclose(cap.port(names).get(), ref.port(names).get(), rtol=0,
                                   atol=1e-12)
    finally:
        cap.close()
        ref.close()


def test_nan_handle_pose_is_an_error_naming_the_input(plant_fmu):
    inst = open_plant(plant_fmu, {"capture": True}, "nan")
    try:
        inst.fmu.doStep(0.0, H)
        with pytest.raises(Exception):
            inst.fmu.setReal([vref(inst, "handle.r[2]")], [float("nan")])
        assert any("handle.r[2]" in m for s, _, m in inst.log if s >= ERROR), inst.log
    finally:
        inst.close()


def test_zero_handle_quaternion_on_grasp_is_an_error_naming_it(plant_fmu):
    inst = open_plant(plant_fmu, {"capture": True, "grasp": True, "handle.quat": [0, 0, 0, 0]},
                      "zeroq")
    try:
        with pytest.raises(Exception):
            inst.fmu.doStep(0.0, H)
        assert any("handle.quat" in m for s, _, m in inst.log if s >= ERROR), inst.log
    finally:
        inst.close()


@pytest.mark.parametrize("params, name", [({"capture.tol_r": -1.0}, "capture.tol_r"),
                                          ({"capture.tol_angle": -0.1}, "capture.tol_angle")])
def test_bad_tolerances_are_errors_naming_them(plant_fmu, params, name):
    from fmikit import Instance
    inst = Instance(plant_fmu, "badtol", {"capture": True, **params})
    try:
        with pytest.raises(Exception):
            inst.fmu.exitInitializationMode()
        assert any(name in m for s, _, m in inst.log if s >= ERROR), inst.log
    finally:
        inst.close()


def test_fmu_state_across_the_capture_is_bit_identical(plant_fmu):
    a = open_plant(plant_fmu, {"capture": True, "grasp": True, "qd0": [0.02] * N}, "sa")
    b = open_plant(plant_fmu, {"capture": True, "grasp": True, "qd0": [0.02] * N}, "sb")
    names = ["q", "qd", "base.twist", "momentum", "held.r", "capture.impulse"]
    try:
        at_hand(a, (0.03, 0.0, 0.0))
        a.fmu.doStep(0.0, H)  # refused: 3 cm
        saved = a.fmu.serializeFMUstate(a.fmu.getFMUstate())
        at_hand(a, (0.01, 0.0, 0.0))
        a.fmu.doStep(H, H)  # captured
        for k in range(2, 50):
            a.fmu.doStep(k * H, H)
        want = a.port(names).get().copy()
        # Restored into another instance: the capture happens again, the same way.
        b.fmu.setFMUstate(b.fmu.deSerializeFMUstate(saved))
        at_hand(b, (0.01, 0.0, 0.0))
        b.fmu.doStep(H, H)
        mid = b.fmu.serializeFMUstate(b.fmu.getFMUstate())
        for k in range(2, 50):
            b.fmu.doStep(k * H, H)
        np.testing.assert_array_equal(b.port(names).get(), want)
        assert capture_outputs(b)[0] and capture_outputs(b)[1] == 1
        # Restored after the capture: the lumped model is rebuilt from the state.
        b.fmu.setFMUstate(b.fmu.deSerializeFMUstate(mid))
        for k in range(2, 50):
            b.fmu.doStep(k * H, H)
        np.testing.assert_array_equal(b.port(names).get(), want)
    finally:
        a.close()
        b.close()
