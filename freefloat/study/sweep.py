"""Robustness studies on Dask (DESIGN §10): `freefloat sweep STUDY --out DIR`.

One task is a batch of (case, variant) runs of the master (worker.py), submitted a window at
a time (submit.py). Without a scheduler address the tasks run on a `distributed.LocalCluster`
of worker processes with one thread each; with one they run on that cluster. The archive is
scattered to the workers as bytes. Rows are written as they arrive (store.py), so an
interrupted sweep loses only the runs in flight (and at most a few seconds of rows not yet
written), and `resume` runs only the pairs that DIR lacks. At the end: DIR/results.parquet,
summary.json, summary.md and the figures (summary.py).
"""

from __future__ import annotations

import json
import logging
import os
import shutil
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Sequence

from freefloat.cosim.stepping.progress import Progress
from freefloat.errors import StudyError
from freefloat.study.spec import Study, check_study, load_study
from freefloat.study.store import ResultStore, schema_for
from freefloat.study.submit import Submitter, pending_pairs
from freefloat.study.summary import Summary, write_summary

#: Messages a Dask comm keeps for debugging (the client's; a local scheduler's too).
LOG_LENGTH = 20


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

    # Every Dask comm keeps its last low-level-log-length messages (1000 by default) for
    # debugging: a task's message holds its K requests, so the client and a local scheduler
    # would hold 1000 tasks' worth per worker (measured: ~3 KB a run of a 20 000-run study).
    dask.config.set({"distributed.admin.low-level-log-length": LOG_LENGTH})
    if scheduler:
        try:
            return Client(scheduler, timeout="60s"), None
        except (OSError, TimeoutError) as e:
            raise StudyError(f"--scheduler {scheduler}: cannot connect ({e})") from None
    n = workers or os.cpu_count() or 1
    # A task is a batch of about a second or a run of seconds, its worker's runner warm: the
    # scheduler must not steal or copy it around.
    dask.config.set({"distributed.scheduler.work-stealing": False})
    # The scheduler lives in this process: its INFO lines would bury the progress bar.
    logging.getLogger("distributed").setLevel(logging.WARNING)
    # ':0': the scheduler's HTTP server (always started) on a free port, never a taken 8787.
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                           dashboard_address=":0")
    return Client(cluster), cluster


def _dashboard(client) -> str:
    """The scheduler's dashboard address, where Dask users look first (its pages are served
    where bokeh is installed)."""
    try:
        return client.dashboard_link or "none (the scheduler runs none)"
    except KeyError:  # a scheduler started with --no-dashboard
        return "none (the scheduler runs none)"


def sweep(study: str | Path, out: str | Path, *, workers: int | None = None,
          scheduler: str | None = None, resume: bool = False, batch: int | None = None,
          progress: bool | None = None,
          on_row: Callable[[dict[str, Any]], None] | None = None,
          cases: int | Sequence[int] | None = None) -> SweepResult:
    """Runs a study: every (case, variant) pair, on Dask.

    Parameters:
        study: the study file (TOML, see freefloat.study).
        out: the output directory (results.parquet, summary.json, summary.md, figures).
        workers: LocalCluster worker processes (default: the machine's cores); ignored with
            `scheduler`.
        scheduler: address of a running Dask scheduler, e.g. tcp://10.0.0.5:8786.
        resume: continue the sweep in `out`, running only the pairs it lacks.
        batch: pairs per Dask task (default: the study's `batch`, else chosen so that a task
            holds about a second of runs, see submit.py).
        progress: progress bar on stderr (None: when stderr is a terminal).
        on_row: called with each row as it is written (e.g. a display of one's own).
        cases: run only some cases: the first N (an int) or these case numbers (from 0, the
            explicit cases first); the others stay to run (--resume without it runs them).

    Every check of the study runs before any task: a bad file raises StudyError (one line).
    """
    st = load_study(study)
    picked = selection(st, cases)
    check_study(st)
    out = Path(out)
    _prepare(st, out, resume)
    store = ResultStore(out, schema_for(st), st.variants, st.n_cases)
    ran = 0
    try:
        todo = [(i, v) for i in (range(st.n_cases) if picked is None else picked)
                for v in st.variants if (i, v) not in store.done]
        if todo:
            ran = _run(st, store, workers, scheduler, batch if batch is not None else st.batch,
                       progress, on_row, picked, len(todo))
    finally:
        store.compact()  # also after an interruption: what finished is in results.parquet
    rows = store.read()
    summary = write_summary(rows, st, out)
    files = [out / "results.parquet", *summary.files]
    return SweepResult(out, len(rows), ran, summary.errors, summary, files)


def selection(st: Study, cases: int | Sequence[int] | None) -> list[int] | None:
    """--cases: the case numbers to run (None: all), checked against the study's cases."""
    if cases is None:
        return None
    if isinstance(cases, int):
        return list(range(min(cases, st.n_cases)))
    beyond = [i for i in cases if not 0 <= i < st.n_cases]
    if beyond:
        raise StudyError(f"--cases: {st.path.name} has cases 0 to {st.n_cases - 1}, no case "
                         f"{beyond[0]}")
    return list(cases)


def _run(st: Study, store: ResultStore, workers: int | None, scheduler: str | None,
         batch: int | None, progress: bool | None,
         on_row: Callable[[dict[str, Any]], None] | None, picked: list[int] | None,
         total: int) -> int:
    client, cluster = _client(workers, scheduler)
    try:
        print(f"sweep: dashboard {_dashboard(client)}", file=sys.stderr, flush=True)
        bar = Progress(total, progress if progress is not None else sys.stderr.isatty())
        pairs = pending_pairs(st, store.done, picked)
        return Submitter(client, st, store, batch, on_row).run(pairs, total, bar)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
