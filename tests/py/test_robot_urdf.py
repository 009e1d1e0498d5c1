"""The URDF reader (freefloat.robot) against Pinocchio's URDF parser, on the shipped robots.

Pinocchio reads the same file (``buildModelFromUrdf`` with a free-flyer root, the joints off the
chain locked at zero by ``buildReducedModel``); the reader's numbers, rebuilt as a model of
revolute-z joints, must give the same joint positions and axes, the same end-effector pose and
the same mass matrix. Tolerances: the kinematics is a product of at most ~15 placements of
entries <= 1 m, so both sides agree to a few 1e-16 m; 1e-12 m leaves room for the axis
re-expression's rounding. The mass matrix entries reach ~1e3 (base mass and arm inertias about
the world origin): 1e-12 relative to its largest entry is a hundred times rounding.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
import robotkit
from robotkit import SHIPPED

from freefloat.robot import read_robot
from freefloat.robot.geometry import Placement

RNG_SEED = 20


def _configurations(n: int, count: int = 4):
    rng = np.random.default_rng(RNG_SEED)
    yield pin.SE3.Identity(), np.zeros(n)
    for _ in range(count):
        base = pin.SE3(pin.Quaternion(rng.normal(size=4)).normalized().matrix(),
                       rng.uniform(-1, 1, 3))
        yield base, rng.uniform(-math.pi, math.pi, n)


@pytest.fixture(scope="module", params=sorted(SHIPPED))
def shipped(request):
    path, ee, n = SHIPPED[request.param]
    robot = read_robot(path, ee)
    return path, robot, robotkit.oracle(path, robot)


def test_joint_count_and_names(shipped):
    path, robot, model = shipped
    assert robot.n == SHIPPED[robot.name][2]
    assert [j.name for j in robot.joints] == list(model.names[2:])


def test_forward_kinematics_of_every_joint_and_the_ee(shipped):
    path, robot, model = shipped
    data = model.createData()
    fid = model.getFrameId(robot.ee_link)
    for base, q in _configurations(robot.n):
        qp = robotkit.pin_configuration(model, base, q)
        pin.computeJointJacobians(model, data, qp)
        pin.updateFramePlacements(model, data)
        frames, ee = robot.forward_kinematics(q, Placement(base.rotation, base.translation))
        for k, frame in enumerate(frames):
            jid = k + 2
            np.testing.assert_allclose(frame.p, data.oMi[jid].translation, rtol=0, atol=1e-12)
            # The joint's axis in the world: its world Jacobian column's angular part.
            axis = pin.getJointJacobian(model, data, jid, pin.WORLD)[3:, model.joints[jid].idx_v]
            np.testing.assert_allclose(frame.R[:, 2], axis, rtol=0, atol=1e-12)
        np.testing.assert_allclose(ee.matrix(), data.oMf[fid].homogeneous, rtol=0, atol=1e-12)


def test_mass_matrix(shipped):
    path, robot, model = shipped
    ours = robotkit.from_robot(robot)
    for base, q in _configurations(robot.n):
        m_pin = robotkit.mass_matrix(model, robotkit.pin_configuration(model, base, q))
        m_ours = robotkit.mass_matrix(ours, robotkit.pin_configuration(ours, base, q))
        np.testing.assert_allclose(m_ours, m_pin, rtol=0, atol=1e-12 * np.abs(m_pin).max())


def test_limits_as_pinocchio_reads_them(shipped):
    """Pinocchio keeps an absent bound as the largest double, the reader as infinity."""
    path, robot, model = shipped
    joints = [model.joints[k + 2] for k in range(robot.n)]
    iv, iq = [j.idx_v for j in joints], [j.idx_q for j in joints]

    def ours(field):
        big = np.finfo(float).max
        return np.clip([getattr(j.limit, field) for j in robot.joints], -big, big)
    np.testing.assert_array_equal(ours("effort"), model.effortLimit[iv])
    np.testing.assert_array_equal(ours("velocity"), model.velocityLimit[iv])
    np.testing.assert_array_equal(ours("lower"), model.lowerPositionLimit[iq])
    np.testing.assert_array_equal(ours("upper"), model.upperPositionLimit[iq])


def test_off_chain_links_are_noticed_once_each():
    path, ee, _ = SHIPPED["panda"]
    notices = read_robot(path, ee).notices
    assert len(notices) == 2, notices
    for finger in ("panda_leftfinger", "panda_rightfinger"):
        [line] = [n for n in notices if f"'{finger}'" in n]
        assert "frozen at zero (prismatic joint" in line and "0.015 kg" in line
        assert "panda_joint7" in line and "\n" not in line
    path, ee, _ = SHIPPED["chapter"]
    assert read_robot(path, ee).notices == ()


def test_shipped_third_party_files_are_the_packages():
    """robots/ holds example-robot-data's files unchanged (the licence files beside them)."""
    from importlib.metadata import distribution
    share = distribution("example-robot-data").locate_file(
        "cmeel.prefix/share/example-robot-data/robots")
    pairs = [("panda/panda.urdf", "panda_description/urdf/panda.urdf"),
             ("panda/LICENSE", "panda_description/LICENSE"),
             ("ur5/ur5_robot.urdf", "ur_description/urdf/ur5_robot.urdf")]
    for ours, theirs in pairs:
        assert (robotkit.ROBOTS / ours).read_bytes() == (share / theirs).read_bytes(), ours
