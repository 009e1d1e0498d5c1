"""The geometry of robots, once: rotations, placements, quaternions, inertias, the chain's
forward kinematics (numpy only). The URDF reader, the FMU set of `freefloat fmus`, the command
line and the replay all compute with these, so that one formula gives every copy of a number.

Two roll-pitch-yaw conventions meet here: URDF's ``rpy`` is R = Rz(yaw) Ry(pitch) Rx(roll)
(fixed axes x, y, z), the FMUs' (DESIGN §2) is R = Rx(roll) Ry(pitch) Rz(yaw). A placement is
a pair (R, p) that maps child coordinates into parent ones: x_parent = R x_child + p; as a 4 x 4
homogeneous matrix it is [[R, p], [0, 1]]. A quaternion is (w, x, y, z), w the scalar. An
inertia tensor travels between the FMUs' parameters as six numbers (I_xx, I_yy, I_zz, I_xy,
I_yz, I_xz).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np


def _rot(axis: int, angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    i, j = ((1, 2), (2, 0), (0, 1))[axis]  # cyclic order: Ry turns z towards x
    r = np.eye(3)
    r[i, i], r[i, j], r[j, i], r[j, j] = c, -s, s, c
    return r


def urdf_rpy_matrix(rpy: np.ndarray) -> np.ndarray:
    """URDF's R = Rz(yaw) Ry(pitch) Rx(roll), radians."""
    return _rot(2, rpy[2]) @ _rot(1, rpy[1]) @ _rot(0, rpy[0])


def rpy_matrix(rpy: np.ndarray) -> np.ndarray:
    """The FMUs' R = Rx(roll) Ry(pitch) Rz(yaw), radians (DESIGN §2)."""
    return _rot(0, rpy[0]) @ _rot(1, rpy[1]) @ _rot(2, rpy[2])


def matrix_to_rpy(r: np.ndarray) -> np.ndarray:
    """(roll, pitch, yaw) with rpy_matrix(rpy) = r (pitch in [-pi/2, pi/2]).

    R = Rx(a) Ry(b) Rz(c) has R[0,2] = sin b, R[1,2] = -sin a cos b, R[2,2] = cos a cos b,
    R[0,1] = -cos b sin c, R[0,0] = cos b cos c. At cos b = 0 only a + c (or a - c) is defined:
    c is then taken as 0.
    """
    cb = np.hypot(r[0, 0], r[0, 1])
    b = np.arctan2(r[0, 2], cb)
    if cb < 1e-12:
        # Gimbal lock: Rx(a) Ry(+-pi/2) with c = 0; a from the second column.
        return np.array([np.arctan2(r[2, 1], r[1, 1]), b, 0.0]) + 0.0
    # + 0.0 turns the -0.0 that arctan2 returns for an exact zero into 0.0.
    return np.array([np.arctan2(-r[1, 2], r[2, 2]), b, np.arctan2(-r[0, 1], r[0, 0])]) + 0.0


def rz(angle: float) -> np.ndarray:
    """A revolute-z joint's rotation (DESIGN §13: every joint of the FMUs turns about its z)."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def _skew(k: np.ndarray) -> np.ndarray:
    return np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])


def axis_angle_matrix(axis: np.ndarray, angle: float) -> np.ndarray:
    """The rotation by ``angle`` (rad) about the unit vector ``axis`` (Rodrigues); about z
    exactly, :func:`rz` (the FMUs' joints, whose frames are built so)."""
    axis = np.asarray(axis, dtype=float)
    if tuple(axis) == (0.0, 0.0, 1.0):
        return rz(angle)
    k = _skew(axis)
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * k @ k


def axis_to_z(axis: np.ndarray) -> np.ndarray:
    """A rotation R with R e_z = axis (a unit vector): the joint frame re-expressed so that its
    axis is the local z (DESIGN §13). Axes along +-x, +-y, +-z get exact integer matrices (so
    that a z axis leaves the frame bit-identical); any other the smallest rotation (Rodrigues)."""
    exact = {(0, 0, 1): np.eye(3),
             (0, 0, -1): np.diag([1.0, -1.0, -1.0]),
             (1, 0, 0): np.array([[0.0, 0, 1], [0, 1, 0], [-1, 0, 0]]),
             (-1, 0, 0): np.array([[0.0, 0, -1], [0, 1, 0], [1, 0, 0]]),
             (0, 1, 0): np.array([[1.0, 0, 0], [0, 0, 1], [0, -1, 0]]),
             (0, -1, 0): np.array([[1.0, 0, 0], [0, 0, -1], [0, 1, 0]])}
    key = tuple(float(x) for x in axis)
    if key in exact:
        return exact[key].copy()
    z = np.array([0.0, 0.0, 1.0])
    k = np.cross(z, axis)
    s, c = np.linalg.norm(k), float(axis @ z)
    if s < 1e-15:  # (anti)parallel to z, but not exactly: the exact case is the nearest
        return np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])
    kx = _skew(k / s)
    return np.eye(3) + s * kx + (1 - c) * kx @ kx


