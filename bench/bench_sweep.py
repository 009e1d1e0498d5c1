"""Throughput of `freefloat sweep` with 1 and 2 local workers, and its per-run overhead over a
plain simulate() call, measured side by side in one run.

The study: the Composite variant, stop STOP s, sampled targets. Each sweep is timed whole
(cluster start-up included) for n and 2n cases; the difference of the two, divided by n, is
the steady per-run time, free of the start-up. The overhead is that per-run time on one
worker against the mean time of serial simulate() calls of the same cases in this process.
Usage: .venv/bin/python bench/bench_sweep.py [n] [stop]
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

from freefloat import DIST_DIR
from freefloat.master import simulate
from freefloat.study import load_study
from freefloat.sweep import sweep
from freefloat.sweep_worker import RECORD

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


def _study(folder: Path, samples: int, stop: float) -> Path:
    path = folder / f"bench_{samples}.toml"
    path.write_text(STUDY.format(ssp=DIST_DIR / "freefloat.ssp", samples=samples, stop=stop))
    return path


def _timed_sweep(study: Path, out: Path, workers: int) -> float:
    begin = time.perf_counter()
    r = sweep(study, out, workers=workers, progress=False)
    wall = time.perf_counter() - begin
    if r.errors:
        raise SystemExit(f"bench: {r.errors} runs failed in {out}")
    return wall


def main() -> int:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 6
    stop = float(sys.argv[2]) if len(sys.argv) > 2 else 2.0
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        small, large = _study(folder, n, stop), _study(folder, 2 * n, stop)
        st = load_study(small)
        begin = time.perf_counter()
        for i in range(n):
            simulate(st.ssp, "Composite", stop=st.stop, step=st.step, overrides=st.case(i),
                     record=RECORD, progress=False)
        plain = (time.perf_counter() - begin) / n
        walls = {}
        for workers in (1, 2):
            for study in (small, large):
                runs = load_study(study).n_cases
                walls[(workers, runs)] = _timed_sweep(study, folder / f"w{workers}_{runs}",
                                                      workers)
    print(f"study: Composite, {stop:g} s of 1 ms steps, sampled targets; n = {n}, 2n = {2 * n}")
    print(f"plain simulate(): {plain:.3f} s per run ({60 / plain:.1f} runs/min)")
    steady = {}
    for workers in (1, 2):
        t1, t2 = walls[(workers, n)], walls[(workers, 2 * n)]
        steady[workers] = (t2 - t1) / n
        print(f"{workers} worker(s): {2 * n} runs in {t2:.2f} s = {60 * 2 * n / t2:.1f} runs/min "
              f"(start-up included); steady {steady[workers]:.3f} s per run = "
              f"{60 / steady[workers]:.1f} runs/min")
    print(f"speed-up 2 vs 1 worker: {walls[(1, 2 * n)] / walls[(2, 2 * n)]:.2f}x whole, "
          f"{steady[1] / steady[2]:.2f}x steady")
    print(f"per-run overhead of the sweep (1 worker, steady) over plain simulate(): "
          f"{100 * (steady[1] / plain - 1):+.1f} %")
    print("(a shared machine: other work changes these figures from run to run)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
