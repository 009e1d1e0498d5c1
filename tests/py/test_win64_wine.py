"""The win64 binary of every FMU for dist/ runs under Wine (DESIGN §12) and gives the outputs
of its linux64 binary on the same input profile (tests/py/fmurun.py: the inputs of a recorded
closed-loop run; the plant once per actuation mode). Both run under the same harness,
tests/fmu_runner, built natively and with MinGW-w64; under Wine it also checks the FMI state
machine, FMU state serialization round trip and fmi2Reset (bit-identical replays), and no
warning is logged.

What differs between the two binaries: the same GCC 12 and flags, but a different C runtime.
The win64 binary takes sin, cos, atan2, exp, ... from msvcrt.dll (Wine's), the linux64 binary
from glibc's libm; neither rounds these correctly in every case, so some results differ in
the last bit. Measured on the 300-step profiles (largest |win - linux| over the profile,
relative to the largest |linux| of the same output):
    trajectory, adaptation                      0 (bit-identical)
    controller, controller_gj                   3e-15 (2 of 301 rows differ)
    plant, acceleration mode                    9e-14
    plant, torque mode                          9e-11
    plant, servo mode                           9e-10
The plant integrates with CVODE's adaptive step control: a last-bit difference in a right-hand
side can turn one error test the other way, after which the two step sequences differ and the
solutions agree only to the integrator's tolerance (rtol = atol = 1e-13 per step, amplified in
servo mode by the gain K = 1000 in qdd = K (qd_ref - qd)). The tolerances below are the issue's
1e-12 where the algebra is the same closed form, and one decade above what was measured where
CVODE's step selection can diverge.
"""

from __future__ import annotations

import os
import pathlib

import numpy as np
import pytest
from fmikit import extract_fmu
from fmurun import WINE, profiles, run, wine_env
from test_binaries import manifest

# Relative to the largest |output| over the profile (outputs cross zero: a pointwise relative
# error is meaningless there). See the module docstring for what was measured.
TOLERANCE = {"plant-torque": 1e-9, "plant-servo": 1e-8}
DEFAULT_TOLERANCE = 1e-12


def dist_names() -> list[str]:
    """Every FMU the configured build makes for dist/ (its manifest), at collection time."""
    build = pathlib.Path(os.environ.get("FREEFLOAT_BUILD_DIR", "_build"))
    assert (build / "fmus" / "manifest.txt").is_file(), "configure and build first (make build)"
    return [name for name, kind, _ in manifest(build) if kind == "dist"]


@pytest.fixture(scope="module")
def runners(build_dir) -> tuple[list[str], list[str], dict[str, str]]:
    native = build_dir / "tests" / "fmu_runner" / "fmu_runner"
    exe = build_dir / "win64" / "tests" / "fmu_runner" / "fmu_runner.exe"
    assert native.is_file() and exe.is_file(), "the harness was not built (make build)"
    return [str(native)], [WINE, str(exe)], wine_env(build_dir)


@pytest.mark.parametrize("name", dist_names())
def test_win64_binary_under_wine_equals_linux64(name, runners, dist_dir, tmp_path):
    native, wine, env = runners
    unzipped = extract_fmu(dist_dir / f"{name}.fmu", tmp_path / "fmu")
    so = unzipped / "binaries" / "linux64" / f"{name}.so"
    dll = unzipped / "binaries" / "win64" / f"{name}.dll"
    for p in profiles(dist_dir / f"{name}.fmu", dist_dir / "freefloat.ssp"):
        profile = p.write(tmp_path / f"{p.name}.txt")
        lin = run(native, so, profile, tmp_path / f"{p.name}.linux64")
        win = run(wine, dll, profile, tmp_path / f"{p.name}.win64", env, wine=True)
        for r, where in ((lin, "linux64"), (win, "win64 under Wine")):
            assert "state machine, serialize, reset: ok" in r.stdout, f"{p.name} {where}"
            assert r.stdout.strip().endswith("warnings 0"), f"{p.name} {where}: {r.stderr}"
        a, b = lin.outputs, win.outputs
        assert a.shape == b.shape == (len(p.rows) + 1, len(p.outputs))
        assert np.isfinite(a).all() and np.isfinite(b).all(), p.name
        scale = np.maximum(np.abs(a).max(axis=0), 1e-300)
        err = np.abs(a - b) / scale
        k, j = np.unravel_index(np.argmax(err), err.shape)
        tol = TOLERANCE.get(p.name, DEFAULT_TOLERANCE)
        assert err.max() <= tol, (f"{p.name}: {p.output_names[j]} at row {k}: win64 {b[k, j]!r}"
                                  f" vs linux64 {a[k, j]!r} ({err.max():.3g} > {tol:g})")
