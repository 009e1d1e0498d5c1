"""The replay page in a real browser (Debian's headless Chromium, tests/py/browser.py): opened
from disk it draws, moves, reads out the recorded values and places the end-effector where
the plant recorded it. The screenshots stay in out/test-replay/ for a person to look at."""

from __future__ import annotations

import base64
import io
from pathlib import Path

import numpy as np
import pytest
from browser import Chromium
from clikit import run_cli
from PIL import Image

from freefloat.view import RobotModel, sample_run, write_replay

LAWS = ("none", "gradient", "composite")


@pytest.fixture(scope="module")
def shots(repo_root: Path) -> Path:
    folder = repo_root / "out" / "test-replay"
    folder.mkdir(parents=True, exist_ok=True)
    return folder


@pytest.fixture(scope="module")
def table4_page(table4_run, tmp_path_factory) -> tuple[Path, dict]:
    runs = {law: table4_run(law) for law in LAWS}
    robot = RobotModel.from_parameters(runs["none"].parameters)
    page = tmp_path_factory.mktemp("replay") / "replay.html"
    write_replay(page, robot, [sample_run(r.data, law) for law, r in runs.items()],
                 "FreeFloat replay: Table 4")
    return page, runs


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    with Chromium(tmp_path_factory.mktemp("chromium")) as page:
        yield page


def _pixels(png: bytes) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=np.int16)


def _canvas(browser) -> np.ndarray:
    """The 3D canvas's own pixels (no HTML overlay: readout, caption, controls)."""
    url = browser.evaluate("window.replay.three.renderer.domElement.toDataURL('image/png')")
    return _pixels(base64.b64decode(url.split(",", 1)[1]))


def _row(data: np.ndarray, t: float) -> int:
    return int(np.argmin(np.abs(data["time"] - t)))


def test_table4_replay_draws_moves_and_reads_out(browser, table4_page, shots):
    page, runs = table4_page
    browser.open(page)
    assert browser.evaluate("window.replay && window.replay.ready") is True
    assert browser.evaluate("window.replay.runs") == list(LAWS)
    assert browser.evaluate("window.replay.setTime(0)") == 0
    browser.screenshot(shots / "table4_t00.png")  # the page, for a person to look at
    first = _canvas(browser)                      # the 3D canvas alone, for the asserts
    assert browser.evaluate("window.replay.setTime(10)") == pytest.approx(10, abs=1e-12)
    browser.screenshot(shots / "table4_t10.png")
    later = _canvas(browser)
    browser.evaluate("window.replay.layout('ghost')")
    browser.screenshot(shots / "table4_t10_ghosts.png")
    browser.evaluate("window.replay.layout('side')")
    # drawn: three robots with their boxes cover far more than 5 % of the canvas (about 20 %)
    assert first.shape[0] > 600 and first.shape[1] == 1280
    assert (np.abs(first - first[0, 0]).sum(axis=2) > 30).mean() > 0.05
    # moved: by 10 s the arms carried their targets 0.3 m out and back twice, the bases
    # recoiled and turned, the trails grew: thousands of pixels differ
    changed = (np.abs(later - first).sum(axis=2) > 30).sum()
    assert changed > 2000, changed
    # the readout: t and, per law, the recorded |e_p| (mm, 3 decimals) and ahat[1] at 10 s
    text = browser.evaluate("window.replay.readout()")
    assert "t = 10.000 s" in text
    lines = {ln.split("\t")[0].strip(): ln.split("\t")[1:] for ln in text.splitlines()}
    for law, r in runs.items():
        k = _row(r.data, 10.0)
        e_p = np.linalg.norm([r.data[f"controller.e_p[{i}]"][k] for i in (1, 2, 3)]) * 1e3
        shown = [float(v) for v in lines[law]]
        assert abs(shown[0] - e_p) <= 0.5e-3, (law, shown, e_p)  # half the last printed digit
        assert abs(shown[1] - r.data["adaptation.ahat[1]"][k]) <= 0.5e-2
    # and the difference is the motion alone: back at 0 s (after two changes of layout, which
    # refit the camera) the canvas is the first one, pixel for pixel
    browser.evaluate("window.replay.setTime(0)")
    assert (np.abs(_canvas(browser) - first).sum(axis=2) > 30).sum() == 0
    assert browser.errors() == []
    assert browser.requests_off_disk() == []
    assert set(browser.requests()) == {page.resolve().as_uri()}  # the file, nothing else


