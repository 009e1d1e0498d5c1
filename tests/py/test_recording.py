"""Recording in bounded memory (DESIGN §15) on dist/freefloat.ssp: a run streamed to its files
in small chunks equals the in-memory run bit for bit, a sampled record keeps exactly the points
t0 + k·DT, the running RMS of eq. 28 does not depend on the sampling, a run killed or
interrupted mid-way leaves a readable partial file, an FMU error keeps what came before, and
real-time pacing follows the wall clock without changing a number."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest
from clikit import run_cli
from numpy.lib.recfunctions import repack_fields

from freefloat.cosim.master import Master, Recording, load_result, simulate
from freefloat.cosim.recording.record import FIELDS
from freefloat.errors import FmuCallError, ScenarioError, SspError
from freefloat.report.analysis import E_P, rms_of_run, rms_position_error
from freefloat.report.plots import write_csv

STOP = 0.3  # s: 300 steps; chunks of CHUNK rows make several chunks and a partial last one
CHUNK = 64
SCENARIO = {"events": [
    {"time": 0.1, "model": "plant", "variable": "base_wrench[1]", "action": "override",
     "value": 30.0},
    {"time": 0.15, "model": "plant", "variable": "ft.wrench[3]", "action": "bias",
     "value": -1.0},
    {"time": 0.2, "model": "plant", "variable": "base_wrench[1]", "action": "reset"}]}


def _bits(data: np.ndarray) -> tuple:
    return data.dtype.names, data.tobytes()


@pytest.mark.parametrize("loop", ["c", "python"])
def test_streamed_result_equals_the_in_memory_one_bit_for_bit(freefloat_ssp: Path,
                                                              tmp_path: Path, monkeypatch,
                                                              loop: str):
    """Every output, a scenario's changed columns (a free input and a consumer beside its
    producer), five chunks: the Parquet file holds the in-memory rows, the CSV is the bytes
    write_csv gives them."""
    monkeypatch.setenv("FREEFLOAT_STEPPER", loop)
    mem = simulate(freefloat_ssp, "Composite", stop=STOP, scenario=SCENARIO, progress=False)
    rec = Recording(out=tmp_path, formats=["parquet", "csv"], chunk_rows=CHUNK,
                    metadata={"command": "a test"})
    streamed = simulate(freefloat_ssp, "Composite", stop=STOP, scenario=SCENARIO,
                        progress=False, recording=rec)
    assert streamed.status == "complete" and streamed.steps == 300 and len(streamed) == 301
    assert _bits(streamed.data) == _bits(mem.data)
    assert streamed.changed == mem.changed and len(mem.changed) == 2
    assert streamed.parameters == mem.parameters
    write_csv(mem.data, tmp_path / "memory.csv")
    assert (tmp_path / "result.csv").read_bytes() == (tmp_path / "memory.csv").read_bytes()
    f = pq.ParquetFile(tmp_path / "result.parquet")
    assert f.metadata.num_row_groups == 5  # 301 rows in chunks of 64
    meta = json.loads(f.schema_arrow.metadata[b"freefloat"])
    assert (meta["variant"], meta["step"], meta["metadata"]["command"], meta["status"]) == \
        ("Composite.ssd", 1e-3, "a test", "complete")
    assert meta["archive"] == str(freefloat_ssp)
    assert not (tmp_path / "result.parquet.parts").exists()
    # One run record: the JSON file and the Parquet metadata hold it key for key, and read
    # back it is the in-memory run's record (but for the loop's wall time and the metadata).
    assert meta == json.loads((tmp_path / "result.json").read_text())
    assert list(meta) == list(FIELDS)
    assert replace(streamed.record, wall_time=0.0) == \
        replace(mem.record, wall_time=0.0, metadata={"command": "a test"})


def test_sampled_recording_keeps_exactly_the_points_t0_plus_k_dt(freefloat_ssp: Path,
                                                                 tmp_path: Path):
    """Every 7th point (a record interval of 7 steps, across chunk boundaries): the rows of
    the full run at k = 0, 7, 14, ..., with their times, bit for bit."""
    record = ["plant.ee.r", E_P]
    full = simulate(freefloat_ssp, "Composite", stop=STOP, record=record, progress=False).data
    rec = Recording(out=tmp_path, interval=0.007, chunk_rows=10, squares=[E_P])
    sampled = simulate(freefloat_ssp, "Composite", stop=STOP, record=record, progress=False,
                       recording=rec)
    in_memory = simulate(freefloat_ssp, "Composite", stop=STOP, record=record, progress=False,
                         recording=Recording(interval=0.007))
    k = np.arange(0, 301, 7)
    assert _bits(sampled.data) == _bits(full[k]) == _bits(in_memory.data)
    np.testing.assert_array_equal(sampled.column("time"), 0.0 + k * 1e-3)
    assert sampled.record_interval == 0.007 and sampled.steps == 300
    with pytest.raises(SspError, match="not a whole number of communication steps"):
        simulate(freefloat_ssp, "Composite", stop=STOP, record=record, progress=False,
                 recording=Recording(interval=0.0025))


@pytest.mark.parametrize("loop", ["c", "python"])
def test_rms_with_sampling_equals_the_rms_without(freefloat_ssp: Path, monkeypatch,
                                                  loop: str):
    """The running sum of eq. 28 covers every point whatever the record interval, and adds
    as rms_position_error does over the full record: equal to the last bit."""
    monkeypatch.setenv("FREEFLOAT_STEPPER", loop)
    runs = [simulate(freefloat_ssp, "Composite", stop=STOP, record=["plant.ee.r", E_P],
                     progress=False, recording=Recording(interval=dt, squares=[E_P]))
            for dt in (None, 0.05)]
    assert len(runs[0].data) == 301 and len(runs[1].data) == 7
    assert runs[0].points == runs[1].points == 301
    assert rms_of_run(runs[0]) == rms_of_run(runs[1]) == rms_position_error(runs[0].data) > 0
    # from the sampled rows the figure would be another number: the sum is what keeps it
    assert rms_position_error(runs[1].data) != rms_of_run(runs[1])


CHILD = textwrap.dedent("""
    import sys
    from freefloat.cosim.master import Recording, simulate
    simulate(sys.argv[1], "Composite", stop=20.0, record=["plant.ee.r"], progress=False,
             recording=Recording(out=sys.argv[2], formats=["parquet", "csv"], chunk_rows=200))
