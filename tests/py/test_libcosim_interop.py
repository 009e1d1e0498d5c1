"""Every .ssd variant of dist/freefloat.ssp runs in OSP libcosim (pip libcosimpy), which reads
the SSD itself, with the same step; its RMS error is within 10 % of our master's.

libcosim steps Jacobi: after all FMUs stepped to t_k it moves outputs to inputs, so the
plant integrates [t_k, t_k+1] with the command the controller computed from the state at
t_k-1, one step (1 ms) late. Measured here at 4 s: +0.07 % (gradient), +1 % (composite); at
20 s see README. No FMU needs our Gauss–Seidel order to stay stable."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from interop import run_libcosim

from freefloat.cosim.master import simulate
from freefloat.report.analysis import columns, rms_position_error

VARIANTS = ["SystemStructure", "NoAdaptation", "Composite", "GeneralizedJacobian",
            "CompositeFiltered"]
E_P = ["controller.e_p[1]", "controller.e_p[2]", "controller.e_p[3]"]
STOP, STEP = 4.0, 1e-3


@pytest.mark.parametrize("variant", VARIANTS)
def test_libcosim_agrees_within_10_percent(freefloat_ssp: Path, shared_run, variant: str):
    ssp = freefloat_ssp
    if variant == "GeneralizedJacobian":
        ours = simulate(ssp, variant, stop=STOP, step=STEP, record=["controller.e_p"]).data
    else:  # the first STOP seconds of the session's shared 20 s run of this variant
        ours = shared_run(variant).data[:round(STOP / STEP) + 1]
    theirs = run_libcosim(ssp, variant, STOP, STEP, E_P).data
    # Same communication points, t = 0 included.
    np.testing.assert_allclose(theirs["time"], ours["time"], rtol=0, atol=1e-12)
    a, b = rms_position_error(ours), rms_position_error(theirs)
    assert abs(b - a) < 0.10 * a, f"{variant}: ours {a:.6g} m, libcosim {b:.6g} m"
    # The Jacobi delay is real but small: the traces differ, by far less than the error.
    diff = np.abs(columns(theirs, "controller.e_p", 3) - columns(ours, "controller.e_p", 3))
    assert 0 < diff.max() < 0.1 * np.abs(columns(ours, "controller.e_p", 3)).max()
