"""Plant in servo mode (DESIGN §4 mode 3): the joint velocity servo tau = K (qd_ref - qd), with
qd_ref the integral of the acceleration command."""

from __future__ import annotations

import numpy as np
from plant_harness import open_plant, smooth_rates

H = 1e-3
N = 600


def velocity_error(plant_fmu, gain: float) -> tuple[float, float]:
    """Max |qd - qd_ref| over 0.6 s of the smooth profile, and max |qd_ref|."""
    inst = open_plant(plant_fmu, {"actuation": 3, "servo.gain": gain})
    try:
        u, qd = inst.port(["qdd_cmd"]), inst.port(["qd"])
        qd_ref = np.zeros(7)  # qd0 = 0; the reference integrates the held command exactly
        err, peak = 0.0, 0.0
        for k in range(N):
            qdd = smooth_rates(k * H, amplitude=0.2)[1]
            u.set(qdd)
            inst.fmu.doStep(k * H, H)
            qd_ref = qd_ref + H * qdd
            err = max(err, np.abs(qd.get() - qd_ref).max())
            peak = max(peak, np.abs(qd_ref).max())
        return err, peak
    finally:
        inst.close()


def test_servo_tracks_and_its_error_shrinks_as_the_gain_grows(plant_fmu):
    low, peak = velocity_error(plant_fmu, 200.0)
    high, _ = velocity_error(plant_fmu, 2000.0)
    print(f"velocity error {low:.2e} (K = 200), {high:.2e} (K = 2000), peak rate {peak:.2e}")
    # The servo lags by ~ I_eff qdd / K (I_eff <= 40 kg m2 here, qdd <= 0.3 rad/s2): ten times
    # the gain, about a tenth of the error; a factor 4 leaves room for the start transient.
    assert high < low / 4
    assert high < 0.05 * peak  # it does track the commanded profile
    assert low > 1e-6  # and the error is a real servo lag, not a no-op
