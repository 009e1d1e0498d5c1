"""The robot as the FMUs model it: what the tree stage hands on to mount, arrange and write.

Data only (the numbers in the FMUs' terms, DESIGN §2 and §18: each joint's parent, 0 the base,
and its frame as xyz and rpy, R = Rx Ry Rz, in its parent's frame; each link's mass, CoM and
inertia about the CoM in its joint's frame; the end-effector frame in its joint's frame (the
last joint's for a serial chain)), with the views of it
the later stages read: its placements, its forward kinematics (:mod:`~freefloat.robot.geometry`)
and its FMU parameter names.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from freefloat.robot.geometry import Inertia, Placement, chain_mask, forward_kinematics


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
    """One joint of the tree: its frame in its parent's frame (the base frame for parent 0), its
    link (lumped), and its URDF limits (infinite where absent)."""

    name: str
    xyz: np.ndarray  # m
    rpy: np.ndarray  # rad, R = Rx Ry Rz
    link: Body
    limit: Limit

    def placement(self) -> Placement:
        return Placement.of_rpy(self.xyz, self.rpy)


@dataclass(frozen=True)
class Robot:
    """A free-floating robot: base, n revolute-z joints in a tree, end-effector frame.

    ``parents[i]`` is joint i+1's parent (0 the base, else 1..i: DESIGN §18's depth-first
    numbering); empty for the serial chain (joint i's parent i-1). ``ee_joint``: the joint
    whose frame holds the end-effector frame (0: the last one, the serial default).
    ``ee2_joint``: the joint whose frame holds a second end-effector frame (``--ee2``, DESIGN
    §18; 0 = none), at ``ee2_xyz``, ``ee2_rpy`` in it, ``ee2_link`` its URDF link."""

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
    parents: tuple[int, ...] = ()
    ee_joint: int = 0
    ee2_link: str = ""
    ee2_joint: int = 0
    ee2_xyz: np.ndarray = field(default_factory=lambda: np.zeros(3))
    ee2_rpy: np.ndarray = field(default_factory=lambda: np.zeros(3))

    @property
    def n(self) -> int:
        return len(self.joints)

    @property
    def tree(self) -> tuple[int, ...]:
        """Every joint's parent (0 the base), serial chain or not."""
        return self.parents or tuple(range(self.n))

    @property
    def ee_number(self) -> int:
        """The joint (1..n) whose frame holds the end-effector frame."""
        return self.ee_joint or self.n

    @property
    def serial(self) -> bool:
        """Whether the robot is the serial chain (every joint's parent the one before it, the
        end-effector on the last): its parameters are today's, without the tree's."""
        return self.tree == tuple(range(self.n)) and self.ee_number == self.n

    def ee_chain(self) -> np.ndarray:
        """Which joints are on the path from the base to the end-effector (booleans)."""
        return chain_mask(self.tree, self.ee_number)

    def ee_placement(self) -> Placement:
        return Placement.of_rpy(self.ee_xyz, self.ee_rpy)

    def forward_kinematics(self, q: np.ndarray,
                           base: Placement | None = None) -> tuple[list[Placement], Placement]:
        """World placements of the n joint frames (after their rotation q) and of the ee.

        q: joint angles (rad, n); base: world M base (default: the identity, t = 0).
        """
        return forward_kinematics([j.placement() for j in self.joints], q, self.ee_placement(),
                                  base, parents=self.tree, ee_joint=self.ee_number)

    def ee2_pose(self, q: np.ndarray, base: Placement | None = None) -> Placement:
        """World placement of the second end-effector frame (``ee2_joint`` not 0)."""
        return forward_kinematics([j.placement() for j in self.joints], q,
                                  Placement.of_rpy(self.ee2_xyz, self.ee2_rpy), base,
                                  parents=self.tree, ee_joint=self.ee2_joint)[1]

    def parameters(self) -> dict[str, float]:
        """The robot as the FMUs' parameters (DESIGN §2 names, SI units, angles in rad); a tree
        (not :attr:`serial`) also its Integer parameters robot.joint[i].parent and robot.ee.joint
        (DESIGN §18; a serial chain's are the FMUs' defaults, so its files stay today's), and
        with a second end-effector robot.ee2.joint, robot.ee2.xyz, robot.ee2.rpy."""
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
        if not self.serial:
            for i, up in enumerate(self.tree, start=1):
                out[f"robot.joint[{i}].parent"] = int(up)
            out["robot.ee.joint"] = int(self.ee_number)
        if self.ee2_joint:
            out["robot.ee2.joint"] = int(self.ee2_joint)
            put("robot.ee2.xyz", self.ee2_xyz)
            put("robot.ee2.rpy", self.ee2_rpy)
        return out

    def limit_parameters(self) -> dict[str, float]:
        """The joints' URDF limits as the plant's limits.effort, limits.lower, limits.upper
        (an absent bound as the largest double, as Pinocchio keeps it)."""
        big = float(np.finfo(float).max)
        out: dict[str, float] = {}
        for bound in ("effort", "lower", "upper"):
            for i, j in enumerate(self.joints, start=1):
                out[f"limits.{bound}[{i}]"] = float(np.clip(getattr(j.limit, bound), -big, big))
        return out
