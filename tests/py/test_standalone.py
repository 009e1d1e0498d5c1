"""Each FMU for dist/ run alone with its own default inputs, as fmusim-style tools do (they stop
on the first warning), logs no warning and no error, and its outputs stay finite. The
controllers' default inputs are the plant's initial state (q0, the end-effector pose there, at
rest) with the reference on it; with q = 0 (the stretched-out arm) their Jacobian is singular
and they warn at the first step.
"""

from __future__ import annotations

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from test_win64_wine import dist_names

STOP = 0.5  # s at the FMUs' 1 ms step: long enough for every FMU to leave its initial point


@pytest.mark.parametrize("name", dist_names())
def test_alone_with_default_inputs_logs_nothing(name, dist_fmu):
    messages = []

    def logger(env, instance, status, category, message):
        if status != 0:  # fmi2OK
            messages.append((status, message.decode(errors="replace")))

    result = simulate_fmu(str(dist_fmu(name)), stop_time=STOP, output_interval=1e-3,
                          logger=logger, debug_logging=True)
    assert messages == [], f"{name} alone logs {messages[:3]}"
    outputs = [n for n in result.dtype.names if n != "time"]
    assert outputs and all(np.isfinite(result[n]).all() for n in outputs), name


@pytest.mark.parametrize("controller", ["controller", "controller_gj"])
def test_controller_default_inputs_are_the_plant_initial_state(controller, dist_fmu):
    plant = simulate_fmu(str(dist_fmu("plant")), stop_time=1e-3, output_interval=1e-3)
    ctrl = read_model_description(str(dist_fmu(controller)))
    starts = {v.name: float(v.start) for v in ctrl.modelVariables if v.causality == "input"}
    for port in ("q", "ee.r", "ee.quat"):
        names = sorted((n for n in starts if n.startswith(port + "[")),
                       key=lambda n: int(n[n.index("[") + 1:-1]))
        assert names, port
        want = np.array([plant[n][0] for n in names])
        got = np.array([starts[n] for n in names])
        # The start values are written with the shortest exact text of the same doubles the
        # plant computes from its defaults: equal to round-off of the kinematics (1e-12 m).
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-12, err_msg=f"{controller}.{port}")
    for port in ("r", "quat"):
        for i in range(1, 4 if port == "r" else 5):
            assert starts[f"ref.{port}[{i}]"] == starts[f"ee.{port}[{i}]"], (port, i)