def test_drawn_end_effector_is_the_recorded_one(browser, table4_page):
    page, runs = table4_page
    browser.open(page)
    for t in (0.0, 3.3, 7.5, 12.0, 20.0):
        assert browser.evaluate(f"window.replay.setTime({t})") == pytest.approx(t, abs=1e-9)
        for i, (law, r) in enumerate(runs.items()):
            k = _row(r.data, t)
            recorded = [r.data[f"plant.ee.r[{j}]"][k] for j in (1, 2, 3)]
            drawn = browser.evaluate(f"window.replay.eePosition({i})")
            # the page's numbers have 10 significant digits: ~1e-9 m at the end-effector
            np.testing.assert_allclose(drawn, recorded, rtol=0, atol=1e-6, err_msg=law)
    assert browser.errors() == []


def test_scenario_replay_shows_the_thruster_pulse(browser, freefloat_ssp, repo_root, tmp_path,
                                                  shots):
    out = tmp_path / "pulse"
    r = run_cli(["run", freefloat_ssp, "--variant", "Composite", "--scenario",
                 repo_root / "scenarios" / "thruster_pulse.yml", "--stop", "4", "--record",
                 "controller.e_p", "--view", "--out", out, "--no-progress"])
    assert r.returncode == 0, r.stderr
    browser.open(out / "replay.html")
    # 20 N along base x from 3 to 3.25 s, -20 N to 3.5 s: a 0.8 m arrow (0.04 m/N) meanwhile
    lengths = {}
    for t in (1.0, 3.1, 3.4, 3.6):
        browser.evaluate(f"window.replay.setTime({t})")
        lengths[t] = browser.evaluate("window.replay.arrows(0)")
        if t == 3.1:
            browser.screenshot(shots / "thruster_pulse_t3.1.png")
    assert lengths == {1.0: [0, 0], 3.1: [pytest.approx(0.8), 0],
                       3.4: [pytest.approx(0.8), 0], 3.6: [0, 0]}
    assert browser.errors() == [] and browser.requests_off_disk() == []


def test_link_visuals_replace_the_capsule(browser, table4_run, tmp_path):
    """Where a robot has visuals (a URDF's), the link is drawn with them, in its frame."""
    import dataclasses

    from freefloat.view.robot import Visual

    r = table4_run("none")
    robot = RobotModel.from_parameters(r.parameters)
    origin = np.eye(4)
    origin[:3, 3] = [0, -0.2, 0]
    box = Visual("box", origin, (0.08, 0.4, 0.08), color=(0.8, 0.2, 0.2, 1.0))
    links = list(robot.links)
    links[1] = dataclasses.replace(links[1], visuals=(box,))
    page = write_replay(tmp_path / "visual.html", dataclasses.replace(robot, links=tuple(links)),
                        [sample_run(r.data, "none", rate=2)])
    browser.open(page)
    kinds = browser.evaluate("window.replay.three.views[0].bodies.map("
                             "(b) => b.children.map((c) => c.geometry.type))")
    assert kinds[1][0] == "BoxGeometry" and "CapsuleGeometry" not in kinds[1]
    assert kinds[0][0] == "CapsuleGeometry"  # the others keep their capsule
    box_mesh = "window.replay.three.views[0].bodies[1].children[0]"
    assert browser.evaluate(f"{box_mesh}.matrix.elements.slice(12, 15)") == [0, -0.2, 0]
    assert browser.evaluate(f"{box_mesh}.material.color.getHex()") == 0xcc3333
    assert browser.errors() == []
