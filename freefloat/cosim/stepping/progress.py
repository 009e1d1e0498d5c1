"""A dependency-free progress bar on stderr for long runs."""

from __future__ import annotations

import sys
import time
from typing import TextIO

#: Runs with fewer macro steps finish too fast for a bar to help.
MIN_STEPS = 2000


class Progress:
    """Draws `[#####.....]  50%  t = 10.000 s` (or a note) on one line, at most every 0.25 s.

    Parameters:
        total: number of macro steps.
        enabled: True/False, or None for "when the stream is a terminal and the run is long".
        stream: where to draw (default stderr).
    """

    def __init__(self, total: int, enabled: bool | None = None,
                 stream: TextIO | None = None) -> None:
        self.stream = stream or sys.stderr
        if enabled is None:
            enabled = total >= MIN_STEPS and getattr(self.stream, "isatty", lambda: False)()
        self.enabled, self.total = bool(enabled) and total > 0, total
        self._next = 0.0

    def update(self, done: int, t: float | None = None, note: str | None = None) -> None:
        """done of total; after the bar 't = ... s', or `note` instead."""
        if not self.enabled:
            return
        now = time.monotonic()
        if now < self._next and done < self.total:
            return
        self._next = now + 0.25
        frac = done / self.total
        bar = "#" * int(30 * frac)
        note = f"t = {t:.3f} s" if note is None else note
        self.stream.write(f"\r[{bar:<30}] {100 * frac:5.1f}%  {note}\x1b[K")
        self.stream.flush()

    def close(self) -> None:
        if self.enabled:
            self.stream.write("\n")
            self.stream.flush()
