"""dist/sensor.fmu through fmpy against independent evaluations: identity at the defaults (bit
for bit), noise statistics, step responses of the filters, delay, sample-and-hold,
quantization, the differentiated acceleration of a sinusoid, FMU state, bad parameters, two
instances and fmi2Reset."""

import xml.etree.ElementTree as ET

import fmikit
import numpy as np
import pytest
import scipy.signal
from fmikit import LoggedSlave, validation_problems
from fmpy import read_model_description

H = 1e-3
FT_IN = [f"true.ft.wrench[{i}]" for i in range(1, 7)]
TW_IN = [f"true.ee.twist[{i}]" for i in range(1, 7)]
ACC_IN = [f"true.ee.acc[{i}]" for i in range(1, 7)]
FT_OUT = [f"ft.wrench[{i}]" for i in range(1, 7)]
TW_OUT = [f"ee.twist[{i}]" for i in range(1, 7)]
ACC_OUT = [f"ee.acc[{i}]" for i in range(1, 7)]
ZETA = np.sqrt(0.5)  # Butterworth, DESIGN §11 / fmu/sensor/README.md


@pytest.fixture(scope="module")
def fmu_path(dist_fmu):
    return dist_fmu("sensor")


@pytest.fixture(scope="module")
def unzipped(fmu_path):
    return fmikit.unzipped(fmu_path)


class Sensor(LoggedSlave):
    """One instance; `run(params, inputs, n)` initializes with inputs(0) and returns the outputs
    at the n + 1 points t_k = k h (inputs(k) is set at t_k before the outputs are read)."""

    def __init__(self, unzipdir, name="sensor"):
        super().__init__(unzipdir, name)
        self.inputs = [self.vr[n] for n in FT_IN + TW_IN + ACC_IN]
        self.outputs = [self.vr[n] for n in FT_OUT + TW_OUT + ACC_OUT]
        self.started = False

    def set(self, name, value):
        if isinstance(value, (list, tuple, np.ndarray)):
            self.fmu.setReal([self.vr[f"{name}[{i}]"] for i in range(1, len(value) + 1)],
                             [float(x) for x in value])
        elif self.types[name] in ("Integer", "Enumeration"):
            self.fmu.setInteger([self.vr[name]], [int(value)])
        else:
            self.fmu.setReal([self.vr[name]], [float(value)])

    def start(self, params, u0):
        if self.started:
            self.fmu.reset()
        self.started = True
        for name, value in params.items():
            self.set(name, value)
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        self.fmu.setReal(self.inputs, list(map(float, u0)))
        self.fmu.exitInitializationMode()

    def point(self, u):
        self.fmu.setReal(self.inputs, list(map(float, u)))
        return np.array(self.fmu.getReal(self.outputs))

    def run(self, params, inputs, n, h=H, k0=0, u_init=None):
        """inputs(k) -> 18 values; returns (n + 1) x 18 outputs. k0 > 0: continue a run.
        u_init: the inputs at initialization (default inputs(0))."""
        if k0 == 0:
            self.start(params, inputs(0) if u_init is None else u_init)
        y = []
        for k in range(k0, k0 + n + 1):
            y.append(self.point(inputs(k)))
            if k < k0 + n:
                self.fmu.doStep(k * h, h)
        return np.array(y)


@pytest.fixture
def sensor(unzipped):
    s = Sensor(unzipped)
    yield s
    s.close()


def random_inputs(seed, n):
    rng = np.random.default_rng(seed)
    table = rng.normal(size=(n + 1, 18)) * np.repeat([20.0, 2.0, 0.1, 0.05, 0.5, 0.2], 3)
    return lambda k: table[k]


def test_fmpy_validate_finds_no_problems(fmu_path):
    assert validation_problems(fmu_path) == []


