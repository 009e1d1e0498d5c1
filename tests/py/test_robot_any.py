"""Any robot as it comes (README "Your robot", docs/robots.md): robots of example-robot-data
that are not shipped, taken as a new user takes them, `freefloat fmus URDF --ee LINK --out DIR`
with no other option but the --freeze of the branches off the arm (robotkit.FREEZE: every
branch is active otherwise, DESIGN §18), then `freefloat table4` on DIR (the three laws, 0 to
20 s at 1 ms).

Pinocchio is the oracle of the numbers: its free-flyer model of the same URDF, reduced with
the same joints locked, the tiny links the reader took as point masses zeroed in a copy of the
file (the same lumping), the default satellite's inertia added to the root body. Tolerances as
in test_robot_urdf.py: kinematics to 1e-12 m (a product of ~20 placements of entries <= 1 m
agrees to a few 1e-16), the mass matrix to 1e-12 of its largest entry (~1e3 with the 140 kg
satellite about the world origin: a hundred times rounding).

Cost: one `fmus` (about 3 s: the q0 search and one to five amplitude trials of 20 s) and one
`table4` (three 20 s runs, about 6 s) per robot, computed once for all pytest workers
(conftest.Shared); the replay of the printed command line runs for Kinova only.
"""

from __future__ import annotations

import json
import math
import shlex
import warnings
import zipfile

import clikit
import numpy as np
import pytest
import robotkit
from robotkit import FREEZE, THIRD_PARTY

from freefloat import DIST_DIR
from freefloat.robot.fmu_writer import start_values
from freefloat.robot.pipeline import plan
from freefloat.robot.search import MARGIN, MAX_JACOBIAN_COND, condition, ee_jacobian

FMU_NAMES = ("plant", "controller", "controller_gj", "adaptation", "trajectory", "sensor")
REPLAY = "every choice, to run again: "


def _tried(name: str, folder):
    """`fmus` with no option but --ee and --out, then `table4` on its set (CLI in-process):
    both commands' outputs and the RuntimeWarnings they raised."""
    rel, ee = THIRD_PARTY[name]
    out = folder / f"any_{name}"
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        fmus = clikit.run_cli(["fmus", robotkit.share() / rel, "--ee", ee, "--out", out,
                               *robotkit.freeze_args(name)])
        t4 = clikit.run_cli(["table4", "--ssp", out, "--out", out / "table4",
                             "--no-progress"]) if fmus.returncode == 0 else None
    runtime = [str(w.message) for w in caught if issubclass(w.category, RuntimeWarning)]
    return {"out": out, "fmus": fmus, "table4": t4, "runtime_warnings": runtime}


def _get(shared, name: str):
    return name, shared.get("any-robot", (name, str(DIST_DIR)),
                            lambda: _tried(name, shared.folder))


@pytest.fixture(scope="module", params=sorted(THIRD_PARTY))
def tried(request, shared):
    return _get(shared, request.param)


def test_fmus_works_at_the_first_try(tried):
    name, t = tried
    r = t["fmus"]
    assert r.returncode == 0, r.stderr
    for fmu in FMU_NAMES:
        assert (t["out"] / f"{fmu}.fmu").is_file(), fmu
    assert (t["out"] / "freefloat.ssp").is_file() and any((t["out"] / "variants").iterdir())
    [line] = [x for x in r.stdout.splitlines() if REPLAY in x]
    assert line.startswith("q0 ") and "--q0=" in line and "--base-mass=140 " in line, line
    assert t["runtime_warnings"] == []  # continuous joints: no numpy warning either
    assert "warning" not in r.stderr.lower(), r.stderr


def test_table4_runs_the_three_laws_in_the_chapters_order(tried):
    name, t = tried
    r = t["table4"]
    assert r is not None and r.returncode == 0, r and r.stderr
    rms = json.loads((t["out"] / "table4" / "table4.json").read_text())
    assert list(rms) == ["none", "gradient", "composite"], rms
    assert rms["none"] > rms["gradient"] > rms["composite"] > 0, rms
    md = (t["out"] / "table4" / "table4.md").read_text()
    assert "0 to 20 s" in md and "step 1 ms" in md, md
    # Its own three laws and their ordering; nothing of the chapter's or the prototype's.
    assert "| law | FreeFloat [m] |" in md and "Ordering: none > gradient > composite (the " \
        "chapter's)." in md, md
    assert "prototype (DESIGN" not in md and "Within 10 %" not in md, md
    assert r.stdout.endswith(md), r.stdout


