"""dist/target.fmu through fmpy (DESIGN §17): a torque-free tumble against an independent
integration (SciPy's DOP853 on Euler's equations), momentum and energy conserved over 100 s,
the attached target following the held handle, bad parameters and inputs, FMU state, two
instances and reset."""

import fmikit
import numpy as np
import pytest
from fmikit import ERROR, LoggedSlave, validation_problems
from scipy.integrate import solve_ivp
from scipy.spatial.transform import Rotation

# The scenario's kind of target: the chapter's mass, an inertia with no symmetry (so that the
# tumble is not a steady precession), drifting at cm/s and tumbling at a few deg/s.
INERTIA = [11.25, 12.5, 14.0, 0.3, -0.2, 0.1]
TUMBLE = {"mass": 87.5, "inertia": INERTIA, "com": [0.02, -0.01, 0.03],
          "v0": [0.02, -0.01, 0.015], "w0": np.radians([3.0, -4.0, 2.0])}
OUT = {"target.r": 3, "target.quat": 4, "target.twist": 6, "handle.r": 3, "handle.quat": 4,
       "handle.twist": 6, "momentum": 6}


def tensor(i):
    return np.array([[i[0], i[3], i[5]], [i[3], i[1], i[4]], [i[5], i[4], i[2]]])


def rot(q):  # (w, x, y, z) -> R
    return Rotation.from_quat([q[1], q[2], q[3], q[0]]).as_matrix()


class Target(LoggedSlave):
    def __init__(self, unzipdir, name="target"):
        super().__init__(unzipdir, name)
        self.t = 0.0
        self.started = False

    def set(self, name, value):
        if isinstance(value, (list, tuple, np.ndarray)):
            self.fmu.setReal([self.vr[f"{name}[{i}]"] for i in range(1, len(value) + 1)],
                             [float(x) for x in value])
        else:
            self.fmu.setReal([self.vr[name]], [float(value)])

    def start(self, params):
        if self.started:
            self.fmu.reset()
        self.started = True
        for name, value in params.items():
            self.set(name, value)
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
        self.t = 0.0
        return self.sample()

    def step(self, h):
        self.fmu.doStep(self.t, h)
        self.t += h
        return self.sample()

    def sample(self):
        out = {}
        for name, n in OUT.items():
            out[name] = np.array(self.fmu.getReal([self.vr[f"{name}[{i}]"]
                                                   for i in range(1, n + 1)]))
        out["kinetic_energy"] = self.fmu.getReal([self.vr["kinetic_energy"]])[0]
        return out


@pytest.fixture(scope="module")
def fmu_path(dist_fmu):
    return dist_fmu("target")


@pytest.fixture(scope="module")
def unzipped(fmu_path):
    return fmikit.unzipped(fmu_path)


@pytest.fixture
def target(unzipped):
    t = Target(unzipped)
    yield t
    t.close()


def test_fmpy_validate_finds_no_problems(fmu_path):
    assert validation_problems(fmu_path) == []


def reference(y0, params, times):
    """The independent integration: CoM at constant velocity, Euler's equations for the body
    rates and the quaternion kinematics, DOP853 at rtol 1e-13."""
    ic = tensor(params["inertia"])
    ic_inv = np.linalg.inv(ic)
    com = np.array(params["com"])
    r0, q0 = y0["target.r"], y0["target.quat"]
    w_world = y0["target.twist"][3:]
    wb0 = rot(q0).T @ w_world

    def f(t, y):
        q, wb = y[:4], y[4:]
        qd = 0.5 * np.concatenate([[-q[1:] @ wb], q[0] * wb + np.cross(q[1:], wb)])
        return np.concatenate([qd, ic_inv @ (-np.cross(wb, ic @ wb))])

    sol = solve_ivp(f, (0, times[-1]), np.concatenate([q0, wb0]), method="DOP853",
                    t_eval=times, rtol=1e-13, atol=1e-15)
    c0 = r0 + rot(q0) @ com
    vc = y0["target.twist"][:3] + np.cross(w_world, c0 - r0)
    return sol, c0, vc


