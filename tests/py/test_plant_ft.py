"""The wrist F/T sensor (DESIGN §4): f = W(nu, a_e) pi_true, against Pinocchio's
bodyRegressor, and its seeded Gaussian noise."""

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


def noise_samples(plant_fmu, n: int, seed: int, std=(0.5, 0.05)) -> np.ndarray:
    """ft.wrench at rest (noise-free value 0) over n steps."""
    inst = open_plant(plant_fmu, {"ft.noise.force_std": std[0], "ft.noise.torque_std": std[1],
                                  "ft.noise.seed": seed})
    try:
        ft = inst.port(["ft.wrench"])
        out = np.empty((n, 6))
        for k in range(n):
            out[k] = ft.get()
            np.testing.assert_array_equal(ft.get(), out[k])  # one sample per step
            inst.fmu.doStep(k * H, H)
        return out
    finally:
        inst.close()


def test_noise_has_the_given_std_and_is_white(plant_fmu):
    n = 4000
    x = noise_samples(plant_fmu, n, seed=11)
    std = np.array([0.5] * 3 + [0.05] * 3)
    z = x / std
    # n = 4000 standard normals per channel: the mean has std 1/sqrt(n) = 0.016, the sample
    # std sqrt(1/(2n)) = 0.011 and a correlation 1/sqrt(n) = 0.016; 5-sigma bounds.
    assert np.abs(z.mean(axis=0)).max() < 5 * 0.016
    assert np.abs(z.std(axis=0) - 1.0).max() < 5 * 0.011
    corr = np.corrcoef(np.column_stack([z[1:], z[:-1]]).T)
    assert np.abs(corr - np.eye(12)).max() < 5 * 0.016  # across channels and one step apart


def test_noise_is_reproducible_from_its_seed(plant_fmu):
    a = noise_samples(plant_fmu, 50, seed=3)
    b = noise_samples(plant_fmu, 50, seed=3)
    c = noise_samples(plant_fmu, 50, seed=4)
    np.testing.assert_array_equal(a, b)
    assert np.abs(a - c).min() > 0.0
    off = noise_samples(plant_fmu, 5, seed=3, std=(0.0, 0.0))
    assert np.abs(off).max() == 0.0
