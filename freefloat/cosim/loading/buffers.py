"""Stage 5 of loading a run: allocate what the stepping loop moves values through.

One vector y holds every Real output the schedule reads, one vector u every connected input
as its consumer gets it; each get or set of the schedule is an `Op` whose value-reference array
and value buffer (a view into y or u, shared with ctypes) are allocated once. The recorded
columns are chosen here too.
"""

from __future__ import annotations

import ctypes
import fnmatch
from dataclasses import dataclass
from typing import TYPE_CHECKING, Sequence

import numpy as np

from freefloat.cosim.loading import fmi3
from freefloat.errors import SspError

if TYPE_CHECKING:  # the earlier stages' types: this stage reads what they hand on
    from freefloat.cosim.loading.binding import BoundSystem
    from freefloat.cosim.loading.graph import Schedule


class Op:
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
        # An FMI 3.0 FMU's op: its variables' vrs (an array once) for nvr, n the values
        self.vr3: ctypes.Array | None = None
        self.nvr = self.n


@dataclass
class Buffers:
    """The value vectors of a run, their operations and names."""
    y: np.ndarray                          # every Real output read
    u: np.ndarray                          # every connected input, as its consumer gets it
    ops: list[Op]                          # in schedule order
    y_index: dict[tuple[str, str], int]    # (component, output) -> position in y
    u_index: dict[tuple[str, str], int]    # (component, input) -> position in u
    u_source: np.ndarray                   # y position feeding each u
    y_keys: list[tuple[str, str]]          # (component, variable) of each y position
    y_names: list[str]                     # 'component.variable' of each y position
    u_names: list[str]
    record_index: np.ndarray               # y positions of the recorded columns
    record_names: list[str]


def allocate(system: BoundSystem, schedule: Schedule,
             record: Sequence[str] | None = None) -> Buffers:
    """Stage 5: the vectors, operations and recorded columns of a scheduled system.

    Parameters:
        system: the bound system (stage 3).
        schedule: its transfer order (stage 4).
        record: outputs to record: names, prefixes or patterns (see `matches`); None: all.
    """
    comps = system.components
    y = np.zeros(sum(len(op.variables) for op in schedule.ops if op.kind == "get"))
    u = np.zeros(sum(len(op.variables) for op in schedule.ops if op.kind == "set"))
    index: dict[str, dict[tuple[str, str], int]] = {"get": {}, "set": {}}
    ops, pos = [], {"get": 0, "set": 0}
    for op in schedule.ops:
        vrs = [comps[op.component].variables[v].valueReference for v in op.variables]
        vec, p = (y if op.kind == "get" else u), pos[op.kind]
        ops.append(Op(op.kind, op.component, op.variables, vrs, vec[p:p + len(vrs)], p))
        elements = comps[op.component].elements
        if elements is not None:  # FMI 3.0: whole arrays by their own value references
            vr3 = elements.compress(vrs, f"{system.spec.ssd}: component '{op.component}'")
            ops[-1].vr3, ops[-1].nvr = fmi3.vr_array(vr3), len(vr3)
        index[op.kind].update({(op.component, v): p + k for k, v in enumerate(op.variables)})
        pos[op.kind] += len(vrs)
    y_index, u_index = index["get"], index["set"]
    u_source = _gather(system, ops, y_index, len(u))
    y_keys = sorted(y_index, key=y_index.get)
    y_names = [f"{c}.{v}" for c, v in y_keys]
    u_names = [f"{c}.{v}" for c, v in sorted(u_index, key=u_index.get)]
    rec_index, rec_names = _select(system, y_index, y_names, record)
    return Buffers(y, u, ops, y_index, u_index, u_source, y_keys, y_names, u_names,
                   rec_index, rec_names)


def _gather(system: BoundSystem, ops: list[Op], y_index: dict[tuple[str, str], int],
            n_u: int) -> np.ndarray:
    """Each set operation's sources in y and its connections' transformation (none where
    every one is the identity, so the loop skips the arithmetic); returns u's sources."""
    by_dst = {t.dst: t for t in system.transfers}
    u_source = np.zeros(n_u, dtype=np.intp)
    for op in ops:
        if op.kind == "set":
            ts = [by_dst[(op.comp, v)] for v in op.names]
            op.gather = np.array([y_index[t.src] for t in ts], dtype=np.intp)
            u_source[op.first:op.first + op.n] = op.gather
            f = np.array([t.factor for t in ts])
            o = np.array([t.offset for t in ts])
            if np.any(f != 1.0) or np.any(o != 0.0):
                op.factor, op.offset = f, o
    return u_source


def _select(system: BoundSystem, y_index: dict[tuple[str, str], int], y_names: list[str],
            record: Sequence[str] | None) -> tuple[np.ndarray, list[str]]:
    comps = system.components
    ordered = [f"{c}.{v.name}" for c in comps for v in comps[c].md.modelVariables
               if (c, v.name) in y_index]
    if record is not None:
        ordered = [n for n in ordered if any(matches(n, p) for p in record)]
        if not ordered:
            raise SspError(f"record patterns {list(record)} match no output of "
                           f"{system.spec.ssd}")
    pos_of = {n: i for i, n in enumerate(y_names)}
    return np.array([pos_of[n] for n in ordered], dtype=np.intp), ordered


def matches(name: str, pattern: str) -> bool:
    """'plant.q' matches the array plant.q[1..7], 'plant' or 'plant.ee' every variable below
    them; '*' and '?' are wildcards; '[' is literal."""
    return (name == pattern or name.startswith((pattern + "[", pattern + "."))
            or fnmatch.fnmatchcase(name, pattern.replace("[", "[[]")))