def test_the_chapters_robot_keeps_its_comparison_columns(table4_run):
    """dist/'s runs are the chapter's robot (its compiled defaults), a robot's set is not."""
    from freefloat.report.table4 import is_chapter_robot
    parameters = table4_run("none").parameters
    assert is_chapter_robot(parameters, DIST_DIR / "plant.fmu")
    other = dict(parameters, **{"plant.robot.base.mass": 141.0})
    assert not is_chapter_robot(other, DIST_DIR / "plant.fmu")


def test_fmus_numbers_are_pinocchios(tried, tmp_path):
    """The plant's robot.* start values are the pipeline's robot; its forward kinematics and
    mass matrix are Pinocchio's of the same URDF with the same lumping."""
    name, t = tried
    rel, ee = THIRD_PARTY[name]
    path = robotkit.share() / rel
    p = plan(path, ee, DIST_DIR, freeze=FREEZE[name])
    plant = t["out"] / "plant.fmu"
    import fmpy
    starts = {v.name: float(v.start) for v in
              fmpy.read_model_description(str(plant), validate=False).modelVariables
              if v.start is not None and v.type == "Real"}
    for key, value in p.robot.parameters().items():
        assert starts[key] == value, key
    np.testing.assert_array_equal(start_values(plant, "q0"), p.arranged.q0)
    robotkit.assert_pinocchios(path, p.robot, p.satellite, tmp_path)


def test_q0_search_is_deterministic_and_inside_the_limits(tried):
    name, t = tried
    rel, ee = THIRD_PARTY[name]
    a = plan(robotkit.share() / rel, ee, DIST_DIR, freeze=FREEZE[name]).arranged
    b = plan(robotkit.share() / rel, ee, DIST_DIR, freeze=FREEZE[name]).arranged
    np.testing.assert_array_equal(a.q0, b.q0)
    robot = plan(robotkit.share() / rel, ee, DIST_DIR, freeze=FREEZE[name]).robot
    for j, q in zip(robot.joints, a.q0):
        if math.isfinite(j.limit.upper - j.limit.lower):
            margin = MARGIN * (j.limit.upper - j.limit.lower) - 1e-9  # 0.1 deg grid, inward
            assert j.limit.lower + margin <= q <= j.limit.upper - margin, (j.name, q)
    assert condition(ee_jacobian(robot, a.q0)) <= MAX_JACOBIAN_COND
    # The q0 the command printed is this one.
    printed = t["fmus"].stdout.split("--q0=")[1].split()[0]
    np.testing.assert_array_equal([float(x) for x in printed.split(",")], a.configuration.q0_deg)


def test_the_printed_command_writes_the_same_set(shared, tmp_path):
    """The one line of choices, run again, writes the same FMUs' start values and resources
    (Kinova only: it costs one more `fmus`)."""
    _, t = _get(shared, "kinova")
    line = next(x for x in t["fmus"].stdout.splitlines() if REPLAY in x)
    argv = shlex.split(line.split(REPLAY, 1)[1])
    assert argv[:2] == ["freefloat", "fmus"]
    argv[argv.index("--out") + 1] = str(tmp_path / "again")
    r = clikit.run_cli(argv[1:])
    assert r.returncode == 0, r.stderr
    again = next(x for x in r.stdout.splitlines() if REPLAY in x).split(REPLAY, 1)[1]
    assert again.replace(str(tmp_path / "again"), "DIR") == \
        line.split(REPLAY, 1)[1].replace(str(t["out"]), "DIR")
    for fmu in ("plant", "controller", "controller_gj", "trajectory"):
        with zipfile.ZipFile(t["out"] / f"{fmu}.fmu") as a, \
                zipfile.ZipFile(tmp_path / "again" / f"{fmu}.fmu") as b:
            for member in ("modelDescription.xml", "resources/parameters.txt"):
                if member in a.namelist():
                    assert a.read(member) == b.read(member), (fmu, member)
