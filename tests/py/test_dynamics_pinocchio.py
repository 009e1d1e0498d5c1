"""The dynamics core against Pinocchio 4.1 (the oracle), through the test-only C API.

For 60 random configurations and velocities of the DESIGN §2 model with its target: frame
placements, ee body Jacobian and its time variation, mass matrix, Coriolis matrix, nonlinear
effects, forward dynamics, ee acceleration, momentum and kinetic energy, and the inverted-chain
T, dT, H', C'. Then the single-body quantities M_t, C_t, Y, W. What the target adds to H' and C'
(DESIGN §3's claim) is a check of DESIGN against Pinocchio alone: test_oracle_dynamics.py.

Tolerance: 1e-9 relative to the largest entry of the oracle's quantity (its scale). Both sides
compute in double precision through O(10) products of matrices with entries of O(1..300), so
rounding gives ~1e-14 relative; 1e-9 leaves five decades and still catches any wrong term.
Entry-wise relative errors would be meaningless for entries that cancel to ~1e-16.
"""

from __future__ import annotations

import ctypes

import numpy as np
import pinmodel as pm
import pinocchio as pin
import pytest

NJ = pm.N_JOINTS
NV = 6 + NJ
N_SAMPLES = 60
RTOL = 1e-9


class Core:
    """ctypes wrapper of libffdyn_capi (tests/cpp/dynamics/capi.cpp)."""

    def __init__(self, path):
        self.lib = ctypes.CDLL(str(path))
        self.lib.ffdyn_last_error.restype = ctypes.c_char_p
        self.lib.ffdyn_inertia_parameters.argtypes = [ctypes.c_double] + [ctypes.c_void_p] * 3

    def _call(self, name, *args, outs):
        res = [np.zeros(s) for s in outs]
        ptrs = []
        for a in args:
            if a is None:
                ptrs.append(None)
            else:
                a = np.ascontiguousarray(a, dtype=float)
                ptrs.append(a)
        cargs = [None if a is None else a.ctypes.data_as(ctypes.c_void_p) for a in ptrs]
        cargs += [r.ctypes.data_as(ctypes.c_void_p) for r in res]
        if getattr(self.lib, name)(*cargs) != 0:
            raise ValueError(self.lib.ffdyn_last_error().decode())
        return res[0] if len(res) == 1 else res

    def kinematics(self, pl, x):
        return self._call("ffdyn_kinematics", pl, x, outs=[(NJ + 1, 12), (12,)])

    def crba(self, pl, x):
        return self._call("ffdyn_crba", pl, x, outs=[(NV, NV)])

    def coriolis(self, pl, x, v):
        return self._call("ffdyn_coriolis", pl, x, v, outs=[(NV, NV), (NV,)])

    def jacobian(self, pl, x, v):
        return self._call("ffdyn_jacobian", pl, x, v, outs=[(6, NV), (6, NV), (6,)])

    def ee_acceleration(self, pl, x, v, vdot):
        return self._call("ffdyn_ee_acceleration", pl, x, v, vdot, outs=[(6,)])

    def forward_dynamics(self, pl, x, v, tau):
        return self._call("ffdyn_forward_dynamics", pl, x, v, tau, outs=[(NV,)])

    def base_acceleration(self, pl, x, v, qdd):
        return self._call("ffdyn_base_acceleration", pl, x, v, qdd, outs=[(NV,)])

    def momentum(self, pl, x, v):
        h, ke = self._call("ffdyn_momentum", pl, x, v, outs=[(6,), (1,)])
        return h, ke[0]

    def inverted_chain(self, pl, x, v):
        return self._call("ffdyn_inverted_chain", pl, x, v, outs=[(NV, NV)] * 4)

    def spatial_inertia(self, pi, v):
        return self._call("ffdyn_spatial_inertia", pi, v, outs=[(6, 6), (6, 6)])

    def regressors(self, nu, eta, deta, a):
        return self._call("ffdyn_regressors", nu, eta, deta, a, outs=[(6, 10), (6, 10)])

    def inertia_parameters(self, mass, com, inertia6):
        out = np.zeros(10)
        c, i = np.ascontiguousarray(com, float), np.ascontiguousarray(inertia6, float)
        rc = self.lib.ffdyn_inertia_parameters(
            mass, c.ctypes.data_as(ctypes.c_void_p), i.ctypes.data_as(ctypes.c_void_p),
            out.ctypes.data_as(ctypes.c_void_p))
        if rc != 0:
            raise ValueError(self.lib.ffdyn_last_error().decode())
        return out


