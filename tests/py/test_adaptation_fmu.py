"""dist/adaptation.fmu through fmpy: validation, no feedthrough, one step of each law against an
independent numpy/scipy/Pinocchio solution, law 0 bit-exact, projection, bad input. The
reference's own checks (its M_t and W are Pinocchio's, its two routes to the composite step
agree) are oracle checks: test_oracle_references.py."""

import pathlib
import xml.etree.ElementTree as ET

import fmikit
import numpy as np
import pinocchio as pin
import pytest
import scipy.integrate
import scipy.linalg
from fmikit import LoggedSlave, validation_problems
from fmpy import read_model_description

GAMMA_INV = np.array([5e3, 10, 10, 10, 5e2, 5e2, 5e2, 5e-4, 5e-4, 5e-4])
INPUTS = ("ee.twist", "ee.acc", "eta", "deta", "s", "ft.wrench")
AHAT = [f"ahat[{i}]" for i in range(1, 11)]
# Our pi order (m, h, Ixx, Iyy, Izz, Ixy, Iyz, Ixz) from Pinocchio's (m, h, Ixx, Ixy, Iyy, Ixz,
# Iyz, Izz): column k of ours is column PIN[k] of Pinocchio's.
PIN = [0, 1, 2, 3, 4, 6, 9, 5, 8, 7]
PI_TRUE = np.array([87.5, 0, 0, 43.75, 33.125, 34.375, 12.5, 0, 0, 0])


@pytest.fixture(scope="module")
def fmu_path(dist_fmu):
    return dist_fmu("adaptation")


@pytest.fixture(scope="module")
def unzipped(fmu_path):
    return fmikit.unzipped(fmu_path)


class Adaptation(LoggedSlave):
    """One FMU instance with its log; `start(params, inputs)` initializes, `step(h)` advances."""

    def __init__(self, unzipdir):
        super().__init__(unzipdir, "adapt")
        self.t = 0.0

    def set(self, name, value):
        if name in ("law",):
            self.fmu.setInteger([self.vr[name]], [int(value)])
        elif name == "projection":
            self.fmu.setBoolean([self.vr[name]], [bool(value)])
        elif np.ndim(value) == 0:
            self.fmu.setReal([self.vr[name]], [float(value)])
        else:
            self.fmu.setReal([self.vr[f"{name}[{i}]"] for i in range(1, len(value) + 1)],
                             [float(x) for x in value])

    def start(self, params, inputs=None):
        for name, value in params.items():
            self.set(name, value)
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        for name, value in (inputs or {}).items():
            self.set(name, value)
        self.fmu.exitInitializationMode()
        return self.ahat()

    def step(self, h):
        self.fmu.doStep(self.t, h)
        self.t += h
        return self.ahat()

    def ahat(self):
        return np.array(self.fmu.getReal([self.vr[n] for n in AHAT]))

@pytest.fixture
def adapt(unzipped):
    a = Adaptation(unzipped)
    yield a
    a.close()


def random_inputs(seed):
    """Signals of the size the Table 4 run sees (0.1 m/s, 0.05 rad/s, 0.5 m/s2, tens of N)."""
    rng = np.random.default_rng(seed)
    scale = np.array([0.1, 0.1, 0.1, 0.05, 0.05, 0.05])
    nu, eta = scale * rng.standard_normal(6), scale * rng.standard_normal(6)
    return {"ee.twist": nu, "ee.acc": 5 * scale * rng.standard_normal(6), "eta": eta,
            "deta": 5 * scale * rng.standard_normal(6), "s": eta - nu,
            "ft.wrench": 20 * rng.standard_normal(6)}


# ------------------------------------------------------------------ independent reference

def spatial_inertia(pi):
    """M_t(pi) = [[m 1, -[h]x], [[h]x, I_O]] of DESIGN §3, written out in numpy."""
    m, h = pi[0], pi[1:4]
    I = np.array([[pi[4], pi[7], pi[9]], [pi[7], pi[5], pi[8]], [pi[9], pi[8], pi[6]]])
    hx = np.array([[0, -h[2], h[1]], [h[2], 0, -h[0]], [-h[1], h[0], 0]])
    return np.block([[m * np.eye(3), -hx], [hx, I]])


