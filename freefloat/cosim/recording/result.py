"""Collecting the result of a run: the recorded rows as a structured array, `time` first,
with the columns that changes acted on (DESIGN §8, §15).

The columns known when a run starts (the recorded outputs, the columns of changes made before
and of the scenario's events) are buffered from point 0 (`plan`); a change made between steps
on another column adds it from then on (in memory only), and collect fills in its earlier
values where they follow from what was recorded: a consumer's input is its producer's output
through the connection's transformation until a modifier acts on it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Protocol, Sequence

import numpy as np

from freefloat.cosim.loading.binding import start_value

if TYPE_CHECKING:
    from freefloat.cosim.changes.modifiers import Changes
    from freefloat.cosim.loading.buffers import Buffers
    from freefloat.cosim.recording.recorder import Recorder


class Stepping(Protocol):
    """What collecting reads of a stepped run (freefloat.cosim.stepping.loop.Stepping is one;
    the recording folder does not import the stepping one)."""
    b: Buffers
    recorder: Recorder
    parameters: dict[str, float]
    t0: float
    h: float
    k: int
    wall: float

    def summary(self) -> dict: ...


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
    sums: dict[str, float] = field(default_factory=dict)
    # Recording.squares: the sum of squares of each group over every communication point
    points: int = 0                # communication points the sums cover (steps + 1)
    record_interval: float | None = None  # s between recorded points; None: every point
    status: str = "complete"       # "complete", "interrupted", "error: <message>", "running"
    files: list = field(default_factory=list)  # the result files written (Paths)
    pacing: dict | None = None     # real-time pacing: factor, max_lag (s), overrun_steps

    @property
    def names(self) -> tuple[str, ...]:
        """The column names, 'time' first."""
        return self.data.dtype.names

    def column(self, name: str) -> np.ndarray:
        """One column's values (a view)."""
        return self.data[name]

    def table(self, names: Sequence[str] | None = None, max_points: int | None = None
              ) -> np.ndarray:
        """'time' and the named columns (default all), every stride-th row from the first so
        that at most max_points remain (for figures of any run length)."""
        data = self.data if names is None else self.data[["time", *names]]
        if max_points is not None and len(data) > max_points:
            data = data[::-(-len(data) // max_points)]
        return data


def plan(b: Buffers, changes: Changes) -> tuple[list[str], list[int], list[int],
                                                 list[tuple[str, float]]]:
    """The columns after 'time' known when a run starts: names, their y positions, u
    positions and free variables (name, start value), in the order collect gives them."""
    shown_y, shown_u = set(changes.shown_y), set(changes.shown_u)
    bases = {name: state.base for name, state in changes.free.items()}
    for e in changes.events:
        t = e.target
        if t.kind == "output":
            shown_y.add(t.index)
            shown_u.update(changes.consumers[t.index])
        elif t.kind == "input":
            shown_u.add(t.index)
        elif t.name not in bases:
            bases[t.name] = start_value(changes.system.components[t.component], t.variable)
    rec = [int(i) for i in b.record_index]
    extra_y = [i for i in sorted(shown_y) if i not in set(rec)]
    u_cols = sorted(shown_u)
    names = list(b.record_names) + [b.y_names[i] for i in extra_y] + \
        [b.u_names[p] for p in u_cols] + list(bases)
    return names, rec + extra_y, u_cols, list(bases.items())


def collect(run: Stepping, changes: Changes, variant: str, schedule: str,
            ignored: list[str]) -> SimulationResult:
    """The recorded rows of points 0..k of an in-memory run: 'time', the recorded outputs,
    then where a modifier acted the producer's output and what each consumer got, and the
    values of changed free variables."""
    rows = run.recorder.count
    names, block = columns(run, changes, rows)
    dtype = np.dtype([("time", np.float64)] + [(c, np.float64) for c in names])
    data = np.empty((rows, len(names) + 1))
    data[:, 0] = run.t0 + np.arange(rows) * run.recorder.every * run.h
    data[:, 1:] = block
    return SimulationResult(data.view(dtype).reshape(-1), dict(run.parameters), variant,
                            run.t0, run.t0 + run.k * run.h, run.h, run.k, run.wall, schedule,
                            ignored, changed(run.b, changes), **run.summary())


def changed(b: Buffers, changes: Changes) -> list[tuple[str, str | None]]:
    """(changed column, producer column or None) for each column a change showed in."""
    return [(b.u_names[p], b.y_names[int(b.u_source[p])]) for p in sorted(changes.shown_u)] \
        + [(name, None) for name in changes.free]


def columns(run: Stepping, changes: Changes, rows: int) -> tuple[list[str], np.ndarray]:
    """Names and values of the result's columns after 'time'."""
    b, rec = run.b, run.recorder
    y_cols = [int(i) for i in b.record_index]
    y_cols += [i for i in sorted(changes.shown_y) if i not in set(y_cols)]
    u_cols = sorted(changes.shown_u)
    names = [b.y_names[i] for i in y_cols] + [b.u_names[p] for p in u_cols] + \
        list(changes.free)
    block = np.empty((rows, len(names)))
    for j, i in enumerate(y_cols):
        block[:, j] = rec.column("y", i)
    for j, p in enumerate(u_cols):
        block[:, len(y_cols) + j] = _u_column(run, changes, p)
    ks = np.arange(rows) * rec.every
    for j, state in enumerate(changes.free.values()):
        col = block[:, len(y_cols) + len(u_cols) + j]
        col[:] = float(state.base)
        for k in sorted(state.log):
            col[ks >= k] = float(state.log[k])
    return names, block


def _u_column(run: Stepping, changes: Changes, p: int) -> np.ndarray:
    """A consumer's input; before it was buffered (no modifier acted on it yet), its
    producer's recorded output through the connection's transformation, as the loop computes
    it (NaN where the producer was not recorded either)."""
    col = run.recorder.column("u", p)
    missing = np.isnan(col)
    if missing.any():
        op = changes.u_op[p]
        v = run.recorder.column("y", int(run.b.u_source[p]))[missing]
        if op.factor is not None:
            v = v * op.factor[p - op.first]
            v += op.offset[p - op.first]
        col[missing] = v
    return col