""")


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGINT])
def test_a_run_stopped_mid_way_leaves_a_readable_partial_file(freefloat_ssp: Path,
                                                              tmp_path: Path, shared_run,
                                                              sig):
    """SIGKILL: whole chunks remain (the Parquet chunk files, the CSV to its last whole line),
    flagged incomplete; SIGINT (Ctrl-C): the file is closed with the rows up to there,
    flagged interrupted. Either way the rows are those of the full run."""
    out = tmp_path / "out"
    p = subprocess.Popen([sys.executable, "-c", CHILD, str(freefloat_ssp), str(out)],
                         stderr=subprocess.PIPE, text=True)
    parts = out / "result.parquet.parts"
    deadline = time.monotonic() + 120
    while len(list(parts.glob("*.parquet"))) < 3:  # three chunks written: mid-run
        assert p.poll() is None and time.monotonic() < deadline, p.stderr.read()
        time.sleep(0.02)
    p.send_signal(sig)
    p.wait(60)
    r = load_result(out)
    assert r.status == ("incomplete" if sig == signal.SIGKILL else "interrupted")
    assert (out / "result.parquet").is_file() == (sig == signal.SIGINT)
    if sig == signal.SIGKILL:  # every chunk file says so too
        chunk = sorted((out / "result.parquet.parts").glob("part-*.parquet"))[-1]
        assert json.loads(pq.ParquetFile(chunk).schema_arrow.metadata[b"freefloat"]) == \
            {"status": "incomplete"}
    n = len(r)
    assert 600 <= n < 20001
    full = shared_run("Composite").data[:n]
    names = ["time", "plant.ee.r[1]", "plant.ee.r[2]", "plant.ee.r[3]"]
    got, want = r.data, repack_fields(full[names])
    differ = [k for k in range(n) if got[k].tobytes() != want[k].tobytes()]
    assert differ == [], (f"{len(differ)} of {n} rows differ, first {differ[:3]}: "
                          f"{got[differ[0]]} vs {want[differ[0]]}" if differ else "")
    assert _bits(got) == _bits(want)
    # The CSV is written after the Parquet chunk: killed between, it has a chunk less (and
    # perhaps a line cut short, which is not a row).
    lines = (out / "result.csv").read_bytes().split(b"\n")[1:-1]
    csv = np.array([[float(v) for v in line.split(b",")] for line in lines])
    assert n - 200 <= len(csv) <= n
    np.testing.assert_allclose(csv, r.data.view(np.float64).reshape(n, -1)[:len(csv)],
                               rtol=1e-11)


def test_an_fmu_error_mid_run_keeps_what_came_before_and_the_error(freefloat_ssp: Path,
                                                                   tmp_path: Path):
    sc = {"events": [{"time": 0.1, "model": "plant", "variable": "base_wrench[1]",
                      "action": "override", "value": 1e300}]}  # the plant cannot integrate
    with pytest.raises(FmuCallError, match="fmi2DoStep: component 'plant'"):
        simulate(freefloat_ssp, "Composite", stop=STOP, record=["plant.ee.r"], scenario=sc,
                 progress=False, recording=Recording(out=tmp_path, chunk_rows=16))
    r = load_result(tmp_path)
    assert r.status.startswith("error: fmi2DoStep: component 'plant'")
    assert len(r) == 101 and r.stop == 0.1  # points 0..100: the step from t = 0.1 s failed
    assert json.loads(pq.ParquetFile(tmp_path / "result.parquet").schema_arrow
                      .metadata[b"freefloat"])["status"] == r.status


def test_a_change_between_steps_needs_its_column_in_a_streamed_file(freefloat_ssp: Path,
                                                                    tmp_path: Path):
    """A streamed file's columns are fixed when it opens: a change on another column is
    refused before it acts, and the run goes on; one on a column the file has is made."""
    with Master(freefloat_ssp, "Composite", record=["plant.ee.r"]) as m:
        m.initialize(stop=0.05, recording=Recording(out=tmp_path), progress=False)
        m.step_until(0.02)
        with pytest.raises(ScenarioError, match="no column 'plant.base_wrench\\[1\\]'"):
            m.set("plant.base_wrench[1]", 10.0)
        assert m.get("plant.base_wrench[1]") == 0.0
        m.step_until(0.05)
    assert load_result(tmp_path).status == "complete"


def test_real_time_pacing_follows_the_wall_clock_and_changes_no_number(freefloat_ssp: Path):
    """Factor 10 over 2 s: 0.2 s of wall time in the loop (± 20 ms: one stretch of the pacer
    is 1 ms, a sleep overshoots by well under that), the numbers of the free run. At a 4 ms
    step the free run takes a fraction of the 0.2 s, so the pacing is what sets the time."""
    kw = dict(stop=2.0, step=0.004, record=[E_P, "plant.q"], progress=False)
    free = simulate(freefloat_ssp, "NoAdaptation", **kw)
    paced = simulate(freefloat_ssp, "NoAdaptation", real_time=10.0, **kw)
    assert free.wall_time < 0.1, f"the free run took {free.wall_time:.3f} s: too slow a machine"
    assert abs(paced.wall_time - 0.2) <= 0.02, paced.wall_time
    assert _bits(paced.data) == _bits(free.data)
    assert paced.pacing["factor"] == 10.0 and free.pacing is None
    assert paced.pacing["overrun_steps"] <= paced.steps


def test_cli_options_record_interval_format_and_real_time(freefloat_ssp: Path,
                                                          tmp_path: Path):
    out = tmp_path / "run"
    r = run_cli(["run", freefloat_ssp, "--variant", "Composite", "--stop", "0.2", "--record",
                 "plant.ee.r", "--record", "controller.e_p", "--record-interval", "0.01",
                 "--format", "parquet", "--real-time", "100", "--out", out, "--no-progress"])
    assert r.returncode == 0, r.stderr
    assert "position RMS error (eq. 28, every point, a running sum; recorded every 0.01 s)" \
        in r.stdout
    assert "real time x100: largest lag" in r.stdout
    assert not (out / "result.csv").exists()
    res = load_result(out)
    assert len(res) == 21 and res.meta["metadata"]["command"].startswith("freefloat run ")
    assert "--record-interval 0.01" in res.meta["metadata"]["command"]
    r = run_cli(["run", freefloat_ssp, "--stop", "0.002", "--format", "csv", "--out", out,
                 "--no-progress"])
    assert r.returncode == 0, r.stderr
    assert not (out / "result.parquet").exists() and (out / "result.csv").is_file()
    assert os.path.getsize(out / "result.json") > 0


def test_a_csv_only_result_reads_to_its_last_whole_line(freefloat_ssp: Path, tmp_path: Path):
    """Read back from the CSV (12 significant digits), sampled for a figure, and after a cut
    mid-line (what a killed process may leave) up to the line before it."""
    record = ["plant.ee.r"]
    mem = simulate(freefloat_ssp, "Composite", stop=STOP, record=record, progress=False).data
    r = simulate(freefloat_ssp, "Composite", stop=STOP, record=record, progress=False,
                 recording=Recording(out=tmp_path, formats=["csv"], chunk_rows=CHUNK))
    table = r.data.view(np.float64).reshape(301, -1)
    np.testing.assert_allclose(table, mem.view(np.float64).reshape(301, -1), rtol=1e-11,
                               atol=1e-300)
    sampled = r.table(["plant.ee.r[1]"], max_points=100)  # every 4th row of 301
    assert _bits(sampled) == _bits(repack_fields(r.data[["time", "plant.ee.r[1]"]][::4]))
    text = (tmp_path / "result.csv").read_bytes()
    (tmp_path / "result.csv").write_bytes(text[:text.rindex(b"\n", 0, -1) + 5])  # 4 bytes on
    assert len(load_result(tmp_path)) == 300


def test_a_flush_interrupted_mid_write_writes_each_chunk_once(tmp_path: Path, monkeypatch):
    """A Ctrl-C that arrived before the flush masked SIGINT raises KeyboardInterrupt in the
    middle of its writes (here: the CSV writer, after half its lines, on the second chunk,
    the Parquet and memory writers having written it); the flush of close() writes that chunk
    again, and every writer has each row once (it was the second chunk twice, now and then,
    in test_a_run_stopped_mid_way_leaves_a_readable_partial_file)."""
    import types

    from freefloat.cosim.recording.record import RunRecord
    from freefloat.cosim.recording.recorder import Recorder
    from freefloat.cosim.recording.sinks import CsvSink, MemorySink, ParquetSink

    names = ["a", "b"]
    memory = MemorySink()
    sinks = [memory, ParquetSink(tmp_path, "result", names), CsvSink(tmp_path, "result", names)]
    rec = Recorder(names, [0, 1], [], [], types.SimpleNamespace(free={}), 1, 0.0, 1e-3, sinks,
                   chunk_rows=4)
    calls = []
    real = np.savetxt

    def interrupted(file, rows, **kw):  # the CSV writer's savetxt
        calls.append(float(rows[0, 0]))
        if len(calls) == 2:  # half the chunk's lines, a line cut short, then the interrupt
            real(file, rows[:2], **kw)
            file.write("0.00")
            raise KeyboardInterrupt
        real(file, rows, **kw)

    monkeypatch.setattr(np, "savetxt", interrupted)
    with pytest.raises(KeyboardInterrupt):
        for k in range(10):
            rec.push(k, np.array([k, -k], dtype=float), np.empty(0))
    assert k == 8 and calls == [0, 4e-3]  # the second chunk's flush, from the push of row 8
    rec.close(RunRecord(variant="v", start=0.0, stop=8e-3, step=1e-3, steps=8,
                        status="interrupted"))
    assert calls == [0, 4e-3, 4e-3]
    want = np.column_stack([np.arange(8) * 1e-3, np.arange(8), -np.arange(8)])
    table = pq.read_table(tmp_path / "result.parquet")
    np.testing.assert_array_equal(np.column_stack([table[c].to_numpy() for c in
                                                   ["time", *names]]), want)
    np.testing.assert_allclose(np.loadtxt(tmp_path / "result.csv", delimiter=",", skiprows=1),
                               want, rtol=1e-11, atol=0)
    assert list(memory.chunks) == [0, 4]
    np.testing.assert_array_equal(memory.column("y", 0, 8), np.arange(8))
