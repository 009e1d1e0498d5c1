"""The Table 4 scenario on dist/freefloat.ssp: the guide's table (docs/scenarios.md) to its
printed digits (the session's shared 20 s runs, conftest table4_run), step independence, the CLI
outputs, and --set applied to every law."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from clikit import run_cli

from freefloat.cosim.master import simulate
from freefloat.report import plots
from freefloat.report.analysis import columns, rms_position_error, true_pi
from freefloat.report.table4 import SENSING, VARIANTS, markdown_table, run_table4

IDEAL = SENSING["ideal"][1]  # the laws of the guide's Table 4 (ideal sensing)

PNG = b"\x89PNG\r\n\x1a\n"


def test_readme_table4_numbers_to_their_printed_digits(table4_run, repo_root: Path):
    """docs/scenarios.md shows what `freefloat table4` prints: each row of its table, digit for
    digit, and the ordering line."""
    runs = {law: table4_run(law) for law in IDEAL}
    first = runs["none"]
    assert (first.start, first.stop, first.step) == (0.0, 20.0, 1e-3)  # DESIGN §7
    rms = {law: rms_position_error(r.data) for law, r in runs.items()}
    printed = markdown_table(rms, first.step, first.stop).splitlines()
    guide = (repo_root / "docs" / "scenarios.md").read_text().splitlines()
    for law in IDEAL:
        row = next(line for line in printed if line.startswith(f"| {law} |"))
        assert row in guide, f"docs/scenarios.md lacks the printed row {row!r}"
    # the chapter's ordering, which the guide states
    assert rms["none"] > rms["gradient"] > rms["composite"] > 0
    assert "Ordering: none > gradient > composite (chapter: none > gradient > composite)." \
        in printed
    assert "Within 10 % of the prototype: 3 of 3 laws (none, gradient, composite)." in printed


@pytest.mark.parametrize("law", list(VARIANTS))
def test_half_step_changes_rms_by_less_than_3_percent(ssp: Path, table4_run, law: str):
    # 4 s cover the first hump of the error (DESIGN §7 motion); a zero-order hold of 1 ms
    # against 0.5 ms changed the RMS by 0.02 % to 0.2 % here, the acceptance bound is 3 %.
    # The 1 ms points are the first 4 s of the shared 20 s run.
    half = simulate(ssp, VARIANTS[law], stop=4.0, step=5e-4, record=["controller.e_p"]).data
    rms = {1e-3: rms_position_error(table4_run(law).data[:4001]),
           5e-4: rms_position_error(half)}
    assert abs(rms[1e-3] - rms[5e-4]) < 0.03 * rms[5e-4]


def test_tracking_error_is_the_reference_minus_the_plant(table4_run):
    """The controller's e_p at t_k is p_d(t_k) - p(t_k) of the same point: no stale input."""
    d = table4_run("gradient").data
    e = columns(d, "controller.e_p", 3)
    np.testing.assert_allclose(e, columns(d, "trajectory.ref.r", 3) - columns(d, "plant.ee.r", 3),
                               rtol=0, atol=1e-15)
    assert np.max(np.abs(e)) > 1e-6  # the check is not vacuous: there is an error to compare


def test_set_applies_to_every_law(ssp: Path, tmp_path: Path, monkeypatch):
    # The figures are the CLI test's (below); drawing them again here would double its cost.
    for plot in ("plot_trajectory", "plot_errors", "plot_estimates"):
        monkeypatch.setattr(plots, plot, lambda *args: None)
    t = run_table4(ssp, tmp_path, ["plant.target.mass=50", "trajectory.A=0.2"], stop=0.2)
    for law, r in t.results.items():
        assert r.parameters["plant.target.mass"] == 50.0, law
        assert r.parameters["trajectory.A"] == 0.2, law
    assert true_pi(t.results["gradient"].parameters)[0] == 50.0
    assert json.loads((tmp_path / "table4.json").read_text()) == pytest.approx(t.rms)


def test_cli_writes_table_json_and_figures(ssp: Path, tmp_path: Path, table4_run):
    out = tmp_path / "t4"
    r = run_cli(["table4", "--ssp", ssp, "--out", out, "--stop", "0.5", "--step", "0.001",
                 "--no-progress"])
    assert r.returncode == 0, r.stderr
    rms = json.loads((out / "table4.json").read_text())
    assert list(rms) == ["none", "gradient", "composite"]
    # the same numbers as the first 0.5 s of the shared runs (the loop is deterministic); the
    # ordering of the laws is asserted on the full 20 s runs above
    for law, value in rms.items():
        assert value == rms_position_error(table4_run(law).data[:501]) > 0, law
    md = (out / "table4.md").read_text()
    assert md in r.stdout
    for chapter in ("0.0141", "0.0048", "0.0032", "0.0082", "0.0037", "0.0004"):
        assert chapter in md
    for name in ("trajectory_none", "trajectory_gradient", "trajectory_composite", "error",
                 "estimates"):
        assert (out / f"{name}.png").read_bytes()[:8] == PNG, name
    header = (out / "result_gradient.csv").read_text().splitlines()[0].split(",")
    assert header[0] == "time" and "controller.e_p[1]" in header and "adaptation.ahat[10]" in header
