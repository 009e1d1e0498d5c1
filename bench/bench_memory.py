"""Peak resident memory and speed of long runs (DESIGN §15): the Composite variant for 20 s,
200 s and 2000 s at 1 ms, recording plant.ee.r to result.parquet (and the RMS of eq. 28 as a
running sum), each run in a process of its own so that each peak is its own.

    .venv/bin/python bench/bench_memory.py [--ssp dist/freefloat.ssp] [--stops 20 200 2000]
        [--format parquet] [--record plant.ee.r]

The peak is the child's ru_maxrss (getrusage: what the kernel saw, not an estimate), loading
and the merge of the result's chunks at the end included. steps/s is the stepping loop's, the
chunks it writes as it goes included: per second of the process's CPU time in the loop (on a
machine shared with other work, the figure of the work; the wall-clock figure beside it),
over the whole run and over its first 20 s, which every run shares (the same work, so the
record's cost is what differs; later seconds are other phases of the motion). The memory must
not grow with the stop time: the 2000 s run within 1.2 times the 20 s run's peak, its steps/s
within 10 % of the 20 s run's.
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from freefloat import DIST_DIR  # noqa: E402

#: The simulated seconds every run shares: a rate over them compares like with like.
FIRST = 20.0


def child(ssp: str, stop: float, fmt: str, record: list[str]) -> None:
    """One run in this process; prints its figures as JSON."""
    from freefloat.cosim.master import Master, Recording
    from freefloat.report.analysis import rms_of_run

    with tempfile.TemporaryDirectory() as out:
        rec = Recording(out=out, formats=[fmt], squares=["controller.e_p"])
        with Master(ssp, "Composite", record=record) as m:
            m.initialize(stop=stop, progress=False, recording=rec)
            c0 = time.process_time()
            m.step_until(min(stop, FIRST))
            first = time.process_time() - c0
            m.step_until(stop)
            cpu = time.process_time() - c0
            m.terminate()  # the chunks merged into one file
            r = m.result()
        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024  # Linux: KiB
        size = sum(f.stat().st_size for f in r.files)
    print(json.dumps({"stop": stop, "steps": r.steps, "wall": r.wall_time, "cpu": cpu,
                      "first": first, "first_steps": round(min(stop, FIRST) / 1e-3),
                      "peak": peak, "rms": rms_of_run(r), "bytes": size}))


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--ssp", default=str(DIST_DIR / "freefloat.ssp"))
    p.add_argument("--stops", type=float, nargs="+", default=[20.0, 200.0, 2000.0])
    p.add_argument("--format", choices=["parquet", "csv"], default="parquet")
    p.add_argument("--record", action="append", default=None)
    p.add_argument("--child", type=float, help=argparse.SUPPRESS)
    args = p.parse_args()
    record = args.record or ["plant.ee.r"]
    if args.child is not None:
        child(args.ssp, args.child, args.format, record)
        return 0
    runs = []
    for stop in args.stops:
        cmd = [sys.executable, __file__, "--ssp", args.ssp, "--format", args.format,
               "--child", str(stop)] + [a for r in record for a in ("--record", r)]
        done = subprocess.run(cmd, capture_output=True, text=True, check=False)
        if done.returncode != 0:
            print(done.stderr, file=sys.stderr)
            return 1
        runs.append(json.loads(done.stdout.splitlines()[-1]))
    print(f"Composite, record {', '.join(record)}, {args.format}, step 1 ms")
    print(f"{'stop [s]':>9} {'steps':>9} {'peak RSS [MB]':>14} {'x first':>8} "
          f"{'steps/s cpu':>12} {'first 20 s':>11} {'x first':>8} {'steps/s wall':>13} "
          f"{'file [MB]':>10} {'RMS eq. 28 [m]':>15}")
    base = runs[0]
    rate0 = base["first_steps"] / base["first"]
    for r in runs:
        rate, first = r["steps"] / r["cpu"], r["first_steps"] / r["first"]
        print(f"{r['stop']:9g} {r['steps']:9d} {r['peak'] / 1e6:14.1f} "
              f"{r['peak'] / base['peak']:8.2f} {rate:12.0f} {first:11.0f} "
              f"{first / rate0:8.2f} {r['steps'] / r['wall']:13.0f} {r['bytes'] / 1e6:10.1f} "
              f"{r['rms']:15.9f}")
    last = runs[-1]
    ok_mem = last["peak"] <= 1.2 * base["peak"]
    # Over the same 20 s within 10 %, and over the whole run no slower than that less 10 %
    # (later seconds are other phases of the motion, whose cost is the plant's, not the
    # record's).
    ok_rate = abs(last["first_steps"] / last["first"] / rate0 - 1) <= 0.10 and \
        last["steps"] / last["cpu"] >= 0.9 * rate0
    print(f"{last['stop']:g} s against {base['stop']:g} s: peak memory "
          f"{'within' if ok_mem else 'NOT within'} 1.2x, steps/s "
          f"{'within' if ok_rate else 'NOT within'} 10 %")
    return 0


if __name__ == "__main__":
    sys.exit(main())
