"""FMUs in processes of their own (--isolate, DESIGN §16): the master's side.

An isolated FMU is loaded by a server process (isolation/server.py: fmpy's FMU2Slave, as in this
process) and driven through `RemoteSlave`, which offers the FMU2Slave methods the instances
use and the three calls of the stepping loop with the ctypes functions' signature, so that
`instances.Instances` drives it as it drives an FMU in this process. A segfault, an abort or
an exit of the FMU ends its server, not this process; a call that does not return within the
timeout has its server killed. Either becomes an IsolationError naming the component, the FMI
call and the time; the rows recorded so far stay.

The design follows OSP's proxy-fmu (one process per FMU behind the same FMI calls) and FMPy's
remoting (a server process per FMU, requests over a channel), written here for what a run of
this master needs: requests and replies are length-prefixed pickles over the server's stdin
and stdout. Calls that return no value (fmi2SetReal, fmi2DoStep) are sent without waiting;
they are written with the next call that waits and their replies come back with its reply
(one round trip a macro step for an FMU whose outputs are read), so that isolated FMUs step
while the others do and a failure is still reported as the call it was, at its time.

The C stepping loop calls FMU functions through pointers and cannot reach another process: a
run with an isolated FMU steps in the Python loop (stepping/loop.py), which makes the same calls.
"""

from __future__ import annotations

import ctypes
import math
import mmap
import os
import select
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Sequence

from fmpy.fmi1 import FMICallException

from freefloat.cosim.isolation.protocol import describe_exit, frame, take
from freefloat.errors import IsolationError, ParameterError

DEFAULT_TIMEOUT = 60.0   # s a call may take before its server is killed
START_TIMEOUT = 60.0     # s for a server to start (an interpreter importing numpy and fmpy)
_OK, _WARNING = 0, 1


@dataclass(frozen=True)
class Isolation:
    """Which components of a run are isolated, and how long one FMI call may take."""
    components: frozenset[str]
    timeout: float


def isolation(isolate: object, components: Sequence[str], replaced: Sequence[str],
              timeout: float | None) -> Isolation | None:
    """The run's isolation from Master's `isolate` and `timeout`.

    Parameters:
        isolate: None or False (none), True (the replaced components, or all when none is),
            "all", "replaced", a comma-separated string or a sequence of component names.
        components: the run's components.
        replaced: the components taken by users' FMUs.
        timeout: seconds one FMI call of an isolated FMU may take (default DEFAULT_TIMEOUT).
    """
    if timeout is not None and not (math.isfinite(timeout) and timeout > 0):
        raise ParameterError(f"--timeout {timeout}: not a positive number of seconds")
    if isolate is None or isolate is False:
        if timeout is not None:
            raise ParameterError("--timeout applies to isolated FMUs: give --isolate too")
        return None
    if isolate is True:
        names = list(replaced) or list(components)
    elif isolate == "all":
        names = list(components)
    elif isolate == "replaced":
        if not replaced:
            raise ParameterError("--isolate replaced: no component is replaced (--replace)")
        names = list(replaced)
    else:
        names = ([n.strip() for n in isolate.split(",") if n.strip()]
                 if isinstance(isolate, str) else list(isolate))
    unknown = [n for n in names if n not in components]
    if unknown or not names:
        raise ParameterError(f"--isolate {isolate}: no component '{unknown[0] if unknown else ''}'"
                             f" (components: {', '.join(components)}; or all, replaced)")
    return Isolation(frozenset(names), DEFAULT_TIMEOUT if timeout is None else float(timeout))


