"""Studies at scale (freefloat.study.submit): bounded, batched submission; a worker lost with
its batches; a batch with a failing pair; a resume after a kill, with batches."""

from __future__ import annotations

import hashlib
import math
import os
import signal
import time
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from sweepkit import (
    check_against_serial,
    dask_cluster,
    kill_when_rows_are_written,
    read_rows,
    same,
    sweep_command,
    write_study,
)

import freefloat.study.worker as worker
from freefloat.errors import StudyError
from freefloat.study.spec import load_study
from freefloat.study.store import ResultStore, schema_for
from freefloat.study.submit import MAX_BATCH, PER_THREAD, Submitter, pending_pairs
from freefloat.study.sweep import sweep
from freefloat.study.worker import run_batch

# Sampled targets only, and short: every run ends ok.
OK_STUDY = """ssp = "{ssp}"
variants = ["NoAdaptation", "Composite"]
stop = {stop}
step = 0.001
samples = {samples}
seed = 23
[target]
size = [0.3, 1.0]
mass = {{ dist = "loguniform", low = 10.0, high = 300.0 }}
com = [[-0.1, 0.1], [-0.1, 0.1], [0.4, 0.6]]
"""


def _ok_study(tmp_path: Path, ssp: Path, samples: int, stop: float = 0.02) -> Path:
    tmp_path.mkdir(parents=True, exist_ok=True)
    path = tmp_path / "ok.toml"
    path.write_text(OK_STUDY.format(ssp=ssp, samples=samples, stop=stop))
    return path


class _Future:
    """What Submitter uses of a distributed.Future; done at once with rows of `wall` s."""

    def __init__(self, key: str, n: int, wall: float) -> None:
        self.key, self.rows = key, [dict(worker.error_row(""), status="ok", message="",
                                         wall_s=wall) for _ in range(n)]

    def add_done_callback(self, fn) -> None:
        fn(self)

    def result(self):
        return self.rows

    def release(self) -> None:
        pass


class _Client:
    """A cluster of `threads` threads whose tasks finish at once; records the tasks."""

    def __init__(self, threads: dict, wall: float) -> None:
        self.threads, self.wall, self.sizes, self.most = threads, wall, [], 0
        self.submitter = None

    def nthreads(self) -> dict:
        return dict(self.threads)

    def scatter(self, blob, broadcast):
        return blob

    def submit(self, fn, shared, digest, requests, timeout, key, pure, retries):
        assert fn is run_batch and digest == hashlib.sha256(shared).hexdigest()
        self.sizes.append(len(requests))
        self.most = max(self.most, len(self.submitter.pending) + 1)
        return _Future(key, len(requests), self.wall)


class _Bar:
    def update(self, *a, **k) -> None:
        pass

    def close(self) -> None:
        pass


def _submitter(tmp_path: Path, ssp: Path, samples: int, client: _Client, batch=None):
    st = load_study(_ok_study(tmp_path, ssp, samples))
    store = ResultStore(tmp_path / "out", schema_for(st), st.variants, st.n_cases)
    drawn = []

    def pairs():
        for pair in pending_pairs(st, store.done):
            drawn.append(pair)
            yield pair

    sub = client.submitter = Submitter(client, st, store, batch, None)
    return sub, pairs(), drawn, store


def test_submission_is_bounded_lazy_and_batched(tmp_path, ssp):
    """No Dask, no FMU: a client whose tasks finish at once. The window holds PER_THREAD
    tasks per thread, pairs are drawn only into submitted tasks, K starts at 1 and then
    holds about a second of the measured run time, every pair gets one row."""
    client = _Client({"a": 1, "b": 1}, wall=0.004)
    sub, pairs, drawn, store = _submitter(tmp_path, ssp, 2000, client)
    assert sub.run(pairs, 4000, _Bar()) == 4000
    assert client.most == 2 * PER_THREAD
    assert client.sizes[0] == 1 and max(client.sizes) == round(1.0 / 0.004) == 250
    # The last tasks shrink to the pairs left over the window: every thread gets some.
    assert client.sizes[-2 * PER_THREAD:] == [1] * 2 * PER_THREAD
    assert sum(client.sizes) == len(drawn) == 4000 and len(set(drawn)) == 4000
    store.compact()
    rows = store.read()
    assert rows.num_rows == 4000
    assert rows.column("case").to_pylist()[::2] == list(range(2000))
    # Runs of microseconds: K stops at MAX_BATCH; a given K is kept.
    client = _Client({"a": 1}, wall=1e-7)
    sub, pairs, _, _ = _submitter(tmp_path / "b", ssp, 3000, client)
    sub.run(pairs, 6000, _Bar())
    assert max(client.sizes) == MAX_BATCH
    client = _Client({"a": 4}, wall=0.004)
    sub, pairs, _, _ = _submitter(tmp_path / "c", ssp, 50, client, batch=7)
    sub.run(pairs, 100, _Bar())
    assert client.sizes == [7] * 14 + [2] and client.most == 4 * PER_THREAD


