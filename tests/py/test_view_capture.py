"""The replay of the capture (DESIGN §14, §17): the target flies free before the grasp, where the
target FMU recorded it, and is held after, where the plant holds it. The frames carry the
target's handle pose; in headless Chromium (tests/py/browser.py) the page draws the target box
there, away from the hand at an early frame and in it after the capture. The screenshot stays in
out/test-replay/capture.png for a person to look at."""

from __future__ import annotations

import base64
import io
import json

import numpy as np
import pytest
from browser import Chromium
from clikit import run_cli
from PIL import Image

from freefloat import simulate
from freefloat.report.capture import RECORD, SCENARIO
from freefloat.robot.geometry import quaternion_matrix
from freefloat.view import REPLAY_RECORD, RobotModel, sample_run
from freefloat.view.results import read_table

#: The capture happens near 10.47 s (docs/capture.md): 12 s hold both phases.
STOP = 12.0


def _cols(data: np.ndarray, name: str, n: int) -> np.ndarray:
    return np.column_stack([data[f"{name}[{k}]"] for k in range(1, n + 1)])


def _same_attitude(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """b with the sign of a (q and -q are one attitude: the target writes w >= 0)."""
    return b * np.where(np.sum(a * b, axis=1) < 0, -1.0, 1.0)[:, None]


@pytest.fixture(scope="module")
def capture_run(freefloat_ssp):
    return simulate(freefloat_ssp, "Capture", stop=STOP, record=RECORD + REPLAY_RECORD,
                    scenario=str(SCENARIO), progress=False)


def test_frames_fly_the_target_free_then_hold_it(capture_run, table4_run):
    data = capture_run.data
    f = sample_run(data, "composite")
    rows = np.searchsorted(data["time"], f.time)
    assert np.array_equal(data["time"][rows], f.time)
    held = data["plant.captured"][rows] > 0.5
    assert 250 < np.count_nonzero(~held) and np.count_nonzero(held) > 30  # 30 frames a second
    # Before the grasp: the target FMU's own handle pose (rounding of the quaternion's
    # renormalization only, 1e-16; the test allows 1e-12).
    np.testing.assert_allclose(f.target_r[~held], _cols(data, "target.handle.r", 3)[rows][~held],
                               rtol=0, atol=1e-12)
    np.testing.assert_allclose(f.target_quat[~held],
                               _cols(data, "target.handle.quat", 4)[rows][~held], rtol=0,
                               atol=1e-12)
    # After it: the handle the plant holds (its held.* outputs), which the attached target
    # hands back through its body frame and CoM (measured 2e-16).
    held_q = _cols(data, "plant.held.quat", 4)[rows][held]
    np.testing.assert_allclose(f.target_r[held], _cols(data, "plant.held.r", 3)[rows][held],
                               rtol=0, atol=1e-12)
    np.testing.assert_allclose(f.target_quat[held], _same_attitude(f.target_quat[held], held_q),
                               rtol=0, atol=1e-12)
    # Not in the hand before the grasp: the handle starts 0.2 m below it (§17) and closes in.
    ee = _cols(data, "plant.ee.r", 3)[rows]
    gap = np.linalg.norm(f.target_r - ee, axis=1)
    assert gap[0] == pytest.approx(0.2, abs=1e-3)
    assert gap[held].max() < 0.02  # the plant's capture tolerance (2 cm)
    # Table 4 has no target FMU: its target rides in the hand, as before.
    assert sample_run(table4_run("none").data, "none").target_r is None


@pytest.fixture(scope="module")
def capture_page(tmp_path_factory):
    out = tmp_path_factory.mktemp("capture_view")
    r = run_cli(["capture", "--view", "--stop", str(STOP), "--out", out, "--no-progress"])
    assert r.returncode == 0, r.stderr
    return out


def _canvas(page) -> np.ndarray:
    url = page.evaluate("window.replay.three.renderer.domElement.toDataURL('image/png')")
    png = base64.b64decode(url.split(",", 1)[1])
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=np.int16)


def test_the_page_draws_the_free_target_away_from_the_hand(capture_page, tmp_path, repo_root):
    data = read_table(capture_page / "result_none.csv")
    params = json.loads((capture_page / "parameters_none.json").read_text())["parameters"]
    robot = RobotModel.from_parameters(params)
    com = robot.target.com  # the target's CoM in the frame that holds it (the handle's)
    shots = repo_root / "out" / "test-replay"
    shots.mkdir(parents=True, exist_ok=True)
    with Chromium(tmp_path / "chromium") as page:
        page.open(capture_page / "replay.html")
        assert page.evaluate("window.replay.runs") == ["none", "composite"]
        for t, free in ((1.0, True), (11.5, False)):
            t = page.evaluate(f"window.replay.setTime({t})")
            k = int(np.argmin(np.abs(data["time"] - t)))
            assert (data["plant.captured"][k] > 0.5) != free
            pose = np.array(page.evaluate("window.replay.targetPose(0)"))
            handle_r = np.array([data[f"target.handle.r[{i}]"][k] for i in (1, 2, 3)])
            handle_q = np.array([data[f"target.handle.quat[{i}]"][k] for i in (1, 2, 3, 4)])
            # The page's numbers carry 10 significant digits (page.py): 1e-9 m and rad here.
            np.testing.assert_allclose(pose[:3], handle_r, rtol=0, atol=1e-6)
            np.testing.assert_allclose(_same_attitude(handle_q[None], pose[None, 3:])[0],
                                       handle_q, rtol=0, atol=1e-6)
            drawn = handle_r + quaternion_matrix(handle_q) @ com
            # Where the target would be in the hand (Table 4's drawing): the end-effector
            # frame of the recorded state, the same CoM offset.
            q = np.array([data[f"plant.q[{i}]"][k] for i in range(1, robot.joints + 1)])
            base_r = [data[f"plant.base.r[{i}]"][k] for i in (1, 2, 3)]
            base_q = [data[f"plant.base.quat[{i}]"][k] for i in (1, 2, 3, 4)]
            oMee = robot.forward(base_r, base_q, q)[-1]
            in_hand = oMee[:3, :3] @ com + oMee[:3, 3]
            at = np.array(page.evaluate(f"window.replay.pixelOfPoint(0, {drawn.tolist()})"))
            hand = np.array(page.evaluate(f"window.replay.pixelOfPoint(0, {in_hand.tolist()})"))
            if free:
                page.screenshot(shots / "capture.png")
            shown = _canvas(page)
            page.evaluate("window.replay.showTarget(0, false)")
            hidden = _canvas(page)
            page.evaluate("window.replay.showTarget(0, true)")
            np.testing.assert_array_equal(_canvas(page), shown)  # a fair comparison
            i, j = int(round(at[1])), int(round(at[0]))
            assert 2 <= i < shown.shape[0] - 2 and 2 <= j < shown.shape[1] - 2, at
            patch = np.s_[i - 2:i + 3, j - 2:j + 3]
            # The see-through box (0xe0b040 at opacity 0.4) over whatever is behind its
            # CoM: measured a change of 140 a pixel (RGB summed); nothing else moves.
            change = np.abs(shown[patch] - hidden[patch]).sum(axis=2)
            assert np.median(change) > 30, (t, shown[i, j], hidden[i, j])
            if free:  # the handle 0.2 m from the hand: measured 17 pixels in this view
                assert np.linalg.norm(at - hand) > 10, (at, hand)
            else:     # held at the pose of the capture, 2 mm off the hand: 0.2 pixels
                assert np.linalg.norm(at - hand) < 3, (at, hand)
        assert page.errors() == [] and page.requests_off_disk() == []
