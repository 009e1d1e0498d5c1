"""A command that runs FMUs in its own process (run, table4), watched by a parent process: an
FMU that crashes that process outside --isolate (a segfault, an abort) ends in one line with
the hint, not in exit code 139 and nothing, and the run's files are made whole
(freefloat.cosim.recording.salvage: the Parquet chunks merged, the record's status set).

The parent forks before anything heavy is imported (it has parsed the arguments only) and does
nothing but wait; the child runs the command as it would run alone, its output going where
the parent's goes. A Ctrl-C from the terminal reaches both (one process group): the child says
what it kept, the parent lets it. A SIGINT, SIGTERM or SIGHUP sent to the parent alone (kill,
a job runner) is passed on to the child (the parent waits for signals with sigtimedwait and
reads who sent each), and the child ends with its parent (a kill -9 of the parent leaves
nothing running). The child's temporary
files (the extracted archive, its FMUs) go into a directory the parent removes, however the
child ends. Where there is no fork (Windows) the command runs unwatched.
"""

from __future__ import annotations

import ctypes
import os
import shutil
import signal
import sys
import tempfile
import time
import traceback
from pathlib import Path
from typing import Callable

HINT = ("an FMU's code crashed the run's process; --isolate runs FMUs in processes of their "
        "own and names the FMU, its call and the time")
#: The signals of a crash (the process's own fault), which the hint is for.
CRASHES = {getattr(signal, n) for n in ("SIGSEGV", "SIGBUS", "SIGILL", "SIGFPE", "SIGABRT",
                                        "SIGSYS", "SIGTRAP") if hasattr(signal, n)}
PASSED_ON = {getattr(signal, n) for n in ("SIGINT", "SIGTERM", "SIGHUP") if hasattr(signal, n)}
PR_SET_PDEATHSIG = 1  # Linux prctl: a signal for this process when its parent ends


def _end_with(parent: int) -> None:
    """The child ends when its parent does: at once on Linux (prctl), else by polling."""
    try:
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
    except (OSError, AttributeError):
        import threading

        from freefloat.cosim.isolation.protocol import exit_with_parent
        threading.Thread(target=exit_with_parent, args=(parent,), daemon=True).start()
    if os.getppid() != parent:  # gone before prctl took hold
        os._exit(1)


def supervised(command: Callable[[], int], out: str | Path) -> int:
    """command() in a child process; its exit code, or 1 after reporting its death."""
    if not hasattr(os, "fork"):
        return command()
    sys.stdout.flush()
    sys.stderr.flush()
    began = time.time() - 0.02  # file times come from a coarser clock (a tick behind)
    parent = os.getpid()
    work = tempfile.mkdtemp(prefix="freefloat-run-")
    waits = hasattr(signal, "sigtimedwait")
    mask = signal.pthread_sigmask(signal.SIG_BLOCK, PASSED_ON | {signal.SIGCHLD}) \
        if waits else None
    pid = os.fork()
    if pid == 0:  # the child: the command, then out without the parent's clean-up
        code = 1
        try:
            if waits:
                signal.pthread_sigmask(signal.SIG_SETMASK, mask)
            _end_with(parent)
            tempfile.tempdir = os.environ["TMPDIR"] = work  # its FMU servers' too
            code = command()
        except SystemExit as e:
            code = e.code if isinstance(e.code, int) else 1
        except BaseException:
            traceback.print_exc()
        finally:
            sys.stdout.flush()
            sys.stderr.flush()
            os._exit(code)
    try:
        status = _wait(pid) if waits else _wait_ignoring_ctrl_c(pid)
    finally:
        if waits:
            signal.pthread_sigmask(signal.SIG_SETMASK, mask)
        shutil.rmtree(work, ignore_errors=True)
    if os.WIFEXITED(status):
        return os.WEXITSTATUS(status)
    return _died(os.WTERMSIG(status), Path(out), began)


def _wait(pid: int) -> int:
    """The child's wait status; a signal sent to this process alone (si_code <= 0: kill,
    sigqueue) passed on to it, one from the terminal (the kernel's) not: the child has it."""
    while True:
        done, status = os.waitpid(pid, os.WNOHANG)
        if done:
            return status
        info = signal.sigtimedwait(PASSED_ON | {signal.SIGCHLD}, 1.0)
        if info is not None and info.si_signo in PASSED_ON and info.si_code <= 0:
            os.kill(pid, info.si_signo)


def _wait_ignoring_ctrl_c(pid: int) -> int:
    """Where signals cannot be waited for: Ctrl-C left to the child, SIGTERM passed on."""
    previous = {s: signal.signal(s, lambda n, _: os.kill(pid, n)) for s in PASSED_ON}
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        return os.waitpid(pid, 0)[1]
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)


def _died(sig: int, out: Path, began: float) -> int:
    """The line of a child killed by a signal, after its files are made whole; the exit code
    (1 after a crash, the shell's 128 + n after a kill from outside)."""
    from freefloat.cosim.isolation.protocol import describe_exit

    how = describe_exit(-sig)
    kept = []
    for meta in sorted(out.glob("result*.json")) if out.is_dir() else []:
        if meta.stat().st_mtime < began:
            continue  # an earlier run's files
        try:
            from freefloat.cosim.recording.salvage import salvage
            rows, last = salvage(out, meta.stem, f"the run's process was {how}")
        except Exception:  # noqa: BLE001 (the files are what they are: the line still goes out)
            continue
        if rows:
            kept.append(f"the rows up to t = {last:g} s are in {out / meta.stem}.*")
    said = "; ".join(kept) or "no rows had been written"
    hint = f" ({HINT})" if sig in CRASHES else ""
    print(f"freefloat: error: the run's process was {how}{hint}; {said}", file=sys.stderr)
    return 1 if sig in CRASHES else 128 + sig
