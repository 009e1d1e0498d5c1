"""The writers of a recording (DESIGN §15; the interface is writer.Writer), which the bounded
buffer (recorder.Recorder) hands its rows to chunk by chunk: in memory (`MemorySink`, whose
rows become the SimulationResult), `<stem>.parquet` (chunk files in `<stem>.parquet.parts/`
while the run goes, merged into one file when it ends, however it ends), `<stem>.csv` and
`<stem>.json` (the run's record, status "running" until the end).
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from freefloat.cosim.recording.record import RunRecord
from freefloat.cosim.recording.writer import Chunk, Writer

if TYPE_CHECKING:
    from freefloat.cosim.recording.recorder import Recording


class MemorySink(Writer):
    """The chunks of an in-memory run, by first row: per chunk its columns ((kind, position)
    of y and u) and a copy of its rows. One store per chunk, keyed by its first row: the
    write of an interrupted flush, done again, replaces it."""
    keeps_rows = True

    def __init__(self) -> None:
        self.chunks: dict[int, tuple[dict[tuple[str, int], int], np.ndarray]] = {}

    def write(self, chunk: Chunk) -> None:
        ny = chunk.y.size
        where = {("y", int(i)): j for j, i in enumerate(chunk.y)}
        where.update({("u", int(p)): ny + j for j, p in enumerate(chunk.u)})
        self.chunks[chunk.first] = (where, chunk.block.copy())

    def column(self, kind: str, index: int, rows: int) -> np.ndarray:
        parts = [block[:, where[(kind, index)]] if (kind, index) in where else
                 np.full(block.shape[0], np.nan) for where, block in self.chunks.values()]
        out = np.concatenate(parts) if parts else np.empty(0)
        return out[:rows]

    def close(self, record: RunRecord) -> None:
        pass


def prepare_out(out: Path, stem: str, formats: list[str]) -> None:
    """Removes an earlier run's result files of this name, so that what a killed run leaves
    cannot be mistaken for older rows."""
    for name in (f"{stem}.parquet", f"{stem}.csv", f"{stem}.json"):
        (out / name).unlink(missing_ok=True)
    shutil.rmtree(out / f"{stem}.parquet.parts", ignore_errors=True)


def write_json(path: Path, record: RunRecord) -> None:
    """The run's record beside its result files (replaced atomically)."""
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(record.to_json(), indent=1) + "\n")
    os.replace(tmp, path)


class ParquetSink(Writer):
    """`<stem>.parquet`: float64 columns, time first, one row group a chunk; the metadata
    (key b"freefloat", JSON) holds the archive, variant, step, status and the rest of the
    run's description.

    Each chunk goes to its chunk file (what a killed process leaves) and, as the run goes, to
    the final file's writer, so that the end only writes its footer with the record (the
    Arrow schema is not stored in the file: the record, added last, is then its schema's
    metadata; every column is a float64, which Parquet's own schema says). A chunk written
    again after an interrupted flush that may have reached the writer makes the end merge
    the chunk files instead, as it did before there was a writer."""

    def __init__(self, out: Path, stem: str, names: list[str]) -> None:
        import pyarrow as pa  # only for runs that write Parquet

        self.pa = pa
        self.final = out / f"{stem}.parquet"
        self.parts = out / f"{stem}.parquet.parts"
        self.parts.mkdir()
        self.names = ["time", *names]
        # The chunks say only that they are chunks (the run's description is in <stem>.json
        # and, at the end, in the merged file: a copy in every chunk costs memory to merge).
        self.schema = pa.schema([pa.field(n, pa.float64()) for n in self.names],
                                metadata={"freefloat": json.dumps({"status": "incomplete"})})
        self.count = 0
        self.start = -1  # first row of the last chunk written
        import pyarrow.parquet as pq

        self.tmp = self.final.with_name(self.final.name + ".tmp")
        self.writer = pq.ParquetWriter(self.tmp, self.schema.remove_metadata(),
                                       use_dictionary=False, store_schema=False)
        self.streaming = self.streamed = -1  # first row of the chunk begun, of the one done
        self.whole = True  # the writer holds each chunk once, in order

    def write(self, chunk: Chunk) -> None:
        import pyarrow.parquet as pq

        # One transposing copy, then every column a contiguous row that arrow takes as it is
        # (a strided column of the block would be copied element by element).
        block = np.ascontiguousarray(chunk.block.T)
        cols = [chunk.time, *block, *chunk.free]
        table = self.pa.Table.from_arrays([self.pa.array(c) for c in cols], schema=self.schema)
        again = chunk.first == self.start  # the chunk of an interrupted flush: replace it
        index = self.count - 1 if again else self.count
        name = self.parts / f"part-{index:06d}.parquet"
        tmp = name.with_suffix(".tmp")
        pq.write_table(table, tmp, use_dictionary=False)  # floats: a dictionary costs ~60 MB
        os.replace(tmp, name)  # a killed process leaves whole chunks only
        if not again:
            self.count, self.start = self.count + 1, chunk.first
        if again and self.streaming == chunk.first:  # begun: done or not, it may be there
            self.whole = self.whole and self.streamed == chunk.first
        elif self.whole:
            self.streaming = chunk.first
            self.writer.write_table(table.replace_schema_metadata(None))
            self.streamed = chunk.first

    def close(self, record: RunRecord) -> None:
        """The final file: the writer's, with the record as its metadata, or the chunk files
        merged (see the class); the chunk files removed."""
        if self.whole:
            self.writer.add_key_value_metadata({"freefloat": json.dumps(record.to_json())})
        self.writer.close()
        if not self.whole:
            self.tmp.unlink()
            merge_parts(self.parts, self.final, self.schema, record)
            return
        os.replace(self.tmp, self.final)
        shutil.rmtree(self.parts)


