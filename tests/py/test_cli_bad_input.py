"""A table of bad inputs to the `freefloat` command line: each must end with one line on
stderr that names what was wrong, a non-zero exit, no traceback, and no file written outside
the output and temporary directories."""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

import pytest
from clikit import run_cli
from sspkit import Comp, ssd_text, write_ssp

IO = [("u", "input", "m"), ("x", "output", "m"), ("y", "output", "m")]


@pytest.fixture(scope="module")
def inputs(tmp_path_factory, probe_fmu, dist_fmu) -> dict[str, Path]:
    d = tmp_path_factory.mktemp("inputs")
    ok = write_ssp(d / "ok.ssp", ssd_text([Comp("a", "fmi_probe.fmu", IO)], [], stop=0.02),
                   {"fmi_probe.fmu": probe_fmu})
    twice = write_ssp(d / "twice.ssp", ssd_text([Comp("a", "fmi_probe.fmu", IO),
                                                 Comp("a", "fmi_probe.fmu", IO)], []),
                      {"fmi_probe.fmu": probe_fmu})
    # A zip bomb in small: 64 MiB of zeros deflate to ~64 KiB (ratio ~1000:1).
    bomb = d / "bomb.ssp"
    with zipfile.ZipFile(bomb, "w", zipfile.ZIP_DEFLATED) as zf:
        zf.writestr("SystemStructure.ssd", ssd_text([Comp("a", "fmi_probe.fmu", IO)], []))
        zf.writestr("resources/zeros.bin", bytes(64 << 20))
    (d / "a_file").write_text("not a directory")
    (d / "not_a_zip.ssp").write_text("hello")
    return {"ok": ok, "twice": twice, "bomb": bomb, "file": d / "a_file",
            "not_zip": d / "not_a_zip.ssp", "freefloat": dist_fmu("plant").parent / "freefloat.ssp",
            "probe": probe_fmu}


# (case id, arguments with {placeholders}, fragments the one line must contain)
CASES = [
    ("tiny step", ["run", "{ok}", "--step", "1e-300"], ["step 1e-300 s", "their record needs"]),
    ("224 GiB run", ["run", "{ok}", "--stop", "10", "--step", "1e-9"],
     ["1e+10 communication points", "GiB"]),
    ("denormal step", ["run", "{ok}", "--step", "5e-324"], ["inf communication points"]),
    ("zero step", ["run", "{ok}", "--step", "0"], ["--step", "'0' is not a positive number"]),
    ("step not a number", ["run", "{ok}", "--step", "fast"], ["'fast' is not a number"]),
    ("stop not whole steps", ["run", "{ok}", "--stop", "0.015", "--step", "0.01"],
     ["is not start time"]),
    ("out is a file", ["run", "{ok}", "--out", "{file}"], ["is a file, not a directory"]),
    ("out under a file", ["run", "{ok}", "--out", "{file}/sub"], ["is a file, not a directory"]),
    ("out unwritable", ["run", "{ok}", "--out", "/proc/freefloat"], ["--out /proc/freefloat",
                                                                    "cannot write there"]),
    ("set twice", ["run", "{ok}", "--set", "a.k=1", "--set", "a.k=2"],
     ["a.k is already set by --set a.k=1"]),
    ("set syntax", ["run", "{ok}", "--set", "a.k"], ["expected component.variable=value"]),
    ("set unknown", ["run", "{ok}", "--set", "b.k=1"], ["no component 'b'"]),
    ("set not settable", ["run", "{ok}", "--set", "a.y=1"], ["'a.y'", "cannot be set"]),
    ("bad enumeration value", ["run", "{freefloat}", "--stop", "0.002", "--set",
                               "plant.actuation=7"],
     ["--set plant.actuation=7: '7' is not an item of 'plant.actuation'",
      "(Actuation: acceleration = 1, torque = 2, servo = 3)"]),
    ("enumeration item's case", ["run", "{freefloat}", "--stop", "0.002", "--set",
                                 "plant.actuation=Torque"],
     ["'Torque' is not an item of 'plant.actuation' (did you mean 'torque'? Actuation: "]),
    ("twins set both", ["run", "{freefloat}", "--stop", "0.002", "--set",
                        "plant.actuation_code=2", "--set", "plant.actuation=torque"],
     ["--set plant.actuation=torque: plant.actuation_code is set too", "give one of them"]),
    ("option typo", ["run", "{ok}", "--varient", "Lag"],
     ["unrecognized arguments: --varient (did you mean --variant?)"]),
    ("top-level option typo", ["--verison"],
     ["unrecognized arguments: --verison (did you mean --version?)"]),
    ("an FMU as the archive", ["run", "{probe}"],
     ["fmi_probe.fmu: this is an FMU, not an SSP archive", "--replace COMPONENT="]),
    ("view of no directory", ["view", "{ok}.gone"], ["ok.ssp.gone: no such directory"]),
    ("record nothing", ["run", "{ok}", "--record", "nothing"], ["match no output"]),
    ("unknown variant", ["run", "{ok}", "--variant", "Gone"], ["no variant 'Gone.ssd'"]),
    ("missing archive", ["run", "{ok}.gone"], ["no such SSP file"]),
    ("not a zip", ["run", "{not_zip}"], ["not a readable zip archive"]),
    ("zip bomb", ["run", "{bomb}"], ["zeros.bin", "ratio", "nothing was extracted"]),
    ("duplicate component", ["run", "{twice}"], ["component name 'a' is used twice"]),
    ("unknown option", ["run", "{ok}", "--frobnicate"], ["unrecognized arguments"]),
    ("table4 bad ssp", ["table4", "--ssp", "{not_zip}"], ["not a readable zip archive"]),
    ("replace syntax", ["run", "{ok}", "--replace", "a"], ["'a' is not COMPONENT=FILE.fmu"]),
    ("replace missing fmu", ["run", "{ok}", "--replace", "a={ok}.fmu"],
     ["--replace a=", "no such file"]),
    ("replace unknown component", ["run", "{ok}", "--replace", "b={probe}"],
     ["has no component 'b'", "components: a"]),
    ("replace not a zip", ["run", "{ok}", "--replace", "a={not_zip}"],
     ["not a readable FMU (zip) file"]),
    ("replace twice", ["run", "{ok}", "--replace", "a={probe}", "--replace", "a={probe}"],
     ["a is already replaced by"]),
    ("isolate unknown", ["run", "{ok}", "--isolate", "b"], ["--isolate b: no component 'b'"]),
    ("timeout alone", ["run", "{ok}", "--timeout", "5"], ["--timeout applies to isolated"]),
    ("check without fmu", ["check", "{ok}"], ["give the FMUs to check with --replace"]),
]


