"""Robustness studies on Dask (DESIGN §10): `freefloat sweep STUDY --out DIR`.

One task is one (case, variant) run of the master (worker.py). Without a scheduler
address the tasks run on a `distributed.LocalCluster` of worker processes with one thread
each; with one they run on that cluster. The archive is scattered to the workers as bytes.
Rows are written as they arrive (store.py), so an interrupted sweep loses only the runs
in flight, and `resume` runs only the pairs that DIR lacks. At the end: DIR/results.parquet,
summary.json, summary.md and the figures (summary.py).
"""

from __future__ import annotations

import hashlib
import json
import logging
import math
import os
import shutil
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

from freefloat.cosim.progress import Progress
from freefloat.study.spec import Study, StudyError, check_study, load_study
from freefloat.study.store import ResultStore, schema_for
from freefloat.study.summary import Summary, write_summary
from freefloat.study.worker import error_row, run_task


@dataclass
class SweepResult:
    """What a sweep returns."""
    out: Path
    rows: int          # rows in results.parquet
    ran: int           # runs done by this call (the rest came from DIR)
    errors: int        # rows with status error
    summary: Summary
    files: list[Path]


def _prepare(study: Study, out: Path, resume: bool) -> None:
    """DIR/sweep.json records the study's digest; resuming checks it, a new sweep refuses a
    DIR that holds another."""
    record = out / "sweep.json"
    if record.is_file():
        made = json.loads(record.read_text())
        if not resume:
            raise StudyError(f"{out} already holds a sweep (of {made.get('study')}): give "
                             "--resume to continue it, or another --out")
        if made.get("study_sha256") != study.digest:
            raise StudyError(f"{study.path}: not the study file {out} was made from (its copy "
                             f"{out / 'study.toml'} differs); use another --out")
        return
    if resume and (out / "results.parquet").exists():
        raise StudyError(f"{out}: no sweep.json, cannot check which study made it")
    out.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(study.path, out / "study.toml")
    record.write_text(json.dumps({"study": study.path.name, "study_sha256": study.digest,
                                  "ssp": str(study.ssp), "variants": study.variants,
                                  "cases": study.n_cases}, indent=2) + "\n")


def _client(workers: int | None, scheduler: str | None):
    """A Dask client: of the cluster at `scheduler`, or of a new LocalCluster."""
    import dask
    from distributed import Client, LocalCluster

    if scheduler:
        try:
            return Client(scheduler, timeout="60s"), None
        except (OSError, TimeoutError) as e:
            raise StudyError(f"--scheduler {scheduler}: cannot connect ({e})") from None
    n = workers or os.cpu_count() or 1
    # A run is one task of seconds: the scheduler must not steal or copy it around.
    dask.config.set({"distributed.scheduler.work-stealing": False})
    # The scheduler lives in this process: its INFO lines would bury the progress bar.
    logging.getLogger("distributed").setLevel(logging.WARNING)
    # ':0': the scheduler's HTTP server (always started) on a free port, never a taken 8787.
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                           dashboard_address=":0")
    return Client(cluster), cluster


def _request(study: Study, values: dict[str, Any], variant: str) -> dict[str, Any]:
    return {"variant": variant, "overrides": values, "stop": study.stop, "step": study.step,
            "parameters": study.columns, **study.run_options(variant)}


def sweep(study: str | Path, out: str | Path, *, workers: int | None = None,
          scheduler: str | None = None, resume: bool = False,
          progress: bool | None = None,
          on_row: Callable[[dict[str, Any]], None] | None = None) -> SweepResult:
    """Runs a study: every (case, variant) pair, on Dask.

    Parameters:
        study: the study file (TOML, see freefloat.study).
        out: the output directory (results.parquet, summary.json, summary.md, figures).
        workers: LocalCluster worker processes (default: the machine's cores); ignored with
            `scheduler`.
        scheduler: address of a running Dask scheduler, e.g. tcp://10.0.0.5:8786.
        resume: continue the sweep in `out`, running only the pairs it lacks.
        progress: progress bar on stderr (None: when stderr is a terminal).
        on_row: called with each row as it is written (e.g. a display of one's own).

    Every check of the study runs before any task: a bad file raises StudyError (one line).
    """
    st = load_study(study)
    check_study(st)
    out = Path(out)
    _prepare(st, out, resume)
    cases = [st.case(i) for i in range(st.n_cases)]
    store = ResultStore(out, schema_for(st, cases), st.variants)
    todo = [(i, v) for i in range(st.n_cases) for v in st.variants
            if (i, v) not in store.done]
    ran = 0
    try:
        if todo:
            ran = _run(st, cases, todo, store, workers, scheduler, progress, on_row)
    finally:
        store.compact()  # also after an interruption: what finished is in results.parquet
    rows = store.read()
    summary = write_summary(rows, st, out)
    files = [out / "results.parquet", *summary.files]
    return SweepResult(out, len(rows), ran, summary.errors, summary, files)


def _run(st: Study, cases: list[dict], todo: list[tuple[int, str]], store: ResultStore,
         workers: int | None, scheduler: str | None, progress: bool | None,
         on_row: Callable[[dict[str, Any]], None] | None) -> int:
    from distributed import as_completed

    blob = st.ssp.read_bytes()
    digest = hashlib.sha256(blob).hexdigest()
    client, cluster = _client(workers, scheduler)
    bar = Progress(len(todo), progress if progress is not None else sys.stderr.isatty())
    done = errors = 0
    begin = time.monotonic()
    try:
        shared = client.scatter(blob, broadcast=True)
        futures = {}
        for i, v in todo:
            f = client.submit(run_task, shared, digest, _request(st, cases[i], v), st.timeout,
                              key=f"run-{digest[:8]}-{st.digest[:8]}-{i}-{v}", pure=False,
                              retries=0)
            futures[f] = (i, v)
        for batch in as_completed(list(futures)).batches():
            rows = []
            for f in batch:
                i, v = futures.pop(f)
                rows.append(store.row(i, v, cases[i], _result(f)))
                f.release()
            store.append(rows)
            for row in rows if on_row is not None else ():
                on_row(row)
            done += len(rows)
            errors += sum(r["status"] == "error" for r in rows)
            bar.update(done, note=_note(done, len(todo), errors, time.monotonic() - begin))
        bar.close()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    return done


def _result(future) -> dict[str, Any]:
    """A task's row; a task that failed on the Dask side (its worker died, a lost
    connection) is an error row too."""
    try:
        return future.result()
    except Exception as e:
        return error_row(f"task failed on the cluster: {type(e).__name__}: {e}")


def _note(done: int, total: int, errors: int, elapsed: float) -> str:
    eta = elapsed / done * (total - done) if done else math.inf
    text = "?" if not math.isfinite(eta) else time.strftime("%H:%M:%S", time.gmtime(eta))
    return f"{done}/{total} runs, {errors} errors, ETA {text}"
