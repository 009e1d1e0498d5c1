"""Stage 2 of a URDF's way (:mod:`freefloat.robot.pipeline`), tree: the URDF's tree of links as
the FMUs model it (DESIGN §13, §18), the end-effector link named.

Read as Pinocchio's ``buildModelFromUrdf(path, JointModelFreeFlyer())`` reads the file, then
reduced as its ``buildReducedModel`` would reduce it with every joint the FMUs do not move
locked at zero:
- the root link is the base (the free-floating body; the world is its frame at t = 0);
- every revolute and continuous joint is one of the robot's joints, about any axis, numbered
  as Pinocchio numbers them (depth first; its parent the joint its link hangs from, 0 the
  base); each joint frame is re-expressed so that its axis is the local z (the core's
  convention, DESIGN §13) and its link's inertia is given in that frame;
- fixed joints are merged: their child link's inertia is lumped into the parent's body;
- a branch of ``--freeze LINK``, and one whose joint the plant cannot take (a gripper's
  prismatic or mimic fingers), is frozen at zero and lumped into the body it hangs from, each
  link reported in one notice line;
- a joint of ``--lock JOINT=VALUE`` (revolute, continuous or prismatic, on the chain or off it)
  is a fixed joint at that value: what it carries is lumped into the body it hangs from;
- the end-effector may be any link but the root; the chain from the root to it must have at
  least 6 joints, the tree at most 24.
The numbers come out in the FMUs' terms (DESIGN §2): each joint's parent and its frame as xyz
and rpy (R = Rx Ry Rz) in its parent's frame, each link's mass, CoM and inertia about the CoM in
its joint's frame, the end-effector frame in its joint's frame. A serial chain (every joint's
parent the one before it, the end-effector on the last) comes out as it always has.
"""

from __future__ import annotations

import difflib
import math
from typing import Sequence

import numpy as np

from freefloat.errors import UrdfError
from freefloat.robot.geometry import (
    Inertia,
    Placement,
    axis_angle_matrix,
    axis_to_z,
    chain_mask,
    matrix_to_rpy,
)
from freefloat.robot.model import Body, Joint, Robot
from freefloat.robot.read import UrdfJoint, UrdfModel
from freefloat.robot.shapes import DrawnLink

#: Fewer joints cannot move the end-effector in 6 degrees of freedom.
MIN_JOINTS = 6
#: The most joints the FMUs are built for (their compile-time maximum size, DESIGN §18).
MAX_JOINTS = 24
_MOVING = ("revolute", "continuous")
#: What ``--lock`` can fix: the one-degree-of-freedom joints.
_LOCKABLE = _MOVING + ("prismatic",)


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
        raise UrdfError(f"{what}: {len(roots)} root links ({listed(roots)}): a URDF robot is "
                        "one tree with one root link")
    seen, todo = set(), [roots[0]]
    while todo:
        link = todo.pop()
        seen.add(link)
        todo.extend(j.child for j in down[link])
    lost = [name for name in model.links if name not in seen]
    if lost:
        raise UrdfError(f"{what}: joint '{up[lost[0]].name}' closes a loop (its link "
                        f"'{lost[0]}' is not connected to the root link '{roots[0]}'): a URDF "
                        "robot is a tree")
    return roots[0], up, down


def listed(names, limit: int = 12) -> str:
    """Names quoted, comma-separated: all of them, or the first ``limit`` and "… and N more"."""
    names = list(names)
    shown = ", ".join(f"'{n}'" for n in names[:limit])
    return shown + (f" … and {len(names) - limit} more" if len(names) > limit else "")


def unknown(kind: str, name: str, names, what: str, role: str) -> str:
    """The one line for a name that is not there: did-you-mean and the names there are."""
    names = list(names)
    close = difflib.get_close_matches(name, names, n=3, cutoff=0.6)
    hint = f"did you mean {' or '.join(repr(c) for c in close)}? " if close else ""
    return f"{what}: no {kind} '{name}' {role} ({hint}{kind}s: {listed(names)})"


def _motion(j: UrdfJoint, value: float) -> Placement:
    """A one-degree-of-freedom joint's motion at ``value`` (rad, or m for a prismatic one)."""
    if j.type == "prismatic":
        return Placement(np.eye(3), j.axis * value)
    return Placement(axis_angle_matrix(j.axis, value), np.zeros(3))


