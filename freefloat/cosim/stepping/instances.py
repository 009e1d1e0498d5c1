"""The FMU instances of one run: fmpy FMU2Slave objects, their log, and failing calls turned
into FmuCallError naming the FMI function, the instance, the variable and the time. An
isolated component (--isolate) is an isolate.RemoteSlave behind the same calls."""

from __future__ import annotations

import logging
from collections import deque
from dataclasses import dataclass
from typing import Callable

from fmpy import calloc, free
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    fmi2True,
    fmi2Warning,
)

from freefloat.cosim.isolation.client import RemoteSlave
from freefloat.cosim.loading.binding import BoundSystem
from freefloat.cosim.stepping.fmi3 import Slave3, fmi3_call
from freefloat.cosim.stepping.fmi3 import do_step as fmi3_do_step
from freefloat.errors import FmuCallError, IsolationError, SspError

log = logging.getLogger("freefloat.fmu")
_STATUS = ["OK", "Warning", "Discard", "Error", "Fatal", "Pending"]


class FmuLog:
    """The FMUs' log callback: messages per instance (the last few and the first error), to
    Python's logging, and the errors of failing calls with the FMU's own message."""

    def __init__(self, names) -> None:
        self.messages: dict[str, deque[str]] = {c: deque(maxlen=8) for c in names}
        # The first error each instance logged: after fmi2Error an FMU refuses what follows
        # ("illegal call sequence"), so the first one is the cause a user must see.
        self.first_error: dict[str, str] = {}
        self.callbacks = self._make_callbacks()

    def _make_callbacks(self) -> fmi2CallbackFunctions:
        cb = fmi2CallbackFunctions()
        cb.logger = fmi2CallbackLoggerTYPE(self._log)
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        # Not fmpy's addLoggerProxy: it keeps the logger it wraps in one process-wide slot,
        # so fmpy's own callbacks would call this instance's logger after it is freed.
        # The message arrives as a printf format: FreeFloat FMUs pass text with '%' doubled.
        return cb

    def _log(self, env, instance: bytes, status: int, category: bytes, message: bytes) -> None:
        name = instance.decode("utf-8", "replace") if instance else "?"
        text = message.decode("utf-8", "replace").replace("%%", "%") if message else ""
        self.record(name, status, text)

    def record(self, name: str, status: int, text: str) -> None:
        """One message of instance `name` (also those an isolated FMU's server passes on)."""
        if name in self.messages:
            self.messages[name].append(text)
            if status >= 3:
                self.first_error.setdefault(name, text)
        level = logging.INFO if status == 0 else logging.WARNING if status == 1 else logging.ERROR
        log.log(level, "[%s] %s: %s", _STATUS[status] if 0 <= status < 6 else status, name, text)

    def last(self, comp: str) -> str:
        return f": {self.messages[comp][-1]}" if self.messages[comp] else ""

    def error(self, e: FMICallException, call: str, comp: str, t: float,
              variable: str | None = None) -> FmuCallError:
        last = self.first_error.get(comp) or (self.messages[comp][-1] if self.messages[comp]
                                              else "")
        what = f" ({variable})" if variable else ""
        msg = (f"{call}{what}: component '{comp}' returned {_STATUS[e.status]} at t={t:.6g} s"
               + (f": {last}" if last else ""))
        return FmuCallError(msg, call=call, instance=comp, time=t, variable=variable,
                            status=e.status)


