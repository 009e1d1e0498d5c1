"""The order of value transfers at a communication point, from declared direct feedthrough.

Each FMU output either depends on none of the FMU's connected inputs (its value after doStep
is final), or directly on some of them (FMI 2.0 ModelStructure/Outputs dependencies): then it
can only be read after those inputs were set at the same communication point. Levels:

    L(output) = 0                                   without feedthrough from connected inputs
    L(output) = 1 + max L(source of i), i in deps   otherwise

Stage s sets the inputs that some level-s output depends on, then gets the level-s outputs;
inputs nothing reads before doStep are set last, together in one call per FMU. An FMU's
level-s outputs that nothing needs before its next get are read with that get (one update of
its outputs fewer), and an input is set at the first read of an output depending on it
(`_read_stages`). A cycle in this graph is an algebraic loop, which a master without
iteration cannot solve: reported.

Stage 4 of loading a run (`schedule_system`): the bound system's transfer order.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from freefloat.errors import AlgebraicLoopError, SspError

if TYPE_CHECKING:  # stage 3's type: this stage reads what it hands on
    from freefloat.cosim.loading.binding import BoundSystem

INF = float("inf")


@dataclass
class Op:
    kind: str              # "get" or "set"
    component: str
    variables: list[str]


@dataclass
class Schedule:
    ops: list[Op]
    levels: dict[tuple[str, str], int] = field(default_factory=dict)  # output -> level

    def describe(self) -> str:
        return "; ".join(f"{op.kind} {op.component}[{len(op.variables)}]" for op in self.ops)


@dataclass
class Link:
    src: tuple[str, str]   # (component, output)
    dst: tuple[str, str]   # (component, input)


def schedule_system(system: BoundSystem) -> Schedule:
    """Stage 4: the transfer order of a bound system, from its FMUs' declared feedthrough.
    Only Real outputs can be connected (one getReal per FMU and stage moves them)."""
    comps = system.components
    order = list(comps)
    outputs = {c: [v.name for v in comps[c].md.modelVariables
                   if v.causality == "output" and v.type == "Real"] for c in order}
    for t in system.transfers:
        if t.src[1] not in outputs[t.src[0]]:
            raise SspError(f"{system.spec.ssd}: connection from {t.src[0]}.{t.src[1]}: "
                           "only Real outputs can be connected")
    deps = {c: comps[c].dependencies() for c in order}
    links = [Link(t.src, t.dst) for t in system.transfers]
    return build_schedule(order, outputs, deps, links)


def build_schedule(components: list[str], outputs: dict[str, list[str]],
                   dependencies: dict[str, dict[str, set[str] | None]],
                   links: list[Link]) -> Schedule:
    """Orders gets and sets at a communication point.

    Parameters:
        components: component names, in the order used for ties.
        outputs: per component, the outputs to read at every communication point.
        dependencies: per component and output, the inputs it depends on directly
            (None: not declared, i.e. all inputs, as FMI 2.0 prescribes).
        links: the connections, output -> input.
    """
    source = {l.dst: l.src for l in links}
    connected = {c: [i for (cc, i) in source if cc == c] for c in components}
    deps = {}
    for c in components:
        for o in outputs[c]:
            d = dependencies.get(c, {}).get(o)
            ins = connected[c] if d is None else [i for i in connected[c] if i in d]
            deps[(c, o)] = ins
    missing = [l.src for l in links if l.src not in deps]
    if missing:
        raise ValueError(f"link sources not among the outputs read: {missing[:3]}")
    levels = _levels(deps, source)
    read = _read_stages(components, outputs, deps, source, levels)
    return Schedule(_ops(components, outputs, deps, source, levels, read, connected), levels)


def _levels(deps: dict[tuple[str, str], list[str]], source: dict[tuple[str, str],
            tuple[str, str]]) -> dict[tuple[str, str], int]:
    levels: dict[tuple[str, str], int] = {}
    on_path: list[tuple[str, str]] = []
    via: list[str] = []  # via[k]: the input of on_path[k] through which the search goes on

    def visit(node: tuple[str, str]) -> int:
        if node in levels:
            return levels[node]
        if node in on_path:
            k = on_path.index(node)
            raise AlgebraicLoopError(_loop_message(on_path[k:], via[k:]))
        on_path.append(node)
        comp = node[0]
        level = 0
        for i in deps.get(node, []):
            via.append(i)
            level = max(level, 1 + visit(source[(comp, i)]))
            via.pop()
        on_path.pop()
        levels[node] = level
        return level

    for node in list(deps):
        visit(node)
    return levels


def _loop_message(cycle: list[tuple[str, str]], inputs: list[str]) -> str:
    # cycle[k] depends directly on its input inputs[k], which cycle[k + 1] (cyclically) feeds.
    n = len(cycle)
    flow = []
    for k in range(n, 0, -1):
        src, dst = cycle[k % n], cycle[k - 1]
        flow.append(f"{src[0]}.{src[1]} -> {dst[0]}.{inputs[k - 1]}")
    return ("algebraic loop through direct feedthrough (FMI ModelStructure): "
            + ", ".join(flow) + "; a master without iteration cannot solve it")


def _need(deps: dict[tuple[str, str], list[str]], read: dict[tuple[str, str], int],
          inputs: list[tuple[str, str]]) -> dict[tuple[str, str], float]:
    """The stage at which each input is set: the first stage at which an output depending on
    it is read (INF: none does; it is set with a later set of its FMU, or last)."""
    need: dict[tuple[str, str], float] = {key: INF for key in inputs}
    for (c, o), ins in deps.items():
        for i in ins:
            need[(c, i)] = min(need[(c, i)], read[(c, o)])
    return need


def _read_stages(components: list[str], outputs: dict[str, list[str]],
                 deps: dict[tuple[str, str], list[str]],
                 source: dict[tuple[str, str], tuple[str, str]],
                 levels: dict[tuple[str, str], int]) -> dict[tuple[str, str], int]:
    """The stage at which each output is read: its level, or the stage of its FMU's next get
    where every output read with it may wait that long (no input it feeds is set before).
    A get after a set makes the FMU compute its outputs again: a controller whose position
    errors are level 1 and its command level 3 (a trajectory feeding through from a third FMU)
    is read once, at stage 3, with the same values (an output depends on no input set between
    its level and its read, or it would have a higher level). Its inputs are then set at stage
    3 too, so the trajectory's outputs it reads may wait in turn: repeated until nothing
    moves (each pass only moves reads later, and no read goes past the last level)."""
    read = dict(levels)
    moved = True
    while moved:
        moved = False
        need = _need(deps, read, list(source))
        deadline: dict[tuple[str, str], float] = {}  # the last stage an output may be read at
        for dst, src in source.items():
            deadline[src] = min(deadline.get(src, INF), need[dst] - 1)
        for c in components:
            stages = sorted({read[(c, o)] for o in outputs[c]}, reverse=True)
            later = stages[0] if stages else 0  # the next get of c still made, going down
            for s in stages[1:]:
                here = [o for o in outputs[c] if read[(c, o)] == s]
                if all(deadline.get((c, o), INF) >= later for o in here):
                    read.update({(c, o): later for o in here})
                    moved = True
                else:
                    later = s
    return read


def _ops(components: list[str], outputs: dict[str, list[str]],
         deps: dict[tuple[str, str], list[str]], source: dict[tuple[str, str], tuple[str, str]],
         levels: dict[tuple[str, str], int], read: dict[tuple[str, str], int],
         connected: dict[str, list[str]]) -> list[Op]:
    need = _need(deps, read, [(c, i) for c in components for i in connected[c]])
    top = max([0] + list(levels.values()))
    done: set[tuple[str, str]] = set()
    ops: list[Op] = []
    for s in range(top + 1):
        for c in components:
            now = [i for i in connected[c] if need[(c, i)] == s]
            if now:  # also pass the deferred inputs that are ready, saving a call later
                now += [i for i in connected[c] if need[(c, i)] == INF
                        and read[source[(c, i)]] < s and (c, i) not in done]
                done.update((c, i) for i in now)
                ops.append(Op("set", c, sorted(now, key=connected[c].index)))
        for c in components:
            got = [o for o in outputs[c] if read.get((c, o), 0) == s]
            if got:
                ops.append(Op("get", c, got))
    for c in components:
        rest = [i for i in connected[c] if (c, i) not in done]
        if rest:
            ops.append(Op("set", c, rest))
    return ops