@pytest.fixture(scope="module")
def core(build_dir):
    path = build_dir / "tests" / "libffdyn_capi.so"
    assert path.is_file(), f"{path} missing: build the target ffdyn_capi (make build)"
    return Core(path)


def relerr(ours, ref):
    ours, ref = np.asarray(ours), np.asarray(ref)
    return np.max(np.abs(ours - ref)) / max(np.max(np.abs(ref)), 1e-300)


def random_state(rng):
    """Base pose anywhere, joint angles over the full circle, velocities of a fast motion."""
    quat = rng.normal(size=4)
    quat /= np.linalg.norm(quat)
    x = np.concatenate([rng.normal(size=3), quat, rng.uniform(-np.pi, np.pi, NJ)])
    v = np.concatenate([0.5 * rng.normal(size=6), rng.normal(size=NJ)])
    return x, v


def pin_q(x):
    return pm.to_pin_q(x[:3], x[3:7], x[7:])


SAMPLES = [random_state(np.random.default_rng(seed)) for seed in range(N_SAMPLES)]
MODEL = pm.build_model(with_target=True)
FID = pm.ee_frame_id(MODEL)
PAYLOAD = pm.TARGET_PI


def worst(pairs):
    """Largest relative error over (ours, ref) pairs, with a message naming the sample."""
    errs = [relerr(a, b) for a, b in pairs]
    k = int(np.argmax(errs))
    return errs[k], f"sample {k}: relative error {errs[k]:.3e}"


def test_frame_placements(core):
    data = MODEL.createData()
    pairs = []
    for x, _ in SAMPLES:
        omi, omee = core.kinematics(PAYLOAD, x)
        pin.framesForwardKinematics(MODEL, data, pin_q(x))
        for k in range(NJ + 1):
            pairs.append((omi[k], np.concatenate([data.oMi[k + 1].rotation.ravel(),
                                                  data.oMi[k + 1].translation])))
        pairs.append((omee, np.concatenate([data.oMf[FID].rotation.ravel(),
                                            data.oMf[FID].translation])))
    err, msg = worst(pairs)
    assert err < RTOL, msg


def test_ee_body_jacobian_and_its_time_variation(core):
    data = MODEL.createData()
    pairs = []
    for x, v in SAMPLES:
        j, dj, nu = core.jacobian(PAYLOAD, x, v)
        q = pin_q(x)
        pin.computeJointJacobiansTimeVariation(MODEL, data, q, v)
        pin.forwardKinematics(MODEL, data, q, v)
        pin.updateFramePlacements(MODEL, data)
        pairs += [(j, pin.getFrameJacobian(MODEL, data, FID, pin.LOCAL)),
                  (dj, pin.getFrameJacobianTimeVariation(MODEL, data, FID, pin.LOCAL)),
                  (nu, pin.getFrameVelocity(MODEL, data, FID, pin.LOCAL).vector)]
    err, msg = worst(pairs)
    assert err < RTOL, msg


def test_mass_matrix(core):
    data = MODEL.createData()
    err, msg = worst([(core.crba(PAYLOAD, x), pm.mass_matrix(MODEL, data, pin_q(x)))
                      for x, _ in SAMPLES])
    assert err < RTOL, msg


def test_coriolis_matrix_is_pinocchios_and_nle(core):
    data = MODEL.createData()
    pairs = []
    for x, v in SAMPLES:
        c, nle = core.coriolis(PAYLOAD, x, v)
        pairs += [(c, pin.computeCoriolisMatrix(MODEL, data, pin_q(x), v).copy()),
                  (nle, pin.nonLinearEffects(MODEL, data, pin_q(x), v).copy())]
    err, msg = worst(pairs)
    assert err < RTOL, msg


def test_forward_dynamics_and_ee_acceleration(core):
    rng = np.random.default_rng(100)
    data = MODEL.createData()
    pairs = []
    for x, v in SAMPLES:
        tau = np.concatenate([10 * rng.normal(size=6), 5 * rng.normal(size=NJ)])
        ddq = core.forward_dynamics(PAYLOAD, x, v, tau)
        ref = pin.aba(MODEL, data, pin_q(x), v, tau).copy()
        pin.forwardKinematics(MODEL, data, pin_q(x), v, ref)
        aee = pin.getFrameAcceleration(MODEL, data, FID, pin.LOCAL).vector
        pairs += [(ddq, ref), (core.ee_acceleration(PAYLOAD, x, v, ref), aee)]
    err, msg = worst(pairs)
    assert err < RTOL, msg