def test_ports_units_and_feedthrough(unzipped):
    md = read_model_description(unzipped)
    v = {x.name: x for x in md.modelVariables}
    for names, units in ((FT_IN + FT_OUT, ["N"] * 3 + ["N.m"] * 3),
                         (TW_IN + TW_OUT, ["m/s"] * 3 + ["rad/s"] * 3),
                         (ACC_IN + ACC_OUT, ["m/s2"] * 3 + ["rad/s2"] * 3)):
        assert [v[n].unit for n in names] == units * 2
    assert all(v[n].causality == "input" for n in FT_IN + TW_IN + ACC_IN)
    assert all(v[n].causality == "output" for n in FT_OUT + TW_OUT + ACC_OUT)
    root = ET.parse(f"{unzipped}/modelDescription.xml").getroot()
    deps = {int(u.get("index")): u.get("dependencies").split()
            for u in root.find("ModelStructure/Outputs")}
    index = {x.name: i + 1 for i, x in enumerate(md.modelVariables)}
    # declared per array (the layer's feedthrough is by array name)
    def of(names):
        return sorted(index[n] for n in names)
    assert sorted(map(int, deps[index["ft.wrench[4]"]])) == of(FT_IN)
    assert sorted(map(int, deps[index["ee.twist[2]"]])) == of(TW_IN)
    assert sorted(map(int, deps[index["ee.acc[6]"]])) == of(ACC_IN + TW_IN)


def test_defaults_are_the_identity_bit_for_bit(sensor):
    u = random_inputs(1, 200)
    specials = np.array([-0.0, 5e-324, -1e300, 1e-310, 0.1, -0.0] * 3)
    y = sensor.run({}, lambda k: specials if k == 7 else u(k), 200)
    x = np.array([specials if k == 7 else u(k) for k in range(201)])
    assert np.array_equal(y.view(np.uint64), x.view(np.uint64))


def test_noise_mean_and_std_over_20000_samples(sensor):
    n = 20000
    bias = [0.3, -0.2, 0.1, 0.01, -0.02, 0.005]
    std = {"ft.noise.force_std": 0.1, "ft.noise.torque_std": 0.005,
           "twist.noise.linear_std": 2e-3, "twist.noise.angular_std": 1e-3}
    base = np.array([5.0, -3.0, 1.0, 0.2, 0.1, -0.4, 0.1, 0.0, -0.1, 0.01, 0.02, 0.0] + [0.0] * 6)
    y = sensor.run({"ft.bias": bias, **std, "noise.seed": 7}, lambda k: base, n - 1)
    sigma = np.array([0.1] * 3 + [0.005] * 3 + [2e-3] * 3 + [1e-3] * 3)
    err = y[:, :12] - base[:12] - np.concatenate([bias, np.zeros(6)])
    # Sampling errors of n independent normals: mean sigma/sqrt(n), std sigma/sqrt(2n); 4 of
    # them (12 channels, each passes with probability 1 - 6e-5).
    assert np.all(np.abs(err.mean(axis=0)) < 4 * sigma / np.sqrt(n))
    assert np.all(np.abs(err.std(axis=0) - sigma) < 4 * sigma / np.sqrt(2 * n))
    # white: lag-1 autocorrelation within 4/sqrt(n) of 0; channels independent of each other
    z = err / sigma
    assert np.all(np.abs((z[1:] * z[:-1]).mean(axis=0)) < 4 / np.sqrt(n))
    assert abs((z[:, 0] * z[:, 1]).mean()) < 4 / np.sqrt(n)
    np.testing.assert_array_equal(y[:, 12:], 0.0)  # acc.source = plant: untouched


def continuous_step(order, fc, t):
    """Unit-step responses of w/(s + w) and w^2/(s^2 + 2 zeta w s + w^2), from the textbook."""
    w = 2 * np.pi * fc
    if order == 1:
        return 1 - np.exp(-w * t)
    wd = w * np.sqrt(1 - ZETA**2)
    return 1 - np.exp(-ZETA * w * t) * (np.cos(wd * t) + ZETA / np.sqrt(1 - ZETA**2)
                                        * np.sin(wd * t))


@pytest.mark.parametrize("order", [1, 2])
def test_step_through_the_filter_is_the_continuous_response(sensor, order):
    """Inputs 0 at initialization, a unit step from t0 on: the filter state starts at rest and
    each output equals the continuous filter's step response at t_k (the input is held over
    each step, so the exact discretization is exact here)."""
    n, fc_ft, fc_tw = 60, 100.0, 40.0
    step = np.array([1.0] * 12 + [0.0] * 6)
    y = sensor.run({"ft.filter.order": order, "ft.filter.cutoff": fc_ft,
                    "twist.filter.order": order, "twist.filter.cutoff": fc_tw},
                   lambda k: step, n, u_init=np.zeros(18))
    t = np.arange(n + 1) * H
    # rounding only: n steps of a contraction, a few ulps each
    np.testing.assert_allclose(y[:, :6], continuous_step(order, fc_ft, t)[:, None] * np.ones(6),
                               rtol=0, atol=1e-13)
    np.testing.assert_allclose(y[:, 6:12], continuous_step(order, fc_tw, t)[:, None]
                               * np.ones(6), rtol=0, atol=1e-13)


