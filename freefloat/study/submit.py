"""Bounded, batched submission of a sweep's runs to a Dask cluster (DESIGN §10).

A study of 10^6 pairs cannot be a graph of 10^6 futures: the client would hold every case and
every future (~20 KB a pair) before the first row comes back, and a run of a few ms would be
swamped by Dask's per-task cost. So the pairs are drawn lazily, K at a time, into tasks of
`worker.run_batch`; at most PER_THREAD tasks per worker thread of the cluster are in flight
(re-counted every WINDOW_POLL_S, so the window grows as workers join); a task's rows go to the
store when it finishes and the next task is submitted then. The client holds the window's
pairs and their values (about 3 s of the cluster's runs) and nothing that grows with the
study but the store's bitmap of done pairs (one byte a pair).

K (`batch`) is given, or chosen so that a task holds about TARGET_S of work: 1 until rows
arrive, then TARGET_S over the median run time of the latest rows (the first rows of a
worker include building its masters, so the median, not the first row, decides), and at most
the pairs left over the window, so that the last tasks still spread over every thread.

A task lost with its worker is run again whole by Dask on another worker (the scheduler's
rule, as for single runs); it finishes once, and the store drops a pair it already has. A task
that fails on the cluster side (KilledWorker after repeated losses, a lost connection) gives
each of its pairs an error row.
"""

from __future__ import annotations

import hashlib
import itertools
import math
import queue
import statistics
import time
import uuid
from collections import deque
from typing import Any, Callable, Iterator, Sequence

from freefloat.cosim.stepping.progress import Progress
from freefloat.study.spec import Study
from freefloat.study.store import ResultStore
from freefloat.study.worker import error_row, run_batch

PER_THREAD = 3         # tasks in flight per worker thread: one running, two queued behind it
TARGET_S = 1.0         # s of runs per task with the default K (Dask: tasks well above 100 ms)
MAX_BATCH = 1000       # pairs per task at most (a task's rows are ~300 bytes each)
WINDOW_POLL_S = 2.0    # s between counts of the cluster's threads
MEDIAN_OF = 256        # latest run times the default K is chosen from

Pair = tuple[int, str]


def pending_pairs(study: Study, done, cases: Sequence[int] | None = None) -> Iterator[Pair]:
    """The study's (case, variant) pairs not in `done`, case-major, drawn one at a time (of
    the given case numbers only, with `cases`)."""
    for i in range(study.n_cases) if cases is None else cases:
        for v in study.variants:
            if (i, v) not in done:
                yield i, v


class BatchSize:
    """K: the given one, or TARGET_S over the median of the latest measured run times."""

    def __init__(self, fixed: int | None) -> None:
        self.fixed = fixed
        self.walls: deque[float] = deque(maxlen=MEDIAN_OF)

    def observe(self, rows: list[dict[str, Any]]) -> None:
        self.walls.extend(r["wall_s"] for r in rows
                          if r["status"] == "ok" and math.isfinite(r["wall_s"]))

    def __call__(self, left: int, window: int) -> int:
        """K for the next task, with `left` pairs still to submit into `window` tasks."""
        if self.fixed:
            return self.fixed
        if not self.walls:
            return 1
        k = round(TARGET_S / max(statistics.median(self.walls), 1e-6))
        return max(1, min(MAX_BATCH, k, math.ceil(left / window)))


class Window:
    """Tasks allowed in flight: PER_THREAD per thread of the cluster (at least PER_THREAD,
    while no worker has joined yet)."""

    def __init__(self, client) -> None:
        self.client, self.size, self._at = client, PER_THREAD, -math.inf

    def __call__(self) -> int:
        now = time.monotonic()
        if now - self._at >= WINDOW_POLL_S:
            self._at = now
            try:
                threads = sum(self.client.nthreads().values())
            except (OSError, TimeoutError):  # the scheduler is slow to answer: keep the size
                threads = 0
            self.size = max(self.size if threads == 0 else 0, PER_THREAD * max(1, threads))
        return self.size


