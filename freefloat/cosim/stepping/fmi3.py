"""An FMI 3.0 co-simulation instance behind the calls instances.py makes of an FMI 2.0 one
(DESIGN §19): fmpy's FMU3Slave, its values read and written by element value references as
the loading stages see them (loading/fmi3.py), its log to the run's FmuLog.

- setupExperiment keeps the start and stop time for fmi3EnterInitializationMode, which takes
  them (FMI 3.0 has no fmi3SetupExperiment);
- setReal/getReal and the others take element value references, as an FMI 2.0 FMU's vrs:
  a run of the elements of one array is that array's value reference with its element count
  as nValues; an array given in part (a --set of one element) is completed with the values
  last written to its other elements, or their start values;
- Integer is Int32 (or the FMU's integer type), Enumeration Int64, as FMI 3.0 reads them;
- the stepping loop's calls (`calls`) are fmpy's ctypes functions fmi3GetFloat64,
  fmi3SetFloat64 and fmi3DoStep, for the Python loop and the C loop (_stepper.c) alike.
"""

from __future__ import annotations

import ctypes
from collections.abc import Callable

from fmpy.fmi3 import FMU3Slave, fmi3Boolean, fmi3Float64

from freefloat.cosim.loading.fmi3 import Elements

_GET = {"Float64": "getFloat64", "Float32": "getFloat32", "Int8": "getInt8",
        "UInt8": "getUInt8", "Int16": "getInt16", "UInt16": "getUInt16", "Int32": "getInt32",
        "UInt32": "getUInt32", "Int64": "getInt64", "UInt64": "getUInt64",
        "Boolean": "getBoolean", "String": "getString", "Enumeration": "getInt64"}


class Slave3:
    """One FMI 3.0 instance with the methods of fmpy's FMU2Slave that instances.py calls."""

    def __init__(self, elements: Elements, log: Callable[[int, str], None], **args) -> None:
        self.fmu = FMU3Slave(**args)
        self.elements, self._log = elements, log
        self.written: dict[int, object] = {}   # element vr -> the value last set
        self.times = (0.0, None)

    @property
    def component(self):
        return self.fmu.component

    def instantiate(self, callbacks=None) -> None:
        def message(env, status, category, text) -> None:
            self._log(status, text.decode("utf-8", "replace") if text else "")
        self.fmu.instantiate(logMessage=message)

    def setupExperiment(self, startTime: float = 0.0, stopTime: float | None = None) -> None:
        self.times = (startTime, stopTime)

    def enterInitializationMode(self) -> None:
        self.fmu.enterInitializationMode(startTime=self.times[0], stopTime=self.times[1])

    def exitInitializationMode(self) -> None:
        self.fmu.exitInitializationMode()

    def terminate(self) -> None:
        self.fmu.terminate()

    def freeInstance(self) -> None:
        self.fmu.freeInstance()

    def _groups(self, vrs: list[int]) -> list[tuple[int, str, list[int]]]:
        """(variable vr, fmi3 type, its element vrs) of each variable the element vrs name,
        in their order; an array named in part has all its elements."""
        out: dict[int, tuple[int, str, list[int]]] = {}
        for vr in vrs:
            var, k, count, typ = self.elements.of[vr]
            if var not in out:
                out[var] = (var, typ, list(range(var, var + count)))
        return list(out.values())

    def _set(self, vrs: list[int], values: list) -> None:
        given = dict(zip(vrs, values))
        self.written.update(given)
        by_type: dict[str, tuple[list[int], list]] = {}
        for var, typ, els in self._groups(vrs):
            v = [given.get(e, self.written.get(e, self.elements.starts.get(e))) for e in els]
            vr_list, vals = by_type.setdefault(typ, ([], []))
            vr_list.append(var)
            vals += v
        for typ, (vr_list, vals) in by_type.items():
            name = _GET[typ].replace("get", "set")
            if typ in ("Float64", "Float32"):
                vals = [float(x) for x in vals]
            elif typ == "Boolean":
                vals = [x in (True, 1, "1", "true") for x in vals]
            elif typ != "String":
                vals = [int(float(x)) for x in vals]
            getattr(self.fmu, name)(vr_list, vals)

    def _get(self, vrs: list[int]) -> list:
        values: dict[int, object] = {}
        for var, typ, els in self._groups(vrs):
            got = getattr(self.fmu, _GET[typ])([var], len(els))
            values.update(zip(els, got))
        return [values[vr] for vr in vrs]

    setReal = setInteger = setBoolean = setString = _set
    getReal = getInteger = getBoolean = getString = _get

    def calls(self) -> tuple[object, Callable, Callable, Callable]:
        """The instance handle and fmpy's ctypes fmi3GetFloat64, fmi3SetFloat64, fmi3DoStep."""
        f = self.fmu._functions  # fmpy 0.3.x (pinned): name -> ctypes function, types set
        return self.fmu.component, f["fmi3GetFloat64"], f["fmi3SetFloat64"], f["fmi3DoStep"]


def do_step(fn: Callable, component, t: float, h: float) -> int:
    """fmi3DoStep from t over h through fmpy's ctypes function; its status."""
    event, terminate, early = fmi3Boolean(), fmi3Boolean(), fmi3Boolean()
    last = fmi3Float64()
    return fn(component, t, h, fmi3Boolean(True), ctypes.byref(event),
              ctypes.byref(terminate), ctypes.byref(early), ctypes.byref(last))



#: The FMI 3.0 function of each FMI 2.0 call instances.py names in its errors.
_CALLS = {"fmi2Instantiate": "fmi3InstantiateCoSimulation", "fmi2GetReal": "fmi3GetFloat64",
          "fmi2SetReal": "fmi3SetFloat64", "fmi2GetInteger": "fmi3GetInt32",
          "fmi2SetInteger": "fmi3SetInt32", "fmi2GetEnumeration": "fmi3GetInt64",
          "fmi2SetEnumeration": "fmi3SetInt64"}


def fmi3_call(call: str) -> str:
    """fmi2DoStep -> fmi3DoStep, fmi2GetReal -> fmi3GetFloat64, ..."""
    return _CALLS.get(call, call.replace("fmi2", "fmi3", 1))
