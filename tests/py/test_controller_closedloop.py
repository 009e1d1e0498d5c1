"""Closed loop (issue 4): plant in acceleration mode, the Table 4 trajectory (DESIGN §7), 20 s at
1 ms, a controller FMU with a constant ahat and no adaptation (tests/py/loop.py).

Bounds are the issue's: with the true target the passivity law is exact but for the 1 ms
zero-order hold of qdd_cmd, so its position RMS (eq. 28) is small and O(h); without the target
it lies in the band of the continuous prototype (DESIGN §7: 0.0082 m, +-10 %); the generalized-
Jacobian baseline with the true model tracks to < 1 mm.
"""

from __future__ import annotations

import numpy as np
import pinmodel
import pytest
from loop import position_rms, run_loop

PLANT = {"actuation": 1}  # acceleration (the chapter's Remark 1)


def run(dist_dir, controller: str, ahat, h: float = 1e-3):
    for name in ("plant", controller, "trajectory"):
        assert (dist_dir / f"{name}.fmu").is_file(), f"{name}.fmu missing: run `make build`"
    return run_loop(dist_dir / "plant.fmu", dist_dir / f"{controller}.fmu",
                    dist_dir / "trajectory.fmu",
                    params={"plant": PLANT, "controller": {"ahat": list(ahat)}},
                    t_stop=20.0, h=h)


@pytest.fixture(scope="module")
def true_model_1ms(dist_dir):
    return run(dist_dir, "controller", pinmodel.TARGET_PI, 1e-3)


def test_true_target_tracks_within_50_micrometres(true_model_1ms):
    r = true_model_1ms
    assert r["time"][-1] == pytest.approx(20.0, abs=1e-12)
    rms = position_rms(r)
    assert rms < 5e-5, rms
    # The attitude is held: the orientation error stays below 1e-6 (sin of half the angle).
    assert np.max(np.linalg.norm(r["controller.e_o"], axis=1)) < 1e-6
    # The motion did happen: p_d - p0 = u A (1 - cos theta) / 2 reaches A = 0.3 m, four times ...
    travel = np.linalg.norm(r["plant.ee.r"] - r["plant.ee.r"][0], axis=1)
    assert travel.max() == pytest.approx(0.3, abs=1e-3)
    # ... and the pose stayed regular (DESIGN §7: cond(H_em) < 300 on this path).
    assert r["controller.cond"].max() < 300


def test_true_target_error_is_first_order_in_the_step(dist_dir, true_model_1ms):
    """Halving the step roughly halves the RMS: the error comes from the 1 ms hold alone."""
    rms_1 = position_rms(true_model_1ms)
    rms_half = position_rms(run(dist_dir, "controller", pinmodel.TARGET_PI, 0.5e-3))
    # O(h) gives a ratio of 2; higher-order terms and the different sample sets of eq. (28)
    # move it by a few percent. [1.6, 2.4] rejects O(1) (ratio 1) and O(h^2) (ratio 4).
    assert 1.6 < rms_1 / rms_half < 2.4, (rms_1, rms_half)


def test_without_target_model_rms_in_prototype_band(dist_dir):
    r = run(dist_dir, "controller", np.zeros(10))
    rms = position_rms(r)
    assert 0.0075 <= rms <= 0.0090, rms


def test_generalized_jacobian_with_true_model_tracks_within_1mm(dist_dir):
    r = run(dist_dir, "controller_gj", pinmodel.TARGET_PI)
    rms = position_rms(r)
    assert rms < 1e-3, rms
    assert np.all(np.isfinite(r["controller.qdd_cmd"]))


def test_loop_with_gradient_adaptation_reaches_prototype_band(dist_dir):
    """The harness's adaptation path (eq. 23 closing the loop through ahat): DESIGN §7's
    prototype gave 0.0037 m; +-10 % allows for the 1 ms hold."""
    assert (dist_dir / "adaptation.fmu").is_file(), "adaptation.fmu missing: run `make build`"
    r = run_loop(dist_dir / "plant.fmu", dist_dir / "controller.fmu", dist_dir / "trajectory.fmu",
                 dist_dir / "adaptation.fmu",
                 params={"plant": PLANT, "adaptation": {"law": 1}}, t_stop=20.0, h=1e-3)
    rms = position_rms(r)
    assert 0.0033 <= rms <= 0.0041, rms
    ahat = r["adaptation.ahat"]
    assert ahat[0, 0] == 0.0 and ahat[-1, 0] > 10.0  # ahat0 = 0; the mass estimate grew
