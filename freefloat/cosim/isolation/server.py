"""The server process of one isolated FMU (isolation/client.py is the master's side):
``python -m freefloat.cosim.isolation.server``, requests on stdin, replies on stdout, each a
length-prefixed pickle.

A request is (flush, op, *args); the reply is (status, value, log) with the FMI status (or
"exception" and its text), the call's value, and the FMU's log messages since the last reply.
Replies are written out when a request says flush (the master waits for that one), so that the
calls the master does not wait for cost no write of their own. The requests begun are counted
in 8 bytes of memory shared with the master (the file descriptor given as the argument): when
the FMU crashes or hangs, the master reads there which call it was in.
The FMU is fmpy's FMU2Slave, as in the master's own process; the stepping calls use fmpy's
ctypes functions with arrays kept per value-reference set, as the master's loop does.
"""

from __future__ import annotations

import ctypes
import mmap
import os
import sys
import threading
from array import array

from freefloat.cosim.isolation.protocol import exit_with_parent, frame, receive


class Server:
    def __init__(self) -> None:
        self.slave = None
        self.log: list[tuple[int, str]] = []
        self.arrays: dict[bytes, tuple] = {}   # vr bytes -> (vr array, value array, n)

    def _logger(self, env, instance, status, category, message) -> None:
        text = message.decode("utf-8", "replace").replace("%%", "%") if message else ""
        self.log.append((int(status), text))

    def load(self, unzipdir: str, guid: str, model_identifier: str, name: str):
        from fmpy.fmi2 import FMU2Slave
        self.slave = FMU2Slave(guid=guid, unzipDirectory=unzipdir,
                               modelIdentifier=model_identifier, instanceName=name)
        return 0, None

    def instantiate(self):
        from fmpy import calloc, free
        from fmpy.fmi2 import (
            fmi2CallbackAllocateMemoryTYPE,
            fmi2CallbackFreeMemoryTYPE,
            fmi2CallbackFunctions,
            fmi2CallbackLoggerTYPE,
        )
        cb = fmi2CallbackFunctions()
        cb.logger = fmi2CallbackLoggerTYPE(self._logger)
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        self.callbacks = cb  # kept alive as long as the instance
        try:
            self.slave.instantiate(callbacks=cb)
        except Exception:
            last = self.log[-1][1] if self.log else ""
            return 3, f"fmi2Instantiate returned NULL{': ' + last if last else ''}"
        f = self.slave._functions  # fmpy 0.3.32 (pinned): name -> ctypes function
        self.fns = f["fmi2GetReal"], f["fmi2SetReal"], f["fmi2DoStep"]
        return 0, None

    def _arrays(self, vr: bytes) -> tuple:
        if vr not in self.arrays:
            n = len(vr) // 4
            self.arrays[vr] = ((ctypes.c_uint * n).from_buffer_copy(vr),
                               (ctypes.c_double * n)(), n)
        return self.arrays[vr]

    def getReal(self, vr: bytes):
        vrs, values, n = self._arrays(vr)
        status = self.fns[0](self.slave.component, vrs, n, values)
        return status, bytes(values)

    def setReal(self, vr: bytes, data: bytes):
        vrs, values, n = self._arrays(vr)
        ctypes.memmove(values, data, 8 * n)
        return self.fns[1](self.slave.component, vrs, n, values), None

    def doStep(self, t: float, h: float):
        return self.fns[2](self.slave.component, t, h, 1), None

    def call(self, method: str, args: tuple):
        from fmpy.fmi1 import FMICallException
        if method == "setupExperiment":
            tolerance, start, stop = args
            args, kwargs = (), {"tolerance": tolerance, "startTime": start, "stopTime": stop}
        else:
            kwargs = {}
        try:
            value = getattr(self.slave, method)(*args, **kwargs)
        except FMICallException as e:
            return e.status, None
        return 0, list(value) if isinstance(value, (list, tuple, array)) else value


def _read(stream) -> tuple | None:
    """The next request, None once the master closed its end (or died)."""
    try:
        return receive(stream)
    except EOFError:
        return None


def main() -> int:
    threading.Thread(target=exit_with_parent, args=(os.getppid(),), daemon=True).start()
    requests = os.fdopen(os.dup(0), "rb")
    replies = os.fdopen(os.dup(1), "wb")
    os.dup2(2, 1)  # what an FMU prints goes to stderr, never into the replies
    server = Server()
    begun = None
    if len(sys.argv) > 1:  # the master's counter (client.RemoteSlave)
        shared = mmap.mmap(int(sys.argv[1]), 8)
        begun = ctypes.c_uint64.from_buffer(shared)
    while (request := _read(requests)) is not None:
        flush, op, *args = request
        if begun is not None:
            begun.value += 1  # before the call: a crash in it leaves it counted
        try:
            status, value = getattr(server, op)(*args)
        except Exception as e:  # not an FMI status: a binary that does not load, a bad call
            status, value = "exception", f"{type(e).__name__}: {e}"
        replies.write(frame((status, value, server.log)))
        server.log = []
        if flush:
            replies.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main())
