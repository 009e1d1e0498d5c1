"""The same OSP scenario file in OSP libcosim (its scenario manager, libcosimpy) and in our
master. libcosim steps Jacobi (the plant integrates each step with the command of the point
before), so the runs differ by what that one-step lag does, a fixed difference of the same
models stepped alike (no noise): each bound is two to three times the difference measured
here, named beside it."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from interop import run_libcosim

from freefloat.cosim.changes.scenario import load_scenario
from freefloat.cosim.master import simulate
from freefloat.report.analysis import rms_position_error

ROOT = Path(__file__).resolve().parents[2]
E_P = [f"controller.e_p[{i}]" for i in (1, 2, 3)]
P = [f"plant.momentum[{i}]" for i in (1, 2, 3)]


def _both(ssp: Path, variant: str, file: Path, record: list[str]):
    sc = load_scenario(file)
    ours = simulate(ssp, variant, scenario=file, record=record, progress=False).data
    cosim = run_libcosim(ssp, variant, sc.end, 1e-3, record, scenario=file).data
    assert len(ours) == len(cosim)
    np.testing.assert_allclose(ours["time"], cosim["time"], rtol=0, atol=1e-12)  # ns clock
    return ours, cosim


def _momentum(d: np.ndarray, t: float) -> np.ndarray:
    return np.array([d[c][round(t / 1e-3)] for c in P])


def test_thruster_pulse_in_libcosim_and_ours(ssp: Path, shared_run):
    file = ROOT / "scenarios" / "thruster_pulse.yml"
    ours, cosim = _both(ssp, "Composite", file, E_P + P)
    # the first half of the pulse: 20 N x 0.25 s = 5 N s along the base's x axis. The base
    # turns by at most (0.12 rad/s) x 0.25 s = 0.03 rad meanwhile, which shortens the world
    # vector by at most 1 - cos(0.03) = 4.5e-4 of it: rel 1e-3.
    for d in (ours, cosim):
        dp = _momentum(d, 3.25) - _momentum(d, 3.0)
        assert np.linalg.norm(dp) == pytest.approx(5.0, rel=1e-3)
        assert np.all(_momentum(d, 2.9) == pytest.approx(0.0, abs=1e-9))
    dp_ours = _momentum(ours, 3.25) - _momentum(ours, 3.0)
    dp_cosim = _momentum(cosim, 3.25) - _momentum(cosim, 3.0)
    # the direction is the base's x axis, which the one-step lag turns slightly differently
    # (measured: 1.6e-5 of the 5 N s)
    assert np.linalg.norm(dp_ours - dp_cosim) < 5e-5 * 5.0
    after_ours, after_cosim = _momentum(ours, 10.0), _momentum(cosim, 10.0)
    # what the brake left (measured: 7.4e-6 of 5 N s apart)
    assert np.linalg.norm(after_ours - after_cosim) < 2e-5 * 5.0
    rms_ours, rms_cosim = rms_position_error(ours), rms_position_error(cosim)
    assert rms_cosim == pytest.approx(rms_ours, rel=0.025)  # measured: +1.10 %
    # and the scenario acted in both: the unscripted composite run tracks better (its first
    # 10 s: the session's shared 20 s run, fixed steps; measured: 0.87 times)
    plain = shared_run("Composite").data[:round(10.0 / 1e-3) + 1]
    assert rms_position_error(plain) < 0.95 * min(rms_ours, rms_cosim)


def test_output_bias_in_libcosim_and_ours(ssp: Path, tmp_path: Path, shared_run):
    # a bias on an output (libcosim: an output modifier): every consumer sees it
    file = tmp_path / "bias.yml"
    file.write_text("defaults: {model: plant, action: bias}\n"
                    "events:\n  - {time: 1.0, variable: 'ft.wrench[3]', value: -1.0}\n"
                    "end: 3.0\n")
    record = E_P + ["adaptation.ahat[1]"]
    ours, cosim = _both(ssp, "Composite", file, record)
    plain = shared_run("Composite").data[:round(3.0 / 1e-3) + 1]  # its first 3 s
    m_ours, m_cosim, m_plain = (d["adaptation.ahat[1]"] for d in (ours, cosim, plain))

    def rms(x: np.ndarray) -> float:
        return float(np.sqrt(np.mean(x**2)))

    # a 1 N bias moves the composite law's mass estimate; the two masters' estimates differ
    # by less than 1 % of it over the run (measured: 0.35 %, the one-step lag), and the bias
    # moved it far more than the masters differ (measured: 133 times)
    assert rms(m_ours - m_cosim) < 0.01 * rms(m_ours)
    assert rms(m_ours - m_plain) > 50 * rms(m_ours - m_cosim)
    # measured: +0.78 %
    assert rms_position_error(cosim) == pytest.approx(rms_position_error(ours), rel=0.02)