def quaternion_wxyz(r: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z), w >= 0, of a rotation matrix (Shepperd's method)."""
    t = np.trace(r)
    cands = [t, r[0, 0], r[1, 1], r[2, 2]]
    k = int(np.argmax(cands))
    if k == 0:
        w = math.sqrt(1 + t) / 2
        q = np.array([w, (r[2, 1] - r[1, 2]) / (4 * w), (r[0, 2] - r[2, 0]) / (4 * w),
                      (r[1, 0] - r[0, 1]) / (4 * w)])
    else:
        i, j, m = k - 1, k % 3, (k + 1) % 3
        v = np.zeros(3)
        v[i] = math.sqrt(1 + 2 * r[i, i] - t) / 2
        v[j] = (r[j, i] + r[i, j]) / (4 * v[i])
        v[m] = (r[m, i] + r[i, m]) / (4 * v[i])
        w = (r[m, j] - r[j, m]) / (4 * v[i])
        q = np.array([w, *v])
    return q if q[0] >= 0 else -q


def quaternion_matrix(wxyz) -> np.ndarray:
    """The rotation of a quaternion (w, x, y, z), normalized first (a recorded one is unit
    to the plant's integration tolerance, not to the last bit)."""
    w, x, y, z = np.asarray(wxyz, dtype=float) / np.linalg.norm(np.asarray(wxyz, dtype=float))
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def inertia_tensor(six) -> np.ndarray:
    """The 3 x 3 tensor of (I_xx, I_yy, I_zz, I_xy, I_yz, I_xz), the FMUs' order."""
    xx, yy, zz, xy, yz, xz = (float(v) for v in six)
    return np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])


def inertia_six(t: np.ndarray) -> np.ndarray:
    """(I_xx, I_yy, I_zz, I_xy, I_yz, I_xz) of a 3 x 3 tensor: the FMUs' order."""
    return np.array([t[0, 0], t[1, 1], t[2, 2], t[0, 1], t[1, 2], t[0, 2]])


@dataclass(frozen=True)
class Placement:
    """aMb: x_a = R x_b + p."""

    R: np.ndarray
    p: np.ndarray

    @staticmethod
    def identity() -> Placement:
        return Placement(np.eye(3), np.zeros(3))

    @staticmethod
    def of_rpy(xyz, rpy) -> Placement:
        """Translation xyz (m) and the FMUs' rotation R = Rx Ry Rz of rpy (rad, DESIGN §2)."""
        return Placement(rpy_matrix(np.asarray(rpy, dtype=float)),
                         np.array(xyz, dtype=float))

    @staticmethod
    def of_urdf_rpy(xyz, rpy) -> Placement:
        """Translation xyz (m) and URDF's rotation R = Rz Ry Rx of rpy (rad): a URDF
        ``<origin>``, and the command line's --mount-rpy and --ee-rpy, which read as one."""
        return Placement(urdf_rpy_matrix(np.asarray(rpy, dtype=float)),
                         np.array(xyz, dtype=float))

    @staticmethod
    def of_matrix(m: np.ndarray) -> Placement:
        """The placement of a 4 x 4 homogeneous matrix."""
        m = np.asarray(m, dtype=float)
        return Placement(m[:3, :3].copy(), m[:3, 3].copy())

    def __mul__(self, other: Placement) -> Placement:
        return Placement(self.R @ other.R, self.R @ other.p + self.p)

    def inverse(self) -> Placement:
        return Placement(self.R.T, -(self.R.T @ self.p))

    def matrix(self) -> np.ndarray:
        """The 4 x 4 homogeneous matrix."""
        m = np.eye(4)
        m[:3, :3], m[:3, 3] = self.R, self.p
        return m