def _request(study: Study, values: dict[str, Any], variant: str) -> dict[str, Any]:
    return {"variant": variant, "overrides": values, "stop": study.stop, "step": study.step,
            "parameters": study.columns, **study.run_options(variant)}


def _task_rows(future, n: int) -> list[dict[str, Any]]:
    """A finished task's n rows; a task that failed on the Dask side (its workers died, a lost
    connection) gives an error row for each of its pairs."""
    try:
        rows = future.result()
    except Exception as e:
        return [error_row(f"task failed on the cluster: {type(e).__name__}: {e}")] * n
    if not isinstance(rows, list) or len(rows) != n:
        return [error_row(f"task returned {type(rows).__name__} instead of {n} rows")] * n
    return rows


class Submitter:
    """Runs `pairs` on `client`, writing rows to `store` as tasks finish."""

    def __init__(self, client, study: Study, store: ResultStore, batch: int | None,
                 on_row: Callable[[dict[str, Any]], None] | None) -> None:
        self.client, self.study, self.store, self.on_row = client, study, store, on_row
        self.size, self.window = BatchSize(batch), Window(client)
        self.arrived: queue.Queue[str] = queue.Queue()
        self.pending: dict[str, tuple[Any, list[Pair], list[dict[str, Any]]]] = {}
        self._keys = (f"runs-{study.digest[:8]}-{uuid.uuid4().hex[:8]}-{k}"
                      for k in itertools.count())
        self.done = self.errors = 0
        self.left = 0  # pairs not yet submitted

    def _submit(self, pairs: Iterator[Pair], shared, digest: str) -> None:
        while len(self.pending) < self.window():
            chunk = list(itertools.islice(pairs, self.size(self.left, self.window())))
            if not chunk:
                return
            self.left -= len(chunk)
            values = [self.study.case(i) for i, _ in chunk]  # drawn once, for run and row
            requests = [_request(self.study, c, v) for c, (_, v) in zip(values, chunk)]
            key = next(self._keys)
            f = self.client.submit(run_batch, shared, digest, requests, self.study.timeout,
                                   key=key, pure=False, retries=0)
            self.pending[key] = (f, chunk, values)
            f.add_done_callback(lambda fut: self.arrived.put(fut.key))

    def _finish(self, key: str) -> None:
        if key not in self.pending:  # a callback of a task already written
            return
        f, chunk, values = self.pending.pop(key)
        results = _task_rows(f, len(chunk))
        f.release()
        self.size.observe(results)
        rows = [self.store.row(i, v, c, r) for (i, v), c, r in zip(chunk, values, results)]
        for row in self.store.add(rows):
            self.done += 1
            self.errors += row["status"] == "error"
            if self.on_row is not None:
                self.on_row(row)

    def run(self, pairs: Iterator[Pair], total: int, bar: Progress) -> int:
        """Until every pair has its row; returns the rows written."""
        blob = self.study.ssp.read_bytes()
        digest = hashlib.sha256(blob).hexdigest()
        shared = self.client.scatter(blob, broadcast=True)
        begin = time.monotonic()
        self.left = total
        self._submit(pairs, shared, digest)
        while self.pending:
            try:
                key = self.arrived.get(timeout=min(self.store.due_in(), WINDOW_POLL_S))
            except queue.Empty:
                key = None
            if key is not None:
                self._finish(key)
                bar.update(self.done, note=_note(self.done, total, self.errors,
                                                 time.monotonic() - begin))
            self.store.flush()
            self._submit(pairs, shared, digest)
        self.store.flush(force=True)
        bar.close()
        return self.done


def _note(done: int, total: int, errors: int, elapsed: float) -> str:
    eta = elapsed / done * (total - done) if done else math.inf
    text = "?" if not math.isfinite(eta) else time.strftime("%H:%M:%S", time.gmtime(eta))
    return f"{done}/{total} runs, {errors} errors, ETA {text}"
