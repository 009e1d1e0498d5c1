"""The run record: what a result says of its run besides its rows (DESIGN §15).

One type for every place that speaks of a run: the master creates it when the run starts
(status "running"), the stepping completes it (its end, its sums, its status), the writers put
it in the result files' metadata (`<stem>.json` and the Parquet file's b"freefloat" key), and
the results, in memory or read back from the files, show its fields as their attributes. Its
keys are the dataclass's fields, written here once.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import Any


@dataclass(kw_only=True)
class RunRecord:
    """One run, in the order its metadata lists it."""
    freefloat: str = ""            # the package's version
    archive: str = ""              # the .ssp's path
    variant: str                   # the .ssd that was run
    start: float                   # s
    stop: float                    # s: the last point reached (the run's stop when it starts)
    step: float                    # s: the communication step
    steps: int = 0                 # macro steps taken
    record_interval: float | None = None  # s between recorded points; None: every point
    columns: list[str] = field(default_factory=list)  # recorded columns after 'time'
    changed: list[tuple[str, str | None]] = field(default_factory=list)
    # columns a modifier or a set acted on: (consumer input or free variable, producer output
    # feeding it, None for a free variable)
    schedule: str = ""             # the transfer order, for the record
    ignored: list[str] = field(default_factory=list)  # bound parameters matching no variable
    parameters: dict[str, float] = field(default_factory=dict)  # values after initialization
    sums: dict[str, float] = field(default_factory=dict)
    # Recording.squares: the sum of squares of each group over every communication point
    points: int = 0                # communication points the sums cover (steps + 1)
    wall_time: float = 0.0         # seconds spent in the simulation loop
    pacing: dict | None = None     # real-time pacing: factor, max_lag (s), overrun_steps
    status: str = "running"        # "complete", "interrupted", "error: <message>", "running"
    error: str | None = None       # the message of the error that ended the run
    metadata: dict[str, str] = field(default_factory=dict)  # Recording.metadata

    def to_json(self) -> dict[str, Any]:
        """The metadata written beside the rows (json.dumps makes the tuples lists)."""
        return {f.name: getattr(self, f.name) for f in fields(self)}

    @classmethod
    def from_json(cls, meta: dict[str, Any]) -> RunRecord:
        """The record of a result file's metadata (the keys it has; the others default)."""
        record = cls(**{name: meta[name] for name in FIELDS if name in meta})
        record.changed = [tuple(c) for c in record.changed]
        return record


FIELDS = tuple(f.name for f in fields(RunRecord))


class ShowsRecord:
    """A result whose `record` fields are its attributes (r.variant, r.steps, ...); a class
    attribute or property of the result (a streamed result's `stop`) comes first."""
    record: RunRecord

    def __getattr__(self, name: str) -> Any:
        record = self.__dict__.get("record")  # not self.record: no lookup loop while unpickling
        if record is None or name not in FIELDS:
            raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")
        return getattr(record, name)
