"""bench/monolithic (the five models in one C++ loop, no FMI layer) computes the very closed loop
that the master computes from the SSP: same models, same zero-order hold, same Gauss-Seidel
order. Its RMS error (chapter eq. 28) equals the co-simulation's."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest

from freefloat.report.analysis import rms_position_error
from freefloat.report.table4 import SENSING

STOP = 4.0  # s: the first hump of the error (DESIGN §7 motion), every law already apart


def monolithic(build_dir: Path, law: str, stop: float) -> dict[str, str]:
    exe = build_dir / "bench" / "monolithic"
    assert exe.is_file(), f"{exe} missing: run make build"
    out = subprocess.run([str(exe), "--law", law, "--stop", str(stop)], check=True,
                         capture_output=True, text=True).stdout.split()
    return dict(item.split("=", 1) for item in out)


# The laws of bench/monolithic, with the sensor at its defaults between plant and adaptation as
# in every variant of the archive.
@pytest.mark.parametrize("law", SENSING["ideal"][1])
def test_rms_equals_the_co_simulation(build_dir: Path, table4_run, law: str):
    mono = monolithic(build_dir, law, STOP)
    # the co-simulation: the first STOP seconds of the session's shared 20 s run of the law
    steps = round(STOP / 1e-3)
    data = table4_run(law).data[:steps + 1]
    assert int(mono["steps"]) == steps and data["time"][-1] == pytest.approx(STOP, abs=1e-12)
    # Both run the same machine code on the same doubles in the same order; only the sum of
    # eq. (28) differs (numpy's pairwise sum against a running sum): ~1e-16 relative of an
    # RMS of a few mm. 1e-12 absolute would still catch one step of delay or a missed input
    # (they move the RMS by 1e-6 and more).
    assert abs(float(mono["rms"]) - rms_position_error(data)) < 1e-12


def test_bad_option_is_a_one_line_error(build_dir: Path):
    run = subprocess.run([str(build_dir / "bench" / "monolithic"), "--law", "fast"],
                         capture_output=True, text=True)
    assert run.returncode == 1
    assert run.stderr.strip() == "monolithic: --law fast: expected none, gradient or composite"
