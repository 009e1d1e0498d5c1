"""A URDF's way to the FMU set of ``freefloat fmus``, as a pipeline: each stage one module,
entered once, its output the next stage's input.

    read the URDF file            read.read_urdf         -> UrdfModel (links, joints)
    reduce its tree to the chain  tree.reduce_tree       -> Robot (the FMUs' numbers)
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

import numpy as np

from freefloat.errors import FreeFloatError
from freefloat.robot.arrange import arrange
from freefloat.robot.fmu_writer import start_values
from freefloat.robot.geometry import Placement
from freefloat.robot.model import Robot
from freefloat.robot.mount import Satellite, mount
from freefloat.robot.read import read_urdf
from freefloat.robot.tree import reduce_tree
from freefloat.robot.write import FMUS, ROBOT_FMUS, write


@dataclass(frozen=True)
class Written:
    robot: Robot
    q0: np.ndarray
    amplitude: float  # m, of the Table 4 motion
    files: list[Path]
    notices: tuple[str, ...]


def read_robot(path: str | os.PathLike, ee: str,
               ee_offset: Placement | None = None) -> Robot:
    """Reads the free-floating robot of a URDF file, from its root link to the link ``ee``
    (the stages read and tree).

    Parameters:
        path: the URDF file.
        ee: name of the end-effector link; its frame is the end-effector frame.
        ee_offset: optional placement of the end-effector frame in the ee link's frame.

    Raises UrdfError (one line, naming the joint or link) for a file that is not URDF, a link
    with two parents, a missing ee link, a prismatic, floating, planar or mimic joint on the
    chain, fewer than 6 (or more than 12) joints, a non-physical inertia.
    """
    return reduce_tree(read_urdf(path), ee, ee_offset)


def write_fmus(urdf: str | Path, ee: str, out: str | Path, dist: str | Path, *,
               ee_offset: Placement | None = None, satellite: Satellite | None = None,
               q0_deg: list[float] | None = None) -> Written:
    """Writes the six FMUs, freefloat.ssp and variants/ for the robot of a URDF file.

    Parameters:
        urdf: the URDF file; ee: the end-effector link; out: the output folder (created; the
            files it already has of these names are replaced); dist: the folder with the
            shipped FMUs (dist/).
        ee_offset: the end-effector frame in the ee link's frame; satellite: put the URDF's
            root on this base; q0_deg: initial joint angles (deg; default: see
            :func:`~freefloat.robot.arrange.initial_configuration`).

    Everything is checked before anything is written (UrdfError or FreeFloatError, one line).
    """
    dist, out = Path(dist), Path(out)
    model = read_urdf(urdf)
    robot = mount(reduce_tree(model, ee, ee_offset), satellite)
    _check_dist(dist, robot.n)
    arranged = arrange(robot, q0_deg, start_values(dist / "plant.fmu", "target.com"))
    files, amplitude = write(robot, arranged, dist, out)
    return Written(robot, arranged.q0, amplitude, files, robot.notices)


def _check_dist(dist: Path, n: int) -> None:
    """dist/ has the six FMUs and the build's descriptions of the robot FMUs for n joints."""
    missing = [name for name in FMUS if not (dist / f"{name}.fmu").is_file()]
    if missing:
        raise FreeFloatError(f"{dist}: no {missing[0]}.fmu (build dist/ first: make build)")
    for name in ROBOT_FMUS:
        if not (dist / "descriptions" / name / str(n) / "modelDescription.xml").is_file():
            raise FreeFloatError(f"{dist}: no description of {name}.fmu for {n} joints "
                                 "(build dist/ first: make build)")


def degrees(q: np.ndarray) -> str:
    return ", ".join(f"{math.degrees(a):.6g}" for a in q)
