"""The robot a replay draws: its kinematic tree and bodies, from the plant's own parameters.

DESIGN §2, §18: every number of the robot is a plant FMU parameter (robot.joint[i].xyz, .rpy,
.parent, robot.link[i].com, robot.base.*, robot.ee.*; target.* for the grasped body), so the replay
reads them from a run's parameters (`from_parameters`) or, for a result without them, from
the start values of the plant's modelDescription.xml (`from_model_description`): never from
a copy typed here. A RobotModel is the input of the scene builder (page.py); a robot read
from a URDF gives the same object with `visual` set where the URDF has visuals.
"""

from __future__ import annotations

import json
import tempfile
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping

import numpy as np

from freefloat.errors import ViewError
from freefloat.robot.geometry import (
    Placement,
    forward_kinematics,
    inertia_six,
    inertia_tensor,
    quaternion_matrix,
)


def placement(xyz, rpy) -> np.ndarray:
    """4x4 homogeneous placement: translation xyz (m), rotation R = Rx(roll) Ry(pitch) Rz(yaw)
    (DESIGN §2, rad): the plant's joint and end-effector frames as the page draws them."""
    return Placement.of_rpy(xyz, rpy).matrix()


def equivalent_box(mass: float, six) -> tuple[np.ndarray, np.ndarray]:
    """(side lengths, rotation) of the uniform box of this mass and inertia about its CoM: the
    box's axes are the principal axes (columns of the rotation) and a solid box of sides
    (a, b, c) has I_1 = m (b^2 + c^2) / 12 etc., so a^2 = 6 (I_2 + I_3 - I_1) / m. Moments that
    violate the triangle inequality (no box has them) give a thin side of 1 mm."""
    if not mass > 0:
        raise ViewError(f"equivalent box: mass {mass} kg is not positive")
    moments, axes = np.linalg.eigh(inertia_tensor(six))
    if np.linalg.det(axes) < 0:  # a proper rotation for the drawing
        axes[:, 2] = -axes[:, 2]
    total = moments.sum()
    sides = np.sqrt(np.maximum(6.0 * (total - 2.0 * moments) / mass, 1e-6))
    return sides, axes


@dataclass(frozen=True)
class Visual:
    """A URDF visual in its link's frame: a mesh file or a primitive (box, cylinder, sphere)."""
    kind: str                       # "mesh", "box", "cylinder" or "sphere"
    origin: np.ndarray              # 4x4 in the link (joint) frame
    size: tuple[float, ...] = ()    # box sides, (radius, length) or (radius,)
    mesh: Path | None = None
    color: tuple[float, float, float, float] | None = None


@dataclass(frozen=True)
class Link:
    """Joint i and the link it moves."""
    placement: np.ndarray           # 4x4: joint i's frame in its parent's (a joint, or base)
    axis: np.ndarray                # unit joint axis in joint i's frame (z for the core's robots)
    com: np.ndarray                 # link CoM in joint i's frame (m)
    mass: float
    visuals: tuple[Visual, ...] = ()


@dataclass(frozen=True)
class TargetBody:
    """The grasped body, fixed to the end-effector frame (DESIGN §2)."""
    mass: float
    com: np.ndarray                 # in the end-effector frame (m)
    inertia: np.ndarray             # (I_xx, I_yy, I_zz, I_xy, I_yz, I_xz) about the CoM

    def box(self) -> tuple[np.ndarray, np.ndarray]:
        """Sides and principal axes (end-effector axes) of its equivalent box."""
        return equivalent_box(self.mass, self.inertia)


@dataclass(frozen=True)
class Attached:
    """A URDF link off the chain's capsules (a frozen branch, a locked joint's load, the base's
    links): drawn on body ``body`` (0 the base, i joint i's link) at ``placement`` (4x4, link
    frame in that body's frame), with its primitives, else the box of its inertia."""
    name: str
    body: int
    placement: np.ndarray
    visuals: tuple[Visual, ...] = ()
    box: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None  # sides, axes, centre (link)


