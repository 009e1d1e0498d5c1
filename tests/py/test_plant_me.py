"""The plant as FMI 2.0 Model Exchange (DESIGN §19), dist/me/plant.fmu: fmpy validates it, its
CVode solver integrates it under the joint acceleration command recorded in the Table 4 closed
loop, to the co-simulation plant's numbers within the integrators' tolerance; the continuous
states are those CVODE integrates inside the co-simulation plant, with the same right-hand
side; the quaternion is renormalized at fmi2CompletedIntegratorStep; instances, FMU state
and reset as every FMU; bad calls are fmi2Error naming what was wrong."""

from __future__ import annotations

import ctypes

import numpy as np
import pytest
from fmikit import Log, callbacks_for, extract_fmu
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Model, FMU2Slave
from fmpy.validation import validate_fmu

from freefloat.report.analysis import columns

N = 7
NX = 13 + 3 * N  # base position 3, quaternion 4, q, qd, momentum 6, qd_ref (DESIGN §19)
H = 1e-3  # the communication step of the recorded profile (Table 4)
T = 2.0  # the first 2 s of the Table 4 motion


@pytest.fixture(scope="module")
def me_fmu(dist_dir):
    path = dist_dir / "me" / "plant.fmu"
    assert path.is_file(), f"{path} is missing: make build"
    return path


@pytest.fixture(scope="module")
def me3_fmu(dist_dir):
    """dist/fmi3/plant.fmu: the FMI 3.0 plant, with both interfaces."""
    path = dist_dir / "fmi3" / "plant.fmu"
    assert path.is_file(), f"{path} is missing: make build"
    return path


@pytest.fixture(scope="module")
def me_dir(me_fmu, tmp_path_factory):
    return extract_fmu(me_fmu, tmp_path_factory.mktemp("me"))


def test_fmpy_validates_the_model_exchange_plant(me_fmu):
    assert validate_fmu(str(me_fmu)) == []
    md = read_model_description(str(me_fmu))
    assert md.modelExchange is not None and md.coSimulation is None
    assert md.modelExchange.needsCompletedIntegratorStep
    assert md.numberOfEventIndicators == 0
    states = [d.variable.derivative.name for d in md.derivatives]
    assert len(states) == NX
    assert states[:7] == [f"x.base.r[{i}]" for i in (1, 2, 3)] + [
        f"x.base.quat[{i}]" for i in (1, 2, 3, 4)]
    assert [d.variable.name for d in md.derivatives][0] == "der(x.base.r[1])"
    assert md.derivatives[0].variable.unit == "m/s"


def test_fmpy_validates_the_fmi3_plant_with_both_interfaces(me3_fmu):
    assert validate_fmu(str(me3_fmu)) == []
    md = read_model_description(str(me3_fmu))
    assert md.modelExchange is not None and md.coSimulation is not None
    assert md.modelExchange.needsCompletedIntegratorStep
    assert len(md.derivatives) == NX
    assert md.derivatives[0].variable.derivative.name == "x.base.r[1]"


def recorded_profile(table4_run, whole: bool = False) -> np.ndarray:
    """controller.qdd_cmd of the gradient law's Table 4 run, the first T seconds, as fmpy input
    rows: each 1 ms value held over its step (a time repeated at each change); whole: as the
    one array input qdd_cmd of the FMI 3.0 plant."""
    r = table4_run("gradient").data
    k = int(round(T / H))
    assert np.allclose(r["time"][: k + 1], np.arange(k + 1) * H)
    u = columns(r, "controller.qdd_cmd", N)[:k]
    times = np.repeat(np.arange(k + 1) * H, 2)[1:-1]
    assert np.max(np.abs(u)) > 1e-3  # the arm is commanded to move
    if whole:
        rows = np.zeros(len(times), dtype=[("time", float), ("qdd_cmd", float, (N,))])
        rows["time"], rows["qdd_cmd"] = times, np.repeat(u, 2, axis=0)
        return rows
    rows = np.zeros(len(times), dtype=[("time", float)] + [(f"qdd_cmd[{i}]", float)
                                                            for i in range(1, N + 1)])
    rows["time"] = times
    for i in range(N):
        rows[f"qdd_cmd[{i + 1}]"] = np.repeat(u[:, i], 2)
    return rows


