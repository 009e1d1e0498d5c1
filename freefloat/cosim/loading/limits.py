"""What a run may ask for, checked before anything is allocated or written."""

from __future__ import annotations

import math
import shutil
from pathlib import Path

from freefloat.errors import RunSizeError

# A run in memory keeps its recorded points (8 bytes a value); 2 GiB is ~90 million values
# (an hour at 1 ms of 25 columns). A streamed run keeps a bounded buffer; its file is limited
# to 64 GiB and the free space where it goes (the size before Parquet's compression).
MAX_RECORD_BYTES = 2 << 30
MAX_FILE_BYTES = 64 << 30


def count_points(t0: float, t1: float, h: float) -> int:
    """The number of steps from t0 to t1 with step h, rounded; raises RunSizeError when it is
    not a finite number (the record's size is checked by check_points)."""
    ratio = (t1 - t0) / h
    if not math.isfinite(ratio):
        raise RunSizeError(f"step {h:g} s from {t0:g} to {t1:g} s gives {ratio:.3g} "
                           "communication points: no record holds them; give a larger step")
    return round(ratio)


def check_points(t0: float, t1: float, h: float, values: int, every: int = 1,
                 out: str | Path | None = None) -> int:
    """The number of steps from t0 to t1 with step h, rounded; raises RunSizeError when the
    record (values per recorded point, every `every`-th point) would exceed MAX_RECORD_BYTES
    in memory, or with `out` (a streamed run) MAX_FILE_BYTES or the free space there.

    Parameters:
        t0, t1: start and stop time in s.
        h: communication step in s (> 0).
        values: values recorded per point (with time).
        every: the record interval in steps.
        out: the directory of a streamed run's files; None: in memory.
    """
    ratio = (t1 - t0) / h
    per_point = 8 * max(values, 1)
    need = (abs(ratio) / every + 1) * per_point if math.isfinite(ratio) else math.inf
    if out is None:
        limit, where = MAX_RECORD_BYTES, f"limit {MAX_RECORD_BYTES / 2**30:g} GiB in memory"
    else:
        free = shutil.disk_usage(out).free
        limit = min(MAX_FILE_BYTES, free)
        where = f"limit {MAX_FILE_BYTES / 2**30:g} GiB a file" if limit == MAX_FILE_BYTES \
            else f"{free / 2**30:.3g} GiB free in {out}"
    if need > limit:
        size = "more than exists" if not math.isfinite(need) else f"{need / 2**30:.3g} GiB"
        raise RunSizeError(f"step {h:g} s from {t0:g} to {t1:g} s gives {ratio:.3g} "
                           f"communication points: their record needs {size} ({where}); "
                           "give a larger step, a record interval or a shorter run")
    return round(ratio)