class RemoteSlave:
    """An FMU2Slave in a server process. `log(status, text)` receives the FMU's log messages;
    `error(call, status, t, variable)` makes the error of a call that returned `status`, as the
    instances make it for an FMU in this process; `names` are the Real variables by value
    reference (the variable of a failed one-variable fmi2SetReal, as the instances name it)."""

    def __init__(self, name: str, unzipdir: str | Path, guid: str, model_identifier: str,
                 timeout: float, log: Callable[[int, str], None],
                 error: Callable[[str, int, float, str | None], Exception],
                 names: dict[int, str]) -> None:
        self.name, self.timeout, self._log, self._error = name, timeout, log, error
        self._names = names
        self.t = 0.0                          # the current communication point
        self.component = None                 # FmuCalls' handle: unused, the server has it
        # Calls sent (or about to be) whose replies are unread: call, t, variable, timeout,
        # whether the caller waits for it (a posted one's failure is raised by _drain), and
        # its number among the requests (1, 2, ...).
        self._pending: list[tuple[str, float, str | None, float, bool, int]] = []
        self._issued = 0
        # The server counts there the requests it has begun, in memory shared with this
        # process: after a crash or a hang it says which call was running (the replies of
        # the calls before it may be lost with the server's unflushed buffer).
        with tempfile.TemporaryFile() as f:
            f.truncate(8)
            self._begun = mmap.mmap(f.fileno(), 8)
            counter = os.dup(f.fileno())
        self._outbox: list[tuple] = []        # posted requests not yet written
        self._buffer = bytearray()
        self._gone: IsolationError | None = None
        self._reads = False                   # a get since the last doStep
        env = dict(os.environ)
        root = str(Path(__file__).resolve().parents[2])
        env["PYTHONPATH"] = os.pathsep.join(p for p in (root, env.get("PYTHONPATH")) if p)
        try:
            self.proc = subprocess.Popen(
                [sys.executable, "-m", "freefloat.cosim.isolation.server", str(counter)],
                stdin=subprocess.PIPE, stdout=subprocess.PIPE, env=env, pass_fds=(counter,))
        finally:
            os.close(counter)
        self._out, self._in = self.proc.stdin.fileno(), self.proc.stdout.fileno()
        status, text = self._call("load", "loading its binary", START_TIMEOUT,
                                  str(unzipdir), guid, model_identifier, name)
        if status == "exception":
            self.close()
            raise RuntimeError(text)

    # ---- the channel -------------------------------------------------------------------

    def _send(self) -> None:
        """Writes the requests of the outbox in one write; the last one asks the server to
        flush its replies (all of them come back in one write too)."""
        batch, self._outbox = self._outbox, []
        if not batch:
            return
        # A request is (flush, op, *args).
        data = b"".join(frame((k == len(batch) - 1, *r)) for k, r in enumerate(batch))
        try:
            os.write(self._out, data)
        except (BrokenPipeError, OSError):
            pass  # the server is gone: the reply that never comes says how

    def _running(self, call: str, t: float, number: int) -> tuple[str, float]:
        """The call the server was in when it died or hung: the one its count of begun
        requests names (those before it had finished), else the awaited one."""
        begun = int.from_bytes(self._begun[:8], sys.byteorder)
        if begun > number:
            later = next((p for p in self._pending if p[5] == begun), None)
            if later is not None:
                return later[0], later[1]
        return call, t

    def _read(self, call: str, t: float, timeout: float, number: int = 0) -> tuple:
        """One reply, or IsolationError when the server dies or the call takes too long."""
        deadline = time.monotonic() + timeout
        while True:
            whole, reply = take(self._buffer)
            if whole:
                for status, text in reply[2]:
                    self._log(status, text)
                return reply
            left = deadline - time.monotonic()
            ready = select.select([self._in], [], [], max(left, 0.0))[0] if left > 0 else []
            if not ready:
                self._fail(*self._running(call, t, number), f"did not return within "
                           f"{timeout:g} s", "its process was killed; --timeout sets the limit")
            chunk = os.read(self._in, 1 << 16)
            if not chunk:
                try:
                    self.proc.wait(timeout=5.0)  # it closed its end: it is ending
                except subprocess.TimeoutExpired:
                    self.proc.kill()
                    self.proc.wait()
                self._fail(*self._running(call, t, number), "crashed",
                           f"{describe_exit(self.proc.returncode)}, in its own process")
            self._buffer += chunk

    def _fail(self, call: str, t: float, what: str, how: str) -> None:
        self.close(kill=True)
        self._gone = IsolationError(f"{call}: component '{self.name}' {what} at t={t:.6g} s "
                                    f"({how})", call=call, instance=self.name, time=t)
        raise self._gone

    def _drain(self) -> tuple:
        """Writes what is posted and reads the reply of every call sent, in order (the server
        answers each); then raises the first failure of a call that was not waited for, else
        returns the last reply."""
        self._send()
        failed, reply = None, None
        while self._pending:
            call, t, variable, timeout, waited, number = self._pending.pop(0)
            reply = self._read(call, t, timeout, number)
            if not waited and reply[0] not in (_OK, _WARNING) and failed is None:
                failed = self._error(call, reply[0], t, variable)
        if failed is not None:
            raise failed
        return reply

    def _call(self, op: str, call: str, timeout: float | None, *args) -> tuple:
        """A call whose reply is awaited: (status or 'exception', value). It is written with
        the calls posted before it (one round trip for all of them)."""
        if self._gone is not None:
            raise self._gone
        self._outbox.append((op, *args))
        self._issued += 1
        self._pending.append((call, self.t, None,
                              self.timeout if timeout is None else timeout, True, self._issued))
        reply = self._drain()
        return reply[0], reply[1]

    def _post(self, op: str, call: str, t: float, variable: str | None, *args) -> None:
        """A call whose reply is read later (with the next call that waits, or settle)."""
        if self._gone is not None:
            raise self._gone
        self._outbox.append((op, *args))
        self._issued += 1
        self._pending.append((call, t, variable, self.timeout, False, self._issued))

    def _method(self, call: str, op: str, *args):
        status, value = self._call(op, call, None, *args)
        if status == "exception":
            raise RuntimeError(value)
        if status not in (_OK, _WARNING):
            raise FMICallException(call, status)
        return value

    # ---- what instances.Instances calls ---------------------------------------------------

    def instantiate(self, callbacks=None) -> None:
        # Startup of some FMUs (an embedded interpreter: pythonfmu) takes seconds.
        status, value = self._call("instantiate", "fmi2Instantiate",
                                   max(self.timeout, START_TIMEOUT))
        if status != _OK:
            raise RuntimeError(value or "fmi2Instantiate returned NULL")

    def setupExperiment(self, startTime: float = 0.0, stopTime: float | None = None,
                        tolerance: float | None = None) -> None:
        self.t = startTime
        self._method("fmi2SetupExperiment", "call", "setupExperiment",
                     (tolerance, startTime, stopTime))

    def __getattr__(self, method: str):
        """enterInitializationMode, exitInitializationMode and the typed get and set calls,
        as FMU2Slave has them (values as lists)."""
        if method not in _FORWARDED:
            raise AttributeError(method)
        return lambda *args: self._method(_FORWARDED[method], "call", method, args)

    def terminate(self) -> None:
        if self._gone is None:
            self._method("fmi2Terminate", "call", "terminate", ())

    def freeInstance(self) -> None:
        """Frees the instance and ends the server (never raises)."""
        try:
            if self._gone is None:
                self._call("call", "fmi2FreeInstance", None, "freeInstance", ())
        except Exception:
            pass
        self.close()

    def close(self, kill: bool = False) -> None:
        """Ends the server process: stdin closed, then killed if it does not exit at once
        (at once with kill: a server that hangs reads nothing)."""
        if self.proc.poll() is None:
            try:
                if kill:
                    raise subprocess.TimeoutExpired("", 0)
                self.proc.stdin.close()
                self.proc.wait(timeout=2.0)
            except (OSError, subprocess.TimeoutExpired):
                self.proc.kill()
                self.proc.wait()
        for f in (self.proc.stdin, self.proc.stdout):
            try:
                f.close()
            except OSError:
                pass

    # ---- the stepping loop's calls (FmuCalls): the ctypes functions' signature ----------

    def get_real(self, _component, vr, n: int, ptr) -> int:
        self._reads = True
        status, data = self._call("getReal", "fmi2GetReal", None, bytes(vr))
        if status in (_OK, _WARNING):
            ctypes.memmove(ptr, data, 8 * n)
        return status

    def set_real(self, _component, vr, n: int, ptr) -> int:
        variable = self._names.get(vr[0]) if n == 1 else None
        self._post("setReal", "fmi2SetReal", self.t, variable, bytes(vr),
                   ctypes.string_at(ptr, 8 * n))
        return _OK

    def do_step(self, _component, t: float, h: float, _flag) -> int:
        self._post("doStep", "fmi2DoStep", t, None, t, h)
        self.t = t + h
        return _OK

    def settle(self) -> None:
        """After every doStep (the instances call it): waits for the calls sent so far, unless
        the FMU's outputs were read since the last doStep. Then the first get of the next
        point waits for them (one round trip a step instead of two), and a failed doStep is
        still reported as the call it was, at its time, before anything of the next point is
        recorded."""
        if self._gone is not None:
            raise self._gone
        if not self._reads:
            self._drain()
        self._reads = False


_FORWARDED = {"enterInitializationMode": "fmi2EnterInitializationMode",
              "exitInitializationMode": "fmi2ExitInitializationMode",
              "setReal": "fmi2SetReal", "setInteger": "fmi2SetInteger",
              "setBoolean": "fmi2SetBoolean", "setString": "fmi2SetString",
              "getReal": "fmi2GetReal", "getInteger": "fmi2GetInteger",
              "getBoolean": "fmi2GetBoolean"}
