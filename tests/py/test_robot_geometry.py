"""freefloat.robot.geometry against independent formulas: scipy's Rotation and Pinocchio's
rpy, SE3 and Inertia (oracles, not our code).

Tolerances: each formula is a handful of products of numbers of size <= 1 (rotations) or of the
inputs' size (placements, inertias), so two correct routes agree to a few units of the last
place, ~1e-16 relative; 1e-14 (about 50 ulp) leaves room for the different operation orders and
still fails on any wrong sign, axis or convention (errors of order 1).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from scipy.spatial.transform import Rotation

from freefloat.robot.geometry import (
    Inertia,
    Placement,
    axis_angle_matrix,
    axis_to_z,
    forward_kinematics,
    inertia_six,
    inertia_tensor,
    matrix_to_rpy,
    quaternion_matrix,
    quaternion_wxyz,
    rpy_matrix,
    rz,
    urdf_rpy_matrix,
)

TOL = 1e-14
RNG = np.random.default_rng(20240611)
ANGLES = [RNG.uniform(-np.pi, np.pi, 3) for _ in range(50)] + [
    np.array([0.3, np.pi / 2, -0.4]), np.array([0.3, -np.pi / 2, 0.4]), np.zeros(3)]


@pytest.mark.parametrize("rpy", ANGLES[:12] + ANGLES[-3:])
def test_rpy_conventions_are_scipys_and_pinocchios(rpy):
    """The FMUs' rpy is intrinsic X-Y-Z (Rx Ry Rz); URDF's is Pinocchio's rpyToMatrix, i.e.
    extrinsic x-y-z (Rz Ry Rx)."""
    np.testing.assert_allclose(rpy_matrix(rpy), Rotation.from_euler("XYZ", rpy).as_matrix(),
                               rtol=0, atol=TOL)
    np.testing.assert_allclose(urdf_rpy_matrix(rpy), pin.rpy.rpyToMatrix(*rpy), rtol=0, atol=TOL)
    np.testing.assert_allclose(urdf_rpy_matrix(rpy), Rotation.from_euler("xyz", rpy).as_matrix(),
                               rtol=0, atol=TOL)


@pytest.mark.parametrize("rpy", ANGLES)
def test_matrix_to_rpy_inverts_rpy_matrix(rpy):
    """Round trip through the angles; at the gimbal lock (pitch +-pi/2) only the rotation is
    defined, so the matrices are compared, to a few ulp of the trigonometric functions."""
    r = rpy_matrix(rpy)
    back = matrix_to_rpy(r)
    assert -np.pi / 2 <= back[1] <= np.pi / 2
    np.testing.assert_allclose(rpy_matrix(back), r, rtol=0, atol=TOL)


@pytest.mark.parametrize("k", range(12))
def test_quaternions_are_scipys(k):
    """(w, x, y, z) with w >= 0 both ways; scipy writes (x, y, z, w)."""
    r = Rotation.from_euler("XYZ", ANGLES[k]).as_matrix()
    want = Rotation.from_matrix(r).as_quat()
    want = np.array([want[3], *want[:3]]) * (1 if want[3] >= 0 else -1)
    np.testing.assert_allclose(quaternion_wxyz(r), want, rtol=0, atol=TOL)
    # quaternion_matrix normalizes: a quaternion off unit length by 1e-9 gives the same rotation
    np.testing.assert_allclose(quaternion_matrix(want * (1 + 1e-9)), r, rtol=0, atol=TOL)


def test_axis_rotations_are_scipys_rotvec():
    for _ in range(10):
        axis = RNG.normal(size=3)
        axis /= np.linalg.norm(axis)
        angle = RNG.uniform(-np.pi, np.pi)
        np.testing.assert_allclose(axis_angle_matrix(axis, angle),
                                   Rotation.from_rotvec(axis * angle).as_matrix(),
                                   rtol=0, atol=TOL)
        r = axis_to_z(axis)
        np.testing.assert_allclose(r @ [0.0, 0.0, 1.0], axis, rtol=0, atol=TOL)
        np.testing.assert_allclose(r.T @ r, np.eye(3), rtol=0, atol=TOL)
        assert np.linalg.det(r) == pytest.approx(1.0, abs=TOL)
    # about z the joint's rotation is rz itself, bit for bit (the FMUs' joints)
    assert np.array_equal(axis_angle_matrix(np.array([0.0, 0.0, 1.0]), 0.7), rz(0.7))
    # the exact axes give exact integer matrices
    for axis in np.vstack([np.eye(3), -np.eye(3)]):
        r = axis_to_z(axis)
        assert set(np.unique(r)) <= {-1.0, 0.0, 1.0} and np.array_equal(r[:, 2], axis)


def random_placement() -> Placement:
    return Placement.of_rpy(RNG.uniform(-1, 1, 3), RNG.uniform(-np.pi, np.pi, 3))


def test_placements_compose_and_invert_as_pinocchios_se3():
    a, b = random_placement(), random_placement()
    pa, pb = pin.SE3(a.R, a.p), pin.SE3(b.R, b.p)
    np.testing.assert_allclose((a * b).matrix(), (pa * pb).homogeneous, rtol=0, atol=TOL)
    np.testing.assert_allclose(a.inverse().matrix(), pa.inverse().homogeneous, rtol=0, atol=TOL)
    assert np.array_equal(Placement.of_matrix(a.matrix()).matrix(), a.matrix())
    u = Placement.of_urdf_rpy([0.1, 0.2, 0.3], [0.4, 0.5, 0.6])
    np.testing.assert_allclose(u.matrix(), pin.SE3(pin.rpy.rpyToMatrix(0.4, 0.5, 0.6),
                                                   np.array([0.1, 0.2, 0.3])).homogeneous,
                               rtol=0, atol=TOL)


def test_forward_kinematics_is_pinocchios_revolute_z_chain():
    """Seven revolute-z joints, random frames and angles: every joint frame and the ee equal
    Pinocchio's forwardKinematics on the same model (lengths ~1 m, so the same 1e-14 m)."""
    joints = [random_placement() for _ in range(7)]
    ee = random_placement()
    base = random_placement()
    q = RNG.uniform(-np.pi, np.pi, 7)
    model = pin.Model()
    parent = 0
    for k, j in enumerate(joints):
        parent = model.addJoint(parent, pin.JointModelRZ(), pin.SE3(j.R, j.p), f"j{k}")
    data = model.createData()
    pin.forwardKinematics(model, data, q)
    frames, end = forward_kinematics(joints, q, ee, base)
    pbase = pin.SE3(base.R, base.p)
    for k, f in enumerate(frames):
        np.testing.assert_allclose(f.matrix(), (pbase * data.oMi[k + 1]).homogeneous,
                                   rtol=0, atol=TOL)
    np.testing.assert_allclose(end.matrix(), (pbase * data.oMi[7] * pin.SE3(ee.R, ee.p))
                               .homogeneous, rtol=0, atol=TOL)
    # a general axis: the same chain with z axes given explicitly is the same numbers
    again, _ = forward_kinematics(joints, q, ee, base, [np.array([0.0, 0.0, 1.0])] * 7)
    assert all(np.array_equal(a.matrix(), b.matrix()) for a, b in zip(frames, again))