def test_window_grows_as_workers_join(tmp_path, ssp, monkeypatch):
    monkeypatch.setattr("freefloat.study.submit.WINDOW_POLL_S", 0.0)
    client = _Client({}, wall=0.01)  # no worker yet: PER_THREAD tasks
    sub, pairs, _, _ = _submitter(tmp_path, ssp, 10, client, batch=1)
    assert sub.window() == PER_THREAD
    client.threads = {"a": 2, "b": 8}
    assert sub.window() == 10 * PER_THREAD


def test_store_writes_a_pair_once(tmp_path, ssp):
    st = load_study(_ok_study(tmp_path, ssp, 3))
    store = ResultStore(tmp_path / "out", schema_for(st), st.variants, st.n_cases)
    ok = dict(worker.error_row(""), status="ok", message="", wall_s=0.1, rms=0.5)
    rows = [store.row(i, v, st.case(i), ok) for i, v in [(0, "Composite"), (2, "NoAdaptation")]]
    assert store.add(rows) == rows
    assert store.add(rows[:1]) == [] and store.add([dict(rows[0], case=9)]) == []
    store.compact()
    again = ResultStore(tmp_path / "out", schema_for(st), st.variants, st.n_cases)
    assert len(again.done) == 2 and (2, "NoAdaptation") in again.done
    assert list(pending_pairs(st, again.done)) == [(0, "NoAdaptation"), (1, "NoAdaptation"),
                                                   (1, "Composite"), (2, "Composite")]
    # A part holding a pair results.parquet has (as a killed sweep may leave one): compact
    # keeps the first row of each pair and sorts by case, then the study's variant order.
    extra = [dict(rows[0], rms=7.0), store.row(1, "Composite", st.case(1), ok),
             store.row(1, "NoAdaptation", st.case(1), ok)]
    pq.write_table(pa.Table.from_pylist(extra, schema=again.schema),
                   tmp_path / "out" / ".parts" / "00000009.parquet")
    again.compact()
    table = again.read()
    assert [(r["case"], r["variant"], r["rms"]) for r in table.to_pylist()] == [
        (0, "Composite", 0.5), (1, "NoAdaptation", 0.5), (1, "Composite", 0.5),
        (2, "NoAdaptation", 0.5)]


def test_batch_key_of_a_study_file(tmp_path, ssp):
    path = _ok_study(tmp_path, ssp, 1)
    path.write_text(path.read_text().replace("seed = 23", "seed = 23\nbatch = 0"))
    with pytest.raises(StudyError, match=r"ok.toml: 'batch' = 0 must be an integer >= 1"):
        load_study(path)
    path.write_text(path.read_text().replace("batch = 0", "batch = 4"))
    assert load_study(path).batch == 4


def test_a_batch_with_a_failing_pair_keeps_the_other_rows(tmp_path, ssp, shared,
                                                          dask_scheduler):
    """Case 1 of test_sweep's study is a singular pose (fmi2Error at 15 ms): in a batch of
    four, its row is that error and the three others are ok, equal to serial runs."""
    study = write_study(tmp_path, ssp, samples=2, variants=("NoAdaptation",), stop=0.02)
    st = load_study(study)
    blob = ssp.read_bytes()
    requests = [{"variant": "NoAdaptation", "overrides": st.case(i), "stop": st.stop,
                 "step": st.step, "parameters": st.columns} for i in range(4)]
    try:
        rows = run_batch(blob, hashlib.sha256(blob).hexdigest(), requests, 600.0)
    finally:
        worker._local.runner.kill()
    assert [r["status"] for r in rows] == ["ok", "error", "ok", "ok"]
    assert "fmi2DoStep: component 'plant' returned Error" in rows[1]["message"]
    # The same through a sweep whose study asks for batches of 4 (one task, on one of the
    # shared cluster's workers).
    study.write_text(study.read_text().replace("seed = 11", "seed = 11\nbatch = 4"))
    r = sweep(study, tmp_path / "out", scheduler=dask_scheduler, progress=False)
    assert r.rows == 4 and r.errors == 1
    check_against_serial(read_rows(tmp_path / "out"), study, shared)