def output(result: np.ndarray, name: str, n: int) -> np.ndarray:
    """An output as rows x n: FMI 3.0 results hold an array whole, FMI 2.0 ones its scalars."""
    if name in result.dtype.names:
        return result[name].reshape(len(result), n)
    return columns(result, name, n)


@pytest.mark.parametrize("version", ["fmi2", "fmi3"])
def test_cvode_matches_the_cosimulation_plant(version, me_fmu, me3_fmu, dist_fmu, table4_run):
    """Tolerance: the input changes every 1 ms, so fmpy restarts CVode at each of the N = 2000
    steps; each interval's local error is held by CVode's error test to rtol |x| + atol, where
    fmpy takes atol = rtol * nominal (1 for positions and angles). These errors add over the
    intervals: |error| <= N rtol (max|x| + 1), times 10 for CVode's error estimate being an
    estimate. The co-simulation plant (4th-order ERK on the closed form of the joints, ~1e-13
    per step, fmu/plant/README.md) adds nothing at that scale. At rtol = 1e-10 the bound is
    ~4e-6 rad for the joints (measured: 2e-7)."""
    rows = recorded_profile(table4_run)
    rtol = 1e-10
    fmu, me_rows = (me_fmu, rows) if version == "fmi2" else (
        me3_fmu, recorded_profile(table4_run, whole=True))
    me = simulate_fmu(str(fmu), stop_time=T, output_interval=0.01, input=me_rows,
                      solver="CVode", relative_tolerance=rtol, fmi_type="ModelExchange",
                      record_events=False)
    cs = simulate_fmu(str(dist_fmu("plant")), stop_time=T, output_interval=H, input=rows)[::10]
    np.testing.assert_allclose(me["time"], cs["time"], rtol=0, atol=1e-12)
    intervals = int(round(T / H))
    for name, n in (("q", N), ("qd", N), ("base.r", 3), ("base.quat", 4), ("ee.r", 3)):
        a, b = output(me, name, n), columns(cs, name, n)
        bound = 10 * intervals * rtol * (np.max(np.abs(b)) + 1.0)
        assert np.max(np.abs(a - b)) < bound, f"{name}: {np.max(np.abs(a - b))} > {bound}"
    # it moved: the comparison is not of two resting plants
    assert np.ptp(columns(cs, "q", N)) > 0.1


class MeInstance:
    """One Model Exchange instance (fmpy's FMU2Model) with its own log."""

    def __init__(self, unzipped, name="me"):
        self.md = read_model_description(str(unzipped))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.log = Log()
        self.callbacks = callbacks_for(self.log)
        self.fmu = FMU2Model(guid=self.md.guid, unzipDirectory=str(unzipped),
                             modelIdentifier=self.md.modelExchange.modelIdentifier,
                             instanceName=name)
        self.fmu.instantiate(callbacks=self.callbacks)
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
        self.fmu.newDiscreteStates()
        self.fmu.enterContinuousTimeMode()

    def states(self) -> np.ndarray:
        x = (ctypes.c_double * NX)()
        self.fmu.getContinuousStates(x, NX)
        return np.array(x)

    def set_states(self, x) -> None:
        self.fmu.setContinuousStates((ctypes.c_double * NX)(*x), NX)

    def derivatives(self) -> np.ndarray:
        dx = (ctypes.c_double * NX)()
        self.fmu.getDerivatives(dx, NX)
        return np.array(dx)

    def euler(self, steps: int, u: list[float], h: float = 1e-3) -> np.ndarray:
        """A few explicit Euler steps, the importer's integrator in its simplest form."""
        self.fmu.setReal([self.vr[f"qdd_cmd[{i + 1}]"] for i in range(N)], u)
        for k in range(steps):
            x = self.states() + h * self.derivatives()
            self.fmu.setTime((k + 1) * h)
            self.set_states(x)
            self.fmu.completedIntegratorStep()
        return self.states()


U = [0.5, -0.3, 0.2, 0.1, -0.4, 0.3, 0.2]


