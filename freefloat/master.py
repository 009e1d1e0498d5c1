"""The co-simulation master of DESIGN §8, on fmpy's FMU2Slave.

One run: extract the SSP safely, bind the system to its FMUs (bindings.py), instantiate,
apply start values, initialize with outputs propagated to inputs in dependency order
(graph.py), then for k = 0..N at t_k = t0 + k·h: the same propagation at the communication
point (Gauss–Seidel from the declared feedthrough), one recorded row, and doStep of every FMU
from t_k to t_k + h. Values move in one fmi2GetReal/fmi2SetReal per FMU and dependency stage
through preallocated ctypes arrays that share memory with numpy vectors.
"""

from __future__ import annotations

import ctypes
import fnmatch
import math
import time as _time
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from freefloat.binding import BoundSystem, bind
from freefloat.errors import FmuCallError, SspError
from freefloat.graph import Link, Schedule, build_schedule
from freefloat.instances import Instances
from freefloat.progress import Progress
from freefloat.ssp import SspArchive


@dataclass
class SimulationResult:
    """What a run returns."""
    data: np.ndarray               # structured: 'time', then 'component.variable' columns
    parameters: dict[str, float]   # 'component.variable' -> value after initialization
    variant: str                   # the .ssd that was run
    start: float
    stop: float
    step: float
    steps: int                     # macro steps taken
    wall_time: float               # seconds spent in the simulation loop
    schedule: str                  # the transfer order, for the record
    ignored: list[str]             # bound parameters matching no FMU variable


class _Op:
    """One get or set: the vr array and the value buffer are allocated once."""

    def __init__(self, kind: str, comp: str, names: list[str], vrs: list[int],
                 values: np.ndarray) -> None:
        self.kind, self.comp, self.names = kind, comp, names
        self.n = len(vrs)
        self.vr = (ctypes.c_uint * self.n)(*vrs)
        self.values = values  # a view into the master's vectors
        self.ptr = values.ctypes.data_as(ctypes.POINTER(ctypes.c_double))
        self.gather: np.ndarray | None = None
        self.factor: np.ndarray | None = None
        self.offset: np.ndarray | None = None