def regressor_y(nu, eta, deta):
    """Columns of Y pi = M_t deta + (nu x*) M_t eta + M_t (nu x eta), with Pinocchio's cross
    products, for the unit vectors of pi."""
    v = pin.Motion(nu)
    cols = []
    for k in range(10):
        M = spatial_inertia(np.eye(10)[k])
        f = pin.Force(M @ eta)
        cols.append(M @ deta + v.cross(f).vector + M @ v.cross(pin.Motion(eta)).vector)
    return np.array(cols).T


def regressor_w(nu, a):
    return pin.bodyRegressor(pin.Motion(nu), pin.Motion(a))[:, PIN]


def exact_composite(x0, g, R, u, h):
    """ahat(h) for ahat' = b - A ahat by the spectral route: A = G W^T R W is similar to the
    symmetric S = G^1/2 W^T R W G^1/2, so e^{-Ah} and int_0^h e^{-At} dt follow from the
    eigenvalues of S, with (1 - e^{-lh})/l -> h for l -> 0 (A is singular)."""
    Y, W = regressor_y(u["ee.twist"], u["eta"], u["deta"]), regressor_w(u["ee.twist"], u["ee.acc"])
    b = g * (Y.T @ u["s"] + W.T @ (R * u["ft.wrench"]))
    sq = np.sqrt(g)
    lam, V = np.linalg.eigh(sq[:, None] * (W.T @ (R[:, None] * W)) * sq[None, :])
    lam = np.clip(lam, 0.0, None)  # PSD up to rounding
    phi = np.where(lam * h > 1e-12, -np.expm1(-lam * h) / np.where(lam > 0, lam, 1), h)
    E = (sq[:, None] * (V * np.exp(-lam * h)) @ V.T) / sq[None, :]
    P = (sq[:, None] * (V * phi) @ V.T) / sq[None, :]
    return E @ x0 + P @ b


def expm_composite(x0, g, R, u, h):
    """The same through scipy.linalg.expm of the augmented matrix."""
    Y, W = regressor_y(u["ee.twist"], u["eta"], u["deta"]), regressor_w(u["ee.twist"], u["ee.acc"])
    A = g[:, None] * (W.T @ (R[:, None] * W))
    b = g * (Y.T @ u["s"] + W.T @ (R * u["ft.wrench"]))
    M = np.zeros((11, 11))
    M[:10, :10], M[:10, 10] = -A * h, b * h
    return (scipy.linalg.expm(M) @ np.append(x0, 1.0))[:10]


# ------------------------------------------------------------------ tests

def test_fmpy_validate_finds_no_problems(fmu_path):
    assert validation_problems(fmu_path) == []


def test_ports_and_no_direct_feedthrough(unzipped):
    md = read_model_description(unzipped)
    inputs = [v.name for v in md.modelVariables if v.causality == "input"]
    assert inputs == [f"{n}[{i}]" for n in INPUTS for i in range(1, 7)] + ["hold"]
    hold = next(v for v in md.modelVariables if v.name == "hold")
    assert (hold.type, hold.variability, float(hold.start)) == ("Real", "discrete", 1.0)
    assert [v.name for v in md.modelVariables if v.causality == "output"] == AHAT
    law = next(v for v in md.modelVariables if v.name == "law")
    assert (law.type, law.start) == ("Integer", "1")
    # ModelStructure: every output lists an empty dependency set (no feedthrough at all).
    root = ET.parse(pathlib.Path(unzipped) / "modelDescription.xml").getroot()
    unknowns = root.findall("./ModelStructure/Outputs/Unknown")
    assert len(unknowns) == 10
    assert all(u.get("dependencies") == "" for u in unknowns)


