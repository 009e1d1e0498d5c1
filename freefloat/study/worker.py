"""The worker side of a sweep: one task is a batch of (case, variant) runs of the master.

On a Dask worker, `run_batch` receives the archive as bytes (scattered once to every worker)
and writes it to a worker-local file the first time it sees it, so workers need no shared file
system. The run itself happens in a runner process that the worker starts once per thread and
reuses (``python -m freefloat.study.worker``, requests and rows as pickles on its stdin and
stdout). The runner keeps one Master per variant, so the archive and its FMUs are extracted
once, and runs each case on it with the case's values set before initialization. A run that
hangs past the study's timeout, or crashes its process, is killed and becomes an error row,
and the next run gets a fresh runner; the Dask worker lives on. A batch runs its pairs one by
one on the thread's runner, so each pair keeps its own timeout and a failing pair is its own
error row: the other rows of the batch are kept.
"""

from __future__ import annotations

import atexit
import hashlib
import math
import os
import select
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

import freefloat
from freefloat.cosim.isolation.protocol import describe_exit, exit_with_parent, receive, send

#: What a row needs from a run (chapter eq. 28 and the mass estimate; the reference and actual
#: positions for a controller that gives no e_p, docs/own-fmu.md; whether and when the
#: plant captured, DESIGN §17).
RECORD = ["controller.e_p", "controller.e_o", "adaptation.ahat[1]", "plant.ee.r",
          "trajectory.ref.r", "plant.captured", "plant.capture.time"]

_lock = threading.Lock()
_files: dict[str, Path] = {}      # archive digest -> its worker-local copy
_local = threading.local()        # this thread's runner


def error_row(message: str, wall: float = math.nan) -> dict[str, Any]:
    """A failed run: status error with its message on one line."""
    return {"status": "error", "message": " ".join(str(message).split()) or "error",
            "rms": math.nan, "max_e_p": math.nan, "max_e_o": math.nan,
            "mass_estimate": math.nan, "captured": None, "capture_time": None,
            "steps": 0, "wall_s": wall, "parameters": {}}


def capture_of(data) -> tuple[float | None, float | None]:
    """(captured 1 or 0, its time) of a run (DESIGN §17); None (null in the Parquet rows) for
    what is not known: the time of a capture that did not happen, both for a plant that has
    no capture outputs (a user's). None, not NaN: rows compare equal to themselves."""
    if "plant.captured" not in data.dtype.names:
        return None, None
    held = float(data["plant.captured"][-1] > 0.5)
    return held, float(data["plant.capture.time"][-1]) if held else None


def _simulate(ssp: str | Path, request: dict[str, Any], masters: dict | None):
    """One run. With `masters` (the runner's cache), through a Master per (archive, variant)
    that is built, so its archive extracted, once and run again for every case: the case's
    values are set before initialize (Master.set), as simulate() applies its overrides. A
    case with text values (enumeration names) goes through simulate(); a Master that raised
    is dropped, so that nothing of a failed run reaches the next one."""
    from freefloat.cosim.master import Master, simulate

    overrides = request["overrides"]
    times = {"stop": request["stop"], "step": request["step"], "progress": False}
    opts = {k: request.get(k) for k in ("replace", "isolate", "timeout")}  # spec.run_options
    if masters is None or any(isinstance(v, str) for v in overrides.values()):
        return simulate(ssp, request["variant"], overrides=overrides, record=RECORD, **times,
                        **opts)
    key = (str(ssp), request["variant"], repr(opts))
    # The extraction beside the worker's copy of the archive: one folder to remove per worker.
    m = masters.pop(key, None) or Master(ssp, request["variant"], record=RECORD,
                                         workdir=Path(ssp).parent, **opts)
    try:
        for name, value in overrides.items():
            m.set(name, value)
        r = m.run(**times)
    except BaseException:
        m.close()
        raise
    masters[key] = m
    return r


def run_case(ssp: str | Path, request: dict[str, Any], masters: dict | None = None
             ) -> dict[str, Any]:
    """Runs one (case, variant) in this process and returns its row (never raises for a
    failing run). request: variant, overrides, stop, step, parameters (names whose value
    after initialization the row reports). masters: a cache of built Masters to reuse."""
    import numpy as np

    from freefloat.errors import FreeFloatError
    from freefloat.report.analysis import columns, has_columns, position_error, rms_position_error

    begin = time.perf_counter()
    try:
        r = _simulate(ssp, request, masters)
        e_p = position_error(r.data)
        names = r.data.dtype.names
        mass = float(r.data["adaptation.ahat[1]"][-1]) if "adaptation.ahat[1]" in names \
            else math.nan
        max_e_o = math.nan  # a controller that gives no e_o (docs/own-fmu.md)
        if has_columns(r.data, "controller.e_o", 3):
            e_o = columns(r.data, "controller.e_o", 3)
            max_e_o = float(np.sqrt((e_o * e_o).sum(axis=1)).max())
        captured, capture_time = capture_of(r.data)
        row = {"status": "ok", "message": "", "rms": rms_position_error(r.data),
               "max_e_p": float(np.sqrt((e_p * e_p).sum(axis=1)).max()),
               "max_e_o": max_e_o,
               "mass_estimate": mass, "captured": captured, "capture_time": capture_time,
               "steps": r.steps,
               "parameters": {k: r.parameters[k] for k in request["parameters"]
                              if k in r.parameters}}
    except FreeFloatError as e:
        row = error_row(str(e))
    except Exception as e:  # any failure of one run is that run's row, not the sweep's
        row = error_row(f"{type(e).__name__}: {e}")
    row["wall_s"] = time.perf_counter() - begin
    return row