class Instances:
    """All FMU instances of a system, in the system's component order."""

    def __init__(self, system: BoundSystem) -> None:
        self.system = system
        self.slaves: dict[str, FMU2Slave] = {}
        self.calls: dict[str, FmuCalls] = {}  # the stepping loop's calls, per instance
        self.log = FmuLog(system.components)
        self.messages, self.first_error = self.log.messages, self.log.first_error
        self._initialized: set[str] = set()
        self.t0 = system.spec.start_time  # the run's start time, for messages
        iso = system.isolation
        self.isolated = iso.components if iso is not None else frozenset()
        self.remote: dict[str, RemoteSlave] = {}  # the isolated ones among the slaves

    def _error(self, e: FMICallException, call: str, comp: str, t: float,
               variable: str | None = None) -> FmuCallError:
        """The error of a failed call, named by the FMI 3.0 function for an FMI 3.0 FMU."""
        if self.system.components[comp].elements is not None:
            call = fmi3_call(call)
        return self.log.error(e, call, comp, t, variable)

    def _slave(self, name: str, c) -> FMU2Slave | RemoteSlave | Slave3:
        args = dict(guid=c.md.guid, unzipDirectory=str(c.unzipdir),
                    modelIdentifier=c.md.coSimulation.modelIdentifier, instanceName=name)
        if c.elements is not None:  # FMI 3.0 (fmi3.py)
            if name in self.isolated:
                raise SspError("an FMI 3.0 FMU, which --isolate does not run (run it in "
                               "the master's process)")
            return Slave3(c.elements, lambda status, text: self.log.record(name, status, text),
                          **args)
        if name not in self.isolated:
            return FMU2Slave(**args)
        slave = RemoteSlave(name, c.unzipdir, c.md.guid, args["modelIdentifier"],
                            self.system.isolation.timeout,
                            lambda status, text: self.log.record(name, status, text),
                            lambda call, status, t, var: self.status_error(call, name, status,
                                                                           t, var),
                            {v.valueReference: v.name for v in reversed(c.md.modelVariables)
                             if v.type == "Real"})
        self.remote[name] = slave
        return slave

    def instantiate(self, t0: float, t1: float) -> None:
        self.t0 = t0
        for name, c in self.system.components.items():
            try:
                slave = self._slave(name, c)
            except IsolationError:
                raise
            except Exception as e:  # fmpy: missing or unloadable binary for this platform
                raise SspError(f"{c.fmu_file}: component '{name}': {e}") from None
            try:
                slave.instantiate(callbacks=self.log.callbacks)
            except IsolationError:
                raise
            except Exception:
                if name in self.remote:  # its server: nothing more to do there
                    self.remote.pop(name).close()
                call = fmi3_call("fmi2Instantiate") if c.elements else "fmi2Instantiate"
                raise FmuCallError(f"{call}: component '{name}' failed to instantiate"
                                   + self.log.last(name), call=call, instance=name,
                                   time=t0) from None
            self.slaves[name] = slave
            self.calls[name] = FmuCalls.of(slave)
            self._call(name, "fmi2SetupExperiment", t0, slave.setupExperiment,
                       startTime=t0, stopTime=t1)

    def _call(self, comp: str, call: str, t: float, fn, *args, variable: str | None = None,
              **kwargs):
        try:
            return fn(*args, **kwargs)
        except FMICallException as e:
            raise self._error(e, call, comp, t, variable) from None

    def apply_start_values(self) -> None:
        """Bound parameter values and --set overrides, one call per FMU and type. On failure
        the variable is the one the FMU's error names (after fmi2Error it accepts no other
        call, so setting them one by one would report "illegal call sequence", not the
        cause)."""
        for name, c in self.system.components.items():
            by_type: dict[str, list] = {}
            for var, value, origin in c.start:
                by_type.setdefault(var.type, []).append((var, value, origin))
            for typ, items in by_type.items():
                setter = self._setter(self.slaves[name], typ)
                try:
                    setter([v.valueReference for v, _, _ in items], [x for _, x, _ in items])
                except FMICallException as e:
                    cause = self.first_error.get(name, "")
                    named = [it for it in items if len(items) == 1 or f"'{it[0].name}'" in cause]
                    what = (f"{named[0][0].name} = {named[0][1]} from {named[0][2]}" if named
                            else None)
                    raise self._error(e, f"fmi2Set{typ}", name, self.t0, what) from None

    @staticmethod
    def _setter(slave: FMU2Slave, typ: str):
        return {"Real": slave.setReal, "Integer": slave.setInteger,
                "Enumeration": slave.setInteger, "Boolean": slave.setBoolean,
                "String": slave.setString}[typ]

    def set_value(self, comp: str, var, value: object, t: float) -> None:
        """One variable of any type, e.g. a free input or a tunable parameter between steps."""
        setter = self._setter(self.slaves[comp], var.type)
        self._call(comp, f"fmi2Set{var.type}", t, setter, [var.valueReference], [value],
                   variable=var.name)

    def get_value(self, comp: str, var, t: float) -> float | int | bool:
        s = self.slaves[comp]
        getter = {"Real": s.getReal, "Integer": s.getInteger, "Enumeration": s.getInteger,
                  "Boolean": s.getBoolean}[var.type]
        value = self._call(comp, f"fmi2Get{var.type}", t, getter, [var.valueReference],
                           variable=var.name)[0]
        return bool(value) if var.type == "Boolean" else value

    def enter_initialization(self) -> None:
        for name, s in self.slaves.items():
            self._call(name, "fmi2EnterInitializationMode", self.t0, s.enterInitializationMode)

    def exit_initialization(self) -> None:
        for name, s in self.slaves.items():
            self._call(name, "fmi2ExitInitializationMode", self.t0, s.exitInitializationMode)
            self._initialized.add(name)

    def parameter_values(self) -> dict[str, float]:
        """Every Real, Integer and Boolean parameter of every FMU, after initialization."""
        out = {}
        for name, c in self.system.components.items():
            s = self.slaves[name]
            for typ, getter in (("Real", s.getReal), ("Integer", s.getInteger),
                                ("Enumeration", s.getInteger), ("Boolean", s.getBoolean)):
                vs = [v for v in c.md.modelVariables
                      if v.causality == "parameter" and v.type == typ]
                if vs:
                    vals = self._call(name, f"fmi2Get{typ}", self.t0, getter,
                                      [v.valueReference for v in vs])
                    out.update({f"{name}.{v.name}": float(x) for v, x in zip(vs, vals)})
        return out

    def status_error(self, call: str, comp: str, status: int, t: float,
                     variable: str | None = None) -> FmuCallError:
        """The error of a stepping-loop call that returned status (above fmi2Warning)."""
        return self._error(FMICallException(call, status), call, comp, t, variable)

    def get_real(self, op, t: float) -> None:
        c = self.calls[op.comp]
        if c.fmi3:
            status = c.get_real(c.component, op.vr3, op.nvr, op.ptr, op.n)
        else:
            status = c.get_real(c.component, op.vr, op.n, op.ptr)
        if status > fmi2Warning:
            raise self.status_error("fmi2GetReal", op.comp, status, t, single_variable(op))

    def set_real(self, op, t: float) -> None:
        c = self.calls[op.comp]
        if c.fmi3:
            status = c.set_real(c.component, op.vr3, op.nvr, op.ptr, op.n)
        else:
            status = c.set_real(c.component, op.vr, op.n, op.ptr)
        if status > fmi2Warning:
            raise self.status_error("fmi2SetReal", op.comp, status, t, single_variable(op))

    def do_step(self, t: float, h: float) -> None:
        for name, c in self.calls.items():
            if c.fmi3:
                status = fmi3_do_step(c.do_step, c.component, t, h)
            else:
                status = c.do_step(c.component, t, h, fmi2True)
            if status > fmi2Warning:
                raise self.status_error("fmi2DoStep", name, status, t)
        for slave in self.remote.values():  # isolated FMUs stepped meanwhile: their replies
            slave.settle()

    def free(self) -> None:
        """Terminates (when initialized) and frees every instance; never raises."""
        for name, s in self.slaves.items():
            if name in self._initialized:
                try:
                    s.terminate()
                except Exception:
                    pass
            try:
                s.freeInstance()
            except Exception:
                pass
        self.slaves.clear()
        self.remote.clear()


