"""Oracle checks, not product tests: DESIGN §3's maths against Pinocchio 4.1 alone. They call
no project code (no FMU, no dynamics core, no freefloat), so a failure here means DESIGN or the
oracle is wrong, not the product; they exist because the product tests (test_dynamics_pinocchio.py,
the controller and adaptation tests) lean on these facts: the true target pi of DESIGN §3 is
Pinocchio's for the Table 3 body, the target enters H' and C' only through H_e and c_e, and the
controller's C_t(nu, ahat) is an equally valid factorization of the target's Coriolis block as
Pinocchio's.

Marked `oracle` (pyproject.toml): `pytest -m "not oracle"` counts the product tests alone.
Tolerances as in test_dynamics_pinocchio.py (1e-9 of the scale, rounding is ~1e-14).
"""

from __future__ import annotations

import numpy as np
import pinmodel as pm
import pinocchio as pin
import pytest
from test_dynamics_pinocchio import (
    FID,
    RTOL,
    SAMPLES,
    cross_force,
    cross_motion,
    inertia_matrix,
    pin_q,
    random_pi,
    relerr,
)

pytestmark = pytest.mark.oracle


def test_target_parameters_of_design():
    """The true target pi of DESIGN §3 from mass, CoM and inertia about the CoM (Pinocchio)."""
    ref = pin.Inertia(pm.TARGET_MASS, np.array(pm.TARGET_COM), pm.TARGET_INERTIA)
    assert relerr(pm.pin_to_pi(ref.toDynamicParameters()), pm.TARGET_PI) < 1e-15


def target_increments(pi, x, v):
    """(dH', dC', nu): Pinocchio's H', C' with the payload pi minus those of the robot alone."""
    with_t, robot = pm.build_model(True, pi), pm.build_model(False)
    _, _, hp1, cp1 = pm.inverted_chain(with_t, with_t.createData(), pin_q(x), v)
    _, _, hp0, cp0 = pm.inverted_chain(robot, robot.createData(), pin_q(x), v)
    data = robot.createData()
    pin.forwardKinematics(robot, data, pin_q(x), v)
    pin.updateFramePlacements(robot, data)
    nu = pin.getFrameVelocity(robot, data, FID, pin.LOCAL).vector
    return hp1 - hp0, cp1 - cp0, nu


def test_target_enters_only_H_e_and_c_e():
    """DESIGN §3: the target adds M_t(pi) to H_e, and something to c_e only (Pinocchio oracle).

    The increments are differences of O(300) quantities, so the absolute tolerance is
    RTOL times that scale.
    """
    rng = np.random.default_rng(300)
    for x, v in SAMPLES[:20]:
        pi = random_pi(rng)
        dh, dc, nu = target_increments(pi, x, v)
        scale = 1e3
        assert np.max(np.abs(dh[:6, :6] - inertia_matrix(pi))) < RTOL * scale
        assert np.max(np.abs(dh[6:, :])) < RTOL * scale and np.max(np.abs(dh[:, 6:])) < RTOL * scale
        assert np.max(np.abs(dc[6:, :])) < RTOL * scale and np.max(np.abs(dc[:, 6:])) < RTOL * scale
        mt = inertia_matrix(pi)
        # c' products: the target's Coriolis/centrifugal wrench is nu x* M_t nu in both forms
        assert np.max(np.abs(dc[:6, :6] @ nu - cross_force(nu) @ mt @ nu)) < RTOL * scale


def test_pinocchio_target_block_is_not_C_t_but_differs_by_N_with_N_nu_zero():
    """Pinocchio's per-body factorization gives, in ee coordinates (where the target's Jacobian
    is [1 0] and constant), C_pin = 1/2 C_t + 1/2 [M_t nu]x̄, with [f]x̄ m = m x* f; so
    N = C_t - C_pin = 1/2 (C_t - [M_t nu]x̄) is not zero but N nu = 0, and both are skew.
    The controller's c_e,robot + C_t(nu, ahat) is therefore an equally valid factorization."""
    rng = np.random.default_rng(301)
    smallest_n = np.inf
    for x, v in SAMPLES[:20]:
        pi = random_pi(rng)
        _, dc, nu = target_increments(pi, x, v)
        mt = inertia_matrix(pi)
        c_t = cross_force(nu) @ mt + mt @ cross_motion(nu)
        h = mt @ nu
        bar = np.zeros((6, 6))  # [h]x̄ : m -> m x* h
        bar[:3, 3:] = -pin.skew(h[:3])
        bar[3:, :3] = -pin.skew(h[:3])
        bar[3:, 3:] = -pin.skew(h[3:])
        c_pin = dc[:6, :6]
        assert np.max(np.abs(c_pin - 0.5 * (c_t + bar))) < RTOL * 1e3
        n = c_t - c_pin
        assert np.max(np.abs(n @ nu)) < RTOL * 1e3
        assert np.max(np.abs(c_pin + c_pin.T)) < RTOL * 1e3
        smallest_n = min(smallest_n, np.max(np.abs(n)) / np.max(np.abs(c_t)))
    # N is of the order of C_t itself, far above rounding: the two factorizations differ.
    assert smallest_n > 1e-3
