"""Helpers for the FMI layer tests: the probe FMU driven through fmpy's FMU2Slave with a
logger that records every message, and direct fmi2* calls that report the status instead of
raising; LoggedSlave, one FMU instance with its log, for the tests of single FMUs; Instance, one
FMU instance with start values by name and Ports that move a fixed list of Real variables in
one fmi2GetReal / fmi2SetReal call (closed loops run through the product master,
freefloat.master, not through a harness of their own)."""

from __future__ import annotations

import atexit
import ctypes
import functools
import os
import pathlib
import shutil
import tempfile
from collections.abc import Iterable, Mapping, Sequence
from ctypes import byref
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from fmpy import calloc, extract, free, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    fmi2Real,
    fmi2ValueReference,
)
from fmpy.logging import addLoggerProxy

from freefloat.cosim.loading.archive import needed_to_run, safe_extract

OK, WARNING, DISCARD, ERROR, FATAL = 0, 1, 2, 3, 4
ENVIRONMENT = 0x5EED  # a componentEnvironment the logger must get back unchanged


@dataclass
class Record:
    environment: int | None
    instance: str
    status: int
    category: str
    message: str


@dataclass
class Log:
    records: list[Record] = field(default_factory=list)

    def __call__(self, env, instance, status, category, message):
        self.records.append(Record(env, instance.decode(), status, category.decode(),
                                   message.decode()))

    def messages(self, status: int | None = None) -> list[str]:
        return [r.message for r in self.records if status is None or r.status == status]

    def last(self) -> Record:
        assert self.records, "nothing was logged"
        return self.records[-1]


def callbacks_for(log: Log) -> fmi2CallbackFunctions:
    cb = fmi2CallbackFunctions()
    cb.logger = fmi2CallbackLoggerTYPE(log)
    cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    cb.componentEnvironment = ENVIRONMENT
    return cb


class Probe:
    """One instance of an extracted FMU, with its own log and value references by name."""

    def __init__(self, unzipped: pathlib.Path, name: str = "probe", logging_on: bool = False,
                 guid: str | None = None):
        self.md = read_model_description(str(unzipped))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.log = Log()
        self.callbacks = callbacks_for(self.log)  # kept alive as long as the instance
        self.slave = FMU2Slave(guid=guid or self.md.guid, unzipDirectory=str(unzipped),
                               modelIdentifier=self.md.coSimulation.modelIdentifier,
                               instanceName=name)
        self.slave.instantiate(callbacks=self.callbacks, loggingOn=logging_on)
        self.c = self.slave.component

    def call(self, function: str, *args) -> int:
        """fmi2<function>(component, *args) -> its status (fmpy raises above Warning)."""
        try:
            return getattr(self.slave, "fmi2" + function)(self.c, *args)
        except FMICallException as e:
            return e.status

    def start(self, start_time: float = 0.0, stop_time: float | None = None, **params):
        self.slave.setupExperiment(startTime=start_time, stopTime=stop_time)
        self.slave.enterInitializationMode()
        self.set(**params)
        self.slave.exitInitializationMode()

    def set(self, **values):
        for name, value in values.items():
            vr = [self.vr[name]]
            kind = self.md.modelVariables[self.vr[name]].type
            if kind == "Real":
                self.slave.setReal(vr, [value])
            elif kind == "Boolean":
                self.slave.setBoolean(vr, [value])
            else:
                self.slave.setInteger(vr, [value])

    def real(self, name: str) -> float:
        return self.slave.getReal([self.vr[name]])[0]

    def reals(self, names: list[str]) -> list[float]:
        return self.slave.getReal([self.vr[n] for n in names])

    def set_real_status(self, name: str, value: float) -> int:
        vr = (ctypes.c_uint * 1)(self.vr[name])
        val = (ctypes.c_double * 1)(value)
        return self.call("SetReal", vr, 1, val)

    def get_real_status(self, vrs: list[int]) -> int:
        vr = (ctypes.c_uint * len(vrs))(*vrs)
        val = (ctypes.c_double * len(vrs))()
        return self.call("GetReal", vr, len(vrs), val)

    def step_status(self, t: float, h: float) -> int:
        return self.call("DoStep", t, h, 1)

    def free(self):
        if self.c is not None:
            self.slave.freeInstance()
            self.c = None


def _stamp(path: str | Path) -> tuple[str, int, int]:
    st = os.stat(path)
    return str(Path(path).resolve()), st.st_mtime_ns, st.st_size


