"""The rows of a sweep in Parquet, written as they arrive.

Each batch of finished runs becomes one small Parquet file in DIR/.parts/ (written to a
temporary name and renamed, so a killed sweep leaves no half-written file); `compact` merges
DIR/results.parquet and the parts into a new results.parquet sorted by (case, variant order)
and removes the parts. A resumed sweep finds its finished pairs in both.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any, Sequence

import pyarrow as pa
import pyarrow.parquet as pq

from freefloat.study.spec import Study

METRICS = [("rms", pa.float64()), ("max_e_p", pa.float64()), ("max_e_o", pa.float64()),
           ("mass_estimate", pa.float64()), ("status", pa.string()), ("message", pa.string()),
           ("wall_s", pa.float64()), ("steps", pa.int64())]


def schema_for(study: Study, cases: Sequence[dict[str, Any]]) -> pa.Schema:
    """case, variant, one column per parameter set or sampled (string when some case gives
    it as text, e.g. an enumeration's item name, else float64), then the metrics."""
    fields = [pa.field("case", pa.int64()), pa.field("variant", pa.string())]
    for name in study.columns:
        text = any(isinstance(c.get(name), str) for c in cases)
        if not text and name in study.sampled and study.sampled[name].kind == "choice":
            text = any(isinstance(v, str) for v in study.sampled[name].args[0])
        fields.append(pa.field(name, pa.string() if text else pa.float64()))
    return pa.schema(fields + [pa.field(n, t) for n, t in METRICS])


class ResultStore:
    """results.parquet and its parts in `out`; `done` holds the finished (case, variant)."""

    def __init__(self, out: Path, schema: pa.Schema, variants: Sequence[str]) -> None:
        self.out, self.schema, self.variants = Path(out), schema, list(variants)
        self.parts = self.out / ".parts"
        self.parts.mkdir(parents=True, exist_ok=True)
        self.file = self.out / "results.parquet"
        self.done: set[tuple[int, str]] = set()
        for t in self._tables():
            self.done.update(zip(t.column("case").to_pylist(), t.column("variant").to_pylist()))
        self._next = len(list(self.parts.glob("*.parquet")))

    def _tables(self) -> list[pa.Table]:
        files = ([self.file] if self.file.is_file() else []) + sorted(self.parts.glob("*.parquet"))
        tables = []
        for f in files:
            t = pq.read_table(f)
            if t.schema != self.schema:
                raise ValueError(f"{f}: its columns are not those of this study")
            tables.append(t)
        return tables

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

    def append(self, rows: list[dict[str, Any]]) -> None:
        if not rows:
            return
        table = pa.Table.from_pylist(rows, schema=self.schema)
        final = self.parts / f"{self._next:08d}.parquet"
        tmp = final.with_suffix(".tmp")
        pq.write_table(table, tmp)
        os.replace(tmp, final)
        self._next += 1
        self.done.update((r["case"], r["variant"]) for r in rows)

    def compact(self) -> None:
        """results.parquet := every row once, sorted; the parts are removed."""
        tables = self._tables()
        parts = sorted(self.parts.glob("*.parquet"))
        if not parts and self.file.is_file():
            return
        table = pa.concat_tables(tables) if tables else self.schema.empty_table()
        order = {v: k for k, v in enumerate(self.variants)}
        keys = list(zip(table.column("case").to_pylist(), table.column("variant").to_pylist()))
        first: dict[tuple[int, str], int] = {}
        for k, key in enumerate(keys):
            first.setdefault(key, k)  # a pair written twice (a resumed part): keep one
        index = sorted(first.values(), key=lambda k: (keys[k][0], order.get(keys[k][1], 0)))
        tmp = self.file.with_suffix(".tmp")
        pq.write_table(table.take(index), tmp)
        os.replace(tmp, self.file)
        for p in parts:
            p.unlink()

    def read(self) -> pa.Table:
        return pq.read_table(self.file)
