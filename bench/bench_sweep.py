"""Throughput of `freefloat sweep` with 1 and 2 local workers, and its per-run overhead over a
plain simulate() call, measured side by side in one run.

The study: the Composite variant, STOP s of 1 ms steps, N sampled targets. Each sweep is timed
whole (cluster start-up included) and in its steady state: the time between the first and the
last row's arrival (sweep's on_row) over the runs in between, free of the start-up. The
overhead is that steady time per run on one worker against the mean time of serial
simulate() calls of the same cases in this process; the runs themselves (the rows' wall_s)
are shown too: a worker builds each variant's master once, where simulate() extracts the
archive at every call, so the overhead can be negative.
Usage: .venv/bin/python bench/bench_sweep.py [N] [STOP]
"""

from __future__ import annotations

import statistics
import sys
import tempfile
import time
from pathlib import Path

from freefloat import DIST_DIR
from freefloat.cosim.master import simulate
from freefloat.study.spec import load_study
from freefloat.study.sweep import sweep
from freefloat.study.worker import RECORD

STUDY = """ssp = "{ssp}"
variants = ["Composite"]
stop = {stop}
step = 0.001
samples = {samples}
seed = 5
[target]
size = [0.3, 1.0]
mass = {{ dist = "loguniform", low = 10.0, high = 500.0 }}
com = [[-0.1, 0.1], [-0.1, 0.1], [0.3, 0.7]]
"""


def _timed_sweep(study: Path, out: Path, workers: int) -> tuple[float, float, float]:
    """(whole wall time, steady time per run, mean wall_s of the runs)."""
    arrivals: list[float] = []
    walls: list[float] = []

    def arrived(row: dict) -> None:
        arrivals.append(time.perf_counter())
        walls.append(row["wall_s"])

    begin = time.perf_counter()
    r = sweep(study, out, workers=workers, progress=False, on_row=arrived)
    whole = time.perf_counter() - begin
    if r.errors:
        raise SystemExit(f"bench: {r.errors} runs failed in {out}")
    # With w workers the first w rows arrive together after the start-up; the rest one by one.
    first = min(workers, len(arrivals)) - 1
    steady = (arrivals[-1] - arrivals[first]) / (len(arrivals) - 1 - first)
    return whole, steady, statistics.mean(walls)


def main() -> int:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 12
    stop = float(sys.argv[2]) if len(sys.argv) > 2 else 2.0
    with tempfile.TemporaryDirectory() as tmp:
        study = Path(tmp) / "bench.toml"
        study.write_text(STUDY.format(ssp=DIST_DIR / "freefloat.ssp", samples=n, stop=stop))
        st = load_study(study)
        begin = time.perf_counter()
        for i in range(n):
            simulate(st.ssp, "Composite", stop=st.stop, step=st.step, overrides=st.case(i),
                     record=RECORD, progress=False)
        plain = (time.perf_counter() - begin) / n
        res = {w: _timed_sweep(study, Path(tmp) / f"w{w}", w) for w in (1, 2)}
    print(f"study: Composite, {stop:g} s of 1 ms steps, {n} sampled targets")
    print(f"plain simulate(): {plain:.3f} s per run = {60 / plain:.1f} runs/min")
    for w, (whole, steady, run) in res.items():
        print(f"{w} worker(s): {n} runs in {whole:.2f} s = {60 * n / whole:.1f} runs/min "
              f"(start-up included); steady {60 / steady:.1f} runs/min ({steady:.3f} s per "
              f"run; the run itself {run:.3f} s)")
    print(f"speed-up 2 vs 1 worker: {res[1][0] / res[2][0]:.2f}x whole, "
          f"{res[1][1] / res[2][1]:.2f}x steady")
    print(f"per-run overhead of the sweep (1 worker, steady) over plain simulate(): "
          f"{100 * (res[1][1] / plain - 1):+.1f} %; over the run itself: "
          f"{100 * (res[1][1] / res[1][2] - 1):+.1f} %")
    print("(a shared machine: other work changes these figures from run to run)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
