"""Real-time pacing (DESIGN §15): the loop sleeps so that simulated time follows wall time
times a factor. It only waits between steps, so no number of the run changes.

The loop runs in stretches of about a millisecond of wall time (at least one step); after
each the pacer sleeps until the stretch's end is due, t_start + (t_k - t_start) / factor on
the wall clock measured from the first step. A stretch that ends after it was due has
overrun: its steps are counted and the largest lag kept.
"""

from __future__ import annotations

import math
import time

from freefloat.errors import ScenarioError


class Pacer:
    """Parameters:
        factor: simulated seconds per wall-clock second (1: real time; > 0).
        h: the communication step in s.
    """

    #: Wall time of one stretch between sleeps: the pacing's resolution.
    QUANTUM = 1e-3

    def __init__(self, factor: float, h: float) -> None:
        if not (math.isfinite(factor) and factor > 0):
            raise ScenarioError(f"real-time factor {factor!r} is not a positive number")
        self.factor, self.h = float(factor), h
        self.stretch = max(1, int(self.QUANTUM * self.factor / h))
        self.max_lag, self.overrun_steps = 0.0, 0
        self._wall0 = self._k0 = None

    def begin(self, k: int) -> None:
        """Anchors the wall clock at point k (each advance starts afresh: the time a script
        spends between its steps is not the simulation's)."""
        self._wall0, self._k0 = time.perf_counter(), k

    def wait(self, k_from: int, k: int) -> None:
        """After the steps from k_from to point k: sleeps until point k is due, or counts
        the steps as overrun."""
        due = self._wall0 + (k - self._k0) * self.h / self.factor
        lag = time.perf_counter() - due
        if lag > 0:
            self.max_lag = max(self.max_lag, lag)
            self.overrun_steps += k - k_from
            return
        time.sleep(-lag)

    def summary(self) -> dict:
        return {"factor": self.factor, "max_lag": self.max_lag,
                "overrun_steps": self.overrun_steps}
