"""The wrist F/T sensor (DESIGN §4): f = W(nu, a_e) pi_true, against Pinocchio's
bodyRegressor (the true wrench; sensor.fmu adds the measurement effects)."""

from __future__ import annotations

import numpy as np
import pinmodel as pm
import pinocchio as pin
from plant_harness import STATE_OUTPUTS, Oracle, open_plant, smooth_rates

H = 1e-3
SAMPLED = STATE_OUTPUTS + ["ee.twist", "ee.acc", "ft.wrench"]


def to_oracle(row: np.ndarray) -> np.ndarray:
    return np.concatenate([row[0:7], row[13:20], row[7:13], row[20:27]])


def check_against_pinocchio(oracle: Oracle, row: np.ndarray, vdot_of) -> None:
    """ft.wrench, ee.twist, ee.acc of one sampled row against Pinocchio at the same state."""
    y = to_oracle(row)
    nu, acc = oracle.ee_motion(y, vdot_of(y))
    f = pin.bodyRegressor(pin.Motion(nu), pin.Motion(acc)) @ pm.pi_to_pin(pm.TARGET_PI)
    twist, ee_acc, ft = row[27:33], row[33:39], row[39:45]
    # Same functions of the same double inputs, different rounding (~1e-14 relative).
    assert np.linalg.norm(twist - nu) <= 1e-9 * np.linalg.norm(nu)
    assert np.linalg.norm(ee_acc - acc) <= 1e-9 * np.linalg.norm(acc)
    assert np.linalg.norm(ft - f) <= 1e-9 * np.linalg.norm(f), (ft, f)


def test_ft_is_the_body_regressor_times_the_true_target_in_acceleration_mode(plant_fmu):
    oracle = Oracle()
    inst = open_plant(plant_fmu)
    try:
        u, y = inst.port(["qdd_cmd"]), inst.port(SAMPLED)
        for k in range(1000):
            qdd = smooth_rates(k * H, amplitude=0.3)[1]
            u.set(qdd)  # ee.acc and ft.wrench follow the input just set (feedthrough)
            if k % 20 == 0:
                row = y.get().copy()
                check_against_pinocchio(oracle, row, lambda yy, qdd=qdd: np.concatenate(
                    [oracle.base_acceleration(oracle.pin_q(yy), yy[14:27], qdd), qdd]))
            inst.fmu.doStep(k * H, H)
    finally:
        inst.close()


def test_ft_is_the_body_regressor_times_the_true_target_in_torque_mode(plant_fmu):
    oracle = Oracle()
    inst = open_plant(plant_fmu, {"actuation": 2, "qd0": 0.1 * np.cos(np.arange(7))})
    try:
        u_tau, u_w, y = inst.port(["tau"]), inst.port(["base_wrench"]), inst.port(SAMPLED)
        wrench = np.array([1.0, -2.0, 0.5, 0.3, -0.2, 0.1])
        u_w.set(wrench)
        for k in range(500):
            tau = 0.5 * np.sin(0.01 * k + np.arange(7))
            u_tau.set(tau)
            if k % 25 == 0:
                row = y.get().copy()
                full = np.concatenate([wrench, tau])
                check_against_pinocchio(oracle, row, lambda yy, full=full: pin.aba(
                    oracle.model, oracle.data, oracle.pin_q(yy), yy[14:27], full).copy())
            inst.fmu.doStep(k * H, H)
    finally:
        inst.close()