def _tree(root: Path) -> set[str]:
    return {str(p.relative_to(root)) for p in root.rglob("*")}


def _check(p, tmp_path: Path, inputs, before: set[str], fragments) -> None:
    # table4 announces each law it starts ("law none: NoAdaptation.ssd"): progress, not error
    lines = [ln for ln in p.stderr.splitlines() if not ln.startswith("law ")]
    assert p.returncode != 0, p.stdout + p.stderr
    assert len(lines) == 1, p.stderr
    assert "Traceback" not in p.stderr
    for f in fragments:
        assert f in lines[0], lines[0]
    assert _tree(tmp_path / "cwd") == set(), "files written in the working directory"
    assert _tree(inputs["ok"].parent) == before, "files written beside the inputs"
    assert not any(p.name != "out" and p.name not in ("cwd", "tmp") for p in tmp_path.iterdir())


def _argv(tmp_path: Path, inputs, args) -> list[str]:
    for d in ("cwd", "tmp"):
        (tmp_path / d).mkdir()
    argv = [a.format(**{k: str(v) for k, v in inputs.items()}) for a in args]
    if "--out" not in argv and argv[0] in ("run", "table4"):
        argv += ["--out", str(tmp_path / "out")]
    # check and view show no progress
    return argv + (["--no-progress"] if argv[0] not in ("check", "view") else [])


@pytest.mark.parametrize("args, fragments", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_input_is_one_line_and_writes_nothing_outside(tmp_path, inputs, args, fragments,
                                                          monkeypatch):
    """In the test process (freefloat.cli.main, as the console script runs it), with the
    temporary directory in tmp_path: an exception escaping main fails the test outright."""
    argv = _argv(tmp_path, inputs, args)
    before = _tree(inputs["ok"].parent)
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path / "tmp"))
    _check(run_cli(argv, cwd=tmp_path / "cwd"), tmp_path, inputs, before, fragments)


@pytest.mark.parametrize("case", ["zip bomb", "set unknown", "unknown option",
                                  "check without fmu", "option typo", "an FMU as the archive"])
def test_bad_input_through_the_real_process(tmp_path, inputs, case):
    """The same in `python -m freefloat` with TMPDIR set: exit status and stderr as a shell
    sees them (a few cases: the table above runs in the test process)."""
    args, fragments = next(c[1:] for c in CASES if c[0] == case)
    argv = _argv(tmp_path, inputs, args)
    before = _tree(inputs["ok"].parent)
    env = dict(os.environ, TMPDIR=str(tmp_path / "tmp"))
    p = subprocess.run([sys.executable, "-m", "freefloat", *argv], cwd=tmp_path / "cwd",
                       env=env, capture_output=True, text=True, timeout=300)
    _check(p, tmp_path, inputs, before, fragments)
