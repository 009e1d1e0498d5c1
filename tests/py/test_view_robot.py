"""The replay draws the whole robot (DESIGN §14, docs/robots.md): Baxter of example-robot-data
with its left arm as the chain (`freefloat fmus baxter.urdf --ee left_gripper --freeze head
--freeze right_arm_mount`), its right arm, head and pedestal frozen on the base. The drawing
the plant carries (resources/drawing.json) puts every URDF link where Pinocchio's full model of
the URDF puts it (1e-12 m, as test_robot_urdf.py's kinematics); the page, in headless Chromium
(tests/py/browser.py), is titled with the robot's name and shows the right arm: the canvas's
pixels where its links are projected change when those links are hidden. The screenshot stays
in out/test-replay/baxter.png for a person to look at."""

from __future__ import annotations

import base64
import io
import zipfile

import clikit
import numpy as np
import pinocchio as pin
import pytest
import robotkit
from browser import Chromium
from PIL import Image

from freefloat import DIST_DIR
from freefloat.robot.pipeline import plan
from freefloat.view.robot import attached_of_drawing

BAXTER = ("baxter_description/urdf/baxter.urdf", "left_gripper")
#: The head and the right arm folded onto the base (else they are active, DESIGN §18: the tree's
#: replay is tests/py/test_tree_view.py).
FREEZE = ("head", "right_arm_mount")
#: Right-arm links (frozen: drawn on the base) whose pixels the test looks at.
RIGHT_ARM = ("right_upper_shoulder", "right_lower_elbow", "right_upper_forearm", "right_wrist")


def _baxter(folder):
    out = folder / "view_baxter"
    r = clikit.run_cli(["fmus", robotkit.share() / BAXTER[0], "--ee", BAXTER[1], "--out", out,
                        *[a for link in FREEZE for a in ("--freeze", link)]])
    assert r.returncode == 0, r.stderr
    run = clikit.run_cli(["run", out / "freefloat.ssp", "--stop", "0.2", "--view", "--out",
                          out / "run", "--no-progress"])
    assert run.returncode == 0, run.stderr
    return out


@pytest.fixture(scope="module")
def baxter(shared):
    return shared.get("view-baxter", (str(DIST_DIR),), lambda: _baxter(shared.folder))


def test_every_link_is_drawn_where_pinocchio_puts_it(baxter):
    rel, ee = BAXTER
    path = robotkit.share() / rel
    p = plan(path, ee, DIST_DIR, freeze=FREEZE)
    with zipfile.ZipFile(baxter / "plant.fmu") as z:
        name, attached = attached_of_drawing(z.read("resources/drawing.json"), p.robot.n)
    from freefloat.robot.read import read_urdf
    assert name == "baxter" and [a.name for a in attached] == list(read_urdf(path).links)
    full = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
    data = full.createData()
    q = np.random.default_rng(29).uniform(-1, 1, p.robot.n)
    qp = pin.neutral(full)
    for j, angle in zip(p.robot.joints, q):
        qp[full.joints[full.getJointId(j.name)].idx_q] = angle
    pin.framesForwardKinematics(full, data, qp)
    frames, _ = p.robot.forward_kinematics(q)
    bodies = [np.eye(4)] + [f.matrix() for f in frames]
    for a in attached:
        world = bodies[a.body] @ a.placement
        fid = full.getFrameId(a.name, pin.FrameType.BODY)
        np.testing.assert_allclose(world, data.oMf[fid].homogeneous, rtol=0, atol=1e-12,
                                   err_msg=a.name)
    on = {a.name: a.body for a in attached}
    assert all(on[link] == 0 for link in RIGHT_ARM + ("head", "pedestal", "torso"))
    assert on["left_wrist"] == p.robot.n  # the chain's own links ride on their joints
    # The pedestal and the torso have meshes only: drawn as their inertia's box.
    shapes = {a.name: a for a in attached}
    assert shapes["pedestal"].box is not None and not shapes["pedestal"].visuals
    assert shapes["right_wrist"].visuals[0].kind == "cylinder"  # its collision cylinder


def _canvas(page) -> np.ndarray:
    url = page.evaluate("window.replay.three.renderer.domElement.toDataURL('image/png')")
    png = base64.b64decode(url.split(",", 1)[1])
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=np.int16)


def test_the_page_shows_the_other_arm_and_names_the_robot(baxter, tmp_path, repo_root):
    shots = repo_root / "out" / "test-replay"
    shots.mkdir(parents=True, exist_ok=True)
    with Chromium(tmp_path / "chromium") as page:
        page.open(baxter / "run" / "replay.html")
        assert "baxter" in page.evaluate("document.title")
        names = page.evaluate("window.replay.attached(0)")
        assert set(RIGHT_ARM) | {"head", "pedestal", "torso"} <= set(names), names
        page.screenshot(shots / "baxter.png")
        shown = _canvas(page)
        page.evaluate("window.replay.showAttached(0, false)")
        hidden = _canvas(page)
        page.evaluate("window.replay.showAttached(0, true)")
        again = _canvas(page)
        np.testing.assert_array_equal(again, shown)  # the same drawing: a fair comparison
        for link in RIGHT_ARM:
            x, y = page.evaluate(f"window.replay.pixelOf(0, '{link}')")
            i, j = int(round(y)), int(round(x))
            assert 0 <= i < shown.shape[0] and 0 <= j < shown.shape[1], (link, x, y)
            patch = np.s_[i - 2:i + 3, j - 2:j + 3]
            # The link's grey (0x7d8799 lit) where it stands; what is behind it once hidden.
            change = np.abs(shown[patch] - hidden[patch]).sum(axis=2)
            assert np.median(change) > 30, (link, shown[i, j], hidden[i, j])
        assert page.errors() == [] and page.requests_off_disk() == []


def test_freefloat_view_of_the_run_finds_its_archives_drawing(baxter, tmp_path):
    """`freefloat view DIR` with no --ssp: parameters.json names the run's archive, whose plant
    carries the drawing (the default --ssp, dist/'s, has none)."""
    r = clikit.run_cli(["view", baxter / "run", "--out", tmp_path / "again.html"])
    assert r.returncode == 0, r.stderr
    text = (tmp_path / "again.html").read_text()
    assert "<title>FreeFloat replay: run, baxter</title>" in text
    assert '"name":"right_wrist"' in text.replace(" ", ""), "the right arm is not in the scene"
