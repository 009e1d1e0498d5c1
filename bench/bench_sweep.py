"""Throughput of `freefloat sweep` with 1 and 2 local workers, and its per-run overhead over a
plain simulate() call, measured side by side in one run.

The study: the Composite variant, STOP s of 1 ms steps, N sampled targets. Each sweep is timed
whole (cluster start-up included) and in its steady state: the time between the first and the
last row's arrival (sweep's on_row) over the rows after the first task's, free of the
start-up (a task is a batch of runs whose rows arrive together). The
overhead is that steady time per run on one worker against the mean time of serial
simulate() calls of the same cases in this process; the runs themselves (the rows' wall_s)
are shown too: a worker builds each variant's master once, where simulate() extracts the
archive at every call, so the overhead can be negative.

Then the scale of a study (issue 23): 20 000 and 2 000 NoAdaptation cases of one 1 ms step on 2
local workers, each sweep in a process of its own, which reports its peak resident memory
(VmHWM of /proc/self/status: the client, the scheduler of its LocalCluster and the store; the
workers are processes of their own), its runs per second, whole and steady (after the first
task's rows), and the share of the workers' time spent in runs (which a loaded machine
changes less than the rates). With bounded submission the two peaks and rates should be
alike.
Usage: .venv/bin/python bench/bench_sweep.py [N] [STOP] [--scale-only] [--scale LARGE,SMALL]
"""

from __future__ import annotations

import json
import resource
import statistics
import subprocess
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


def _after_first(arrivals: list[float]) -> list[float]:
    """The arrivals after the first task's rows (which arrive together, within 1 ms, after
    the cluster's start-up): their work was done between the first arrival and the last."""
    return [t for t in arrivals if t > arrivals[0] + 1e-3]


def _recorded_sweep(study, out, workers: int):
    """One sweep with the arrival time and the wall_s of every row: (result, whole wall time,
    arrivals, walls)."""
    arrivals: list[float] = []
    walls: list[float] = []

    def arrived(row: dict) -> None:
        arrivals.append(time.perf_counter())
        walls.append(row["wall_s"])

    begin = time.perf_counter()
    r = sweep(study, out, workers=workers, progress=False, on_row=arrived)
    return r, time.perf_counter() - begin, arrivals, walls


def _timed_sweep(study: Path, out: Path, workers: int) -> tuple[float, float, float]:
    """(whole wall time, steady time per run, mean wall_s of the runs)."""
    r, whole, arrivals, walls = _recorded_sweep(study, out, workers)
    if r.errors:
        raise SystemExit(f"bench: {r.errors} runs failed in {out}")
    steady = (arrivals[-1] - arrivals[0]) / len(_after_first(arrivals))
    return whole, steady, statistics.mean(walls)


SCALE = """ssp = "{ssp}"
variants = ["NoAdaptation"]
stop = 0.001
step = 0.001
samples = {samples}
seed = 23
[target]
size = [0.3, 1.0]
mass = {{ dist = "loguniform", low = 10.0, high = 500.0 }}
com = [[-0.1, 0.1], [-0.1, 0.1], [0.3, 0.7]]
"""


def _one_study(study: str, out: str) -> int:
    """The child of `_scale`: one sweep on 2 local workers; its figures as JSON on stdout."""
    r, whole, arrivals, walls = _recorded_sweep(study, out, 2)
    later = _after_first(arrivals)
    span = arrivals[-1] - arrivals[0]
    use = resource.getrusage(resource.RUSAGE_SELF)
    print(json.dumps({"rows": r.rows, "ran": r.ran, "errors": r.errors, "whole_s": whole,
                      "runs_per_s": r.ran / whole, "steady_per_s": len(later) / span,
                      # the share of the 2 workers' time spent in runs (the rows' wall_s),
                      # between the first and the last arrival: what the sweep costs on top,
                      # whatever the load of the machine
                      "busy": sum(walls[len(walls) - len(later):]) / (2 * span),
                      "run_ms": 1e3 * statistics.median(walls),
                      "client_cpu_ms": 1e3 * (use.ru_utime + use.ru_stime) / r.ran,
                      "peak_mb": _peak_mb(use)}))
    return 0


def _peak_mb(use: resource.struct_rusage) -> float:
    """This process's peak resident memory: VmHWM, the high-water mark of its own memory
    map. (ru_maxrss would do on its own but for Linux keeping it across fork and exec: a
    child of a parent that grew reports the parent's peak.)"""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024  # kB
    except OSError:
        pass
    return use.ru_maxrss / 1024  # KiB on Linux


def _scale(sizes: list[int], tmp: Path) -> None:
    res = {}
    for n in sizes:
        study = tmp / f"scale{n}.toml"
        study.write_text(SCALE.format(ssp=DIST_DIR / "freefloat.ssp", samples=n))
        p = subprocess.run([sys.executable, __file__, "--one-study", str(study),
                            str(tmp / f"scale{n}")], capture_output=True, text=True, check=True)
        res[n] = json.loads(p.stdout.strip().splitlines()[-1])
        f = res[n]
        print(f"{n} cases of one 1 ms step (NoAdaptation), 2 workers: {f['ran']} runs, "
              f"{f['errors']} errors, {f['whole_s']:.1f} s = {f['runs_per_s']:.1f} runs/s whole, "
              f"{f['steady_per_s']:.1f} runs/s steady (a run {f['run_ms']:.1f} ms median; the "
              f"workers {100 * f['busy']:.0f} % busy in runs); client peak RSS "
              f"{f['peak_mb']:.0f} MB, client CPU {f['client_cpu_ms']:.2f} ms a run",
              flush=True)
    big, small = res[max(sizes)], res[min(sizes)]
    print(f"large/small: peak RSS {big['peak_mb'] / small['peak_mb']:.2f}x (acceptance: within "
          f"1.5x), runs/s whole {big['runs_per_s'] / small['runs_per_s']:.2f}x, steady "
          f"{big['steady_per_s'] / small['steady_per_s']:.2f}x (acceptance: within 20 %), "
          f"busy {big['busy'] / small['busy']:.2f}x")


def main() -> int:
    args = sys.argv[1:]
    if args[:1] == ["--one-study"]:
        return _one_study(args[1], args[2])
    sizes = [20_000, 2_000]
    if "--scale" in args:
        k = args.index("--scale")
        sizes = [int(x) for x in args[k + 1].split(",")]
        del args[k:k + 2]
    only_scale = "--scale-only" in args
    args = [a for a in args if a != "--scale-only"]
    if not only_scale:
        _throughput(int(args[0]) if args else 12, float(args[1]) if len(args) > 1 else 2.0)
    with tempfile.TemporaryDirectory() as tmp:
        _scale(sizes, Path(tmp))
    print("(a shared machine: other work changes these figures from run to run)")
    return 0


def _throughput(n: int, stop: float) -> None:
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
          f"{100 * (res[1][1] / res[1][2] - 1):+.1f} %", flush=True)


if __name__ == "__main__":
    sys.exit(main())
