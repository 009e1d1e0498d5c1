"""Stage 5 of a URDF's way (:mod:`freefloat.robot.pipeline`), write: the FMU set and its SSP.

The FMUs are dist/'s (the same linux64 and win64 binaries and sources/), each that needs
the robot with a ``resources/parameters.txt`` and its ``modelDescription.xml`` rewritten by
:mod:`freefloat.robot.fmu_writer`: plant, controller and controller_gj get the robot, of any
joint count from 6 to 24 (their description is the build's for that count, and the file's
``joints`` line makes the binary build the same table at instantiation; a tree's parents and
ee joint, DESIGN §18, and the controllers' rest pose q0 with it), the trajectory the
Table 4 motion, the target (DESIGN §17) its start pose at this robot's hand; adaptation and
sensor are copied as they are. The plant also carries ``resources/drawing.json``, every URDF
link where the replay draws it (DESIGN §14). ``freefloat.ssp`` and ``variants/`` are then
generated from those FMUs by the SSP generator, so every parameter set carries the robot's
numbers; a robot with a second end-effector (``--ee2``, DESIGN §18) takes the table's option
``ee2``: a second trajectory instance, ``trajectory2``, for its reference in every variant
(:func:`_options`). The Table 4 amplitude is the largest that keeps the staged set's run in the
workspace, which only a run tells: the trajectory FMU is written again with it.

With ``fmi=3`` the seven FMUs written are the FMI 3.0 forms (dist/fmi3/, DESIGN §19) with the
same start values, parameter files and drawing, their descriptions the build's for the joint
count (dist/fmi3/descriptions/); the FMI 2.0 set is still staged and run to choose the
amplitude, but neither it nor an SSP is written: SSP 1.0 wires FMI 2.0 FMUs only.
"""

from __future__ import annotations

import logging
import math
import shutil
import tempfile
from pathlib import Path

import numpy as np

from freefloat.errors import FreeFloatError, UrdfError
from freefloat.robot.arrange import Arranged
from freefloat.robot.fmu_writer import fmi2_guid, start_values, write_fmu
from freefloat.robot.model import Robot
from freefloat.robot.shapes import drawing_json

FMUS = ("plant", "controller", "controller_gj", "adaptation", "trajectory", "sensor", "target")
ROBOT_FMUS = ("plant", "controller", "controller_gj")
#: The whole robot as the replay draws it, in the plant FMU (freefloat/robot/shapes.py).
DRAWING = "resources/drawing.json"
#: The Table 4 amplitudes tried, largest first (m); the chapter's is the first.
AMPLITUDES = (0.3, 0.2, 0.15, 0.1, 0.05)


def write(robot: Robot, arranged: Arranged, dist: Path, out: Path,
          amplitude: float | None = None, fmi: int = 2) -> tuple[list[Path], float]:
    """Writes the seven FMUs, freefloat.ssp and variants/ into ``out`` (staged in a hidden folder
    of it, then moved: the files it already has of these names are replaced); returns the
    files written and the Table 4 amplitude (m): ``amplitude`` if given (``--amplitude``, its
    run checked as each trial's), else the largest of AMPLITUDES that stays in the
    workspace. ``fmi=3``: the seven FMI 3.0 FMUs instead, and no SSP (the module's docstring)."""
    values = arranged.values
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=out, prefix=".fmus-") as tmp:
        stage = Path(tmp)
        drawing = {DRAWING: drawing_json(robot.name, robot.drawing)}
        for name in FMUS:
            if name in ROBOT_FMUS:
                write_fmu(dist / f"{name}.fmu", stage / f"{name}.fmu", values[name],
                          joints=robot.n, descriptions=dist / "descriptions",
                          extra=drawing if name == "plant" else None)
            elif name == "target":  # the capture's target (DESIGN §17), at this robot's hand
                write_fmu(dist / "target.fmu", stage / "target.fmu",
                          _target_start(dist, values["trajectory"]))
            elif name in values:
                write_fmu(dist / f"{name}.fmu", stage / f"{name}.fmu", values[name])
            else:
                shutil.copyfile(dist / f"{name}.fmu", stage / f"{name}.fmu")
        options = _options(values)
        _write_ssp(stage, options)
        chapter = float(start_values(dist / "trajectory.fmu", "A")[0])
        tried = (chapter, *[x for x in AMPLITUDES if x < chapter]) if amplitude is None \
            else (amplitude,)
        amplitude = _amplitude(stage, robot, tried)
        if amplitude != chapter:
            values = {**values, "trajectory": {**values["trajectory"], "A": amplitude}}
            write_fmu(dist / "trajectory.fmu", stage / "trajectory.fmu", values["trajectory"])
            _write_ssp(stage, options)
        if fmi == 3:
            stage = _write_fmi3(robot, values, dist, stage / ".fmi3")
        files = []
        for path in sorted(stage.rglob("*")):
            if path.is_file():
                target = out / path.relative_to(stage)
                target.parent.mkdir(parents=True, exist_ok=True)
                path.replace(target)
                files.append(target)
    return files, amplitude