def _check_locks(model: UrdfModel, locks: dict[str, float], freeze: Sequence[str]) -> None:
    what = model.path.name
    joints = {j.name: j for j in model.joints}
    for name, value in locks.items():
        if name not in joints:
            raise UrdfError(unknown("joint", name, [j.name for j in model.joints
                                                    if j.type in _LOCKABLE], what, "to --lock"))
        j = joints[name]
        if j.type not in _LOCKABLE:
            raise UrdfError(f"{what}: --lock {name}: a {j.type} joint cannot be locked (revolute, "
                            "continuous and prismatic ones can)")
        if not j.limit.lower <= value <= j.limit.upper:
            unit, scale = ("m", 1.0) if j.type == "prismatic" else ("deg", 180 / math.pi)
            raise UrdfError(f"{what}: --lock {name}={value * scale:g} {unit} is outside its "
                            f"limits [{j.limit.lower * scale:g}, {j.limit.upper * scale:g}] {unit}")
    for link in freeze:
        if link not in model.links:
            raise UrdfError(unknown("link", link, model.links, what, "to --freeze"))


def _chain(model: UrdfModel, root: str, ee: str, up: dict[str, UrdfJoint],
           locks: dict[str, float], freeze: Sequence[str]) -> list[UrdfJoint]:
    """The joints from the root link to the ee link, root first, checked (a locked one is a
    fixed one)."""
    what = model.path.name
    if ee not in model.links:
        raise UrdfError(unknown("link", ee, [n for n in model.links if n != root], what,
                                "for the end-effector (any link but the root)"))
    path, link = [], ee
    while link != root:
        path.append(up[link])
        link = up[link].parent
    path.reverse()
    on_chain = {root} | {j.child for j in path}
    for link in freeze:
        if link in on_chain:
            raise UrdfError(f"{what}: --freeze {link}: the link is on the chain from '{root}' to "
                            f"'{ee}' (give --lock JOINT=VALUE to fix a joint of the chain)")
    for j in path:
        if j.name in locks:
            continue
        if j.type not in _MOVING + ("fixed",):
            hint = " (give --lock {}=VALUE to fix it)".format(j.name) \
                if j.type in _LOCKABLE else ""
            raise UrdfError(f"{what}: joint '{j.name}' on the chain from '{root}' to '{ee}' is "
                            f"{j.type}: only revolute, continuous and fixed joints are modelled"
                            + hint)
        if j.mimic is not None and j.type in _MOVING:
            raise UrdfError(f"{what}: joint '{j.name}' on the chain from '{root}' to '{ee}' "
                            f"mimics joint '{j.mimic}': the chain's joints must be independent "
                            f"(give --lock {j.name}=VALUE to fix it)")
    n = sum(j.type in _MOVING and j.name not in locks for j in path)
    if n < MIN_JOINTS:
        raise UrdfError(f"{what}: {n} revolute joints from '{root}' to '{ee}': at least "
                        f"{MIN_JOINTS} are needed to move the end-effector in 6 degrees of freedom")
    if n > MAX_JOINTS:
        raise UrdfError(f"{what}: {n} revolute joints from '{root}' to '{ee}': at most "
                        f"{MAX_JOINTS} are supported (give --lock JOINT=VALUE to fix some)")
    return path


def _classify(model: UrdfModel, root: str, down: dict[str, list[UrdfJoint]],
              locks: dict[str, float], frozen: dict[str, str]) -> tuple[list[UrdfJoint],
                                                                        dict[str, str]]:
    """The active joints in Pinocchio's order (DESIGN §18: depth first from the root link, a
    link's children in the order of their joints' names, as urdfdom's map of joints gives them
    to ``buildModelFromUrdf``), and why each other one off them is frozen at zero."""
    active: list[UrdfJoint] = []
    why: dict[str, str] = {}

    def visit(link: str, below: str | None) -> None:
        for j in sorted(down[link], key=lambda j: j.name):
            reason, under = None, below
            if j.name in frozen:
                reason, under = f"--freeze {frozen[j.name]}", j.name
            elif below is not None:
                reason = f"below frozen joint '{below}'"
            elif j.name in locks or j.type == "fixed":
                pass
            elif j.type in _MOVING and j.mimic is None:
                active.append(j)
            else:  # a gripper's prismatic or mimic fingers: the plant cannot take them
                reason = f"it mimics joint '{j.mimic}'" if j.mimic is not None else \
                    "the plant takes revolute and continuous joints"
                under = j.name
            if reason is not None and j.type != "fixed" and j.name not in locks:
                why[j.name] = reason
            visit(j.child, under)
    visit(root, None)
    return active, why


