"""Replacing components of a variant by users' FMUs (--replace NAME=FILE, DESIGN §16): the
compatibility check and the system description it hands on.

A step of the loading pipeline between stage 2 (ssp.read_system) and stage 3 (binding.bind),
on the model descriptions alone, before any binary is loaded. Every connector of the replaced
component is matched by name to a variable of the new FMU (causality, type, unit):

    the FMU has it, all agrees      ok
    its unit differs in scale       converted (SSP unit conversion on the connection)
    it declares no unit             assumed: taken in the connector's unit, with a notice
    an input it does not have       dropped: that connection goes, nothing else needs it
    an output it does not give      an error for each consumer left without a producer,
                                    unless the consumer reads none of its inputs (IDLE);
                                    with no consumer (e_p, e_o: recorded only) a notice
    wrong causality, type or unit   an error

Inputs of the new FMU that no connection feeds are listed with their start values; the
parameter sets bound to the component apply where the FMU has the names. The outcome is one
table (`Check.table`, what `freefloat check` prints); any error raises ReplaceError with it.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Mapping

import fmpy
from fmpy import read_model_description
from fmpy.model_description import ModelDescription, ModelVariable

from freefloat.cosim.loading import units
from freefloat.cosim.loading.binding import declared_unit
from freefloat.cosim.loading.ssp import Connector, UnitDef
from freefloat.errors import ReplaceError

if TYPE_CHECKING:
    from freefloat.cosim.loading.archive import OpenedFmu, OpenedVariant
    from freefloat.cosim.loading.ssp import ComponentSpec, SystemSpec

#: Consumers that read none of their inputs under a parameter value: component ->
#: (parameter, value as bound, why). An input of theirs left without a producer keeps its
#: start value and changes nothing (the adaptation with law 0 holds ahat = ahat0).
IDLE: dict[str, tuple[str, str, str]] = {
    "adaptation": ("law", "0", "law 0 (no adaptation) reads none of its inputs")}


NO_PRODUCER = "its consumer would have no producer"


@dataclass
class Row:
    """One line of the check: a port of the replaced component (or a summary)."""
    component: str
    port: str           # the variable's name in the component
    peer: str           # the other end of its connections ('' for none)
    needs: str          # input, output, parameter: what the variant needs of it
    unit: str           # the connector's unit ('' for none)
    status: str         # ok, converted, assumed, dropped, idle, not given, free, error
    detail: str = ""


@dataclass
class Check:
    """The outcome of replacing components in one variant."""
    variant: str
    files: dict[str, str]                      # component -> the user's FMU file
    rows: list[Row] = field(default_factory=list)
    #: arrays of another length in the FMU: (component, array, the FMU's, the variant's)
    sizes: list[tuple[str, str, int, int]] = field(default_factory=list)

    @property
    def errors(self) -> list[Row]:
        return [r for r in self.rows if r.status == "error"]

    def summary(self) -> str:
        """The errors on one line (array elements grouped): consumers left without a producer
        first, then each port that does not fit."""
        lost = [r for r in group(self.errors, by_unit=False)
                if r.detail.startswith(NO_PRODUCER)]
        parts = [self.lengths(comp) for comp in dict.fromkeys(c for c, *_ in self.sizes)]
        for comp in dict.fromkeys(r.component for r in lost):
            rows = [r for r in lost if r.component == comp]
            ports = list(dict.fromkeys(r.port for r in rows))
            parts.append(f"{', '.join(r.peer for r in rows)} would have no producer "
                         f"({Path(self.files[comp]).name} gives no {', '.join(ports)})")
        parts += [f"{r.component}.{r.port}: {r.detail}" for r in group(self.errors)
                  if not r.detail.startswith(NO_PRODUCER)]
        return "; ".join(parts)

    def lengths(self, comp: str) -> str:
        """The arrays a component's FMU has with another length than the variant's, and the
        joint counts they mean when q is one of them."""
        arrays = [(a, got, need) for c, a, got, need in self.sizes if c == comp]
        text = f"{Path(self.files[comp]).name} has " + ", ".join(
            f"{a}[1..{got}]" for a, got, _ in arrays) + " where the variant has " + \
            ", ".join(f"{a}[1..{need}]" for a, _, need in arrays)
        joints = next(((got, need) for a, got, need in arrays if a == "q"), None)
        if joints is not None:
            text += f" (an FMU for {joints[0]} joints in a system of {joints[1]})"
        return text

    def table(self) -> str:
        """The check as an aligned text table, array elements grouped."""
        head = ("component", "port", "connected to", "needs", "unit", "result")
        lines = [(r.component, r.port, r.peer, r.needs, r.unit,
                  r.status + (f": {r.detail}" if r.detail else "")) for r in group(self.rows)]
        width = [max(len(x[i]) for x in [head, *lines]) for i in range(5)]
        out = [f"{self.variant}: " + ", ".join(f"{c} = {Path(f).name}"
                                               for c, f in self.files.items())]
        for x in [head, *lines]:
            out.append("  ".join(s.ljust(w) for s, w in zip(x, width)) + "  " + x[5])
        n = len([r for r in group(self.rows) if r.status == "error"])  # as the table shows
        if self.sizes:
            out += [self.lengths(c) for c in dict.fromkeys(c for c, *_ in self.sizes)]
        out.append(f"{n} error{'s' if n != 1 else ''}" if n else "compatible")
        return "\n".join(out) + "\n"


def read_fmu(opened: OpenedFmu, component: str) -> ModelDescription:
    """The model description of a user's FMU, refused with the reason when the master cannot
    run it: not FMI 2.0, Model Exchange only, or no binary for this platform."""
    what = f"--replace {component}={opened.source}"
    try:
        md = read_model_description(str(opened.unzipdir), validate=True)
    except Exception as e:  # fmpy: schema or consistency problems, one message
        raise ReplaceError(f"{what}: not a valid model description: "
                           + " ".join(str(e).split())) from None
    if md.fmiVersion != "2.0":
        raise ReplaceError(f"{what}: an FMI {md.fmiVersion} FMU; --replace takes FMI 2.0 FMUs")
    if md.coSimulation is None:
        kind = "a Model Exchange FMU only" if md.modelExchange is not None else "no FMU type"
        raise ReplaceError(f"{what}: {kind}; the master runs Co-Simulation FMUs (export it "
                           "for co-simulation, with its own solver)")
    if fmpy.platform not in opened.platforms:
        has = ", ".join(opened.platforms) or "no platform (a source-only FMU)"
        raise ReplaceError(f"{what}: binaries for {has} only, none for {fmpy.platform}")
    return md


def replace_components(opened: OpenedVariant, spec: SystemSpec,
                       fmus: Mapping[str, OpenedFmu],
                       mds: Mapping[str, ModelDescription]) -> tuple[SystemSpec, Check]:
    """The variant's system with each named component taken by the user's FMU; raises
    ReplaceError (with the check) when a port does not fit.

    Parameters:
        opened: stage 1's variant; its FMUs are replaced by `fmus` for binding to read.
        spec: stage 2's system description.
        fmus: component -> the user's FMU opened by archive.open_user_fmu.
        mds: component -> its model description (read_fmu).
    """
    new, check = check_variant(spec, fmus, mds)
    if check.errors:
        raise ReplaceError(check.summary(), check)
    opened.fmus.update(fmus)
    return new, check


def check_variant(spec: SystemSpec, fmus: Mapping[str, OpenedFmu],
                  mds: Mapping[str, ModelDescription]) -> tuple[SystemSpec, Check]:
    """The check of the replacements in one variant, and its system with them (meaningful only
    when the check has no error)."""
    for name in fmus:
        if name not in spec.components:
            raise ReplaceError(f"--replace {name}=...: {spec.ssd} has no component '{name}' "
                               f"(components: {', '.join(spec.components)})")
    check = Check(spec.ssd.removesuffix(".ssd"), {c: f.source for c, f in fmus.items()})
    comps = dict(spec.components)
    dropped: set[tuple[str, str]] = set()
    for name, md in mds.items():
        comps[name] = _component(spec, comps[name], fmus[name], md, check, dropped)
        check.sizes += _lengths(name, spec.components[name].connectors, md)
    conns = [c for c in spec.connections if c.start not in dropped and c.end not in dropped]
    for name, md in mds.items():
        fed = {c.end[1] for c in conns if c.end[0] == name} | \
            {c.start[1] for c in conns if c.start[0] == name}
        for v in md.modelVariables:
            if v.causality == "input" and v.name not in fed:
                check.rows.append(Row(name, v.name, "", "", declared_unit(v) or "", "free",
                                      f"unconnected, start {v.start if v.start else 0}"))
    return replace(spec, components=comps, connections=conns), check


def _lengths(comp: str, connectors: Mapping[str, Connector], md: ModelDescription
             ) -> list[tuple[str, str, int, int]]:
    """The arrays (name[i] connectors) the FMU has with another number of elements."""
    def sizes(names) -> dict[str, int]:
        out: dict[str, int] = {}
        for n in names:
            if m := _ELEMENT.match(n):
                out[m.group(1)] = max(out.get(m.group(1), 0), int(m.group(2)))
        return out
    need, got = sizes(connectors), sizes(v.name for v in md.modelVariables)
    return [(comp, a, got[a], n) for a, n in need.items() if got.get(a, n) != n]


def _peers(spec: SystemSpec, end: tuple[str, str]) -> list[tuple[str, str]]:
    return [c.end if c.start == end else c.start for c in spec.connections
            if end in (c.start, c.end)]


def _component(spec: SystemSpec, comp: ComponentSpec, fmu: OpenedFmu, md: ModelDescription,
               check: Check, dropped: set) -> ComponentSpec:
    """The component's connectors and parameters for the new FMU; its rows into the check."""
    variables = {v.name: v for v in md.modelVariables}
    connectors = {}
    for con in comp.connectors.values():
        peers = _peers(spec, (comp.name, con.name))
        row = Row(comp.name, con.name, ", ".join(f"{c}.{v}" for c, v in peers), con.kind,
                  con.unit.name if con.unit else "", "ok")
        var = variables.get(con.name)
        if var is None:
            _absent(spec, check, row, peers, md)
            dropped.add((comp.name, con.name))
            continue
        con = _match(md, var, con, row)
        check.rows.append(row)
        connectors[con.name] = con
    params = _parameters(comp, variables, check)
    return replace(comp, source=fmu.source, connectors=connectors, parameters=params)