@pytest.mark.parametrize("h", [1e-3, 1e-2])
@pytest.mark.parametrize("seed", [1, 2])
def test_gradient_step_is_exact(adapt, h, seed):
    u = random_inputs(seed)
    x0 = np.linspace(-1.0, 1.0, 10)
    assert np.array_equal(adapt.start({"law": 1, "ahat0": x0}, u), x0)
    Y = regressor_y(u["ee.twist"], u["eta"], u["deta"])
    expected = h * GAMMA_INV * (Y.T @ u["s"])  # eq. (23), constant over the step
    # |delta| <= ~10 for the mass (G = 5e3); 1e-10 absolute is ~1e-11 relative: rounding only.
    np.testing.assert_allclose(adapt.step(h) - x0, expected, rtol=0, atol=1e-10)
    assert np.abs(expected).max() > 1e-3  # the step did something


@pytest.mark.parametrize("h", [1e-3, 1e-2])
@pytest.mark.parametrize("seed", [1, 2])
def test_composite_step_is_exact(adapt, h, seed):
    u = random_inputs(seed)
    x0 = 0.3 * PI_TRUE
    R = np.array([0.5, 0.4, 0.6, 0.5, 0.7, 0.3])
    adapt.start({"law": 2, "ahat0": x0, "R": R}, u)
    got = adapt.step(h) - x0
    expected = exact_composite(x0, GAMMA_INV, R, u, h) - x0
    # The largest change is the mass (~1e1); the spectral reference and Eigen's Pade
    # exponential each round at ~1e-15 of it, so 1e-10 absolute leaves four orders to spare.
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-10)
    # A forward-Euler step differs by far more than the tolerance: the test has teeth.
    Y, W = regressor_y(u["ee.twist"], u["eta"], u["deta"]), regressor_w(u["ee.twist"], u["ee.acc"])
    euler = h * GAMMA_INV * (Y.T @ u["s"] + W.T @ (R * (u["ft.wrench"] - W @ x0)))
    assert np.abs(euler - expected).max() > 1e-6


def law3_rhs(g, R, lam, u):
    """DESIGN §11 as an ODE in z = (ahat, L[nu], L[W(nu, 0)], L[f]) with the inputs u held:
    L[x]' = lam (x - L[x]), a_f = lam (nu - L[nu]), W_f = W(0, a_f) + L[W(nu, 0)],
    ahat' = G (Y^T s + W_f^T R (L[f] - W_f ahat)). Pinocchio's W, numpy's Y."""
    nu, f = u["ee.twist"], u["ft.wrench"]
    Y, Wq = regressor_y(nu, u["eta"], u["deta"]), regressor_w(nu, np.zeros(6))

    def parts(z):
        return z[:10], z[10:16], z[16:76].reshape(6, 10), z[76:82]

    def rhs(_t, z):
        ahat, nu_f, wq_f, f_f = parts(z)
        W_f = regressor_w(np.zeros(6), lam * (nu - nu_f)) + wq_f
        dahat = g * (Y.T @ u["s"] + W_f.T @ (R * (f_f - W_f @ ahat)))
        return np.concatenate([dahat, lam * (nu - nu_f), (lam * (Wq - wq_f)).ravel(),
                               lam * (f - f_f)])

    def coefficients(z0, t):
        """[[-A(t), b(t)], [0, 0]] of ahat' = b - A ahat along the exact filter solution."""
        _, nu_f, wq_f, f_f = parts(z0)
        e = np.exp(-lam * t)
        W_f = regressor_w(np.zeros(6), lam * e * (nu - nu_f)) + Wq + e * (wq_f - Wq)
        M = np.zeros((11, 11))
        M[:10, :10] = -g[:, None] * (W_f.T @ (R[:, None] * W_f))
        M[:10, 10] = g * (Y.T @ u["s"] + W_f.T @ (R * (f + e * (f_f - f))))
        return M

    return rhs, coefficients


def settled(u):
    return np.concatenate([u["ee.twist"], regressor_w(u["ee.twist"], np.zeros(6)).ravel(),
                           u["ft.wrench"]])


