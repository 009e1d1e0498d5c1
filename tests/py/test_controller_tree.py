"""The controllers on a kinematic tree (DESIGN §18; the tree of treekit.py: the end-effector on
joint 7, joints 8 and 9 a branch off the base): the joint-space task of the joints off the
ee's chain, qdd_0 = -Kq (q - q0) - Dq qd, acts in the null space of the ee task only, drives
an off-chain joint back to its q0 against the plant, and a serial arm's command does not
depend on Kq, Dq or q0 at all."""

from __future__ import annotations

import pathlib

import numpy as np
import pinmodel as pm
import pytest
import treekit as tk
from fmikit import Instance

H = 1e-3
N = tk.N
CONTROLLERS = ["controller", "controller_gj"]


@pytest.fixture(scope="module")
def tree_fmus(dist_dir, tmp_path_factory):
    out = tmp_path_factory.mktemp("tree_controllers")
    robot = tk.robot_values()
    fmus = {"plant": tk.write(dist_dir, "plant", out, robot | tk.array("q0", tk.Q0))}
    for name in CONTROLLERS:
        fmus[name] = tk.write(dist_dir, name, out, robot | tk.array("q0", tk.Q0))
    return fmus


def started(fmu, name, params=None):
    inst = Instance(fmu, name, params)
    inst.fmu.exitInitializationMode()
    return inst


FROM_PLANT = ["q", "qd", "ee.r", "ee.quat", "ee.twist"]


