"""Recording a run in bounded memory (DESIGN §15): a fixed-size buffer of the recorded columns,
filled by the stepping loops (the C loop writes into it directly) at every `every`-th point
t0 + k·every·h, and handed chunk by chunk to its writers (writer.Writer): in memory (the rows
become the SimulationResult), `result.parquet` and `result.csv`.

The last recorded row stays in the buffer until the next point to record arrives, so that a
change between steps, which propagates the current point again, can still rewrite it; a chunk
is written only when the buffer is full and a new row needs its place, or when the run ends.

While the run goes, Parquet chunks are separate files in `<stem>.parquet.parts/` (each written
under a temporary name and renamed, so a killed process leaves only whole chunks, each a
readable Parquet file); when the run ends, however it ends, they are merged into one
`<stem>.parquet` whose metadata holds the status. `<stem>.json` holds the same metadata, with
status "running" until then: a killed run leaves that (resultfile.load_result reads both).
"""

from __future__ import annotations

import contextlib
import re
import signal
import threading
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Sequence

import numpy as np

from freefloat.cosim.loading.buffers import matches
from freefloat.cosim.recording.writer import Chunk
from freefloat.errors import OutputError, SspError

if TYPE_CHECKING:
    from freefloat.cosim.loading.buffers import Buffers
    from freefloat.cosim.recording.record import RunRecord
    from freefloat.cosim.recording.writer import Writer

FORMATS = ("csv", "parquet")
#: Bytes of the record buffer (rows of the recorded columns): big enough that writing a chunk
#: costs nothing against the steps that filled it, small against the process (Parquet's
#: encoder takes a few times a chunk while it writes one).
CHUNK_BYTES = 512 << 10
#: Rows of the buffer at least: a wide record's row groups stay few (the Parquet footer, held
#: in memory until the file closes, grows with row groups times columns).
MIN_CHUNK_ROWS = 8192


@dataclass
class Recording:
    """How a run records; the default keeps every point in memory.

    out: directory of the result files (`<stem>.parquet`, `<stem>.csv`, `<stem>.json`);
        None: in memory only.
    formats: of "parquet" and "csv", the files to write (with out).
    interval: seconds between recorded points, a whole multiple of the step (None: every
        point); points t0 + k·interval exactly.
    squares: outputs (names or prefixes, as record) whose sum of squares over every point the
        run keeps (SimulationResult.sums): the RMS of eq. 28 for any record interval.
    stem: the result files' name without suffix.
    metadata: text added to the files' metadata (e.g. the command line).
    chunk_rows: rows of the record buffer, a chunk of the files (None: CHUNK_BYTES of them,
        at least MIN_CHUNK_ROWS).
    """
    out: str | Path | None = None
    formats: Sequence[str] = ("parquet",)
    interval: float | None = None
    squares: Sequence[str] = ()
    stem: str = "result"
    metadata: dict[str, str] = field(default_factory=dict)
    chunk_rows: int | None = None

    def every(self, h: float) -> int:
        """The record interval in steps; raises unless it is a whole number of them."""
        if self.interval is None:
            return 1
        ratio = float(self.interval) / h
        every = round(ratio)
        if not (every >= 1 and abs(ratio - every) <= 1e-9 * max(1.0, ratio)):
            raise SspError(f"record interval {self.interval:g} s is not a whole number of "
                           f"communication steps {h:g} s")
        return every

    def checked_formats(self) -> list[str]:
        bad = [f for f in self.formats if f not in FORMATS]
        if bad or not self.formats:
            raise OutputError(f"result format {bad[0] if bad else 'none'!r} is not one of "
                              f"{', '.join(FORMATS)}")
        return [f for f in FORMATS if f in self.formats]


