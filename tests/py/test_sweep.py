"""`freefloat sweep` on Dask: rows equal to serial simulate() runs, a real scheduler and
workers by address, interruption and resume, failing runs as rows (freefloat.sweep)."""

from __future__ import annotations

import math
import subprocess
import threading

import pyarrow.parquet as pq
import pytest
from sweepkit import (
    check_against_serial,
    kill_when_rows_are_written,
    read_rows,
    same,
    sweep_command,
    write_study,
)

from freefloat.errors import StudyError
from freefloat.study.sweep import sweep
from freefloat.study.worker import Runner, run_case


def test_local_cluster_equals_serial_runs_and_records_the_failing_case(tmp_path, ssp, shared):
    study = write_study(tmp_path, ssp)
    seen: list[dict] = []
    r = sweep(study, tmp_path / "out", workers=2, progress=False, on_row=seen.append)
    rows = read_rows(tmp_path / "out")
    check_against_serial(rows, study, shared)
    seen.sort(key=lambda x: (x["case"], ["NoAdaptation", "Composite"].index(x["variant"])))
    assert len(seen) == len(rows) and all(same(a, b) for a, b in zip(seen, rows))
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


def test_sweep_on_a_running_scheduler_and_two_workers(tmp_path, ssp, shared, dask_scheduler):
    """`dask scheduler` and two `dask worker` processes on 127.0.0.1, in directories of
    their own (the archive reaches them as bytes), driven through --scheduler."""
    study = write_study(tmp_path, ssp, samples=0)
    p = subprocess.run(sweep_command(study, tmp_path / "out", "--scheduler", dask_scheduler),
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert "4 rows (4 run now, 2 errors)" in p.stdout
    assert "sweep: dashboard http://127.0.0.1:" in p.stderr  # the scheduler's, port :0
    check_against_serial(read_rows(tmp_path / "out"), study, shared)


def test_interrupted_and_resumed_equals_uninterrupted(tmp_path, ssp, dask_scheduler):
    """The sweep's process group is killed (SIGKILL: no clean-up) once some rows are on disk;
    --resume runs the rest; the rows equal those of one uninterrupted sweep.

    The killed sweep is `freefloat sweep --workers 1`, its own LocalCluster (killed with it):
    one worker suffices to have rows done and rows missing, and leaves them further apart. The
    uninterrupted sweep and the resume run on the shared cluster (conftest.dask_scheduler):
    neither claim depends on where the rows are computed, and every column is compared."""
    # 5 s a case (about 0.15 s of CPU): the rows still missing when the first is on disk take
    # far longer than the 50 ms the interruption may lag behind it.
    study = write_study(tmp_path, ssp, samples=4, variants=("Composite",), stop=5.0)
    whole = tmp_path / "whole"
    sweep(study, whole, scheduler=dask_scheduler, progress=False)
    part = tmp_path / "part"
    kill_when_rows_are_written(sweep_command(study, part, "--workers", "1"), part)
    written = sum(pq.read_table(f).num_rows for f in (part / ".parts").glob("*.parquet"))
    assert 0 < written < 6, written  # interrupted with rows done and rows missing
    assert not (part / "results.parquet").exists()
    r = subprocess.run(sweep_command(study, part, "--scheduler", dask_scheduler, "--resume"),
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert f"6 rows ({6 - written} run now" in r.stdout
    a, b = read_rows(whole), read_rows(part)
    assert len(a) == len(b) == 6
    assert all(same(x, y) for x, y in zip(a, b))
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
    # The 1 s just timed is its loop plus the run's fixed cost (initialization and the
    # recording's set-up); 100 s of simulation take 100 such loops plus that cost once.
    # The kill comes after five times the 1 s run: mid-run unless the fixed cost alone were
    # above ~20 loops of a second (measured: about 3), on a slow machine and on a fast one.
    threading.Timer(5 * warm["wall_s"], runner.proc.kill).start()
    row = runner.run(ssp, dict(request, stop=100.0), timeout=600)
    assert row == dict(row, status="error", message="the run's process died (killed by SIGKILL)")
    runner = Runner()
    row = runner.run(ssp, request, timeout=600)
    assert row["status"] == "ok" and row["parameters"] == {"plant.target.mass": 87.5}
    assert row == dict(run_case(ssp, request), wall_s=row["wall_s"])
    runner.kill()


def test_a_sweep_leaves_no_archive_copy_or_extraction_behind(tmp_path, ssp, monkeypatch):
    """The workers' copies of the archive and their runners' extractions live in each Dask
    worker's own directory and go with it: after a sweep on a cluster of our own and the
    cluster stopped (SIGTERM, as a user ends `dask worker`), the temporary directory the
    workers were given holds no freefloat-sweep-* or freefloat-ssp-* folder. (Before, each
    worker left its archive copy in the system's temp dir and each runner its extractions.)"""
    from sweepkit import dask_cluster

    tmp = tmp_path / "tmp"
    tmp.mkdir()
    monkeypatch.setenv("TMPDIR", str(tmp))  # the cluster's processes inherit it
    study = write_study(tmp_path, ssp, samples=0)
    (tmp_path / "dask").mkdir()
    with dask_cluster(tmp_path / "dask") as (address, _):
        p = subprocess.run(sweep_command(study, tmp_path / "out", "--scheduler", address),
                           capture_output=True, text=True, timeout=300)
        assert p.returncode == 0, p.stderr
        assert "4 rows (4 run now, 2 errors)" in p.stdout
    left = [str(f.relative_to(tmp)) for f in tmp.rglob("freefloat-*")]
    assert not left, f"left behind: {left}"