def test_inertias_move_and_lump_as_pinocchios():
    """Inertia.moved is Pinocchio's SE3.act on an Inertia, Inertia + Inertia its sum (both
    about the combined CoM); the six-vector is the FMUs' (xx, yy, zz, xy, yz, xz). Inertias
    of ~1 kg m2: the same 1e-14 tolerance."""
    six = np.array([1.0, 1.2, 1.4, 0.05, -0.03, 0.02])
    t = inertia_tensor(six)
    assert np.array_equal(inertia_six(t), six) and np.array_equal(t, t.T)
    assert t[0, 1] == 0.05 and t[1, 2] == -0.03 and t[0, 2] == 0.02
    a = Inertia(2.0, np.array([0.1, -0.2, 0.3]), t)
    b = Inertia(0.5, np.array([-0.4, 0.1, 0.0]), inertia_tensor([0.2, 0.3, 0.25, 0, 0, 0]))
    pa, pb = (pin.Inertia(i.mass, i.com, i.tensor) for i in (a, b))
    m = random_placement()
    moved = a.moved(m)
    want = pin.SE3(m.R, m.p).act(pa)
    np.testing.assert_allclose(moved.com, want.lever, rtol=0, atol=TOL)
    np.testing.assert_allclose(moved.tensor, want.inertia, rtol=0, atol=TOL)
    both = a + b
    want = pa + pb
    assert both.mass == want.mass
    np.testing.assert_allclose(both.com, want.lever, rtol=0, atol=TOL)
    np.testing.assert_allclose(both.tensor, want.inertia, rtol=0, atol=TOL)
    np.testing.assert_array_equal(both.six(), inertia_six(both.tensor))
