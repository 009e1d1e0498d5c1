"""replay.html: the scene description of a robot and its runs, and the one file that shows it.

The page is assets/replay.html with three things inlined: three.js (vendor/three.bundle.js,
bundled at set-up by build/setup.sh; MIT licence), our viewer (assets/replay.js, which draws
with three.js and computes the placement chain of every frame from the scene's numbers) and
the scene as JSON. Nothing is fetched: a Content-Security-Policy in the page forbids any
request, so the file works from disk, attached to a mail, with no server.
"""

from __future__ import annotations

import html
import json
import math
from pathlib import Path
from typing import Sequence

import numpy as np

from freefloat.errors import ViewError
from freefloat.robot.geometry import Placement
from freefloat.view.frames import RunFrames
from freefloat.view.robot import RobotModel

HERE = Path(__file__).resolve().parent
VENDOR = HERE / "vendor"
ASSETS = HERE / "assets"
THREE_BUNDLE = VENDOR / "three.bundle.js"
#: Significant digits of the numbers in the page: 1e-10 relative keeps the drawn end-effector
#: within ~1e-9 m of the plant's (joint angles to ~1e-9 rad over a reach of ~1.5 m).
DIGITS = 10


class _Numbers:
    """A flat list of floats written with DIGITS significant digits (json would write 17)."""

    def __init__(self, values) -> None:
        self.values = np.asarray(values, dtype=float).ravel()


def _encode(obj) -> str:
    """JSON of the scene, _Numbers and numpy arrays written compactly."""
    if isinstance(obj, _Numbers):
        return "[" + ",".join(f"{v:.{DIGITS}g}" for v in obj.values) + "]"
    if isinstance(obj, np.ndarray):
        return _encode(_Numbers(obj))
    if isinstance(obj, dict):
        return "{" + ",".join(json.dumps(k) + ":" + _encode(v) for k, v in obj.items()) + "}"
    if isinstance(obj, (list, tuple)):
        return "[" + ",".join(_encode(v) for v in obj) + "]"
    if isinstance(obj, float) and not math.isfinite(obj):
        raise ViewError(f"replay: non-finite number {obj} in the scene")
    return json.dumps(obj)


def _matrix(M: np.ndarray) -> _Numbers:
    """A 4x4 placement in three.js's Matrix4.fromArray order (column-major)."""
    return _Numbers(np.asarray(M, dtype=float).T)


def _box(sides: np.ndarray, axes: np.ndarray, centre) -> dict:
    return {"sides": _Numbers(sides),
            "placement": _matrix(Placement(axes, np.asarray(centre, dtype=float)).matrix())}


def _translation(p) -> np.ndarray:
    """The 4x4 translation to point p."""
    m = np.eye(4)
    m[:3, 3] = p
    return m


def robot_scene(robot: RobotModel) -> dict:
    """What the page draws of a robot, in the frames the tree moves: the base box (base
    frame), per joint its parent (0 the base), placement in its parent, axis, CoM and the
    segment to its first child joint (the end-effector on the ee joint, the CoM on a leaf;
    a capsule in its own frame), the end-effector placement on its joint and the target box (ee
    frame, or the handle frame of a run that recorded the target FMU's handle pose)."""
    links, tree = [], robot.tree
    for i, link in enumerate(robot.links):
        child = next((k for k in range(i + 1, robot.joints) if tree[k] == i + 1), None)
        nxt = robot.links[child].placement if child is not None else \
            robot.ee if robot.ee_number == i + 1 else _translation(link.com)
        links.append({"parent": tree[i], "placement": _matrix(link.placement),
                      "axis": _Numbers(link.axis),
                      "com": _Numbers(link.com), "mass": link.mass,
                      "to": _Numbers(nxt[:3, 3]),
                      "visuals": [_visual(v) for v in link.visuals]})
    scene = {"base": {"box": _box(*robot.base_box(), robot.base_com), "com": _Numbers(
                 robot.base_com), "mount": _Numbers(robot.links[0].placement[:3, 3]),
                      "mass": robot.base_mass},
             "links": links, "ee": _matrix(robot.ee), "ee_joint": robot.ee_number,
             "target": None, "source": robot.source}
    if robot.target is not None:
        scene["target"] = {"box": _box(*robot.target.box(), robot.target.com),
                           "mass": robot.target.mass}
    scene["name"] = robot.name
    scene["attached"] = [{"name": a.name, "body": a.body, "placement": _matrix(a.placement),
                          "visuals": [_visual(v) for v in a.visuals],
                          "box": None if a.box is None else _box(*a.box)}
                         for a in robot.attached]
    return scene


