"""A user's FMU that crashes its process, as a user meets it: outside --isolate one line with
the hint and the run's files made whole (freefloat.cli.supervise, cosim/recording/salvage.py);
with --isolate the error names the call the FMU was in (the server counts the calls it begins
in memory the master reads, cosim/isolation). The FMU is a pythonfmu controller with inputs,
so that its fmi2SetReal calls are sent in the batch of the fmi2DoStep that crashes."""

from __future__ import annotations

import ctypes
import subprocess
import sys
from pathlib import Path

import pytest
from fmpy import extract, read_model_description

from freefloat.cosim.isolation.client import RemoteSlave
from freefloat.cosim.master import load_result
from freefloat.errors import IsolationError

CRASH = '''
import ctypes

from pythonfmu import Fmi2Causality, Fmi2Slave, Real


class Crash(Fmi2Slave):
    """Reads the joints, commands nothing, reads through a null pointer in its step at
    t = crash_at."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.q, self.qdd, self.crash_at = [0.0] * 7, [0.0] * 7, 0.5
        for i in range(7):
            self.register_variable(Real(f"q[{i + 1}]", causality=Fmi2Causality.input,
                                        getter=lambda i=i: self.q[i],
                                        setter=lambda v, i=i: self.q.__setitem__(i, v)))
            self.register_variable(Real(f"qdd_cmd[{i + 1}]", causality=Fmi2Causality.output,
                                        getter=lambda i=i: self.qdd[i]))
        self.register_variable(Real("crash_at", causality=Fmi2Causality.parameter,
                                    variability="tunable"))

    def do_step(self, t, dt):
        if t >= self.crash_at - 1e-9:
            ctypes.string_at(0)
        return True
'''


@pytest.fixture(scope="module")
def crash_fmu(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("crash")
    (folder / "Crash.py").write_text(CRASH)
    subprocess.run([sys.executable, "-m", "pythonfmu", "build", "-f", str(folder / "Crash.py"),
                    "-d", str(folder)], check=True, capture_output=True)
    return folder / "Crash.fmu"


def _freefloat(*args, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "freefloat", *map(str, args)], cwd=cwd,
                          capture_output=True, text=True, timeout=600)


def test_a_crash_outside_isolate_is_one_line_and_leaves_the_rows_readable(
        crash_fmu: Path, freefloat_ssp: Path, tmp_path: Path):
    out = tmp_path / "out"
    p = _freefloat("run", freefloat_ssp, "--variant", "none", "--replace",
                   f"controller={crash_fmu}", "--set", "controller.crash_at=9", "--stop", "10",
                   "--format", "both", "--out", out, "--no-progress", cwd=tmp_path)
    assert p.returncode == 1
    last = p.stderr.strip().splitlines()[-1]
    assert last.startswith("freefloat: error: the run's process was killed by SIGSEGV (an "
                           "FMU's code crashed the run's process; --isolate runs FMUs in "
                           "processes of their own and names the FMU, its call and the "
                           "time); the rows up to t = "), p.stderr
    assert all(ln.startswith("notice: ") for ln in p.stderr.strip().splitlines()[:-1])
    r = load_result(out)
    # the rows of the chunks written before the crash (whole chunks, before t = 9 s)
    assert 0 < r.stop < 9 and len(r) == r.steps + 1
    assert f"the rows up to t = {r.stop:g} s are in {out / 'result'}.*" in last
    assert r.status == "error: the run's process was killed by SIGSEGV"
    assert sorted(f.name for f in out.iterdir()) == ["result.csv", "result.json",
                                                     "result.parquet"]
    assert len((out / "result.csv").read_text().splitlines()) >= len(r) + 1


def test_a_crash_before_any_row_leaves_a_result_of_none(crash_fmu, freefloat_ssp, tmp_path):
    out = tmp_path / "out"
    p = _freefloat("run", freefloat_ssp, "--variant", "none", "--replace",
                   f"controller={crash_fmu}", "--stop", "1", "--format", "both", "--out", out,
                   "--no-progress", cwd=tmp_path)
    assert p.returncode == 1
    assert p.stderr.strip().splitlines()[-1].endswith("; no rows had been written")
    assert sorted(f.name for f in out.iterdir()) == ["result.json", "result.parquet"]
    assert len(load_result(out)) == 0  # no header-only CSV, no chunk folder left


def test_isolate_names_the_step_that_crashed_not_the_set_before_it(crash_fmu: Path):
    """fmi2SetReal and fmi2DoStep go to the server in one batch, their replies in one write
    after the last: the replies of the sets die with the server's buffer."""
    unzipdir = extract(str(crash_fmu))
    md = read_model_description(unzipdir)
    q1 = next(v.valueReference for v in md.modelVariables if v.name == "q[1]")
    s = RemoteSlave("controller", unzipdir, md.guid, md.coSimulation.modelIdentifier, 30.0,
                    lambda status, text: None, lambda call, status, t, v: RuntimeError(call),
                    {q1: "q[1]"})
    s.instantiate()
    s.setupExperiment(0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    vr, value = (ctypes.c_uint * 1)(q1), (ctypes.c_double * 1)(0.1)
    with pytest.raises(IsolationError) as e:
        for k in range(1000):
            s.set_real(None, vr, 1, value)
            s.do_step(None, k * 1e-3, 1e-3, 1)
            s.settle()
    assert e.value.call == "fmi2DoStep" and e.value.time == pytest.approx(0.5)
    assert str(e.value).startswith("fmi2DoStep: component 'controller' crashed at t=0.5 s "
                                   "(killed by SIGSEGV, in its own process)")


def test_a_kill_from_outside_reaches_the_run_and_is_said_without_the_hint(
        freefloat_ssp: Path, tmp_path: Path):
    import signal
    import time

    import psutil
    out = tmp_path / "out"
    p = subprocess.Popen([sys.executable, "-m", "freefloat", "run", freefloat_ssp, "--stop",
                          "20", "--out", out, "--no-progress"], cwd=tmp_path,
                         stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while not (out / "result.json").is_file():  # the run has begun
        assert p.poll() is None and time.monotonic() < deadline, p.stderr.read()
        time.sleep(0.01)
    child = psutil.Process(p.pid).children()
    p.send_signal(signal.SIGTERM)
    assert p.wait(60) == 128 + signal.SIGTERM
    assert p.stderr.read().strip().startswith("freefloat: error: the run's process was killed "
                                              "by SIGTERM; ")
    assert len(child) == 1 and not child[0].is_running() or child[0].status() == "zombie"
    assert load_result(out).status == "error: the run's process was killed by SIGTERM"
    assert not (out / "result.parquet.parts").exists()


def test_a_sigint_sent_to_the_command_interrupts_its_run(freefloat_ssp: Path, tmp_path: Path):
    """kill -INT of the command (a job runner's stop): the run in the child process gets it,
    says what it kept and ends as after a Ctrl-C."""
    import signal
    import time
    out = tmp_path / "out"
    p = subprocess.Popen([sys.executable, "-m", "freefloat", "run", freefloat_ssp, "--stop",
                          "60", "--out", out, "--no-progress"], cwd=tmp_path,
                         stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while not list((out / "result.parquet.parts").glob("part-*.parquet")):  # rows written
        assert p.poll() is None and time.monotonic() < deadline, p.stderr.read()
        time.sleep(0.01)
    p.send_signal(signal.SIGINT)
    assert p.wait(60) == 130
    assert "freefloat: interrupted" in p.stderr.read()
    assert load_result(out).status == "interrupted"
