"""dist/trajectory.fmu through fmpy: validation, Table 4 start values, analytic derivatives
against finite differences of its own positions for every shape, rest at both ends, bad input."""


import fmikit
import numpy as np
import pytest
from fmikit import LoggedSlave, validation_problems
from fmpy import read_model_description

P0 = np.array([-0.507806, -0.536343, 0.624681])
QUAT0 = np.array([0.192773, -0.116381, -0.232860, 0.946082])
U_GIVEN = np.array([-0.457873, -0.507206, 0.730133])
U = U_GIVEN / np.linalg.norm(U_GIVEN)  # the FMU normalizes u (six decimals: off by ~1e-7)
OUTPUTS = ([f"ref.r[{i}]" for i in range(1, 4)] + [f"ref.quat[{i}]" for i in range(1, 5)]
           + [f"ref.twist[{i}]" for i in range(1, 7)] + [f"ref.acc[{i}]" for i in range(1, 7)])
# A goal 0.15 m away, turned 30 deg about a skew axis; a circle of 5 cm in a tilted plane.
AXIS = np.array([1.0, 2.0, -0.5]) / np.linalg.norm([1.0, 2.0, -0.5])
MINJERK = {"shape": 2, "duration": 8.0, "goal.r": P0 + [0.1, -0.05, 0.1],
           "goal.quat": None}  # goal.quat filled below from AXIS
CIRCLE = {"shape": 3, "circle.radius": 0.05, "circle.normal": [0.0, 0.6, 0.8],
          "circle.dir": [1.0, 0.0, 0.0], "circle.turns": 2.0, "circle.duration": 12.0}


def qmul(a, b):
    w1, v1, w2, v2 = a[0], a[1:], b[0], b[1:]
    return np.concatenate([[w1 * w2 - v1 @ v2], w1 * v2 + w2 * v1 + np.cross(v1, v2)])


def qconj(q):
    return np.concatenate([[q[0]], -q[1:]])


half = np.radians(30.0) / 2
MINJERK["goal.quat"] = qmul(QUAT0 / np.linalg.norm(QUAT0),
                            np.concatenate([[np.cos(half)], np.sin(half) * AXIS]))


@pytest.fixture(scope="module")
def fmu_path(dist_fmu):
    return dist_fmu("trajectory")


@pytest.fixture(scope="module")
def unzipped(fmu_path):
    return fmikit.unzipped(fmu_path)


class Trajectory(LoggedSlave):
    """One FMU instance; `start(params, t0)` (re)initializes it at t0, `step(h)` advances it."""

    def __init__(self, unzipdir):
        super().__init__(unzipdir, "traj")
        self.out = [self.vr[n] for n in OUTPUTS]
        self.t = None
        self.started = False

    def set(self, name, value):
        if isinstance(value, (list, tuple, np.ndarray)):
            for i, x in enumerate(value, 1):
                self.fmu.setReal([self.vr[f"{name}[{i}]"]], [float(x)])
        elif self.types[name] in ("Integer", "Enumeration"):
            self.fmu.setInteger([self.vr[name]], [int(value)])
        else:
            self.fmu.setReal([self.vr[name]], [float(value)])

    def start(self, params, t0=0.0):
        if self.started:
            self.fmu.reset()
        self.started = True
        for name, value in params.items():
            self.set(name, value)
        self.fmu.setupExperiment(startTime=t0)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
        self.t = t0
        return self.sample()

    def step(self, h):
        self.fmu.doStep(self.t, h)
        self.t += h
        return self.sample()

    def sample(self):
        y = np.array(self.fmu.getReal(self.out))
        return {"r": y[0:3], "quat": y[3:7], "v": y[7:10], "w": y[10:13], "a": y[13:16],
                "dw": y[16:19]}

@pytest.fixture
def traj(unzipped):
    t = Trajectory(unzipped)
    yield t
    t.close()


def test_fmpy_validate_finds_no_problems(fmu_path):
    assert validation_problems(fmu_path) == []


def test_ports_are_the_contract(unzipped):
    md = read_model_description(unzipped)
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    assert outputs == OUTPUTS + ["grasp"]  # grasp: the approach's (DESIGN §17)
    inputs = [v.name for v in md.modelVariables if v.causality == "input"]
    assert inputs == ([f"handle.r[{i}]" for i in range(1, 4)]
                      + [f"handle.quat[{i}]" for i in range(1, 5)]
                      + [f"handle.twist[{i}]" for i in range(1, 7)] + ["captured"]
                      + [f"ee.r[{i}]" for i in range(1, 4)] + [f"ee.quat[{i}]" for i in range(1, 5)]
                      + [f"ee.twist[{i}]" for i in range(1, 7)])  # the detumble's
    units = {v.name: v.unit for v in md.modelVariables}
    assert [units[f"ref.twist[{i}]"] for i in (1, 4)] == ["m/s", "rad/s"]
    assert [units[f"ref.acc[{i}]"] for i in (1, 4)] == ["m/s2", "rad/s2"]


