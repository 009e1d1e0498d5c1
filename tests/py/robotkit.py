"""Pinocchio as the oracle of the URDF reader (freefloat.robot).

Two Pinocchio models of one robot: the oracle, ``buildModelFromUrdf(path, JointModelFreeFlyer())``
reduced by ``buildReducedModel`` with every joint that is not one of the robot's locked at
zero (what the reader promises to match), and the reader's own numbers rebuilt with
``JointModelRZ`` joints (what the FMUs compute with). Both have zero gravity.
"""

from __future__ import annotations

import pathlib

import numpy as np
import pinocchio as pin

from freefloat.robot import Robot
from freefloat.robot.geometry import Placement, rpy_matrix

ROOT = pathlib.Path(__file__).resolve().parents[2]
ROBOTS = ROOT / "robots"
#: The shipped robots: (file, end-effector link, joint count).
SHIPPED = {"chapter": (ROBOTS / "chapter.urdf", "ee", 7),
           "panda": (ROBOTS / "panda" / "panda.urdf", "panda_hand_tcp", 7),
           "ur5": (ROBOTS / "ur5" / "ur5_robot.urdf", "ee_link", 6)}


#: Where docs/robots.md's rows mount a third-party arm's root on the chapter's base (the chapter's
#: shoulder position).
MOUNT = Placement(np.eye(3), np.array([0.3, 0.0, 0.5]))
#: The shipped third-party arms on the chapter's base, as docs/robots.md's rows write them: the
#: Panda in Franka's "ready" posture (its amplitude search takes three runs), the UR5 (6
#: joints: FMUs of another joint count than the build's 7) at its default q0 (deg).
ARMS = {"panda": [0, -45, 0, -135, 0, 90, 45], "ur5": None}


def write_arm(out: pathlib.Path, dist: pathlib.Path, name: str):
    """`freefloat fmus` of a shipped arm as its row in docs/robots.md: (out, the Written)."""
    from freefloat.robot import Satellite, write_fmus
    from freefloat.robot.mount import CHAPTER_BASE
    path, ee, _ = SHIPPED[name]
    written = write_fmus(path, ee, out, dist, satellite=Satellite(CHAPTER_BASE, MOUNT),
                         q0_deg=ARMS[name])
    return out, written


def oracle(path: pathlib.Path, robot: Robot) -> pin.Model:
    """Pinocchio's model of the URDF with a free-flyer root, reduced to the robot's joints."""
    full = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
    keep = {j.name for j in robot.joints} | {"universe", "root_joint"}
    lock = [full.getJointId(name) for name in full.names if name not in keep]
    model = pin.buildReducedModel(full, lock, pin.neutral(full)) if lock else full
    model.gravity = pin.Motion.Zero()
    return model


def from_robot(robot: Robot) -> pin.Model:
    """The reader's numbers as a Pinocchio model: free flyer, revolute-z joints on their
    parents (robot.tree: Pinocchio joint k + 1 for the reader's k, the free flyer for 0),
    frame "ee" on the ee joint."""
    model = pin.Model()
    root = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "root_joint")
    model.appendBodyToJoint(root, _inertia(robot.base), pin.SE3.Identity())
    for j, up in zip(robot.joints, robot.tree):
        placement = pin.SE3(rpy_matrix(j.rpy), j.xyz.copy())
        jid = model.addJoint(up + 1, pin.JointModelRZ(), placement, j.name)
        model.appendBodyToJoint(jid, _inertia(j.link), pin.SE3.Identity())
    ee = pin.SE3(rpy_matrix(robot.ee_rpy), robot.ee_xyz.copy())
    model.addFrame(pin.Frame("ee", robot.ee_number + 1, ee, pin.FrameType.OP_FRAME))
    model.gravity = pin.Motion.Zero()
    return model


def _inertia(body) -> pin.Inertia:
    xx, yy, zz, xy, yz, xz = body.inertia
    tensor = np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
    return pin.Inertia(body.mass, body.com.copy(), tensor)


def pin_configuration(model: pin.Model, base: pin.SE3, q: np.ndarray) -> np.ndarray:
    """Pinocchio's configuration for base pose and joint angles q, in the model's joint order
    (one angle per joint after the free flyer; a continuous joint takes (cos q, sin q))."""
    out = pin.neutral(model)
    out[:7] = pin.SE3ToXYZQUAT(base)
    for k, angle in enumerate(q):
        joint = model.joints[k + 2]
        if joint.nq == 2:
            out[joint.idx_q:joint.idx_q + 2] = (np.cos(angle), np.sin(angle))
        else:
            out[joint.idx_q] = angle
    return out


def mass_matrix(model: pin.Model, qp: np.ndarray) -> np.ndarray:
    m = pin.crba(model, model.createData(), qp).copy()
    return np.triu(m) + np.triu(m, 1).T


def share() -> pathlib.Path:
    """example-robot-data's robots/ folder (the pip package's cmeel prefix)."""
    from importlib.metadata import distribution
    return pathlib.Path(distribution("example-robot-data").locate_file(
        "cmeel.prefix/share/example-robot-data/robots"))


