"""Plant in torque mode (DESIGN §4 mode 2): conservation with tau = 0, and forward dynamics
against Pinocchio's ABA integrated by scipy."""

from __future__ import annotations

import numpy as np
import pytest
from plant_harness import STATE_OUTPUTS, Oracle, initial_state, ivp_zoh, open_plant

H = 1e-3
QD0 = 0.2 * np.sin(1.0 + np.arange(7))
TWIST0 = np.array([0.02, -0.01, 0.015, 0.01, -0.02, 0.01])


def oracle_rows(rows: np.ndarray) -> np.ndarray:
    """(base.r, base.quat, base.twist, q, qd) rows in the oracle's order (p, quat, q, v_b, qd)."""
    return np.concatenate([rows[:, 0:7], rows[:, 13:20], rows[:, 7:13], rows[:, 20:27]], axis=1)


def test_energy_and_momentum_are_conserved_for_10_s(plant_fmu):
    inst = open_plant(plant_fmu, {"actuation": 2, "qd0": QD0, "base.twist0": TWIST0})
    try:
        out = inst.port(["kinetic_energy", "momentum"] + STATE_OUTPUTS)
        first = out.get().copy()
        n = 10000
        for k in range(n):
            inst.fmu.doStep(k * H, H)
        last = out.get().copy()
    finally:
        inst.close()
    e0, e1 = first[0], last[0]
    h0, h1 = first[1:7], last[1:7]
    # Free motion: the joints swing by ~0.2 rad/s x 10 s, far from a still system.
    assert np.abs(last[7 + 13:7 + 20] - first[7 + 13:7 + 20]).max() > 0.5
    assert e0 > 0.1
    print(f"kinetic energy drift {abs(e1 - e0) / e0:.2e}, momentum drift "
          f"{np.abs(h1 - h0).max() / np.abs(h0).max():.2e}")
    assert abs(e1 - e0) < 1e-8 * e0
    assert np.abs(h1 - h0).max() < 1e-8 * np.abs(h0).max()
    # Independently of the plant's own outputs: Pinocchio's momentum and energy of the final
    # state equal those of the initial parameters.
    oracle = Oracle()
    y0 = initial_state(qd0=QD0, twist0=TWIST0)
    y1 = oracle_rows(last[None, 7:])[0]
    assert np.abs(oracle.momentum(y1) - oracle.momentum(y0)).max() < 1e-8 * np.abs(h0).max()
    assert abs(kinetic(oracle, y1) - kinetic(oracle, y0)) < 1e-8 * e0


def kinetic(oracle: Oracle, y: np.ndarray) -> float:
    import pinocchio as pin
    return float(pin.computeKineticEnergy(oracle.model, oracle.data, oracle.pin_q(y), y[14:27]))


def torque_profile(t: float, joints: int = 7) -> np.ndarray:
    i = np.arange(joints)
    return 0.3 * np.sin(0.8 * (1.0 + 0.2 * i) * t + i)


@pytest.mark.parametrize("base_wrench", [np.zeros(6), np.array([2.0, -1.0, 0.5, 0.3, 0.2, -0.4])],
                         ids=["free-floating", "free-flying"])
def test_trajectory_matches_pinocchio_forward_dynamics(plant_fmu, base_wrench):
    """1 s; the torque is held over 10 ms segments (10 plant steps each), so that scipy's DOP853
    (rtol 1e-12) integrates the very same piecewise-constant input segment by segment."""
    seg, n_seg = 10, 100
    taus = np.array([np.concatenate([base_wrench, torque_profile(j * seg * H)])
                     for j in range(n_seg)])
    inst = open_plant(plant_fmu, {"actuation": 2, "qd0": QD0, "base.twist0": TWIST0})
    try:
        u_tau, u_wrench = inst.port(["tau"]), inst.port(["base_wrench"])
        y = inst.port(STATE_OUTPUTS)
        rows = [y.get().copy()]
        for j, tau in enumerate(taus):
            u_wrench.set(tau[:6])
            u_tau.set(tau[6:])
            for i in range(seg):
                inst.fmu.doStep((j * seg + i) * H, H)
            rows.append(y.get().copy())
    finally:
        inst.close()
    fmu = oracle_rows(np.array(rows))
    ref = ivp_zoh(Oracle().rhs_torque, initial_state(qd0=QD0, twist0=TWIST0), taus, seg * H)
    err = np.abs(fmu - ref).max(axis=0)
    print(f"max error: joints {err[7:14].max():.2e} rad, rates {err[20:27].max():.2e} rad/s, "
          f"base {err[0:3].max():.2e} m")
    # The bound; CVODE (rtol 1e-13 per restarted step) and DOP853 (1e-12) both sit
    # orders of magnitude below it.
    assert err.max() < 1e-6
    assert np.abs(ref[-1, 20:27] - ref[0, 20:27]).max() > 0.05  # the torques do act