def averaged_step(coefficients, z, h, n=8):
    """ahat(h) of the law with its coefficients replaced by their averages over the step, the
    averages by n-point Gauss-Legendre quadrature of the exact filter trajectories (the FMU
    has them in closed form; the integrand is a polynomial in e^{-lam t} of degree 2, so 8
    points are exact to rounding for lam h << 1), then scipy's expm."""
    x, w = np.polynomial.legendre.leggauss(n)
    M = sum(wi / 2 * coefficients(z, h * (xi + 1) / 2) for xi, wi in zip(x, w))
    return (scipy.linalg.expm(M * h) @ np.append(z[:10], 1.0))[:10]


@pytest.mark.parametrize("h", [1e-3, 1e-2])
@pytest.mark.parametrize("seed", [1, 2])
def test_composite_filtered_two_steps(adapt, h, seed):
    """Law 3 from a filter settled at u0, one step with u1 and one with u2 held (so the filter
    states must be carried exactly): against an independent numpy evaluation of the method
    (averaged coefficients by quadrature, scipy expm, Pinocchio's W, the filter states from
    scipy's DOP853 on the ODE of DESIGN §11), and against that ODE itself."""
    u0, u1, u2 = random_inputs(seed), random_inputs(seed + 10), random_inputs(seed + 20)
    x0 = 0.3 * PI_TRUE
    R, fc = np.array([0.5, 0.4, 0.6, 0.5, 0.7, 0.3]), 5.0
    lam = 2 * np.pi * fc
    adapt.start({"law": 3, "ahat0": x0, "R": R, "filter.cutoff": fc}, u0)
    z = np.concatenate([x0, settled(u0)])
    for u in (u1, u2):
        for name, value in u.items():
            adapt.set(name, value)
        got = adapt.step(h)
        rhs, coefficients = law3_rhs(GAMMA_INV, R, lam, u)
        expected = averaged_step(coefficients, z, h)
        # Changes of up to ~30 (the mass, G = 5e3) rounded at ~1e-15 relative in both
        # exponentials; 1e-9 absolute leaves margin for the quadrature's rounding.
        np.testing.assert_allclose(got, expected, rtol=0, atol=1e-9)
        ode = scipy.integrate.solve_ivp(rhs, (0, h), z, method="DOP853", rtol=1e-13,
                                        atol=1e-14).y[:, -1]
        if h == 1e-3:
            # The averaged coefficients are first-order right in the in-step variation of
            # the filtered signals, coefficients held at the step's start zeroth-order: at
            # the communication step the FMU is closer to the ODE than holding, by 2 at least.
            held = scipy.linalg.expm(coefficients(z, 0.0) * h) @ np.append(z[:10], 1.0)
            assert (np.abs(got - ode[:10]).max()
                    < 0.5 * np.abs(held[:10] - ode[:10]).max())
        assert np.abs(ode[:10] - z[:10]).max() > 1e-2  # the step did something
        z = np.concatenate([got, ode[10:]])


def test_composite_filtered_uses_no_acceleration(adapt):
    """Law 3 with its defaults (ahat0 = 0, R = 0.5) and the inputs held: the filters start
    settled at the inputs and stay there, so the law is the composite one with W(nu, 0) in place
    of W(nu, a_e); and the measured acceleration, even 100 times larger and offset, changes no
    bit of it."""
    u = random_inputs(3)
    adapt.start({"law": 3}, u)
    first = [adapt.step(1e-3) for _ in range(3)]
    no_acc = exact_composite(np.zeros(10), GAMMA_INV, np.full(6, 0.5),
                             {**u, "ee.acc": np.zeros(6)}, 3e-3)
    # It adapts: the mass estimate leaves ahat0 = 0 by 0.17 kg in these 3 ms, where law 0 (or a
    # law 3 that never updated) stays at 0 bit for bit; the largest change is 0.17, rounded at
    # ~1e-15 of it in either exponential, so 1e-12 absolute leaves three decades.
    assert np.abs(no_acc[0]) > 0.1
    np.testing.assert_allclose(first[-1], no_acc, rtol=0, atol=1e-12)
    # With the measured acceleration in W the composite law ends far elsewhere.
    with_acc = exact_composite(np.zeros(10), GAMMA_INV, np.full(6, 0.5), u, 3e-3)
    assert np.abs(with_acc - no_acc).max() > 1.0
    adapt.fmu.reset()
    adapt.t = 0.0
    adapt.start({"law": 3}, {**u, "ee.acc": 100 * u["ee.acc"] + 1.0})
    assert all(np.array_equal(x, adapt.step(1e-3)) for x in first)


