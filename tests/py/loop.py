"""A minimal closed-loop harness over the FreeFloat FMUs, for tests.

One fixed wiring (DESIGN §5), Gauss-Seidel at each communication point t_k = t0 + k h:

1. read the outputs that do not depend on the current inputs: trajectory (ref.*), plant
   (q, qd, ee.*), adaptation (ahat);
2. controller: set its inputs, read its outputs (direct feedthrough);
3. plant: set qdd_cmd; with an adaptation, read ee.acc and ft.wrench (they depend on qdd_cmd);
4. adaptation: set its inputs;
5. record, then doStep every FMU from t_k to t_k + h.

Values move through preallocated ctypes buffers, one fmi2GetReal / fmi2SetReal call per FMU
and direction (the plant's ee.acc and ft.wrench are a second read, after qdd_cmd is set, and
the recorded variables one more read per FMU). The product master (package ``freefloat``)
does all of this in general; this file stays small so that tests can rely on it.
"""

from __future__ import annotations

import ctypes
import shutil
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path

import numpy as np
from fmpy import calloc, extract, free, read_model_description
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
        self.md = read_model_description(str(path))
        self.variables = {v.name: v for v in self.md.modelVariables}
        self.log: list[tuple[int, str, str]] = []  # (status, category, message)
        self._unzipdir = extract(str(path))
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
        """Terminates and frees the instance, then removes its extracted files."""
        try:
            self.fmu.terminate()
        except Exception:  # noqa: BLE001 - an instance that failed is already terminated
            pass
        self.fmu.freeInstance()
        _LOGS.pop(self.name.encode(), None)
        shutil.rmtree(self._unzipdir, ignore_errors=True)


PLANT_STATE = ["q", "qd", "ee.r", "ee.quat", "ee.twist"]
TRAJECTORY_OUT = ["ref.r", "ref.quat", "ref.twist", "ref.acc"]
CONTROLLER_TO_ADAPTATION = ["eta", "deta", "s"]
PLANT_FEEDTHROUGH = ["ee.acc", "ft.wrench"]
DEFAULT_RECORD = {
    "controller": ["e_p", "e_o", "s", "qdd_cmd", "cond"],
    "plant": ["ee.r"],
    "adaptation": ["ahat"],
}


def run_loop(plant: str | Path, controller: str | Path, trajectory: str | Path,
             adaptation: str | Path | None = None, *,
             params: Mapping[str, Mapping[str, ParamValue]] | None = None,
             t0: float = 0.0, t_stop: float = 20.0, h: float = 1e-3,
             record: Mapping[str, Sequence[str]] | None = None) -> dict[str, np.ndarray]:
    """Runs the closed loop and returns the recorded signals at t_0, ..., t_N.

    :param plant: plant.fmu
    :param controller: controller.fmu or controller_gj.fmu
    :param trajectory: trajectory.fmu
    :param adaptation: adaptation.fmu, or None to hold the controller's ``ahat`` input at its
        start value (set it through params["controller"]["ahat"])
    :param params: start values per role ("plant", "controller", "trajectory", "adaptation")
    :param t0: start time
    :param t_stop: stop time; N = round((t_stop - t0) / h) steps
    :param h: communication step
    :param record: extra variables per role, recorded besides DEFAULT_RECORD
    :returns: "time" (N+1,), and "role.name" arrays of shape (N+1,) or (N+1, n)
    """
    params = params or {}
    paths = {"plant": plant, "controller": controller, "trajectory": trajectory}
    if adaptation is not None:
        paths["adaptation"] = adaptation
    inst = {role: Instance(p, role, params.get(role), t0) for role, p in paths.items()}
    try:
        for fmu in inst.values():
            fmu.fmu.exitInitializationMode()
        return _loop(inst, t0, t_stop, h, record or {})
    finally:
        for fmu in inst.values():
            fmu.close()


class _Recorder:
    """Every recorded variable of one instance, read in one call per step into a preallocated
    (N+1) x n table."""

    def __init__(self, role: str, instance: Instance, names: Sequence[str], n_points: int):
        self.role = role
        self.port = instance.port(names)
        self.table = np.empty((n_points, len(self.port.names)))
        # column range of each requested name (a scalar: one column, an array: its elements)
        self.columns = {}
        start = 0
        for name in names:
            width = len(expand([name], instance.variables))
            self.columns[name] = (slice(start, start + width), name in instance.variables)
            start += width

    def sample(self, k: int) -> None:
        self.table[k] = self.port.get()

    def results(self) -> dict[str, np.ndarray]:
        return {f"{self.role}.{name}": self.table[:, cols][:, 0] if scalar else self.table[:, cols]
                for name, (cols, scalar) in self.columns.items()}


def _loop(inst: dict[str, Instance], t0: float, t_stop: float, h: float,
          record: Mapping[str, Sequence[str]]) -> dict[str, np.ndarray]:
    ctrl, plant, traj = inst["controller"], inst["plant"], inst["trajectory"]
    adapt = inst.get("adaptation")
    # Wiring by name: the controller's input list is plant state + trajectory (+ ahat).
    traj_out, plant_out = traj.port(TRAJECTORY_OUT), plant.port(PLANT_STATE)
    ctrl_in = ctrl.port(PLANT_STATE + TRAJECTORY_OUT + (["ahat"] if adapt else []))
    ctrl_out = ctrl.port(["qdd_cmd"] + CONTROLLER_TO_ADAPTATION)
    plant_in = plant.port(["qdd_cmd"])
    if adapt:
        adapt_out, plant_ft = adapt.port(["ahat"]), plant.port(PLANT_FEEDTHROUGH)
        adapt_in = adapt.port(["ee.twist"] + PLANT_FEEDTHROUGH + CONTROLLER_TO_ADAPTATION)
    n_plant, n_traj, n_q = len(plant_out.names), len(traj_out.names), len(plant_in.names)
    first = plant_out.names.index("ee.twist[1]")
    twist = slice(first, first + 6)

    n = int(round((t_stop - t0) / h))
    recorders = [_Recorder(role, fmu, list(dict.fromkeys([*DEFAULT_RECORD.get(role, []),
                                                          *record.get(role, [])])), n + 1)
                 for role, fmu in inst.items()]
    time = t0 + h * np.arange(n + 1)  # t_k = t0 + k h, never a running sum
    x_ctrl = np.empty(len(ctrl_in.names))
    for k in range(n + 1):
        x_ctrl[:n_plant] = plant_out.get()
        x_ctrl[n_plant:n_plant + n_traj] = traj_out.get()
        if adapt:
            x_ctrl[n_plant + n_traj:] = adapt_out.get()
        ctrl_in.set(x_ctrl)
        u = ctrl_out.get()
        plant_in.set(u[:n_q])
        if adapt:
            adapt_in.set(np.concatenate([plant_out.values[twist], plant_ft.get(), u[n_q:]]))
        for rec in recorders:
            rec.sample(k)
        if k < n:
            for fmu in inst.values():
                fmu.fmu.doStep(currentCommunicationPoint=time[k], communicationStepSize=h)
    result = {"time": time}
    for rec in recorders:
        result.update(rec.results())
    return result


def position_rms(result: Mapping[str, np.ndarray]) -> float:
    """Chapter eq. (28): sqrt(mean_i e_p(i)^T e_p(i)) over every recorded point."""
    e_p = result["controller.e_p"]
    return float(np.sqrt(np.mean(np.sum(e_p * e_p, axis=1))))
