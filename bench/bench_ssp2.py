"""Benchmark of our master on the SSP 2.0 archive of the FMI 3.0 FMUs against the FMI 2.0 archive
(not a test; DESIGN §19): the full Table 4 (20 s at 1 ms, laws none, gradient, composite) from
dist/freefloat.ssp and from dist/freefloat-ssp2.ssp, the position RMS of eq. (28) of each to
every digit with their difference, and the wall time per macro step of the master's loop (C
loop, every point in memory with the Table 4 record), the median of R runs of each archive,
interleaved so that a change of load hits both alike.

    .venv/bin/python bench/bench_ssp2.py [--runs R]
"""

from __future__ import annotations

import argparse
import os
import pathlib
import statistics

from freefloat.cosim.master import simulate
from freefloat.report.analysis import rms_of_run
from freefloat.report.table4 import RECORD, VARIANTS

ROOT = pathlib.Path(__file__).resolve().parents[1]


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--runs", type=int, default=3)
    a = p.parse_args()
    dist = pathlib.Path(os.environ.get("FREEFLOAT_DIST_DIR", ROOT / "dist"))
    archives = {"FMI 2.0 / SSP 1.0": dist / "freefloat.ssp",
                "FMI 3.0 / SSP 2.0": dist / "freefloat-ssp2.ssp"}
    for path in archives.values():
        if not path.is_file():
            raise SystemExit(f"{path} is missing: make build")
    print(f"{'law':<10} {'archive':<18} {'RMS [m]':>24} {'us/step':>9}")
    for law in ("none", "gradient", "composite"):
        variant = VARIANTS[law]
        rms, wall = {}, {k: [] for k in archives}
        for _ in range(a.runs):
            for kind, path in archives.items():
                r = simulate(path, variant, record=RECORD, progress=False)
                rms[kind] = rms_of_run(r)
                wall[kind].append(r.record.wall_time / r.record.steps * 1e6)
        for kind in archives:
            print(f"{law:<10} {kind:<18} {rms[kind]!r:>24} {statistics.median(wall[kind]):9.1f}")
        two, three = rms.values()
        print(f"{law:<10} {'difference':<18} {three - two:>24.3g}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