class Runner:
    """A persistent runner process; `run` returns a row, or an error row when the process
    exceeds the time limit (it is killed) or dies."""

    def __init__(self) -> None:
        env = dict(os.environ)
        root = str(Path(freefloat.__file__).resolve().parent.parent)
        env["PYTHONPATH"] = os.pathsep.join(p for p in (root, env.get("PYTHONPATH")) if p)
        self.proc = subprocess.Popen([sys.executable, "-m", "freefloat.study.worker"],
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE, env=env)

    def alive(self) -> bool:
        return self.proc.poll() is None

    def run(self, ssp: Path, request: dict[str, Any], timeout: float) -> dict[str, Any]:
        begin = time.perf_counter()
        try:
            send(self.proc.stdin, (str(ssp), request))
            ready, _, _ = select.select([self.proc.stdout], [], [], timeout)
            if not ready:
                self.kill()
                return error_row(f"timeout: no result after {timeout:g} s (run killed)",
                                 time.perf_counter() - begin)
            return receive(self.proc.stdout)
        except (EOFError, BrokenPipeError, OSError):
            how = describe_exit(self.proc.wait())
            return error_row(f"the run's process died ({how})", time.perf_counter() - begin)

    def kill(self) -> None:
        self.proc.kill()
        self.proc.wait()


def _archive_file(blob: bytes, digest: str) -> Path:
    """This worker's copy of the archive, written once per worker process."""
    with _lock:
        if digest not in _files:
            if hashlib.sha256(blob).hexdigest() != digest:
                raise ValueError("the archive arrived corrupted (sha256 differs)")
            folder = Path(tempfile.mkdtemp(prefix="freefloat-sweep-", dir=_scratch()))
            atexit.register(shutil.rmtree, folder, ignore_errors=True)
            path = folder / f"{digest[:16]}.ssp"
            path.write_bytes(blob)
            _files[digest] = path
        return _files[digest]


def _scratch() -> str | None:
    """Where this worker keeps its files: a Dask worker's own directory, which Dask removes when
    the worker ends and purges when a killed worker left it (so a sweep leaves no archive copy
    or extraction behind); else the system's temporary directory."""
    try:
        from distributed import get_worker
        return get_worker().local_directory
    except (ImportError, ValueError):
        return None


def _runner() -> Runner:
    """This thread's runner, started again after a run killed or crashed it."""
    runner = getattr(_local, "runner", None)
    if runner is None or not runner.alive():
        runner = _local.runner = Runner()
    return runner


def run_batch(blob: bytes, digest: str, requests: list[dict[str, Any]], timeout: float
              ) -> list[dict[str, Any]]:
    """The Dask task: the rows of `requests`, in order, each run in this thread's runner
    process (each with `timeout` of its own). A pair that fails, in its run or in starting
    its runner, is its error row; the next pair gets a fresh runner and the batch goes on."""
    path = _archive_file(blob, digest)
    rows = []
    for request in requests:
        begin = time.perf_counter()
        try:
            rows.append(_runner().run(path, request, timeout))
        except Exception as e:  # a runner that cannot start: this pair's row, not the batch's
            rows.append(error_row(f"{type(e).__name__}: {e}", time.perf_counter() - begin))
    return rows


def main() -> int:
    """Runner process: requests on stdin, rows on stdout, until stdin closes."""
    import logging
    # A failing run is a row with its message: its log lines would only repeat it.
    logging.basicConfig(level=logging.CRITICAL, format="%(name)s: %(message)s")
    threading.Thread(target=exit_with_parent, args=(os.getppid(),), daemon=True).start()
    requests = os.fdopen(os.dup(0), "rb")
    rows = os.fdopen(os.dup(1), "wb")
    os.dup2(2, 1)  # what an FMU prints goes to stderr, never into the row stream
    masters: dict = {}
    while True:
        try:
            ssp, request = receive(requests)
        except EOFError:  # the worker is done with this runner: its extractions go too
            for m in masters.values():
                m.close()
            return 0
        send(rows, run_case(ssp, request, masters))


if __name__ == "__main__":
    sys.exit(main())
