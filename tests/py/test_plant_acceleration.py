"""Plant in acceleration mode (DESIGN §4 mode 1): momentum conservation, base pose against an
independent Pinocchio integration, and independence of the communication step. That the
Pinocchio integration itself is converged is an oracle check: test_oracle_references.py."""

from __future__ import annotations

import numpy as np
import pytest
from plant_harness import (
    ALL_OUTPUTS,
    STATE_OUTPUTS,
    Oracle,
    initial_state,
    open_plant,
    rk4_zoh,
    rotation_angle,
    smooth_rates,
)

H = 1e-3


def run(plant_fmu, inputs: np.ndarray, h: float, outputs: list[str], params=None,
        repeat: int = 1) -> np.ndarray:
    """Steps the plant with qdd_cmd = inputs[k] held for `repeat` steps of h; records outputs
    at every input sample point (after the input is set), shape (N+1, n)."""
    inst = open_plant(plant_fmu, params)
    try:
        u, y = inst.port(["qdd_cmd"]), inst.port(outputs)
        rec = np.empty((len(inputs) + 1, len(y.names)))
        k_step = 0
        for k, qdd in enumerate(inputs):
            u.set(qdd)
            rec[k] = y.get()
            for _ in range(repeat):
                inst.fmu.doStep(k_step * h, h)
                k_step += 1
        rec[-1] = y.get()
        return rec
    finally:
        inst.close()


@pytest.fixture(scope="module")
def twenty_seconds(plant_fmu):
    """20 s of the smooth profile: the plant's state outputs and the RK4 Pinocchio oracle."""
    n = 20000
    qdd = np.array([smooth_rates(k * H)[1] for k in range(n)])
    fmu = run(plant_fmu, qdd, H, STATE_OUTPUTS + ["momentum"])
    oracle = Oracle()
    ref = rk4_zoh(oracle.rhs_acceleration, initial_state(), qdd, H)
    return qdd, fmu, ref, oracle


def test_total_momentum_stays_zero_for_20_s(twenty_seconds):
    _, fmu, _, oracle = twenty_seconds
    # The plant's own output, every 1 ms point of 20 s: the plant integrates the momentum
    # (h' = 0) and takes the base twist from it, so only rounding remains (|h| terms ~ 10).
    assert np.abs(fmu[:, 27:33]).max() < 1e-9
    # Independently: Pinocchio's momentum of the plant's output state (base pose and twist,
    # joint angles and rates) every 0.5 s.
    for y in oracle_rows(fmu[::500]):
        h = oracle.momentum(y)
        assert np.abs(h).max() < 1e-9, h


def oracle_rows(fmu_rows: np.ndarray) -> np.ndarray:
    """Plant output rows (base.r, base.quat, base.twist, q, qd, ...) in oracle state order."""
    return np.concatenate([fmu_rows[:, 0:7], fmu_rows[:, 13:20], fmu_rows[:, 7:13],
                           fmu_rows[:, 20:27]], axis=1)


def test_base_pose_matches_pinocchio_over_20_s(twenty_seconds):
    qdd, fmu, ref, _ = twenty_seconds
    y = oracle_rows(fmu)
    # Joints: the plant's closed form and RK4 are both exact for the piecewise-quadratic angles,
    # so only rounding differs (2e4 steps x ~1e-16 x |q| ~ 1e-11).
    assert np.abs(y[:, 7:14] - ref[:, 7:14]).max() < 1e-9
    assert np.abs(y[:, 20:27] - ref[:, 20:27]).max() < 1e-9
    base_err = np.abs(y[:, 0:3] - ref[:, 0:3]).max()
    angle_err = max(rotation_angle(a, b) for a, b in zip(y[::10, 3:7], ref[::10, 3:7]))
    twist_err = np.abs(y[:, 14:20] - ref[:, 14:20]).max()
    print(f"base position error {base_err:.2e} m, attitude {angle_err:.2e} rad, "
          f"twist {twist_err:.2e}")
    assert base_err < 1e-6, base_err
    assert angle_err < 1e-6, angle_err
    # The base twist: from the momentum (plant) and from vdot_b (oracle) agree as well.
    assert twist_err < 1e-6, twist_err
    # Not vacuous: the base does move (reaction to the arm) by far more than the tolerance.
    assert np.abs(ref[:, 0:3]).max() > 1e-3
    assert max(rotation_angle(ref[0, 3:7], r) for r in ref[::100, 3:7]) > 1e-2


def test_halving_the_communication_step_changes_nothing(plant_fmu):
    """The same input (held over 1 ms) stepped with h = 1 ms and with 2 x 0.5 ms: CVODE, not
    the step, sets the accuracy. 2 s, all outputs compared at the 1 ms points."""
    n = 2000
    qdd = np.array([smooth_rates(k * H)[1] for k in range(n)])
    a = run(plant_fmu, qdd, H, ALL_OUTPUTS)
    b = run(plant_fmu, qdd, H / 2, ALL_OUTPUTS, repeat=2)
    diff = np.abs(a - b).max(axis=0)
    print(f"largest change on halving the step: {diff.max():.2e}")
    # Each restart adds ~(internal steps ~8) x rtol x |x| (C++ test CvodeMethods); with the
    # default rtol = 1e-13 the 2000 or 4000 restarts stay below ~1e-9 (seen: 4e-10); 1e-8 is
    # the acceptance bound.
    assert diff.max() < 1e-8, diff.max()
    assert np.abs(a[-1] - a[0]).max() > 0.1  # the outputs do change over the 2 s
