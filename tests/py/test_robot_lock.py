"""`--lock JOINT=VALUE`, `--freeze LINK` and `--ee` any link (README "Your robot",
docs/robots.md), before anything is written (freefloat.robot.pipeline.plan): the numbers
against Pinocchio's free-flyer model of the same URDF reduced with the same joints locked at
the same values (robotkit.assert_pinocchios: 1e-12 m, 1e-12 of the mass matrix), and each
refusal in one line that names what was wrong."""

from __future__ import annotations

import math

import clikit
import pytest
import robotkit
from robotkit import SHIPPED, THIRD_PARTY

from freefloat import DIST_DIR
from freefloat.errors import UrdfError
from freefloat.robot.pipeline import plan

TIAGO = ("tiago_description/robots/tiago.urdf", "arm_7_link")
#: TIAGo's branches off the arm but its locked head and wheel: the hand (36 joints), the
#: head's tilt, the other wheel (DESIGN §18: every branch is active unless frozen).
TIAGO_FREEZE = ("arm_tool_link", "head_2_link", "wheel_left_link")


def test_tiagos_torso_lift_needs_a_lock():
    rel, ee = TIAGO
    with pytest.raises(UrdfError) as err:
        plan(robotkit.share() / rel, ee, DIST_DIR)
    message = str(err.value)
    assert "joint 'torso_lift_joint' on the chain from 'base_footprint' to 'arm_7_link' is " \
           "prismatic" in message and "give --lock torso_lift_joint=VALUE" in message, message


def test_locked_joints_of_every_kind_are_pinocchios(tmp_path):
    """TIAGo: its prismatic torso lift on the chain at 0.1 m, a revolute head joint at 30 deg
    and a continuous wheel at -45 deg off it: the lumped robot is Pinocchio's reduced at those
    values (and its two antenna placeholders, 1e-6 kg with non-physical tensors, point
    masses)."""
    rel, ee = TIAGO
    locks = {"torso_lift_joint": 0.1, "head_1_joint": 30.0, "wheel_right_joint": -45.0}
    p = plan(robotkit.share() / rel, ee, DIST_DIR, locks=locks, freeze=TIAGO_FREEZE)
    assert p.robot.n == 7 and "torso_lift_joint" not in [j.name for j in p.robot.joints]
    assert sorted(robotkit.point_masses(p.robot.notices)) == ["base_antenna_left_link",
                                                              "base_antenna_right_link"]
    lines = [n for n in p.robot.notices if "(--lock)" in n]
    assert len(lines) == 3 and any("locked at 0.1 m" in n for n in lines), lines
    assert any("head_1_joint' locked at 30 deg" in n for n in lines), lines
    radians = {"torso_lift_joint": 0.1, "head_1_joint": math.radians(30),
               "wheel_right_joint": math.radians(-45)}
    robotkit.assert_pinocchios(robotkit.share() / rel, p.robot, p.satellite, tmp_path,
                               locked=radians)
    # A lock is not a freeze at zero: the head at 30 deg moves the base's CoM.
    q0 = plan(robotkit.share() / rel, ee, DIST_DIR,
              locks={"torso_lift_joint": 0.1, "wheel_right_joint": -45.0},
              freeze=TIAGO_FREEZE)
    assert q0.robot.base.com.tolist() != p.robot.base.com.tolist()


@pytest.mark.parametrize("locks, expected", [
    ({"torso_lift_joint": 0.5},
     "--lock torso_lift_joint=0.5 m is outside its limits [0, 0.35] m"),
    ({"torso_lift_jiont": 0.1},
     "no joint 'torso_lift_jiont' to --lock (did you mean 'torso_lift_joint'"),
    ({"torso_lift_joint": 0.1, "arm_tool_joint": 0.0},
     "--lock arm_tool_joint: a fixed joint cannot be locked"),
])
def test_bad_locks(locks, expected):
    rel, ee = TIAGO
    with pytest.raises(UrdfError) as err:
        plan(robotkit.share() / rel, ee, DIST_DIR, locks=locks)
    assert expected in str(err.value) and "\n" not in str(err.value), str(err.value)


