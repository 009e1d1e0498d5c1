"""Ecos (pip ecospy) and the FMI 3.0 FMUs (DESIGN §19): Ecos loads FMI 3.0 co-simulation FMUs
but reads and connects scalar variables only (an FMI 3.0 array it reads as one value, which
our FMUs refuse: nValues 1 for a variable of 3). So it runs an FMU alone, or wired by scalars,
and what it reads of the scalar outputs is what fmpy reads of the FMI 2.0 form. The closed loop
cannot run there: its ports q, qd, qdd_cmd, ee.r, ... are arrays in FMI 3.0 (docs/fmi3.md)."""

from __future__ import annotations

import numpy as np
import pytest
from fmpy import simulate_fmu
from interop import ecos_scratch

STEPS, H = 200, 1e-3
CASES = {"trajectory": ["ref.twist[1]", "ref.twist[6]", "ref.acc[1]", "ref.acc[4]"],
         "sensor": ["ft.wrench[1]", "ee.twist[1]", "ee.acc[1]"]}


def ecos_outputs(fmu, name: str, outputs: list[str]) -> np.ndarray:
    import ecospy
    with ecos_scratch():
        structure = ecospy.EcosSimulationStructure()
        structure.add_model(name, str(fmu))
        sim = ecospy.EcosSimulation(step_size=H, structure=structure)
        try:
            assert sim.init(0, None), ecospy.EcosLib.get_last_error()
            rows = []
            for _ in range(STEPS):
                sim.step(1)
                rows.append([sim.get_real(f"{name}::{o}") for o in outputs])
            assert abs(sim.get_time() - STEPS * H) < H / 2
            sim.terminate()
        finally:
            sim.free()
    return np.array(rows)


@pytest.mark.parametrize("name", sorted(CASES))
def test_ecos_runs_the_fmi3_fmu_alone_as_fmpy_runs_its_fmi2_form(name, dist_dir, dist_fmu):
    """Tolerance: Ecos's clock sums its steps, fmpy's is t0 + k h; after 200 steps the two
    differ by at most 200 rounding errors of 0.2 s (~5e-15 s), which moves an output by
    |d output / dt| 5e-15: below 1e-12 of these outputs' scale (1e-9 relative is far above)."""
    outputs = CASES[name]
    theirs = ecos_outputs(dist_dir / "fmi3" / f"{name}.fmu", name, outputs)
    ours = simulate_fmu(str(dist_fmu(name)), stop_time=STEPS * H, output_interval=H)
    for k, o in enumerate(outputs):
        np.testing.assert_allclose(theirs[:, k], ours[o][1:], rtol=1e-9, atol=1e-15, err_msg=o)
    if name == "trajectory":
        assert np.ptp(theirs[:, 0]) > 0  # the reference moves: a comparison of motion
