"""Collecting the result of a run: the recorded rows as a structured array, `time` first,
with the columns that changes acted on (DESIGN §8)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from freefloat.cosim.buffers import Buffers
    from freefloat.cosim.modifiers import Changes
    from freefloat.cosim.stepping import Stepping


@dataclass
class SimulationResult:
    """What a run returns."""
    data: np.ndarray               # structured: 'time', then 'component.variable' columns
    parameters: dict[str, float]   # 'component.variable' -> value after initialization
    variant: str                   # the .ssd that was run
    start: float
    stop: float
    step: float
    steps: int                     # macro steps taken
    wall_time: float               # seconds spent in the simulation loop
    schedule: str                  # the transfer order, for the record
    ignored: list[str]             # bound parameters matching no FMU variable
    changed: list[tuple[str, str | None]] = field(default_factory=list)
    # columns a modifier or a set acted on: (consumer input or free variable, producer output
    # feeding it, None for a free variable)


def collect(run: Stepping, changes: Changes, variant: str, schedule: str,
            ignored: list[str]) -> SimulationResult:
    """The rows of points 0..k of a run: 'time', the recorded outputs, then where a modifier
    acted the producer's output and what each consumer got, and the values of changed free
    variables."""
    rows = run.k + 1
    names, block = columns(run, changes, rows)
    dtype = np.dtype([("time", np.float64)] + [(c, np.float64) for c in names])
    data = np.empty((rows, len(names) + 1))
    data[:, 0] = run.t0 + np.arange(rows) * run.h
    data[:, 1:] = block
    return SimulationResult(data.view(dtype).reshape(-1), dict(run.parameters), variant,
                            run.t0, run.t0 + run.k * run.h, run.h, run.k, run.wall, schedule,
                            ignored, changed(run.b, changes))


def changed(b: Buffers, changes: Changes) -> list[tuple[str, str | None]]:
    """(changed column, producer column or None) for each column a change showed in."""
    return [(b.u_names[p], b.y_names[int(b.u_source[p])]) for p in sorted(changes.shown_u)] \
        + [(name, None) for name in changes.free]


def columns(run: Stepping, changes: Changes, rows: int) -> tuple[list[str], np.ndarray]:
    """Names and values of the result's columns after 'time'."""
    b = run.b
    rec = list(b.record_index)
    extra_y = [i for i in sorted(changes.shown_y) if i not in set(rec)]
    u_cols = sorted(changes.shown_u)
    names = list(b.record_names) + [b.y_names[i] for i in extra_y] + \
        [b.u_names[p] for p in u_cols] + list(changes.free)
    block = np.empty((rows, len(names)))
    ny = len(rec) + len(extra_y)
    block[:, :ny] = run.Y[:rows, rec + extra_y]
    block[:, ny:ny + len(u_cols)] = run.U[:rows, u_cols]
    for j, state in enumerate(changes.free.values()):
        col = block[:, ny + len(u_cols) + j]
        col[:] = float(state.base)
        for k in sorted(state.log):
            if k < rows:
                col[k:] = float(state.log[k])
    return names, block
