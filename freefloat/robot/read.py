"""Stage 1 of a URDF's way (:mod:`freefloat.robot.pipeline`), read: a URDF file's links and
joints, read and checked element by element.

What a URDF reader needs is little (yourdfpy and urdf-parser-py show it): the ``<link>``
elements with their ``<inertial>``, the ``<joint>`` elements with type, parent, child,
``<origin>``, ``<axis>``, ``<limit>`` and ``<mimic>``; for the replay only, the simple shapes
of the visuals and collisions (:mod:`~freefloat.robot.shapes`). Everything else (meshes,
transmissions, gazebo tags) is ignored. The XML is parsed as every XML file of FreeFloat
(:func:`freefloat.cosim.loading.archive.parse_xml`: no DTD, no entity expansion, no network),
and every problem is a :class:`~freefloat.errors.UrdfError` of one line naming the file and
the element.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from freefloat.cosim.loading.archive import parse_xml
from freefloat.errors import FreeFloatError, UrdfError
from freefloat.robot.geometry import Inertia, Placement, inertia_tensor
from freefloat.robot.model import Limit
from freefloat.robot.shapes import Shape, link_shapes, materials

JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar")


@dataclass(frozen=True)
class UrdfJoint:
    name: str
    type: str
    parent: str
    child: str
    origin: Placement  # child joint frame in the parent link's frame
    axis: np.ndarray   # unit vector in the joint frame
    limit: Limit
    mimic: str | None  # the joint it mimics, if any


@dataclass(frozen=True)
class UrdfModel:
    """The links (name -> inertia in the link frame) and joints (in file order) of a URDF."""

    name: str
    path: Path
    links: dict[str, Inertia]
    joints: list[UrdfJoint]
    notices: tuple[str, ...] = ()  # the tiny links whose tensor was made consistent
    shapes: dict[str, tuple[Shape, ...]] = field(default_factory=dict)  # for the replay


class _Reader:
    """Reads numbers from attributes, raising UrdfError that names file and element."""

    def __init__(self, what: str) -> None:
        self.what = what

    def error(self, where: str, why: str) -> UrdfError:
        return UrdfError(f"{self.what}: {where}: {why}")

    def numbers(self, el, attr: str, n: int, where: str, default: list[float] | None = None):
        text = el.get(attr) if el is not None else None
        if text is None:
            if default is None:
                raise self.error(where, f"<{el.tag if el is not None else '?'}> has no '{attr}'")
            return np.array(default, dtype=float)
        try:
            values = [float(t) for t in text.split()]
        except ValueError:
            raise self.error(where, f"{attr}=\"{text}\" is not {n} numbers") from None
        if len(values) != n or not all(math.isfinite(v) for v in values):
            raise self.error(where, f"{attr}=\"{text}\" is not {n} finite numbers")
        return np.array(values)

    def number(self, el, attr: str, where: str, default: float | None = None) -> float:
        return float(self.numbers(el, attr, 1, where, None if default is None else [default])[0])

    def origin(self, parent, where: str) -> Placement:
        el = parent.find("origin")
        if el is None:
            return Placement.identity()
        xyz = self.numbers(el, "xyz", 3, where, [0, 0, 0])
        rpy = self.numbers(el, "rpy", 3, where, [0, 0, 0])
        # An all-zero rpy gives the identity exactly (cos 0 = 1, sin 0 = 0 in any libm).
        return Placement.of_urdf_rpy(xyz, rpy)


#: A link lighter than this fraction of the robot's mass (all its links') is far from any
#: physical limit: a non-physical tensor on it (placeholder links, round-off in a generated
#: file) is replaced by a point mass at its CoM, named in a notice. A 1e-6 kg link of a 50 kg
#: robot is 2e-8 of it; the lightest real parts of the robots tried (sensors, 1e-4 kg of 140 kg
#: and more) keep their tensors, being physical.
TINY_MASS = 1e-6


def _inertia(r: _Reader, link) -> tuple[Inertia, str | None]:
    """The link's inertia in its frame, and why it is not a rigid body's (None if it is)."""
    name = link.get("name")
    where = f"link '{name}'"
    el = link.find("inertial")
    if el is None:
        return Inertia.zero(), None  # a frame without mass, as Pinocchio reads it
    mass = r.number(el.find("mass"), "value", where)
    i = el.find("inertia")
    if i is None:
        raise r.error(where, "<inertial> has no <inertia>")
    v = {k: r.number(i, k, where) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
    tensor = inertia_tensor([v[k] for k in ("ixx", "iyy", "izz", "ixy", "iyz", "ixz")])
    if mass < 0:
        raise r.error(where, f"non-physical inertia: mass {mass:g} < 0")
    frame = r.origin(el, where)  # the inertial frame in the link frame
    return Inertia(mass, frame.p, frame.R @ tensor @ frame.R.T), _unphysical(mass, tensor)


def _unphysical(mass: float, tensor: np.ndarray) -> str | None:
    """Why a tensor is not a rigid body's (principal moments >= 0 satisfying the triangle
    inequality), or None. The tolerance (1e-9 of the largest moment) admits URDF values
    printed to ~9 digits."""
    moments = np.linalg.eigvalsh(tensor)  # ascending
    shown = f"principal moments {moments[0]:.6g}, {moments[1]:.6g}, {moments[2]:.6g}"
    tol = 1e-9 * max(float(np.max(np.abs(moments))), 1e-300)
    if moments[0] < -tol:
        return f"non-physical inertia: not positive semi-definite ({shown})"
    if moments[0] + moments[1] < moments[2] - tol:
        return f"non-physical inertia: violates the triangle inequality ({shown})"
    if mass == 0 and moments[2] > tol:
        return "non-physical inertia: zero mass with a nonzero inertia tensor"
    return None


def _consistent(r: _Reader, links: dict[str, Inertia],
                problems: dict[str, str]) -> list[str]:
    """The tiny links of ``problems`` made point masses in ``links`` (their notices); the first
    link that matters with a non-physical tensor refused."""
    total = sum(i.mass for i in links.values())
    notices = []
    for name, why in problems.items():
        i = links[name]
        if not i.mass < TINY_MASS * total:
            raise r.error(f"link '{name}'", why)
        links[name] = Inertia(i.mass, i.com, np.zeros((3, 3)))
        notices.append(f"{r.what}: link '{name}' ({i.mass:g} kg, below {TINY_MASS:g} of the "
                       f"robot's {total:g} kg): {why}; taken as a point mass at its CoM")
    return notices


def _joint(r: _Reader, el) -> UrdfJoint:
    name = el.get("name")
    where = f"joint '{name}'"
    kind = el.get("type")
    if kind not in JOINT_TYPES:
        raise r.error(where, f"unknown type '{kind}' (URDF has {', '.join(JOINT_TYPES)})")
    ends = []
    for tag in ("parent", "child"):
        e = el.find(tag)
        if e is None or not e.get("link"):
            raise r.error(where, f"has no <{tag} link=...>")
        ends.append(e.get("link"))
    axis = r.numbers(el.find("axis"), "xyz", 3, where, [1, 0, 0])  # URDF's default axis
    norm = float(np.linalg.norm(axis))
    if kind in ("revolute", "continuous", "prismatic") and norm < 1e-12:
        raise r.error(where, "axis is zero")
    lim = el.find("limit")
    if kind in ("revolute", "prismatic") and lim is None:
        raise r.error(where, f"a {kind} joint needs <limit effort velocity lower upper>")
    limit = Limit()
    if lim is not None:
        bounded = kind != "continuous"
        limit = Limit(effort=r.number(lim, "effort", where),
                      velocity=r.number(lim, "velocity", where),
                      lower=r.number(lim, "lower", where, 0.0) if bounded else -math.inf,
                      upper=r.number(lim, "upper", where, 0.0) if bounded else math.inf)
    mimic = el.find("mimic")
    return UrdfJoint(name, kind, ends[0], ends[1], r.origin(el, where),
                     axis / norm if norm else axis, limit,
                     mimic.get("joint") if mimic is not None else None)


def read_urdf(path: str | os.PathLike) -> UrdfModel:
    """Reads the links and joints of a URDF file.

    Parameters:
        path: the .urdf file (XML, root element <robot>).

    Raises UrdfError (one line naming the file and the link or joint) for a file that is not
    URDF, a malformed number, a duplicate name, a joint that names an unknown link, a
    non-physical inertia.
    """
    path = Path(path)
    r = _Reader(path.name)
    try:
        root = parse_xml(path).getroot()
    except FreeFloatError as e:
        raise UrdfError(str(e)) from None
    except OSError as e:
        raise UrdfError(f"{path.name}: cannot be read ({e.strerror})") from None
    if root.tag != "robot":
        raise UrdfError(f"{path.name}: not a URDF file (root element <{root.tag}>, not <robot>)")
    links: dict[str, Inertia] = {}
    problems: dict[str, str] = {}
    shapes, colors = {}, materials(root)
    for el in root.findall("link"):
        name = el.get("name")
        if not name:
            raise r.error("<link>", "has no name")
        if name in links:
            raise r.error(f"link '{name}'", "defined twice")
        links[name], why = _inertia(r, el)
        shapes[name] = link_shapes(el, colors)
        if why is not None:
            problems[name] = why
    joints, names = [], set()
    for el in root.findall("joint"):
        if not el.get("name"):
            raise r.error("<joint>", "has no name")
        j = _joint(r, el)
        if j.name in names:
            raise r.error(f"joint '{j.name}'", "defined twice")
        names.add(j.name)
        for end in (j.parent, j.child):
            if end not in links:
                raise r.error(f"joint '{j.name}'", f"names link '{end}', which is not defined")
        joints.append(j)
    if not links:
        raise UrdfError(f"{path.name}: not a URDF robot (no <link>)")
    notices = _consistent(r, links, problems)
    return UrdfModel(root.get("name") or path.stem, path, links, joints, tuple(notices), shapes)
