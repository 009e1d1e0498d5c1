"""The Table 4 scenario on dist/freefloat.ssp at reduced length: step independence, the CLI
outputs, the ordering of the laws, and --set applied to every law. The full 20 s run is the
README's main command (`make table4`), not a test."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from freefloat.analysis import columns, rms_position_error, true_pi
from freefloat.master import simulate
from freefloat.scenarios.table4 import VARIANTS, run_table4

PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def ssp(dist_dir: Path) -> Path:
    path = dist_dir / "freefloat.ssp"
    assert path.is_file(), f"{path} missing: run make build"
    return path


@pytest.mark.parametrize("law", list(VARIANTS))
def test_half_step_changes_rms_by_less_than_3_percent(ssp: Path, law: str):
    # 4 s cover the first hump of the error (DESIGN §7 motion); a zero-order hold of 1 ms
    # against 0.5 ms changed the RMS by 0.02 % to 0.2 % here, the acceptance bound is 3 %.
    rms = {h: rms_position_error(simulate(ssp, VARIANTS[law], stop=4.0, step=h,
                                          record=["controller.e_p"]).data)
           for h in (1e-3, 5e-4)}
    assert abs(rms[1e-3] - rms[5e-4]) < 0.03 * rms[5e-4]


def test_tracking_error_is_the_reference_minus_the_plant(ssp: Path):
    """The controller's e_p at t_k is p_d(t_k) - p(t_k) of the same point: no stale input."""
    d = simulate(ssp, stop=1.0, record=["controller.e_p", "trajectory.ref.r",
                                        "plant.ee.r"]).data
    e = columns(d, "controller.e_p", 3)
    np.testing.assert_allclose(e, columns(d, "trajectory.ref.r", 3) - columns(d, "plant.ee.r", 3),
                               rtol=0, atol=1e-15)
    assert np.max(np.abs(e)) > 1e-6  # the check is not vacuous: there is an error to compare


def test_set_applies_to_every_law(ssp: Path, tmp_path: Path):
    t = run_table4(ssp, tmp_path, ["plant.target.mass=50", "trajectory.A=0.2"], stop=0.2)
    for law, r in t.results.items():
        assert r.parameters["plant.target.mass"] == 50.0, law
        assert r.parameters["trajectory.A"] == 0.2, law
    assert true_pi(t.results["gradient"].parameters)[0] == 50.0
    assert json.loads((tmp_path / "table4.json").read_text()) == pytest.approx(t.rms)


def test_cli_writes_table_json_and_figures(ssp: Path, tmp_path: Path):
    out = tmp_path / "t4"
    r = subprocess.run([sys.executable, "-m", "freefloat", "table4", "--ssp", str(ssp),
                        "--out", str(out), "--stop", "5", "--step", "0.001", "--no-progress"],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    rms = json.loads((out / "table4.json").read_text())
    assert list(rms) == ["none", "gradient", "composite"]
    # After 5 s the laws are already ordered as in the chapter's Table 4.
    assert rms["none"] > rms["gradient"] > rms["composite"] > 0
    md = (out / "table4.md").read_text()
    assert md in r.stdout
    for chapter in ("0.0141", "0.0048", "0.0032", "0.0082", "0.0037", "0.0004"):
        assert chapter in md
    for name in ("trajectory_none", "trajectory_gradient", "trajectory_composite", "error",
                 "estimates"):
        assert (out / f"{name}.png").read_bytes()[:8] == PNG, name
    header = (out / "result_gradient.csv").read_text().splitlines()[0].split(",")
    assert header[0] == "time" and "controller.e_p[1]" in header and "adaptation.ahat[10]" in header
