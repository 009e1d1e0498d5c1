"""The Table 4 scenario of DESIGN §7 in closed loop (plant, controller, trajectory, adaptation;
1 ms, 20 s, acceleration actuation, chapter gains, ahat0 = 0): the adaptation laws must pay off
as issue 5 demands. Three 20 s runs (~9 s each), computed once for the module."""

import functools

import numpy as np
import pytest
from loop import position_rms, run_loop

M_TRUE = 87.5  # kg, DESIGN §2


@pytest.fixture(scope="module")
def scenario(dist_dir):
    paths = {n: dist_dir / f"{n}.fmu" for n in ("plant", "controller", "trajectory", "adaptation")}
    missing = [str(p) for p in paths.values() if not p.is_file()]
    assert not missing, f"missing {missing}: run `make build`"

    @functools.lru_cache(maxsize=None)
    def run(law: int):
        result = run_loop(paths["plant"], paths["controller"], paths["trajectory"],
                          paths["adaptation"], h=1e-3, t_stop=20.0,
                          params={"adaptation": {"law": law}})
        rms = position_rms(result)
        mass = result["adaptation.ahat"][-1, 0]
        print(f"\nlaw {law}: position RMS {rms:.6f} m, "
              f"mass estimate at 20 s {mass:.4f} kg")
        return rms, mass, result

    return run


def test_gradient_law_at_least_40_percent_below_no_adaptation(scenario):
    none, _, result = scenario(0)
    grad, _, _ = scenario(1)
    assert np.all(result["adaptation.ahat"] == 0.0)  # law 0 really held ahat0 = 0
    assert grad <= 0.6 * none, (grad, none)


def test_composite_law_at_least_30_percent_below_gradient(scenario):
    grad, _, _ = scenario(1)
    comp, _, _ = scenario(2)
    assert comp <= 0.7 * grad, (comp, grad)


def test_composite_mass_estimate_within_2_percent(scenario):
    _, mass, _ = scenario(2)
    assert abs(mass - M_TRUE) <= 0.02 * M_TRUE, mass

