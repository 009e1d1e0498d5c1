"""The rows of a sweep in Parquet, written as they arrive.

Finished rows become small Parquet files in DIR/.parts/ (written to a temporary name and
renamed, so a killed sweep leaves no half-written file): the first rows at once, then at most
one part every FLUSH_S seconds or ROWS_PER_PART rows, so that a study of a million runs makes
thousands of parts, not a million. `compact` merges DIR/results.parquet and the parts into a
new results.parquet sorted by (case, variant order) and removes the parts. A resumed sweep
finds its finished pairs in both. Which pairs are done is a bitmap of one byte per (case,
variant): a pair is written once, a second row of it (a batch run again after its worker was
lost) is dropped.
"""

from __future__ import annotations

import math
import os
import time
from pathlib import Path
from typing import Any, Sequence

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.parquet as pq

from freefloat.study.spec import Study

METRICS = [("rms", pa.float64()), ("max_e_p", pa.float64()), ("max_e_o", pa.float64()),
           ("mass_estimate", pa.float64()), ("captured", pa.float64()),
           ("capture_time", pa.float64()), ("status", pa.string()), ("message", pa.string()),
           ("wall_s", pa.float64()), ("steps", pa.int64())]
ROWS_PER_PART = 10_000   # rows buffered at most before a part is written
FLUSH_S = 5.0            # s between parts at most while rows arrive


def schema_for(study: Study) -> pa.Schema:
    """case, variant, one column per parameter set or sampled (string when some case gives
    it as text, e.g. an enumeration's item name, else float64), then the metrics. Only [set],
    the explicit cases and a choice's values can be text (a range draws numbers), so no
    sampled case needs to be drawn for it."""
    fields = [pa.field("case", pa.int64()), pa.field("variant", pa.string())]
    for name in study.columns:
        given = [study.fixed.get(name), *(c.get(name) for c in study.cases)]
        text = any(isinstance(v, str) for v in given)
        if not text and name in study.sampled and study.sampled[name].kind == "choice":
            text = any(isinstance(v, str) for v in study.sampled[name].args[0])
        fields.append(pa.field(name, pa.string() if text else pa.float64()))
    return pa.schema(fields + [pa.field(n, t) for n, t in METRICS])


class Done:
    """The finished (case, variant) pairs: one byte per pair (1 MB for 10^6 pairs), where a
    set of tuples would take ~100 bytes each."""

    def __init__(self, cases: int, variants: Sequence[str]) -> None:
        self.index = {v: k for k, v in enumerate(variants)}
        self.bits = np.zeros((cases, len(self.index)), dtype=bool)
        self.count = 0

    def __contains__(self, pair: tuple[int, str]) -> bool:
        i, v = pair
        k = self.index.get(v)
        return k is not None and 0 <= i < len(self.bits) and bool(self.bits[i, k])

    def __len__(self) -> int:
        return self.count

    def add(self, pair: tuple[int, str]) -> bool:
        """Marks a pair done; False when it already was (or is not of this study)."""
        i, v = pair
        k = self.index.get(v)
        if k is None or not 0 <= i < len(self.bits) or self.bits[i, k]:
            return False
        self.bits[i, k] = True
        self.count += 1
        return True


class ResultStore:
    """results.parquet and its parts in `out`; `done` holds the finished (case, variant)."""

    def __init__(self, out: Path, schema: pa.Schema, variants: Sequence[str],
                 cases: int) -> None:
        self.out, self.schema, self.variants = Path(out), schema, list(variants)
        self.parts = self.out / ".parts"
        self.parts.mkdir(parents=True, exist_ok=True)
        self.file = self.out / "results.parquet"
        self.done = Done(cases, self.variants)
        for f in self._files():
            if pq.read_schema(f) != self.schema:
                raise ValueError(f"{f}: its columns are not those of this study")
            t = pq.read_table(f, columns=["case", "variant"])  # the keys only: no metrics
            for pair in zip(t.column("case").to_pylist(), t.column("variant").to_pylist()):
                self.done.add(pair)
        self._next = len(list(self.parts.glob("*.parquet")))
        self._buffer: list[dict[str, Any]] = []
        self._written = -math.inf  # monotonic time of the last part

    def _files(self) -> list[Path]:
        return ([self.file] if self.file.is_file() else []) + sorted(self.parts.glob("*.parquet"))

    def row(self, case: int, variant: str, values: dict[str, Any], result: dict[str, Any]
            ) -> dict[str, Any]:
        """One row: the case's values (or, for a column the case does not set, the value the
        run had after initialization), then the run's metrics."""
        row: dict[str, Any] = {"case": case, "variant": variant}
        after = result.get("parameters", {})
        for f in self.schema:
            if f.name in ("case", "variant") or f.name in dict(METRICS):
                continue
            v = values.get(f.name, after.get(f.name))
            if pa.types.is_string(f.type):
                row[f.name] = None if v is None else str(v)
            else:
                row[f.name] = math.nan if v is None else float(v)
        row.update({k: result[k] for k, _ in METRICS})
        return row

    def add(self, rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
        """Takes the rows of pairs not yet done (returned) and drops the others; they reach
        disk at the next `flush`."""
        fresh = [r for r in rows if self.done.add((r["case"], r["variant"]))]
        self._buffer += fresh
        return fresh

    def due_in(self) -> float:
        """Seconds until the buffered rows should be written (inf: nothing buffered)."""
        if not self._buffer:
            return math.inf
        if len(self._buffer) >= ROWS_PER_PART:
            return 0.0
        return max(0.0, self._written + FLUSH_S - time.monotonic())

    def flush(self, force: bool = False) -> None:
        """Writes the buffered rows as one part, when due (or `force`)."""
        if not self._buffer or (not force and self.due_in() > 0):
            return
        table = pa.Table.from_pylist(self._buffer, schema=self.schema)
        final = self.parts / f"{self._next:08d}.parquet"
        tmp = final.with_suffix(".tmp")
        pq.write_table(table, tmp)
        os.replace(tmp, final)
        self._next += 1
        self._buffer = []
        self._written = time.monotonic()

    def append(self, rows: list[dict[str, Any]]) -> None:
        """add and flush at once."""
        self.add(rows)
        self.flush(force=True)

    def compact(self) -> None:
        """results.parquet := every row once, sorted; the parts are removed. Sorted and
        deduplicated in numpy on the (case, variant) columns: a few bytes a row besides the
        table itself, where Python tuples would take hundreds."""
        self.flush(force=True)
        parts = sorted(self.parts.glob("*.parquet"))
        if not parts and self.file.is_file():
            return
        tables = [pq.read_table(f) for f in self._files()]
        table = pa.concat_tables(tables) if tables else self.schema.empty_table()
        del tables
        variant = pc.index_in(table.column("variant"), value_set=pa.array(self.variants))
        key = (table.column("case").to_numpy().astype(np.int64) * len(self.variants)
               + variant.fill_null(0).to_numpy(zero_copy_only=False))
        # np.unique: the first row of each pair (a pair written twice, e.g. in a resumed
        # part, is kept once), in the order of the keys: case, then the study's variants.
        _, index = np.unique(key, return_index=True)
        tmp = self.file.with_suffix(".tmp")
        pq.write_table(table.take(index), tmp)
        os.replace(tmp, self.file)
        for p in parts:
            p.unlink()

    def read(self) -> pa.Table:
        return pq.read_table(self.file)
