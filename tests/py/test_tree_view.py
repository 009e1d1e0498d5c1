"""The replay draws every branch of a tree moving (DESIGN §14, §18): Baxter of example-robot-data
with both arms active (14 joints, the head frozen, the grippers' prismatic fingers frozen at
zero), its scene built from the plant parameters the intake writes (robot.joint[i].parent,
robot.ee.joint) and its drawing.json, a motion of every joint replayed in headless Chromium
(tests/py/browser.py). At two instants every link the page draws stands where the intake's
forward kinematics over parents puts it, itself Pinocchio's (tests/py/test_tree_intake.py).

Tolerance: the page writes its numbers to 10 significant digits (freefloat/view/page.py,
DIGITS): joint angles of ~1 rad and placements of ~1 m to ~1e-10, through ~10 placements of a
reach of ~1.5 m: ~1e-9 m; 1e-8 m is that with a margin, far below the centimetres each arm
moves between the two instants (asserted too)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import robotkit
from browser import Chromium

from freefloat.robot.mount import DEFAULT_SATELLITE, mount
from freefloat.robot.read import read_urdf
from freefloat.robot.shapes import drawing_json
from freefloat.robot.tree import reduce_tree
from freefloat.view.frames import RunFrames
from freefloat.view.page import write_replay
from freefloat.view.robot import RobotModel, attached_of_drawing

BAXTER = ("baxter_description/urdf/baxter.urdf", "left_gripper")
#: Links of each arm (their joints' links, with visuals: drawn) whose poses are checked.
LEFT = ("left_upper_shoulder", "left_lower_elbow", "left_wrist")
RIGHT = ("right_upper_shoulder", "right_lower_elbow", "right_wrist")
#: The motion: 2 s at 10 frames per second, every joint at its own rate (rad/s).
TIMES = np.linspace(0.0, 2.0, 21)


@pytest.fixture(scope="module")
def baxter():
    robot = mount(reduce_tree(read_urdf(robotkit.share() / BAXTER[0]), BAXTER[1],
                              freeze=["head"]), DEFAULT_SATELLITE)
    assert robot.n == 14 and not robot.serial
    values = robot.parameters()
    model = RobotModel.from_parameters(values, "", "the intake's parameters")
    name, attached = attached_of_drawing(drawing_json(robot.name, robot.drawing), robot.n)
    return robot, dataclasses.replace(model, name=name, attached=attached)


def _motion(n: int) -> np.ndarray:
    rates = np.linspace(0.2, 0.5, n) * np.where(np.arange(n) % 2, 1.0, -1.0)
    return np.outer(TIMES, rates)


def test_the_scene_reads_the_tree_from_the_plant_parameters(baxter):
    robot, model = baxter
    assert model.tree == robot.tree == (0, 1, 2, 3, 4, 5, 6, 0, 8, 9, 10, 11, 12, 13)
    assert model.ee_number == robot.ee_number == 7
    q = _motion(robot.n)[-1]
    ours = model.forward(np.zeros(3), [1.0, 0.0, 0.0, 0.0], q)
    frames, ee = robot.forward_kinematics(q)
    for a, b in zip(ours[1:], [*frames, ee]):
        np.testing.assert_allclose(a, b.matrix(), rtol=0, atol=1e-12)


def test_the_page_moves_both_arms_where_the_kinematics_puts_them(baxter, tmp_path):
    robot, model = baxter
    q = _motion(robot.n)
    run = RunFrames("run", "both arms", TIMES, np.zeros((len(TIMES), 3)),
                    np.tile([1.0, 0.0, 0.0, 0.0], (len(TIMES), 1)), q, rows=len(TIMES))
    page_file = write_replay(tmp_path / "replay.html", model, [run], "Baxter, both arms", 10.0)
    on = {a.name: a for a in model.attached}
    poses = {}
    with Chromium(tmp_path / "chromium") as page:
        page.open(page_file)
        for k in (0, len(TIMES) - 1):
            t = page.evaluate(f"window.replay.setTime({TIMES[k]})")
            assert t == pytest.approx(TIMES[k], abs=1e-12)
            frames, _ = robot.forward_kinematics(q[k])
            bodies = [np.eye(4)] + [f.matrix() for f in frames]
            for link in LEFT + RIGHT:
                drawn = np.array(page.evaluate(f"window.replay.linkPose(0, '{link}')"))
                drawn = drawn.reshape(4, 4).T  # three's column-major order
                expected = bodies[on[link].body] @ on[link].placement
                np.testing.assert_allclose(drawn, expected, rtol=0, atol=1e-8, err_msg=link)
                poses[link, k] = drawn[:3, 3]
        assert page.errors() == [] and page.requests_off_disk() == []
    for link in LEFT[1:] + RIGHT[1:]:  # past the shoulder joint: each arm moves
        assert np.linalg.norm(poses[link, len(TIMES) - 1] - poses[link, 0]) > 0.05, link
    assert {on[link].body for link in RIGHT} <= set(range(8, 15))  # on the right arm's joints


def test_a_bad_parent_in_the_parameters_is_refused_naming_it(baxter):
    from freefloat.errors import ViewError
    robot, _ = baxter
    values = robot.parameters()
    with pytest.raises(ViewError, match=r"robot.joint\[8\].parent is 9 \(0 = the base, 1..7 "):
        RobotModel.from_parameters({**values, "robot.joint[8].parent": 9}, "", "here")
    with pytest.raises(ViewError, match=r"robot.ee.joint is 15 \(the robot has 14 joints\)"):
        RobotModel.from_parameters({**values, "robot.ee.joint": 15}, "", "here")
    # A serial chain's parents (a plant's defaults) read as the serial chain.
    serial = {k: v for k, v in values.items() if k != "robot.ee.joint"}
    serial.update({f"robot.joint[{i}].parent": i - 1 for i in range(1, 15)})
    assert RobotModel.from_parameters(serial, "", "here").parents == ()