def test_table4_starts_at_p0_quat0_at_rest(traj):
    y = traj.start({})
    # p0 is returned as given (p0 + u A (1 - cos 0)/2 = p0 exactly); quat0 normalized: its six
    # decimals leave it off unit length by ~5e-7.
    np.testing.assert_array_equal(y["r"], P0)
    np.testing.assert_allclose(y["quat"], QUAT0 / np.linalg.norm(QUAT0), rtol=0, atol=1e-15)
    np.testing.assert_allclose(y["quat"], QUAT0, rtol=0, atol=1e-6)
    for k in ("v", "w", "a", "dw"):
        np.testing.assert_array_equal(y[k], 0.0)
    assert not [m for s, m in traj.log if s >= 1], traj.log


def test_table4_values_by_hand(traj):
    # t = T/2: tau = 1/2, sigma = 1/2, th = 2 pi n / 2 = 4 pi, so p = p0 (back home), and the
    # speed is zero (sin 4 pi = 0) while the acceleration is u A/2 th'^2 with th' = 2 pi n 1.875/T.
    traj.start({}, t0=10.0)
    y = traj.sample()
    np.testing.assert_allclose(y["r"], P0, atol=1e-12)
    np.testing.assert_allclose(y["v"], 0.0, atol=1e-12)
    dth = 2 * np.pi * 4 * 1.875 / 20.0
    np.testing.assert_allclose(y["a"], U * 0.15 * dth ** 2, rtol=1e-12, atol=1e-15)
    # t = 2.5 s: evaluated from the formula of DESIGN §7.
    traj.start({}, t0=2.5)
    tau = 2.5 / 20
    th = 2 * np.pi * 4 * (10 * tau ** 3 - 15 * tau ** 4 + 6 * tau ** 5)
    np.testing.assert_allclose(traj.sample()["r"], P0 + U * 0.3 * (1 - np.cos(th)) / 2,
                               rtol=0, atol=1e-14)


def fd_check(traj, params, times):
    """Central differences of the FMU's own positions (and quaternions) at each time.

    delta = 2^-12 s (~2.4e-4) and every time a multiple of it, so t - delta, t, t + delta are
    exact doubles and time rounding adds nothing. Truncation: delta^2/6 |p'''| ~ 6e-8/6 * 2.4
    ~ 2.4e-8 for velocities (Table 4 bound |p'''| <= A/2 (th'^3 + 3 th' th'' + th''') with
    th' <= 2 pi n 1.875/T = 2.36 rad/s; the other shapes here are slower), delta^2/12 |p''''|
    ~ 6e-8/12 * 7 ~ 3.5e-8 for accelerations. Rounding: a position carries ~4e-16 (the phase, up
    to 8 pi, is rounded at 1e-16 relative), so the second difference adds 4 * 4e-16 / delta^2
    ~ 3e-8. Together <~ 1e-7 (a C++ sweep over 300 times measured 6.5e-8), so 1e-6 has a 10x
    margin and still catches any wrong factor in an analytic derivative."""
    d = 2.0 ** -12
    times = np.round(np.asarray(times) / d) * d
    for t in times:
        ym = traj.start(params, t0=t - d)
        y0 = traj.step(d)
        yp = traj.step(d)
        np.testing.assert_allclose(y0["v"], (yp["r"] - ym["r"]) / (2 * d), rtol=0, atol=1e-6)
        np.testing.assert_allclose(y0["a"], (yp["r"] - 2 * y0["r"] + ym["r"]) / d ** 2,
                                   rtol=0, atol=1e-6)
        # omega = 2 vec(qdot q*), omegadot = 2 vec(qddot q*) (the q' q'* term is a scalar).
        q, dq = y0["quat"], (yp["quat"] - ym["quat"]) / (2 * d)
        ddq = (yp["quat"] - 2 * y0["quat"] + ym["quat"]) / d ** 2
        np.testing.assert_allclose(y0["w"], 2 * qmul(dq, qconj(q))[1:], rtol=0, atol=1e-6)
        np.testing.assert_allclose(y0["dw"], 2 * qmul(ddq, qconj(q))[1:], rtol=0, atol=1e-6)
        np.testing.assert_allclose(np.linalg.norm(y0["quat"]), 1.0, atol=1e-15)
    return y0


@pytest.mark.parametrize("params,duration", [({}, 20.0), (MINJERK, 8.0), (CIRCLE, 12.0)],
                         ids=["table4", "minjerk", "circle"])
def test_derivatives_match_finite_differences(traj, params, duration):
    times = duration * np.array([0.03, 0.17, 0.31, 0.5, 0.62, 0.77, 0.9, 0.99])
    fd_check(traj, params, times)
    # Somewhere in the move the derivatives are far from zero, so the check had teeth.
    y = traj.start(params, t0=0.31 * duration)
    assert np.linalg.norm(y["v"]) + np.linalg.norm(y["w"]) > 1e-2


@pytest.mark.parametrize("params,duration", [({}, 20.0), (MINJERK, 8.0), (CIRCLE, 12.0)],
                         ids=["table4", "minjerk", "circle"])
