"""A kinematic tree for the FMU tests (DESIGN §18): the chapter's arm (joints 1..7, the
end-effector on joint 7) with a second branch of two joints on the base (joint 8 on the base,
joint 9 on joint 8), so that the ee joint is not the last one. Written into dist/'s plant and
controllers by freefloat/robot/fmu_writer.py (Integer parameters robot.joint[i].parent and
robot.ee.joint in resources/parameters.txt), and the same tree built in Pinocchio.
"""

from __future__ import annotations

import pathlib

import numpy as np
import pinmodel as pm
import pinocchio as pin

from freefloat.robot.fmu_writer import fmi2_guid, write_fmu

N = 9
#: parent[i] of joint i + 1 (0 = the base): the chain 1..7, then the branch 8 -> 9.
PARENT = [0, 1, 2, 3, 4, 5, 6, 0, 8]
EE_JOINT = 7
ON_CHAIN = np.array([True] * 7 + [False, False])
#: The branch: mounted on the base opposite the arm, its links as the arm's first two.
BRANCH_XYZ = [(-0.3, 0.0, 0.5), (0.0, 0.0, 0.3)]
BRANCH_RPY_DEG = [(0, 0, 0), (-90, 0, 0)]
BRANCH_COM = [(0.0, 0.0, 0.15), (0.0, -0.2, 0.0)]
#: The plant's initial angles: the chapter's q0, the branch bent.
Q0 = np.concatenate([pm.default_q0(), [0.4, -0.7]])


def xyz(i: int) -> tuple[float, float, float]:
    return tuple(pm.JOINT_XYZ[i]) if i < 7 else BRANCH_XYZ[i - 7]


def rpy_deg(i: int) -> tuple[float, float, float]:
    return tuple(pm.JOINT_RPY_DEG[i]) if i < 7 else BRANCH_RPY_DEG[i - 7]


def com(i: int) -> tuple[float, float, float]:
    return tuple(pm.LINK_COM[i]) if i < 7 else BRANCH_COM[i - 7]


def robot_values(parent: list[int] | None = None, ee_joint: int = EE_JOINT) -> dict:
    """The robot.* start values of the tree (every joint and link given, in SI units)."""
    v: dict = {}
    inertia = (pm.LINK_INERTIA[0, 0], pm.LINK_INERTIA[1, 1], pm.LINK_INERTIA[2, 2], 0.0, 0.0,
               0.0)
    for i in range(N):
        k = i + 1
        v[f"robot.link[{k}].mass"] = pm.LINK_MASS
        for c in range(3):
            v[f"robot.link[{k}].com[{c + 1}]"] = com(i)[c]
            v[f"robot.joint[{k}].xyz[{c + 1}]"] = xyz(i)[c]
            v[f"robot.joint[{k}].rpy[{c + 1}]"] = rpy_deg(i)[c] * pm.DEG
        for c in range(6):
            v[f"robot.link[{k}].inertia[{c + 1}]"] = inertia[c]
        v[f"robot.joint[{k}].parent"] = (parent or PARENT)[i]
    v["robot.ee.joint"] = ee_joint
    return v


def array(name: str, values: np.ndarray) -> dict:
    return {f"{name}[{k + 1}]": float(x) for k, x in enumerate(values)}


def write(dist: pathlib.Path, name: str, out: pathlib.Path, values: dict) -> pathlib.Path:
    """dist/<name>.fmu written for the tree's 9 joints with ``values`` into ``out``."""
    target = out / f"{name}.fmu"
    write_fmu(dist / f"{name}.fmu", target, values, joints=N,
              descriptions=dist / "descriptions")
    return target


def write_fmi3(dist: pathlib.Path, name: str, out: pathlib.Path, values: dict) -> pathlib.Path:
    """dist/fmi3/<name>.fmu written for the tree's 9 joints."""
    target = out / f"{name}.fmu"
    write_fmu(dist / "fmi3" / f"{name}.fmu", target, values, joints=N,
              descriptions=dist / "fmi3" / "descriptions",
              table_guid=fmi2_guid(dist, name, N))
    return target


