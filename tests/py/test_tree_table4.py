"""Baxter's two arms through the FMU set (DESIGN §18; docs/robots.md, "Robots with more than
one arm"): `freefloat fmus baxter.urdf --ee left_gripper --freeze head --out DIR` (14 joints,
the grippers' fingers frozen) and `freefloat table4 --ssp DIR --view` as a user runs them.

- The plant FMU, started at random states (joint angles and rates, base pose and twist), puts
  the end-effector where Pinocchio's free-flyer model of the same URDF (reduced with the same
  joints locked, the satellite and the plant's target added as the plant has them) puts it,
  and its momentum and kinetic energy (½ vᵀ M v: the mass matrix) are Pinocchio's. Tolerances:
  1e-12 m for the pose (a product of ~15 placements of entries <= 1 m, rounding a few 1e-16),
  1e-12 of the largest component for the momentum and of the energy for the energy (sums of
  20 bodies' terms of ~1e2, rounding ~1e-14 relative).
- Table 4 with the target in the left hand keeps the chapter's ordering none > gradient >
  composite, and the right arm's joints hold their q0 within RIGHT_ARM_BOUND (measured, see
  there).
"""

from __future__ import annotations

import json
from pathlib import Path

import clikit
import fmikit
import numpy as np
import pinocchio as pin
import pytest
import robotkit

from freefloat import DIST_DIR
from freefloat.robot.mount import DEFAULT_SATELLITE
from freefloat.robot.pipeline import plan

BAXTER = ("baxter_description/urdf/baxter.urdf", "left_gripper")
FREEZE = ("head",)
LAWS = ("none", "gradient", "composite")
#: The right arm's largest distance from its q0 (rad) over any law's 0 to 20 s run: measured,
#: not derived. The joint-space task (Kq 25 /s², Dq 10 /s) acts only in the null space of the
#: end-effector task, whose generalized Jacobian has right-arm columns (the arm moves the base,
#: the base the hand): while the hand accelerates, the right arm is pulled off q0 and brought
#: back. Measured 0.127 rad (7.3 deg, right_s1, the composite law; none and gradient 0.126),
#: back within 0.003 rad at 20 s; the bound is that with a margin of about 50 %.
RIGHT_ARM_BOUND = 0.2


def _baxter(folder):
    out = folder / "tree_baxter"
    argv = ["fmus", robotkit.share() / BAXTER[0], "--ee", BAXTER[1], "--out", out]
    argv += [a for link in FREEZE for a in ("--freeze", link)]
    r = clikit.run_cli(argv)
    assert r.returncode == 0, r.stderr
    t4 = clikit.run_cli(["table4", "--ssp", out, "--view", "--out", out / "table4",
                         "--no-progress"])
    assert t4.returncode == 0, t4.stderr
    return out, r.stdout, t4.stdout


@pytest.fixture(scope="module")
def baxter(shared):
    return shared.get("tree-baxter", (str(DIST_DIR),), lambda: _baxter(shared.folder))


@pytest.fixture(scope="module")
def planned():
    return plan(robotkit.share() / BAXTER[0], BAXTER[1], DIST_DIR, freeze=FREEZE)


def _oracle(planned, plant) -> pin.Model:
    """Pinocchio's reduced model of the URDF with the satellite on its root and the plant's
    target (its start values) on the end-effector frame."""
    from freefloat.robot.fmu_writer import start_values
    path = robotkit.share() / BAXTER[0]
    model = robotkit.oracle_on(path, planned.robot, DEFAULT_SATELLITE)
    six = start_values(plant, "target.inertia")
    tensor = np.array([[six[0], six[3], six[5]], [six[3], six[1], six[4]],
                       [six[5], six[4], six[2]]])
    target = pin.Inertia(float(start_values(plant, "target.mass")[0]),
                         np.asarray(start_values(plant, "target.com"), float), tensor)
    fid = model.getFrameId(BAXTER[1], pin.FrameType.BODY)
    model.appendBodyToJoint(model.frames[fid].parentJoint, target, model.frames[fid].placement)
    return model


