"""The step-by-step master on dist/freefloat.ssp: a scenario equals the same changes made
between steps, and override, bias, reset and tunable parameters act as libcosim defines them."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation
from sspkit import Comp, ssd_text, write_ssp

from freefloat.cosim.master import Master, simulate
from freefloat.errors import FmuCallError, ScenarioError

STOP = 0.5  # s: 500 steps of 1 ms, long enough for every change to show in the outputs


def _table(r) -> np.ndarray:
    return r.data.view(np.float64).reshape(len(r.data), -1)


SCENARIO = {
    "description": "every kind of target: a free input, a connected output, a connected input "
                   "and a tunable parameter",
    "defaults": {"model": "plant"},
    "events": [
        {"time": 0.1, "variable": "base_wrench[1]", "action": "override", "value": 30.0},
        {"time": 0.1, "variable": "ft.wrench[2]", "action": "bias", "value": -2.5},
        {"time": 0.2, "model": "controller", "variable": "Lambda[1]", "action": "override",
         "value": 60.0},
        {"time": 0.25, "model": "adaptation", "variable": "s[1]", "action": "override",
         "value": 0.0},
        {"time": 0.3, "variable": "base_wrench[1]", "action": "reset"},
        {"time": 0.35, "model": "adaptation", "variable": "s[1]", "action": "reset"},
    ],
    "end": STOP,
}


def test_scenario_equals_the_same_changes_made_step_by_step(ssp: Path):
    by_file = simulate(ssp, "Composite", scenario=SCENARIO, progress=False)
    with Master(ssp, "Composite") as m:
        m.initialize(stop=STOP)
        m.step_until(0.1)
        m.set("plant.base_wrench[1]", 30.0)
        m.bias("plant.ft.wrench[2]", -2.5)
        m.step_until(0.2)
        m.set("controller.Lambda[1]", 60.0)
        m.step_until(0.25)
        m.set("adaptation.s[1]", 0.0)
        m.step_until(0.3)
        m.reset("plant.base_wrench[1]")
        m.step_until(0.35)
        m.reset("adaptation.s[1]")
        assert m.step_until(STOP) == STOP
        by_hand = m.result()
    assert by_file.data.dtype.names == by_hand.data.dtype.names
    # The changed columns follow the recorded outputs: consumers (of plant.ft.wrench[2]
    # whichever FMU reads it, and adaptation.s[1]), then free variables.
    changed = by_file.changed
    assert [c for c, _ in changed] == list(by_file.data.dtype.names[-4:])
    assert {p for _, p in changed[:2]} == {"plant.ft.wrench[2]", "controller.s[1]"}
    assert [c for c, p in changed[2:]] == ["plant.base_wrench[1]", "controller.Lambda[1]"]
    np.testing.assert_array_equal(_table(by_file), _table(by_hand))  # bit for bit
    # and the changes did change the run
    plain = simulate(ssp, "Composite", stop=STOP, progress=False)
    assert not np.array_equal(plain.data["plant.q[1]"], by_file.data["plant.q[1]"])


def test_override_then_reset_of_a_connected_input(ssp: Path):
    with Master(ssp, "Composite", record=["controller.qdd_cmd", "plant.ee.acc"]) as m:
        m.initialize(stop=0.3)
        m.step_until(0.1)
        m.set("plant.qdd_cmd[2]", 0.75)
        assert m.get("plant.qdd_cmd[2]") == 0.75              # what the consumer gets
        assert m.get("controller.qdd_cmd[2]") != 0.75         # what the producer gives
        m.step_until(0.2)
        m.reset("plant.qdd_cmd[2]")
        assert m.get("plant.qdd_cmd[2]") == m.get("controller.qdd_cmd[2]")
        m.step_until(0.3)
        d = m.result().data
    got, gave = d["plant.qdd_cmd[2]"], d["controller.qdd_cmd[2]"]
    assert np.all(got[100:200] == 0.75)
    np.testing.assert_array_equal(got[:100], gave[:100])
    np.testing.assert_array_equal(got[200:], gave[200:])  # the producer's value from 0.2 s on
    assert np.all(gave[100:200] != 0.75)


def test_bias_adds_exactly_to_what_the_consumer_gets(ssp: Path):
    sc = {"events": [{"time": 0.05, "model": "plant", "variable": "ft.wrench[3]",
                      "action": "bias", "value": 3.25}], "end": 0.2}
    r = simulate(ssp, "Composite", record=["plant.ft.wrench"], scenario=sc, progress=False)
    d = r.data
    [(consumer, producer)] = r.changed
    assert producer == "plant.ft.wrench[3]" and consumer.endswith("ft.wrench[3]")
    got, gave = d[consumer], d[producer]
    np.testing.assert_array_equal(got[:50], gave[:50])
    np.testing.assert_array_equal(got[50:], gave[50:] + 3.25)  # one addition, no other change


def test_tunable_parameter_acts_from_the_next_step(ssp: Path):
    record = ["controller.qdd_cmd", "plant.q"]
    plain = simulate(ssp, "NoAdaptation", stop=0.2, record=record, progress=False).data
    with Master(ssp, "NoAdaptation", record=record) as m:
        m.initialize(stop=0.2)
        m.step_until(0.1)
        m.set("controller.Lambda[1]", 200.0)
        assert m.get("controller.Lambda[1]") == 200.0
        m.step_until(0.2)
        d = m.result().data
    k = 100  # t = 0.1 s
    # the plant state at t_k is untouched; the command for the step from t_k uses the new gain
    np.testing.assert_array_equal(d["plant.q[1]"][:k + 1], plain["plant.q[1]"][:k + 1])
    cmd, cmd0 = d["controller.qdd_cmd[1]"], plain["controller.qdd_cmd[1]"]
    np.testing.assert_array_equal(cmd[:k], cmd0[:k])
    assert cmd[k] != cmd0[k]
    assert d["plant.q[1]"][k + 1] != plain["plant.q[1]"][k + 1]
    np.testing.assert_array_equal(d["controller.Lambda[1]"][:k], 20.0)
    np.testing.assert_array_equal(d["controller.Lambda[1]"][k:], 200.0)


def test_non_tunable_parameter_is_refused_after_initialization(ssp: Path):
    with Master(ssp, "NoAdaptation") as m:
        m.set("controller.k_null", 5.0)  # before initialization: a start value
        m.initialize(stop=0.01)
        assert m.get("controller.k_null") == 5.0
        m.step_until(0.005)
        with pytest.raises(ScenarioError) as err:
            m.set("controller.k_null", 2.0)
        assert str(err.value) == (
            "override controller.k_null at t=0.005 s: parameter 'k_null' of component "
            "'controller' is fixed, not tunable: it can only be set before initialization")
        m.step_until(0.01)  # the refusal changed nothing
        assert m.get("controller.k_null") == 5.0


def test_base_wrench_pulse_changes_linear_momentum_by_the_impulse(ssp: Path):
    f, t_on, t_off = np.array([40.0, -25.0, 10.0]), 0.1, 0.34
    events = []
    for i, fi in enumerate(f, 1):
        events += [{"time": t_on, "variable": f"base_wrench[{i}]", "action": "override",
                    "value": fi},
                   {"time": t_off, "variable": f"base_wrench[{i}]", "action": "reset"}]
    sc = {"defaults": {"model": "plant"}, "events": events, "end": 0.5}
    r = simulate(ssp, "Composite", record=["plant.momentum", "plant.base.quat"], scenario=sc,
                 progress=False)
    d, h = r.data, r.step
    k_on, k_off = round(t_on / h), round(t_off / h)
    p = np.column_stack([d[f"plant.momentum[{i}]"] for i in (1, 2, 3)])
    # The wrench acts in base axes: impulse = integral of R_b(t) f dt over [t_on, t_off],
    # R_b from the recorded attitude at each point, by Simpson's rule (an even number of steps).
    quat = np.column_stack([d[f"plant.base.quat[{i}]"] for i in (1, 2, 3, 4)])
    R = Rotation.from_quat(quat, scalar_first=True).as_matrix()  # world <- base
    world = np.einsum("kij,j->ki", R[k_on:k_off + 1], f)

    def simpson(w: np.ndarray, dt: float) -> np.ndarray:
        return dt / 3 * (w[0] + w[-1] + 4 * w[1:-1:2].sum(0) + 2 * w[2:-1:2].sum(0))

    impulse = simpson(world, h)
    dp = p[k_off] - p[k_on]
    # Tolerance: Simpson's error, estimated by Richardson from every second point,
    # |S_h - S_2h| / 15, taken 10 times; plus CVODE's on the momentum state: at most
    # rtol |p| + atol per step (1e-13 each, plant defaults) over the pulse's steps.
    n = k_off - k_on
    tol = 10 * np.abs(impulse - simpson(world[::2], 2 * h)).max() / 15 \
        + n * (1e-13 * np.abs(p).max() + 1e-13)
    assert tol < 1e-8  # a tolerance that still tests something: 1e-9 of the impulse
    np.testing.assert_allclose(dp, impulse, rtol=0, atol=tol)
    assert np.linalg.norm(impulse) > 0.99 * np.linalg.norm(f) * (t_off - t_on)
    # no external wrench before and after: the momentum is conserved (to the same tolerance)
    np.testing.assert_allclose(p[:k_on + 1], 0.0, atol=tol)
    np.testing.assert_allclose(p[k_off:] - p[k_off], 0.0, atol=tol)


def test_get_and_step_until_errors(ssp: Path):
    with Master(ssp, "NoAdaptation") as m:
        with pytest.raises(ScenarioError, match=r"^get plant.q\[1\]: the run is not initialized"):
            m.get("plant.q[1]")
        m.initialize(stop=0.01)
        assert m.time == 0.0
        assert m.step_until(0.0055) == 0.005  # whole steps: the last point not after t
        with pytest.raises(ScenarioError) as err:
            m.step_until(0.02)
        assert str(err.value) == ("step_until(0.02): t is outside the run from t=0.005 s "
                                  "(now) to 0.01 s (stop)")
        with pytest.raises(ScenarioError) as err:
            m.set("plant.momentum[1]", 1.0)
        assert str(err.value) == ("override plant.momentum[1] at t=0.005 s: output "
                                  "'plant.momentum[1]' "
                                  "feeds no input: a modifier on it would change nothing")
        with pytest.raises(ScenarioError, match="has no variable 'qq'"):
            m.set("plant.qq", 1.0)
        assert m.get("plant.kinetic_energy") >= 0.0  # an output no one consumes can be read


def test_a_bad_tunable_value_is_the_fmus_error_naming_it(ssp: Path):
    with Master(ssp, "NoAdaptation") as m:
        m.initialize(stop=0.01)
        m.step_until(0.002)
        with pytest.raises(FmuCallError) as err:
            m.set("controller.Lambda[4]", -1.0)
        assert str(err.value).startswith("fmi2GetReal: component 'controller' returned Error "
                                         "at t=0.002 s: ")
        assert str(err.value).endswith("parameter Lambda[4] = -1 must be finite and > 0")
        with pytest.raises(ScenarioError, match=r"^step_until\(0.01\): the run ended with an "
                                                r"error: fmi2GetReal: component 'controller'"):
            m.step_until(0.01)


def _probe_chain(tmp_path: Path, probe_fmu: Path) -> Path:
    """Probe FMUs (dx/dt = (k u - x)/tau, y = x + k u): a.y -> b.u, and b.x -> a.u through
    the LinearTransformation a.u = -0.5 b.x + 1."""
    io = [("u", "input", "m"), ("x", "output", "m"), ("y", "output", "m")]
    comps = [Comp("a", "fmi_probe.fmu", io, {"k": 3.0}), Comp("b", "fmi_probe.fmu", io, {})]
    lt = '<ssc:LinearTransformation factor="-0.5" offset="1"/>'
    ssd = ssd_text(comps, [("a", "y", "b", "u", ""), ("b", "x", "a", "u", lt)], stop=1.0)
    return write_ssp(tmp_path / "chain.ssp", ssd, {"fmi_probe.fmu": probe_fmu})


def test_modifiers_around_a_linear_transformation(tmp_path: Path, probe_fmu: Path):
    with Master(_probe_chain(tmp_path, probe_fmu)) as m:
        m.set("a.substeps", 3)  # Integer and Boolean parameters, before initialization
        m.set("a.clip", False)
        m.initialize(step=0.1)
        assert (m.get("a.substeps"), m.get("a.clip")) == (3, False)
        assert m.get("a.clip") is False
        m.step_until(0.3)
        bx = m.get("b.x")
        m.bias("b.x", 2.0)  # output modifier: before the transformation
        assert m.get("a.u") == -0.5 * (bx + 2.0) + 1.0
        m.set("a.u", 5.0)   # input modifier on the same transfer: after it, and it wins
        assert m.get("a.u") == 5.0
        assert m.get("a.y") == m.get("a.x") + 3.0 * 5.0  # fed through at the same point
        m.set("a.k", 4.0)   # tunable: the feedthrough output follows at once
        assert m.get("a.y") == m.get("a.x") + 4.0 * 5.0
        m.reset("a.u")
        assert m.get("a.u") == -0.5 * (bx + 2.0) + 1.0
        m.reset("b.x")
        m.reset("a.k")      # its start value, the binding's 3
        assert m.get("a.u") == -0.5 * bx + 1.0 and m.get("a.k") == 3.0
        m.step_until(1.0)
        r = m.result()
    assert r.changed == [("a.u", "b.x"), ("a.substeps", None), ("a.clip", None),
                         ("a.k", None)]
    # set to 4 and reset within the point t = 0.3: the row shows what the step from it used
    assert list(r.data["a.k"]) == [3.0] * 11
    assert list(r.data["a.substeps"]) == [3.0] * 11


def test_the_guides_scripted_scenario_example_runs(ssp: Path, capsys):
    text = (Path(__file__).resolve().parents[2] / "docs" / "scenarios.md").read_text()
    section = text[text.index("## Scripted scenarios"):]
    code = section[section.index("```python\n") + 10:section.index("```\n", 10)]
    assert len(code.strip().splitlines()) <= 12
    scope: dict = {}
    exec(code.replace('"dist/freefloat.ssp"', repr(str(ssp))), scope)  # noqa: S102
    r = scope["r"]
    assert r.stop == 10.0 and [p for _, p in r.changed] == ["plant.ft.wrench[3]", None]
    momentum = float(capsys.readouterr().out.split()[0])
    assert abs(momentum) == pytest.approx(5.0, rel=1e-3)  # 20 N x 0.25 s, base turned a little


def test_sensor_bias_step_equals_a_bias_on_the_plants_wrench(ssp: Path):
    # the sensor at its defaults is the identity plus ft.bias (tunable): a bias step of the
    # sensor and a bias modifier on the wrench it reads give the same run, bit for bit
    def run(model: str, variable: str, action: str) -> np.ndarray:
        sc = {"events": [{"time": 0.1, "model": model, "variable": variable,
                          "action": action, "value": 5.0}], "end": 0.3}
        return simulate(ssp, "Composite", record=["adaptation.ahat", "plant.q"], scenario=sc,
                        progress=False).data
    by_sensor = run("sensor", "ft.bias[1]", "override")
    by_modifier = run("plant", "ft.wrench[1]", "bias")
    for name in ("adaptation.ahat[1]", "adaptation.ahat[4]", "plant.q[1]"):
        np.testing.assert_array_equal(by_sensor[name], by_modifier[name])
    assert by_sensor["adaptation.ahat[1]"][-1] != simulate(
        ssp, "Composite", stop=0.3, record=["adaptation.ahat"], progress=False
    ).data["adaptation.ahat[1]"][-1]
