"""A result directory as the replay reads it back, and the replay of runs just made.

`freefloat run` writes result.csv (and parameters.json), `freefloat table4` result_<law>.csv
(and parameters_<law>.json); result<suffix>.parquet is read as well where a run wrote one. The
parameters file holds the run's parameter values after initialization, so the robot is drawn
with the placements the run used; without it the plant's start values in the archive are used.
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import TYPE_CHECKING, Mapping, Sequence

import numpy as np

from freefloat.errors import ViewError
from freefloat.view.frames import DEFAULT_RATE, PLANT, sample_run

if TYPE_CHECKING:
    from freefloat.view.robot import RobotModel
# The page and the robot model (the robot reader's geometry) are imported by the functions
# that draw: `freefloat run` imports this module for write_parameters alone, after its loop.

_RESULT = re.compile(r"^result(?:_(?P<name>.+))?\.(?P<ext>csv|parquet)$")


def parameters_file(out: Path, name: str | None) -> Path:
    """parameters.json for a lone run (name None), parameters_<name>.json for one of several."""
    return out / ("parameters.json" if name is None else f"parameters_{name}.json")


def write_parameters(out: str | Path, result, name: str | None = None) -> Path:
    """Writes a run's variant, times and parameter values (SimulationResult) beside its
    result file, for the replay (and for whoever wants to know what was run)."""
    path = parameters_file(Path(out), name)
    text = json.dumps({"variant": result.variant, "start": result.start, "stop": result.stop,
                       "step": result.step, "archive": getattr(result, "archive", ""),
                       "parameters": result.parameters}, indent=1)
    path.write_text(text + "\n", encoding="utf-8")
    return path


def read_table(path: Path) -> np.ndarray:
    """A result file as a structured array ('time' first), CSV or Parquet."""
    try:
        if path.suffix == ".parquet":
            import pyarrow.parquet as pq

            table = pq.read_table(path)
            names = table.column_names
            values = np.column_stack([table.column(c).to_numpy() for c in names])
        else:
            with open(path, encoding="utf-8") as f:
                names = f.readline().strip().split(",")
            values = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    except (OSError, ValueError) as e:
        raise ViewError(f"{path}: cannot read the result ({e})") from None
    if values.shape[1] != len(names) or not names or names[0] != "time":
        raise ViewError(f"{path}: not a result table (a header starting with 'time' and one "
                        "value per column)")
    dtype = np.dtype([(c, np.float64) for c in names])
    return np.ascontiguousarray(values, dtype=np.float64).view(dtype).reshape(-1)


def find_results(folder: Path) -> dict[str | None, Path]:
    """name -> result file in folder (None for a lone run's result.csv); Parquet wins over CSV.
    Ordered as table4.json lists its laws where there is one, else by name."""
    found: dict[str | None, Path] = {}
    for path in sorted(folder.iterdir()):
        m = _RESULT.match(path.name)
        if m and (m["name"] not in found or m["ext"] == "parquet"):
            found[m["name"]] = path
    order: list = []
    table = folder / "table4.json"
    if table.is_file():
        try:
            order = list(json.loads(table.read_text(encoding="utf-8")))
        except ValueError:
            order = []
    rank = {name: i for i, name in enumerate(order)}
    return dict(sorted(found.items(), key=lambda kv: (rank.get(kv[0], len(rank)), kv[0] or "")))


def robot_of(parameters: Mapping[str, float] | None, ssp: str | Path | None,
             where: str) -> RobotModel:
    """The robot from a run's parameters, else from the archive's plant start values."""
    from freefloat.view.robot import RobotModel

    if parameters:
        return RobotModel.from_parameters(parameters, PLANT, where)
    if ssp is None or not Path(ssp).is_file():
        raise ViewError(f"{where}: no run parameters to draw the robot from, and no archive "
                        f"{ssp or ''} to read the plant's start values from (give --ssp)")
    return RobotModel.from_archive(ssp, PLANT)


def _check_same(first: RobotModel, robot: RobotModel, name: str) -> None:
    """One page draws one robot: a run with another one (another --set of robot.* or
    target.*) is refused rather than drawn wrong."""
    if not first.same_chain(robot):
        raise ViewError(f"run '{name}' has another robot or target than the first run "
                        f"({robot.source} against {first.source}): replay them apart")


def view_directory(folder: str | Path, ssp: str | Path | None = None,
                   rate: float = DEFAULT_RATE, out: str | Path | None = None) -> Path:
    """Writes folder/replay.html (or `out`) from the result files in `folder`: every run in it
    (the Table 4 laws side by side), drawn with its own parameters where they were saved."""
    from freefloat.view.page import write_replay

    folder = Path(folder)
    if not folder.is_dir():
        raise ViewError(f"{folder}: not a result directory")
    results = find_results(folder)
    if not results:
        raise ViewError(f"{folder}: no result.csv or result_<name>.csv to replay")
    robot, runs = None, []
    for name, path in results.items():
        params_path = parameters_file(folder, name)
        params, archive = None, ssp
        if params_path.is_file():
            try:
                saved = json.loads(params_path.read_text(encoding="utf-8"))
                params = saved["parameters"]
            except (ValueError, KeyError, TypeError):
                raise ViewError(f"{params_path}: not a parameters file") from None
            if isinstance(saved.get("archive"), str) and Path(saved["archive"]).is_file():
                archive = saved["archive"]  # the run's own archive draws the whole robot
        run_robot = robot_of(params, ssp, str(params_path if params else path))
        robot = robot or run_robot.with_drawing(archive, PLANT)
        _check_same(robot, run_robot, name or "run")
        runs.append(sample_run(read_table(path), name or "run", rate=rate, where=str(path)))
    return write_replay(Path(out) if out else folder / "replay.html", robot, runs,
                        title=named(f"FreeFloat replay: {folder.name}", robot), rate=rate)


def view_results(out: str | Path, results: Mapping[str, object], rate: float = DEFAULT_RATE,
                 title: str = "FreeFloat replay", labels: Sequence[str] | None = None) -> Path:
    """Writes out/replay.html of runs just made: name -> SimulationResult, drawn with the first
    run's parameters."""
    from freefloat.view.page import write_replay
    from freefloat.view.robot import RobotModel

    names = list(results)
    first = results[names[0]]
    robot = RobotModel.from_parameters(first.parameters, PLANT)
    for name, r in results.items():
        _check_same(robot, RobotModel.from_parameters(r.parameters, PLANT), name)
    robot = robot.with_drawing(getattr(first, "archive", None), PLANT)
    runs = [sample_run(r.data, name, (labels or names)[i], rate=rate)
            for i, (name, r) in enumerate(results.items())]
    return write_replay(Path(out) / "replay.html", robot, runs, title=named(title, robot),
                        rate=rate)


def named(title: str, robot: RobotModel) -> str:
    """The page's title with the robot's name, where the archive gave one."""
    return f"{title}, {robot.name}" if robot.name and robot.name not in title else title