class Master:
    """Loads an SSP variant and runs it. Parameters of the constructor:

    ssp: path of the .ssp archive.
    variant: .ssd name inside the archive (default SystemStructure).
    overrides: 'component.variable=value' strings applied after every .ssv binding.
    record: outputs to record: 'component.variable' names, prefixes ('plant', 'plant.q' for
        plant.q[1..7]) or patterns with '*' (default: every Real output of every FMU).
    workdir: where the temporary extraction goes (default: the system's temp dir).
    """

    def __init__(self, ssp: str | Path, variant: str | None = None,
                 overrides: Sequence[str] | Mapping[str, object] = (),
                 record: Sequence[str] | None = None, workdir: str | Path | None = None):
        self.archive = SspArchive(ssp, workdir)
        try:
            self.spec = self.archive.read_system(variant)
            self.system: BoundSystem = bind(self.archive, self.spec, overrides)
            self.order = list(self.system.components)
            self.schedule = self._schedule()
            self._allocate(record)
        except BaseException:
            self.archive.close()
            raise

    def close(self) -> None:
        self.archive.close()

    def __enter__(self) -> "Master":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _schedule(self) -> Schedule:
        comps = self.system.components
        outputs = {c: [v.name for v in comps[c].md.modelVariables
                       if v.causality == "output" and v.type == "Real"] for c in self.order}
        for t in self.system.transfers:
            if t.src[1] not in outputs[t.src[0]]:
                raise SspError(f"{self.spec.ssd}: connection from {t.src[0]}.{t.src[1]}: "
                               "only Real outputs can be connected")
        deps = {c: comps[c].dependencies() for c in self.order}
        links = [Link(t.src, t.dst) for t in self.system.transfers]
        return build_schedule(self.order, outputs, deps, links)

    def _allocate(self, record: Sequence[str] | None) -> None:
        comps = self.system.components
        gets = [op for op in self.schedule.ops if op.kind == "get"]
        self.y = np.zeros(sum(len(op.variables) for op in gets))
        index, self.ops, pos = {}, [], 0
        for op in self.schedule.ops:
            vrs = [comps[op.component].variables[v].valueReference for v in op.variables]
            if op.kind == "get":
                n = len(vrs)
                self.ops.append(_Op("get", op.component, op.variables, vrs,
                                    self.y[pos:pos + n]))
                index.update({(op.component, v): pos + k for k, v in enumerate(op.variables)})
                pos += n
            else:
                self.ops.append(_Op("set", op.component, op.variables, vrs,
                                    np.zeros(len(vrs))))
        by_dst = {t.dst: t for t in self.system.transfers}
        for op in self.ops:
            if op.kind == "set":
                ts = [by_dst[(op.comp, v)] for v in op.names]
                op.gather = np.array([index[t.src] for t in ts], dtype=np.intp)
                f = np.array([t.factor for t in ts])
                o = np.array([t.offset for t in ts])
                if np.any(f != 1.0) or np.any(o != 0.0):  # skip the arithmetic when identity
                    op.factor, op.offset = f, o
        self.y_keys = sorted(index, key=index.get)  # (component, variable) of each y
        self.y_names = [f"{c}.{v}" for c, v in self.y_keys]
        ordered = [f"{c}.{v.name}" for c in self.order for v in comps[c].md.modelVariables
                   if (c, v.name) in index]
        if record is not None:
            ordered = [n for n in ordered if any(matches(n, p) for p in record)]
            if not ordered:
                raise SspError(f"record patterns {list(record)} match no output of "
                               f"{self.spec.ssd}")
        pos_of = {n: i for i, n in enumerate(self.y_names)}
        self.record_index = np.array([pos_of[n] for n in ordered], dtype=np.intp)
        self.record_names = ordered

    def _times(self, start: float | None, stop: float | None, step: float | None
               ) -> tuple[float, float, int]:
        t0 = self.spec.start_time if start is None else float(start)
        t1 = self.spec.stop_time if stop is None else float(stop)
        h = self.system.default_step if step is None else float(step)
        if t1 is None:
            raise SspError(f"{self.spec.ssd}: no DefaultExperiment stopTime; give a stop time")
        if h is None or not h > 0:
            raise SspError(f"{self.spec.ssd}: no positive step size (the FMUs declare none); "
                           "give one")
        n = round((t1 - t0) / h)
        # t_k = t0 + k h must hit the stop time; 1e-9 relative leaves room for decimal steps.
        if n < 1 or abs(t0 + n * h - t1) > 1e-9 * max(1.0, abs(t1)):
            raise SspError(f"stop time {t1} is not start time {t0} plus a positive whole "
                           f"number of steps {h}")
        return t0, h, n

    def run(self, start: float | None = None, stop: float | None = None,
            step: float | None = None, progress: bool | None = None) -> SimulationResult:
        """Simulates from start to stop with communication step `step` (defaults: the SSD's
        DefaultExperiment and the smallest FMU DefaultExperiment stepSize). progress: show a
        progress bar on stderr (default: when stderr is a terminal and the run is long)."""
        t0, h, n = self._times(start, stop, step)
        rows = np.empty((n + 1, 1 + len(self.record_index)))
        inst = Instances(self.system)
        # A transformation may overflow to inf: the receiving FMU refuses it with a message
        # naming its input, which is clearer than numpy's warning.
        try:
            with np.errstate(over="ignore", invalid="ignore"):
                inst.instantiate(t0, t0 + n * h)
                inst.apply_start_values()
                inst.enter_initialization()
                self._propagate(inst, t0)
                inst.exit_initialization()
                params = inst.parameter_values()
                wall = self._loop(inst, rows, t0, h, n, Progress(n, progress))
        finally:
            inst.free()
        dtype = np.dtype([("time", np.float64)] + [(c, np.float64) for c in self.record_names])
        return SimulationResult(rows.view(dtype).reshape(-1), params, self.spec.ssd, t0,
                                t0 + n * h, h, n, wall, self.schedule.describe(),
                                self.system.ignored)

    def _loop(self, inst: Instances, rows: np.ndarray, t0: float, h: float, n: int,
              bar: Progress) -> float:
        begin = _time.perf_counter()
        y, rec = self.y, self.record_index
        for k in range(n + 1):
            t = t0 + k * h  # never accumulated (DESIGN §8)
            self._propagate(inst, t)
            rows[k, 0] = t
            rows[k, 1:] = y[rec]
            if k < n:
                inst.do_step(t, h)
                bar.update(k + 1, t + h)
        bar.close()
        return _time.perf_counter() - begin

    def _propagate(self, inst: Instances, t: float) -> None:
        """Gets and sets of one communication point, in schedule order."""
        y = self.y
        for op in self.ops:
            if op.kind == "get":
                inst.get_real(op, t)
            else:
                y.take(op.gather, out=op.values)
                if op.factor is not None:
                    op.values *= op.factor
                    op.values += op.offset
                try:
                    inst.set_real(op, t)
                except FmuCallError:
                    # An FMU refusing a NaN as input: the error is the FMU that returned it.
                    self._check_finite(t)
                    raise
        # One sum is cheaper than isfinite() on every value; it is non-finite whenever a value
        # is (or, for values near the largest double, on overflow: then the full check runs).
        if not math.isfinite(y.sum()):
            self._check_finite(t)

    def _check_finite(self, t: float) -> None:
        """Raises naming the first non-finite value read (values not yet read at t are those
        of the previous point, which passed this check)."""
        bad = np.flatnonzero(~np.isfinite(self.y))
        if bad.size:
            k = int(bad[0])
            comp, var = self.y_keys[k]
            raise FmuCallError(f"fmi2GetReal: component '{comp}' returned {self.y[k]} for "
                               f"'{var}' at t={t:.6g} s", call="fmi2GetReal", instance=comp,
                               variable=var, time=t)


def matches(name: str, pattern: str) -> bool:
    """'plant.q' matches the array plant.q[1..7], 'plant' or 'plant.ee' every variable below
    them; '*' and '?' are wildcards; '[' is literal."""
    return (name == pattern or name.startswith((pattern + "[", pattern + "."))
            or fnmatch.fnmatchcase(name, pattern.replace("[", "[[]")))


def simulate(ssp: str | Path, variant: str | None = None, *, start: float | None = None,
             stop: float | None = None, step: float | None = None,
             overrides: Sequence[str] | Mapping[str, object] = (),
             record: Sequence[str] | None = None, progress: bool | None = None,
             workdir: str | Path | None = None) -> SimulationResult:
    """Loads and runs one variant of an SSP archive.

    Parameters:
        ssp: path of the .ssp archive.
        variant: .ssd inside the archive, with or without the suffix (default SystemStructure).
        start, stop: simulation interval in s (default: the SSD's DefaultExperiment).
        step: communication step in s (default: the smallest FMU DefaultExperiment stepSize).
        overrides: 'component.variable=value' strings (or a mapping), after every .ssv binding.
        record: outputs to record (see Master); default every Real output.
        progress: progress bar on stderr; None: when stderr is a terminal and the run is long.
        workdir: parent of the temporary extraction directory.

    Returns a SimulationResult; raises a FreeFloatError subclass with a one-line message.
    """
    with Master(ssp, variant, overrides, record, workdir) as m:
        return m.run(start, stop, step, progress)
