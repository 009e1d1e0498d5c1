"""The co-simulation master of DESIGN §8, on fmpy's FMU2Slave.

One run: extract the SSP safely, bind the system to its FMUs (bindings.py), instantiate,
apply start values, initialize with outputs propagated to inputs in dependency order
(graph.py), then for k = 0..N at t_k = t0 + k·h: the same propagation at the communication
point (Gauss–Seidel from the declared feedthrough), one recorded row, and doStep of every FMU
from t_k to t_k + h. Values move in one fmi2GetReal/fmi2SetReal per FMU and dependency stage
through preallocated ctypes arrays that share memory with numpy vectors: y holds every Real
output read, u every connected input as its consumer gets it.

The run can be driven step by step (initialize, step_until, get/set/bias/reset between steps,
result); `run` and `simulate` are that with no change between the first and the last step.
Changes act at communication points as libcosim's manipulators do (modifiers.py); a
scenario (scenario.py) is a list of them at given times.
"""

from __future__ import annotations

import ctypes
import fnmatch
import math
import time as _time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from freefloat import stepper as stepper_mod
from freefloat.binding import BoundSystem, bind
from freefloat.errors import FmuCallError, FreeFloatError, ScenarioError, SspError
from freefloat.graph import Link, Schedule, build_schedule
from freefloat.instances import Instances, single_variable
from freefloat.limits import check_points
from freefloat.modifiers import Changes
from freefloat.progress import Progress
from freefloat.scenario import Scenario, load_scenario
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
    changed: list[tuple[str, str | None]] = field(default_factory=list)
    # columns a modifier or a set acted on: (consumer input or free variable, producer output
    # feeding it, None for a free variable)


#: Macro steps per call of the C loop (at 30 µs a step, 30 ms: the progress bar and Ctrl-C
#: stay responsive; the call itself costs about a microsecond).
_STRETCH = 1000


class _Op:
    """One get or set: the vr array and the value buffer are allocated once."""

    def __init__(self, kind: str, comp: str, names: list[str], vrs: list[int],
                 values: np.ndarray, first: int) -> None:
        self.kind, self.comp, self.names = kind, comp, names
        self.n = len(vrs)
        self.first = first    # position of values[0] in the master's y or u
        self.vr = (ctypes.c_uint * self.n)(*vrs)
        self.values = values  # a view into the master's vectors
        self.ptr = values.ctypes.data_as(ctypes.POINTER(ctypes.c_double))
        self.gather: np.ndarray | None = None
        self.factor: np.ndarray | None = None
        self.offset: np.ndarray | None = None
        self.mods: list | None = None  # active modifiers (modifiers.Changes.refresh)