def pin_model(with_target: bool = True) -> pin.Model:
    """The tree in Pinocchio: free-flyer base, revolute-z joints "joint1".."joint9" added in
    our order (so Pinocchio's v is ours), frame "ee" on joint 7, the true target there."""
    model = pin.Model()
    base = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "base")
    model.appendBodyToJoint(base, pin.Inertia(pm.BASE_MASS, np.zeros(3), pm.BASE_INERTIA),
                            pin.SE3.Identity())
    ids = []
    for i in range(N):
        placement = pin.SE3(pm.rpy_matrix(*(np.array(rpy_deg(i)) * pm.DEG)),
                            np.array(xyz(i), dtype=float))
        parent = base if PARENT[i] == 0 else ids[PARENT[i] - 1]
        j = model.addJoint(parent, pin.JointModelRZ(), placement, f"joint{i + 1}")
        model.appendBodyToJoint(j, pin.Inertia(pm.LINK_MASS, np.array(com(i), dtype=float),
                                               pm.LINK_INERTIA), pin.SE3.Identity())
        ids.append(j)
    ee = pin.SE3(np.eye(3), np.array(pm.EE_XYZ))
    model.addFrame(pin.Frame("ee", ids[EE_JOINT - 1], ee, pin.FrameType.OP_FRAME))
    if with_target:
        model.appendBodyToJoint(ids[EE_JOINT - 1], target_inertia(), ee)
    model.gravity = pin.Motion.Zero()
    return model


def target_inertia() -> pin.Inertia:
    """The true target (DESIGN §2) about the ee frame, ee axes."""
    return pin.Inertia(pm.TARGET_MASS, np.array(pm.TARGET_COM), pm.TARGET_INERTIA)


#: A dual arm of 14 joints: the chapter's arm (1..7, the ee on joint 7) and its copy (8..14)
#: on the other side of the base, turned by 180 deg about z, a second end-effector on joint 14.
DUAL_N = 14
DUAL_PARENT = [0, 1, 2, 3, 4, 5, 6, 0, 8, 9, 10, 11, 12, 13]
DUAL_Q0 = np.concatenate([pm.default_q0(), pm.default_q0()])


def dual_values(ee2: bool = True) -> dict:
    """The robot.* (and robot.ee2.*) start values of the dual arm."""
    v: dict = {}
    inertia = (pm.LINK_INERTIA[0, 0], pm.LINK_INERTIA[1, 1], pm.LINK_INERTIA[2, 2], 0.0, 0.0,
               0.0)
    for i in range(DUAL_N):
        k, a = i + 1, i % 7
        xyz_i = (-0.3, 0.0, 0.5) if i == 7 else pm.JOINT_XYZ[a]
        rpy_i = np.array((0, 0, 180) if i == 7 else pm.JOINT_RPY_DEG[a]) * pm.DEG
        v[f"robot.link[{k}].mass"] = pm.LINK_MASS
        for c in range(3):
            v[f"robot.link[{k}].com[{c + 1}]"] = pm.LINK_COM[a][c]
            v[f"robot.joint[{k}].xyz[{c + 1}]"] = xyz_i[c]
            v[f"robot.joint[{k}].rpy[{c + 1}]"] = rpy_i[c]
        for c in range(6):
            v[f"robot.link[{k}].inertia[{c + 1}]"] = inertia[c]
        v[f"robot.joint[{k}].parent"] = DUAL_PARENT[i]
    v["robot.ee.joint"] = 7
    if ee2:
        v["robot.ee2.joint"] = 14
        v |= array("robot.ee2.xyz", pm.EE_XYZ)
    return v


def write_dual(dist: pathlib.Path, name: str, out: pathlib.Path, values: dict) -> pathlib.Path:
    target = out / f"{name}.fmu"
    write_fmu(dist / f"{name}.fmu", target, values, joints=DUAL_N,
              descriptions=dist / "descriptions")
    return target