def _named(client, name: str) -> str:
    return next(a for a, w in client.scheduler_info(n_workers=-1)["workers"].items()
                if w["name"] == name)


def test_a_worker_killed_mid_study_loses_no_row_and_writes_none_twice(tmp_path, ssp):
    """A real `dask scheduler` and two `dask worker` processes on 127.0.0.1; batches of 3.
    When the first row is in, worker w0 (nanny, worker and runner: its process group) is
    killed with batches assigned to it; they run again on w1. Every row is ok, each pair
    is written once, and the rows equal those of an undisturbed sweep on both workers."""
    from distributed import Client

    with dask_cluster(tmp_path) as (address, procs):
        monitor = Client(address, timeout="60s", set_as_default=False)
        monitor.wait_for_workers(2, timeout=180)
        study = _ok_study(tmp_path, ssp, samples=10)
        whole = sweep(study, tmp_path / "whole", scheduler=address, batch=3, progress=False)
        assert whole.rows == 20 and whole.errors == 0
        lost: list = []
        seen: list[dict] = []

        def arrived(row: dict) -> None:
            seen.append(row)
            if len(seen) == 1:
                # The row may be w0's own last batch, its next one not assigned yet at this
                # instant (a loaded machine): wait, briefly, until it holds one, then kill it.
                w0 = _named(monitor, "w0")
                deadline = time.monotonic() + 30
                while not (held := monitor.processing(workers=[w0])[w0]) and \
                        time.monotonic() < deadline:
                    time.sleep(0.005)
                lost.extend(held)
                os.killpg(procs[1].pid, signal.SIGKILL)

        r = sweep(study, tmp_path / "killed", scheduler=address, batch=3, progress=False,
                  on_row=arrived)
        assert lost, "w0 held no batch when it was killed"
        assert procs[1].wait(timeout=60) == -signal.SIGKILL
        pairs = [(x["case"], x["variant"]) for x in seen]
        assert len(pairs) == len(set(pairs)) == 20  # each written once, as it arrived
        assert all(x["status"] == "ok" for x in seen)
        a, b = read_rows(tmp_path / "whole"), read_rows(tmp_path / "killed")
        assert r.rows == 20 and r.ran == 20 and len(a) == len(b) == 20
        assert all(same(x, y) for x, y in zip(a, b))
        monitor.close()


def test_resume_after_a_kill_runs_only_what_is_missing_in_batches(tmp_path, ssp,
                                                                  dask_scheduler):
    """The sweep's process group is killed (SIGKILL) once a batch's rows are on disk; the
    resumed sweep, in batches of 2, runs exactly the pairs that were missing.

    The killed sweep has its own LocalCluster of one worker (killed with it; one suffices to
    leave batches done and batches missing); the resume runs on the shared cluster
    (conftest.dask_scheduler), where what it runs does not depend on the cluster."""
    study = _ok_study(tmp_path, ssp, samples=6, stop=1.0)
    part = tmp_path / "part"
    kill_when_rows_are_written(sweep_command(study, part, "--workers", "1", "--batch", "2"),
                               part)
    written = {(r["case"], r["variant"]) for f in (part / ".parts").glob("*.parquet")
               for r in pq.read_table(f).to_pylist()}
    assert 0 < len(written) < 12 and len(written) % 2 == 0, written  # whole batches of 2
    seen: list[dict] = []
    r = sweep(study, part, resume=True, scheduler=dask_scheduler, batch=2, progress=False,
              on_row=seen.append)
    st = load_study(study)
    missing = {(i, v) for i in range(st.n_cases) for v in st.variants} - written
    assert sorted((x["case"], x["variant"]) for x in seen) == sorted(missing)
    assert r.ran == len(missing) and r.rows == 12 and r.errors == 0
    rows = read_rows(part)
    assert [(x["case"], x["variant"]) for x in rows] == [
        (i, v) for i in range(st.n_cases) for v in st.variants]
    assert all(math.isfinite(x["rms"]) for x in rows)
