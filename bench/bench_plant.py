"""Benchmark of dist/plant.fmu (not a test): microseconds per 1 ms fmi2DoStep and CVODE
right-hand-side evaluations per step, for each actuation mode; median of several runs.

    .venv/bin/python bench/bench_plant.py [path/to/plant.fmu] [--steps N] [--runs R]

The timed loop is what a master does each step: set the input, doStep, get the state outputs.
The RHS count comes from the FMU's local counter `solver.rhs_evals` (Jacobian evaluations
included).
"""

from __future__ import annotations

import argparse
import os
import pathlib
import shutil
import statistics
import time

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

ROOT = pathlib.Path(__file__).resolve().parents[1]
H = 1e-3
MODES = {  # name: (parameters, input array name)
    "acceleration": ({"actuation": 1}, "qdd_cmd"),
    "torque": ({"actuation": 2}, "tau"),
    "servo": ({"actuation": 3}, "qdd_cmd"),
}
OUTPUTS = ["q", "qd", "ee.r", "ee.quat", "ee.twist", "ee.acc", "ft.wrench"]


def scalars(vrs: dict[str, int], name: str) -> list[int]:
    out, k = [], 1
    while f"{name}[{k}]" in vrs:
        out.append(vrs[f"{name}[{k}]"])
        k += 1
    return out


def run_once(unzipdir: str, md, params: dict, input_name: str, steps: int) -> tuple[float, float]:
    vrs = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="bench")
    fmu.instantiate()
    try:
        fmu.setupExperiment(startTime=0.0)
        for name, value in params.items():
            fmu.setInteger([vrs[name]], [value])
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        u_vr = scalars(vrs, input_name)
        y_vr = [vr for name in OUTPUTS for vr in scalars(vrs, name)]
        w = 0.5 + 0.1 * np.arange(7)
        start = time.perf_counter()
        for k in range(steps):
            fmu.setReal(u_vr, list(0.1 * w * np.cos(w * k * H)))
            fmu.doStep(k * H, H)
            fmu.getReal(y_vr)
        elapsed = time.perf_counter() - start
        evals = fmu.getInteger([vrs["solver.rhs_evals"]])[0]
        fmu.terminate()
    finally:
        fmu.freeInstance()
    return elapsed / steps * 1e6, evals / steps


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    dist = pathlib.Path(os.environ.get("FREEFLOAT_DIST_DIR", ROOT / "dist"))
    parser.add_argument("fmu", nargs="?", default=str(dist / "plant.fmu"))
    parser.add_argument("--steps", type=int, default=1000, help="steps per run (default 1000)")
    parser.add_argument("--runs", type=int, default=5, help="runs per mode (default 5)")
    args = parser.parse_args(argv)
    if not pathlib.Path(args.fmu).is_file():
        parser.error(f"{args.fmu} not found: run `make build`")
    md = read_model_description(args.fmu)
    unzipdir = extract(args.fmu)
    try:
        print(f"{args.fmu}: {args.runs} runs x {args.steps} steps of {H * 1e3:g} ms, median")
        print(f"{'mode':<14}{'us/doStep':>12}{'RHS evals/step':>16}")
        for mode, (params, input_name) in MODES.items():
            runs = [run_once(unzipdir, md, params, input_name, args.steps)
                    for _ in range(args.runs)]
            us = statistics.median(r[0] for r in runs)
            evals = statistics.median(r[1] for r in runs)
            print(f"{mode:<14}{us:>12.1f}{evals:>16.1f}")
    finally:
        shutil.rmtree(unzipdir, ignore_errors=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