def attached_of_drawing(text: bytes | str, joints: int) -> tuple[str, tuple[Attached, ...]]:
    """The robot's name and every link of a plant's resources/drawing.json
    (freefloat/robot/shapes.py), checked against the chain's joint count."""
    try:
        d = json.loads(text)
        name, links = str(d["robot"]), d["links"]
        out = []
        for link in links:
            body = int(link["body"])
            if not 0 <= body <= joints:
                raise ViewError(f"drawing.json: link '{link['name']}' is on body {body}, the "
                                f"robot has {joints} joints")
            visuals = tuple(Visual(v["kind"], np.array(v["origin"], float).reshape(4, 4),
                                   tuple(v["size"]), color=tuple(v["color"]) if v["color"]
                                   else None) for v in link["shapes"])
            box = None
            tensor = np.array(link["tensor"], float).reshape(3, 3)
            if not visuals and link["mass"] > 0 and np.linalg.eigvalsh(tensor)[0] > 0:
                sides, axes = equivalent_box(link["mass"], inertia_six(tensor))
                box = (sides, axes, np.array(link["com"], float))
            out.append(Attached(str(link["name"]), body,
                                np.array(link["placement"], float).reshape(4, 4), visuals, box))
    except (ValueError, KeyError, TypeError) as e:
        raise ViewError(f"drawing.json: not a robot drawing ({e})") from None
    return name, tuple(out)


def _drawing(ssp: str | Path, component: str) -> bytes | None:
    """resources/drawing.json of the component's FMU in an SSP archive, if it has one."""
    try:
        with zipfile.ZipFile(ssp) as z:
            name = f"resources/{component}.fmu"
            if name not in z.namelist():
                return None
            with z.open(name) as f, zipfile.ZipFile(f) as fmu:
                if "resources/drawing.json" not in fmu.namelist():
                    return None
                return fmu.read("resources/drawing.json")
    except (OSError, zipfile.BadZipFile):
        return None


