"""Closed loop (issue 4) through the master (freefloat.master) on dist/freefloat.ssp: plant in
acceleration mode, the Table 4 trajectory (DESIGN §7), 20 s at 1 ms, a controller FMU given a
constant ahat (the adaptation FMU with law 0 holds ahat = ahat0).

Bounds are the issue's: with the true target the passivity law is exact but for the 1 ms
zero-order hold of qdd_cmd, so its position RMS (eq. 28) is small and O(h); without the target
it lies in the band of the continuous prototype (DESIGN §7: 0.0082 m, +-10 %); the generalized-
Jacobian baseline with the true model tracks to < 1 mm.
"""

from __future__ import annotations

import numpy as np
import pinmodel
import pytest

from freefloat.cosim.master import simulate
from freefloat.report.analysis import columns, rms_position_error

#: the true target as the constant estimate: law 0 (none) holds ahat = ahat0
TRUE_MODEL = ["adaptation.law=0"] + [f"adaptation.ahat0[{i + 1}]={float(v)!r}"
                                     for i, v in enumerate(pinmodel.TARGET_PI)]
ORDER_SECONDS = 12.0  # the step-order test's horizon (see there)


@pytest.fixture(scope="module")
def true_model_1ms(shared_run):
    return shared_run("NoAdaptation", overrides=TRUE_MODEL)


def test_true_target_tracks_within_50_micrometres(true_model_1ms):
    r = true_model_1ms.data
    assert r["time"][-1] == pytest.approx(20.0, abs=1e-12)
    assert true_model_1ms.parameters["plant.actuation"] == 1  # acceleration (Remark 1)
    np.testing.assert_array_equal(columns(r, "adaptation.ahat", 10),
                                  np.tile(pinmodel.TARGET_PI, (len(r), 1)))
    rms = rms_position_error(r)
    assert rms < 5e-5, rms
    # The attitude is held: the orientation error stays below 1e-6 (sin of half the angle).
    assert np.max(np.linalg.norm(columns(r, "controller.e_o", 3), axis=1)) < 1e-6
    # The motion did happen: p_d - p0 = u A (1 - cos theta) / 2 reaches A = 0.3 m, four times ...
    ee = columns(r, "plant.ee.r", 3)
    assert np.linalg.norm(ee - ee[0], axis=1).max() == pytest.approx(0.3, abs=1e-3)
    # ... and the pose stayed regular (DESIGN §7: cond(H_em) < 300 on this path).
    assert r["controller.cond"].max() < 300


def test_true_target_error_is_first_order_in_the_step(freefloat_ssp, true_model_1ms):
    """Halving the step roughly halves the RMS: the error comes from the 1 ms hold alone.
    Compared over the first ORDER_SECONDS (of the shared 1 ms run and a 0.5 ms run): in the
    first 4 s an error of ~7e-6 m that does not depend on the step dominates (ratio 1.02 at
    4 s, 1.62 at 8 s, 1.87 at 12 s and 1.88 at 20 s were measured)."""
    rms_1 = rms_position_error(true_model_1ms.data[:round(ORDER_SECONDS / 1e-3) + 1])
    half = simulate(freefloat_ssp, "NoAdaptation", stop=ORDER_SECONDS, step=0.5e-3,
                    overrides=TRUE_MODEL, record=["controller.e_p"])
    rms_half = rms_position_error(half.data)
    # O(h) gives a ratio of 2; higher-order terms and the different sample sets of eq. (28)
    # move it by a few percent. [1.6, 2.4] rejects O(1) (ratio 1) and O(h^2) (ratio 4).
    assert 1.6 < rms_1 / rms_half < 2.4, (rms_1, rms_half)


def test_without_target_model_rms_in_prototype_band(table4_run):
    r = table4_run("none")
    assert r.parameters["plant.actuation"] == 1
    rms = rms_position_error(r.data)
    assert 0.0075 <= rms <= 0.0090, rms


def test_generalized_jacobian_with_true_model_tracks_within_1mm(shared_run):
    r = shared_run("GeneralizedJacobian", overrides=TRUE_MODEL)
    rms = rms_position_error(r.data)
    assert rms < 1e-3, rms
    assert np.all(np.isfinite(columns(r.data, "controller.qdd_cmd", 7)))


def test_loop_with_gradient_adaptation_reaches_prototype_band(table4_run):
    """The adaptation path (eq. 23 closing the loop through ahat): DESIGN §7's prototype gave
    0.0037 m; +-10 % allows for the 1 ms hold."""
    r = table4_run("gradient")
    rms = rms_position_error(r.data)
    assert 0.0033 <= rms <= 0.0041, rms
    mass = r.data["adaptation.ahat[1]"]
    assert mass[0] == 0.0 and mass[-1] > 10.0  # ahat0 = 0; the mass estimate grew