def _check_count(model: UrdfModel, active: list[UrdfJoint], up: dict[str, UrdfJoint],
                 chain: list[UrdfJoint], root: str) -> None:
    """At most MAX_JOINTS joints: else one line naming the branches --freeze could fold (the
    first link off the chain of each, with its joint count)."""
    if len(active) <= MAX_JOINTS:
        return
    on_chain = {root} | {j.child for j in chain}
    sizes: dict[str, int] = {}
    for j in active:
        link = j.child
        if link in on_chain:
            continue
        while up[link].parent not in on_chain:
            link = up[link].parent
        sizes[link] = sizes.get(link, 0) + 1
    shown = ", ".join(f"{link} ({k} joint{'s' if k > 1 else ''})" for link, k in sizes.items())
    raise UrdfError(f"{model.path.name}: {len(active)} joints: at most {MAX_JOINTS} are supported "
                    f"(give --freeze LINK for some of the branches off the chain: {shown})")


def reduce_tree(model: UrdfModel, ee: str, ee_offset: Placement | None = None,
                locks: dict[str, float] | None = None, freeze: Sequence[str] = (),
                ee2: str | None = None) -> Robot:
    """The free-floating robot of a URDF model: its tree from the root link, ``ee`` the
    end-effector link (DESIGN §18).

    Parameters:
        model: the URDF's links and joints (stage read).
        ee: name of the end-effector link (any link but the root); its frame is the
            end-effector frame.
        ee_offset: optional placement of the end-effector frame in the ee link's frame.
        locks: joint name -> the value (rad; m for a prismatic joint) it is locked at
            (``--lock``): a locked joint is a fixed joint of that placement, on the chain or
            off it.
        freeze: links whose branch (from the joint above them down) is frozen at zero
            (``--freeze``); every other revolute or continuous joint is active, but those a
            joint the plant cannot take carries (prismatic or mimic fingers: frozen too).
        ee2: name of a second end-effector link (``--ee2``), its frame the second
            end-effector frame: on a moving joint off the chain to ``ee``.

    Raises UrdfError (one line, naming the joint or link) for a link with two parents, a
    missing ee link, an unlocked prismatic, floating, planar or mimic joint on the chain, fewer
    than 6 joints on the chain or more than 24 in all, a lock or a freeze that does not fit,
    an ee2 link that is not there, rides on the base or on the chain to ``ee``.
    """
    locks = dict(locks or {})
    _check_locks(model, locks, freeze)
    if ee2 is not None and ee2 not in model.links:
        raise UrdfError(unknown("link", ee2, [n for n in model.links if n != ee], model.path.name,
                                f"for --ee2 (a link on a branch off the chain to '{ee}')"))
    root, up, down = _tree(model)
    chain = _chain(model, root, ee, up, locks, freeze)
    on_chain = {j.name for j in chain}
    active, why = _classify(model, root, down, locks, _frozen(model, down, freeze))
    index = {j.name: k + 1 for k, j in enumerate(active)}  # body of each joint; base 0
    body_names = ["the base"] + [f"joint '{j.name}''s link" for j in active]
    # Each link: (its body, link frame in the body frame). The body frame of joint k is its URDF
    # joint frame turned by axis_to_z, so the link frame is R_a^T in it. The links are visited
    # breadth first in the file's order (the lumping's sums in today's order).
    where: dict[str, tuple[int, Placement]] = {root: (0, Placement.identity())}
    frames: dict[int, Placement] = {}  # joint k's frame in its parent body's frame
    parent: dict[str, int] = {}
    inertia = [Inertia.zero() for _ in range(len(active) + 1)]
    notices: list[str] = list(model.notices)
    todo = [root]
    while todo:
        link = todo.pop(0)
        body, oMl = where[link]
        inertia[body] = inertia[body] + model.links[link].moved(oMl)
        for j in down[link]:
            if j.name in index:
                ra = axis_to_z(j.axis)
                frames[index[j.name]] = oMl * j.origin * Placement(ra, np.zeros(3))
                parent[j.name] = body
                where[j.child] = (index[j.name], Placement(ra.T, np.zeros(3)))
            elif j.name in locks:
                where[j.child] = (body, oMl * j.origin * _motion(j, locks[j.name]))
                notices.append(_notice(model, j, ee, body_names[body], locks[j.name]))
            else:
                # A fixed joint merges; a frozen one is at zero, where its motion is the
                # identity: either way the child rides on this body.
                where[j.child] = (body, oMl * j.origin)
                if j.name not in on_chain:
                    notices.append(_notice(model, j, ee, body_names[body], why=why.get(j.name)))
            todo.append(j.child)
    _check_count(model, active, up, chain, root)
    ee_body, oMe = where[ee]
    if ee_offset is not None:
        oMe = oMe * ee_offset
    joints = tuple(Joint(j.name, frames[k + 1].p, matrix_to_rpy(frames[k + 1].R),
                         Body.of(inertia[k + 1]), j.limit) for k, j in enumerate(active))
    parents = tuple(parent[j.name] for j in active)
    serial = parents == tuple(range(len(active))) and ee_body == len(active)
    drawing = tuple(DrawnLink(name, *where[name], model.shapes.get(name, ()), model.links[name])
                    for name in model.links)
    second = {}
    if ee2 is not None:
        ee2_body, oMe2 = where[ee2]
        _check_ee2(model, ee2, ee, ee2_body, parents, ee_body, active, up)
        second = dict(ee2_link=ee2, ee2_joint=ee2_body, ee2_xyz=oMe2.p,
                      ee2_rpy=matrix_to_rpy(oMe2.R))
    return Robot(model.name, model.path, root, ee, Body.of(inertia[0]), joints, oMe.p,
                 matrix_to_rpy(oMe.R), tuple(notices), drawing,
                 () if serial else parents, 0 if serial else ee_body, **second)