def _absent(spec: SystemSpec, check: Check, row: Row, peers: list, md: ModelDescription
            ) -> None:
    """Rows of a connector the new FMU has no variable for."""
    if row.needs != "output":
        row.status, row.detail = "dropped", "the FMU has no such variable"
        check.rows.append(row)
        return
    if not peers:
        row.status, row.detail = "not given", "nothing consumes it"
        check.rows.append(row)
        return
    for c, v in peers:
        r = replace(row, peer=f"{c}.{v}")
        idle = IDLE.get(c)
        if c in check.files:  # a consumer replaced too: its own rows say what it takes
            r.status, r.detail = "dropped", f"{c} is replaced as well"
        elif idle and _bound(spec, c, idle[0]) == idle[1]:
            r.status, r.detail = "idle", f"{c}.{v} keeps its start value: {c} {idle[2]}"
        else:
            r.status, r.detail = "error", f"{NO_PRODUCER}: the FMU does not give it"
        check.rows.append(r)


def _bound(spec: SystemSpec, comp: str, name: str) -> str | None:
    """The value a variant's parameter sets give a component's parameter (the last wins)."""
    values = [p.value for p in spec.components[comp].parameters if p.name == name] \
        if comp in spec.components else []
    return values[-1].strip() if values else None


_CAUSALITY = {"input": {"input"}, "output": {"output"}, "inout": {"input", "output"},
              "parameter": {"parameter"}, "calculatedParameter": {"calculatedParameter"}}


