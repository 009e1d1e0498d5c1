"""Helpers of the plant tests (tests/py/test_plant_*.py): opening dist/plant.fmu, input
profiles, and the Pinocchio oracles that integrate the same piecewise-constant inputs.

The FMU holds each input constant over a communication step (zero-order hold), so the oracles
integrate exactly that: one integration per step (or per input segment) with the input constant.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping

import numpy as np
import pinmodel as pm
import pinocchio as pin
from fmikit import Instance, ParamValue
from scipy.integrate import solve_ivp

#: The plant's state as outputs, in the order of :func:`oracle_state`.
STATE_OUTPUTS = ["base.r", "base.quat", "base.twist", "q", "qd"]
#: Every Real output of DESIGN §5.
ALL_OUTPUTS = ["q", "qd", "ee.r", "ee.quat", "ee.twist", "ee.acc", "base.r", "base.quat",
               "base.twist", "ft.wrench", "momentum", "kinetic_energy"]


def open_plant(
    fmu, params: Mapping[str, ParamValue] | None = None, name: str = "plant"
) -> Instance:
    """An instance of the plant, initialized (after exitInitializationMode) with params."""
    inst = Instance(fmu, name, params)
    inst.fmu.exitInitializationMode()
    return inst


def smooth_rates(t: float, amplitude: float = 0.1) -> tuple[np.ndarray, np.ndarray]:
    """Joint rates qd_i = a sin(w_i t) with w_i = 0.5 + 0.1 i: (qd, qdd) at t.

    The angles stay within 2 a / w_i <= 0.4 rad of q0 (no singularity on the way), and the
    momentum starts at zero.
    """
    w = 0.5 + 0.1 * np.arange(pm.N_JOINTS)
    return amplitude * np.sin(w * t), amplitude * w * np.cos(w * t)


def quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product of (w, x, y, z) quaternions."""
    aw, av, bw, bv = a[0], a[1:], b[0], b[1:]
    return np.concatenate([[aw * bw - av @ bv], aw * bv + bw * av + np.cross(av, bv)])


def rotation_angle(qa: np.ndarray, qb: np.ndarray) -> float:
    """Angle (rad) of the rotation between two attitude quaternions (w, x, y, z)."""
    d = quat_mul(np.concatenate([[qa[0]], -qa[1:]]), qb)
    return float(2.0 * np.arctan2(np.linalg.norm(d[1:]), abs(d[0])))


