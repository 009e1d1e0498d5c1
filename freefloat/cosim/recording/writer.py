"""What the recorder (recorder.Recorder) hands its rows to: the writer interface, as libcosim
hands each step to its observers, and the chunk of rows it writes. The writers themselves, in
memory and to files, are in sinks.py; the recorder knows them only through this interface.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from freefloat.cosim.recording.record import RunRecord


@dataclass(frozen=True)
class Chunk:
    """Rows handed to the writers at once: `first` is the first row's index in the record (a
    chunk written again after an interrupted flush has the same), `time` their times, `block`
    their buffered columns (those of y positions `y`, then of u positions `u`) and `free` the
    columns of changed free variables."""
    first: int
    time: np.ndarray
    block: np.ndarray
    free: list[np.ndarray]
    y: np.ndarray
    u: np.ndarray


class Writer(ABC):
    """What the recorder writes to (libcosim's observer): each chunk once (`write`, again for
    a chunk whose write was interrupted: it replaces what that left), then `close` with the
    run's record when the run ends. A writer that `keeps_rows` gives them back (`column`):
    the run is in memory and its result is collected from them."""
    keeps_rows = False

    @abstractmethod
    def write(self, chunk: Chunk) -> None: ...

    @abstractmethod
    def close(self, record: RunRecord) -> None: ...

    def column(self, kind: str, index: int, rows: int) -> np.ndarray:
        """The first `rows` values of the column of y ("y") or u ("u") at `index`; NaN where
        it was not buffered. Only of a writer that keeps its rows."""
        raise NotImplementedError(f"{type(self).__name__} keeps no rows")
