"""What the sweep tests share (tests/py/test_sweep.py, test_sweep_scale.py): the study with a
failing case, rows read and compared with serial simulate() runs, a real Dask scheduler with two
workers, and a sweep killed once its first rows are on disk."""

from __future__ import annotations

import functools
import json
import math
import os
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from freefloat.cosim.master import simulate
from freefloat.errors import FreeFloatError
from freefloat.study.spec import load_study
from freefloat.study.worker import RECORD

# Two sampled targets, the chapter's target and a singular start pose (q2 = q4 = 0: the arm
# stretched out; the plant's integrator gives up at t = 15 ms and it returns fmi2Error).
STUDY = """ssp = "{ssp}"
variants = {variants}
stop = {stop}
step = 0.001
samples = {samples}
seed = 11
[set]
"sensor.ft.noise.force_std" = 0.2
[target]
shape = ["box", "ellipsoid"]
size = [0.3, 1.0]
mass = {{ dist = "loguniform", low = 10.0, high = 300.0 }}
com = [[-0.1, 0.1], [-0.1, 0.1], [0.4, 0.6]]
[[case]]
"plant.target.mass" = 87.5
[[case]]
"plant.q0[2]" = 0.0
"plant.q0[4]" = 0.0
"""
VOLATILE = {"wall_s"}  # the only column that depends on the machine


def write_study(tmp_path: Path, ssp: Path, samples: int = 2,
                variants: tuple[str, ...] = ("NoAdaptation", "Composite"),
                stop: float = 0.5) -> Path:
    """STUDY with these samples, variants and stop time, as tmp_path/study.toml."""
    path = tmp_path / "study.toml"
    path.write_text(STUDY.format(ssp=ssp, samples=samples, variants=json.dumps(variants),
                                 stop=stop))
    return path


def read_rows(out: Path) -> list[dict]:
    return pq.read_table(out / "results.parquet").to_pylist()


def same(a: dict, b: dict) -> bool:
    """Equal rows, NaN equal to NaN, wall time aside."""
    return a.keys() == b.keys() and all(
        k in VOLATILE or a[k] == b[k] or (isinstance(a[k], float) and math.isnan(a[k])
                                          and math.isnan(b[k])) for k in a)


def _serial_run(ssp: Path, variant: str, stop: float, step: float, overrides: dict) -> tuple:
    """(rms, steps, mass estimate, error) of a plain simulate() call."""
    try:
        r = simulate(ssp, variant, stop=stop, step=step, overrides=overrides, record=RECORD,
                     progress=False)
    except FreeFloatError as e:
        return (None, 0, None, str(e))
    e = r.data["controller.e_p[1]"] ** 2 + r.data["controller.e_p[2]"] ** 2 \
        + r.data["controller.e_p[3]"] ** 2
    # summed in order, as the master's running sum of eq. 28 adds the points
    return (math.sqrt(np.cumsum(e)[-1] / len(e)), r.steps,
            float(r.data["adaptation.ahat[1]"][-1]), "")


def _serial(study: Path, shared) -> dict[tuple[int, str], tuple]:
    """(case, variant) -> _serial_run of the study's pair. Each run is computed once per pytest
    invocation (conftest.Shared): the studies of test_sweep.py share their explicit cases."""
    st = load_study(study)
    out = {}
    for i in range(st.n_cases):
        for v in st.variants:
            args = (str(st.ssp), v, st.stop, st.step, sorted(st.case(i).items()))
            out[(i, v)] = shared.get("serial", args, functools.partial(
                _serial_run, st.ssp, v, st.stop, st.step, st.case(i)))
    return out


def check_against_serial(got: list[dict], study: Path, shared) -> None:
    """The sweep's rows are those of serial simulate() runs of the study, in case then variant
    order: a failing run's row holds its message, an ok row its figures bit for bit. shared:
    conftest's `shared` fixture, where the serial runs are kept."""
    serial, variants = _serial(study, shared), load_study(study).variants
    assert [(r["case"], r["variant"]) for r in got] == sorted(
        serial, key=lambda k: (k[0], variants.index(k[1])))
    for r in got:
        rms, steps, mass, message = serial[(r["case"], r["variant"])]
        if message:
            assert r["status"] == "error" and r["message"] == message, r
        else:
            # The same FMUs, inputs and arithmetic in another process: bit-identical.
            assert r["status"] == "ok" and r["message"] == "", r
            assert (r["rms"], r["steps"], r["mass_estimate"]) == (rms, steps, mass)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _dask(*args: str, cwd: Path) -> subprocess.Popen:
    """A `dask` command in a session of its own (its process group can be killed whole)."""
    return subprocess.Popen([str(Path(sys.executable).parent / "dask"), *args], cwd=cwd,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)


def _wait_for(port: int, proc: subprocess.Popen) -> None:
    """Until the scheduler accepts connections (its start-up takes seconds on a busy
    machine)."""
    deadline = time.monotonic() + 180
    while time.monotonic() < deadline:
        assert proc.poll() is None, "dask scheduler exited"
        with socket.socket() as s:
            if s.connect_ex(("127.0.0.1", port)) == 0:
                return
        time.sleep(0.2)
    pytest.fail(f"dask scheduler not listening on port {port} after 180 s")


@contextmanager
def dask_cluster(where: Path) -> Iterator[tuple[str, list[subprocess.Popen]]]:
    """A `dask scheduler` on a free loopback port and two `dask worker` processes, w0 and w1
    (one thread each, in directories of their own: the archive reaches them as bytes), once
    the scheduler listens: (address, [scheduler, w0, w1]). Each worker is a process group
    (nanny, worker, runner); whatever is still running at the end is stopped."""
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    procs = [_dask("scheduler", "--host", "127.0.0.1", "--port", str(port),
                   "--dashboard-address", ":0", cwd=where)]
    try:
        for k in range(2):
            wd = where / f"w{k}"
            wd.mkdir()
            procs.append(_dask("worker", address, "--name", f"w{k}", "--nworkers", "1",
                               "--nthreads", "1", "--host", "127.0.0.1", "--no-dashboard",
                               cwd=wd))
        _wait_for(port, procs[0])
        yield address, procs
    finally:
        for proc in reversed(procs):
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGTERM)
        for proc in procs:
            proc.wait(timeout=60)


def sweep_command(study: Path, out: Path, *options: str) -> list[str]:
    """`freefloat sweep STUDY --out OUT OPTIONS --no-progress` in this interpreter."""
    return [sys.executable, "-m", "freefloat", "sweep", str(study), "--out", str(out),
            *options, "--no-progress"]


def kill_when_rows_are_written(command: list[str], out: Path) -> None:
    """Runs the sweep `command` writing into `out` in a session of its own and kills its
    process group (SIGKILL: no clean-up) as soon as a part of rows is on disk."""
    p = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                         start_new_session=True)
    deadline = time.monotonic() + 240
    while not list((out / ".parts").glob("*.parquet")) and time.monotonic() < deadline:
        assert p.poll() is None, "the sweep ended before it was interrupted"
        time.sleep(0.05)
    os.killpg(p.pid, signal.SIGKILL)
    p.wait()
