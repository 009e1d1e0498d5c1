"""Cost of one evaluation of the controller law (fmi2GetReal after fmi2SetReal of qd).

Loads a controller FMU (an archive or an extracted directory) with fmpy, sets the seven joint
rates and gets qdd_cmd and s in a loop, and subtracts the same loop with an empty fmi2SetReal
(no values) in place of the get, so that the Python and ctypes cost of a call cancels; batch
by batch alternating. Prints best minus best (the figures least disturbed by other load) and
median minus median over the batches, in us per evaluation.

    python bench/ctrl_eval.py [FMU] [--batches 30] [--per-batch 1000]
"""

from __future__ import annotations

import argparse
import ctypes
import math
import shutil
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "py"))  # interop.py's started_slave

from fmpy import extract  # noqa: E402
from interop import started_slave  # noqa: E402

DEFAULT = ROOT / "dist" / "controller.fmu"


def _loop(set_real, get_real, c, vin, bi, vout, bo, n: int, k0: int, with_get: bool) -> float:
    t0 = time.perf_counter()
    for k in range(k0, k0 + n):
        for i in range(7):
            bi[i] = 0.01 * math.sin(k * 1e-3 + i)
        set_real(c, vin, 7, bi)
        if with_get:
            get_real(c, vout, len(vout), bo)
        else:  # a call that does nothing, so that the difference keeps no ctypes overhead
            set_real(c, vin, 0, bi)
    return time.perf_counter() - t0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("fmu", nargs="?", default=str(DEFAULT))
    ap.add_argument("--batches", type=int, default=30)
    ap.add_argument("--per-batch", type=int, default=1000)
    args = ap.parse_args(argv)
    path = Path(args.fmu).resolve()
    unzipped = str(path) if path.is_dir() else extract(str(path))
    s, md = started_slave(unzipped, "c")
    vr = {v.name: v.valueReference for v in md.modelVariables}
    ins = [vr[f"qd[{i}]"] for i in range(1, 8)]
    outs = [vr[f"qdd_cmd[{i}]"] for i in range(1, 8)] + [vr[f"s[{i}]"] for i in range(1, 7)]
    vin = (ctypes.c_uint * 7)(*ins)
    vout = (ctypes.c_uint * len(outs))(*outs)
    bi = (ctypes.c_double * 7)()
    bo = (ctypes.c_double * len(outs))()
    f = s._functions
    n = args.per_batch
    with_get, set_only = [], []
    for b in range(args.batches):
        for with_, times in ((True, with_get), (False, set_only)):
            t = _loop(f["fmi2SetReal"], f["fmi2GetReal"], s.component, vin, bi, vout, bo, n,
                      b * n, with_)
            times.append(t / n * 1e6)
    s.terminate()
    s.freeInstance()
    if not path.is_dir():
        shutil.rmtree(unzipped, ignore_errors=True)
    best = min(with_get) - min(set_only)
    median = statistics.median(with_get) - statistics.median(set_only)
    print(f"{md.modelName}: evaluation (get after set) best {best:.2f} us, "
          f"median {median:.2f} us ({args.batches} batches of {n})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
