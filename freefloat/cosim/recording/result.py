"""Collecting the result of a run: the recorded rows as a structured array, `time` first,
with the columns that changes acted on (DESIGN §8, §15).

The columns known when a run starts (the recorded outputs, the columns of changes made before
and of the scenario's events) are buffered from point 0 (`plan`); a change made between steps
on another column adds it from then on (in memory only), and collect fills in its earlier
values where they follow from what was recorded: a consumer's input is its producer's output
through the connection's transformation until a modifier acts on it.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Sequence

import numpy as np

from freefloat.cosim.loading.binding import start_value
from freefloat.cosim.recording.record import RunRecord, ShowsRecord

if TYPE_CHECKING:
    from freefloat.cosim.changes.modifiers import Changes
    from freefloat.cosim.loading.buffers import Buffers
    from freefloat.cosim.recording.recorder import Recorder


@dataclass
class SimulationResult(ShowsRecord):
    """What a run in memory returns: its rows and its record, whose fields are attributes
    (r.variant, r.start, r.stop, r.step, r.steps, r.wall_time, r.sums, r.status, ...)."""
    data: np.ndarray               # structured: 'time', then 'component.variable' columns
    record: RunRecord
    files: list = field(default_factory=list)  # the result files written (Paths)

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


def collect(record: RunRecord, rec: Recorder, b: Buffers, changes: Changes
            ) -> SimulationResult:
    """The recorded rows of points 0..k of an in-memory run (`record`, the stepping's record
    of it so far): 'time', the recorded outputs, then where a modifier acted the producer's
    output and what each consumer got, and the values of changed free variables."""
    rows = rec.count
    names, block = columns(rec, b, changes, rows)
    dtype = np.dtype([("time", np.float64)] + [(c, np.float64) for c in names])
    data = np.empty((rows, len(names) + 1))
    data[:, 0] = record.start + np.arange(rows) * rec.every * record.step
    data[:, 1:] = block
    return SimulationResult(data.view(dtype).reshape(-1), replace(
        record, columns=names, changed=changed(b, sorted(changes.shown_u), changes.free)))


def changed(b: Buffers, u_positions: Sequence[int], free: Sequence[str]
            ) -> list[tuple[str, str | None]]:
    """The record's `changed`: (consumer input, the producer output feeding it) for each input
    a change shows, then (free variable, None) for each changed free variable."""
    return [(b.u_names[p], b.y_names[int(b.u_source[p])]) for p in u_positions] \
        + [(name, None) for name in free]


def columns(rec: Recorder, b: Buffers, changes: Changes, rows: int
            ) -> tuple[list[str], np.ndarray]:
    """Names and values of the result's columns after 'time'."""
    y_cols = [int(i) for i in b.record_index]
    y_cols += [i for i in sorted(changes.shown_y) if i not in set(y_cols)]
    u_cols = sorted(changes.shown_u)
    names = [b.y_names[i] for i in y_cols] + [b.u_names[p] for p in u_cols] + \
        list(changes.free)
    block = np.empty((rows, len(names)))
    for j, i in enumerate(y_cols):
        block[:, j] = rec.column("y", i)
    for j, p in enumerate(u_cols):
        block[:, len(y_cols) + j] = _u_column(rec, b, changes, p)
    ks = np.arange(rows) * rec.every
    for j, state in enumerate(changes.free.values()):
        col = block[:, len(y_cols) + len(u_cols) + j]
        col[:] = float(state.base)
        for k in sorted(state.log):
            col[ks >= k] = float(state.log[k])
    return names, block


def _u_column(rec: Recorder, b: Buffers, changes: Changes, p: int) -> np.ndarray:
    """A consumer's input; before it was buffered (no modifier acted on it yet), its
    producer's recorded output through the connection's transformation, as the loop computes
    it (NaN where the producer was not recorded either)."""
    col = rec.column("u", p)
    missing = np.isnan(col)
    if missing.any():
        op = changes.u_op[p]
        v = rec.column("y", int(b.u_source[p]))[missing]
        if op.factor is not None:
            v = v * op.factor[p - op.first]
            v += op.offset[p - op.first]
        col[missing] = v
    return col
