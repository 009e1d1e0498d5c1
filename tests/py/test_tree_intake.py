"""A URDF's tree as the intake reads it (DESIGN §18, freefloat/robot/tree.py), against
Pinocchio's free-flyer model of the same file (`buildModelFromUrdf(path, JointModelFreeFlyer())`).

Baxter of example-robot-data with both arms active (the head frozen with --freeze head, the
grippers' prismatic and mimic fingers frozen at zero by the intake): 14 joints numbered as
Pinocchio numbers them, each joint's parent Pinocchio's, every frame of the URDF where
Pinocchio's full model puts it, the mass matrix and the momentum of the intake's numbers (rebuilt
as a Pinocchio model, robotkit.from_robot) those of Pinocchio's model reduced with the same
joints locked at zero. Tolerances: those of test_robot_urdf.py (1e-12 m for the kinematics, a
product of ~15 placements of entries <= 1 m agreeing to a few 1e-16; 1e-12 of the largest
entry for the mass matrix and the momentum). Then the trees the intake refuses, each in one line
naming the joint, and the serial robots, which stay as they were (no tree parameter written)."""

from __future__ import annotations

import math
import zipfile

import numpy as np
import pinocchio as pin
import pytest
import robotkit
from test_robot_bad_urdf import INERTIAL, LIMIT, chain_urdf

from freefloat.errors import UrdfError
from freefloat.robot.geometry import Placement
from freefloat.robot.mount import DEFAULT_SATELLITE, mount
from freefloat.robot.read import read_urdf
from freefloat.robot.search import chain_of, ee_condition, ee_jacobian
from freefloat.robot.tree import off_chain_branches, reduce_tree

BAXTER = ("baxter_description/urdf/baxter.urdf", "left_gripper")
LEFT = ["left_s0", "left_s1", "left_e0", "left_e1", "left_w0", "left_w1", "left_w2"]
RIGHT = [name.replace("left", "right") for name in LEFT]


@pytest.fixture(scope="module")
def baxter():
    path = robotkit.share() / BAXTER[0]
    robot = mount(reduce_tree(read_urdf(path), BAXTER[1], freeze=["head"]), DEFAULT_SATELLITE)
    return path, robot


def test_baxters_joints_and_parents_are_pinocchios(baxter):
    path, robot = baxter
    assert [j.name for j in robot.joints] == LEFT + RIGHT
    oracle = robotkit.oracle_on(path, robot, DEFAULT_SATELLITE)
    assert list(oracle.names[2:]) == LEFT + RIGHT
    # Pinocchio's joint k + 1 is ours k (its joint 1 the free flyer, our base 0).
    assert robot.tree == tuple(oracle.parents[k + 2] - 1 for k in range(robot.n))
    assert robot.tree == (0, 1, 2, 3, 4, 5, 6, 0, 8, 9, 10, 11, 12, 13) and robot.ee_number == 7
    p = robot.parameters()
    assert [p[f"robot.joint[{i}].parent"] for i in range(1, 15)] == list(robot.tree)
    assert p["robot.ee.joint"] == 7 and all(isinstance(p[f"robot.joint[{i}].parent"], int)
                                            for i in range(1, 15))
    frozen = [n for n in robot.notices if "frozen at zero" in n]
    assert len(frozen) == 5 and any("'head_pan', --freeze head" in n for n in frozen), frozen
    assert any("'l_gripper_r_finger_joint', it mimics joint 'l_gripper_l_finger_joint'" in n
               for n in frozen), frozen


def test_baxters_frames_mass_matrix_and_momentum_are_pinocchios(baxter, tmp_path):
    path, robot = baxter
    robotkit.assert_pinocchios(path, robot, DEFAULT_SATELLITE, tmp_path)  # joints, ee, M
    oracle = robotkit.oracle_on(path, robot, DEFAULT_SATELLITE)
    ours = robotkit.from_robot(robot)
    full = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
    d_oracle, d_ours, d_full = oracle.createData(), ours.createData(), full.createData()
    rng = np.random.default_rng(33)
    for _ in range(3):
        base = pin.SE3(pin.Quaternion(rng.normal(size=4)).normalized().matrix(),
                       rng.uniform(-1, 1, 3))
        q = rng.uniform(-math.pi, math.pi, robot.n)
        v = rng.normal(size=6 + robot.n)
        # Every URDF link (the drawing's placements on their bodies) where the full model puts
        # it, the head and the fingers at zero.
        qf = pin.neutral(full)
        qf[:7] = pin.SE3ToXYZQUAT(base)
        for j, angle in zip(robot.joints, q):
            qf[full.joints[full.getJointId(j.name)].idx_q] = angle
        pin.framesForwardKinematics(full, d_full, qf)
        frames, _ = robot.forward_kinematics(q, Placement(base.rotation, base.translation))
        bodies = [base.homogeneous] + [f.matrix() for f in frames]
        for d in robot.drawing:
            world = bodies[d.body] @ d.placement.matrix()
            fid = full.getFrameId(d.name, pin.FrameType.BODY)
            np.testing.assert_allclose(world, d_full.oMf[fid].homogeneous, rtol=0, atol=1e-12,
                                       err_msg=d.name)
        # The momentum (about the world origin, world axes) of the same velocity.
        h = []
        for model, data in ((oracle, d_oracle), (ours, d_ours)):
            qp = robotkit.pin_configuration(model, base, q)
            pin.forwardKinematics(model, data, qp, v)
            h.append(sum((data.oMi[k].act(model.inertias[k] * data.v[k])).vector
                         for k in range(1, model.njoints)))
        np.testing.assert_allclose(h[1], h[0], rtol=0, atol=1e-12 * np.abs(h[0]).max())


