"""``freefloat fmus ROBOT.urdf --ee LINK --out DIR``: the FMU set and SSP for a user's robot.

The six FMUs are dist/'s (the same linux64 and win64 binaries and sources/), each that needs
the robot with a ``resources/parameters.txt`` and its ``modelDescription.xml`` rewritten by
:mod:`freefloat.robot.fmu_writer`: plant, controller and controller_gj get the robot, of any
joint count from 6 to 12 (their description is the build's for that count, and the file's
``joints`` line makes the binary build the same table at instantiation; the
plant also q0 and the URDF's joint limits, the controllers the rest pose at q0 as their input
start values), the trajectory the Table 4 motion's start pose,
direction and amplitude; adaptation and sensor are copied as they are. ``freefloat.ssp`` and
``variants/`` are then generated from those FMUs by the SSP generator, so every parameter set
carries the robot's numbers.
"""

from __future__ import annotations

import logging
import math
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from freefloat.errors import FreeFloatError, UrdfError
from freefloat.robot.arrange import (
    initial_configuration,
    on_satellite,
    quaternion_wxyz,
    trajectory_parameters,
)
from freefloat.robot.chain import Body, Robot, read_robot
from freefloat.robot.fmu_writer import write_fmu
from freefloat.robot.spatial import Placement

FMUS = ("plant", "controller", "controller_gj", "adaptation", "trajectory", "sensor")
ROBOT_FMUS = ("plant", "controller", "controller_gj")


@dataclass(frozen=True)
class Satellite:
    """The base an arm is mounted on (``--base-*``, ``--mount-*``)."""

    base: Body
    mount: Placement


@dataclass(frozen=True)
class Written:
    robot: Robot
    q0: np.ndarray
    amplitude: float  # m, of the Table 4 motion
    files: list[Path]
    notices: tuple[str, ...]


def _starts(fmu: Path, name: str) -> np.ndarray:
    """Start values of the scalar `name` or of the array name[1..n] of an FMU."""
    import fmpy
    md = fmpy.read_model_description(str(fmu), validate=False)
    return np.array([float(v.start) for v in md.modelVariables
                     if v.name == name or (v.name.startswith(name + "[")
                                           and v.name[len(name) + 1:-1].isdigit())])


def _table() -> Path:
    """ssp/system.toml of the checkout whose dist/ the FMUs come from."""
    where = Path(__file__).resolve().parents[2] / "ssp" / "system.toml"
    if not where.is_file():
        raise FreeFloatError(f"the SSP system table {where} is missing")
    return where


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
    robot = read_robot(urdf, ee, ee_offset)
    if satellite is not None:
        robot = on_satellite(robot, satellite.base, satellite.mount)
    missing = [name for name in FMUS if not (dist / f"{name}.fmu").is_file()]
    if missing:
        raise FreeFloatError(f"{dist}: no {missing[0]}.fmu (build dist/ first: make build)")
    for name in ROBOT_FMUS:
        if not (dist / "descriptions" / name / str(robot.n) / "modelDescription.xml").is_file():
            raise FreeFloatError(f"{dist}: no description of {name}.fmu for {robot.n} joints "
                                 "(build dist/ first: make build)")
    q0 = initial_configuration(robot, q0_deg)
    _check_physical_for_fmus(robot)
    values = _start_values(robot, q0, dist)
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=out, prefix=".fmus-") as tmp:
        stage = Path(tmp)
        for name in FMUS:
            if name in ROBOT_FMUS:
                write_fmu(dist / f"{name}.fmu", stage / f"{name}.fmu", values[name],
                          joints=robot.n, descriptions=dist / "descriptions")
            elif name in values:
                write_fmu(dist / f"{name}.fmu", stage / f"{name}.fmu", values[name])
            else:
                shutil.copyfile(dist / f"{name}.fmu", stage / f"{name}.fmu")
        _write_ssp(stage)
        chapter = float(_starts(dist / "trajectory.fmu", "A")[0])
        amplitude = _amplitude(stage, robot, chapter)
        if amplitude != chapter:
            write_fmu(dist / "trajectory.fmu", stage / "trajectory.fmu",
                      {**values["trajectory"], "A": amplitude})
            _write_ssp(stage)
        files = []
        for path in sorted(stage.rglob("*")):
            if path.is_file():
                target = out / path.relative_to(stage)
                target.parent.mkdir(parents=True, exist_ok=True)
                path.replace(target)
                files.append(target)
    return Written(robot, q0, amplitude, files, robot.notices)


