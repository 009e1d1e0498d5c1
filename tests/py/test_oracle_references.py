"""Oracle checks, not product tests: the references that FMU tests compare with, checked against
independent routes to the same numbers. They call no project code (no FMU, no freefloat), so a
failure here means a reference is wrong, not the product; they exist so that a product test's
agreement with its reference means something.

- test_adaptation_fmu.py's M_t(pi) and W are Pinocchio's (Inertia, bodyRegressor) for a physical
  body, and its spectral solution of the composite law equals scipy's expm of the augmented
  system;
- test_plant_acceleration.py's RK4 integration of the Pinocchio model (plant_harness.Oracle) is
  converged far below the 1e-6 the plant is held to.

Marked `oracle` (pyproject.toml): `pytest -m "not oracle"` counts the product tests alone.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from plant_harness import Oracle, initial_state, rk4_zoh, smooth_rates
from test_adaptation_fmu import (
    GAMMA_INV,
    PI_TRUE,
    PIN,
    exact_composite,
    expm_composite,
    random_inputs,
    regressor_w,
    spatial_inertia,
)

pytestmark = pytest.mark.oracle

H = 1e-3  # s: the plant tests' communication step


def test_pinocchio_agrees_with_the_numpy_spatial_inertia():
    # The reference's M_t must be Pinocchio's for a physical body, else the oracle is wrong.
    inertia = pin.Inertia.Random()
    pi = inertia.toDynamicParameters()[PIN]
    np.testing.assert_allclose(spatial_inertia(pi), inertia.matrix(), atol=1e-14)
    # W pi = M_t a + nu x* M_t nu (DESIGN §3) with W from bodyRegressor in our order
    rng = np.random.default_rng(3)
    nu, a = rng.standard_normal((2, 6))
    M = spatial_inertia(pi)
    expected = M @ a + pin.Motion(nu).cross(pin.Force(M @ nu)).vector
    np.testing.assert_allclose(regressor_w(nu, a) @ pi, expected, atol=1e-12)


def test_composite_reference_routes_agree():
    u = random_inputs(11)
    x0 = 0.3 * PI_TRUE
    R = np.full(6, 0.5)
    np.testing.assert_allclose(exact_composite(x0, GAMMA_INV, R, u, 1e-2),
                               expm_composite(x0, GAMMA_INV, R, u, 1e-2), rtol=0, atol=1e-11)


def test_plant_rk4_oracle_is_converged():
    """RK4 with one step per 1 ms input sample against half steps, over 1 s: the oracle's own
    error is far below the 1e-6 the plant is held to (RK4: error ~ h^4)."""
    n = 1000
    qdd = np.array([smooth_rates(k * H)[1] for k in range(n)])
    oracle = Oracle()
    a = rk4_zoh(oracle.rhs_acceleration, initial_state(), qdd, H)
    b = rk4_zoh(oracle.rhs_acceleration, initial_state(), qdd, H, substeps=2)
    assert np.abs(a - b).max() < 1e-10
