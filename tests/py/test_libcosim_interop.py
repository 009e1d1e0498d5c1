"""Every .ssd variant of dist/freefloat.ssp runs in OSP libcosim (pip libcosimpy), which reads
the SSD itself, with the same step; its RMS error over 4 s is our master's to the few tenths of
a percent that libcosim's Jacobi stepping makes.

libcosim steps Jacobi: after all FMUs stepped to t_k it moves outputs to inputs, so the
plant integrates [t_k, t_k+1] with the command the controller computed from the state at
t_k-1, one step (1 ms) late. Measured here at 4 s (RMS, libcosim against ours): +0.17 % (none),
+0.18 % (gradient, generalized Jacobian), +1.45 % (composite), +1.49 % (composite filtered);
at 20 s see docs/other-tools.md. No FMU needs our Gauss–Seidel order to stay stable."""

from __future__ import annotations

import numpy as np
import pytest

from freefloat.report.analysis import columns, rms_position_error

VARIANTS = ["SystemStructure", "NoAdaptation", "Composite", "GeneralizedJacobian",
            "CompositeFiltered"]
STOP, STEP = 4.0, 1e-3
# Both masters compute the same models with the same step: what separates them is the one-step
# lag alone, a fixed difference (no noise, no tolerance of an iteration). The bounds are about
# twice the differences measured (module docstring): RMS 0.18 % -> 0.4 % and 1.49 % -> 3 %; the
# largest trace difference, as a fraction of the largest error, 0.26 % -> 0.6 % and
# 2.14 % -> 5 %. The composite laws lag more: their estimate feeds the command too.
RMS_BOUND = {"Composite": 0.03, "CompositeFiltered": 0.03}  # others: 0.004
TRACE_BOUND = {"Composite": 0.05, "CompositeFiltered": 0.05}  # others: 0.006


@pytest.mark.parametrize("variant", VARIANTS)
def test_libcosim_agrees_to_the_lag_it_makes(shared_run, shared_libcosim, variant: str):
    # the first STOP seconds of the session's shared 20 s run of this variant, and of its
    # shared libcosim run
    ours = shared_run(variant).data[:round(STOP / STEP) + 1]
    theirs = shared_libcosim(variant).data
    # Same communication points, t = 0 included.
    np.testing.assert_allclose(theirs["time"], ours["time"], rtol=0, atol=1e-12)
    a, b = rms_position_error(ours), rms_position_error(theirs)
    bound = RMS_BOUND.get(variant, 0.004)
    assert abs(b - a) < bound * a, f"{variant}: ours {a:.6g} m, libcosim {b:.6g} m"
    # The Jacobi delay is real but small: the traces differ, by far less than the error.
    diff = np.abs(columns(theirs, "controller.e_p", 3) - columns(ours, "controller.e_p", 3))
    largest = np.abs(columns(ours, "controller.e_p", 3)).max()
    assert 0 < diff.max() < TRACE_BOUND.get(variant, 0.006) * largest, variant