def test_torque_free_tumble_against_dop853_and_conservation(target):
    y0 = target.start(TUMBLE)
    h, steps = 0.1, 1000  # 100 s
    rows = [y0] + [target.step(h) for _ in range(steps)]
    times = np.arange(steps + 1) * h
    sol, c0, vc = reference(y0, TUMBLE, times)
    com = np.array(TUMBLE["com"])
    worst_q = worst_r = 0.0
    for k in range(0, steps + 1, 50):
        q = sol.y[:4, k] / np.linalg.norm(sol.y[:4, k])
        q = q if q[0] >= 0 else -q
        worst_q = max(worst_q, np.abs(rows[k]["target.quat"] - q).max())
        r = c0 + vc * times[k] - rot(q) @ com
        worst_r = max(worst_r, np.abs(rows[k]["target.r"] - r).max())
    # Both integrations err by at most ~1e-13 per step (the FMU's rtol, DOP853's rtol); the
    # attitude error of an asymmetric body grows about linearly over the 1000 steps of the
    # tumble, so the two may part by 1e-10; measured 4e-14 (the steps err far below rtol at
    # 0.009 rad per step).
    assert worst_q < 1e-10, worst_q
    assert worst_r < 1e-10, worst_r
    # Momentum: L and v_c are constant by construction; c x m v_c carries the rounding of the
    # CoM position, one addition of h v_c per step (1000 x 1e-16 x 3 m, times m |v_c| = 2 N s:
    # 6e-13 absolute, 3e-13 of max |h|): bound 1e-12, measured 7e-14.
    h0 = rows[0]["momentum"]
    drift = max(np.abs(r["momentum"] - h0).max() for r in rows) / np.abs(h0).max()
    assert drift < 1e-12, drift
    # Energy 1/2 w.L moves with the attitude error alone (second order on the energy
    # ellipsoid): bound the attitude's 1e-10 times the few-unit condition of I_c; measured 7e-16.
    e0 = rows[0]["kinetic_energy"]
    e_drift = max(abs(r["kinetic_energy"] - e0) for r in rows) / e0
    assert e_drift < 1e-10, e_drift
    # The motion really tumbles: the angular velocity (world) turns, its norm changes.
    w_first, w_last = rows[0]["target.twist"][3:], rows[-1]["target.twist"][3:]
    assert np.linalg.norm(w_first - w_last) > 0.1 * np.linalg.norm(w_first)


def test_the_step_size_does_not_change_the_motion(target, unzipped):
    target.start(TUMBLE)
    coarse = [target.step(0.1) for _ in range(20)][-1]
    fine = Target(unzipped, "fine")
    try:
        fine.start(TUMBLE)
        last = [fine.step(1e-3) for _ in range(2000)][-1]
    finally:
        fine.close()
    # 2 s: both within ~1e-13 per step of the exact motion (2000 steps of 1 ms: 1e-12 at most).
    for name in ("target.quat", "handle.r", "handle.twist"):
        np.testing.assert_allclose(last[name], coarse[name], rtol=0, atol=1e-11, err_msg=name)


def test_handle_frame_of_the_defaults_is_below_the_end_effector_at_q0(target):
    y = target.start({})
    # DESIGN §2: p0 and the ee attitude at q0 (six decimals there); the capture scenario's
    # start (DESIGN §17) 0.2 m below it.
    np.testing.assert_allclose(y["handle.r"], [-0.507806, -0.536343, 0.624681 - 0.2], atol=2e-6)
    np.testing.assert_allclose(y["handle.quat"], [0.192773, -0.116381, -0.232860, 0.946082],
                               atol=2e-6)
    assert not np.any(y["momentum"]) and y["kinetic_energy"] == 0.0


