"""The DESIGN §2 robot (and its grasped target) built in Pinocchio: the test oracle.

Reused by the dynamics, plant and controller tests. Conventions (those of the C++ core):
- our configuration is (p_b, quat_b (w, x, y, z), q); Pinocchio's free-flyer q is
  (p_b, quat (x, y, z, w), q), see :func:`to_pin_q`;
- our inertia parameters pi are (m, h_x, h_y, h_z, I_xx, I_yy, I_zz, I_xy, I_yz, I_xz) about the
  body origin; Pinocchio's dynamic parameters are (m, h_x, h_y, h_z, I_xx, I_xy, I_yy, I_xz,
  I_yz, I_zz), see :func:`pi_to_pin` and :func:`pin_to_pi`;
- the model has zero gravity; ``crba`` fills only the upper triangle (use :func:`mass_matrix`).

Random kinematic trees are built twice, for the core (the spec of capi.cpp) and in
Pinocchio: :func:`random_tree`, :class:`Tree`, :class:`TreeCore`. A tree is a list of parents
(parent[i] of joint i + 1, 0 = the base), numbered depth first as Pinocchio numbers the joints
it is given parents first; every joint is revolute about its z axis. Placements and bodies are
random: rotations from random unit quaternions, offsets of some tenths of a metre, physical
inertias (second moments of random mass distributions).
"""

from __future__ import annotations

import ctypes
from dataclasses import dataclass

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

def random_rotation(rng) -> np.ndarray:
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    return pin.Quaternion(q[0], q[1], q[2], q[3]).toRotationMatrix()


def random_placement(rng, scale=0.3) -> pin.SE3:
    return pin.SE3(random_rotation(rng), scale * rng.normal(size=3))


def random_inertia(rng, mass_range=(0.5, 5.0)) -> pin.Inertia:
    """A rigid body: mass, CoM, and inertia about the CoM tr(S) 1 - S of a random second-moment
    matrix S (positive definite), which satisfies the triangle inequality by construction."""
    m = rng.uniform(*mass_range)
    a = rng.normal(size=(3, 3)) * 0.2
    s = m * (a @ a.T + 0.01 * np.eye(3))
    return pin.Inertia(m, 0.1 * rng.normal(size=3), np.trace(s) * np.eye(3) - s)


@dataclass
class Tree:
    parent: list[int]
    ee_joint: int
    base: pin.Inertia
    placements: list[pin.SE3]
    links: list[pin.Inertia]
    ee: pin.SE3
    payload: pin.Inertia | None

    @property
    def nj(self) -> int:
        return len(self.parent)

    def spec(self) -> np.ndarray:
        """basePi, per joint (R row-major, p, linkPi), ee (R, p), payloadPi (capi.cpp's order)."""
        def pi(inertia):
            return pin_to_pi(inertia.toDynamicParameters())

        def se3(m):
            return np.concatenate([m.rotation.ravel(), m.translation])

        parts = [pi(self.base)]
        for m, link in zip(self.placements, self.links):
            parts += [se3(m), pi(link)]
        parts += [se3(self.ee), np.zeros(10) if self.payload is None else pi(self.payload)]
        return np.concatenate(parts)

    def pinocchio(self) -> pin.Model:
        """The same tree in Pinocchio: free-flyer root, JointModelRZ joints, frame "ee", the
        payload appended to the ee joint at the ee frame, zero gravity."""
        model = pin.Model()
        ids = [model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "base")]
        model.appendBodyToJoint(ids[0], self.base, pin.SE3.Identity())
        for i, (p, m, link) in enumerate(zip(self.parent, self.placements, self.links)):
            ids.append(model.addJoint(ids[p], pin.JointModelRZ(), m, f"joint{i + 1}"))
            model.appendBodyToJoint(ids[-1], link, pin.SE3.Identity())
        model.addFrame(pin.Frame("ee", ids[self.ee_joint], self.ee, pin.FrameType.OP_FRAME))
        if self.payload is not None:
            model.appendBodyToJoint(ids[self.ee_joint], self.payload, self.ee)
        model.gravity = pin.Motion.Zero()
        return model