def test_states_derivatives_and_outputs(me_dir):
    inst = MeInstance(me_dir)
    x0, dx0 = inst.states(), inst.derivatives()
    q0 = inst.fmu.getReal([inst.vr[f"q[{i}]"] for i in range(1, N + 1)])
    np.testing.assert_array_equal(x0[7:7 + N], q0)  # the states are the outputs' source
    np.testing.assert_array_equal(dx0[7:7 + N], x0[7 + N:7 + 2 * N])  # q' = qd
    inst.fmu.setReal([inst.vr[f"qdd_cmd[{i + 1}]"] for i in range(N)], U)
    dx = inst.derivatives()
    np.testing.assert_array_equal(dx[7 + N:7 + 2 * N], U)  # acceleration mode: qd' = qdd_cmd
    np.testing.assert_array_equal(dx[7 + 2 * N:13 + 2 * N], 0)  # no external wrench: h' = 0
    # the derivative variables read the same numbers
    der = inst.fmu.getReal([inst.vr[f"der(x.qd[{i}])"] for i in range(1, N + 1)])
    np.testing.assert_array_equal(der, U)
    inst.fmu.freeInstance()


def test_quaternion_renormalized_at_completed_integrator_step(me_dir):
    inst = MeInstance(me_dir)
    x = inst.states()
    x[3:7] = np.array([0.9, 0.1, -0.2, 0.3]) * 1.01
    inst.set_states(x)
    assert np.linalg.norm(inst.states()[3:7]) == pytest.approx(1.01 * np.linalg.norm(
        [0.9, 0.1, -0.2, 0.3]), rel=1e-15)  # set as given
    inst.fmu.completedIntegratorStep()
    q = inst.states()[3:7]
    assert np.linalg.norm(q) == pytest.approx(1.0, abs=4e-16)
    np.testing.assert_allclose(q, x[3:7] / np.linalg.norm(x[3:7]), rtol=0, atol=4e-16)
    inst.fmu.freeInstance()


def test_instances_state_serialize_reset(me_dir):
    a, b = MeInstance(me_dir, "a"), MeInstance(me_dir, "b")
    start = a.states()
    a.euler(20, U)
    state = a.fmu.getFMUstate()
    blob = a.fmu.serializeFMUstate(state)
    after = a.euler(20, U)
    assert np.all(after[7:7 + N] != start[7:7 + N])
    b.euler(20, U)
    np.testing.assert_array_equal(b.euler(20, U), after)  # b shares nothing with a
    a.fmu.setFMUstate(state)
    np.testing.assert_array_equal(a.euler(20, U), after)
    restored = b.fmu.deSerializeFMUstate(blob)
    b.fmu.setFMUstate(restored)
    np.testing.assert_array_equal(b.euler(20, U), after)
    a.fmu.reset()
    a.fmu.setupExperiment(startTime=0.0)
    a.fmu.enterInitializationMode()
    a.fmu.exitInitializationMode()
    a.fmu.newDiscreteStates()
    a.fmu.enterContinuousTimeMode()
    np.testing.assert_array_equal(a.states(), start)
    for x in (a, b):
        x.fmu.freeInstance()


def test_bad_calls_are_errors_naming_what(me_dir):
    inst = MeInstance(me_dir)
    x = (ctypes.c_double * 5)()
    with pytest.raises(FMICallException):
        inst.fmu.getContinuousStates(x, 5)
    message = inst.log.messages()[-1]
    assert "nx is 5" in message and f"has {NX} continuous states" in message
    inst.fmu.reset()
    with pytest.raises(FMICallException):  # no derivatives before initialization
        inst.fmu.getDerivatives((ctypes.c_double * NX)(), NX)
    assert "illegal call sequence" in inst.log.messages()[-1]
    inst.fmu.freeInstance()
    md = read_model_description(str(me_dir))
    log = Log()
    callbacks = callbacks_for(log)
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=str(me_dir), modelIdentifier="plant",
                    instanceName="cs")  # instantiates as fmi2CoSimulation
    with pytest.raises(Exception):
        fmu.instantiate(callbacks=callbacks)
    assert "Model Exchange form" in log.messages()[-1]