def _start_values(robot: Robot, q0: np.ndarray, dist: Path) -> dict[str, dict[str, float]]:
    """What each robot FMU gets in its resources/parameters.txt, by FMU name."""
    params = robot.parameters()
    target_com = _starts(dist / "plant.fmu", "target.com")
    plant = {**params, **robot.limit_parameters(),
             **{f"q0[{k + 1}]": float(a) for k, a in enumerate(q0)}}
    controller = {**params, **_rest_pose(robot, q0)}
    return {"plant": plant, "controller": controller, "controller_gj": controller,
            "trajectory": trajectory_parameters(robot, q0, target_com)}


#: The Table 4 amplitudes tried, largest first (m); the chapter's is the first.
AMPLITUDES = (0.3, 0.2, 0.15, 0.1, 0.05)


def _amplitude(stage: Path, robot: Robot, chapter: float) -> float:
    """The largest amplitude of the Table 4 motion that stays in the workspace: its run without
    adaptation keeps cond(H_em) below the controller's cond_max (the limit past which the
    controller's pseudo-inverse is damped) and ends without an error. One 20 s run per
    candidate (under a second each): a workspace of a free-floating arm depends on how its
    base moves, which only the dynamics tells."""
    from freefloat.cosim.master import simulate
    limit = float(_starts(stage / "controller.fmu", "cond_max")[0])
    worst = {}
    fmu_log = logging.getLogger("freefloat.fmu")  # a trial's near-singular warnings are expected
    for a in (chapter, *[x for x in AMPLITUDES if x < chapter]):
        disabled, fmu_log.disabled = fmu_log.disabled, True
        try:
            r = simulate(stage / "freefloat.ssp", "NoAdaptation", overrides=[f"trajectory.A={a}"],
                         record=["controller.cond"], progress=False)
        except FreeFloatError:
            worst[a] = math.inf
            continue
        finally:
            fmu_log.disabled = disabled
        worst[a] = float(np.max(r.data["controller.cond"]))
        if worst[a] < limit:
            return a
    shown = ", ".join(f"{a:g} m: {c:.3g}" for a, c in worst.items())
    raise UrdfError(f"{robot.source.name}: the Table 4 motion leaves the workspace at q0 for "
                    f"every amplitude (largest cond(H_em) without adaptation, limit {limit:g}: "
                    f"{shown}); give another --q0")


def _rest_pose(robot: Robot, q0: np.ndarray) -> dict[str, float]:
    """The controllers' input start values: the plant's initial state (q0 at rest, the
    end-effector pose there) and the reference on it, as the binaries compute them for the
    chapter's robot, so that a controller run alone starts with zero error."""
    _, ee = robot.forward_kinematics(q0)
    quat = quaternion_wxyz(ee.R)
    out = {f"q[{k + 1}]": float(a) for k, a in enumerate(q0)}
    for port, values in (("ee.r", ee.p), ("ee.quat", quat), ("ref.r", ee.p), ("ref.quat", quat)):
        out.update({f"{port}[{k + 1}]": float(v) for k, v in enumerate(values)})
    return out


def _check_physical_for_fmus(robot: Robot) -> None:
    """The FMUs model every body as a rigid body of positive mass and inertia (they refuse
    anything else at initialization): checked here, before anything is written."""
    what = robot.source.name
    bodies = [(robot.base, f"the base '{robot.base_link}'",
               " (give --base-mass and --base-inertia)")]
    bodies += [(j.link, f"joint '{j.name}''s link", "") for j in robot.joints]
    for body, name, hint in bodies:
        xx, yy, zz, xy, yz, xz = body.inertia
        smallest = np.linalg.eigvalsh(np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]))[0]
        if not (body.mass > 0 and smallest > 0):
            raise UrdfError(f"{what}: {name} has mass {body.mass:g} kg and smallest principal "
                            f"moment {smallest:g} kg m2 after lumping: the FMUs need both > 0"
                            + hint)


def _write_ssp(stage: Path) -> None:
    """freefloat.ssp and variants/ of the staged FMUs, by the build's own SSP generator."""
    from freefloat.sspgen import writer
    from freefloat.sspgen.package import PackageError
    from freefloat.sspgen.system import GenerateError
    fmus = [stage / f"{name}.fmu" for name in FMUS]
    sources = stage / ".ssp-sources"
    try:
        writer.write_archives(_table(), fmus, sources, ssp=stage / "freefloat.ssp",
                              variants_dir=stage / "variants")
    except (GenerateError, PackageError) as e:  # the generator's own one-line messages
        raise FreeFloatError(f"the SSP of the robot's FMUs: {e}") from None
    finally:
        shutil.rmtree(sources, ignore_errors=True)


def degrees(q: np.ndarray) -> str:
    return ", ".join(f"{math.degrees(a):.6g}" for a in q)
