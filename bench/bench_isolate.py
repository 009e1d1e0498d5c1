"""Benchmark of --isolate (not a test): what a run's macro step costs when FMUs run in
processes of their own (freefloat/cosim/isolation/client.py), against the same run in this process.

    .venv/bin/python bench/bench_isolate.py [--steps N] [--runs R] [--build DIR]

The run: NoAdaptation of dist/freefloat.ssp with its controller replaced by the example FMU
(<build>/examples/joint_pd.fmu), N steps of 1 ms. Rows: in this process with the C loop and
with the Python loop (what an isolated run steps in), the replaced controller isolated, and
all five FMUs isolated. The per-step figure is the stepping loop's wall time (the result's
wall_time) over N, the median of R runs; the servers' start (one interpreter importing fmpy
per isolated FMU) is printed apart, as the time from Master() to the first step.
"""

from __future__ import annotations

import argparse
import os
import pathlib
import statistics
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from freefloat.cosim.master import Master  # noqa: E402

CASES = [("in this process, C loop", None, "c"), ("in this process, Python loop", None, "python"),
         ("controller isolated", True, "c"), ("all 5 FMUs isolated", "all", "c")]


def one(ssp: pathlib.Path, fmu: pathlib.Path, isolate, loop: str, steps: int
        ) -> tuple[float, float]:
    """(seconds per step in the loop, seconds to start: load, servers, initialization)."""
    os.environ["FREEFLOAT_STEPPER"] = loop
    begin = time.perf_counter()
    with Master(ssp, "NoAdaptation", replace={"controller": fmu}, isolate=isolate) as m:
        m.initialize(stop=steps * 1e-3, progress=False)
        start = time.perf_counter() - begin
        m.step_until(steps * 1e-3)
        wall = m.run_.wall
        m.terminate()
    return wall / steps, start


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--steps", type=int, default=2000)
    p.add_argument("--runs", type=int, default=3)
    p.add_argument("--build", default=os.environ.get("FREEFLOAT_BUILD_DIR", ROOT / "_build"))
    args = p.parse_args()
    ssp = ROOT / "dist" / "freefloat.ssp"
    fmu = pathlib.Path(args.build) / "examples" / "joint_pd.fmu"
    for f in (ssp, fmu):
        if not f.is_file():
            sys.exit(f"bench_isolate: {f} missing: run `make build`")
    print(f"NoAdaptation, controller = joint_pd.fmu, {args.steps} steps of 1 ms, median of "
          f"{args.runs} runs")
    base = None
    for label, isolate, loop in CASES:
        runs = [one(ssp, fmu, isolate, loop, args.steps) for _ in range(args.runs)]
        per_step = statistics.median(r[0] for r in runs)
        start = statistics.median(r[1] for r in runs)
        base = per_step if base is None else base
        print(f"  {label:30s} {per_step * 1e6:8.1f} us/step  (+{(per_step - base) * 1e6:7.1f} "
              f"over the C loop)   start {start:5.2f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