@dataclass(frozen=True)
class RobotModel:
    """The robot's tree from the base, as the FMUs model it (DESIGN §2, §13, §18): ``parents``
    joint i+1's parent (0 the base; empty: the serial chain), ``ee_joint`` the joint whose frame
    holds the end-effector frame (0: the last)."""
    base_mass: float
    base_com: np.ndarray            # in the base frame (m)
    base_inertia: np.ndarray        # six values about the base CoM, base axes
    links: tuple[Link, ...]
    ee: np.ndarray                  # 4x4: end-effector frame in its joint's frame
    base_visuals: tuple[Visual, ...] = ()
    target: TargetBody | None = None
    source: str = ""                # where the numbers came from, for the page's caption
    extra: dict = field(default_factory=dict)
    name: str = ""                  # the robot's (its URDF's), for the page's title
    attached: tuple[Attached, ...] = ()  # the whole robot beyond the chain (drawing.json)
    parents: tuple[int, ...] = ()
    ee_joint: int = 0

    @property
    def tree(self) -> tuple[int, ...]:
        """Every joint's parent (0 the base), serial chain or not."""
        return self.parents or tuple(range(self.joints))

    @property
    def ee_number(self) -> int:
        """The joint (1..n) whose frame holds the end-effector frame."""
        return self.ee_joint or self.joints

    def with_drawing(self, ssp: str | Path | None, component: str = "plant") -> "RobotModel":
        """This robot with the name and the links of the archive's plant drawing.json (as it
        is if the archive has none: dist/'s plant, a user's)."""
        import dataclasses
        text = _drawing(ssp, component) if ssp and Path(ssp).is_file() else None
        if text is None:
            return self
        name, attached = attached_of_drawing(text, self.joints)
        return dataclasses.replace(self, name=name, attached=attached)

    @property
    def joints(self) -> int:
        return len(self.links)

    def base_box(self) -> tuple[np.ndarray, np.ndarray]:
        """Sides and principal axes (base axes) of the base's equivalent box."""
        return equivalent_box(self.base_mass, self.base_inertia)

    def forward(self, base_r, base_quat, q) -> list[np.ndarray]:
        """oMi of the base, every joint and the end-effector (4x4 each, world) for one state:
        base position (m), base quaternion (w, x, y, z; world <- base), joint angles (rad).
        The page computes the same chain in JavaScript; this one serves the tests and checks."""
        base = Placement(quaternion_matrix(base_quat), np.array(base_r, dtype=float))
        frames, ee = forward_kinematics([Placement.of_matrix(k.placement) for k in self.links],
                                        q, Placement.of_matrix(self.ee), base,
                                        [k.axis for k in self.links], self.tree,
                                        self.ee_number)
        return [m.matrix() for m in (base, *frames, ee)]

    def same_chain(self, other: "RobotModel") -> bool:
        """Whether both draw alike: the same placements, axes, CoMs, end-effector, base and
        target (to 1e-12, far below anything a drawing shows, far above rounding)."""
        def close(a, b) -> bool:
            return np.shape(a) == np.shape(b) and np.allclose(a, b, rtol=0, atol=1e-12)

        mine = [self.base_com, self.base_inertia, [self.base_mass], self.ee]
        theirs = [other.base_com, other.base_inertia, [other.base_mass], other.ee]
        if self.joints != other.joints or (self.target is None) != (other.target is None) or \
                self.tree != other.tree or self.ee_number != other.ee_number:
            return False
        for a, b in zip(self.links, other.links):
            mine += [a.placement, a.axis, a.com]
            theirs += [b.placement, b.axis, b.com]
        if self.target is not None:
            mine += [self.target.com, self.target.inertia, [self.target.mass]]
            theirs += [other.target.com, other.target.inertia, [other.target.mass]]
        return all(close(a, b) for a, b in zip(mine, theirs))

    @classmethod
    def from_parameters(cls, values: Mapping[str, float], component: str = "plant",
                        where: str = "the run's parameters") -> "RobotModel":
        """The robot from 'component.robot.…' and 'component.target.…' values (a run's
        SimulationResult.parameters, or start values with component '')."""
        pre = f"{component}." if component else ""

        def get(name: str) -> float:
            key = pre + name
            if key not in values:
                raise ViewError(f"robot model: {where} have no '{key}'")
            return float(values[key])

        def vec(name: str, n: int) -> np.ndarray:
            return np.array([get(f"{name}[{k}]") for k in range(1, n + 1)])

        links, i = [], 1
        while f"{pre}robot.joint[{i}].xyz[1]" in values:
            j, lk = f"robot.joint[{i}]", f"robot.link[{i}]"
            links.append(Link(placement(vec(j + ".xyz", 3), vec(j + ".rpy", 3)),
                              np.array([0.0, 0.0, 1.0]),  # DESIGN §2: every joint turns about z
                              vec(lk + ".com", 3), get(lk + ".mass")))
            i += 1
        if not links:
            raise ViewError(f"robot model: {where} have no '{pre}robot.joint[1].xyz[1]' "
                            f"(is '{component}' the robot's component?)")
        tree = tuple(int(get(f"robot.joint[{i}].parent")) for i in range(1, len(links) + 1)) \
            if f"{pre}robot.joint[1].parent" in values else ()
        ee_joint = int(get("robot.ee.joint")) if pre + "robot.ee.joint" in values else 0
        for i, up in enumerate(tree, start=1):
            if not 0 <= up < i:
                raise ViewError(f"robot model: {where}: {pre}robot.joint[{i}].parent is {up} "
                                f"(0 = the base, 1..{i - 1} = the joints before it)")
        if not 0 <= ee_joint <= len(links):
            raise ViewError(f"robot model: {where}: {pre}robot.ee.joint is {ee_joint} (the "
                            f"robot has {len(links)} joints)")
        if tree == tuple(range(len(links))) and ee_joint in (0, len(links)):
            tree, ee_joint = (), 0  # the serial chain, as a robot without these parameters
        target = None
        if pre + "target.mass" in values and get("target.mass") > 0:
            target = TargetBody(get("target.mass"), vec("target.com", 3), vec("target.inertia", 6))
        return cls(get("robot.base.mass"), vec("robot.base.com", 3), vec("robot.base.inertia", 6),
                   tuple(links), placement(vec("robot.ee.xyz", 3), vec("robot.ee.rpy", 3)),
                   target=target, source=where, parents=tree, ee_joint=ee_joint)

    @classmethod
    def from_model_description(cls, fmu: str | Path) -> "RobotModel":
        """The robot of a plant FMU's start values (its modelDescription.xml)."""
        from fmpy import read_model_description

        md = read_model_description(str(fmu), validate=False)
        values = {v.name: float(v.start) for v in md.modelVariables
                  if v.start is not None and (v.type == "Real" or v.name.endswith(
                      (".parent", "robot.ee.joint")))}
        return cls.from_parameters(values, "", f"the start values of {Path(fmu).name}")

    @classmethod
    def from_archive(cls, ssp: str | Path, component: str = "plant") -> "RobotModel":
        """The robot of the plant FMU inside an SSP archive (resources/<component>.fmu)."""
        name = f"resources/{component}.fmu"
        try:
            with zipfile.ZipFile(ssp) as z, tempfile.TemporaryDirectory() as tmp:
                if name not in z.namelist():
                    raise ViewError(f"robot model: {ssp} has no {name}")
                path = Path(z.extract(name, tmp))
                model = cls.from_model_description(path)
        except (OSError, zipfile.BadZipFile) as e:
            raise ViewError(f"robot model: cannot read {ssp} ({e})") from None
        return model.with_drawing(ssp, component)