def test_base_acceleration_from_joint_accelerations(core):
    """Remark 1: with qdd imposed, the base rows of M a + nle = (0, tau) give vdot_b."""
    rng = np.random.default_rng(101)
    data = MODEL.createData()
    pairs = []
    for x, v in SAMPLES:
        qdd = rng.normal(size=NJ)
        m = pm.mass_matrix(MODEL, data, pin_q(x))
        nle = pin.nonLinearEffects(MODEL, data, pin_q(x), v)
        vdot_b = -np.linalg.solve(m[:6, :6], m[:6, 6:] @ qdd + nle[:6])
        pairs.append((core.base_acceleration(PAYLOAD, x, v, qdd),
                      np.concatenate([vdot_b, qdd])))
    err, msg = worst(pairs)
    assert err < RTOL, msg


def test_momentum_and_kinetic_energy(core):
    data = MODEL.createData()
    pairs = []
    for x, v in SAMPLES:
        h, ke = core.momentum(PAYLOAD, x, v)
        pairs += [(h, pm.total_momentum(MODEL, data, pin_q(x), v)),
                  ([ke], [pin.computeKineticEnergy(MODEL, data, pin_q(x), v)])]
    err, msg = worst(pairs)
    assert err < RTOL, msg


def test_inverted_chain_T_dT_H_C(core):
    data = MODEL.createData()
    pairs = []
    for x, v in SAMPLES:
        ours = core.inverted_chain(PAYLOAD, x, v)
        ref = pm.inverted_chain(MODEL, data, pin_q(x), v)
        pairs += list(zip(ours, ref))
    err, msg = worst(pairs)
    assert err < RTOL, msg


def test_bad_quaternion_is_an_error_naming_it(core):
    x, _ = SAMPLES[0]
    bad = x.copy()
    bad[3:7] = 0.0
    with pytest.raises(ValueError, match="forwardKinematics: base quaternion norm"):
        core.crba(PAYLOAD, bad)


# ------------------------------------------------------------------ single body: M_t, C_t, Y, W
def random_pi(rng):
    """A physically consistent body: mass, CoM, and a rotated inertia about the CoM."""
    mass = rng.uniform(1.0, 100.0)
    com = rng.normal(size=3)
    rot = pin.Quaternion(*(rng.normal(size=4))).normalized().matrix()
    inertia_c = rot @ np.diag(rng.uniform(0.5, 10.0, 3)) @ rot.T
    return pm.pin_to_pi(pin.Inertia(mass, com, inertia_c).toDynamicParameters())


def cross_motion(v):
    return pin.Motion(v).action        # v x


def cross_force(v):
    return -pin.Motion(v).action.T     # v x*


def inertia_matrix(pi):
    return pin.Inertia.FromDynamicParameters(pm.pi_to_pin(pi)).matrix()


def test_inertia_parameters_spatial_inertia_and_its_coriolis_factor(core):
    rng = np.random.default_rng(200)
    pairs = []
    for _ in range(N_SAMPLES):
        mass, com = rng.uniform(1, 100), rng.normal(size=3)
        a = rng.normal(size=(3, 3))
        inertia_c = a @ a.T + np.eye(3)
        i6 = [inertia_c[0, 0], inertia_c[1, 1], inertia_c[2, 2], inertia_c[0, 1],
              inertia_c[1, 2], inertia_c[0, 2]]
        pi = core.inertia_parameters(mass, com, i6)
        pairs.append((pi, pm.pin_to_pi(pin.Inertia(mass, com, inertia_c).toDynamicParameters())))
        v = rng.normal(size=6)
        mt, ct = core.spatial_inertia(pi, v)
        ref = inertia_matrix(pi)
        pairs += [(mt, ref), (ct, cross_force(v) @ ref + ref @ cross_motion(v))]
    err, msg = worst(pairs)
    assert err < RTOL, msg


def test_regressors_Y_and_W(core):
    """Y pi = M_t deta + C_t eta (numpy); W = Pinocchio's bodyRegressor up to column order."""
    rng = np.random.default_rng(201)
    pairs = []
    for _ in range(N_SAMPLES):
        nu, eta, deta, a = (rng.normal(size=6) for _ in range(4))
        pi = random_pi(rng)
        y, w = core.regressors(nu, eta, deta, a)
        mt = inertia_matrix(pi)
        ct = cross_force(nu) @ mt + mt @ cross_motion(nu)
        body = pin.bodyRegressor(pin.Motion(nu), pin.Motion(a))
        pairs += [(y @ pi, mt @ deta + ct @ eta), (w[:, pm.PIN_FROM_PI], body),
                  (w @ pi, mt @ a + cross_force(nu) @ mt @ nu)]
    err, msg = worst(pairs)
    assert err < RTOL, msg
