"""The result files of a run whose process died (an FMU's crash outside --isolate, a kill):
made whole, so that they read as those of any run that ended in an error.

The writers leave, mid-run, `<stem>.json` with status "running", the Parquet chunks in
`<stem>.parquet.parts/` and the CSV up to its last flush; the rows still in the recorder's
buffer die with the process. `salvage` merges the chunks into `<stem>.parquet` (the record
its metadata; no rows at all: a file of none), removes a CSV that holds no row beside its
header when there is that Parquet file, and completes the record:
the status and error given, the last point written as its stop. Another process does it: the
command line's supervisor (freefloat.cli.main), once the run's process has gone.
"""

from __future__ import annotations

import json
from pathlib import Path

from freefloat.cosim.recording.record import RunRecord
from freefloat.cosim.recording.sinks import merge_parts, write_json


def _csv_rows(path: Path) -> bool:
    """Whether a CSV has a whole line after its header."""
    with open(path, "rb") as f:
        f.readline()
        return f.readline().endswith(b"\n")


def salvage(out: str | Path, stem: str, error: str) -> tuple[int, float | None]:
    """Completes the files of a run that is still "running" in them; returns (rows kept, the
    time of the last one or None). Nothing is done to the files of a run that ended.

    Parameters:
        out: the result directory.
        stem: the files' stem ("result", "result_<law>").
        error: what ended the run, for the record's status and error.
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    out = Path(out)
    meta_file = out / f"{stem}.json"
    meta = json.loads(meta_file.read_text())
    record = RunRecord.from_json(meta)
    if record.status != "running":
        return 0, None
    parts, final, csv = out / f"{stem}.parquet.parts", out / f"{stem}.parquet", out / f"{stem}.csv"
    times: list[float] = []
    if parts.is_dir():
        for chunk in sorted(parts.glob("part-*.parquet")):
            times += pq.read_table(chunk, columns=["time"]).column("time").to_pylist()
    elif csv.is_file():
        from freefloat.cosim.recording.resultfile import load_result
        times = load_result(meta_file).column("time").tolist() if _csv_rows(csv) else []
    if times:
        record.stop, record.steps = times[-1], round((times[-1] - record.start) / record.step)
    else:
        record.stop, record.steps = record.start, 0
    record.status, record.error = f"error: {error}", error
    if parts.is_dir() or not csv.is_file():  # died before a writer had opened its file
        parts.mkdir(exist_ok=True)
        schema = pa.schema([pa.field(n, pa.float64()) for n in ["time", *record.columns]])
        merge_parts(parts, final, schema, record)
    if final.is_file() and csv.is_file() and not _csv_rows(csv):
        csv.unlink()
    write_json(meta_file, record)
    return len(times), times[-1] if times else None
