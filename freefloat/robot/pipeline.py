"""A URDF's way to the FMU set of ``freefloat fmus``, as a pipeline: each stage one module,
entered once, its output the next stage's input.

    read the URDF file            read.read_urdf         -> UrdfModel (links, joints)
    reduce its tree               tree.reduce_tree       -> Robot (the FMUs' numbers)
    mount it on its satellite     mount.mount            -> Robot (bodies checked for the FMUs)
    arrange the Table 4 run       arrange.arrange        -> Arranged (q0, start values by FMU)
    write the FMUs and the SSP    write.write            -> files, the Table 4 amplitude

No stage calls back into an earlier one; each reads only what the one before handed on. What
they share is data and formulas: the robot's types (:mod:`~freefloat.robot.model`), the
geometry (:mod:`~freefloat.robot.geometry`) and the FMU file format
(:mod:`~freefloat.robot.fmu_writer`). Before the arrange stage, dist/ is checked to have the
FMUs and the descriptions of the robot's joint count, so that nothing is written for a robot
the build cannot take.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np

from freefloat.errors import FreeFloatError
from freefloat.robot.arrange import CHAPTER_AMPLITUDE, Arranged, arrange
from freefloat.robot.fmu_writer import start_values
from freefloat.robot.geometry import Placement
from freefloat.robot.model import Robot
from freefloat.robot.mount import DEFAULT_SATELLITE, Satellite, mount
from freefloat.robot.read import UrdfModel, read_urdf
from freefloat.robot.tree import reduce_tree
from freefloat.robot.write import FMUS, ROBOT_FMUS, write


@dataclass(frozen=True)
class Written:
    robot: Robot
    q0: np.ndarray
    amplitude: float  # m, of the Table 4 motion
    files: list[Path]
    notices: tuple[str, ...]
    q0_deg: np.ndarray | None = None    # the q0 as given or found (deg)
    q0_how: str = ""                     # how q0 was chosen, with its condition numbers
    direction: np.ndarray | None = None  # u, the motion's unit direction (6 decimals)
    satellite: Satellite | None = None   # None: --base-as-is


def read_robot(path: str | os.PathLike, ee: str,
               ee_offset: Placement | None = None) -> Robot:
    """Reads the free-floating robot of a URDF file, its tree from the root link, ``ee`` the
    end-effector link (the stages read and tree).

    Parameters:
        path: the URDF file.
        ee: name of the end-effector link; its frame is the end-effector frame.
        ee_offset: optional placement of the end-effector frame in the ee link's frame.

    Raises UrdfError (one line, naming the joint or link) for a file that is not URDF, a link
    with two parents, a missing ee link, a prismatic, floating, planar or mimic joint on the
    chain, fewer than 6 joints on the chain or more than 24 in all, a non-physical inertia.
    """
    return reduce_tree(read_urdf(path), ee, ee_offset)


@dataclass(frozen=True)
class Planned:
    """The mounted robot and its arranged run, before anything is written."""

    robot: Robot
    arranged: Arranged
    satellite: Satellite | None


def plan(urdf: str | Path, ee: str, dist: str | Path, *, ee_offset: Placement | None = None,
         satellite: Satellite | None = None, base_as_is: bool = False,
         q0_deg: list[float] | None = None, amplitude: float | None = None,
         direction: list[float] | None = None, locks: dict[str, float] | None = None,
         freeze: Sequence[str] = (), fmi: int = 2, ee2: str | None = None) -> Planned:
    """The stages read, tree, mount and arrange of :func:`write_fmus` (same parameters)."""
    dist = Path(dist)
    if base_as_is and satellite is not None:
        raise FreeFloatError("a satellite and base_as_is exclude each other: --base-as-is takes "
                             "the URDF's root as the spacecraft, --base-*/--mount-* mount it")
    if not base_as_is:
        satellite = satellite or DEFAULT_SATELLITE
    model = read_urdf(urdf)
    robot = mount(reduce_tree(model, ee, ee_offset, lock_values(model, locks), freeze, ee2),
                  satellite)
    _check_dist(dist, robot.n)
    if fmi == 3:
        _check_dist(dist / "fmi3", robot.n)
    arranged = arrange(robot, q0_deg, start_values(dist / "plant.fmu", "target.com"),
                       amplitude=amplitude or CHAPTER_AMPLITUDE,
                       direction=None if direction is None else np.asarray(direction, float))
    return Planned(robot, arranged, satellite)


def write_fmus(urdf: str | Path, ee: str, out: str | Path, dist: str | Path, *,
               ee_offset: Placement | None = None, satellite: Satellite | None = None,
               base_as_is: bool = False, q0_deg: list[float] | None = None,
               amplitude: float | None = None, direction: list[float] | None = None,
               locks: dict[str, float] | None = None, freeze: Sequence[str] = (),
               fmi: int = 2, ee2: str | None = None) -> Written:
    """Writes the six FMUs, freefloat.ssp and variants/ for the robot of a URDF file.

    Parameters:
        urdf: the URDF file; ee: the end-effector link; out: the output folder (created; the
            files it already has of these names are replaced); dist: the folder with the
            shipped FMUs (dist/).
        ee_offset: the end-effector frame in the ee link's frame; satellite: put the URDF's
            root on this base (default: :data:`~freefloat.robot.mount.DEFAULT_SATELLITE`, the
            chapter's satellite with the root at its origin); base_as_is: put it on nothing,
            the root link is the spacecraft (not with ``satellite``); q0_deg: initial joint
            angles (deg; default: found, :mod:`~freefloat.robot.search`); amplitude: of the
            Table 4 motion (m; default the largest of write.AMPLITUDES that stays in the
            workspace); direction: of the motion (default: base CoM to target CoM);
            locks: joint -> value (deg; m for a prismatic joint) it is locked at (``--lock``);
            freeze: links whose branch is frozen at zero (``--freeze``; every other branch is
            active, DESIGN §18); fmi: 3 for the FMI 3.0 forms of the six FMUs, without an SSP
            (:mod:`~freefloat.robot.write`); ee2: a second end-effector link (``--ee2``, on a
            branch off the ee's chain): its pose task's parameters, and in the SSP a second
            trajectory instance ``trajectory2`` holding its pose at q0.

    Everything is checked before anything is written (UrdfError or FreeFloatError, one line).
    """
    p = plan(urdf, ee, dist, ee_offset=ee_offset, satellite=satellite, base_as_is=base_as_is,
             q0_deg=q0_deg, amplitude=amplitude, direction=direction, locks=locks,
             freeze=freeze, fmi=fmi, ee2=ee2)
    files, amplitude = write(p.robot, p.arranged, Path(dist), Path(out), amplitude, fmi)
    t = p.arranged.values["trajectory"]
    c = p.arranged.configuration
    return Written(p.robot, p.arranged.q0, amplitude, files, p.robot.notices, c.q0_deg, c.how,
                   np.array([t[f"u[{k}]"] for k in (1, 2, 3)]), p.satellite)


def lock_values(model: UrdfModel, locks: dict[str, float] | None) -> dict[str, float]:
    """``--lock`` values in the tree stage's units: deg to rad but for prismatic joints (m)."""
    kinds = {j.name: j.type for j in model.joints}
    return {name: value if kinds.get(name) == "prismatic" else math.radians(value)
            for name, value in (locks or {}).items()}


def _check_dist(dist: Path, n: int) -> None:
    """dist/ (or dist/fmi3/) has the six FMUs and the build's descriptions of the robot FMUs
    for n joints."""
    missing = [name for name in FMUS if not (dist / f"{name}.fmu").is_file()]
    if missing:
        raise FreeFloatError(f"{dist}: no {missing[0]}.fmu (build dist/ first: make build)")
    for name in ROBOT_FMUS:
        if not (dist / "descriptions" / name / str(n) / "modelDescription.xml").is_file():
            raise FreeFloatError(f"{dist}: no description of {name}.fmu for {n} joints "
                                 "(build dist/ first: make build)")


def degrees(q: np.ndarray) -> str:
    return ", ".join(f"{math.degrees(a):.6g}" for a in q)
