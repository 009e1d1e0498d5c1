"""`freefloat sweep` on Dask: rows equal to serial simulate() runs, a real scheduler and
workers by address, interruption and resume, failing runs as rows (freefloat.sweep)."""

from __future__ import annotations

import functools
import json
import math
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from freefloat.cosim.master import simulate
from freefloat.errors import FreeFloatError, StudyError
from freefloat.study.spec import load_study
from freefloat.study.sweep import sweep
from freefloat.study.worker import RECORD, Runner, run_case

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


@pytest.fixture(scope="module")
def ssp(dist_dir: Path) -> Path:
    path = dist_dir / "freefloat.ssp"
    assert path.is_file(), f"{path} missing: run `make build`"
    return path


def _write(tmp_path: Path, ssp: Path, samples: int = 2,
           variants: tuple[str, ...] = ("NoAdaptation", "Composite"), stop: float = 0.5) -> Path:
    path = tmp_path / "study.toml"
    path.write_text(STUDY.format(ssp=ssp, samples=samples, variants=json.dumps(variants),
                                 stop=stop))
    return path


def _rows(out: Path) -> list[dict]:
    return pq.read_table(out / "results.parquet").to_pylist()


def _same(a: dict, b: dict) -> bool:
    """Equal rows, NaN equal to NaN, wall time aside."""
    return a.keys() == b.keys() and all(
        k in VOLATILE or a[k] == b[k] or (isinstance(a[k], float) and math.isnan(a[k])
                                          and math.isnan(b[k])) for k in a)


@functools.lru_cache(maxsize=None)
def _serial(study: Path) -> dict[tuple[int, str], tuple]:
    """(case, variant) -> (rms, steps, mass estimate, error) of plain simulate() calls."""
    st = load_study(study)
    out = {}
    for i in range(st.n_cases):
        for v in st.variants:
            try:
                r = simulate(st.ssp, v, stop=st.stop, step=st.step, overrides=st.case(i),
                             record=RECORD, progress=False)
                e = r.data["controller.e_p[1]"] ** 2 + r.data["controller.e_p[2]"] ** 2 \
                    + r.data["controller.e_p[3]"] ** 2
                # summed in order, as the master's running sum of eq. 28 adds the points
                out[(i, v)] = (math.sqrt(np.cumsum(e)[-1] / len(e)), r.steps,
                               float(r.data["adaptation.ahat[1]"][-1]), "")
            except FreeFloatError as e:
                out[(i, v)] = (None, 0, None, str(e))
    return out


def _check_against_serial(rows: list[dict], study: Path) -> None:
    serial, variants = _serial(study), load_study(study).variants
    assert [(r["case"], r["variant"]) for r in rows] == sorted(
        serial, key=lambda k: (k[0], variants.index(k[1])))
    for r in rows:
        rms, steps, mass, message = serial[(r["case"], r["variant"])]
        if message:
            assert r["status"] == "error" and r["message"] == message, r
        else:
            # The same FMUs, inputs and arithmetic in another process: bit-identical.
            assert r["status"] == "ok" and r["message"] == "", r
            assert (r["rms"], r["steps"], r["mass_estimate"]) == (rms, steps, mass)


