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


#: Where the README's rows mount a third-party arm's root on the chapter's base (the chapter's
#: shoulder position).
MOUNT = Placement(np.eye(3), np.array([0.3, 0.0, 0.5]))
#: The shipped third-party arms on the chapter's base, as the README's rows write them: the
#: Panda in Franka's "ready" posture (its amplitude search takes three runs), the UR5 (6
#: joints: FMUs of another joint count than the build's 7) at its default q0 (deg).
ARMS = {"panda": [0, -45, 0, -135, 0, 90, 45], "ur5": None}


def write_arm(out: pathlib.Path, dist: pathlib.Path, name: str):
    """`freefloat fmus` of a shipped arm as its README row: (out, the Written)."""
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
    """The reader's numbers as a Pinocchio model: free flyer, revolute-z joints, frame "ee"."""
    model = pin.Model()
    parent = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "root_joint")
    model.appendBodyToJoint(parent, _inertia(robot.base), pin.SE3.Identity())
    for j in robot.joints:
        placement = pin.SE3(rpy_matrix(j.rpy), j.xyz.copy())
        parent = model.addJoint(parent, pin.JointModelRZ(), placement, j.name)
        model.appendBodyToJoint(parent, _inertia(j.link), pin.SE3.Identity())
    ee = pin.SE3(rpy_matrix(robot.ee_rpy), robot.ee_xyz.copy())
    model.addFrame(pin.Frame("ee", parent, ee, pin.FrameType.OP_FRAME))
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