def test_the_q0_search_runs_over_the_ee_chain(baxter):
    """The ee Jacobian's columns off the chain (the right arm) are zero; its condition is the
    chain's, the serial arm's of chain_of."""
    _, robot = baxter
    q = np.radians(np.linspace(-40, 40, robot.n))
    jac = ee_jacobian(robot, q)
    assert np.all(jac[:, 7:] == 0) and np.all(np.abs(jac[:, :7]).sum(axis=0) > 0)
    chain = chain_of(robot)
    assert chain.serial and [j.name for j in chain.joints] == LEFT
    np.testing.assert_array_equal(ee_jacobian(chain, q[:7]), jac[:, :7])
    assert math.isfinite(ee_condition(robot, q))


def _branchy(n_branch: int) -> str:
    """chain_urdf's 7-joint arm with a serial branch of n_branch revolute joints off l2."""
    parts, parent = [], "l2"
    for k in range(1, n_branch + 1):
        parts.append(f'<joint name="b{k}" type="revolute"><parent link="{parent}"/>'
                     f'<child link="s{k}"/><origin xyz="0 0.1 0"/><axis xyz="1 0 0"/>{LIMIT}'
                     f'</joint><link name="s{k}">{INERTIAL}</link>')
        parent = f"s{k}"
    return chain_urdf(n=7, extra="".join(parts))


@pytest.mark.parametrize("text, expected", [
    (_branchy(18), "robot.urdf: 25 joints: at most 24 are supported (give --freeze LINK for "
                   "some of the branches off the chain: s1 (18 joints))"),
    (chain_urdf(extra='<joint name="x_to_y" type="fixed"><parent link="x"/><child link="y"/>'
                      '</joint><joint name="y_to_x" type="fixed"><parent link="y"/>'
                      '<child link="x"/></joint><link name="x"/><link name="y"/>'),
     "joint 'y_to_x' closes a loop (its link 'x' is not connected to the root link 'l0')"),
    (chain_urdf(extra=f'<joint name="stray" type="revolute"><parent link="nowhere"/>'
                      f'<child link="s"/>{LIMIT}</joint><link name="s"/>'),
     "robot.urdf: joint 'stray': names link 'nowhere', which is not defined"),
])
def test_bad_trees_are_refused_in_one_line(tmp_path, text, expected):
    path = tmp_path / "robot.urdf"
    path.write_text(text)
    with pytest.raises(UrdfError) as err:
        reduce_tree(read_urdf(path), "tool")
    assert expected in str(err.value) and "\n" not in str(err.value), str(err.value)


def test_a_tree_of_24_joints_is_taken_and_freeze_folds_a_branch(tmp_path):
    path = tmp_path / "robot.urdf"
    path.write_text(_branchy(17))
    model = read_urdf(path)
    robot = reduce_tree(model, "tool")
    assert robot.n == 24 and robot.tree[2:5] == (2, 3, 4)  # b1 (sorted before j3) on l2
    assert off_chain_branches(model, "tool") == ["s1"]
    folded = reduce_tree(model, "tool", freeze=off_chain_branches(model, "tool"))
    assert folded.serial and [j.name for j in folded.joints] == [f"j{k}" for k in range(1, 8)]


@pytest.mark.parametrize("name", sorted(robotkit.SHIPPED))
def test_the_shipped_arms_stay_serial_and_write_no_tree(name):
    """chapter.urdf, the Panda, the UR5 (no branch but the Panda's fingers, frozen as
    prismatic): the serial chain, whose parameters are those of the FMUs before DESIGN §18."""
    path, ee, n = robotkit.SHIPPED[name]
    robot = reduce_tree(read_urdf(path), ee)
    assert robot.serial and robot.n == n and robot.parents == () and robot.ee_joint == 0
    assert not [k for k in robot.parameters() if k.endswith(".parent") or k == "robot.ee.joint"]


def test_the_shipped_arms_fmus_have_no_tree_line(panda_set):
    out, _ = panda_set
    for fmu in ("plant", "controller", "controller_gj"):
        with zipfile.ZipFile(out / f"{fmu}.fmu") as z:
            text = z.read("resources/parameters.txt").decode()
        assert "robot.joint[1].xyz[1] " in text and ".parent " not in text, fmu
        assert "robot.ee.joint " not in text, fmu
        assert ("\nq0[1] " in text) == (fmu == "plant"), fmu  # the controllers' q0: a tree's


def test_baxters_q0_and_the_controllers_rest_pose(baxter):
    """The left arm's q0 found over its chain (condition below GOOD_COND along the motion), the
    right arm at the middle of its ranges; the controllers get it as q0[1..14], the plant too."""
    from freefloat.robot.arrange import arrange
    from freefloat.robot.search import GOOD_COND, search_limits
    _, robot = baxter
    a = arrange(robot, None, np.array([0.0, 0.0, 0.5]))
    lo, hi = search_limits(robot)
    np.testing.assert_array_equal(a.configuration.q0_deg[7:], np.round(0.5 * (lo + hi), 1)[7:])
    assert ee_condition(robot, a.q0) <= GOOD_COND, a.configuration.how
    for fmu in ("plant", "controller", "controller_gj"):
        assert [a.values[fmu][f"q0[{k}]"] for k in range(1, 15)] == list(a.q0), fmu
    assert a.values["controller"]["robot.ee.joint"] == 7