def test_the_plant_fmu_is_pinocchios(baxter, planned, tmp_path):
    out, _, _ = baxter
    n = planned.robot.n
    assert n == 14
    model = _oracle(planned, out / "plant.fmu")
    data = model.createData()
    fid = model.getFrameId(BAXTER[1], pin.FrameType.BODY)
    unzipped = fmikit.extract_fmu(out / "plant.fmu", tmp_path / "plant")
    rng = np.random.default_rng(18)
    for k in range(3):
        q, qd = planned.arranged.q0 + rng.uniform(-0.5, 0.5, n), rng.uniform(-0.5, 0.5, n)
        quat = rng.normal(size=4)
        quat = quat / np.linalg.norm(quat) * np.sign(quat[0])
        r0, twist = rng.uniform(-1, 1, 3), rng.uniform(-0.2, 0.2, 6)
        params = {**{f"q0[{i + 1}]": q[i] for i in range(n)},
                  **{f"qd0[{i + 1}]": qd[i] for i in range(n)},
                  **{f"base.r0[{i + 1}]": r0[i] for i in range(3)},
                  **{f"base.quat0[{i + 1}]": quat[i] for i in range(4)},
                  **{f"base.twist0[{i + 1}]": twist[i] for i in range(6)}}
        probe = fmikit.Probe(unzipped, name=f"baxter{k}")
        try:
            probe.start(stop_time=1.0, **params)
            ee = np.array(probe.reals([f"ee.r[{i}]" for i in (1, 2, 3)]
                                      + [f"ee.quat[{i}]" for i in (1, 2, 3, 4)]))
            h = np.array(probe.reals([f"momentum[{i}]" for i in range(1, 7)]))
            energy = probe.real("kinetic_energy")
        finally:
            probe.free()
        base = pin.SE3(pin.Quaternion(quat[0], *quat[1:]).matrix(), r0)
        qp = robotkit.pin_configuration(model, base, q)
        v = np.concatenate([twist, qd])
        pin.framesForwardKinematics(model, data, qp)
        oMe = data.oMf[fid]
        np.testing.assert_allclose(ee[:3], oMe.translation, rtol=0, atol=1e-12)
        want = pin.Quaternion(oMe.rotation)
        want = np.array([want.w, want.x, want.y, want.z]) * np.sign(want.w * ee[3])
        np.testing.assert_allclose(ee[3:], want, rtol=0, atol=1e-12)
        pin.forwardKinematics(model, data, qp, v)
        h_pin = sum((data.oMi[i].act(model.inertias[i] * data.v[i])).vector
                    for i in range(1, model.njoints))
        np.testing.assert_allclose(h, h_pin, rtol=0, atol=1e-12 * np.abs(h_pin).max())
        m = robotkit.mass_matrix(model, qp)
        e_pin = 0.5 * v @ m @ v
        assert abs(energy - e_pin) <= 1e-12 * e_pin, (energy, e_pin)


def _right_arm_excursion(table4: Path, law: str, q0: np.ndarray) -> float:
    path = table4 / f"result_{law}.csv"
    names = path.read_text().split("\n", 1)[0].split(",")
    data = np.loadtxt(path, skiprows=1, delimiter=",")
    q = data[:, [names.index(f"plant.q[{i}]") for i in range(8, 15)]]
    return float(np.abs(q - q0[7:]).max())


def test_table4_keeps_the_ordering_and_the_right_arm_its_q0(baxter, planned):
    out, fmus_out, t4_out = baxter
    rms = json.loads((out / "table4" / "table4.json").read_text())
    assert list(rms) == list(LAWS), rms
    assert rms["none"] > rms["gradient"] > rms["composite"] > 0, rms
    excursion = {law: _right_arm_excursion(out / "table4", law, planned.arranged.q0)
                 for law in LAWS}
    print("Table 4:", rms, "right arm excursion (rad):", excursion)
    assert max(excursion.values()) <= RIGHT_ARM_BOUND, excursion
    assert min(excursion.values()) > 1e-3  # the right arm is a plant arm: the base moves it
    assert "14 joints, 7 from 'base' to 'left_gripper'" in fmus_out and t4_out.rstrip().endswith(
        "Ordering: none > gradient > composite (the chapter's).")