class Sums:
    """Running sums of squares of groups of outputs over every communication point: `total`
    over the points before the last one, `last` the last completed point's term (added when
    the next step starts: a change between steps may still propagate that point again).

    Parameters:
        b: the run's value vectors.
        patterns: one group per pattern (see Recording.squares); a pattern matching no output
            read makes no group (the figure does not apply to that system).
    """

    def __init__(self, b: Buffers, patterns: Sequence[str]) -> None:
        self.names, groups = [], []
        for p in patterns:
            found = [i for i, n in enumerate(b.y_names) if matches(n, p)]
            if found:
                self.names.append(p)
                groups.append(sorted(found, key=lambda i: _natural(b.y_names[i])))
        self.index = np.array([i for g in groups for i in g], dtype=np.intp)
        self.end = np.cumsum([len(g) for g in groups], dtype=np.intp)
        self.total = np.zeros(len(groups))
        self.last = np.zeros(len(groups))
        self._groups = groups

    def commit(self) -> None:
        """The last point is final: its term joins the total (as the C loop does)."""
        self.total += self.last
        self.last[:] = 0.0

    def update(self, y: np.ndarray) -> None:
        """The terms of the point just propagated, left to right as the C loop adds them."""
        for g, idx in enumerate(self._groups):
            s = 0.0
            for i in idx:
                v = float(y[i])
                s += v * v
            self.last[g] = s

    def values(self) -> dict[str, float]:
        return {n: float(t + s) for n, t, s in zip(self.names, self.total, self.last)}


def _natural(name: str) -> list:
    """'a.e[10]' after 'a.e[9]'."""
    return [int(p) if p.isdigit() else p for p in re.split(r"(\d+)", name)]


@contextlib.contextmanager
def _sigint_held():
    """SIGINT blocked for the calling thread (delivered, and Python's KeyboardInterrupt raised,
    when the block ends); a no-op off the main thread or where signals cannot be masked."""
    held = hasattr(signal, "pthread_sigmask") and \
        threading.current_thread() is threading.main_thread()
    if held:
        old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        if held:
            signal.pthread_sigmask(signal.SIG_SETMASK, old)