def test_law_none_keeps_ahat0_bit_exactly(adapt):
    x0 = np.array([1.5, -0.2, 0.1, 0.7, 3.0, 2.0, 1.0, 0.01, -0.02, 0.03])
    adapt.start({"law": 0, "ahat0": x0}, random_inputs(5))
    for k in range(50):
        adapt.set("s", random_inputs(k)["s"])
        assert np.array_equal(adapt.step(1e-3), x0)


@pytest.mark.parametrize("law", [1, 2, 3])
def test_hold_0_keeps_ahat_then_1_learns_as_from_the_start(adapt, unzipped, law):
    """hold = 0 (no target held, DESIGN §17): ahat stays bit for bit while the inputs change;
    set to 1 it learns, and (laws 1 and 2, whose step depends on ahat and the inputs only) the
    steps are the very steps of an instance that learnt from the start at that ahat. Law 3's
    filter runs on through the hold: it is settled to the inputs when learning starts."""
    x0 = 0.3 * PI_TRUE
    u = random_inputs(7)
    adapt.start({"law": law, "ahat0": x0}, u)
    adapt.set("hold", 0.0)
    for k in range(20):
        adapt.set("s", random_inputs(k)["s"])
        assert np.array_equal(adapt.step(1e-3), x0), k
    adapt.set("s", u["s"])
    adapt.set("hold", 1.0)
    learnt = [adapt.step(1e-3) for _ in range(3)]
    assert np.abs(learnt[-1] - x0).max() > 1e-3  # it learns
    if law == 3:
        return
    fresh = Adaptation(unzipped)
    try:
        fresh.start({"law": law, "ahat0": x0}, u)
        assert all(np.array_equal(x, fresh.step(1e-3)) for x in learnt)
    finally:
        fresh.close()


def test_output_waits_for_the_step(adapt):
    # No direct feedthrough in behaviour too: new inputs change ahat only after doStep.
    x0 = adapt.start({"law": 2}, random_inputs(1))
    adapt.set("s", [1, 1, 1, 1, 1, 1])
    assert np.array_equal(adapt.ahat(), x0)
    assert not np.array_equal(adapt.step(1e-3), x0)


def pseudo_inertia(pi):
    I = spatial_inertia(pi)[3:, 3:]
    J = np.zeros((4, 4))
    J[:3, :3] = 0.5 * np.trace(I) * np.eye(3) - I
    J[:3, 3] = J[3, :3] = pi[1:4]
    J[3, 3] = pi[0]
    return J


def test_projection_leaves_a_consistent_estimate_alone(adapt):
    x = adapt.start({"law": 0, "projection": True, "ahat0": PI_TRUE})
    assert np.array_equal(x, PI_TRUE)


@pytest.mark.parametrize("bad", [
    np.array([-2.0, 0, 0, 0, 1, 1, 1, 0, 0, 0]),        # negative mass
    np.array([0.0, 0.3, 0, 0, 1, 1, 1, 0, 0, 0]),       # m = 0 with a first moment
    np.array([1.0, 0, 0, 0, 1, 1, 5, 0, 0, 0]),         # violates the triangle inequality
])
def test_projection_makes_the_estimate_consistent(adapt, bad):
    x = adapt.start({"law": 0, "projection": True, "ahat0": bad})
    assert any(s == 1 and "'ahat0'" in m for s, m in adapt.log), adapt.log
    J = pseudo_inertia(x)
    assert np.linalg.eigvalsh(J).min() >= -1e-12 * np.abs(np.linalg.eigvalsh(J)).max()
    # the nearest PSD pseudo-inertia in the Frobenius norm: clip the eigenvalues of J(bad)
    lam, V = np.linalg.eigh(pseudo_inertia(bad))
    np.testing.assert_allclose(J, (V * np.clip(lam, 0, None)) @ V.T, atol=1e-12)
    assert x[0] >= 0.0