def forward_kinematics(joints: Sequence[Placement], q, ee: Placement,
                       base: Placement | None = None,
                       axes: Sequence[np.ndarray] | None = None,
                       parents: Sequence[int] | None = None, ee_joint: int = 0
                       ) -> tuple[list[Placement], Placement]:
    """World placements of the joint frames (each after its rotation q_i) and of the ee.

    joints: joint i's frame in its parent's (the base's for parent 0); q: joint angles (rad);
    ee: the end-effector frame in joint ``ee_joint``'s (0: the last joint's); base: world M
    base (default: the identity, t = 0); axes: the joints' unit axes in their frames (default:
    z, DESIGN §13); parents: joint i's parent (1-based, 0 the base; DESIGN §18: parents come
    before their children), default the serial chain (joint i-1).
    """
    o = base or Placement.identity()
    frames: list[Placement] = []
    for k, (joint, angle) in enumerate(zip(joints, np.asarray(q, dtype=float), strict=True)):
        turn = rz(angle) if axes is None else axis_angle_matrix(axes[k], angle)
        up = k if parents is None else int(parents[k])
        if not 0 <= up <= k:
            raise ValueError(f"joint {k + 1}: parent {up} does not exist (0 = the base, "
                             f"1..{k} = the joints before it)")
        frames.append((o if up == 0 else frames[up - 1]) * joint * Placement(turn, np.zeros(3)))
    holder = frames[(ee_joint or len(frames)) - 1] if frames else o
    return frames, holder * ee


def chain_mask(parents: Sequence[int], ee_joint: int = 0) -> np.ndarray:
    """Which joints are on the path from the base to joint ``ee_joint`` (0: the last one):
    the end-effector's chain (DESIGN §18), a boolean per joint."""
    on = np.zeros(len(parents), dtype=bool)
    k = ee_joint or len(parents)
    while k > 0:
        on[k - 1] = True
        k = int(parents[k - 1])
    return on


@dataclass(frozen=True)
class Inertia:
    """A rigid body's mass, CoM and inertia tensor about the CoM, all in one frame's axes."""

    mass: float
    com: np.ndarray
    tensor: np.ndarray

    @staticmethod
    def zero() -> Inertia:
        return Inertia(0.0, np.zeros(3), np.zeros((3, 3)))

    def moved(self, aMb: Placement) -> Inertia:
        """The same body expressed in frame a (self is expressed in frame b)."""
        return Inertia(self.mass, aMb.R @ self.com + aMb.p, aMb.R @ self.tensor @ aMb.R.T)

    def __add__(self, other: Inertia) -> Inertia:
        """Two bodies (same frame) lumped into one: combined CoM, parallel-axis theorem."""
        m = self.mass + other.mass
        if m == 0.0:
            return Inertia(0.0, np.zeros(3), self.tensor + other.tensor)
        c = (self.mass * self.com + other.mass * other.com) / m

        def about_c(b: Inertia) -> np.ndarray:
            d = b.com - c
            return b.tensor + b.mass * (float(d @ d) * np.eye(3) - np.outer(d, d))
        return Inertia(m, c, about_c(self) + about_c(other))

    def six(self) -> np.ndarray:
        """(I_xx, I_yy, I_zz, I_xy, I_yz, I_xz): the FMUs' order of the tensor entries."""
        return inertia_six(self.tensor)