class Recorder:
    """The bounded buffer of one run and its writers.

    Parameters:
        names: the columns after time: those of rec_y, of rec_u, then of `free`.
        rec_y, rec_u: positions in y and u of the buffered columns.
        free: (name, start value) of changed free variables, whose columns the writers fill
            from `changes.free` (their values are piecewise constant: a log, not a buffer).
        changes: the run's modifiers.Changes.
        every, t0, h: the record's points t0 + k·every·h.
        sinks: the writers (sinks.writers): in memory or to files.
        chunk_rows: the buffer's rows (see Recording).
    """

    def __init__(self, names: list[str], rec_y: list[int], rec_u: list[int],
                 free: list[tuple[str, float]], changes, every: int, t0: float, h: float,
                 sinks: list[Writer], chunk_rows: int | None = None) -> None:
        self.names, self.free, self.changes = names, free, changes
        self.rec_y = np.array(rec_y, dtype=np.intp)
        self.rec_u = np.array(rec_u, dtype=np.intp)
        self.every, self.t0, self.h, self.sinks = every, t0, h, sinks
        width = max(len(rec_y) + len(rec_u), 1)
        self.capacity = max(1, chunk_rows) if chunk_rows is not None else \
            max(MIN_CHUNK_ROWS, CHUNK_BYTES // (8 * width))
        # Written now (NaN), so that the process's memory is what it will stay, not what a
        # short run happened to touch.
        self.rows = np.full((self.capacity, len(rec_y) + len(rec_u)), np.nan)
        self.fill = 0      # rows in the buffer
        self.written = 0   # rows handed to the writers before them
        # The writer whose rows the in-memory result is collected from; None: files only.
        self.keeper = next((s for s in sinks if s.keeps_rows), None)

    @property
    def in_memory(self) -> bool:
        """The rows are kept in memory (the result is collected), not only in files."""
        return self.keeper is not None

    @property
    def count(self) -> int:
        """Rows recorded so far."""
        return self.written + self.fill

    def push(self, k: int, y: np.ndarray, u: np.ndarray) -> None:
        """Records point k if it is a point of the record: a new row, or the last one again
        when the point was propagated again."""
        if k % self.every:
            return
        row = k // self.every
        if row == self.count - 1 and self.fill:
            r = self.fill - 1
        elif row == self.count:
            if self.fill == self.capacity:
                self.flush()
            r = self.fill
        else:
            raise RuntimeError(f"record: point {k} after row {self.count - 1}")  # a bug
        n = self.rec_y.size
        self.rows[r, :n] = y[self.rec_y]
        self.rows[r, n:] = u[self.rec_u]
        # Counted once written: a Ctrl-C (KeyboardInterrupt between two bytecodes) in the
        # middle of a row loses that row, never leaves a row of stale values behind.
        self.fill = max(self.fill, r + 1)

    def flush(self) -> None:
        """Hands the buffered rows to the writers, with Ctrl-C held back while they write.

        A Ctrl-C that came before the mask (during the C loop that calls this) still raises
        KeyboardInterrupt in the middle of the writes; the chunk then stays buffered and the
        flush of close() writes it again. Each writer's write is keyed by the chunk's first
        row (``Chunk.first``) and replaces what an interrupted write of that
        chunk left, so a chunk is never written twice."""
        if not self.fill:
            return
        with _sigint_held():
            self._flush()

    def _flush(self) -> None:
        ks = (self.written + np.arange(self.fill)) * self.every
        chunk = Chunk(first=self.written, time=self.t0 + ks * self.h,  # t0 + k·h, as collect
                      block=self.rows[:self.fill],
                      free=[self._free(name, base, ks) for name, base in self.free],
                      y=self.rec_y, u=self.rec_u)
        for sink in self.sinks:
            sink.write(chunk)
        # One statement (no interrupt between the two stores): the chunk is written.
        self.written, self.fill = self.written + self.fill, 0

    def _free(self, name: str, base: float, ks: np.ndarray) -> np.ndarray:
        state = self.changes.free.get(name)
        col = np.full(ks.size, float(base if state is None else state.base))
        if state is not None:
            for k in sorted(state.log):
                col[ks >= k] = float(state.log[k])
        return col

    def column(self, kind: str, index: int) -> np.ndarray:
        """In memory: every recorded value of column ("y" or "u", position), a new array;
        NaN where it was not buffered."""
        head = self.keeper.column(kind, index, self.written)
        where = np.flatnonzero((self.rec_y if kind == "y" else self.rec_u) == index)
        if not where.size:
            return np.concatenate([head, np.full(self.fill, np.nan)])
        j = int(where[0]) + (0 if kind == "y" else self.rec_y.size)
        return np.concatenate([head, self.rows[:self.fill, j]])

    def widen(self, y_cols: list[int], u_cols: list[int]) -> None:
        """More buffered columns from now on (in memory only: a file's columns are fixed when
        it is opened); the buffered rows get NaN in them (collect fills in what it can). A C
        plan pointing into the buffer must be attached to it again (stepping.loop does)."""
        old_y, old_u = self.rec_y.size, self.rec_u.size
        self.rec_y = np.concatenate([self.rec_y, np.array(y_cols, dtype=np.intp)])
        self.rec_u = np.concatenate([self.rec_u, np.array(u_cols, dtype=np.intp)])
        rows = np.full((self.capacity, self.rec_y.size + self.rec_u.size), np.nan)
        rows[:self.fill, :old_y] = self.rows[:self.fill, :old_y]
        rows[:self.fill, self.rec_y.size:self.rec_y.size + old_u] = \
            self.rows[:self.fill, old_y:old_y + old_u]
        self.rows = rows

    def close(self, record: RunRecord) -> None:
        """Writes what is buffered and closes every writer with the run's record."""
        try:
            self.flush()
        finally:
            for sink in self.sinks:
                sink.close(record)
