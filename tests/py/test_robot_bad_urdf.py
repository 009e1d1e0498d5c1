"""Every bad URDF gets one line naming the file and the joint or link; and a chain the shipped
robots do not exercise (axes off the coordinate axes, a continuous joint, a massive fixed link
mid-chain, an inertial frame turned, a revolute branch) still reads as Pinocchio reads it."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
import robotkit

from freefloat.errors import UrdfError
from freefloat.robot import read_robot
from freefloat.robot.geometry import Placement

INERTIAL = ('<inertial><origin xyz="0.01 0.02 0.1" rpy="0.1 -0.2 0.3"/><mass value="2"/>'
            '<inertia ixx="0.03" ixy="0.001" ixz="0" iyy="0.04" iyz="0.002" izz="0.02"/>'
            '</inertial>')
LIMIT = '<limit effort="50" velocity="2" lower="-3" upper="3"/>'


def chain_urdf(n: int = 6, joint_type: str = "revolute", extra: str = "",
               inertial: dict[int, str] | None = None, axis: dict[int, str] | None = None,
               kinds: dict[int, str] | None = None) -> str:
    """A base l0, links l1..ln on joints j1..jn, and the end-effector link "tool" on a fixed
    joint; `kinds`, `axis` and `inertial` replace a joint's type, axis or a link's inertial."""
    inertial, axis, kinds = inertial or {}, axis or {}, kinds or {}
    parts = ['<?xml version="1.0"?>', '<robot name="test">',
             f'<link name="l0">{inertial.get(0, INERTIAL)}</link>']
    for i in range(1, n + 1):
        kind = kinds.get(i, joint_type)
        parts.append(f'<joint name="j{i}" type="{kind}"><parent link="l{i - 1}"/>'
                     f'<child link="l{i}"/><origin xyz="0.1 0 0.2" rpy="0.3 0.2 -0.1"/>'
                     f'<axis xyz="{axis.get(i, "0 0 1")}"/>{LIMIT}</joint>')
        parts.append(f'<link name="l{i}">{inertial.get(i, INERTIAL)}</link>')
    parts += [f'<joint name="tool_joint" type="fixed"><parent link="l{n}"/>'
              '<child link="tool"/><origin xyz="0 0 0.1"/></joint>', '<link name="tool"/>',
              extra, '</robot>']
    return "\n".join(parts)


BAD_MASS = '<inertial><mass value="-1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>'  # noqa: E501
NOT_TRIANGLE = '<inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="3"/></inertial>'  # noqa: E501
NOT_PSD = '<inertial><mass value="1"/><inertia ixx="1" ixy="2" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>'  # noqa: E501
XXE = ('<?xml version="1.0"?><!DOCTYPE robot [<!ENTITY x SYSTEM "file:///etc/passwd">]>'
       '<robot name="x"><link name="&x;"/></robot>')
LAUGHS = ('<?xml version="1.0"?><!DOCTYPE lolz [<!ENTITY lol "lol">'
          + "".join(f'<!ENTITY lol{k} "{("&lol" + str(k - 1) + ";") * 10 if k > 1 else "&lol;" * 10}">'  # noqa: E501
                    for k in range(1, 10))
          + ']><robot name="&lol9;"/>')

CASES = {
    "prismatic on the chain": (chain_urdf(kinds={3: "prismatic"}), "tool",
                               "joint 'j3' on the chain from 'l0' to 'tool' is prismatic"),
    "floating on the chain": (chain_urdf(kinds={2: "floating"}), "tool",
                              "joint 'j2' on the chain from 'l0' to 'tool' is floating"),
    "planar on the chain": (chain_urdf(kinds={2: "planar"}), "tool", "joint 'j2' on the chain"),
    "fewer than 6 joints": (chain_urdf(n=5), "tool", "5 revolute joints from 'l0' to 'tool'"),
    "more than 24 joints": (chain_urdf(n=25), "tool", "25 revolute joints from 'l0' to 'tool': "
                            "at most 24"),
    "two parents": (chain_urdf(extra='<joint name="again" type="fixed"><parent link="l1"/>'
                                     '<child link="l4"/></joint>'), "tool",
                    "link 'l4' has two parents (joints 'j4' and 'again')"),
    "two roots": (chain_urdf(extra='<link name="stray"/>'), "tool", "2 root links ('l0', 'stray')"),
    "missing ee": (chain_urdf(), "hand", "no link 'hand' for the end-effector"),
    "negative mass": (chain_urdf(inertial={2: BAD_MASS}), "tool",
                      "link 'l2': non-physical inertia: mass -1 < 0"),
    "triangle inequality": (chain_urdf(inertial={4: NOT_TRIANGLE}), "tool",
                            "link 'l4': non-physical inertia: violates the triangle inequality"),
    "not positive": (chain_urdf(inertial={1: NOT_PSD}), "tool",
                     "link 'l1': non-physical inertia: not positive semi-definite"),
    "mimic on the chain": (chain_urdf().replace(f'{LIMIT}</joint>\n<link name="l5">',
                                                f'{LIMIT}<mimic joint="j1"/></joint>\n'
                                                '<link name="l5">'),
                           "tool", "joint 'j5' on the chain from 'l0' to 'tool' mimics joint 'j1'"),
    "revolute without limit": (chain_urdf().replace(LIMIT, "", 1), "tool",
                               "joint 'j1': a revolute joint needs <limit"),
    "unknown link": (chain_urdf().replace('<child link="tool"/>', '<child link="tol"/>'),
                     "tool", "joint 'tool_joint': names link 'tol', which is not defined"),
    "bad number": (chain_urdf().replace('xyz="0.1 0 0.2"', 'xyz="0.1 zero 0.2"', 1), "tool",
                   "joint 'j1': xyz=\"0.1 zero 0.2\" is not 3 numbers"),
    "non-finite number": (chain_urdf().replace('xyz="0.1 0 0.2"', 'xyz="0.1 nan 0.2"', 1),
                          "tool", "joint 'j1': xyz=\"0.1 nan 0.2\" is not 3 finite numbers"),
    "unknown joint type": (chain_urdf(kinds={1: "ball"}), "tool", "joint 'j1': unknown type"),
    "not URDF": ('<?xml version="1.0"?><sdf version="1.6"><model name="m"/></sdf>', "tool",
                 "not a URDF file (root element <sdf>"),
    "not XML": ("<robot name='x'><link name='a'></robot>", "tool", "not well-formed XML"),
    "XXE": (XXE, "tool", "contains a DTD or entity declaration"),
    "billion laughs": (LAUGHS, "tool", "contains a DTD or entity declaration"),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_bad_urdf_one_line(case, tmp_path):
    text, ee, expected = CASES[case]
    path = tmp_path / "robot.urdf"
    path.write_text(text)
    with pytest.raises(UrdfError) as err:
        read_robot(path, ee)
    message = str(err.value)
    assert message.startswith("robot.urdf: ") and "\n" not in message, message
    assert expected in message, message


def test_missing_file(tmp_path):
    with pytest.raises(UrdfError, match="^nothere.urdf: cannot be read"):
        read_robot(tmp_path / "nothere.urdf", "tool")


def test_general_chain_reads_as_pinocchio_reads_it(tmp_path):
    """Unaligned and negative axes, a continuous joint, inertial frames turned, a fixed link
    with mass mid-chain (lumped into j3's link), a revolute branch off l5 (an active joint 8,
    its parent joint 5, DESIGN §18)."""
    axes = {1: "0 0 1", 2: "0.3 -0.5 0.8", 3: "0 -1 0", 4: "1 0 0", 5: "0 0 -1", 6: "-0.6 0 0.8",
            7: "0 1 0"}
    text = chain_urdf(n=7, axis=axes, kinds={6: "continuous"}, extra=(
        '<joint name="branch" type="revolute"><parent link="l5"/><child link="side"/>'
        f'<origin xyz="0 0.2 0"/><axis xyz="1 0 0"/>{LIMIT}</joint>'
        f'<link name="side">{INERTIAL}</link>'))
    # A fixed joint with a massive link between j3's link and j4.
    text = text.replace('<parent link="l3"/>', '<parent link="flange"/>').replace(
        '<link name="l3">', '<joint name="flange_joint" type="fixed"><parent link="l3"/>'
        '<child link="flange"/><origin xyz="0 0 0.05" rpy="0 0.5 0"/></joint>'
        f'<link name="flange">{INERTIAL}</link><link name="l3">')
    path = tmp_path / "general.urdf"
    path.write_text(text)
    robot = read_robot(path, "tool")
    assert robot.n == 8 and robot.notices == ()
    # Pinocchio's order: l5's children by joint name, "branch" before "j6".
    assert robot.tree == (0, 1, 2, 3, 4, 5, 5, 7) and robot.ee_number == 8
    model = robotkit.oracle(path, robot)
    assert list(model.names[2:]) == [j.name for j in robot.joints]
    ours = robotkit.from_robot(robot)
    data = model.createData()
    rng = np.random.default_rng(3)
    for _ in range(4):
        base = pin.SE3.Random()
        q = rng.uniform(-math.pi, math.pi, 8)
        qp = robotkit.pin_configuration(model, base, q)
        pin.framesForwardKinematics(model, data, qp)
        frames, ee = robot.forward_kinematics(q, Placement(base.rotation, base.translation))
        for k, frame in enumerate(frames):
            np.testing.assert_allclose(frame.p, data.oMi[k + 2].translation, atol=1e-12)
        np.testing.assert_allclose(ee.matrix(), data.oMf[model.getFrameId("tool")].homogeneous,
                                   atol=1e-12)
        m_pin = robotkit.mass_matrix(model, qp)
        m_ours = robotkit.mass_matrix(ours, robotkit.pin_configuration(ours, base, q))
        np.testing.assert_allclose(m_ours, m_pin, rtol=0, atol=1e-12 * np.abs(m_pin).max())


def test_command_in_a_real_process(tmp_path):
    """`python -m freefloat fmus` on a hostile URDF: exit 1, one line, nothing written."""
    import subprocess
    import sys
    path = tmp_path / "robot.urdf"
    path.write_text(CASES["XXE"][0])
    out = tmp_path / "out"
    r = subprocess.run([sys.executable, "-m", "freefloat", "fmus", str(path), "--ee", "tool",
                        "--out", str(out)], capture_output=True, text=True, timeout=120)
    assert r.returncode == 1 and r.stdout == "", (r.stdout, r.stderr)
    assert r.stderr == ("freefloat: error: robot.urdf: contains a DTD or entity declaration, "
                        "which is not allowed\n")
    assert not out.exists() or not any(out.iterdir())