def command(ctrl, plant_out: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """The controller's qdd_cmd at the plant's outputs (FROM_PLANT) and the reference
    (ref.r, ref.quat, ref.twist, ref.acc)."""
    ctrl.port(FROM_PLANT).set(plant_out)
    ctrl.port(["ref.r", "ref.quat", "ref.twist", "ref.acc"]).set(ref)
    return ctrl.port(["qdd_cmd"]).get().copy()


@pytest.mark.parametrize("name", CONTROLLERS)
def test_the_joint_task_leaves_the_ee_task_rows_unchanged(tree_fmus, name):
    """At a state with the branch off its q0 and every joint moving: the command with the
    default Kq, Dq differs from the one with Kq = Dq = 0 (by the null-space part), and the
    plant's end-effector acceleration under either is the same, i.e. the difference lies in
    the null space of the task rows (a_e = J* qdd + b: the rows of H_em, or of J*, are the
    only way qdd reaches the ee)."""
    q = tk.Q0 + np.r_[np.zeros(7), 0.3, -0.25]
    qd = 0.1 * np.sin(1.0 + np.arange(N))
    plant = started(tree_fmus["plant"], f"p_{name}", {"q0": q, "qd0": qd})
    ctrls = [started(tree_fmus[name], f"c_{name}_{k}", {"ahat": pm.TARGET_PI} | gains)
             for k, gains in enumerate([{}, {"Kq": 0.0, "Dq": 0.0}])]
    try:
        out = plant.port(FROM_PLANT).get().copy()
        ref = np.concatenate([out[2 * N:2 * N + 3] + [0.01, -0.02, 0.005], out[2 * N + 3:2 * N + 7],
                              [0.01, 0, 0, 0, 0.02, 0], np.zeros(6)])
        with_task, without = (command(c, out, ref) for c in ctrls)
        acc = []
        for qdd in (with_task, without):
            plant.port(["qdd_cmd"]).set(qdd)
            acc.append(plant.port(["ee.acc"]).get().copy())
    finally:
        for inst in [plant, *ctrls]:
            inst.close()
    diff = with_task - without
    print(f"{name}: null-space part {np.abs(diff).max():.3g} rad/s2, ee.acc change "
          f"{np.abs(acc[0] - acc[1]).max():.2e}")
    # The branch is 0.3 rad off: Kq 25 and Dq 10 ask for ~7 rad/s2 there.
    assert np.abs(diff[7:]).max() > 1.0
    # The exact pseudo-inverse (cond < cond_max) makes A (1 - A^+ A) zero to ~cond^2 eps
    # relative (pseudo_inverse.hpp: ~1e-11 at cond 500); the ee acceleration is O(1): 1e-9.
    scale = max(1.0, np.abs(acc[1]).max())
    np.testing.assert_allclose(acc[0], acc[1], rtol=0, atol=1e-9 * scale)


@pytest.mark.parametrize("name", CONTROLLERS)
def test_closed_loop_drives_the_branch_back_to_its_q0(tree_fmus, name):
    """Plant and controller in a loop of 1 ms steps for 3 s, the reference the ee's initial
    pose at rest: the branch starts 0.3 rad off the controller's q0 and ends on it, the ee
    stays where it was; with Kq = Dq = 0 the branch stays off (only k_null's damping)."""
    offset = np.r_[np.zeros(7), 0.3, -0.3]
    final = {}
    for gains in ({}, {"Kq": 0.0, "Dq": 0.0}):
        plant = started(tree_fmus["plant"], f"loop_p_{name}_{len(gains)}", {"q0": tk.Q0 + offset})
        ctrl = started(tree_fmus[name], f"loop_c_{name}_{len(gains)}",
                       {"ahat": pm.TARGET_PI} | gains)
        try:
            out = plant.port(FROM_PLANT)
            ee0 = plant.port(["ee.r", "ee.quat"]).get().copy()
            ref = np.concatenate([ee0, np.zeros(12)])
            qdd = plant.port(["qdd_cmd"])
            ee_err = 0.0
            for k in range(3000):
                qdd.set(command(ctrl, out.get(), ref))
                plant.fmu.doStep(k * H, H)
                ee_err = max(ee_err, np.abs(plant.port(["ee.r"]).get() - ee0[:3]).max())
            final[len(gains)] = (out.get()[:N].copy(), ee_err)
        finally:
            plant.close()
            ctrl.close()
    (q, ee_err), (q_free, _) = final[0], final[2]
    print(f"{name}: branch error {np.abs(q[7:] - tk.Q0[7:]).max():.2e} rad (without the task "
          f"{np.abs(q_free[7:] - tk.Q0[7:]).max():.2e}), ee drift {ee_err:.2e} m")
    # Critically damped at (s + 5)^2 for the branch's own coordinates: e^-15 (1 + 15) ~ 5e-6 of
    # the 0.3 rad after 3 s; the projection couples it with the chain's redundant motion, so
    # 1e-3 rad bounds it with margin; without the task the branch is not pulled back at all.
    assert np.abs(q[7:] - tk.Q0[7:]).max() < 1e-3
    assert np.abs(q_free[7:] - tk.Q0[7:]).max() > 0.1
    # The ee task holds its pose: the null-space motion reaches it only through the 1 ms hold
    # of the command (the base moves as the branch swings), an error of O(h^2 qdd) ~ 1e-6 per
    # step that the task's gains remove again (1e-7 m seen); 1e-5 m bounds it.
    assert ee_err < 1e-5


@pytest.mark.parametrize("name", CONTROLLERS)
def test_a_serial_arms_command_does_not_see_the_joint_task(dist_fmu, name):
    """Every joint of the chapter's arm is on the ee's chain: Kq, Dq and q0 change nothing,
    bit for bit."""
    commands = []
    for k, params in enumerate([{}, {"Kq": 3.0, "Dq": 7.0, "q0": np.zeros(pm.N_JOINTS)}]):
        inst = started(dist_fmu(name), f"serial_{name}_{k}",
                       params | {"qd": 0.1 * np.ones(pm.N_JOINTS),
                                 "ref.twist": [0.01, 0, 0.02, 0, 0, 0.03]})
        try:
            commands.append(inst.port(["qdd_cmd"]).get().copy())
        finally:
            inst.close()
    assert np.abs(commands[0]).max() > 1e-3
    np.testing.assert_array_equal(commands[0], commands[1])


def test_the_trees_ssp_binds_the_tree_and_runs(tree_fmus, dist_dir, tmp_path):
    """The SSP of the tree's FMUs (the build's generator on ssp/system.toml, as `freefloat
    fmus` writes it): robot.ssv carries the tree (Integer parents, ee joint), controller_gains
    the joint task (Kq, Dq, q0 of 9 joints); the Table 4 system runs on it for 3 s, the ee
    following the reference and the branch holding its q0."""
    import shutil
    import xml.etree.ElementTree as ET
    import zipfile

    from freefloat import simulate
    from freefloat.sspgen import writer
    stage = tmp_path / "stage"
    stage.mkdir()
    for name in ("plant", "controller", "controller_gj", "adaptation", "trajectory", "sensor",
                 "target"):
        shutil.copy(tree_fmus.get(name, dist_dir / f"{name}.fmu"), stage / f"{name}.fmu")
    ssp = tmp_path / "tree.ssp"
    writer.write_archives(pathlib.Path(__file__).parents[2] / "ssp" / "system.toml",
                          sorted(stage.glob("*.fmu")), tmp_path / "sources", ssp=ssp)
    ns = {"ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues"}

    def values(set_name):
        with zipfile.ZipFile(ssp) as z:
            root = ET.fromstring(z.read(f"resources/{set_name}.ssv"))
        return {p.get("name"): next(iter(p)).get("value")
                for p in root.iterfind(".//ssv:Parameter", ns)}
    robot, gains = values("robot"), values("controller_gains")
    assert [robot[f"robot.joint[{k}].parent"] for k in range(1, N + 1)] == [
        str(p) for p in tk.PARENT]
    assert robot["robot.ee.joint"] == str(tk.EE_JOINT)
    np.testing.assert_array_equal([float(gains[f"q0[{k}]"]) for k in range(1, N + 1)], tk.Q0)
    assert float(gains["Kq"]) == 25.0 and float(gains["Dq"]) == 10.0
    r = simulate(ssp, stop=3.0, record=["plant.q", "controller.e_p"])
    q = np.column_stack([r.column(f"plant.q[{k}]") for k in range(1, N + 1)])
    e_p = np.column_stack([r.column(f"controller.e_p[{k}]") for k in (1, 2, 3)])
    print(f"tree SSP: |e_p| max {np.abs(e_p).max():.2e} m, branch off q0 by "
          f"{np.abs(q[:, 7:] - tk.Q0[7:]).max():.2e} rad")
    assert np.ptp(q[:, :7], axis=0).max() > 1e-2  # the arm moves along the Table 4 motion
    # The chapter's arm on the chapter's base follows the Table 4 reference (gradient law) as
    # the serial arm does, within a few mm (its RMS over 20 s: 3.6 mm; 1.6 mm seen here at
    # most); the branch is pushed only by the base's motion and held by Kq, Dq (1.3 mrad seen):
    # 1 cm and 5 mrad bound them.
    assert np.abs(e_p).max() < 0.01
    assert np.abs(q[:, 7:] - tk.Q0[7:]).max() < 5e-3


@pytest.fixture(scope="module")
def dual_fmus(dist_dir, tmp_path_factory):
    """The dual arm of treekit (14 joints, ee on 7, ee2 on 14): plant and both controllers."""
    out = tmp_path_factory.mktemp("dual")
    values = tk.dual_values() | tk.array("q0", tk.DUAL_Q0)
    return {name: tk.write_dual(dist_dir, name, out, values)
            for name in ["plant", *CONTROLLERS]}


FROM_PLANT2 = ["ee2.r", "ee2.quat", "ee2.twist"]


@pytest.mark.parametrize("name", CONTROLLERS)
def test_the_second_task_follows_its_reference_below_the_first(dual_fmus, name):
    """--ee2 (DESIGN §18): the second end-effector's pose task stacked below the held target's.
    At one state its part of the command leaves the plant's ee acceleration unchanged (the
    first task's rows); in closed loop for 3 s the second hand reaches a reference 2 cm and
    0.1 rad off its start while the first holds its pose."""
    plant = started(dual_fmus["plant"], f"d_p_{name}")
    ctrls = [started(dual_fmus[name], f"d_c_{name}_{k}", {"ahat": pm.TARGET_PI} | extra)
             for k, extra in enumerate([{}, {"robot.ee2.joint": 0}])]
    try:
        out, out2 = plant.port(FROM_PLANT), plant.port(FROM_PLANT2)
        ee0 = plant.port(["ee.r", "ee.quat"]).get().copy()
        ee20 = plant.port(["ee2.r", "ee2.quat"]).get().copy()
        half = np.array([np.cos(0.05), np.sin(0.05), 0.0, 0.0])  # 0.1 rad about x
        w, v = ee20[3], ee20[4:7]
        quat2 = np.r_[half[0] * w - half[1:] @ v,
                      half[0] * v + w * half[1:] + np.cross(half[1:], v)]
        ref = np.concatenate([ee0, np.zeros(12)])
        ref2 = np.concatenate([ee20[:3] + [0.02, 0.0, -0.01], quat2, np.zeros(12)])
        for c in ctrls:
            c.port(["ref2.r", "ref2.quat", "ref2.twist", "ref2.acc"]).set(ref2)
            c.port(FROM_PLANT2).set(out2.get())
        with_ee2, without = (command(c, out.get(), ref) for c in ctrls)
        acc = []
        for qdd in (with_ee2, without):
            plant.port(["qdd_cmd"]).set(qdd)
            acc.append(plant.port(["ee.acc"]).get().copy())
        assert np.abs(with_ee2 - without).max() > 0.1
        np.testing.assert_allclose(acc[0], acc[1], rtol=0,
                                   atol=1e-9 * max(1.0, np.abs(acc[1]).max()))
        qdd = plant.port(["qdd_cmd"])
        drift = 0.0
        for k in range(3000):
            ctrls[0].port(FROM_PLANT2).set(out2.get())
            qdd.set(command(ctrls[0], out.get(), ref))
            plant.fmu.doStep(k * H, H)
            drift = max(drift, np.abs(plant.port(["ee.r"]).get() - ee0[:3]).max())
        r2, q2 = plant.port(["ee2.r"]).get(), plant.port(["ee2.quat"]).get()
    finally:
        for inst in [plant, *ctrls]:
            inst.close()
    err_r = np.abs(r2 - ref2[:3]).max()
    err_q = min(np.abs(q2 - ref2[3:7]).max(), np.abs(q2 + ref2[3:7]).max())
    print(f"{name}: ee2 error {err_r:.2e} m, quat {err_q:.2e}; ee drift {drift:.2e} m")
    # Kp2 = 10, Kv2 = 20 1/s: the pose error decays as e^-10t at least, 2 cm and 0.1 rad ->
    # ~1e-15 after 3 s with every direction to the second task; the 1 ms hold of the command
    # and the second task's pseudo-inverse below the first leave more (3e-14 m, 2e-8 in the
    # quaternion seen): 1e-6 bounds both. The first task: as the joint task above, only the
    # 1 ms hold reaches it: 1e-5 m.
    assert err_r < 1e-6 and err_q < 1e-6
    assert drift < 1e-5


@pytest.mark.parametrize(("param", "value", "expected"), [
    ("Kq", -1.0, "parameter Kq = -1 must be finite and >= 0"),
    ("Dq", -0.5, "parameter Dq = -0.5 must be finite and >= 0"),
    ("Kv2[2]", 0.0, "parameter Kv2[2] = 0 must be finite and > 0"),
    ("Kp2[6]", -3.0, "parameter Kp2[6] = -3 must be finite and > 0"),
    ("robot.ee2.joint", 15, "parameter robot.ee2.joint: 15 is not a joint (0 = none, 1..14"),
])
def test_bad_gains_of_the_tasks_are_errors_naming_them(dual_fmus, param, value, expected):
    from fmpy.fmi1 import FMICallException
    inst = Instance(dual_fmus["controller"], f"bad_{param}", {param: value})
    try:
        with pytest.raises(FMICallException):
            inst.fmu.exitInitializationMode()
        assert any(expected in m for _, _, m in inst.log), inst.log
    finally:
        inst.close()