#: Robots of example-robot-data that are not shipped, as a user takes them: (file under
#: share(), --ee link). Kinova: continuous joints, a root of mass 0; Talos' left arm: a
#: default-singular middle of its ranges; the Z1 on the B1 legged base: a placeholder root link
#: of 1e-6 kg with a rank-1 tensor, twelve leg joints frozen.
THIRD_PARTY = {"kinova": ("kinova_description/robots/kinova.urdf", "j2s6s200_end_effector"),
               "talos_left_arm": ("talos_data/robots/talos_left_arm.urdf",
                                  "gripper_left_base_link"),
               "b1_z1": ("b1_description/urdf/b1-z1.urdf", "gripperStator")}
#: The branches each of them folds with --freeze to stay the serial arm docs/robots.md's rows
#: give (DESIGN §18: every other branch is active): Talos' gripper, B1's legs and the Z1's
#: gripper jaw (freefloat.robot.tree.off_chain_branches).
FREEZE = {"kinova": (), "talos_left_arm": ("gripper_left_motor_double_link",),
          "b1_z1": ("FR_hip", "FL_hip", "RR_hip", "RL_hip", "gripperMover")}


def freeze_args(name: str) -> list[str]:
    """The --freeze options of THIRD_PARTY[name] (FREEZE)."""
    return [a for link in FREEZE[name] for a in ("--freeze", link)]


def point_masses(notices) -> list[str]:
    """The links the reader took as point masses, from its notices."""
    import re
    return [m.group(1) for n in notices
            if (m := re.search(r"link '([^']+)' \(.*taken as a point mass", n))]


def consistent_copy(path: pathlib.Path, links, folder: pathlib.Path) -> pathlib.Path:
    """A copy of the URDF with the given links' <inertia> zero: the same lumping as the reader's
    (a point mass at the CoM), for Pinocchio to read."""
    import xml.etree.ElementTree as ET
    tree = ET.parse(path)
    for link in tree.getroot().findall("link"):
        if link.get("name") in links:
            for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"):
                link.find("inertial/inertia").set(k, "0")
    out = folder / path.name
    tree.write(out)
    return out


def oracle_on(path: pathlib.Path, robot: Robot, satellite, locked=None) -> pin.Model:
    """Pinocchio's free-flyer model of the URDF reduced to the robot's joints (the others
    locked at ``locked``'s values, rad or m, else at zero), with the satellite's inertia
    (mounted at the root's origin) added to the root body; None: the root as it is."""
    full = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
    keep = {j.name for j in robot.joints} | {"universe", "root_joint"}
    q_ref = pin.neutral(full)
    for name, value in (locked or {}).items():
        joint = full.joints[full.getJointId(name)]
        if joint.nq == 2:
            q_ref[joint.idx_q:joint.idx_q + 2] = (np.cos(value), np.sin(value))
        else:
            q_ref[joint.idx_q] = value
    lock = [full.getJointId(name) for name in full.names if name not in keep]
    model = pin.buildReducedModel(full, lock, q_ref) if lock else full
    if satellite is not None:
        assert np.allclose(satellite.mount.matrix(), np.eye(4))
        model.inertias[1] = model.inertias[1] + _inertia(satellite.base)
    model.gravity = pin.Motion.Zero()
    return model


def assert_pinocchios(path: pathlib.Path, robot: Robot, satellite, folder: pathlib.Path,
                      locked=None, configurations: int = 3) -> None:
    """The robot's forward kinematics (every joint frame, the ee frame) and mass matrix are
    Pinocchio's free-flyer model of the same URDF with the same lumping (oracle_on of
    consistent_copy), at the base pose identity with q = 0 and at random ones. Tolerances:
    tests/py/test_robot_urdf.py's (1e-12 m; 1e-12 of the mass matrix's largest entry)."""
    import math
    copy = consistent_copy(path, point_masses(robot.notices), folder)
    model = oracle_on(copy, robot, satellite, locked)
    assert [j.name for j in robot.joints] == list(model.names[2:])
    ours = from_robot(robot)
    data = model.createData()
    fid = model.getFrameId(robot.ee_link, pin.FrameType.BODY)
    rng = np.random.default_rng(29)
    poses = [(pin.SE3.Identity(), np.zeros(robot.n))]
    for _ in range(configurations):
        poses.append((pin.SE3(pin.Quaternion(rng.normal(size=4)).normalized().matrix(),
                              rng.uniform(-1, 1, 3)), rng.uniform(-math.pi, math.pi, robot.n)))
    for base, q in poses:
        qp = pin_configuration(model, base, q)
        pin.framesForwardKinematics(model, data, qp)
        frames, ee = robot.forward_kinematics(q, Placement(base.rotation, base.translation))
        for k, frame in enumerate(frames):
            np.testing.assert_allclose(frame.p, data.oMi[k + 2].translation, rtol=0, atol=1e-12)
        np.testing.assert_allclose(ee.matrix(), data.oMf[fid].homogeneous, rtol=0, atol=1e-12)
        m_pin = mass_matrix(model, qp)
        m_ours = mass_matrix(ours, pin_configuration(ours, base, q))
        np.testing.assert_allclose(m_ours, m_pin, rtol=0, atol=1e-12 * np.abs(m_pin).max())