class Master:
    """Loads an SSP variant and runs it, at once (`run`) or step by step. Parameters:

    ssp: path of the .ssp archive.
    variant: .ssd name inside the archive (default SystemStructure).
    overrides: 'component.variable=value' strings applied after every .ssv binding.
    record: outputs to record: 'component.variable' names, prefixes ('plant', 'plant.q' for
        plant.q[1..7]) or patterns with '*' (default: every Real output of every FMU).
    workdir: where the temporary extraction goes (default: the system's temp dir).

    Step by step::

        with Master("dist/freefloat.ssp", "Composite") as m:
            m.initialize(stop=10.0)
            m.step_until(2.0)
            m.set("plant.base_wrench[1]", 50.0)   # from t = 2 s on
            m.step_until(2.5)
            m.reset("plant.base_wrench[1]")
            m.step_until(10.0)
            r = m.result()
    """

    def __init__(self, ssp: str | Path, variant: str | None = None,
                 overrides: Sequence[str] | Mapping[str, object] = (),
                 record: Sequence[str] | None = None, workdir: str | Path | None = None):
        self.archive = SspArchive(ssp, workdir)
        self.inst: Instances | None = None
        self._stepper: stepper_mod.Stepper | None = None
        self.loop = "python"  # the stepping loop of the last initialize: "c" or "python"
        try:
            self.spec = self.archive.read_system(variant)
            self.system: BoundSystem = bind(self.archive, self.spec, overrides)
            self.order = list(self.system.components)
            self.schedule = self._schedule()
            self._allocate(record)
            self.changes = Changes(self)
        except BaseException:
            self.archive.close()
            raise

    def close(self) -> None:
        self.terminate()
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
        ops = self.schedule.ops
        self.y = np.zeros(sum(len(op.variables) for op in ops if op.kind == "get"))
        self.u = np.zeros(sum(len(op.variables) for op in ops if op.kind == "set"))
        self.y_index: dict[tuple[str, str], int] = {}
        self.u_index: dict[tuple[str, str], int] = {}
        self.ops, pos = [], {"get": 0, "set": 0}
        for op in ops:
            vrs = [comps[op.component].variables[v].valueReference for v in op.variables]
            vec, index, p = (self.y, self.y_index, pos[op.kind]) if op.kind == "get" else \
                (self.u, self.u_index, pos[op.kind])
            self.ops.append(_Op(op.kind, op.component, op.variables, vrs,
                                vec[p:p + len(vrs)], p))
            index.update({(op.component, v): p + k for k, v in enumerate(op.variables)})
            pos[op.kind] += len(vrs)
        by_dst = {t.dst: t for t in self.system.transfers}
        self.u_source = np.zeros(len(self.u), dtype=np.intp)  # y position feeding each u
        for op in self.ops:
            if op.kind == "set":
                ts = [by_dst[(op.comp, v)] for v in op.names]
                op.gather = np.array([self.y_index[t.src] for t in ts], dtype=np.intp)
                self.u_source[op.first:op.first + op.n] = op.gather
                f = np.array([t.factor for t in ts])
                o = np.array([t.offset for t in ts])
                if np.any(f != 1.0) or np.any(o != 0.0):  # skip the arithmetic when identity
                    op.factor, op.offset = f, o
        self.y_keys = sorted(self.y_index, key=self.y_index.get)  # (component, variable)
        self.y_names = [f"{c}.{v}" for c, v in self.y_keys]
        self.u_names = [f"{c}.{v}" for c, v in sorted(self.u_index, key=self.u_index.get)]
        self._select(record)

    def _select(self, record: Sequence[str] | None) -> None:
        comps = self.system.components
        ordered = [f"{c}.{v.name}" for c in self.order for v in comps[c].md.modelVariables
                   if (c, v.name) in self.y_index]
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
        n = check_points(t0, t1, h, len(self.y) + len(self.u))
        # t_k = t0 + k h must hit the stop time; 1e-9 relative leaves room for decimal steps.
        if n < 1 or abs(t0 + n * h - t1) > 1e-9 * max(1.0, abs(t1)):
            raise SspError(f"stop time {t1} is not start time {t0} plus a positive whole "
                           f"number of steps {h}")
        return t0, h, n

    # ---- step by step -----------------------------------------------------------------

    @property
    def initialized(self) -> bool:
        return self.inst is not None

    @property
    def time(self) -> float:
        """The current communication point t0 + k·h (the run's start before initialize)."""
        if self.inst is None:
            raise ScenarioError("time: the run is not initialized (call initialize())")
        return self.t0 + self.k * self.h

    def initialize(self, start: float | None = None, stop: float | None = None,
                   step: float | None = None, progress: bool | None = None,
                   scenario: str | Path | Mapping | Scenario | None = None) -> float:
        """Instantiates the FMUs, applies start values (and changes made with set before),
        initializes them and propagates the first communication point; returns t0.

        Parameters:
            start, stop: simulation interval in s (default: the SSD's DefaultExperiment;
                a scenario's `end` is the stop time when stop is None).
            step: communication step in s (default: the smallest FMU stepSize).
            progress: progress bar on stderr (None: when stderr is a terminal, long runs).
            scenario: an OSP scenario (file, dict or Scenario) whose events act at their
                communication points; every event is checked before the FMUs are loaded.
        """
        if self.inst is not None:
            raise ScenarioError("initialize: the run is already initialized (terminate() it "
                                "first)")
        sc = None if scenario is None else load_scenario(scenario)
        if stop is None and sc is not None and sc.end is not None:
            t_start = self.spec.start_time if start is None else float(start)
            stop = t_start + sc.end
        self.t0, self.h, self.n = self._times(start, stop, step)
        self.changes.schedule(sc, self.t0, self.h, self.n)
        self.Y = np.empty((self.n + 1, len(self.y)))
        self.U = np.empty((self.n + 1, len(self.u)))
        self.k, self.wall, self._failed = 0, 0.0, None
        self._bar = Progress(self.n, progress)
        inst = self.inst = Instances(self.system)
        try:
            with np.errstate(over="ignore", invalid="ignore"):
                inst.instantiate(self.t0, self.t0 + self.n * self.h)
                self._stepper = (stepper_mod.Stepper(inst.calls, self.order, self.ops, self.y,
                                                     self.u, self.Y, self.U, self.t0, self.h)
                                 if stepper_mod.available() else None)
                self.loop = "python" if self._stepper is None else "c"
                inst.apply_start_values()
                self.changes.apply_start(inst)
                inst.enter_initialization()
                self._propagate(inst, self.t0)
                inst.exit_initialization()
                self.parameters = inst.parameter_values()
                self.changes.due(0, self.t0)
                self._point(0)
        except BaseException:
            self.terminate()
            raise
        return self.t0

    def step_until(self, t: float) -> float:
        """Steps whole communication steps to the last point t0 + k·h not after t (to 1e-9
        of a step); returns that time. Raises after the stop time or before now."""
        self._check_running(f"step_until({t:g})")
        k_end = math.floor((float(t) - self.t0) / self.h + 1e-9)
        if k_end < self.k or k_end > self.n:
            raise ScenarioError(f"step_until({t:g}): t is outside the run from "
                                f"t={self.time:g} s (now) to {self.t0 + self.n * self.h:g} s "
                                "(stop)")
        self._advance(k_end)
        return self.time

    def _advance(self, k_end: int) -> None:
        changes, bar, stepper = self.changes, self._bar, self._stepper
        begin = _time.perf_counter()
        try:
            with np.errstate(over="ignore", invalid="ignore"):
                while self.k < k_end:
                    k = self.k
                    # The C loop up to the point before the next event, in stretches short
                    # enough for the progress bar and Ctrl-C; with a modifier active, Python.
                    if stepper is not None and k + 1 < changes.next_k and not changes.active:
                        self._fast(min(k_end, changes.next_k - 1, k + _STRETCH))
                    else:
                        self._step()
                    bar.update(self.k, self.time)
        except FreeFloatError as e:
            self._failed = str(e)
            raise
        finally:
            self.wall += _time.perf_counter() - begin
        if self.k == self.n:
            bar.close()

    def _step(self) -> None:
        """One macro step in Python: from t_k to t_{k+1} = t0 + (k+1) h, never accumulated
        (§8), the events of point k+1, its propagation and its row."""
        inst, t0, h = self.inst, self.t0, self.h
        k = self.k
        inst.do_step(t0 + k * h, h)
        k += 1
        t = t0 + k * h
        if k >= self.changes.next_k:
            self.changes.due(k, t)
        self._propagate(inst, t)
        self.Y[k] = self.y
        self.U[k] = self.u
        self.k = k

    def _fast(self, k_end: int) -> None:
        """Macro steps to point k_end in the C loop, which makes _step's calls; a failed call
        raises the same error as there."""
        code, k, where, status = self._stepper.advance(self.k, k_end)
        self.k = k
        if code == stepper_mod.OK:
            return
        inst, t = self.inst, self.t0 + (k + 1) * self.h
        if code == stepper_mod.DO_STEP:
            raise inst.status_error("fmi2DoStep", self.order[where], status,
                                    self.t0 + k * self.h)
        if code == stepper_mod.NOT_FINITE:
            self._check_finite(t)  # raises: it names the variable
            raise FreeFloatError(f"a non-finite output at t={t:.6g} s")  # not reached
        op = self.ops[where]
        if code == stepper_mod.SET:
            self._check_finite(t)  # an FMU refusing a NaN input: the error is its producer
        raise inst.status_error(f"fmi2{'GetReal' if code == stepper_mod.GET else 'SetReal'}",
                                op.comp, status, t, single_variable(op))

    def _point(self, k: int) -> None:
        """Propagation and the recorded row of communication point k."""
        self._propagate(self.inst, self.t0 + k * self.h)
        self.Y[k] = self.y
        self.U[k] = self.u

    def _check_running(self, what: str) -> None:
        if self.inst is None:
            raise ScenarioError(f"{what}: the run is not initialized (call initialize())")
        if self._failed is not None:
            raise ScenarioError(f"{what}: the run ended with an error: {self._failed}")

    def get(self, name: str) -> float | int | bool:
        """The value of 'component.variable' at the current communication point: an output
        as its producer gave it, a connected input as its consumer got it (after modifiers),
        any other variable as the FMU reports it."""
        self._check_running(f"get {name}")
        target = self.changes.target(name, f"get {name} at t={self.time:g} s", for_get=True)
        if target.kind == "output":
            return float(self.y[target.index])
        if target.kind == "input":
            return float(self.u[target.index])
        return self.inst.get_value(target.component, target.variable, self.time)

    def set(self, name: str, value: object) -> None:
        """`override`: the consumer(s) of 'component.variable' see value from the current
        communication point on, until reset; an unconnected input or a tunable parameter is
        set to it (before initialize: any parameter, as a start value)."""
        self.modify(name, "override", value)

    def bias(self, name: str, value: float) -> None:
        """The consumer(s) of 'component.variable' see the producer's value plus value."""
        self.modify(name, "bias", value)

    def reset(self, name: str) -> None:
        """Removes the modifier of 'component.variable': consumers see the producer's value
        again, an unconnected input or a parameter gets its start value back."""
        self.modify(name, "reset")

    def modify(self, name: str, action: str, value: object = None) -> None:
        """One libcosim action ('override', 'bias', 'reset') at the current communication
        point; the point is propagated again so that every consumer sees it at once."""
        if self.inst is not None:
            self._check_running(f"{action} {name}")
        self.changes.act(name, action, value)
        if self.inst is not None:
            try:
                self._point(self.k)
            except FreeFloatError as e:
                self._failed = str(e)
                raise

    def result(self) -> SimulationResult:
        """The recorded rows from t0 to now: 'time', the recorded outputs, then where a
        modifier acted the producer's output and what each consumer got, and the values
        of changed free variables."""
        if self.inst is None and not hasattr(self, "Y"):
            raise ScenarioError("result: nothing was run (call initialize())")
        rows = self.k + 1
        names, block = self.changes.columns(rows)
        dtype = np.dtype([("time", np.float64)] + [(c, np.float64) for c in names])
        data = np.empty((rows, len(names) + 1))
        data[:, 0] = self.t0 + np.arange(rows) * self.h
        data[:, 1:] = block
        return SimulationResult(data.view(dtype).reshape(-1), dict(self.parameters),
                                self.spec.ssd, self.t0, self.t0 + self.k * self.h, self.h,
                                self.k, self.wall, self.schedule.describe(),
                                self.system.ignored, self.changes.changed())

    def terminate(self) -> None:
        """Terminates and frees the FMU instances; result() stays available. Never raises."""
        if self.inst is not None:
            self._stepper = None
            self.inst.free()
            self.inst = None
            self.changes.clear()
            if self.k < self.n:  # stopped early: end the progress bar's line
                self._bar.close()

    def run(self, start: float | None = None, stop: float | None = None,
            step: float | None = None, progress: bool | None = None,
            scenario: str | Path | Mapping | Scenario | None = None) -> SimulationResult:
        """Simulates from start to stop with communication step `step` (see initialize)."""
        self.initialize(start, stop, step, progress, scenario)
        try:
            self._advance(self.n)
            return self.result()
        finally:
            self.terminate()

    # ---- one communication point ------------------------------------------------------

    def _propagate(self, inst: Instances, t: float) -> None:
        """Gets and sets of one communication point, in schedule order."""
        y = self.y
        for op in self.ops:
            if op.kind == "get":
                inst.get_real(op, t)
            else:
                y.take(op.gather, out=op.values)
                if op.mods is not None:
                    self.changes.transform(op)
                elif op.factor is not None:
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
             workdir: str | Path | None = None,
             scenario: str | Path | Mapping | Scenario | None = None) -> SimulationResult:
    """Loads and runs one variant of an SSP archive.

    Parameters:
        ssp: path of the .ssp archive.
        variant: .ssd inside the archive, with or without the suffix (default SystemStructure).
        start, stop: simulation interval in s (default: the SSD's DefaultExperiment, or the
            scenario's end).
        step: communication step in s (default: the smallest FMU DefaultExperiment stepSize).
        overrides: 'component.variable=value' strings (or a mapping), after every .ssv binding.
        record: outputs to record (see Master); default every Real output.
        progress: progress bar on stderr; None: when stderr is a terminal and the run is long.
        workdir: parent of the temporary extraction directory.
        scenario: an OSP scenario file (.json, .yml, .yaml) or its content as a dict.

    Returns a SimulationResult; raises a FreeFloatError subclass with a one-line message.
    """
    with Master(ssp, variant, overrides, record, workdir) as m:
        return m.run(start, stop, step, progress, scenario)
