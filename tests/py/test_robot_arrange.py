"""freefloat.robot.arrange and the reader's end-effector offset: a satellite mount, q0, and
the Table 4 motion's parameters, each against an independent computation (Pinocchio, or the
numbers the FMUs already carry)."""

from __future__ import annotations

import math

import clikit
import fmikit
import numpy as np
import pinocchio as pin
import pytest
import robotkit
from robotkit import SHIPPED

from freefloat.errors import UrdfError
from freefloat.robot import read_robot
from freefloat.robot.arrange import initial_configuration, trajectory_parameters
from freefloat.robot.geometry import Placement, quaternion_wxyz, urdf_rpy_matrix
from freefloat.robot.model import Body
from freefloat.robot.mount import CHAPTER_BASE, on_satellite


def test_ee_offset_is_the_fixed_joint_it_replaces():
    """link7 with the offset (0, 0, 0.15) is the chapter's ee link on its fixed joint."""
    path, ee, _ = SHIPPED["chapter"]
    a = read_robot(path, ee)
    b = read_robot(path, "link7", Placement(np.eye(3), np.array([0.0, 0.0, 0.15])))
    np.testing.assert_array_equal(a.ee_xyz, b.ee_xyz)
    np.testing.assert_array_equal(a.ee_rpy, b.ee_rpy)
    assert a.parameters() == b.parameters()


def test_mounted_arm_is_pinocchios_with_the_satellite_in_the_root():
    """An arm on a satellite: the same kinematics moved by the mount, and the mass matrix of
    Pinocchio's URDF model whose root body also carries the satellite (the root-link frame
    then being the free-flyer's, the generalized velocities differ by the mount's adjoint)."""
    path, ee, _ = SHIPPED["ur5"]
    robot = read_robot(path, ee)
    mount = Placement(urdf_rpy_matrix(np.radians([10.0, -20.0, 30.0])), np.array([0.3, -0.1, 0.5]))
    sat = Body(120.0, np.array([0.01, -0.02, 0.03]), np.array([15.0, 17.0, 19.0, 0.1, -0.2, 0.3]))
    mounted = on_satellite(robot, sat, mount)
    assert mounted.base.mass == pytest.approx(120.0 + robot.base.mass, rel=1e-15)
    rng = np.random.default_rng(5)
    model = robotkit.oracle(path, robot)
    xx, yy, zz, xy, yz, xz = sat.inertia
    tensor = np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
    rMs = pin.SE3(mount.R, mount.p).inverse()
    model.inertias[1] = model.inertias[1] + rMs.act(pin.Inertia(sat.mass, sat.com, tensor))
    ours = robotkit.from_robot(mounted)
    for _ in range(3):
        q = rng.uniform(-math.pi, math.pi, robot.n)
        _, ee_m = mounted.forward_kinematics(q)
        _, ee_r = robot.forward_kinematics(q)
        np.testing.assert_allclose(ee_m.matrix(), (mount * ee_r).matrix(), rtol=0, atol=1e-12)
        # The root's twist is Ad(rMs) times the satellite's: with T = blockdiag(Ad(rMs), 1)
        # the kinetic energy v^T M v is the same for M_sat = T^T M_root T.
        t = np.eye(6 + robot.n)
        t[:6, :6] = rMs.toActionMatrix()
        m_root = robotkit.mass_matrix(model, robotkit.pin_configuration(model, pin.SE3(
            mount.R, mount.p), q))
        m_sat = robotkit.mass_matrix(ours, robotkit.pin_configuration(ours, pin.SE3.Identity(), q))
        np.testing.assert_allclose(m_sat, t.T @ m_root @ t, rtol=0,
                                   atol=1e-12 * np.abs(m_sat).max())


def test_quaternion_is_pinocchios():
    rng = np.random.default_rng(9)
    for _ in range(50):
        r = pin.Quaternion(rng.normal(size=4)).normalized().matrix()
        q = pin.Quaternion(r)
        want = np.array([q.w, q.x, q.y, q.z]) * (1 if q.w >= 0 else -1)
        np.testing.assert_allclose(quaternion_wxyz(r), want, rtol=0, atol=1e-15)


def test_chapter_motion_is_the_trajectory_fmus_defaults(dist_fmu):
    """p0, quat0, u of the chapter at its q0, to 6 decimals, are the trajectory FMU's compiled
    defaults (DESIGN §2 and §7): bit for bit, so the chapter's generated set runs as dist/."""
    path, ee, _ = SHIPPED["chapter"]
    robot = read_robot(path, ee)
    ours = trajectory_parameters(robot, initial_configuration(robot).q0, np.array([0, 0, 0.5]))
    starts = {v.name: float(v.start) for v in
              fmikit.model_description(dist_fmu("trajectory")).modelVariables
              if v.start is not None and v.type == "Real"}  # the motion's are Reals
    assert ours == {name: starts[name] for name in ours}


@pytest.mark.parametrize("q0, message", [
    ([0.0] * 7, "is singular: the end-effector Jacobian's condition number is"),
    ([0, 0, 0, 400, 0, 0, 0], "--q0 of joint 'joint4' (400 deg) is outside its limits"),
    ([1.0] * 6, "--q0 has 6 angles, the robot 7 joints"),
])
def test_bad_q0(q0, message):
    path, ee, _ = SHIPPED["chapter"]
    with pytest.raises(UrdfError) as err:
        initial_configuration(read_robot(path, ee), q0)
    assert message in str(err.value) and str(err.value).startswith("chapter.urdf: ")


def test_default_q0_of_an_arm_whose_limits_exclude_the_chapters():
    """The Panda's joint 4 must stay below -4 deg: the chapter's 81 deg does not fit, so the
    search goes on (the middle of each range, then its points): the q0 found is inside each
    range less its margin, on the 0.1 deg grid, and well conditioned at q0."""
    from freefloat.robot.search import GOOD_COND, MARGIN, condition, ee_jacobian
    path, ee, _ = SHIPPED["panda"]
    robot = on_satellite(read_robot(path, ee), CHAPTER_BASE)
    c = initial_configuration(robot)
    assert "chapter" not in c.how, c.how
    np.testing.assert_array_equal(c.q0, c.q0_deg * (np.pi / 180))
    np.testing.assert_array_equal(c.q0_deg, np.round(c.q0_deg, 1))
    for j, q in zip(robot.joints, c.q0):
        margin = MARGIN * (j.limit.upper - j.limit.lower) - 1e-9  # the 0.1 deg rounding inside
        assert j.limit.lower + margin <= q <= j.limit.upper - margin, (j.name, q)
    assert condition(ee_jacobian(robot, c.q0)) <= GOOD_COND


@pytest.mark.parametrize("args", [["--ee-xyz", "1,2"], ["--base-inertia", "1,2,3,4"],
                                  ["--q0", "a,b"], ["--base-mass", "-3"]])
def test_bad_option_values_are_usage_errors(tmp_path, args):
    path, ee, _ = SHIPPED["chapter"]
    r = clikit.run_cli(["fmus", str(path), "--ee", ee, "--out", str(tmp_path), *args])
    assert r.returncode == 2 and r.stderr.count("\n") == 1, r.stderr
    assert not any(tmp_path.iterdir())
