"""Stage 2 of a URDF's way (:mod:`freefloat.robot.pipeline`), tree: the URDF's tree of links
reduced to the chain from its root link to the end-effector link, as the FMUs model it.

Read as Pinocchio's ``buildModelFromUrdf(path, JointModelFreeFlyer())`` reads the file, then
reduced as its ``buildReducedModel`` would reduce it with every joint off the chain locked at
zero:
- the root link is the base (the free-floating body; the world is its frame at t = 0);
- revolute and continuous joints on the chain are the robot's joints, about any axis; each
  joint frame is re-expressed so that its axis is the local z (the core's convention,
  DESIGN §13) and its link's inertia is given in that frame;
- fixed joints are merged: their child link's inertia is lumped into the parent's body;
- links off the chain (gripper fingers, other branches, mimic joints) are frozen at zero and
  lumped into the body they hang from, each reported in one notice line.
The numbers come out in the FMUs' terms (DESIGN §2): each joint's frame as xyz and
rpy (R = Rx Ry Rz) in the previous joint's frame, each link's mass, CoM and inertia about the
CoM in its joint's frame, the end-effector frame in the last joint's frame.
"""

from __future__ import annotations

import numpy as np

from freefloat.errors import UrdfError
from freefloat.robot.geometry import Inertia, Placement, axis_to_z, matrix_to_rpy
from freefloat.robot.model import Body, Joint, Robot
from freefloat.robot.read import UrdfJoint, UrdfModel

#: Fewer joints cannot move the end-effector in 6 degrees of freedom.
MIN_JOINTS = 6
#: The largest arm the FMUs are built for (their compile-time maximum size).
MAX_JOINTS = 12
_MOVING = ("revolute", "continuous")


def _tree(model: UrdfModel) -> tuple[str, dict[str, UrdfJoint], dict[str, list[UrdfJoint]]]:
    """(root link, child link -> its joint, parent link -> joints to its children)."""
    what = model.path.name
    up: dict[str, UrdfJoint] = {}
    down: dict[str, list[UrdfJoint]] = {name: [] for name in model.links}
    for j in model.joints:
        if j.child in up:
            raise UrdfError(f"{what}: link '{j.child}' has two parents (joints "
                            f"'{up[j.child].name}' and '{j.name}'): a URDF robot is a tree")
        up[j.child] = j
        down[j.parent].append(j)
    roots = [name for name in model.links if name not in up]
    if len(roots) != 1:
        listed = ", ".join(f"'{r}'" for r in roots[:5])
        raise UrdfError(f"{what}: {len(roots)} root links ({listed}): a URDF robot is one tree "
                        "with one root link")
    seen, todo = set(), [roots[0]]
    while todo:
        link = todo.pop()
        seen.add(link)
        todo.extend(j.child for j in down[link])
    lost = [name for name in model.links if name not in seen]
    if lost:
        raise UrdfError(f"{what}: link '{lost[0]}' is not connected to the root link "
                        f"'{roots[0]}' (its joints form a cycle)")
    return roots[0], up, down


def _chain(model: UrdfModel, root: str, ee: str, up: dict[str, UrdfJoint]) -> list[UrdfJoint]:
    """The joints from the root link to the ee link, root first, checked."""
    what = model.path.name
    if ee not in model.links:
        leaves = [n for n in model.links if all(j.parent != n for j in model.joints)]
        raise UrdfError(f"{what}: no link '{ee}' for the end-effector (links without children: "
                        f"{', '.join(leaves[:8])})")
    path, link = [], ee
    while link != root:
        path.append(up[link])
        link = up[link].parent
    path.reverse()
    for j in path:
        if j.type not in _MOVING + ("fixed",):
            raise UrdfError(f"{what}: joint '{j.name}' on the chain from '{root}' to '{ee}' is "
                            f"{j.type}: only revolute, continuous and fixed joints are modelled")
        if j.mimic is not None and j.type in _MOVING:
            raise UrdfError(f"{what}: joint '{j.name}' on the chain from '{root}' to '{ee}' "
                            f"mimics joint '{j.mimic}': the chain's joints must be independent")
    n = sum(j.type in _MOVING for j in path)
    if n < MIN_JOINTS:
        raise UrdfError(f"{what}: {n} revolute joints from '{root}' to '{ee}': at least "
                        f"{MIN_JOINTS} are needed to move the end-effector in 6 degrees of freedom")
    if n > MAX_JOINTS:
        raise UrdfError(f"{what}: {n} revolute joints from '{root}' to '{ee}': at most "
                        f"{MAX_JOINTS} are supported")
    return path


def reduce_tree(model: UrdfModel, ee: str, ee_offset: Placement | None = None) -> Robot:
    """The free-floating robot of a URDF model, from its root link to the link ``ee``.

    Parameters:
        model: the URDF's links and joints (stage read).
        ee: name of the end-effector link; its frame is the end-effector frame.
        ee_offset: optional placement of the end-effector frame in the ee link's frame.

    Raises UrdfError (one line, naming the joint or link) for a link with two parents, a
    missing ee link, a prismatic, floating, planar or mimic joint on the chain, fewer than 6
    (or more than 12) joints.
    """
    root, up, down = _tree(model)
    chain = _chain(model, root, ee, up)
    moving = [j for j in chain if j.type in _MOVING]
    index = {j.name: k + 1 for k, j in enumerate(moving)}  # body of each chain joint; base 0
    on_chain = {j.name for j in chain}
    body_names = ["the base"] + [f"joint '{j.name}''s link" for j in moving]
    # Each link: (its body, link frame in the body frame). The body frame of joint k is its URDF
    # joint frame turned by axis_to_z, so the link frame is R_a^T in it.
    where: dict[str, tuple[int, Placement]] = {root: (0, Placement.identity())}
    frames: dict[int, Placement] = {}  # joint k's frame in body k-1's frame
    inertia = [Inertia.zero() for _ in range(len(moving) + 1)]
    notices: list[str] = []
    todo = [root]
    while todo:
        link = todo.pop(0)
        body, oMl = where[link]
        inertia[body] = inertia[body] + model.links[link].moved(oMl)
        for j in down[link]:
            if j.name in index:
                ra = axis_to_z(j.axis)
                frames[index[j.name]] = oMl * j.origin * Placement(ra, np.zeros(3))
                where[j.child] = (index[j.name], Placement(ra.T, np.zeros(3)))
            else:
                # A fixed joint merges; any other joint off the chain is frozen at zero, where
                # its motion is the identity: either way the child rides on this body.
                where[j.child] = (body, oMl * j.origin)
                if j.name not in on_chain:
                    notices.append(_notice(model, j, ee, body_names[body]))
            todo.append(j.child)
    ee_body, oMe = where[ee]
    if ee_offset is not None:
        oMe = oMe * ee_offset
    assert ee_body == len(moving)
    joints = tuple(Joint(j.name, frames[k + 1].p, matrix_to_rpy(frames[k + 1].R),
                         Body.of(inertia[k + 1]), j.limit) for k, j in enumerate(moving))
    return Robot(model.name, model.path, root, ee, Body.of(inertia[0]), joints, oMe.p,
                 matrix_to_rpy(oMe.R), tuple(notices))


def _notice(model: UrdfModel, j: UrdfJoint, ee: str, body: str) -> str:
    mass = model.links[j.child].mass
    how = "merged (fixed joint" if j.type == "fixed" else f"frozen at zero ({j.type} joint"
    return (f"{model.path.name}: link '{j.child}' is off the chain to '{ee}': {how} "
            f"'{j.name}'), its {mass:g} kg lumped into {body}")
