"""The step cost of a capture run (DESIGN §17) against the Table 4 runs': the variant Capture
(six FMUs: the target's added) and Composite (the same law, five FMUs) over the same 20 s at
1 ms in our master, best of --runs interleaved runs (the machine may be shared). Prints the
wall time per communication step of the stepping loop (loading excluded) and the ratio, which
the issue asks to stay within 10 %.

    .venv/bin/python bench/bench_capture.py [--ssp dist/freefloat.ssp] [--stop 20] [--runs 3]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from freefloat import DIST_DIR, simulate  # noqa: E402

VARIANTS = {"table4 (Composite)": "Composite", "capture (Capture)": "Capture"}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--ssp", default=str(DIST_DIR / "freefloat.ssp"))
    p.add_argument("--stop", type=float, default=20.0)
    p.add_argument("--runs", type=int, default=3)
    args = p.parse_args(argv)
    best: dict[str, float] = {}
    for _ in range(args.runs):
        for label, variant in VARIANTS.items():
            r = simulate(args.ssp, variant, stop=args.stop, record=["plant.captured"],
                         progress=False)
            per_step = r.wall_time / r.steps
            best[label] = min(best.get(label, per_step), per_step)
    for label, cost in best.items():
        print(f"{label:22s} {cost * 1e6:8.2f} us/step")
    ratio = best["capture (Capture)"] / best["table4 (Composite)"]
    print(f"capture / table4       {ratio:8.3f}  ({'within' if ratio <= 1.10 else 'beyond'} "
          "the 10 % of the issue)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