def random_tree(rng, parent, ee_joint, payload=True) -> Tree:
    n = len(parent)
    return Tree(list(parent), ee_joint, random_inertia(rng, (50.0, 200.0)),
                [random_placement(rng) for _ in range(n)],
                [random_inertia(rng) for _ in range(n)], random_placement(rng, 0.2),
                random_inertia(rng, (10.0, 100.0)) if payload else None)


#: Two arms of 7 and 5 joints on the base and a 2-joint branch off the middle (joint 4) of the
#: first, numbered depth first: arm A 1-4, the branch 5-6, the rest of arm A 7-9, arm B 10-14.
TWO_ARMS = [0, 1, 2, 3, 4, 5, 4, 7, 8, 0, 10, 11, 12, 13]
#: 24 joints: four arms of six.
FOUR_ARMS = [0 if i % 6 == 0 else i for i in range(24)]


def sizes(nj: int) -> dict[str, tuple[int, ...]]:
    """The outputs of ffdyn_tree_eval, in order, with their shapes."""
    nv = 6 + nj
    return {"oMi": (nj + 1, 12), "oMee": (12,), "M": (nv, nv), "C": (nv, nv), "nle": (nv,),
            "rnea": (nv,), "J": (6, nv), "dJ": (6, nv), "nu": (6,), "aee": (6,), "ddq": (nv,),
            "ddq_b": (nv,), "h": (6,), "ke": (1,), "T": (nv, nv), "dT": (nv, nv),
            "Hp": (nv, nv), "Cp": (nv, nv), "Hp_top": (6, nv), "Cp_top": (6, nv), "vb": (6,)}


class TreeCore:
    """ctypes wrapper of the tree functions of libffdyn_capi (tests/cpp/dynamics/capi.cpp)."""

    def __init__(self, path):
        self.lib = ctypes.CDLL(str(path))
        self.lib.ffdyn_last_error.restype = ctypes.c_char_p
        ptr = ctypes.c_void_p
        self.lib.ffdyn_tree_build.argtypes = [ctypes.c_int, ptr, ctypes.c_int, ptr]
        self.lib.ffdyn_tree_params.argtypes = [ctypes.c_int, ptr, ctypes.c_int]
        self.lib.ffdyn_tree_eval.argtypes = [ctypes.c_int, ptr, ctypes.c_int] + [ptr] * 6

    def _check(self, rc):
        if rc != 0:
            raise ValueError(self.lib.ffdyn_last_error().decode())

    @staticmethod
    def _ints(values):
        return np.ascontiguousarray(values, dtype=np.int32)

    def build(self, parent, ee_joint, spec):
        par, spec = self._ints(parent), np.ascontiguousarray(spec, dtype=float)
        self._check(self.lib.ffdyn_tree_build(len(parent), par.ctypes.data, ee_joint,
                                              spec.ctypes.data))

    def params(self, nj, parent, ee_joint):
        par = self._ints(list(parent) + [0] * max(0, 24 - len(parent)))
        self._check(self.lib.ffdyn_tree_params(nj, par.ctypes.data, ee_joint))

    def eval(self, tree: Tree, x, v, vdot, tau) -> dict[str, np.ndarray]:
        shapes = sizes(tree.nj)
        out = np.zeros(sum(int(np.prod(s)) for s in shapes.values()))
        args = [np.ascontiguousarray(a, dtype=float) for a in (tree.spec(), x, v, vdot, tau)]
        par = self._ints(tree.parent)
        self._check(self.lib.ffdyn_tree_eval(tree.nj, par.ctypes.data, tree.ee_joint,
                                             *[a.ctypes.data for a in args], out.ctypes.data))
        res, k = {}, 0
        for name, shape in shapes.items():
            n = int(np.prod(shape))
            res[name] = out[k:k + n].reshape(shape)
            k += n
        return res