def _target_start(dist: Path, trajectory: dict[str, float]) -> dict[str, float]:
    """r0 and quat0 of the target (DESIGN §17): dist/'s target start pose relative to dist/'s
    end-effector at q0 (its trajectory's p0, quat0), composed onto this robot's (``trajectory``:
    its p0[k], quat0[k])."""
    from freefloat.robot.geometry import quaternion_matrix, quaternion_wxyz

    def pose(fmu: Path, p: str, q: str) -> tuple[np.ndarray, np.ndarray]:
        return start_values(fmu, p), quaternion_matrix(start_values(fmu, q))

    p_ee, r_ee = pose(dist / "trajectory.fmu", "p0", "quat0")
    p_t, r_t = pose(dist / "target.fmu", "r0", "quat0")
    p_new = np.array([trajectory[f"p0[{k}]"] for k in (1, 2, 3)])
    r_new = quaternion_matrix([trajectory[f"quat0[{k}]"] for k in (1, 2, 3, 4)])
    r0 = p_new + r_new @ r_ee.T @ (p_t - p_ee)  # the pose relative to the hand, kept
    quat0 = quaternion_wxyz(r_new @ r_ee.T @ r_t)
    return {**{f"r0[{k}]": float(r0[k - 1]) for k in (1, 2, 3)},
            **{f"quat0[{k}]": float(quat0[k - 1]) for k in (1, 2, 3, 4)}}


def _write_fmi3(robot: Robot, values: dict[str, dict[str, float]], dist: Path,
                stage: Path) -> Path:
    """The FMI 3.0 forms of the seven FMUs, with the FMI 2.0 set's start values, in ``stage``."""
    stage.mkdir()
    drawing = {DRAWING: drawing_json(robot.name, robot.drawing)}
    for name in FMUS:
        source, target = dist / "fmi3" / f"{name}.fmu", stage / f"{name}.fmu"
        if name in ROBOT_FMUS:
            write_fmu(source, target, values[name], joints=robot.n,
                      descriptions=dist / "fmi3" / "descriptions",
                      extra=drawing if name == "plant" else None,
                      table_guid=fmi2_guid(dist, name, robot.n))
        elif name == "target":  # at this robot's hand, as in the FMI 2.0 set
            write_fmu(source, target, _target_start(dist, values["trajectory"]),
                      table_guid=fmi2_guid(dist, name))
        elif name in values:
            write_fmu(source, target, values[name], table_guid=fmi2_guid(dist, name))
        else:
            shutil.copyfile(source, target)
    return stage


def _table() -> Path:
    """ssp/system.toml of the checkout whose dist/ the FMUs come from."""
    where = Path(__file__).resolve().parents[2] / "ssp" / "system.toml"
    if not where.is_file():
        raise FreeFloatError(f"the SSP system table {where} is missing")
    return where


def _amplitude(stage: Path, robot: Robot, tried: tuple[float, ...]) -> float:
    """The largest amplitude of the Table 4 motion that stays in the workspace: its run without
    adaptation keeps cond(H_em) below the controller's cond_max (the limit past which the
    controller's pseudo-inverse is damped) and ends without an error. One 20 s run per
    candidate (under a second each): a workspace of a free-floating arm depends on how its
    base moves, which only the dynamics tells."""
    from freefloat.cosim.master import simulate
    limit = float(start_values(stage / "controller.fmu", "cond_max")[0])
    worst = {}
    fmu_log = logging.getLogger("freefloat.fmu")  # a trial's near-singular warnings are expected
    for a in tried:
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
    every = "every amplitude" if len(tried) > 1 else "--amplitude"
    raise UrdfError(f"{robot.source.name}: the Table 4 motion leaves the workspace at q0 for "
                    f"{every} (largest cond(H_em) without adaptation, limit {limit:g}: "
                    f"{shown}); give another --q0, --amplitude or --direction")


def _options(values: dict[str, dict[str, float]]) -> dict[str, dict[str, dict[str, float]]]:
    """The options of ssp/system.toml the robot takes, with its values of their sets: ee2
    (``--ee2``, DESIGN §18), the trajectory2 set the second end-effector's pose at q0, held
    (arrange.py); none for a robot without one, whose SSP is the build's table's."""
    if "trajectory2" not in values:
        return {}
    return {"ee2": {"trajectory2": values["trajectory2"]}}


def _write_ssp(stage: Path, options: dict[str, dict[str, dict[str, float]]]) -> None:
    """freefloat.ssp and variants/ of the staged FMUs, by the build's own SSP generator (with
    the table's ``options`` merged in)."""
    from freefloat.sspgen import writer
    from freefloat.sspgen.package import PackageError
    from freefloat.sspgen.system import GenerateError
    fmus = [stage / f"{name}.fmu" for name in FMUS]
    sources = stage / ".ssp-sources"
    try:
        writer.write_archives(_table(), fmus, sources, ssp=stage / "freefloat.ssp",
                              variants_dir=stage / "variants", options=options)
    except (GenerateError, PackageError) as e:  # the generator's own one-line messages
        raise FreeFloatError(f"the SSP of the robot's FMUs: {e}") from None
    finally:
        shutil.rmtree(sources, ignore_errors=True)