def _match(md: ModelDescription, var: ModelVariable, con: Connector, row: Row) -> Connector:
    """Checks one variable against its connector; the connector the new FMU gets."""
    if var.causality not in _CAUSALITY.get(con.kind, set()):
        row.status, row.detail = "error", f"causality '{var.causality}' where the variant " \
            f"needs {con.kind}"
        return con
    if (con.type or "Real") != var.type:
        row.status, row.detail = "error", f"type {var.type} where the variant needs " \
            f"{con.type or 'Real'}"
        return con
    name = declared_unit(var)
    if var.type != "Real" or con.unit is None:
        return con
    if name is None:  # none declared: dimensionless in FMI, the connector's unit here
        if not units.is_dimensionless(units.from_base(con.unit.name, con.unit.base)):
            row.status, row.detail = "assumed", f"declares no unit: taken in '{con.unit.name}'"
        return con
    defined = next((u for u in md.unitDefinitions if u.name == name), None)
    fmu = UnitDef(name, defined.baseUnit if defined is not None else None)
    a, b = units.from_base(fmu.name, fmu.base), units.from_base(con.unit.name, con.unit.base)
    if units.equivalent(a, b):
        return replace(con, unit=fmu)
    if units.compatible(a, b):
        f, o = units.conversion(a, b)
        row.status = "converted"
        row.detail = f"'{name}' -> '{con.unit.name}': x {f:g}" + (f" + {o:g}" if o else "")
        return replace(con, unit=fmu)
    why = "" if defined is not None else " (the FMU does not define it)"
    row.status, row.detail = "error", f"unit '{name}'{why} where the variant has " \
        f"'{con.unit.name}'"
    return con


