"""Each FMU for dist/ run alone with its own default inputs, as fmusim-style tools do (they stop
on the first warning), logs no warning and no error, its outputs stay finite, and it does what
its defaults make it do. The controllers' default inputs are the plant's initial state (q0, the
end-effector pose there, at rest) with the reference on it; with q = 0 (the stretched-out arm)
their Jacobian is singular and they warn at the first step.

Only the trajectory moves on its own: its default reference (the Table 4 shape, DESIGN §7)
leaves p0 along u from t = 0, its attitude held. Every other FMU's default inputs are an
equilibrium of it, and it must stay there, every output constant and its rates and errors zero:
the plant gets no command and starts at rest (with zero momentum and no input a free-floating
robot does not move); the controllers sit on their reference at rest (zero command, zero
errors); the adaptation sees s = 0 and no wrench (ahat stays at ahat0 = 0); the sensor passes
its zero inputs through (the identity by default).
"""

from __future__ import annotations

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from test_win64_wine import dist_names

STOP = 0.5  # s at the FMUs' 1 ms step


def ports(*names: str, n: int = 6, first: int = 1) -> list[str]:
    return [f"{name}[{i}]" for name in names for i in range(first, n + 1)]


#: Outputs that must be zero at every point of the default run (at rest, nothing to correct).
AT_REST = {
    "plant": [*ports("qd", n=7), *ports("ee.twist", "ee.acc", "base.twist", "ft.wrench",
                                        "momentum"), *ports("base.r", n=3), "kinetic_energy"],
    "controller": [*ports("qdd_cmd", n=7), *ports("s", "eta", "deta"), *ports("e_p", "e_o", n=3)],
    "adaptation": ports("ahat", n=10),
    "sensor": ports("ft.wrench", "ee.twist", "ee.acc"),
    "target": [*ports("target.twist", "handle.twist", "momentum"), "kinetic_energy"],
}
AT_REST["controller_gj"] = AT_REST["controller"]
#: The trajectory's outputs that move (position, linear velocity and acceleration).
MOVING = [*ports("ref.r", n=3), *ports("ref.twist", "ref.acc", n=3)]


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
    assert result["time"][-1] == pytest.approx(STOP)
    if name == "trajectory":
        assert_the_reference_moves(result, dist_fmu(name))
        return
    # An equilibrium: each FMU is memoryless on constant inputs or integrates a zero right-hand
    # side, so not even rounding moves an output.
    moved = [n for n in outputs if np.any(result[n] != result[n][0])]
    assert moved == [], f"{name} alone moves {moved[:5]}"
    assert set(AT_REST[name]) <= set(outputs), name
    nonzero = [n for n in AT_REST[name] if np.any(result[n] != 0.0)]
    assert nonzero == [], f"{name} alone is not at rest: {nonzero[:5]}"


def assert_the_reference_moves(result, fmu) -> None:
    """ref.r(t) = p0 + u A (1 - cos th) / 2, th = 2 pi n sigma(t/T) (DESIGN §7) with the FMU's
    default A, n, T and u; the attitude outputs stay constant."""
    shape = {"A", "n", "T", "u[1]", "u[2]", "u[3]"}
    start = {v.name: float(v.start) for v in read_model_description(str(fmu)).modelVariables
             if v.name in shape}
    t = result["time"] / start["T"]
    th = 2 * np.pi * start["n"] * (10 * t ** 3 - 15 * t ** 4 + 6 * t ** 5)
    u = np.array([start[f"u[{i}]"] for i in (1, 2, 3)])
    want = np.outer(start["A"] * (1 - np.cos(th)) / 2, u)
    got = np.column_stack([result[f"ref.r[{i}]"] - result[f"ref.r[{i}]"][0] for i in (1, 2, 3)])
    # Round-off: of the 0.6 m coordinates (1e-16 m) and of 1 - cos th (2e-16 times 0.15 m);
    # the displacement reached at STOP is 1.1e-6 m, seven decades above the tolerance.
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-13)
    assert np.linalg.norm(want[-1]) > 1e-6
    # Position, linear velocity and acceleration leave their initial values; the attitude, its
    # rates and accelerations do not.
    still = [n for n in MOVING if not abs(result[n][-1] - result[n][0]) > 1e-9]
    assert still == [], f"trajectory alone does not move {still}"
    turned = [n for n in result.dtype.names if n not in MOVING and n != "time"
              and np.any(result[n] != result[n][0])]
    assert turned == [], f"trajectory alone turns: {turned}"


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
