"""The replay's Python side (freefloat.view): the robot read from the plant's own numbers, the
sampling of frames, the page's size and content, and the commands that write it. The page in
a real browser: tests/py/test_view_browser.py."""

from __future__ import annotations

import dataclasses
import json
import re
from pathlib import Path

import numpy as np
import pytest
from clikit import run_cli

from freefloat.robot.geometry import inertia_tensor
from freefloat.view import RobotModel, sample_run, write_replay
from freefloat.view.frames import frame_rows
from freefloat.view.results import read_table, view_directory
from freefloat.view.robot import equivalent_box
from freefloat.view.robot import placement as rpy_placement

# DESIGN §2: end-effector position at q0, computed with Pinocchio (an independent copy of the
# design's reference value, typed here on purpose).
P0 = np.array([-0.507806, -0.536343, 0.624681])


def test_robot_from_the_plant_start_values_gives_the_design_reference(freefloat_ssp):
    robot = RobotModel.from_archive(freefloat_ssp)
    assert robot.joints == 7 and robot.base_mass == 140.0 and robot.target.mass == 87.5
    q0 = np.deg2rad([9, -122, -63, 81, 69, 46, 72])
    ee = robot.forward([0, 0, 0], [1, 0, 0, 0], q0)[-1]
    # DESIGN prints 6 decimals: within half their last digit
    np.testing.assert_allclose(ee[:3, 3], P0, atol=5e-7)


def test_forward_kinematics_of_the_run_parameters_reproduces_the_recorded_ee(table4_run):
    r = table4_run("gradient")
    robot = RobotModel.from_parameters(r.parameters)
    d = r.data
    for k in (0, 5000, 10000, 20000):
        base_r = [d[f"plant.base.r[{i}]"][k] for i in (1, 2, 3)]
        quat = [d[f"plant.base.quat[{i}]"][k] for i in (1, 2, 3, 4)]
        q = [d[f"plant.q[{i}]"][k] for i in range(1, 8)]
        ee = robot.forward(base_r, quat, q)[-1][:3, 3]
        rec = [d[f"plant.ee.r[{i}]"][k] for i in (1, 2, 3)]
        # the plant's placement chain in doubles: rounding only (~1e-15 m)
        np.testing.assert_allclose(ee, rec, rtol=0, atol=1e-12)


def test_equivalent_box_has_the_inertia_it_stands_for():
    R = rpy_placement([0, 0, 0], [0.3, -0.7, 1.1])[:3, :3]
    body = np.diag([1.0, 2.0, 2.5])  # principal moments of a box (triangle inequality holds)
    I = R @ body @ R.T
    six = [I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[1, 2], I[0, 2]]
    sides, axes = equivalent_box(12.0, six)
    a, b, c = sides
    m = 12.0
    box = np.diag([m * (b * b + c * c), m * (a * a + c * c), m * (a * a + b * b)]) / 12
    np.testing.assert_allclose(axes @ box @ axes.T, inertia_tensor(six), atol=1e-12)
    assert np.isclose(np.linalg.det(axes), 1.0)


def test_frames_are_recorded_rows_at_the_playback_rate():
    t = np.arange(20001) * 1e-3
    rows = frame_rows(t, 30.0)
    assert len(rows) == 601 and rows[-1] == 20000
    # each frame the row nearest k / 30 s: within half a recorded step
    assert np.max(np.abs(t[rows] - np.arange(601) / 30.0)) <= 0.5e-3 + 1e-12
    capped = frame_rows(np.arange(3_600_001) * 1e-3, 30.0, max_frames=1000)
    assert len(capped) == 1000 and capped[0] == 0 and capped[-1] == 3_600_000