def test_freeze_folds_a_branch_and_refuses_the_chain():
    """B1-Z1 with every branch off the arm frozen is the serial arm; one leg less frozen, that
    leg's three joints are active (joints 1-3 on the base, DESIGN §18's numbering), the rest
    of the robot the same numbers."""
    rel, ee = THIRD_PARTY["b1_z1"]
    path = robotkit.share() / rel
    frozen = plan(path, ee, DIST_DIR, freeze=robotkit.FREEZE["b1_z1"])
    assert frozen.robot.serial and frozen.robot.n == 6
    named = [n for n in frozen.robot.notices if "--freeze FR_hip" in n]
    assert {n.split("'")[1] for n in named} == {"FR_hip", "FR_thigh", "FR_calf"}, named
    from freefloat.robot.read import read_urdf
    from freefloat.robot.tree import reduce_tree
    one_leg = reduce_tree(read_urdf(path), ee, freeze=[f for f in robotkit.FREEZE["b1_z1"]
                                                       if f != "FL_hip"])
    assert [j.name for j in one_leg.joints[:3]] == ["FL_hip_joint", "FL_thigh_joint",
                                                    "FL_calf_joint"], one_leg.joints
    assert one_leg.tree[:4] == (0, 1, 2, 0) and one_leg.ee_number == 9
    assert [j.name for j in one_leg.joints[3:]] == [j.name for j in frozen.robot.joints]
    with pytest.raises(UrdfError, match=r"--freeze link03: the link is on the chain from 'base' "
                                        r"to 'gripperStator' \(give --lock JOINT=VALUE"):
        plan(path, ee, DIST_DIR, freeze=["link03"])
    with pytest.raises(UrdfError, match=r"no link 'FR_hp' to --freeze \(did you mean 'FR_hip'"):
        plan(path, ee, DIST_DIR, freeze=["FR_hp"])


def test_the_ee_may_be_a_link_with_children(tmp_path):
    """Kinova's j2s6s200_link_6 carries the end-effector frame and two fingers: as the ee, what
    hangs off it is lumped into the last joint's link, as Pinocchio reduces it."""
    rel, _ = THIRD_PARTY["kinova"]
    path = robotkit.share() / rel
    p = plan(path, "j2s6s200_link_6", DIST_DIR)
    assert p.robot.ee_link == "j2s6s200_link_6" and p.robot.n == 6
    leaf = plan(path, "j2s6s200_end_effector", DIST_DIR)
    # The same bodies (the ee link of the leaf is a massless frame): only the ee frame moves.
    assert p.robot.parameters().keys() == leaf.robot.parameters().keys()
    assert p.robot.joints[-1].link.mass == leaf.robot.joints[-1].link.mass
    assert p.robot.ee_xyz.tolist() != leaf.robot.ee_xyz.tolist()
    robotkit.assert_pinocchios(path, p.robot, p.satellite, tmp_path)


def test_ee_typo_did_you_mean_and_a_list_with_its_count():
    rel, _ = THIRD_PARTY["b1_z1"]
    with pytest.raises(UrdfError) as err:
        plan(robotkit.share() / rel, "link6", DIST_DIR)
    message = str(err.value)
    assert "no link 'link6' for the end-effector (any link but the root) (did you mean " \
           "'link06'" in message, message
    from freefloat.robot.read import read_urdf
    others = len(read_urdf(robotkit.share() / rel).links) - 1  # all but the root
    assert f"… and {others - 12} more)" in message, message


def test_a_short_list_is_complete(tmp_path):
    path, _, _ = SHIPPED["chapter"]
    r = clikit.run_cli(["fmus", path, "--ee", "nowhere", "--out", tmp_path / "out"])
    assert r.returncode == 1 and r.stderr.count("\n") == 1, r.stderr
    assert "links: 'link1', 'link2', 'link3', 'link4', 'link5', 'link6', 'link7', 'ee')" \
        in r.stderr and "more" not in r.stderr, r.stderr


def test_lock_option_parses_and_replays(tmp_path):
    r = clikit.run_cli(["fmus", SHIPPED["chapter"][0], "--ee", "ee", "--out", tmp_path,
                        "--lock", "joint1"])
    assert r.returncode == 2 and "'joint1' is not JOINT=VALUE" in r.stderr, r.stderr


def test_the_printed_line_carries_the_locks_and_freezes():
    """The one line of choices (freefloat.cli.commands._fmus_replay) with --lock and --freeze
    as given, parsed back by the command's own parser to the same values."""
    import shlex
    import types

    from freefloat.cli import commands
    from freefloat.cli.main import _build_parser
    rel, ee = TIAGO
    path = str(robotkit.share() / rel)
    argv = ["fmus", path, "--ee", ee, "--out", "out", "--lock", "torso_lift_joint=0.15",
            "--lock", "head_1_joint=-30", "--freeze", "wheel_left_link", "--freeze",
            "arm_tool_link", "--freeze", "head_2_link", "--freeze", "wheel_right_link"]
    args = _build_parser().parse_args(argv)
    p = plan(path, ee, DIST_DIR, locks=dict(args.lock), freeze=args.freeze)
    t = p.arranged.values["trajectory"]
    written = types.SimpleNamespace(satellite=p.satellite, q0_deg=p.arranged.configuration.q0_deg,
                                    amplitude=0.2, direction=[t[f"u[{k}]"] for k in (1, 2, 3)])
    line = commands._fmus_replay(args, written)
    again = _build_parser().parse_args(shlex.split(line)[1:])
    assert again.lock == [("torso_lift_joint", 0.15), ("head_1_joint", -30.0)]
    assert again.freeze == ["wheel_left_link", "arm_tool_link", "head_2_link",
                            "wheel_right_link"] and again.amplitude == 0.2
    assert again.q0 == list(p.arranged.configuration.q0_deg)
    assert again.base_mass == 140 and again.base_inertia == [18, 20, 22, 0, 0, 0]