def _check_ee2(model: UrdfModel, ee2: str, ee: str, body: int, parents: tuple[int, ...],
               ee_body: int, active: list[UrdfJoint], up: dict[str, UrdfJoint]) -> None:
    """A second end-effector rides on a joint off the chain to the first (DESIGN §18): its
    task moves what the first task leaves free, which is nothing on the first's own chain."""
    what = model.path.name
    if body == 0:
        how = "is the root link" if ee2 not in up else "rides on the base (no moving joint " \
            "above it, or its branch frozen)"
        raise UrdfError(f"{what}: --ee2 {ee2}: the link {how}: a second end-effector needs a "
                        f"branch of its own off the chain to '{ee}'")
    if chain_mask(parents, ee_body)[body - 1]:
        raise UrdfError(f"{what}: --ee2 {ee2}: the link rides on joint '{active[body - 1].name}' "
                        f"of the chain to '{ee}': a second end-effector needs a branch of its own "
                        "off that chain")


def off_chain_branches(model: UrdfModel, ee: str) -> list[str]:
    """The links whose ``--freeze`` folds every branch off the chain from the root link to
    ``ee`` that has a revolute or continuous joint (the top link of each): the serial chain
    the FMUs modelled before DESIGN §18, every other branch frozen at zero."""
    root, up, down = _tree(model)
    if ee not in model.links:
        raise UrdfError(unknown("link", ee, [n for n in model.links if n != root],
                                model.path.name, "for the end-effector (any link but the root)"))
    chain, link = {root}, ee
    while link != root:
        chain.add(link)
        link = up[link].parent

    def moves(j: UrdfJoint) -> bool:
        return j.type in _MOVING or any(moves(c) for c in down[j.child])
    return [j.child for link in model.links if link in chain for j in down[link]
            if j.child not in chain and moves(j)]


def _frozen(model: UrdfModel, down: dict[str, list[UrdfJoint]],
            freeze: Sequence[str]) -> dict[str, str]:
    """Joint name -> the --freeze link whose branch it is in."""
    up = {j.child: j for j in model.joints}
    out: dict[str, str] = {}
    for link in freeze:
        todo = [up[link]] if link in up else []
        while todo:
            j = todo.pop()
            out.setdefault(j.name, link)
            todo.extend(down[j.child])
    return out


def _notice(model: UrdfModel, j: UrdfJoint, ee: str, body: str, locked: float | None = None,
            why: str | None = None) -> str:
    mass = model.links[j.child].mass
    if locked is not None:
        value = f"{locked:g} m" if j.type == "prismatic" else f"{math.degrees(locked):g} deg"
        return (f"{model.path.name}: link '{j.child}' rides on {j.type} joint '{j.name}' locked "
                f"at {value} (--lock): its {mass:g} kg lumped into {body}")
    if j.type == "fixed":
        how = f"merged (fixed joint '{j.name}')"
    else:
        how = f"frozen at zero ({j.type} joint '{j.name}', {why})"
    return (f"{model.path.name}: link '{j.child}' is off the chain to '{ee}': {how}, its "
            f"{mass:g} kg lumped into {body}")
