"""Rotations, placements and rigid-body inertias of the robot reader (numpy only).

Two roll-pitch-yaw conventions meet here: URDF's ``rpy`` is R = Rz(yaw) Ry(pitch) Rx(roll)
(fixed axes x, y, z), the FMUs' (DESIGN §2) is R = Rx(roll) Ry(pitch) Rz(yaw). A placement is
a pair (R, p) that maps child coordinates into parent ones: x_parent = R x_child + p.
"""

from __future__ import annotations

from dataclasses import dataclass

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
    k = k / s
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + s * kx + (1 - c) * kx @ kx


@dataclass(frozen=True)
class Placement:
    """aMb: x_a = R x_b + p."""

    R: np.ndarray
    p: np.ndarray

    @staticmethod
    def identity() -> Placement:
        return Placement(np.eye(3), np.zeros(3))

    def __mul__(self, other: Placement) -> Placement:
        return Placement(self.R @ other.R, self.R @ other.p + self.p)

    def inverse(self) -> Placement:
        return Placement(self.R.T, -(self.R.T @ self.p))

    def matrix(self) -> np.ndarray:
        """The 4 x 4 homogeneous matrix."""
        m = np.eye(4)
        m[:3, :3], m[:3, 3] = self.R, self.p
        return m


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
        t = self.tensor
        return np.array([t[0, 0], t[1, 1], t[2, 2], t[0, 1], t[1, 2], t[0, 2]])