def test_table4_page_is_small_and_inlines_everything(table4_run, tmp_path: Path):
    runs = {law: table4_run(law) for law in ("none", "gradient", "composite")}
    robot = RobotModel.from_parameters(runs["none"].parameters)
    page = write_replay(tmp_path / "replay.html", robot,
                        [sample_run(r.data, law) for law, r in runs.items()], "Table 4")
    text = page.read_text()
    assert page.stat().st_size < 3e6  # a 20 s run (here three of them) a few MB at most
    # nothing to fetch: no src/href to another file, and a policy that forbids any request
    assert not re.search(r"""(src|href)\s*=\s*["'](?!data:)""", text)
    assert "default-src 'none'" in text
    assert text.count("three.js 0.187.0 and addons") == 1
    scene = json.loads(re.search(r'<script type="application/json" id="scene">(.*?)</script>',
                                 text, re.S).group(1))
    assert [r["name"] for r in scene["runs"]] == ["none", "gradient", "composite"]
    assert len(scene["runs"][0]["t"]) == 601 and len(scene["runs"][0]["q"]) == 7 * 601


def test_view_needs_the_base_pose(tmp_path: Path):
    data = np.zeros(3, dtype=[("time", float), ("controller.e_p[1]", float)])
    data["time"] = [0, 1, 2]
    with pytest.raises(Exception, match=r"run 'x': no column 'plant.base.quat\[1\]'"):
        sample_run(data, "x")


def test_run_with_a_narrow_record_and_view(freefloat_ssp, tmp_path: Path):
    out = tmp_path / "run"
    r = run_cli(["run", freefloat_ssp, "--variant", "Composite", "--stop", "2", "--record",
                 "controller.e_p", "--view", "--view-rate", "10", "--format", "both", "--out", out,
                 "--no-progress"])
    assert r.returncode == 0, r.stderr
    names = read_table(out / "result.csv").dtype.names
    for col in ("plant.base.r[3]", "plant.base.quat[4]", "plant.q[7]", "controller.e_p[1]"):
        assert col in names
    assert str(out / "replay.html") in r.stdout
    first = (out / "replay.html").read_text()
    # `freefloat view` of the same directory: the same frames (from the CSV, 12 digits)
    again = view_directory(out, rate=10, out=tmp_path / "again.html").read_text()
    scene = [json.loads(re.search(r'id="scene">(.*?)</script>', s, re.S).group(1))
             for s in (first, again)]
    assert len(scene[0]["runs"][0]["t"]) == 21
    np.testing.assert_allclose(scene[1]["runs"][0]["q"], scene[0]["runs"][0]["q"], atol=1e-11)
    # a directory without the parameters file: the archive's plant start values, the same here
    bare = tmp_path / "bare"
    bare.mkdir()
    (bare / "result.csv").write_bytes((out / "result.csv").read_bytes())
    r = run_cli(["view", bare, "--ssp", freefloat_ssp, "--rate", "10"])
    assert r.returncode == 0 and f"wrote {bare / 'replay.html'}" in r.stdout, r.stderr
    scene.append(json.loads(re.search(r'id="scene">(.*?)</script>',
                                      (bare / "replay.html").read_text(), re.S).group(1)))
    sources = [s["robot"].pop("source") for s in scene]
    assert sources == ["the run's parameters", str(out / "parameters.json"),
                       "the start values of plant.fmu"]
    assert scene[0]["robot"] == scene[1]["robot"] == scene[2]["robot"]


def test_view_of_a_directory_without_results(tmp_path: Path):
    r = run_cli(["view", tmp_path])
    assert r.returncode == 1
    assert r.stderr.strip() == f"freefloat: error: {tmp_path}: no result.csv or " \
                               "result_<name>.csv to replay"


def test_runs_of_different_robots_are_not_drawn_as_one(table4_run):
    from freefloat.view.results import view_results

    r = table4_run("none")
    moved = dict(r.parameters)
    moved["plant.robot.joint[3].xyz[2]"] = -0.45
    other = dataclasses.replace(r, record=dataclasses.replace(r.record, parameters=moved))
    assert RobotModel.from_parameters(r.parameters).same_chain(
        RobotModel.from_parameters(dict(r.parameters)))
    with pytest.raises(Exception, match="run 'b' has another robot or target than the first"):
        view_results("/nonexistent", {"a": r, "b": other})