@dataclass
class FmuCalls:
    """The three functions of the stepping loop as fmpy's ctypes functions themselves, with the
    instance handle. fmpy's FMU2Slave methods wrap each in two Python calls (its _call checks
    the status and an optional call logger): ~1 µs each, a dozen times per macro step. The
    status is checked here the same way (above fmi2Warning raises)."""
    component: object
    get_real: Callable
    set_real: Callable
    do_step: Callable
    fmi3: bool = False  # fmi3GetFloat64, fmi3SetFloat64, fmi3DoStep (their signatures)

    @staticmethod
    def of(slave: FMU2Slave | RemoteSlave | Slave3) -> "FmuCalls":
        if isinstance(slave, Slave3):
            return FmuCalls(*slave.calls(), fmi3=True)
        if isinstance(slave, RemoteSlave):  # the same signature, through its server
            return FmuCalls(None, slave.get_real, slave.set_real, slave.do_step)
        f = slave._functions  # fmpy 0.3.32 (pinned): name -> ctypes function, types set
        return FmuCalls(slave.component, f["fmi2GetReal"], f["fmi2SetReal"], f["fmi2DoStep"])


def single_variable(op) -> str | None:
    """The variable of a one-variable transfer. For more, the FMU's message names it: after
    fmi2Error an FMU accepts no further calls, so the master cannot narrow it down itself."""
    return op.names[0] if op.n == 1 else None