def _parameters(comp: ComponentSpec, variables: dict[str, ModelVariable], check: Check
                ) -> list:
    """The bound parameter values the new FMU takes: those whose name it has, settable, of
    the same type; a value given in a unit the FMU leaves undeclared is taken as it is."""
    kept, skipped = [], []
    for p in comp.parameters:
        var = variables.get(p.name)
        if (var is None or var.variability == "constant"
                or var.causality not in ("parameter", "input")
                or (p.type != var.type and {p.type, var.type} != {"Integer", "Enumeration"})):
            skipped.append(p.name)
            continue
        kept.append(replace(p, unit=None) if p.unit is not None and not declared_unit(var)
                    else p)
    if comp.parameters:
        detail = f"{len(kept)} of {len(comp.parameters)} bound values apply"
        if skipped:
            names = group_names(list(dict.fromkeys(skipped)))
            detail += f"; not in the FMU: {', '.join(names[:6])}" + \
                (f" and {len(names) - 6} more" if len(names) > 6 else "")
        check.rows.append(Row(comp.name, "(parameters)", "", "parameter", "", "ok", detail))
    return kept


_ELEMENT = re.compile(r"^(.*)\[(\d+)\]$")


def group_names(names: list[str]) -> list[str]:
    """'q[1]', ..., 'q[7]' -> 'q[1..7]' for runs of consecutive elements."""
    out: list[str] = []
    runs: list[tuple[str, int, int]] = []
    for n in names:
        m = _ELEMENT.match(n)
        if m and runs and runs[-1][0] == m.group(1) and runs[-1][2] + 1 == int(m.group(2)):
            runs[-1] = (runs[-1][0], runs[-1][1], int(m.group(2)))
        elif m:
            runs.append((m.group(1), int(m.group(2)), int(m.group(2))))
        else:
            runs.append((n, -1, -1))
    for base, a, b in runs:
        out.append(base if a < 0 else f"{base}[{a}]" if a == b else f"{base}[{a}..{b}]")
    return out


def _key(row: Row, by_unit: bool = True) -> tuple:
    """What elements of one array must share to be one row: all but their index (and their
    unit, unless by_unit)."""
    peers = tuple(_ELEMENT.sub(r"\1", p) for p in row.peer.split(", "))
    detail = re.sub(r"\[\d+\]", "[]", row.detail)
    return (row.component, _ELEMENT.sub(r"\1", row.port), peers, row.needs,
            row.unit if by_unit else "", row.status, detail)


def _span(a: str, b: str) -> str:
    """'q[1]', 'q[7]' -> 'q[1..7]'."""
    ma, mb = _ELEMENT.match(a), _ELEMENT.match(b)
    return f"{ma.group(1)}[{ma.group(2)}..{mb.group(2)}]" if ma and mb else a


def group(rows: list[Row], by_unit: bool = True) -> list[Row]:
    """Consecutive rows of one array's elements (same everything but the index) as one."""
    out: list[Row] = []
    block: list[Row] = []

    def flush() -> None:
        if not block:
            return
        if len(block) == 1:
            out.append(block[0])
        else:
            first, last = block[0], block[-1]
            peer = ", ".join(_span(a, b) for a, b in zip(first.peer.split(", "),
                                                         last.peer.split(", ")))
            detail = re.sub(r"([\w.]+)\[\d+\]", r"\1", first.detail)
            out.append(replace(first, port=_span(first.port, last.port), peer=peer,
                               detail=detail))
        block.clear()

    for r in rows:
        m = _ELEMENT.match(r.port)
        if block and m and _key(block[-1], by_unit) == _key(r, by_unit) and \
                int(_ELEMENT.match(block[-1].port).group(2)) + 1 == int(m.group(2)):
            block.append(r)
            continue
        flush()
        if m:
            block.append(r)
        else:
            out.append(r)
    flush()
    return out
