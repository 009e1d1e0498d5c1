"""`freefloat run` as a user runs it: through a subprocess, every option at least once."""

from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np
import pytest
from clikit import run_cli
from sspkit import Comp, ssd_text, write_ssp

IO = [("u", "input", "m"), ("x", "output", "m"), ("y", "output", "m")]


def _cli(*args: str) -> subprocess.CompletedProcess:
    return run_cli(args)


@pytest.fixture(scope="module")
def lag_ssp(probe_fmu: Path, tmp_path_factory) -> Path:
    """Two probes, a feeding b (variant Lag): a run of a second, for every option."""
    comps = [Comp("a", "fmi_probe.fmu", IO, {"u": 1.0}), Comp("b", "fmi_probe.fmu", IO)]
    text = ssd_text(comps, [("a", "x", "b", "u", "")], stop=1.0)
    return write_ssp(tmp_path_factory.mktemp("cli") / "probe.ssp", text,
                     {"fmi_probe.fmu": probe_fmu}, ssd_name="Lag.ssd")


def test_run_with_every_option(lag_ssp: Path, tmp_path: Path):
    out = tmp_path / "out"
    r = _cli("run", str(lag_ssp), "--variant", "Lag", "--stop", "0.5", "--step", "0.05",
             "--set", "a.k=3", "--set", "b.tau=0.25", "--record", "a.x", "--record", "b",
             "--format", "both", "--plots", "--out", str(out), "--no-progress")
    assert r.returncode == 0, r.stderr
    assert "Lag.ssd: 10 steps of 0.05 s to t = 0.5 s" in r.stdout
    lines = (out / "result.csv").read_text().splitlines()
    assert lines[0] == "time,a.x,b.x,b.y" and len(lines) == 12
    data = np.loadtxt(out / "result.csv", delimiter=",", skiprows=1)
    t = data[:, 0]
    # a.x = k u (1 - exp(-t / tau)) with k = 3 from --set, u = 1 from the binding, tau 0.5
    np.testing.assert_allclose(data[:, 1], 3.0 * (1 - np.exp(-t / 0.5)), rtol=1e-10,
                               atol=1e-12)
    assert (out / "result.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("args, code, message", [
    (["--set", "a.kk=3"], 1,
     "freefloat: error: --set a.kk=3: component 'a' (fmi_probe.fmu) has no variable 'kk' "
     "(did you mean 'k'?)"),
    (["--set", "a.k"], 1, "freefloat: error: --set 'a.k': expected component.variable=value"),
    (["--variant", "Nope"], 1, "freefloat: error: probe.ssp: no variant 'Nope.ssd' "
                               "(available: Lag)"),
    (["--step", "-1"], 2, "argument --step: '-1' is not a positive number"),
])
def test_bad_input_is_one_line_on_stderr(lag_ssp: Path, tmp_path: Path, args, code, message):
    r = _cli("run", str(lag_ssp), "--variant", "Lag", "--out", str(tmp_path), *args)
    assert r.returncode == code
    assert message in r.stderr
    if code == 1:
        assert r.stderr.strip() == message  # one line, no traceback


def test_missing_archive(tmp_path: Path):
    r = _cli("run", str(tmp_path / "none.ssp"))
    assert r.returncode == 1 and r.stderr.strip().endswith("none.ssp: no such SSP file")


def test_recorded_subset_keeps_the_figures_it_has_columns_for(ssp: Path, tmp_path: Path):
    out = tmp_path / "sub"
    r = _cli("run", str(ssp), "--stop", "0.01", "--record", "plant.ee.r", "--record",
             "trajectory.ref.r", "--format", "both", "--plots", "--out", str(out),
             "--no-progress")
    assert r.returncode == 0, r.stderr
    # the path figure has its columns, the error figure too (|e_p| from the two positions, as
    # for a controller without e_p), the estimates' figure has not: the generic plot instead
    assert sorted(p.name for p in out.iterdir()) == ["error.png", "parameters.json",
                                                     "result.csv", "result.json",
                                                     "result.parquet", "result.png",
                                                     "trajectory.png"]
    assert f"{out / 'trajectory.png'}, {out / 'error.png'}, {out / 'result.png'}" in r.stdout