@functools.lru_cache(maxsize=None)
def _unzipped(path: str, mtime_ns: int, size: int) -> str:
    where = tempfile.mkdtemp(prefix="fmikit-")
    atexit.register(shutil.rmtree, where, True)
    safe_extract(path, where, needed_to_run)
    return where


def unzipped(fmu: str | Path) -> str:
    """The FMU extracted once per process (while the file is unchanged), with what running it
    needs (as the master extracts it: model description, this platform's binaries,
    resources): instances of one FMU share one directory, as they share one loaded binary.
    Read-only: a test that alters an FMU's files extracts its own copy (extract_fmu)."""
    return _unzipped(*_stamp(fmu))


@functools.lru_cache(maxsize=None)
def _model_description(path: str, mtime_ns: int, size: int):
    return read_model_description(path)


def model_description(fmu: str | Path):
    """read_model_description (validated against the schema) once per process and file."""
    return _model_description(*_stamp(fmu))


@functools.lru_cache(maxsize=None)
def _validation_problems(path: str, mtime_ns: int, size: int) -> tuple[str, ...]:
    from fmpy.validation import validate_fmu
    return tuple(validate_fmu(path))


def validation_problems(fmu: str | Path) -> list[str]:
    """fmpy's validate_fmu (what `fmpy validate` prints) of an FMU archive, once per process
    and file: it parses every variable name with an Earley parser (about 0.5 s for the plant),
    and the FMU's own tests and the binaries' test both ask."""
    return list(_validation_problems(*_stamp(fmu)))


def extract_fmu(fmu: pathlib.Path, where: pathlib.Path) -> pathlib.Path:
    if not fmu.is_file():
        raise AssertionError(f"{fmu} is missing: build first (make build)")
    return pathlib.Path(extract(str(fmu), unzipdir=str(where)))


def try_instantiate(unzipped: pathlib.Path) -> tuple[FMU2Slave | None, list[str]]:
    """fmi2Instantiate of an extracted FMU with its own GUID: (the instance, or None if it was
    refused) and what it logged. The callbacks live as long as the instance."""
    md = read_model_description(str(unzipped))
    log = Log()
    callbacks = callbacks_for(log)
    slave = FMU2Slave(guid=md.guid, unzipDirectory=str(unzipped),
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName="robot")
    try:
        slave.instantiate(callbacks=callbacks)
    except Exception:
        return None, log.messages()
    slave.callbacks = callbacks
    return slave, log.messages()


class LoggedSlave:
    """One instance of an extracted FMU, logging on, through fmpy's FMU2Slave (self.fmu).
    Messages go to self.log as (status, message), formatted by fmpy's logger proxy; self.vr and
    self.types give value references and types by scalar name."""

    def __init__(self, unzipdir: str, instance_name: str):
        md = read_model_description(unzipdir)
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.types = {v.name: v.type for v in md.modelVariables}
        self.log: list[tuple[int, str]] = []
        self._callbacks = fmi2CallbackFunctions()  # kept alive as long as the instance
        self._callbacks.logger = fmi2CallbackLoggerTYPE(self._logger)
        self._callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self._callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        addLoggerProxy(byref(self._callbacks))
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                             modelIdentifier=md.coSimulation.modelIdentifier,
                             instanceName=instance_name)
        self.fmu.instantiate(callbacks=self._callbacks, loggingOn=True)

    def _logger(self, env, name, status, category, message):
        self.log.append((status, message.decode()))

    def close(self):
        # Taken before fmi2Terminate, whose own refusal is logged as an error too.
        failed_before = any(status >= ERROR for status, _ in self.log)
        try:
            self.fmu.terminate()
        except FMICallException:  # in the Error state fmi2Terminate is not allowed
            assert failed_before, self.log
        self.fmu.freeInstance()


ParamValue = float | int | bool | Sequence[float]


def expand(names: Iterable[str], variables: Mapping[str, object]) -> list[str]:
    """Scalar names of `names`, where an array name ``x`` stands for ``x[1]``, ``x[2]``, ...

    :param names: scalar or array names
    :param variables: the model's scalar variables by name
    """
    out: list[str] = []
    for name in names:
        if name in variables:
            out.append(name)
            continue
        k = 1
        while f"{name}[{k}]" in variables:
            out.append(f"{name}[{k}]")
            k += 1
        if k == 1:
            raise KeyError(f"no variable or array named {name!r}")
    return out


