"""FMUs in processes of their own (--isolate, DESIGN §16): a foreign FMU that segfaults, aborts
or hangs at t = 1 s (tests/c_fmus) is a one-line error naming component, call and time, the run
up to then is kept, and this process goes on running; isolated runs give the numbers and the
errors of runs in this process; in a sweep the crashing runs are error rows."""

from __future__ import annotations

import json
import math
from pathlib import Path

import psutil
import pyarrow.parquet as pq
import pytest
from clikit import run_cli
from sspkit import Comp, ssd_text, write_ssp

from freefloat.cosim.master import simulate
from freefloat.errors import FmuCallError, IsolationError
from freefloat.study.sweep import sweep

STEP = 0.01  # 100 points to the failure at 1 s: the misbehaving FMUs do nothing else


@pytest.fixture(scope="module")
def misbehaving(build_dir: Path):
    def find(mode: str) -> Path:
        path = build_dir / "fmus" / f"misbehaving_{mode}.fmu"
        assert path.is_file(), f"{path} missing: run `make build`"
        return path
    return find


def servers() -> list[psutil.Process]:
    """This process's FMU servers still running."""
    return [p for p in psutil.Process().children(recursive=True)
            if "freefloat.cosim.isolation.server" in " ".join(p.cmdline())]


@pytest.mark.parametrize("mode, what", [
    ("segfault", r"crashed at t=1 s \(killed by SIGSEGV, in its own process\)"),
    ("abort", r"crashed at t=1 s \(killed by SIGABRT, in its own process\)"),
    ("hang", r"did not return within 0\.5 s at t=1 s \(its process was killed"),
])
def test_a_crash_or_hang_is_an_error_with_the_run_so_far(freefloat_ssp, misbehaving,
                                                         example_fmu, mode, what):
    with pytest.raises(IsolationError, match=r"^fmi2DoStep: component 'controller' " + what) \
            as e:
        simulate(freefloat_ssp, "NoAdaptation", stop=1.2, step=STEP, isolate=True, timeout=0.5,
                 replace={"controller": misbehaving(mode)})
    assert "\n" not in str(e.value)
    assert (e.value.call, e.value.instance) == ("fmi2DoStep", "controller")
    assert e.value.time == pytest.approx(1.0, abs=1e-12)
    r = e.value.result  # points 0..100: everything before the step from t = 1 s
    assert r.steps == 100 and r.data["time"][-1] == pytest.approx(1.0, abs=1e-12)
    assert math.isfinite(r.data["plant.q[1]"][-1])
    assert not servers()
    # The process lives on: the next run (isolated too) works.
    again = simulate(freefloat_ssp, "NoAdaptation", stop=0.05, step=STEP, isolate=True,
                     replace={"controller": example_fmu})
    assert again.steps == 5 and not servers()


def test_a_crash_before_the_first_point_is_an_error_without_a_result(freefloat_ssp,
                                                                      misbehaving):
    with pytest.raises(IsolationError, match=r"^fmi2ExitInitializationMode: component "
                                             r"'controller' crashed at t=0 s \(killed by "
                                             "SIGSEGV") as e:
        simulate(freefloat_ssp, "NoAdaptation", stop=0.05, isolate=True,
                 replace={"controller": misbehaving("segfault_at_init")})
    assert e.value.result is None and not servers()


def test_isolated_runs_give_the_same_numbers(freefloat_ssp, example_fmu):
    """The same calls with the same values through the servers (and the Python loop) as in
    this process (the C loop): every recorded value bit for bit."""
    kw = dict(stop=0.1, replace={"controller": example_fmu},
              overrides=["controller.q_offset[3]=0.1"])
    here = simulate(freefloat_ssp, "NoAdaptation", **kw)
    replaced = simulate(freefloat_ssp, "NoAdaptation", isolate=True, **kw)
    every = simulate(freefloat_ssp, "NoAdaptation", isolate="all", **kw)
    assert here.data.tobytes() == replaced.data.tobytes() == every.data.tobytes()
    assert here.parameters == every.parameters


IO = [("u", "input", "m"), ("x", "output", "m"), ("y", "output", "m")]


