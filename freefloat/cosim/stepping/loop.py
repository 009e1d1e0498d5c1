"""Stepping one initialized run: the FMU instances, the communication point k, its record
and the two loops that advance them (DESIGN §8, §15).

At each communication point t_k = t0 + k·h (never a sum of steps) the schedule's gets and sets
propagate outputs to inputs in dependency order (Gauss–Seidel from the declared feedthrough),
the running sums of squares take the point, its recorded columns go into the bounded record
buffer (recorder.py) when it is a point of the record, and every FMU steps from t_k to t_k + h.
Stretches without an event or an active modifier run in the C loop (stepping/cloop.py, _stepper.c),
which makes the same calls with the same values; the rest runs in Python here.
"""

from __future__ import annotations

import math
import time as _time
from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np

from freefloat.cosim.stepping import cloop as stepper_mod
from freefloat.cosim.stepping.instances import Instances, single_variable
from freefloat.cosim.stepping.pacing import Pacer
from freefloat.cosim.stepping.progress import Progress
from freefloat.errors import FmuCallError, FreeFloatError, ScenarioError

if TYPE_CHECKING:
    from freefloat.cosim.changes.modifiers import Changes
    from freefloat.cosim.loading.binding import BoundSystem
    from freefloat.cosim.loading.buffers import Buffers, Op
    from freefloat.cosim.recording.record import RunRecord
    from freefloat.cosim.recording.recorder import Recorder, Sums

#: Macro steps per call of the C loop (at 30 µs a step, 30 ms: the progress bar and Ctrl-C
#: stay responsive; the call itself costs about a microsecond).
STRETCH = 1000


