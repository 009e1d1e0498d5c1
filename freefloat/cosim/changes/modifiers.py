"""What a scripted change acts on, and how: libcosim's manipulator actions on the master's
value transfer (DESIGN §8).

A target is one 'component.variable' of the system:

- a connected Real output: a modifier changes what every consumer of it sees (before the
  connection's unit conversion and LinearTransformation); the output's own column keeps the
  producer's value;
- a connected input: a modifier changes what this consumer sees (after the transformation);
- a free variable, an input without a connection or a parameter: `override` sets it in the
  FMU, `bias` sets it to its start value plus the bias, `reset` restores its start value.
  After initialization only tunable parameters may change (FMI 2.0 §4.2.4).

Actions (libcosim's `override`, `bias`, `reset`): a new modifier on a variable replaces the
one before; `reset` removes it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Callable, Protocol

from fmpy.model_description import ModelVariable

from freefloat.cosim.loading.binding import component_of, start_value
from freefloat.errors import ScenarioError

ACTIONS = ("override", "bias", "reset")
TYPES = ("Real", "Integer", "Enumeration", "Boolean")


@dataclass
class Target:
    name: str                   # 'component.variable'
    component: str
    variable: ModelVariable
    kind: str                   # 'output', 'input' or 'free'
    index: int | None = None    # position in the master's y (output) or u (input) vector

    @property
    def type(self) -> str:
        return self.variable.type


@dataclass(frozen=True)
class Modifier:
    action: str                 # 'override' or 'bias'
    value: float | int | bool

    def apply(self, x: float) -> float:
        return self.value if self.action == "override" else x + self.value


def checked(target: Target, action: str, value: object, where: str, initialized: bool
            ) -> float | int | bool | None:
    """The action's value in the target's type (None for reset); raises when the action
    cannot apply: an unknown action, bias on a Boolean, a value of the wrong type, a
    parameter that is not tunable once initialized."""
    check_action(target, action, where)
    v = None if action == "reset" else typed_value(target, value, where)
    var = target.variable
    if initialized and var.causality == "parameter" and var.variability != "tunable":
        raise ScenarioError(f"{where}: parameter '{var.name}' of component "
                            f"'{target.component}' is {var.variability}, not tunable: it can "
                            "only be set before initialization")
    return v


def check_action(target: Target, action: str, where: str) -> None:
    """Raises on an unknown action or a bias on a Boolean."""
    if action not in ACTIONS:
        raise ScenarioError(f"{where}: action '{action}' is not one of "
                            f"{', '.join(ACTIONS)}")
    if action == "bias" and target.type == "Boolean":
        raise ScenarioError(f"{where}: 'bias' does not apply to the Boolean variable "
                            f"'{target.name}' (use override)")


def typed_value(target: Target, value: object, where: str) -> float | int | bool:
    """The value converted to the target's type; raises on a value of the wrong type (a
    string, a fraction for an Integer, a number for a Boolean)."""
    typ = target.type
    ok = False
    if typ == "Real":
        ok = isinstance(value, (int, float)) and not isinstance(value, bool) \
            and math.isfinite(value)
        result: float | int | bool = float(value) if ok else 0.0
    elif typ in ("Integer", "Enumeration"):
        ok = isinstance(value, int) and not isinstance(value, bool)
        result = int(value) if ok else 0
    else:
        ok = isinstance(value, bool)
        result = bool(value)
    if not ok:
        raise ScenarioError(f"{where}: value {value!r} is not a valid {typ} value for "
                            f"'{target.name}'")
    return result


def resolve(components: dict, outputs: dict[tuple[str, str], int],
            inputs: dict[tuple[str, str], int], consumed: set[tuple[str, str]],
            component: str, name: str, where: str, for_get: bool = False) -> Target:
    """The target 'component.name' of a system.

    Parameters:
        components: the bound components (binding.FmuComponent by name).
        outputs: (component, output) -> position in y, for every Real output read.
        inputs: (component, input) -> position in u, for every connected input.
        consumed: the outputs that feed at least one input.
        component, name: the component and its variable.
        where: the place for messages.
        for_get: any variable (to read it), not only what can be changed.
    """
    if component not in components:
        raise ScenarioError(f"{where}: no component '{component}' (components: "
                            f"{', '.join(components)})")
    comp = components[component]
    try:
        var = comp.variable(name, where)
    except Exception as e:  # ParameterError with a 'did you mean'
        raise ScenarioError(str(e)) from None
    full = f"{component}.{name}"
    key = (component, name)
    if for_get:
        kind = "output" if key in outputs else "input" if key in inputs else "free"
        return Target(full, component, var, kind, outputs.get(key, inputs.get(key)))
    if var.type not in TYPES:
        raise ScenarioError(f"{where}: '{full}' is a {var.type} variable; scenarios change "
                            "Real, Integer and Boolean variables")
    if var.causality == "output":
        if key not in consumed:
            raise ScenarioError(f"{where}: output '{full}' feeds no input: a modifier on it "
                                "would change nothing")
        return Target(full, component, var, "output", outputs[key])
    if var.causality == "input" and key in inputs:
        return Target(full, component, var, "input", inputs[key])
    if var.causality in ("input", "parameter") and var.variability != "constant":
        return Target(full, component, var, "free")
    raise ScenarioError(f"{where}: '{full}' (causality '{var.causality}', variability "
                        f"'{var.variability}') cannot be changed; only inputs, tunable "
                        "parameters and connected outputs can")


@dataclass
class _Free:
    """A free variable that was changed: its start value and the values it took."""
    target: Target
    base: float | int | bool
    pending: float | int | bool | None = None    # set before initialization
    log: dict[int, float | int | bool] = field(default_factory=dict)  # point k -> value


@dataclass
class _Event:
    k: int
    target: Target
    action: str
    value: float | int | bool | None
    where: str


class Running(Protocol):
    """What a change reads of the running run (stepping.loop.Stepping is one): its instances,
    its communication point and time, and `admit`, the record's check of the columns a change
    between steps shows (needs: y positions, u positions, free variables)."""
    inst: Any
    k: int
    time: float

    def admit(self, needs: tuple[set[int], set[int], set[str]], where: str) -> None: ...


class Changes:
    """The modifiers and free-variable changes of one master, and the scenario's events.

    Parameters:
        system: the bound system (binding.BoundSystem).
        buffers: its value vectors and operations (buffers.Buffers).
        now: () -> the running run, or None before initialization (changes then become start
            values).
    """

    def __init__(self, system, buffers, now: Callable[[], Running | None]) -> None:
        self.system, self.b, self.now = system, buffers, now
        self.out_mods: dict[int, Modifier] = {}   # y position -> modifier
        self.in_mods: dict[int, Modifier] = {}    # u position -> modifier
        self.free: dict[str, _Free] = {}
        self.shown_y: set[int] = set()            # producer columns to show in the result
        self.shown_u: set[int] = set()            # consumer columns to show
        self.events: list[_Event] = []
        self.next_k = math.inf                    # point of the next event
        consumers: dict[int, list[int]] = {}
        for p, src in enumerate(buffers.u_source):
            consumers.setdefault(int(src), []).append(p)
        self.consumers = consumers
        self.set_ops = [op for op in buffers.ops if op.kind == "set"]
        self.u_op = {p: op for op in self.set_ops for p in range(op.first, op.first + op.n)}

    def target(self, name: str, where: str, for_get: bool = False) -> Target:
        comps = self.system.components
        comp = component_of(comps, name) or name.partition(".")[0]
        return resolve(comps, self.b.y_index, self.b.u_index, set(self.consumers_keys()),
                       comp, name[len(comp) + 1:], where, for_get)

    @property
    def active(self) -> bool:
        """A modifier acts on some input (the C stepping loop does not apply modifiers)."""
        return any(op.mods is not None for op in self.set_ops)

    def consumers_keys(self) -> list[tuple[str, str]]:
        return [self.b.y_keys[i] for i in self.consumers]

    def _where(self, action: str, name: str) -> str:
        now = self.now()
        if now is None:
            return f"{action} {name} (before initialization)"
        return f"{action} {name} at t={now.time:g} s"

    def act(self, name: str, action: str, value: object) -> None:
        """One action now (at the current point, or as a start before initialization)."""
        where = self._where(action, name)
        target = self.target(name, where)
        now = self.now()
        v = checked(target, action, value, where, now is not None)
        if now is not None:
            now.admit(self.needs(target), where)
        self._apply(target, action, v, None if now is None else now.k)

    def needs(self, target: Target) -> tuple[set[int], set[int], set[str]]:
        """The result columns a change of target shows: y positions, u positions and free
        variables."""
        if target.kind == "output":
            return {target.index}, set(self.consumers[target.index]), set()
        if target.kind == "input":
            return set(), {target.index}, set()
        return set(), set(), {target.name}

    def _apply(self, target: Target, action: str, value, k: int | None) -> None:
        mod = None if action == "reset" else Modifier(action, value)
        if target.kind == "free":
            self._free(target, mod, k)
            return
        mods = self.out_mods if target.kind == "output" else self.in_mods
        if mod is None:
            mods.pop(target.index, None)
        else:
            mods[target.index] = mod
        affected = self.consumers[target.index] if target.kind == "output" else [target.index]
        if target.kind == "output":
            self.shown_y.add(target.index)
        self.shown_u.update(affected)
        self.refresh(affected)

    def _free(self, target: Target, mod: Modifier | None, k: int | None) -> None:
        state = self.free.get(target.name)
        if state is None:
            comp = self.system.components[target.component]
            state = self.free[target.name] = _Free(target, start_value(comp, target.variable))
        value = state.base if mod is None else mod.apply(state.base)
        if k is None:  # before initialization: a start value, like --set
            state.pending = None if mod is None else value
            return
        state.log.setdefault(0, state.base)
        now = self.now()
        now.inst.set_value(target.component, target.variable, value, now.time)
        state.log[k] = value

    def refresh(self, positions: list[int]) -> None:
        """Rebuilds the active-modifier list of the set operations holding these inputs."""
        u_source = self.b.u_source
        for op in {id(self.u_op[p]): self.u_op[p] for p in positions}.values():
            mods = []
            for j in range(op.n):
                p = op.first + j
                om, im = self.out_mods.get(int(u_source[p])), self.in_mods.get(p)
                if om is not None or im is not None:
                    mods.append((j, om, im))
            op.mods = mods or None

    def apply_start(self, inst) -> None:
        """Free variables set before initialization, as start values."""
        for state in self.free.values():
            if state.pending is not None:
                t = state.target
                inst.set_value(t.component, t.variable, state.pending, inst.t0)

    def schedule(self, scenario, t0: float, h: float, n: int) -> None:
        """Resets the record of changes for a new run and resolves the scenario's events to
        communication points (the first point at or after each event's time)."""
        self.shown_y = set(self.out_mods)
        self.shown_u = {p for i in self.out_mods for p in self.consumers[i]} | set(self.in_mods)
        self.free = {k: _Free(s.target, s.base, s.pending, {} if s.pending is None
                              else {0: s.pending})
                     for k, s in self.free.items() if s.pending is not None}
        self.events = [] if scenario is None else self._resolve(scenario, h, n)
        self.next_k = self.events[0].k if self.events else math.inf

    def _resolve(self, scenario, h: float, n: int) -> list[_Event]:
        events = []
        for e in scenario.events:
            target = self.target(f"{e.model}.{e.variable}", e.where)
            value = checked(target, e.action, e.value, e.where, True)
            k = math.ceil(e.time / h - 1e-9)  # libcosim: the first step at or after it
            if e.time < 0 or k > n:
                raise ScenarioError(f"{e.where}: time {e.time:g} s is outside the run (0 to "
                                    f"{n * h:g} s from its start)")
            events.append(_Event(k, target, e.action, value, e.where))
        events.sort(key=lambda ev: ev.k)  # stable: the file's order within one point
        return events

    def due(self, k: int, t: float) -> None:
        """Applies the events of communication point k, before its propagation."""
        while self.events and self.events[0].k <= k:
            e = self.events.pop(0)
            self._apply(e.target, e.action, e.value, k)
        self.next_k = self.events[0].k if self.events else math.inf

    def clear(self) -> None:
        """Ends the run's modifiers (the record stays for result())."""
        positions = list(self.u_op)
        self.out_mods.clear()
        self.in_mods.clear()
        self.refresh(positions)
        for state in self.free.values():
            state.pending = None
        self.events, self.next_k = [], math.inf
