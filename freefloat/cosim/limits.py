"""What a run may ask for, checked before anything is allocated."""

from __future__ import annotations

import math

from freefloat.errors import RunSizeError

# The master keeps every communication point of every transferred value in memory (8 bytes
# each); 2 GiB is ~1.3 million points of the full FreeFloat system (20 minutes at 1 ms).
MAX_RECORD_BYTES = 2 << 30


def check_points(t0: float, t1: float, h: float, values: int) -> int:
    """The number of steps from t0 to t1 with step h, rounded; raises RunSizeError when the
    run's record (values per point, doubles) would exceed MAX_RECORD_BYTES.

    Parameters:
        t0, t1: start and stop time in s.
        h: communication step in s (> 0).
        values: values kept per communication point.
    """
    ratio = (t1 - t0) / h
    per_point = 8 * max(values, 1)
    if not math.isfinite(ratio) or (abs(ratio) + 1) * per_point > MAX_RECORD_BYTES:
        need = "more memory than exists" if not math.isfinite(ratio) else \
            f"{(abs(ratio) + 1) * per_point / 2**30:.3g} GiB"
        raise RunSizeError(f"step {h:g} s from {t0:g} to {t1:g} s gives {ratio:.3g} "
                           f"communication points: their record needs {need} (limit "
                           f"{MAX_RECORD_BYTES / 2**30:g} GiB); give a larger step or a "
                           "shorter run")
    return round(ratio)