def test_delay_of_k_samples_is_exact(sensor):
    u = random_inputs(2, 100)
    y = sensor.run({"ft.delay": 3}, u, 100)
    x = np.array([u(max(k - 3, 0)) for k in range(101)])
    assert np.array_equal(y[:, :6], x[:, :6])
    assert np.array_equal(y[:, 6:], np.array([u(k) for k in range(101)])[:, 6:])


def test_sample_and_hold_is_exact(sensor):
    u = random_inputs(3, 100)
    y = sensor.run({"ft.sample_period": 5 * H}, u, 100)
    assert np.array_equal(y[:, :6], np.array([u(5 * (k // 5))[:6] for k in range(101)]))
    # with a delay of 2 samples on top: sample j - 2, the first one before that
    y = sensor.run({"ft.sample_period": 4 * H, "ft.delay": 2}, u, 100)
    assert np.array_equal(y[:, :6],
                          np.array([u(4 * max(k // 4 - 2, 0))[:6] for k in range(101)]))


def test_quantization_is_exact(sensor):
    u = random_inputs(4, 100)
    y = sensor.run({"ft.resolution.force": 0.05, "ft.resolution.torque": 0.002}, u, 100)
    x = np.array([u(k)[:6] for k in range(101)])
    res = np.array([0.05] * 3 + [0.002] * 3)
    assert np.array_equal(y[:, :6], res * np.round(x / res))  # numpy rounds half to even too
    assert np.any(y[:, :6] != x)


def test_differentiated_acceleration_of_a_sinusoid(sensor):
    """nu_1 = A sin(W t): the output's steady-state gain against the exact discrete response
    (backward difference times the ZOH-equivalent of the filter, scipy) and against the
    continuous analytic one, j W L(j W) e^{-j W h} sinc(W h / 2)^2."""
    A, f, fc = 0.05, 2.0, 20.0
    W, w = 2 * np.pi * f, 2 * np.pi * fc
    n = 2000

    def inputs(k):
        u = np.zeros(18)
        u[6] = A * np.sin(W * k * H)
        u[12] = 99.0  # the plant's acceleration, ignored by 'differentiated'
        return u

    y = sensor.run({"acc.source": 2, "acc.filter.order": 2, "acc.filter.cutoff": fc}, inputs, n)
    t = np.arange(n + 1) * H
    tail = t > 0.5  # transient e^{-zeta w t}: e^{-44} by 0.5 s
    basis = np.column_stack([np.sin(W * t[tail]), np.cos(W * t[tail])])
    (a, b), *_ = np.linalg.lstsq(basis, y[tail, 12], rcond=None)
    gain = (a + 1j * b) / A
    # exact discrete: D(z) = (1 - z^-1)/h, Ld = ZOH-equivalent of w^2/(s^2 + 2 zeta w s + w^2)
    num, den, _ = scipy.signal.cont2discrete(([w * w], [1, 2 * ZETA * w, w * w]), H, "zoh")
    z = np.exp(1j * W * H)
    exact = (1 - 1 / z) / H * np.polyval(num.ravel(), z) / np.polyval(den, z)
    assert abs(gain - exact) < 1e-9 * abs(exact)  # least-squares fit of an exact sinusoid
    # The backward difference is j W e^{-j W h/2} sinc(W h/2) exactly; the hold is
    # e^{-j W h/2} sinc(W h/2) times L(j W) up to the aliased images at W + 2 pi m / h, whose
    # size is |L(j 2 pi / h)| (W h / 2 pi) ~ (fc h)^2 W h / 2 pi = 8e-7: 1e-5 covers it. Without
    # the sinc^2 the amplitude would be off by (W h)^2 / 12 = 1.3e-5.
    L = w * w / ((1j * W) ** 2 + 2 * ZETA * w * 1j * W + w * w)
    analytic = 1j * W * L * np.exp(-1j * W * H) * np.sinc(W * H / 2 / np.pi) ** 2
    assert abs(abs(gain) / abs(analytic) - 1) < 1e-5
    assert abs(np.angle(gain / analytic)) < 1e-5
    assert np.all(y[:, 13:] == 0.0)


NOISY = {"ft.noise.force_std": 0.1, "ft.noise.torque_std": 0.005, "ft.filter.order": 2,
         "ft.sample_period": 2 * H, "ft.delay": 2, "ft.resolution.force": 1e-3,
         "twist.noise.linear_std": 1e-3, "twist.filter.order": 1, "acc.source": 2,
         "noise.seed": 11}


def test_fmu_state_restore_is_bit_identical_with_noise(unzipped):
    u = random_inputs(5, 60)
    s = Sensor(unzipped)
    try:
        s.run(NOISY, u, 20)
        saved = s.fmu.getFMUstate()
        blob = s.fmu.serializeFMUstate(saved)
        s.fmu.doStep(20 * H, H)
        first = s.run({}, u, 30, k0=21)
        s.fmu.setFMUstate(saved)
        s.fmu.doStep(20 * H, H)
        again = s.run({}, u, 30, k0=21)
        assert np.array_equal(first, again)
        s.fmu.setFMUstate(s.fmu.deSerializeFMUstate(blob))
        s.fmu.doStep(20 * H, H)
        assert np.array_equal(first, s.run({}, u, 30, k0=21))
        s.fmu.freeFMUstate(saved)
        assert np.any(first[1:, 0] == first[:-1, 0])  # held F/T samples repeat
        assert np.unique(first[:, 6]).size > 25  # noise reached the twist at every step
    finally:
        s.close()


@pytest.mark.parametrize("params, name", [
    ({"ft.noise.force_std": -0.1}, "'ft.noise.force_std'"),
    ({"twist.noise.angular_std": -1e-3}, "'twist.noise.angular_std'"),
    ({"ft.filter.order": 3}, "'ft.filter.order'"),
    ({"ft.filter.order": 1, "ft.filter.cutoff": 0.0}, "'ft.filter.cutoff'"),
    ({"ft.filter.order": 1, "ft.sample_period": 0.01, "ft.filter.cutoff": 50.0},
     "'ft.filter.cutoff'"),
    ({"ft.delay": 257}, "'ft.delay'"),
    ({"ft.resolution.force": -1.0}, "'ft.resolution.force'"),
    ({"acc.source": 3}, "'acc.source'"),
])
def test_bad_parameters_at_initialization(sensor, params, name):
    with pytest.raises(Exception):
        sensor.start(params, np.zeros(18))
    assert any(name in m for s, m in sensor.log if s >= 3), sensor.log


@pytest.mark.parametrize("params, name", [
    ({"ft.sample_period": 1.5 * H}, "'ft.sample_period' = 0.0015 s is not an integer multiple"),
    ({"ft.sample_period": 0.5 * H}, "'ft.sample_period'"),
    ({"twist.filter.order": 2, "twist.filter.cutoff": 500.0}, "'twist.filter.cutoff' = 500 Hz"),
    ({"ft.filter.order": 1, "ft.filter.cutoff": 600.0}, "Nyquist frequency 500 Hz"),
    ({"acc.source": 2, "acc.filter.cutoff": 700.0}, "'acc.filter.cutoff'"),
])
def test_bad_parameters_against_the_step(sensor, params, name):
    sensor.start(params, np.zeros(18))
    with pytest.raises(Exception):
        sensor.fmu.doStep(0.0, H)
    errors = [m for s, m in sensor.log if s >= 3]
    assert any(name in m and "h = 0.001 s" in m for m in errors), sensor.log


def test_two_instances_and_reset(unzipped):
    u = random_inputs(6, 40)
    a, b = Sensor(unzipped, "a"), Sensor(unzipped, "b")
    try:
        a.start(NOISY, u(0))
        b.start({**NOISY, "noise.seed": 12}, u(0))
        ya, yb = [], []
        for k in range(41):  # interleaved in one process
            ya.append(a.point(u(k)))
            yb.append(b.point(u(k)))
            if k < 40:
                a.fmu.doStep(k * H, H)
                b.fmu.doStep(k * H, H)
        assert not np.array_equal(ya, yb)
        assert np.array_equal(np.array(ya), a.run(NOISY, u, 40))  # after fmi2Reset
        assert np.array_equal(np.array(yb), a.run({**NOISY, "noise.seed": 12}, u, 40))
    finally:
        a.close()
        b.close()