def test_attached_follows_the_held_handle(target):
    target.start(TUMBLE)
    held_q = Rotation.from_rotvec([0.3, -0.2, 0.5]).as_quat()  # x, y, z, w
    held_q = np.array([held_q[3], *held_q[:3]])
    held = {"held.r": [0.1, -0.2, 0.9], "held.quat": held_q,
            "held.twist": [0.01, 0.02, -0.03, 0.04, -0.05, 0.06]}
    for name, value in held.items():
        target.set(name, value)
    free = target.sample()
    assert np.abs(free["handle.r"] - held["held.r"]).max() > 0.1  # not attached: its own pose
    target.set("attached", True)
    y = target.sample()
    np.testing.assert_allclose(y["handle.r"], held["held.r"], rtol=0, atol=1e-15)
    np.testing.assert_allclose(y["handle.quat"], held_q, rtol=0, atol=1e-15)
    np.testing.assert_allclose(y["handle.twist"], held["held.twist"], rtol=0, atol=1e-15)
    # The body frame is the handle's placement composed with hMb: the CoM, 0.5 m along the
    # handle's z axis, moves with v + w x (c - r).
    R = rot(held_q)
    c = np.array(held["held.r"]) + R @ np.array([0, 0, 0.5]) + R @ TUMBLE["com"]
    w = np.array(held["held.twist"][3:])
    vc = np.array(held["held.twist"][:3]) + np.cross(w, c - held["held.r"])
    np.testing.assert_allclose(y["momentum"][:3], 87.5 * vc, rtol=1e-14, atol=1e-15)
    # A step while attached starts from the held motion.
    y = target.step(1e-3)
    np.testing.assert_allclose(y["handle.r"], held["held.r"], rtol=0, atol=1e-15)


@pytest.mark.parametrize("params, name", [
    ({"mass": 0.0}, "'mass'"),
    ({"inertia": [1.0, 1.0, -1.0, 0, 0, 0]}, "'inertia'"),
    ({"inertia": [1.0, 1.0, 3.0, 0, 0, 0]}, "triangle"),
    ({"quat0": [0.0, 0.0, 0.0, 0.0]}, "'quat0'"),
    ({"rtol": 0.0}, "'rtol'"),
    ({"r0": [0.0, float("inf"), 0.0]}, "r0[2]"),
])
def test_bad_parameters_are_errors_naming_them(target, params, name):
    with pytest.raises(Exception):
        target.start(params)
    errors = [m for s, m in target.log if s >= ERROR]
    assert any(name in m for m in errors), target.log


def test_nan_held_pose_is_an_error_naming_the_input(target):
    target.start({})
    target.step(1e-3)
    with pytest.raises(Exception):
        target.set("held.quat", [1.0, float("nan"), 0.0, 0.0])
    errors = [m for s, m in target.log if s >= ERROR]
    assert any("held.quat[2]" in m for m in errors), target.log


def test_fmu_state_two_instances_and_reset(unzipped):
    """A restored FMU state continues bit-identically; two instances with different parameters
    stay independent; fmi2Reset returns to the start values."""
    a, b = Target(unzipped, "a"), Target(unzipped, "b")
    try:
        a.start(TUMBLE)
        for _ in range(30):
            a.step(0.1)
        saved, t_saved = a.fmu.getFMUstate(), a.t
        data = a.fmu.serializeFMUstate(saved)
        first = [a.step(0.1)["target.quat"] for _ in range(5)]
        b.start({**TUMBLE, "w0": [0.0, 0.0, 0.1]})
        b_run = [b.step(0.1)["target.quat"] for _ in range(35)][-5:]
        restored = a.fmu.deSerializeFMUstate(data)
        a.fmu.setFMUstate(restored)
        a.fmu.freeFMUstate(restored)
        a.fmu.freeFMUstate(saved)
        a.t = t_saved
        again = [a.step(0.1)["target.quat"] for _ in range(5)]
        assert all(np.array_equal(x, y) for x, y in zip(first, again))
        assert not np.allclose(first[-1], b_run[-1], atol=1e-3)
        a.start({**TUMBLE, "w0": [0.0, 0.0, 0.1]})  # after fmi2Reset: b's run again
        a_run = [a.step(0.1)["target.quat"] for _ in range(35)][-5:]
        assert all(np.array_equal(x, y) for x, y in zip(a_run, b_run))
    finally:
        a.close()
        b.close()