def test_projection_keeps_gradient_estimates_consistent(adapt):
    adapt.start({"law": 1, "projection": True}, random_inputs(4))
    for k in range(20):
        u = random_inputs(100 + k)
        for name, value in u.items():
            adapt.set(name, value)
        lam = np.linalg.eigvalsh(pseudo_inertia(adapt.step(1e-2)))
        assert lam.min() >= -1e-12 * max(np.abs(lam).max(), 1e-300)


@pytest.mark.parametrize("params,name", [
    ({"gamma_inv": -GAMMA_INV}, "'gamma_inv[1]'"),
    ({"gamma_inv": np.where(np.arange(10) == 4, -1.0, GAMMA_INV)}, "'gamma_inv[5]'"),
    ({"R": [0.5, 0.0, 0.5, 0.5, 0.5, 0.5]}, "'R[2]'"),
    ({"R": [0.5, 0.5, 0.5, 0.5, 0.5, -1.0]}, "'R[6]'"),
    ({"law": 4}, "'law'"),
    ({"law": 3, "filter.cutoff": 0.0}, "'filter.cutoff'"),
    ({"ahat0": [0, 0, float("nan"), 0, 0, 0, 0, 0, 0, 0]}, "ahat0[3]"),
])
def test_bad_parameters_are_errors_naming_them(adapt, params, name):
    with pytest.raises(Exception):
        adapt.start(params)
    assert any(s >= 3 and name in m for s, m in adapt.log), adapt.log


def test_nan_input_is_an_error_naming_it(adapt):
    adapt.start({"law": 2})
    with pytest.raises(Exception):
        adapt.set("ft.wrench", [0, 0, float("nan"), 0, 0, 0])
        adapt.step(1e-3)
    assert any(s >= 3 and "ft.wrench[3]" in m for s, m in adapt.log), adapt.log


def test_restored_fmu_state_continues_bit_identically(adapt):
    adapt.start({"law": 2, "ahat0": 0.3 * PI_TRUE}, random_inputs(7))
    adapt.step(1e-3)
    saved = adapt.fmu.getFMUstate()
    t = adapt.t
    first = [adapt.step(1e-3) for _ in range(3)]
    adapt.fmu.setFMUstate(saved)
    adapt.t = t
    again = [adapt.step(1e-3) for _ in range(3)]
    adapt.fmu.freeFMUstate(saved)
    assert all(np.array_equal(a, b) for a, b in zip(first, again))
    assert not np.array_equal(first[0], first[2])


def test_two_instances_are_independent_and_reset_restarts(unzipped):
    """Standards: two instances in one process keep their own estimate; fmi2Reset returns an
    instance to its start values, so a second run with the same set-up is bit-identical."""
    u = random_inputs(11)

    def run(inst, params, n=4):
        inst.t = 0.0
        inst.start(params, u)
        return [inst.step(1e-3) for _ in range(n)]

    a, b = Adaptation(unzipped), Adaptation(unzipped)
    try:
        first = run(a, {"law": 2, "ahat0": 0.3 * PI_TRUE})
        other = run(b, {"law": 1})  # b's whole life happens while a is alive
        assert np.array_equal(a.ahat(), first[-1])  # b did not touch a's estimate
        assert not np.array_equal(first[-1], other[-1])
        a.fmu.reset()
        # after the reset the parameters are at their start values again (law 1, ahat0 = 0):
        # the run equals b's, not a's first one
        again = run(a, {})
        assert all(np.array_equal(x, y) for x, y in zip(again, other))
        a.fmu.reset()
        assert all(np.array_equal(x, y)
                   for x, y in zip(run(a, {"law": 2, "ahat0": 0.3 * PI_TRUE}), first))
    finally:
        a.close()
        b.close()
