"""The robot as the FMUs model it: what the tree stage hands on to mount, arrange and write.

Data only (the numbers in the FMUs' terms, DESIGN §2: each joint's frame as xyz and rpy,
R = Rx Ry Rz, in the previous joint's frame; each link's mass, CoM and inertia about the CoM
in its joint's frame; the end-effector frame in the last joint's frame), with the views of it
the later stages read: its placements, its forward kinematics (:mod:`~freefloat.robot.geometry`)
and its FMU parameter names.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from freefloat.robot.geometry import Inertia, Placement, forward_kinematics


@dataclass(frozen=True)
class Limit:
    """``<limit>`` of a joint; absent bounds are infinite (a continuous joint has none)."""

    effort: float = math.inf
    velocity: float = math.inf
    lower: float = -math.inf
    upper: float = math.inf


@dataclass(frozen=True)
class Body:
    """Mass (kg), CoM (m) and inertia about the CoM (I_xx, I_yy, I_zz, I_xy, I_yz, I_xz; kg m2),
    both in the axes of the body's frame."""

    mass: float
    com: np.ndarray
    inertia: np.ndarray

    @staticmethod
    def of(i: Inertia) -> Body:
        return Body(float(i.mass), i.com.copy(), i.six())


@dataclass(frozen=True)
class Joint:
    """One joint of the chain: its frame in the previous joint's frame (the base frame for the
    first), its link (lumped), and its URDF limits (infinite where absent)."""

    name: str
    xyz: np.ndarray  # m
    rpy: np.ndarray  # rad, R = Rx Ry Rz
    link: Body
    limit: Limit

    def placement(self) -> Placement:
        return Placement.of_rpy(self.xyz, self.rpy)


@dataclass(frozen=True)
class Robot:
    """A free-floating robot: base, n revolute-z joints, end-effector frame."""

    name: str
    source: Path
    base_link: str
    ee_link: str
    base: Body
    joints: tuple[Joint, ...]
    ee_xyz: np.ndarray
    ee_rpy: np.ndarray
    notices: tuple[str, ...]
    drawing: tuple = ()  # shapes.DrawnLink of every URDF link, for the replay

    @property
    def n(self) -> int:
        return len(self.joints)

    def ee_placement(self) -> Placement:
        return Placement.of_rpy(self.ee_xyz, self.ee_rpy)

    def forward_kinematics(self, q: np.ndarray,
                           base: Placement | None = None) -> tuple[list[Placement], Placement]:
        """World placements of the n joint frames (after their rotation q) and of the ee.

        q: joint angles (rad, n); base: world M base (default: the identity, t = 0).
        """
        return forward_kinematics([j.placement() for j in self.joints], q, self.ee_placement(),
                                  base)

    def parameters(self) -> dict[str, float]:
        """The robot as the FMUs' parameters (DESIGN §2 names, SI units, angles in rad)."""
        out: dict[str, float] = {}

        def put(name: str, values) -> None:
            values = np.atleast_1d(values)
            if values.size == 1 and not name.endswith(("com", "inertia", "xyz", "rpy")):
                out[name] = float(values[0])
                return
            for k, v in enumerate(values):
                out[f"{name}[{k + 1}]"] = float(v)
        put("robot.base.mass", self.base.mass)
        put("robot.base.com", self.base.com)
        put("robot.base.inertia", self.base.inertia)
        for i, j in enumerate(self.joints, start=1):
            put(f"robot.link[{i}].mass", j.link.mass)
            put(f"robot.link[{i}].com", j.link.com)
            put(f"robot.link[{i}].inertia", j.link.inertia)
        for i, j in enumerate(self.joints, start=1):
            put(f"robot.joint[{i}].xyz", j.xyz)
            put(f"robot.joint[{i}].rpy", j.rpy)
        put("robot.ee.xyz", self.ee_xyz)
        put("robot.ee.rpy", self.ee_rpy)
        return out

    def limit_parameters(self) -> dict[str, float]:
        """The joints' URDF limits as the plant's limits.effort, limits.lower, limits.upper
        (an absent bound as the largest double, as Pinocchio keeps it)."""
        big = float(np.finfo(float).max)
        out: dict[str, float] = {}
        for field in ("effort", "lower", "upper"):
            for i, j in enumerate(self.joints, start=1):
                out[f"limits.{field}[{i}]"] = float(np.clip(getattr(j.limit, field), -big, big))
        return out
