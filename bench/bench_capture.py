"""The step cost of a capture run (DESIGN §17) against the Table 4 runs': the variant Capture
(six FMUs: the target's added) and Composite (the same law, five FMUs) over the same 20 s at
1 ms in our master, best of --runs interleaved runs (the machine may be shared). Prints the
wall time per communication step of the stepping loop (loading excluded) and the ratio, which
the issue asks to stay within 10 %, and the Capture run with every output read at its level
of the schedule (as the master read them before DESIGN §8's reads that wait: the controller
and the trajectory twice a point). Then, from one more run of each, where the step goes: µs
per step inside each FMU's fmi2GetReal, fmi2SetReal and fmi2DoStep (the C loop reads a clock
around every call, ~50 ns a call, counted in the calls) and the master's own rest.

    .venv/bin/python bench/bench_capture.py [--ssp dist/freefloat.ssp] [--stop 20] [--runs 3]
"""

from __future__ import annotations

import argparse
import contextlib
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bench_master import timed_calls  # noqa: E402 (this folder: the same call timing)

from freefloat import DIST_DIR, simulate  # noqa: E402
from freefloat.cosim.loading import graph  # noqa: E402

VARIANTS = {"table4 (Composite)": "Composite", "capture (Capture)": "Capture"}
RECORD = ["plant.captured"]
AT_LEVELS = "capture, reads at levels"


@contextlib.contextmanager
def reads_at_levels():
    """The master's schedule with every output read at its level (no read waits)."""
    keep = graph._read_stages
    graph._read_stages = lambda c, o, d, s, levels: dict(levels)
    try:
        yield
    finally:
        graph._read_stages = keep


def breakdown(ssp: str, variant: str, stop: float) -> dict[str, float]:
    """µs per step inside each FMU call of one run, 'rest' the master's own, and 'total'."""
    spent, n, wall, schedule = timed_calls(ssp, variant, RECORD, stop, None)
    out = {k: v / n * 1e6 for k, v in spent.items()}
    out["rest"] = (wall - sum(spent.values())) / n * 1e6
    out["total"] = wall / n * 1e6
    print(f"{variant}: {schedule}")
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--ssp", default=str(DIST_DIR / "freefloat.ssp"))
    p.add_argument("--stop", type=float, default=20.0)
    p.add_argument("--runs", type=int, default=3)
    args = p.parse_args(argv)
    best: dict[str, float] = {}
    runs = {**VARIANTS, AT_LEVELS: "Capture"}
    for _ in range(args.runs):
        for label, variant in runs.items():
            with reads_at_levels() if label == AT_LEVELS else contextlib.nullcontext():
                r = simulate(args.ssp, variant, stop=args.stop, record=RECORD, progress=False)
            per_step = r.wall_time / r.steps
            best[label] = min(best.get(label, per_step), per_step)
    for label, cost in best.items():
        print(f"{label:26s} {cost * 1e6:8.2f} us/step")
    table4 = best["table4 (Composite)"]
    ratio = best["capture (Capture)"] / table4
    print(f"capture / table4           {ratio:8.3f}  ({'within' if ratio <= 1.10 else 'beyond'} "
          "the 10 % of the issue)")
    print(f"reads at levels / table4   {best[AT_LEVELS] / table4:8.3f}")
    print("\nus per step by FMU call (one timed run each):")
    parts = {v: breakdown(args.ssp, v, args.stop) for v in VARIANTS.values()}
    keys = [k for k in dict.fromkeys(k for b in parts.values() for k in b)
            if k not in ("rest", "total")] + ["rest", "total"]
    print(f"{'':24s}" + "".join(f"{v:>12s}" for v in parts))
    for k in keys:
        values = [b.get(k, 0.0) for b in parts.values()]
        if any(x >= 0.005 for x in values):
            print(f"{k:24s}" + "".join(f"{x:12.2f}" for x in values))
    return 0


if __name__ == "__main__":
    sys.exit(main())
