"""The freefloat command line run in the test process: freefloat.cli.main(argv) with its
stdout and stderr captured, as `python -m freefloat ARGS` would print them, without starting
an interpreter and importing numpy, scipy, fmpy and matplotlib again for every call (about a
second of CPU each). tests/py/test_cli_smoke.py and test_cli_bad_input.py run the real process
(the console entry point, exit codes, one-line errors, the temporary directory)."""

from __future__ import annotations

import contextlib
import io
import logging
import os
import subprocess
from collections.abc import Sequence
from pathlib import Path

from freefloat.cli.main import main


def run_cli(argv: Sequence[str], cwd: str | Path | None = None) -> subprocess.CompletedProcess:
    """Returns what subprocess.run(..., capture_output=True, text=True) would: returncode
    (argparse's exit status 2 included), stdout, stderr."""
    out, err = io.StringIO(), io.StringIO()
    root = logging.getLogger()
    handlers, level = root.handlers[:], root.level
    root.handlers.clear()  # the command's logging.basicConfig then writes to err
    here = os.getcwd()
    try:
        if cwd is not None:
            os.chdir(cwd)
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                code = main([str(a) for a in argv])
            except SystemExit as e:  # argparse: --help, usage errors
                code = e.code if isinstance(e.code, int) else 1
    finally:
        os.chdir(here)
        for h in root.handlers:
            h.close()
        root.handlers[:] = handlers
        root.setLevel(level)
    return subprocess.CompletedProcess(["freefloat", *map(str, argv)], code, out.getvalue(),
                                       err.getvalue())