class Stepping:
    """One run from t0 over n steps of h: its instances (`inst`, None once terminated), the
    current point `k`, its `recorder` (the recorded rows) and running `sums`; `pacer` when it
    follows the wall clock. `record` is the run's record as the master made it when the run
    started; `record_now` completes it with what the run did so far."""

    def __init__(self, system: BoundSystem, buffers: Buffers, changes: Changes, t0: float,
                 h: float, n: int, progress: bool | None, recorder: Recorder, sums: Sums,
                 record: RunRecord, pacer: Pacer | None = None) -> None:
        self.system, self.b, self.changes = system, buffers, changes
        self.order = list(system.components)
        self.t0, self.h, self.n, self.k = t0, h, n, 0
        self.recorder, self.sums, self.record, self.pacer = recorder, sums, record, pacer
        self.wall, self.failed, self.interrupted = 0.0, None, False
        self.bar = Progress(n, progress)
        self.inst: Instances | None = Instances(system)
        self.stepper: stepper_mod.Stepper | None = None
        self.parameters: dict[str, float] = {}

    @property
    def time(self) -> float:
        return self.t0 + self.k * self.h

    def start(self) -> None:
        """Instantiates, applies start values, initializes with the first propagation and
        records point 0 (after its events)."""
        try:
            self._start()
        except FreeFloatError as e:
            self.failed = str(e)
            raise

    def _start(self) -> None:
        inst, b = self.inst, self.b
        with np.errstate(over="ignore", invalid="ignore"):
            inst.instantiate(self.t0, self.t0 + self.n * self.h)
            if stepper_mod.available() and not inst.remote:  # isolated: the Python loop
                self.stepper = stepper_mod.Stepper(inst.calls, self.order, b.ops, b.y, b.u,
                                                   self.recorder, self.sums, self.t0, self.h)
            inst.apply_start_values()
            self.changes.apply_start(inst)
            inst.enter_initialization()
            self.propagate(self.t0)
            inst.exit_initialization()
            self.parameters = inst.parameter_values()
            self.changes.due(0, self.t0)
            self.point(0)

    def advance(self, k_end: int) -> None:
        """Macro steps up to point k_end; an error is kept (`failed`) and raised."""
        changes, bar, stepper, pacer = self.changes, self.bar, self.stepper, self.pacer
        stretch = STRETCH if pacer is None else pacer.stretch
        begin = _time.perf_counter()
        if pacer is not None:
            pacer.begin(self.k)
        try:
            with np.errstate(over="ignore", invalid="ignore"):
                while self.k < k_end:
                    k = self.k
                    # The C loop up to the point before the next event, in stretches short
                    # enough for the progress bar and Ctrl-C; with a modifier active, Python.
                    if stepper is not None and k + 1 < changes.next_k and not changes.active:
                        self._fast(min(k_end, changes.next_k - 1, k + stretch))
                    else:
                        self._step()
                    if pacer is not None:
                        pacer.wait(k, self.k)
                    bar.update(self.k, self.time)
        except FreeFloatError as e:
            self.failed = str(e)
            raise
        except KeyboardInterrupt:
            self.interrupted = True
            raise
        finally:
            self.wall += _time.perf_counter() - begin
        if self.k == self.n:
            bar.close()

    def _step(self) -> None:
        """One macro step in Python: from t_k to t_{k+1} = t0 + (k+1) h, never accumulated
        (§8), the events of point k+1, its propagation and its row."""
        k = self.k
        self.sums.commit()
        self.inst.do_step(self.t0 + k * self.h, self.h)
        k += 1
        t = self.t0 + k * self.h
        if k >= self.changes.next_k:
            self.changes.due(k, t)
        self.propagate(t)
        self.k = k
        self.sums.update(self.b.y)
        self.recorder.push(k, self.b.y, self.b.u)

    def _fast(self, k_end: int) -> None:
        """Macro steps to point k_end in the C loop, which makes _step's calls; a failed call
        raises the same error as there."""
        code, k, where, status = self.stepper.advance(self.k, k_end)
        self.k = k
        if code == stepper_mod.FULL:  # point k is done but the buffer had no room for it
            self.recorder.push(k, self.b.y, self.b.u)  # writes the buffer out first
            return
        if code == stepper_mod.OK:
            return
        inst, t = self.inst, self.t0 + (k + 1) * self.h
        if code == stepper_mod.DO_STEP:
            raise inst.status_error("fmi2DoStep", self.order[where], status,
                                    self.t0 + k * self.h)
        if code == stepper_mod.NOT_FINITE:
            self.check_finite(t)  # raises: it names the variable
            raise FreeFloatError(f"a non-finite output at t={t:.6g} s")  # not reached
        op = self.b.ops[where]
        if code == stepper_mod.SET:
            self.check_finite(t)  # an FMU refusing a NaN input: the error is its producer
        raise inst.status_error(f"fmi2{'GetReal' if code == stepper_mod.GET else 'SetReal'}",
                                op.comp, status, t, single_variable(op))

    def point(self, k: int) -> None:
        """Propagation of communication point k, its terms of the sums and its row."""
        self.propagate(self.t0 + k * self.h)
        self.sums.update(self.b.y)
        self.recorder.push(k, self.b.y, self.b.u)

    def propagate(self, t: float) -> None:
        """Gets and sets of one communication point, in schedule order."""
        inst, y = self.inst, self.b.y
        for op in self.b.ops:
            if op.kind == "get":
                inst.get_real(op, t)
            else:
                y.take(op.gather, out=op.values)
                if op.mods is not None:
                    transform(op)
                elif op.factor is not None:
                    op.values *= op.factor
                    op.values += op.offset
                try:
                    inst.set_real(op, t)
                except FmuCallError:
                    # An FMU refusing a NaN as input: the error is the FMU that returned it.
                    self.check_finite(t)
                    raise
        # One sum is cheaper than isfinite() on every value; it is non-finite whenever a value
        # is (or, for values near the largest double, on overflow: then the full check runs).
        if not math.isfinite(y.sum()):
            self.check_finite(t)

    def check_finite(self, t: float) -> None:
        """Raises naming the first non-finite value read (values not yet read at t are those
        of the previous point, which passed this check)."""
        y = self.b.y
        bad = np.flatnonzero(~np.isfinite(y))
        if bad.size:
            k = int(bad[0])
            comp, var = self.b.y_keys[k]
            raise FmuCallError(f"fmi2GetReal: component '{comp}' returned {y[k]} for "
                               f"'{var}' at t={t:.6g} s", call="fmi2GetReal", instance=comp,
                               variable=var, time=t)

    def terminate(self) -> None:
        """Terminates and frees the instances, then writes out the record and closes its
        files with the run's status; the rows stay. Raises only when a file cannot be
        written."""
        if self.inst is not None:
            self.stepper = None
            self.inst.free()
            self.inst = None
            if self.k < self.n:  # stopped early: end the progress bar's line
                self.bar.close()
            self.recorder.close(self.record_now())

    def status(self) -> str:
        """complete, error: <message>, interrupted, running (instances live) or stopped."""
        if self.failed is not None:
            return f"error: {self.failed}"
        if self.interrupted:
            return "interrupted"
        if self.k == self.n:
            return "complete"
        return "running" if self.inst is not None else "stopped"

    def record_now(self) -> RunRecord:
        """The run's record completed with the run so far (a new one: the run goes on)."""
        return replace(self.record, stop=self.t0 + self.k * self.h, steps=self.k,
                       parameters=dict(self.parameters), sums=self.sums.values(),
                       points=self.k + 1, wall_time=self.wall,
                       pacing=None if self.pacer is None else self.pacer.summary(),
                       status=self.status(), error=self.failed)

    def admit(self, needs: tuple[set[int], set[int], set[str]], where: str) -> None:
        """Raises when a streamed run's files lack a column a change needs (their columns
        are fixed when they are opened); in memory, the record takes the new columns."""
        rec = self.recorder
        y = sorted(needs[0] - set(rec.rec_y.tolist()))
        u = sorted(needs[1] - set(rec.rec_u.tolist()))
        if not rec.in_memory:
            free = sorted(needs[2] - {name for name, _ in rec.free})
            if y or u or free:
                name = (self.b.y_names[y[0]] if y else self.b.u_names[u[0]] if u else free[0])
                raise ScenarioError(
                    f"{where}: the streamed result has no column '{name}' (its columns are "
                    "fixed when the run starts): make the change a scenario event or before "
                    "initialize(), or record in memory")
        elif y or u:
            rec.widen(y, u)
            if self.stepper is not None:  # the C plan points into the buffer it replaced
                self.stepper.attach(rec)


def transform(op: Op) -> None:
    """The consumer's values of one set operation under active modifiers: output modifiers,
    the connection's transformation, then input modifiers."""
    v = op.values
    for j, om, _ in op.mods:
        if om is not None:
            v[j] = om.apply(v[j])
    if op.factor is not None:
        v *= op.factor
        v += op.offset
    for j, _, im in op.mods:
        if im is not None:
            v[j] = im.apply(v[j])