def merge_parts(parts: Path, final: Path, schema, record: RunRecord) -> None:
    """The chunk files of `parts` (part-000000.parquet, ...) merged into `final`, one chunk in
    memory at a time, with the record as its metadata; then the chunks are removed. Also for
    the files of a process that died (salvage.py)."""
    import pyarrow.parquet as pq

    schema = schema.with_metadata({"freefloat": json.dumps(record.to_json())})
    tmp = final.with_name(final.name + ".tmp")
    chunks = sorted(parts.glob("part-*.parquet"))
    with pq.ParquetWriter(tmp, schema, use_dictionary=False) as writer:
        for chunk in chunks:
            # Mapped, not read into buffers: the allocator would keep those (a few hundred kB
            # a chunk) and the merge's memory grow with the run's length. Unmapped at once
            # (closed), or the mapped chunks would add up to the file.
            with pq.ParquetFile(chunk, memory_map=True) as part:
                writer.write_table(part.read(use_threads=False).replace_schema_metadata(
                    schema.metadata))
        if not chunks:
            writer.write_table(schema.empty_table())
    os.replace(tmp, final)
    shutil.rmtree(parts)


class CsvSink(Writer):
    """`<stem>.csv` as write_csv writes it (a header of column names, 12 significant
    digits), appended chunk by chunk and flushed: a killed run leaves whole chunks, and at
    worst a last line cut short."""

    def __init__(self, out: Path, stem: str, names: list[str]) -> None:
        self.file = open(out / f"{stem}.csv", "w")  # noqa: SIM115 (open for the whole run)
        self.file.write(",".join(["time", *names]) + "\n")
        self.file.flush()
        self.start, self.offset = -1, self.file.tell()  # the last chunk: first row, where

    def write(self, chunk: Chunk) -> None:
        if chunk.first == self.start:  # the chunk of an interrupted flush: what it left goes
            self.file.seek(self.offset)
            self.file.truncate()
        else:
            self.start, self.offset = chunk.first, self.file.tell()
        time, block, free = chunk.time, chunk.block, chunk.free
        np.savetxt(self.file, np.column_stack([time, block, *free]) if free else
                   np.column_stack([time, block]), fmt="%.12g", delimiter=",")
        self.file.flush()

    def close(self, record: RunRecord) -> None:
        self.file.close()


class JsonSink(Writer):
    """`<stem>.json`: the run's record, status "running" from the start (what a killed run
    leaves), the final status when it ends."""

    def __init__(self, out: Path, stem: str, record: RunRecord) -> None:
        self.path = out / f"{stem}.json"
        write_json(self.path, record)

    def write(self, chunk: Chunk) -> None:
        pass  # the record's file holds no rows

    def close(self, record: RunRecord) -> None:
        write_json(self.path, record)


def writers(rec: Recording, record: RunRecord) -> list[Writer]:
    """The writers of a recording: in memory, or to its files (those of an earlier run
    removed) with the record's columns."""
    if rec.out is None:
        return [MemorySink()]
    out = Path(rec.out)
    formats = rec.checked_formats()
    prepare_out(out, rec.stem, formats)
    sinks: list[Writer] = [JsonSink(out, rec.stem, record)]
    if "parquet" in formats:
        sinks.append(ParquetSink(out, rec.stem, record.columns))
    if "csv" in formats:
        sinks.append(CsvSink(out, rec.stem, record.columns))
    return sinks
