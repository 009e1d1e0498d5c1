"""Stage 3 of a URDF's way (:mod:`freefloat.robot.pipeline`), mount: the arm on its satellite.

An arm whose URDF root is a small flange goes on a satellite base: by default the chapter's
(:data:`DEFAULT_SATELLITE`: 140 kg, CoM at its origin, diag(18, 20, 22) kg m2, the URDF's root
at its origin), else the one of ``--base-*`` and ``--mount-*`` (each number not given the
chapter's). The root's inertia is lumped into the base, the frames of the joints on it (the
first joint's of a serial arm) move by the mount placement. With ``--base-as-is`` (no
satellite) the robot is its URDF's: the root link is the spacecraft. Either way every body is
then checked as the FMUs need it (positive mass and inertia), before anything is written.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from freefloat.errors import UrdfError
from freefloat.robot.geometry import Inertia, Placement, inertia_tensor, matrix_to_rpy
from freefloat.robot.model import Body, Joint, Robot

#: The chapter's base (DESIGN §2): mass, CoM, inertia about the CoM.
CHAPTER_BASE = Body(140.0, np.zeros(3), np.array([18.0, 20.0, 22.0, 0.0, 0.0, 0.0]))


@dataclass(frozen=True)
class Satellite:
    """The base an arm is mounted on (``--base-*``, ``--mount-*``)."""

    base: Body
    mount: Placement


#: What ``freefloat fmus`` mounts a URDF's root on unless told otherwise (DESIGN §13).
DEFAULT_SATELLITE = Satellite(CHAPTER_BASE, Placement.identity())


def mount(robot: Robot, satellite: Satellite | None) -> Robot:
    """The robot on ``satellite`` (as it is without one), its bodies checked for the FMUs."""
    if satellite is not None:
        robot = on_satellite(robot, satellite.base, satellite.mount)
    _check_physical_for_fmus(robot)
    return robot


def on_satellite(robot: Robot, base: Body = CHAPTER_BASE,
                 mount: Placement | None = None) -> Robot:
    """The arm of ``robot`` with its root link fixed to a satellite ``base`` at ``mount``.

    base: the satellite's mass, CoM and inertia about its CoM, in its own frame (the new world
        frame at t = 0); mount: the root link's frame in the satellite frame (identity if None).
    """
    mount = mount or Placement.identity()
    root = Inertia(robot.base.mass, robot.base.com,
                   inertia_tensor(robot.base.inertia)).moved(mount)
    lumped = Inertia(base.mass, np.asarray(base.com, float), inertia_tensor(base.inertia)) + root
    joints = tuple(_moved(j, mount) if up == 0 else j for j, up in zip(robot.joints, robot.tree))
    drawing = tuple(dataclasses.replace(d, placement=mount * d.placement) if d.body == 0 else d
                    for d in robot.drawing)
    return dataclasses.replace(robot, base=Body.of(lumped), joints=joints, drawing=drawing)


def _moved(joint: Joint, mount: Placement) -> Joint:
    """A joint on the root link (parent 0), its frame moved by the mount placement."""
    placed = mount * joint.placement()
    return dataclasses.replace(joint, xyz=placed.p, rpy=matrix_to_rpy(placed.R))


def _check_physical_for_fmus(robot: Robot) -> None:
    """The FMUs model every body as a rigid body of positive mass and inertia (they refuse
    anything else at initialization): checked here, before anything is written."""
    what = robot.source.name
    bodies = [(robot.base, f"the base '{robot.base_link}'",
               " (give --base-mass and --base-inertia)")]
    bodies += [(j.link, f"joint '{j.name}''s link", "") for j in robot.joints]
    for body, name, hint in bodies:
        smallest = np.linalg.eigvalsh(inertia_tensor(body.inertia))[0]
        if not (body.mass > 0 and smallest > 0):
            raise UrdfError(f"{what}: {name} has mass {body.mass:g} kg and smallest principal "
                            f"moment {smallest:g} kg m2 after lumping: the FMUs need both > 0"
                            + hint)
