"""Benchmark of the FMI 3.0 FMUs against their FMI 2.0 forms (not a test; DESIGN §19):
microseconds per 1 ms step of each FMU of the closed loop, stepped as a master steps it (every
Real input set in one call, doStep, every Real output read in one call), and their sum, the
closed loop's FMU cost per step without the master's own work.

    .venv/bin/python bench/bench_fmi3.py [--steps N] [--runs R]

The stepping is bench/fmi_step_cost.cpp (a C++ program of the build, so that no Python call
overhead enters the figures), on the unzipped FMUs the build stages; median of R runs, the two
forms interleaved so that a change of load hits both alike.
"""

from __future__ import annotations

import argparse
import os
import pathlib
import subprocess

ROOT = pathlib.Path(__file__).resolve().parents[1]
LOOP = ["trajectory", "controller", "adaptation", "plant", "sensor"]


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--steps", type=int, default=5000)
    p.add_argument("--runs", type=int, default=7)
    a = p.parse_args()
    build = pathlib.Path(os.environ.get("FREEFLOAT_BUILD_DIR", ROOT / "_build"))
    program = build / "bench" / "fmi_step_cost"
    if not program.is_file():
        raise SystemExit(f"{program} is missing: make build")
    total2 = total3 = 0.0
    print(f"{'FMU':<12} {'FMI 2.0 us/step':>16} {'FMI 3.0 us/step':>16} {'ratio':>7}")
    for name in LOOP:
        stage = next((build / "fmu").glob(f"*/{name}.fmu.d"))
        out = subprocess.run([str(program), str(stage), str(stage.with_name(f"{name}.fmi3.d")),
                              str(a.steps), str(a.runs)], capture_output=True, text=True,
                             check=True).stdout.split()
        t2, t3 = float(out[1]), float(out[3])
        total2, total3 = total2 + t2, total3 + t3
        print(f"{name:<12} {t2:16.3f} {t3:16.3f} {t3 / t2:7.3f}")
    print(f"{'closed loop':<12} {total2:16.3f} {total3:16.3f} {total3 / total2:7.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