def test_the_runs_replay_moves_both_arms(baxter, planned, tmp_path):
    """table4 --view's page (robot from the runs' parameters: robot.joint[i].parent, robot.ee.joint
    as the plant had them) at two recorded frames: the left and the right wrist where the
    intake's forward kinematics puts them for that frame's recorded base pose and q (1e-8 m:
    the page's 10 digits, tests/py/test_tree_view.py), and both arms moved between them."""
    from browser import Chromium

    from freefloat.robot.geometry import Placement, quaternion_matrix
    out, _, _ = baxter
    path = out / "table4" / "result_none.csv"
    names = path.read_text().split("\n", 1)[0].split(",")
    data = np.loadtxt(path, skiprows=1, delimiter=",")

    def col(name: str, n: int) -> np.ndarray:
        return data[:, [names.index(f"{name}[{i}]") for i in range(1, n + 1)]]
    q, base_r, base_quat = col("plant.q", 14), col("plant.base.r", 3), col("plant.base.quat", 4)
    on = {d.name: d for d in planned.robot.drawing}
    seen = {}
    with Chromium(tmp_path / "chromium") as page:
        page.open(out / "table4" / "replay.html")
        assert page.evaluate("window.replay.runs")[0].endswith("none")
        for when in (0.0, 8.0):
            t = page.evaluate(f"window.replay.setTime({when})")
            row = int(np.argmin(np.abs(data[:, 0] - t)))
            assert abs(data[row, 0] - t) < 1e-9
            base = Placement(quaternion_matrix(base_quat[row]), base_r[row])
            frames, _ = planned.robot.forward_kinematics(q[row], base)
            bodies = [base.matrix()] + [f.matrix() for f in frames]
            for link in ("left_wrist", "right_wrist"):
                drawn = np.array(page.evaluate(f"window.replay.linkPose(0, '{link}')"))
                drawn = drawn.reshape(4, 4).T
                want = bodies[on[link].body] @ on[link].placement.matrix()
                np.testing.assert_allclose(drawn, want, rtol=0, atol=1e-8, err_msg=link)
                seen[link, when] = drawn[:3, 3]
        assert page.errors() == [] and page.requests_off_disk() == []
    for link in ("left_wrist", "right_wrist"):  # 8 s: the right arm is 0.08 rad off q0
        assert np.linalg.norm(seen[link, 8.0] - seen[link, 0.0]) > 5e-3, link


def test_an_open_loop_torque_run_is_pinocchios_forward_dynamics(baxter, planned):
    """The plant of Baxter's FMU set in the torque mode, 0.5 s under a torque on every one of
    its 14 joints (held over 10 ms segments, 10 plant steps each), from a moving start (joint
    rates and a base twist), against scipy's DOP853 integration of Pinocchio's forward dynamics
    (ABA) of the same URDF's free-flyer model (`_oracle`), segment by segment with the same
    piecewise-constant input; the plant's momentum stays constant (no base wrench)."""
    from fmikit import Instance
    from plant_harness import STATE_OUTPUTS, Oracle, ivp_zoh

    out, _, _ = baxter
    n = planned.robot.n
    h, seg, n_seg = 1e-3, 10, 50
    i = np.arange(n)
    taus = np.array([np.concatenate([np.zeros(6), 2.0 * np.sin(0.8 * (1 + 0.2 * i) * k * seg * h
                                                                 + i)])
                     for k in range(n_seg)])
    qd0 = 0.2 * np.cos(i)
    twist0 = np.array([0.01, -0.02, 0.015, 0.02, -0.01, 0.03])
    inst = Instance(out / "plant.fmu", "baxter_torque",
                    {"actuation": 2, "qd0": qd0, "base.twist0": twist0})
    try:
        inst.fmu.exitInitializationMode()
        u_tau, y, mom = inst.port(["tau"]), inst.port(STATE_OUTPUTS), inst.port(["momentum"])
        h0 = mom.get().copy()
        rows = [y.get().copy()]
        for k, tau in enumerate(taus):
            u_tau.set(tau[6:])
            for s in range(seg):
                inst.fmu.doStep((k * seg + s) * h, h)
            rows.append(y.get().copy())
        h1 = mom.get().copy()
    finally:
        inst.close()
    rows = np.array(rows)
    # (base.r, base.quat, base.twist, q, qd) -> the oracle's (p, quat, q, v_b, qd)
    fmu = np.concatenate([rows[:, 0:7], rows[:, 13:13 + n], rows[:, 7:13], rows[:, 13 + n:]],
                         axis=1)
    oracle = Oracle(_oracle(planned, out / "plant.fmu"))
    assert oracle.n == n
    ref = ivp_zoh(oracle.rhs_torque, fmu[0], taus, seg * h)
    err = np.abs(fmu - ref).max(axis=0)
    # Tolerance as test_plant_tree.py derives it: CVODE at rtol 1e-13 in the plant, DOP853 at
    # rtol 1e-12 / atol 1e-13 per segment, global errors ~1e-8 over such a run on O(1) states;
    # 1e-6 still fails for any wrong term: 1 % more mass on one link of the right arm moves
    # the state by 1e-3 over this run (measured 3e-9 as it is), and every joint moves by more
    # than 1e-3 rad (checked below: the torques reach every joint).
    assert err.max() < 1e-6, err.max()
    assert np.abs(ref[-1, 7:7 + n] - ref[0, 7:7 + n]).min() > 1e-3  # every joint moves
    assert np.abs(h0).max() > 1e-2
    np.testing.assert_allclose(h1, h0, rtol=0, atol=1e-12 * np.abs(h0).max())
