"""The DESIGN §2 robot (and its grasped target) built in Pinocchio: the test oracle.

Reused by the dynamics, plant and controller tests. Conventions (those of the C++ core):
- our configuration is (p_b, quat_b (w, x, y, z), q); Pinocchio's free-flyer q is
  (p_b, quat (x, y, z, w), q), see :func:`to_pin_q`;
- our inertia parameters pi are (m, h_x, h_y, h_z, I_xx, I_yy, I_zz, I_xy, I_yz, I_xz) about the
  body origin; Pinocchio's dynamic parameters are (m, h_x, h_y, h_z, I_xx, I_xy, I_yy, I_xz,
  I_yz, I_zz), see :func:`pi_to_pin` and :func:`pin_to_pi`;
- the model has zero gravity; ``crba`` fills only the upper triangle (use :func:`mass_matrix`).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

DEG = np.pi / 180.0
N_JOINTS = 7
BASE_MASS = 140.0
BASE_INERTIA = np.diag([18.0, 20.0, 22.0])
LINK_MASS = 3.3
LINK_INERTIA = 0.0056 * np.eye(3)
JOINT_RPY_DEG = [(0, 0, 0), (-90, 0, 0), (90, 0, 0), (-90, 0, 0), (90, 0, 0), (-90, 0, 0),
                 (90, 0, 0)]
JOINT_XYZ = [(0.3, 0, 0.5), (0, 0, 0.3), (0, -0.4, 0), (0, 0, 0.4), (0, -0.2, 0), (0, 0, 0.2),
             (0, 0, 0)]
LINK_COM = [(0, 0, 0.15), (0, -0.2, 0), (0, 0, 0.2), (0, -0.1, 0), (0, 0, 0.1), (0, 0, 0),
            (0, 0, 0.075)]
EE_XYZ = (0.0, 0.0, 0.15)
TARGET_MASS = 87.5
TARGET_COM = (0.0, 0.0, 0.5)
TARGET_INERTIA = np.diag([11.25, 12.5, 12.5])
Q0_DEG = (9, -122, -63, 81, 69, 46, 72)
#: True target parameters in our pi order (DESIGN §3).
TARGET_PI = np.array([87.5, 0, 0, 43.75, 33.125, 34.375, 12.5, 0, 0, 0])
#: Our pi index of each Pinocchio dynamic-parameter slot: pin[k] = pi[PIN_FROM_PI[k]].
PIN_FROM_PI = np.array([0, 1, 2, 3, 4, 7, 5, 9, 8, 6])


def default_q0() -> np.ndarray:
    """Default joint angles q0 of DESIGN §2 (rad)."""
    return np.array(Q0_DEG, dtype=float) * DEG


def rpy_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """R = Rx(roll) Ry(pitch) Rz(yaw) (DESIGN §2; note pin.rpy.rpyToMatrix is Rz Ry Rx)."""
    def rot(axis, a):
        c, s = np.cos(a), np.sin(a)
        i, j = ((1, 2), (2, 0), (0, 1))[axis]  # cyclic order: Ry turns z towards x
        r = np.eye(3)
        r[i, i], r[i, j], r[j, i], r[j, j] = c, -s, s, c
        return r
    return rot(0, roll) @ rot(1, pitch) @ rot(2, yaw)


def build_model(with_target: bool = True, target_pi: np.ndarray | None = None) -> pin.Model:
    """The DESIGN §2 model: free-flyer base, 7 revolute-z joints, frame "ee", optional target.

    with_target: append the true target (or ``target_pi`` if given) to joint 7 at the ee.
    target_pi: inertia parameters in our pi order about the ee origin (ee axes); a zero mass
        means no target (Pinocchio's FromDynamicParameters divides by the mass).
    Joints are named "joint1".."joint7", the base joint "base"; model.gravity is zero.
    """
    model = pin.Model()
    parent = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "base")
    model.appendBodyToJoint(parent, pin.Inertia(BASE_MASS, np.zeros(3), BASE_INERTIA),
                            pin.SE3.Identity())
    for i in range(N_JOINTS):
        placement = pin.SE3(rpy_matrix(*(np.array(JOINT_RPY_DEG[i]) * DEG)),
                            np.array(JOINT_XYZ[i], dtype=float))
        parent = model.addJoint(parent, pin.JointModelRZ(), placement, f"joint{i + 1}")
        model.appendBodyToJoint(parent, pin.Inertia(LINK_MASS, np.array(LINK_COM[i], dtype=float),
                                                    LINK_INERTIA), pin.SE3.Identity())
    ee = pin.SE3(np.eye(3), np.array(EE_XYZ))
    model.addFrame(pin.Frame("ee", parent, ee, pin.FrameType.OP_FRAME))
    if target_pi is not None and float(target_pi[0]) == 0.0:
        if np.any(np.asarray(target_pi) != 0.0):
            raise ValueError("target_pi: zero mass with nonzero moments is not a rigid body")
        with_target = False
    if with_target:
        if target_pi is None:
            inertia = pin.Inertia(TARGET_MASS, np.array(TARGET_COM), TARGET_INERTIA)
        else:
            inertia = pin.Inertia.FromDynamicParameters(pi_to_pin(target_pi))
        model.appendBodyToJoint(parent, inertia, ee)
    model.gravity = pin.Motion.Zero()
    return model


def to_pin_q(p: np.ndarray, quat_wxyz: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Our (p_b, quat_b (w, x, y, z), q) to Pinocchio's configuration (p, x, y, z, w, q)."""
    w, x, y, z = np.asarray(quat_wxyz, dtype=float)
    return np.concatenate([np.asarray(p, dtype=float), [x, y, z, w], np.asarray(q, dtype=float)])


def pi_to_pin(pi: np.ndarray) -> np.ndarray:
    """Our pi order to Pinocchio's dynamic-parameter order."""
    return np.asarray(pi, dtype=float)[PIN_FROM_PI]


def pin_to_pi(dp: np.ndarray) -> np.ndarray:
    """Pinocchio's dynamic-parameter order to our pi order."""
    out = np.empty(10)
    out[PIN_FROM_PI] = np.asarray(dp, dtype=float)
    return out


def mass_matrix(model: pin.Model, data: pin.Data, q_pin: np.ndarray) -> np.ndarray:
    """Full symmetric mass matrix (pin.crba fills the upper triangle only)."""
    m = pin.crba(model, data, q_pin).copy()
    return np.triu(m) + np.triu(m, 1).T


def ee_frame_id(model: pin.Model) -> int:
    return model.getFrameId("ee")


def inverted_chain(model: pin.Model, data: pin.Data, q_pin: np.ndarray, v: np.ndarray):
    """T, dT, H' = T^T M T and C' = T^T M dT + T^T C T of DESIGN §3, all from Pinocchio.

    J is the ee LOCAL frame Jacobian, dJ its LOCAL time variation; returns (T, dT, Hp, Cp).
    """
    fid = ee_frame_id(model)
    m = mass_matrix(model, data, q_pin)
    c = pin.computeCoriolisMatrix(model, data, q_pin, v).copy()
    pin.computeJointJacobiansTimeVariation(model, data, q_pin, v)
    pin.updateFramePlacements(model, data)
    j = pin.getFrameJacobian(model, data, fid, pin.LOCAL).copy()
    dj = pin.getFrameJacobianTimeVariation(model, data, fid, pin.LOCAL).copy()
    nv = model.nv
    jbi = np.linalg.inv(j[:, :6])
    djbi = -jbi @ dj[:, :6] @ jbi
    t = np.eye(nv)
    t[:6, :6] = jbi
    t[:6, 6:] = -jbi @ j[:, 6:]
    dt = np.zeros((nv, nv))
    dt[:6, :6] = djbi
    dt[:6, 6:] = -djbi @ j[:, 6:] - jbi @ dj[:, 6:]
    return t, dt, t.T @ m @ t, t.T @ m @ dt + t.T @ c @ t


def total_momentum(model: pin.Model, data: pin.Data, q_pin: np.ndarray,
                   v: np.ndarray) -> np.ndarray:
    """Total spatial momentum (linear, angular about the world origin), world axes."""
    pin.forwardKinematics(model, data, q_pin, v)
    h = pin.Force.Zero()
    for i in range(1, model.njoints):
        h += data.oMi[i].act(model.inertias[i] * data.v[i])
    return h.vector.copy()