class Port:
    """A fixed list of Real variables of one instance, moved in one FMI call."""

    def __init__(self, instance: Instance, names: Iterable[str]):
        self.instance = instance
        self.names = expand(names, instance.variables)
        n = len(self.names)
        vrs = [instance.variables[v].valueReference for v in self.names]
        self._vr = (fmi2ValueReference * n)(*vrs)
        self._buf = (fmi2Real * n)()
        self.values = np.ctypeslib.as_array(self._buf)  # a view: valid until the next get

    def get(self) -> np.ndarray:
        """Reads the variables; returns the (reused) buffer."""
        fmu = self.instance.fmu
        fmu.fmi2GetReal(fmu.component, self._vr, len(self.names), self._buf)
        return self.values

    def set(self, values: np.ndarray | Sequence[float]) -> None:
        self.values[:] = values
        fmu = self.instance.fmu
        fmu.fmi2SetReal(fmu.component, self._vr, len(self.names), self._buf)


# fmpy's C logger proxy keeps ONE Python logger for the whole process (the last registered), so
# every instance registers the same function and messages are routed by instance name.
_LOGS: dict[bytes, list[tuple[int, str, str]]] = {}


def _route_log(_env, instance, status, category, message):
    log = _LOGS.get(instance or b"")
    if log is not None:
        log.append((status, (category or b"").decode(), (message or b"").decode()))


_LOGGER = fmi2CallbackLoggerTYPE(_route_log)


class Instance:
    """One FMU instance: instantiated, parameters set, in initialization mode after __init__.
    Its log messages go to ``log``; instance names must be unique among open instances.

    :param path: the .fmu file
    :param name: instance name (appears in the FMU's log messages)
    :param params: start values by scalar or array name (parameters, or inputs left unwired)
    :param t0: start time of the experiment
    """

    def __init__(self, path: str | Path, name: str, params: Mapping[str, ParamValue] | None = None,
                 t0: float = 0.0):
        self.name = name
        self.md = model_description(path)
        self.variables = {v.name: v for v in self.md.modelVariables}
        self.log: list[tuple[int, str, str]] = []  # (status, category, message)
        self._unzipdir = unzipped(path)
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self._unzipdir,
                             modelIdentifier=self.md.coSimulation.modelIdentifier,
                             instanceName=name)
        self._callbacks = self._make_callbacks()
        self.fmu.instantiate(callbacks=self._callbacks, loggingOn=True)
        self.fmu.setupExperiment(startTime=t0)
        self.set_start(params or {})
        self.fmu.enterInitializationMode()

    def _make_callbacks(self) -> fmi2CallbackFunctions:
        _LOGS[self.name.encode()] = self.log
        cb = fmi2CallbackFunctions()
        cb.logger = _LOGGER
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        addLoggerProxy(ctypes.byref(cb))  # formats the printf-style message in C
        return cb

    def set_start(self, params: Mapping[str, ParamValue]) -> None:
        """Sets values by name; a sequence sets name[1..n], integers/enums/booleans by type."""
        for name, value in params.items():
            values = list(value) if isinstance(value, (list, tuple, np.ndarray)) else [value]
            scalars = expand([name], self.variables)
            if len(scalars) != len(values):
                raise ValueError(f"{self.name}: {name} has {len(scalars)} elements, "
                                 f"got {len(values)}")
            for scalar, val in zip(scalars, values):
                var = self.variables[scalar]
                vr = [var.valueReference]
                if var.type == "Real":
                    self.fmu.setReal(vr, [float(val)])
                elif var.type in ("Integer", "Enumeration"):
                    self.fmu.setInteger(vr, [int(val)])
                elif var.type == "Boolean":
                    self.fmu.setBoolean(vr, [bool(val)])
                else:
                    raise TypeError(f"{self.name}: {scalar} has type {var.type}")

    def port(self, names: Iterable[str]) -> Port:
        return Port(self, names)

    def warnings(self) -> list[str]:
        """Messages logged with status warning or worse."""
        return [m for status, _, m in self.log if status >= 1]

    def close(self) -> None:
        """Terminates and frees the instance (its extracted files are shared: unzipped)."""
        try:
            self.fmu.terminate()
        except Exception:  # noqa: BLE001 - an instance that failed is already terminated
            pass
        self.fmu.freeInstance()
        _LOGS.pop(self.name.encode(), None)