def test_local_cluster_equals_serial_runs_and_records_the_failing_case(tmp_path, ssp):
    study = _write(tmp_path, ssp)
    seen: list[dict] = []
    r = sweep(study, tmp_path / "out", workers=2, progress=False, on_row=seen.append)
    rows = _rows(tmp_path / "out")
    _check_against_serial(rows, study)
    seen.sort(key=lambda x: (x["case"], ["NoAdaptation", "Composite"].index(x["variant"])))
    assert len(seen) == len(rows) and all(_same(a, b) for a, b in zip(seen, rows))
    failed = [x for x in rows if x["status"] == "error"]
    assert [(x["case"], x["variant"]) for x in failed] == [(1, "NoAdaptation"), (1, "Composite")]
    assert "fmi2DoStep: component 'plant' returned Error" in failed[0]["message"]
    assert r.errors == 2 and r.rows == 8 and r.ran == 8
    # Columns: set, explicit and generated parameters; the explicit case's unset target
    # parameters are the values the run had (the FMU defaults of DESIGN §2).
    first = rows[0]
    assert first["sensor.ft.noise.force_std"] == 0.2 and first["plant.target.com[3]"] == 0.5
    assert all(math.isnan(x["plant.target.mass"]) for x in failed)  # not set, never known
    summary = (tmp_path / "out" / "summary.md").read_text()
    assert "| Composite | 4 | 1 |" in summary
    for f in ("summary.json", "rms.png", "rms_vs_mass.png", "mass_estimate.png"):
        assert (tmp_path / "out" / f).stat().st_size > 0
    # Nothing left to run: a resume only rewrites the summary.
    again = sweep(study, tmp_path / "out", resume=True, progress=False)
    assert again.ran == 0 and again.rows == 8
    with pytest.raises(StudyError, match="already holds a sweep"):
        sweep(study, tmp_path / "out", progress=False)
    study.write_text(study.read_text().replace("seed = 11", "seed = 12"))
    with pytest.raises(StudyError, match="not the study file .* was made from"):
        sweep(study, tmp_path / "out", resume=True, progress=False)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _dask(*args: str, cwd: Path) -> subprocess.Popen:
    return subprocess.Popen([str(Path(sys.executable).parent / "dask"), *args], cwd=cwd,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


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


def _scheduler(cwd: Path) -> tuple[int, str, subprocess.Popen]:
    """A `dask scheduler` on a free loopback port: (port, address, process)."""
    port = _free_port()
    return port, f"tcp://127.0.0.1:{port}", _dask(
        "scheduler", "--host", "127.0.0.1", "--port", str(port), "--dashboard-address", ":0",
        cwd=cwd)


def test_sweep_on_a_running_scheduler_and_two_workers(tmp_path, ssp):
    """`dask scheduler` and two `dask worker` processes on 127.0.0.1, in directories of
    their own (the archive reaches them as bytes), driven through --scheduler."""
    port, address, scheduler = _scheduler(tmp_path)
    procs = [scheduler]
    try:
        for k in range(2):
            wd = tmp_path / f"w{k}"
            wd.mkdir()
            procs.append(_dask("worker", address, "--nworkers", "1", "--nthreads", "1",
                               "--host", "127.0.0.1", "--no-dashboard", cwd=wd))
        _wait_for(port, procs[0])
        study = _write(tmp_path, ssp, samples=0)
        p = subprocess.run([sys.executable, "-m", "freefloat", "sweep", str(study), "--out",
                            str(tmp_path / "out"), "--scheduler", address, "--no-progress"],
                           capture_output=True, text=True, timeout=300)
        assert p.returncode == 0, p.stderr
        assert "4 rows (4 run now, 2 errors)" in p.stdout
        assert "sweep: dashboard http://127.0.0.1:" in p.stderr  # the scheduler's, port :0
        _check_against_serial(_rows(tmp_path / "out"), study)
    finally:
        for proc in reversed(procs):
            proc.terminate()
        for proc in procs:
            proc.wait(timeout=60)


def test_interrupted_and_resumed_equals_uninterrupted(tmp_path, ssp):
    """The sweep's process group is killed (SIGKILL: no clean-up) once some rows are on disk;
    --resume runs the rest; the rows equal those of one uninterrupted sweep."""
    # 5 s a case (about 0.15 s of CPU): the rows still missing when the first is on disk take
    # far longer than the 50 ms the interruption may lag behind it.
    study = _write(tmp_path, ssp, samples=4, variants=("Composite",), stop=5.0)
    whole = tmp_path / "whole"
    sweep(study, whole, workers=2, progress=False)
    part = tmp_path / "part"
    cmd = [sys.executable, "-m", "freefloat", "sweep", str(study), "--out", str(part),
           "--workers", "2", "--no-progress"]
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                         start_new_session=True)
    deadline = time.monotonic() + 240
    while not list((part / ".parts").glob("*.parquet")) and time.monotonic() < deadline:
        assert p.poll() is None, "the sweep ended before it was interrupted"
        time.sleep(0.05)
    os.killpg(p.pid, signal.SIGKILL)
    p.wait()
    written = sum(pq.read_table(f).num_rows for f in (part / ".parts").glob("*.parquet"))
    assert 0 < written < 6, written  # interrupted with rows done and rows missing
    assert not (part / "results.parquet").exists()
    r = subprocess.run(cmd + ["--resume"], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert f"6 rows ({6 - written} run now" in r.stdout
    a, b = _rows(whole), _rows(part)
    assert len(a) == len(b) == 6
    assert all(_same(x, y) for x, y in zip(a, b))
    assert not list((part / ".parts").glob("*.parquet"))  # compacted


def test_runner_turns_a_timeout_and_a_dying_process_into_rows(ssp):
    request = {"variant": "Composite", "overrides": {}, "stop": 1.0, "step": 0.001,
               "parameters": ["plant.target.mass"]}
    runner = Runner()
    # The runner's first request includes its start-up (importing numpy and fmpy, ~1 s):
    # 10 ms cannot suffice.
    row = runner.run(ssp, request, timeout=0.01)
    assert row["status"] == "error" and row["message"].startswith("timeout: no result after")
    assert not runner.alive()
    runner = Runner()
    for _ in range(2):  # start-up, then a run on the runner's built master: its time alone
        warm = runner.run(ssp, request, timeout=600)
        assert warm["status"] == "ok"
    # 20 s of simulation take about 20 times the 1 s just timed; the kill comes after a quarter
    # of that: mid-run on a slow machine and on a fast one.
    threading.Timer(5 * warm["wall_s"], runner.proc.kill).start()
    row = runner.run(ssp, dict(request, stop=20.0), timeout=600)
    assert row == dict(row, status="error", message="the run's process died (killed by SIGKILL)")
    runner = Runner()
    row = runner.run(ssp, request, timeout=600)
    assert row["status"] == "ok" and row["parameters"] == {"plant.target.mass": 87.5}
    assert row == dict(run_case(ssp, request), wall_s=row["wall_s"])
    runner.kill()