def test_at_rest_at_both_ends(traj, params, duration):
    for t0 in (0.0, duration, duration + 3.0):
        y = traj.start(params, t0=t0)
        for k in ("v", "w", "a", "dw"):
            np.testing.assert_allclose(y[k], 0.0, atol=1e-14, err_msg=f"{k} at t = {t0}")
    end = traj.start(params, t0=duration)
    if params is MINJERK:
        np.testing.assert_allclose(end["r"], MINJERK["goal.r"], atol=1e-14)
        # q and -q are the same attitude.
        g = MINJERK["goal.quat"] / np.linalg.norm(MINJERK["goal.quat"])
        assert min(np.abs(end["quat"] - g).max(), np.abs(end["quat"] + g).max()) < 1e-14
    else:  # whole cycles and whole turns come back to the start
        np.testing.assert_allclose(end["r"], P0, atol=1e-14)


def test_minjerk_rotates_about_one_axis_by_the_geodesic_angle(traj):
    y = traj.start(MINJERK, t0=4.0)  # half-way: sigma = 1/2, so 15 deg of the 30
    q0 = QUAT0 / np.linalg.norm(QUAT0)
    rel = qmul(qconj(q0), y["quat"])
    np.testing.assert_allclose(2 * np.arccos(rel[0]), np.radians(15.0), atol=1e-12)
    np.testing.assert_allclose(rel[1:] / np.linalg.norm(rel[1:]), AXIS, atol=1e-12)


def test_circle_stays_on_its_circle(traj):
    n = np.array(CIRCLE["circle.normal"])
    e1 = np.array(CIRCLE["circle.dir"])
    centre = P0 + 0.05 * e1  # dir is already orthogonal to the normal here
    for t0 in np.linspace(0.0, 12.0, 13):
        y = traj.start(CIRCLE, t0=t0)
        np.testing.assert_allclose(np.linalg.norm(y["r"] - centre), 0.05, atol=1e-14)
        np.testing.assert_allclose((y["r"] - centre) @ n, 0.0, atol=1e-14)


def test_t_start_delays_the_motion(traj):
    before = traj.start({"t_start": 5.0}, t0=4.0)
    np.testing.assert_array_equal(before["r"], P0)
    late = traj.start({"t_start": 5.0}, t0=7.5)["r"]
    np.testing.assert_array_equal(late, traj.start({}, t0=2.5)["r"])


@pytest.mark.parametrize("params,name", [
    ({"T": 0.0}, "'T'"), ({"T": -1.0}, "'T'"), ({"quat0": [0, 0, 0, 0]}, "'quat0'"),
    ({"u": [0, 0, 0]}, "'u'"), ({"p0[2]": float("nan")}, "'p0[2]'"),
    ({"shape": 2, "duration": 0.0}, "'duration'"),
    ({"shape": 2, "goal.quat": [0, 0, 0, 0]}, "'goal.quat'"),
    ({"shape": 3, "circle.radius": 0.0}, "'circle.radius'"),
    ({"shape": 3, "circle.dir": [0.0, 0.6, 0.8], "circle.normal": [0.0, 0.6, 0.8]},
     "'circle.dir'"),
])
def test_bad_parameters_are_errors_naming_them(traj, params, name):
    with pytest.raises(Exception):
        traj.start(params)
    errors = [m for s, m in traj.log if s >= 3]
    assert any(name in m for m in errors), traj.log


def test_non_unit_quaternion_is_normalized_with_a_warning(traj):
    y = traj.start({"quat0": 2 * QUAT0})
    np.testing.assert_allclose(y["quat"], QUAT0 / np.linalg.norm(QUAT0), atol=1e-15)
    assert any(s == 1 and "'quat0'" in m for s, m in traj.log), traj.log


def test_fmu_state_two_instances_and_reset(unzipped):
    """Standards: a restored FMU state continues bit-identically; two instances with different
    parameters stay independent; fmi2Reset returns to the start values."""
    a, b = Trajectory(unzipped), Trajectory(unzipped)
    try:
        a.start({"A": 0.1})
        for _ in range(50):
            a.step(0.1)
        saved, t_saved = a.fmu.getFMUstate(), a.t
        first = [a.step(0.1)["r"] for _ in range(5)]
        b.start({})  # the default A = 0.3, stepped while a is alive
        b_run = [b.step(0.1)["r"] for _ in range(55)][-5:]
        a.fmu.setFMUstate(saved)
        a.fmu.freeFMUstate(saved)
        a.t = t_saved
        again = [a.step(0.1)["r"] for _ in range(5)]
        assert all(np.array_equal(x, y) for x, y in zip(first, again))
        # The two amplitudes give different points on the same line through P0.
        assert not np.allclose(first[-1], b_run[-1], atol=1e-3)
        a.start({})  # fmi2Reset first: A is back at its start value, a repeats b's run
        a_run = [a.step(0.1)["r"] for _ in range(55)][-5:]
        assert all(np.array_equal(x, y) for x, y in zip(a_run, b_run))
    finally:
        a.close()
        b.close()
