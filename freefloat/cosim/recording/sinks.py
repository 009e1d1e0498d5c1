"""The file writers of a streamed recording (DESIGN §15): `<stem>.parquet` (chunk files in
`<stem>.parquet.parts/` while the run goes, merged into one file when it ends, however it
ends), `<stem>.csv` and `<stem>.json` (the run's metadata, status "running" until the end). The
bounded buffer that feeds them is recorder.Recorder.
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from freefloat.cosim.recording.recorder import Recorder, Recording


def prepare_out(out: Path, stem: str, formats: list[str]) -> None:
    """Removes an earlier run's result files of this name, so that what a killed run leaves
    cannot be mistaken for older rows."""
    for name in (f"{stem}.parquet", f"{stem}.csv", f"{stem}.json"):
        (out / name).unlink(missing_ok=True)
    shutil.rmtree(out / f"{stem}.parquet.parts", ignore_errors=True)


def write_json(path: Path, meta: dict) -> None:
    """The run's metadata beside its result files (replaced atomically)."""
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(meta, indent=1) + "\n")
    os.replace(tmp, path)


class ParquetSink:
    """`<stem>.parquet`: float64 columns, time first, one row group a chunk; the metadata
    (key b"freefloat", JSON) holds the archive, variant, step, status and the rest of the
    run's description."""

    def __init__(self, out: Path, stem: str, names: list[str], meta: dict) -> None:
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

    def write(self, rec: Recorder, ks, time, block: np.ndarray, free) -> None:
        import pyarrow.parquet as pq

        cols = [time, *block.T, *free]
        table = self.pa.Table.from_arrays([self.pa.array(c) for c in cols], schema=self.schema)
        again = rec.written == self.start  # the chunk of an interrupted flush: replace it
        index = self.count - 1 if again else self.count
        name = self.parts / f"part-{index:06d}.parquet"
        tmp = name.with_suffix(".tmp")
        pq.write_table(table, tmp, use_dictionary=False)  # floats: a dictionary costs ~60 MB
        os.replace(tmp, name)  # a killed process leaves whole chunks only
        if not again:
            self.count, self.start = self.count + 1, rec.written

    def close(self, meta: dict) -> None:
        """Merges the chunks into one file (one chunk in memory at a time) with the final
        metadata, then removes them."""
        import pyarrow.parquet as pq

        schema = self.schema.with_metadata({"freefloat": json.dumps(meta)})
        tmp = self.final.with_name(self.final.name + ".tmp")
        with pq.ParquetWriter(tmp, schema, use_dictionary=False) as writer:
            for i in range(self.count):
                # Mapped, not read into buffers: the allocator would keep those (a few
                # hundred kB a chunk) and the merge's memory grow with the run's length.
                # Unmapped at once (closed), or the mapped chunks would add up to the file.
                with pq.ParquetFile(self.parts / f"part-{i:06d}.parquet",
                                    memory_map=True) as part:
                    writer.write_table(part.read(use_threads=False).replace_schema_metadata(
                        schema.metadata))
            if not self.count:
                writer.write_table(schema.empty_table())
        os.replace(tmp, self.final)
        shutil.rmtree(self.parts)


class CsvSink:
    """`<stem>.csv` as write_csv writes it (a header of column names, 12 significant
    digits), appended chunk by chunk and flushed: a killed run leaves whole chunks, and at
    worst a last line cut short."""

    def __init__(self, out: Path, stem: str, names: list[str], meta: dict) -> None:
        self.file = open(out / f"{stem}.csv", "w")  # noqa: SIM115 (open for the whole run)
        self.file.write(",".join(["time", *names]) + "\n")
        self.file.flush()
        self.start, self.offset = -1, self.file.tell()  # the last chunk: first row, where

    def write(self, rec: Recorder, ks, time, block: np.ndarray, free) -> None:
        if rec.written == self.start:  # the chunk of an interrupted flush: what it left goes
            self.file.seek(self.offset)
            self.file.truncate()
        else:
            self.start, self.offset = rec.written, self.file.tell()
        np.savetxt(self.file, np.column_stack([time, block, *free]) if free else
                   np.column_stack([time, block]), fmt="%.12g", delimiter=",")
        self.file.flush()

    def close(self, meta: dict) -> None:
        self.file.close()


class JsonSink:
    """`<stem>.json`: the run's metadata, status "running" from the start (what a killed run
    leaves), the final status when it ends."""

    def __init__(self, out: Path, stem: str, names: list[str], meta: dict) -> None:
        self.path = out / f"{stem}.json"
        write_json(self.path, meta)

    def write(self, rec: Recorder, ks, time, block, free) -> None:
        pass

    def close(self, meta: dict) -> None:
        write_json(self.path, meta)


def file_sinks(rec: Recording, names: list[str], meta: dict) -> list:
    """The writers of a recording to files, their files of an earlier run removed."""
    out = Path(rec.out)
    formats = rec.checked_formats()
    prepare_out(out, rec.stem, formats)
    sinks: list = [JsonSink(out, rec.stem, names, meta)]
    if "parquet" in formats:
        sinks.append(ParquetSink(out, rec.stem, names, meta))
    if "csv" in formats:
        sinks.append(CsvSink(out, rec.stem, names, meta))
    return sinks