def _visual(v) -> dict:
    """A URDF visual (primitives only for now; a mesh is drawn as its link's capsule)."""
    return {"kind": v.kind, "origin": _matrix(v.origin), "size": list(v.size),
            "color": list(v.color) if v.color else None}


def run_scene(run: RunFrames, joints: int) -> dict:
    if run.q.shape[1] != joints:
        raise ViewError(f"run '{run.name}': {run.q.shape[1]} joint angles recorded, the robot "
                        f"has {joints} joints")
    out = {"name": run.name, "label": run.label, "rows": run.rows, "t": _Numbers(run.time),
           "base_r": _Numbers(run.base_r), "base_quat": _Numbers(run.base_quat),
           "q": _Numbers(run.q)}
    for key in ("e_p", "mass", "ref_r", "wrench", "target_r", "target_quat"):
        value = getattr(run, key)
        out[key] = None if value is None else _Numbers(value)
    return out


def scene(robot: RobotModel, runs: Sequence[RunFrames], title: str, rate: float) -> dict:
    """The whole scene description the page reads (see assets/replay.js for its use)."""
    if not runs:
        raise ViewError("replay: no run to show")
    return {"title": title, "rate": rate, "robot": robot_scene(robot),
            "runs": [run_scene(r, robot.joints) for r in runs]}


def three_bundle() -> str:
    """vendor/three.bundle.js, which build/setup.sh makes (a clear error when it did not)."""
    if not THREE_BUNDLE.is_file():
        raise ViewError(f"replay: {THREE_BUNDLE} is missing: run build/setup.sh (make setup), "
                        "which bundles three.js into the package")
    return THREE_BUNDLE.read_text(encoding="utf-8")


def _script(text: str) -> str:
    """Text safe inside <script>: '</' would end the element early."""
    return text.replace("</", "<\\/")


def render_page(description: dict) -> str:
    """The HTML text of the page for a scene description."""
    template = (ASSETS / "replay.html").read_text(encoding="utf-8")
    parts = {"{{TITLE}}": html.escape(description["title"]),
             "{{THREE}}": _script(three_bundle()),
             "{{SCENE}}": _script(_encode(description)),
             "{{VIEWER}}": _script((ASSETS / "replay.js").read_text(encoding="utf-8"))}
    missing = [key for key in parts if key not in template]
    if missing:
        raise ViewError(f"replay: the page template lacks {', '.join(missing)}")
    out, rest = [], template
    for key in sorted(parts, key=template.index):  # each key once, searched only after the
        head, _, rest = rest.partition(key)       # previous one: a value may hold a key's text
        out += [head, parts[key]]
    return "".join(out + [rest])


def write_replay(path: str | Path, robot: RobotModel, runs: Sequence[RunFrames],
                 title: str = "FreeFloat replay", rate: float = 30.0) -> Path:
    """Writes the replay page of `runs` (drawn with `robot`) to `path` and returns it.

    Parameters:
        path: the file to write, normally RESULT_DIR/replay.html.
        robot: the robot model (placements, axes, CoMs, target) every run is drawn with.
        runs: the runs' frames (frames.sample_run), shown side by side or as ghosts.
        title: the page's title and caption.
        rate: the playback rate the frames were sampled to (frames per simulated second).
    """
    path = Path(path)
    text = render_page(scene(robot, runs, title, rate))
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text, encoding="utf-8")
    tmp.replace(path)  # a reader never sees half a page
    return path