class Oracle:
    """The DESIGN §2 model (or any arm of n revolute joints on a free flyer) in Pinocchio on
    the state y = (p_b, quat_b (w,x,y,z), q, v_b, qd): 13 + 2 n numbers, v = y[7 + n:].

    The right-hand sides are written for speed (they run ~1e5 times per test): few numpy calls,
    Pinocchio for everything dynamic.
    """

    def __init__(self, model: pin.Model | None = None):
        self.model = model or pm.build_model()
        self.data = self.model.createData()
        self.fid = pm.ee_frame_id(self.model)
        self._a = np.zeros(self.model.nv)
        self.n = self.model.nv - 6
        assert self.model.nq == 7 + self.n, "revolute joints only (one angle each)"

    def pin_q(self, y: np.ndarray) -> np.ndarray:
        """Pinocchio configuration (p, quat x, y, z, w normalized, q) of y."""
        qp = np.empty(7 + self.n)
        qp[0:3] = y[0:3]
        n = math.sqrt(y[3] * y[3] + y[4] * y[4] + y[5] * y[5] + y[6] * y[6])
        qp[3], qp[4], qp[5], qp[6] = y[4] / n, y[5] / n, y[6] / n, y[3] / n
        qp[7:] = y[7:7 + self.n]
        return qp

    def derivative(self, y: np.ndarray, qp: np.ndarray, vdot: np.ndarray) -> np.ndarray:
        """dy/dt: p' = R v_lin, quat' = 1/2 quat (x) (0, w), q' = qd, (v_b, qd)' = vdot."""
        j = 7 + self.n  # where v starts
        v = y[j:]
        rot = pin.Quaternion(qp[6], qp[3], qp[4], qp[5]).toRotationMatrix()
        w0, w1, w2 = v[3], v[4], v[5]
        qw, qx, qy, qz = y[3], y[4], y[5], y[6]
        out = np.empty(len(y))
        out[0:3] = rot @ v[0:3]
        out[3] = -0.5 * (qx * w0 + qy * w1 + qz * w2)
        out[4] = 0.5 * (qw * w0 + qy * w2 - qz * w1)
        out[5] = 0.5 * (qw * w1 + qz * w0 - qx * w2)
        out[6] = 0.5 * (qw * w2 + qx * w1 - qy * w0)
        out[7:j] = v[6:]
        out[j:] = vdot
        return out

    def base_acceleration(self, qp: np.ndarray, v: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        """DESIGN §4 mode 1: vdot_b = -H_bb^-1 (H_bm qdd + c_b).

        RNEA with zero base acceleration gives H_bm qdd + c_b in its base rows; H_bb is the
        composite inertia of the whole tree at the base (crba's Ycrb[1], a full 6x6).
        """
        self._a[6:] = qdd
        self._a[:6] = 0.0
        rhs = pin.rnea(self.model, self.data, qp, v, self._a)[:6]
        pin.crba(self.model, self.data, qp)
        return -np.linalg.solve(self.data.Ycrb[1].matrix(), rhs)

    def rhs_acceleration(self, y: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        qp = self.pin_q(y)
        vdot = np.concatenate([self.base_acceleration(qp, y[7 + self.n:], qdd), qdd])
        return self.derivative(y, qp, vdot)

    def rhs_torque(self, y: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """Forward dynamics (ABA) with tau = (base wrench in base frame, joint torques)."""
        qp = self.pin_q(y)
        return self.derivative(y, qp,
                               pin.aba(self.model, self.data, qp, y[7 + self.n:], tau).copy())

    def ee_motion(self, y: np.ndarray, vdot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """End-effector body twist nu and a_e (LOCAL frame velocity and acceleration)."""
        pin.forwardKinematics(self.model, self.data, self.pin_q(y), y[7 + self.n:], vdot)
        nu = pin.getFrameVelocity(self.model, self.data, self.fid, pin.LOCAL).vector.copy()
        acc = pin.getFrameAcceleration(self.model, self.data, self.fid, pin.LOCAL).vector.copy()
        return nu, acc

    def momentum(self, y: np.ndarray) -> np.ndarray:
        return pm.total_momentum(self.model, self.data, self.pin_q(y), y[7 + self.n:].copy())


def initial_state(q0: np.ndarray | None = None, qd0: np.ndarray | None = None,
                  twist0: np.ndarray | None = None) -> np.ndarray:
    """Oracle state at the base-frame origin with identity attitude."""
    q0 = pm.default_q0() if q0 is None else q0
    qd0 = np.zeros(7) if qd0 is None else qd0
    twist0 = np.zeros(6) if twist0 is None else twist0
    return np.concatenate([np.zeros(3), [1.0, 0, 0, 0], q0, twist0, qd0])


def rk4_zoh(f: Callable[[np.ndarray, np.ndarray], np.ndarray], y0: np.ndarray,
            inputs: np.ndarray, h: float, substeps: int = 1) -> np.ndarray:
    """Classical RK4 over N steps of length h, input k held over step k; returns (N+1, n).

    Each step starts where the input jumps, so RK4 only ever sees a smooth right-hand side.
    """
    ys = np.empty((len(inputs) + 1, len(y0)))
    ys[0] = y = np.array(y0, dtype=float)
    dt = h / substeps
    for k, u in enumerate(inputs):
        for _ in range(substeps):
            k1 = f(y, u)
            k2 = f(y + 0.5 * dt * k1, u)
            k3 = f(y + 0.5 * dt * k2, u)
            k4 = f(y + dt * k3, u)
            y = y + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        ys[k + 1] = y
    return ys


def ivp_zoh(f: Callable[[np.ndarray, np.ndarray], np.ndarray], y0: np.ndarray,
            inputs: np.ndarray, h: float, rtol: float = 1e-12, atol: float = 1e-13) -> np.ndarray:
    """scipy DOP853 over each segment of length h with input k held; returns (N+1, n)."""
    ys = np.empty((len(inputs) + 1, len(y0)))
    ys[0] = y = np.array(y0, dtype=float)
    for k, u in enumerate(inputs):
        sol = solve_ivp(lambda _t, x, u=u: f(x, u), (k * h, (k + 1) * h), y, method="DOP853",
                        rtol=rtol, atol=atol)
        assert sol.success, sol.message
        ys[k + 1] = y = sol.y[:, -1]
    return ys