@pytest.mark.parametrize("case", ["set", "step"])
def test_an_isolated_fmu_error_reads_as_in_this_process(tmp_path, probe_fmu, case):
    """fmi2SetReal and fmi2DoStep are sent without waiting for their replies: their errors
    still name the call, the variable and the time of the call that failed."""
    if case == "set":  # b refuses the input inf at t = 1 s (test_master_errors.py)
        comps = [Comp("a", "fmi_probe.fmu", IO, {"tau": 5.0, "k": 1.0, "u": 1e299}),
                 Comp("b", "fmi_probe.fmu", IO, {"k": 1e-300})]
        conns = [("a", "x", "b", "u", '<ssc:LinearTransformation factor="1e10"/>')]
    else:  # b's doStep from t = 0.5 s returns fmi2Discard
        comps = [Comp("a", "fmi_probe.fmu", IO), Comp("b", "fmi_probe.fmu", IO,
                                                      {"discard_after": 0.505})]
        conns = [("a", "x", "b", "u", "")]
    ssp = write_ssp(tmp_path / "t.ssp", ssd_text(comps, conns, stop=3.0),
                    {"fmi_probe.fmu": probe_fmu})
    messages = []
    for isolate in (None, "all"):
        with pytest.raises(FmuCallError) as e:
            simulate(ssp, step=0.01, isolate=isolate)
        assert not isinstance(e.value, IsolationError)
        messages.append((str(e.value), e.value.call, e.value.variable, e.value.time))
    assert messages[0] == messages[1]
    assert not servers()


def test_run_command_keeps_the_partial_result(freefloat_ssp, misbehaving, tmp_path):
    r = run_cli(["run", freefloat_ssp, "--variant", "NoAdaptation", "--stop", "1.2", "--step",
                 str(STEP), "--replace", f"controller={misbehaving('segfault')}", "--isolate",
                 "--format", "csv", "--out", tmp_path, "--no-progress"])
    assert r.returncode == 1
    last = r.stderr.strip().splitlines()[-1]
    assert last.startswith("freefloat: error: fmi2DoStep: component 'controller' crashed at "
                           "t=1 s"), r.stderr
    lines = (tmp_path / "result.csv").read_text().splitlines()
    assert len(lines) == 1 + 101  # the header, points 0..100
    assert float(lines[-1].split(",")[0]) == pytest.approx(1.0, abs=1e-12)


def test_timeout_without_isolate_is_refused(freefloat_ssp):
    r = run_cli(["run", freefloat_ssp, "--stop", "0.01", "--timeout", "3"])
    assert r.returncode == 1 and "--timeout applies to isolated FMUs" in r.stderr


def test_in_a_sweep_crashing_runs_are_error_rows_the_others_complete(freefloat_ssp,
                                                                     misbehaving, tmp_path):
    """A segfault under one variant, a hang under another, the third runs the archive's own
    controller: two error rows, one finished row. The study's own step (1 ms): the composite
    law's plant cannot integrate 10 ms steps."""
    study = tmp_path / "study.toml"
    study.write_text(f'''ssp = "{freefloat_ssp}"
variants = ["NoAdaptation", "SystemStructure", "Composite"]
stop = 1.002
step = 0.001
samples = 0
seed = 1
isolate = "replaced"
call_timeout = 1
[replace.NoAdaptation]
controller = {json.dumps(str(misbehaving("segfault")))}
[replace.SystemStructure]
controller = {json.dumps(str(misbehaving("hang")))}
[[case]]
"plant.target.mass" = 80.0
''')
    r = sweep(study, tmp_path / "out", workers=1, progress=False)
    rows = {row["variant"]: row for row in
            pq.read_table(tmp_path / "out" / "results.parquet").to_pylist()}
    assert r.rows == 3 and r.errors == 2
    crash = "fmi2DoStep: component 'controller' crashed at t=1 s (killed by SIGSEGV"
    hang = "fmi2DoStep: component 'controller' did not return within 1 s at t=1 s"
    assert rows["NoAdaptation"]["message"].startswith(crash), rows["NoAdaptation"]
    assert rows["SystemStructure"]["message"].startswith(hang), rows["SystemStructure"]
    ok = rows["Composite"]
    assert ok["status"] == "ok" and math.isfinite(ok["rms"]) and ok["steps"] == 1002, ok


def test_a_study_whose_runs_all_failed_still_gets_its_summary(freefloat_ssp, tmp_path):
    """A replaced FMU that crashes in every run leaves no RMS to draw: the summary's figures are
    empty (linear axes) instead of matplotlib's log-scale error ending the sweep."""
    import pyarrow as pa

    from freefloat.study.spec import load_study
    from freefloat.study.summary import write_summary

    path = tmp_path / "study.toml"
    path.write_text(f'ssp = "{freefloat_ssp}"\nvariants = ["NoAdaptation"]\nstop = 1.0\n'
                    'step = 0.001\nsamples = 2\nseed = 1\n')
    rows = pa.table({"case": [0, 1], "variant": ["NoAdaptation"] * 2, "status": ["error"] * 2,
                     "rms": [math.nan] * 2, "mass_estimate": [math.nan] * 2,
                     "plant.target.mass": [80.0, 90.0]})
    summary = write_summary(rows, load_study(path), tmp_path)
    assert summary.errors == 2
    assert all(f.is_file() for f in summary.files)
