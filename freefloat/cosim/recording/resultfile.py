"""Reading the result files of a run (recorder.py writes them): the lazily loaded result of a
streamed run, for runs that finished, failed, were interrupted or killed.

Columns are read when asked for, chunk by chunk: `table(names, max_points)` keeps every
stride-th row of each chunk as it goes, so figures of a run of any length cost the memory of
the figures' points. Parquet is read where it was written (exact doubles); a CSV-only run is
read from its CSV (12 significant digits).
"""

from __future__ import annotations

import io
import json
from pathlib import Path
from typing import Iterator, Sequence

import numpy as np

from freefloat.cosim.recording.record import RunRecord, ShowsRecord
from freefloat.errors import OutputError

INCOMPLETE = "incomplete"  # the status of files whose run did not end (a killed process)


def _files(path: str | Path) -> tuple[Path, str]:
    """(directory, stem) of a result: a directory (stem 'result') or one of its files."""
    p = Path(path)
    if p.is_dir() and not p.name.endswith(".parts"):
        return p, "result"
    name = p.name.removesuffix(".parts")
    for suffix in (".parquet", ".csv", ".json"):
        if name.endswith(suffix):
            return p.parent, name[:-len(suffix)]
    raise OutputError(f"{path}: not a result directory or result file")


def load_result(path: str | Path) -> StreamedResult:
    """The result files of a run: a directory holding result.* or one of the files.

    Parameters:
        path: the directory or a file (`result.parquet`, `result.csv`, `result.json`).
    """
    out, stem = _files(path)
    meta_file = out / f"{stem}.json"
    if not meta_file.is_file():
        raise OutputError(f"{meta_file}: no such result file (the run's metadata)")
    meta = json.loads(meta_file.read_text())
    return StreamedResult(out, stem, meta)


class StreamedResult(ShowsRecord):
    """What a streamed run returns: its record (read from its metadata, whose fields are
    attributes as those of a SimulationResult) and its files; the data stay in the files
    until a column is asked for (`column`, `table`; `data` reads them all)."""

    def __init__(self, out: Path, stem: str, meta: dict) -> None:
        self.meta = meta  # as the files hold it
        self.record = RunRecord.from_json(meta)
        final = out / f"{stem}.parquet"
        parts = out / f"{stem}.parquet.parts"
        self._parquet = [final] if final.is_file() else sorted(parts.glob("part-*.parquet"))
        self._csv = out / f"{stem}.csv"
        if not self._parquet and not self._csv.is_file():
            raise OutputError(f"{out}: no {stem}.parquet, its parts or {stem}.csv")
        self.files = [f for f in (final, self._csv, out / f"{stem}.json") if f.is_file()]
        r = self.record
        # Status running in the files: the process that wrote them was killed.
        self.status = INCOMPLETE if r.status == "running" else r.status
        self.names = ["time", *r.columns]
        self._stop = None if self.status == INCOMPLETE else (r.stop, r.steps)

    @property
    def stop(self) -> float:
        """The last point reached (for a killed run, the last one written)."""
        return self._ends()[0]

    @property
    def steps(self) -> int:
        return self._ends()[1]

    def _ends(self) -> tuple[float, int]:
        if self._stop is None:
            t = self.column("time")
            last = float(t[-1]) if t.size else self.start
            self._stop = (last, round((last - self.start) / self.step))
        return self._stop

    def __len__(self) -> int:
        return sum(len(b["time"]) for b in self._batches(["time"]))

    def column(self, name: str) -> np.ndarray:
        """All values of one column."""
        return self.table([name])[name]

    def table(self, names: Sequence[str] | None = None, max_points: int | None = None
              ) -> np.ndarray:
        """'time' and the named columns (default all) as a structured array; every
        stride-th row from the first, so that at most max_points remain."""
        cols = list(dict.fromkeys(["time", *(self.names[1:] if names is None else names)]))
        missing = [c for c in cols if c not in self.names]
        if missing:
            raise OutputError(f"the result has no column '{missing[0]}' (recorded: "
                              f"{', '.join(self.names[:6])}, ...)")
        stride = 1
        if max_points is not None:
            stride = max(1, -(-len(self) // max_points))
        pieces, seen = [], 0
        for batch in self._batches(cols):
            n = len(batch["time"])
            first = (-seen) % stride  # the global rows 0, stride, 2 stride, ...
            pieces.append(np.column_stack([batch[c][first::stride] for c in cols]))
            seen += n
        block = np.concatenate(pieces) if pieces else np.empty((0, len(cols)))
        dtype = np.dtype([(c, np.float64) for c in cols])
        return np.ascontiguousarray(block, dtype=np.float64).view(dtype).reshape(-1)

    @property
    def data(self) -> np.ndarray:
        """Every column of every row, in memory."""
        return self.table()

    def _batches(self, cols: list[str]) -> Iterator[dict[str, np.ndarray]]:
        if self._parquet:
            import pyarrow.parquet as pq

            for f in self._parquet:
                with pq.ParquetFile(f, memory_map=True) as pf:  # unmapped when done
                    for b in pf.iter_batches(columns=cols, use_threads=False):
                        yield {c: b.column(c).to_numpy() for c in cols}
            return
        yield from _csv_batches(self._csv, cols)


def _csv_batches(path: Path, cols: list[str]) -> Iterator[dict[str, np.ndarray]]:
    """The CSV's columns block by block, up to its last whole line (a killed run may have
    cut the last one short)."""
    import pyarrow as pa
    import pyarrow.csv as pcsv

    with open(path, "rb") as f:
        end = f.seek(0, io.SEEK_END)
        while end > 0:  # back to just after the last newline (the header has one)
            start = max(0, end - 4096)
            f.seek(start)
            i = f.read(end - start).rfind(b"\n")
            if i >= 0:
                end = start + i + 1
                break
            end = start
        f.seek(0)
        reader = pcsv.open_csv(_Head(f, end), convert_options=pcsv.ConvertOptions(
            include_columns=cols, column_types={c: pa.float64() for c in cols}))
        for b in reader:
            yield {c: b.column(c).to_numpy() for c in cols}


class _Head(io.RawIOBase):
    """The first n bytes of a binary file."""

    def __init__(self, f, n: int) -> None:
        self.f, self.left = f, n

    def readable(self) -> bool:
        return True

    def readinto(self, buffer) -> int:
        data = self.f.read(min(len(buffer), self.left))
        self.left -= len(data)
        buffer[:len(data)] = data
        return len(data)
