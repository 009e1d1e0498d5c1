"""Stage 3 of loading a run: bind the system description to its FMUs: variables, units
(units.py is this stage's arithmetic), transfers and parameter values.

Everything here is checked before any FMU is loaded, so a wrong archive fails in a second
with a one-line message naming the file, the component and the variable.
"""

from __future__ import annotations

import difflib
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Mapping, Sequence

from fmpy import read_model_description
from fmpy.model_description import ModelDescription, ModelVariable

from freefloat.cosim.loading import fmi3, modes, units
from freefloat.errors import ParameterError, SspError, UnitError

if TYPE_CHECKING:  # the earlier stages' types: this stage reads what they hand on
    from freefloat.cosim.loading.archive import OpenedVariant
    from freefloat.cosim.loading.ssp import Connector, ParameterValue, SystemSpec, UnitDef


@dataclass
class Transfer:
    src: tuple[str, str]
    dst: tuple[str, str]
    factor: float
    offset: float


@dataclass
class FmuComponent:
    name: str
    fmu_file: str                # archive-relative source, for messages
    unzipdir: Path
    md: ModelDescription
    variables: dict[str, ModelVariable]
    # (var, value, origin)
    start: list[tuple[ModelVariable, object, str]] = field(default_factory=list)
    replaced: bool = False       # a user's FMU (--replace): an undeclared unit is the connector's
    elements: fmi3.Elements | None = None  # FMI 3.0: its arrays behind the element view

    def variable(self, name: str, where: str) -> ModelVariable:
        if name not in self.variables:
            close = difflib.get_close_matches(name, list(self.variables), n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise ParameterError(f"{where}: component '{self.name}' ({Path(self.fmu_file).name})"
                                 f" has no variable '{name}'{hint}")
        return self.variables[name]

    def unit(self, var: ModelVariable) -> units.Unit:
        name = declared_unit(var)
        if not name:
            return units.DIMENSIONLESS
        for u in self.md.unitDefinitions:
            if u.name == name:
                return units.from_base(name, u.baseUnit)
        return units.Unit(name, None)

    def dependencies(self) -> dict[str, set[str] | None]:
        """Declared direct feedthrough: output name -> input names (None: undeclared)."""
        out: dict[str, set[str] | None] = {}
        for u in self.md.outputs:
            deps = u.dependencies
            out[u.variable.name] = None if deps is None else {
                v.name for v in deps if v.causality == "input"}
        return out


@dataclass
class BoundSystem:
    spec: SystemSpec
    components: dict[str, FmuComponent]
    transfers: list[Transfer]
    default_step: float | None   # smallest DefaultExperiment stepSize of the FMUs
    ignored: list[str]           # bound parameters that match no FMU variable (SSP: ignored)
    isolation: object = None     # isolate.Isolation: which FMUs run in a process of their own
    notices: list[str] = field(default_factory=list)  # modes.notices: inputs read or not


def load_components(opened: OpenedVariant, spec: SystemSpec) -> dict[str, FmuComponent]:
    """Reads every component's model description from the FMU that stage 1 extracted."""
    comps = {}
    for name, c in spec.components.items():
        unzip = opened.fmus[name].unzipdir
        md = read_model_description(str(unzip), validate=True)
        if md.fmiVersion not in ("2.0", "3.0") or md.coSimulation is None:
            raise SspError(f"{c.source}: component '{name}' is not an FMI 2.0 or 3.0 "
                           "co-simulation FMU")
        elements = None
        if md.fmiVersion == "3.0":  # seen element by element, as its FMI 2.0 form (fmi3.py)
            md, elements = fmi3.element_view(md, f"{c.source} (component '{name}')")
        comps[name] = FmuComponent(name, c.source, unzip, md,
                                   {v.name: v for v in md.modelVariables},
                                   replaced=opened.fmus[name].replaced, elements=elements)
    return comps


def declared_unit(var: ModelVariable) -> str | None:
    """The unit a variable declares, itself or through its declared type (None: none)."""
    return var.unit or (var.declaredType.unit if var.declaredType is not None else None)


def unit(d: UnitDef) -> units.Unit:
    """The unit of an SSD or .ssv definition (one known only by name compares by name)."""
    return units.from_base(d.name, d.base)


_KIND = {"input": {"input"}, "output": {"output"}, "parameter": {"parameter"},
         "calculatedParameter": {"calculatedParameter"}, "inout": {"input", "output"}}


def _check_connector(spec: SystemSpec, comp: FmuComponent, con: Connector) -> units.Unit:
    where = f"{spec.ssd}: connector '{con.path}'"
    if con.name not in comp.variables:
        raise SspError(f"{where} has no variable in {Path(comp.fmu_file).name}")
    var = comp.variables[con.name]
    if var.causality not in _KIND.get(con.kind, set()):
        raise SspError(f"{where} is of kind '{con.kind}' but the FMU variable's causality is "
                       f"'{var.causality}'")
    if con.type is not None and con.type != var.type:
        raise SspError(f"{where} is typed {con.type} but the FMU variable is {var.type}")
    fmu_unit = comp.unit(var)
    if con.unit is None or var.type != "Real":
        return fmu_unit
    con_unit = unit(con.unit)
    if comp.replaced and not declared_unit(var):  # many exporters leave units out (replace.py)
        return con_unit
    if not units.equivalent(con_unit, fmu_unit):
        raise UnitError(f"unit mismatch: {where} has unit '{con_unit}' but variable "
                        f"'{con.name}' of {Path(comp.fmu_file).name} has '{fmu_unit}'")
    return con_unit


def bind(opened: OpenedVariant, spec: SystemSpec,
         overrides: Sequence[str] | Mapping[str, object] = ()) -> BoundSystem:
    """Stage 3: checks the system against its FMUs and resolves transfers and parameter values.

    Parameters:
        opened: the variant as stage 1 opened it (its FMUs extracted).
        spec: its system description (stage 2).
        overrides: "component.variable=value" strings (or a mapping "component.variable" ->
            value) applied after all parameter bindings.
    """
    comps = load_components(opened, spec)
    con_units = {}
    for name, c in spec.components.items():
        for con in c.connectors.values():
            con_units[(name, con.name)] = _check_connector(spec, comps[name], con)
    transfers: list[Transfer] = []
    for conn in spec.connections:
        t = _transfer(spec, conn, con_units)
        first = next((x for x in transfers if x.dst == t.dst), None)
        if first is not None:
            raise SspError(f"{spec.ssd}: input {'.'.join(t.dst)} is connected twice (from "
                           f"{'.'.join(first.src)} and {'.'.join(t.src)})")
        transfers.append(t)
    ignored = []
    for name, c in spec.components.items():
        for p in c.parameters:
            if p.name not in comps[name].variables:
                ignored.append(f"{p.origin}: {name}.{p.name}")
                continue
            comps[name].start.append(_typed_value(comps[name], p.name, p, p.origin))
    _apply_overrides(comps, overrides)
    steps = [c.md.defaultExperiment.stepSize for c in comps.values()
             if c.md.defaultExperiment is not None and c.md.defaultExperiment.stepSize]
    return BoundSystem(spec, comps, transfers, min(map(float, steps)) if steps else None,
                       ignored, notices=modes.notices(comps, transfers))


def _transfer(spec: SystemSpec, conn, con_units) -> Transfer:
    a, b = spec.components[conn.start[0]].connectors[conn.start[1]], \
        spec.components[conn.end[0]].connectors[conn.end[1]]
    if a.kind == "input" and b.kind == "output":  # SSP: start/end do not imply direction
        a, b = b, a
    if a.kind not in ("output", "inout") or b.kind not in ("input", "inout"):
        raise SspError(f"{spec.ssd}: connection {a.path} -> {b.path} does not join an output "
                       "to an input")
    if a.type not in (None, "Real") or b.type not in (None, "Real"):
        raise SspError(f"{spec.ssd}: connection {a.path} -> {b.path}: only Real connections "
                       "are supported")
    ua, ub = con_units[(a.element, a.name)], con_units[(b.element, b.name)]
    factor, offset = 1.0, 0.0
    if not conn.suppress_unit_conversion:
        if not units.compatible(ua, ub):
            raise UnitError(f"unit mismatch in {spec.ssd}: {a.path} [{ua}] -> {b.path} [{ub}]")
        factor, offset = units.conversion(ua, ub)
    # SSP: the LinearTransformation maps the (unit-converted) source value to the target.
    return Transfer((a.element, a.name), (b.element, b.name), conn.factor * factor,
                    conn.factor * offset + conn.offset)


def _settable(var: ModelVariable) -> bool:
    if var.variability == "constant":
        return False
    if var.causality in ("parameter", "input"):
        return True
    return var.initial in ("exact", "approx")


def _typed_value(comp: FmuComponent, name: str, p: ParameterValue | None, where: str,
                 raw: object = None) -> tuple[ModelVariable, object, str]:
    var = comp.variable(name, where)
    if not _settable(var):
        raise ParameterError(f"{where}: variable '{comp.name}.{name}' (causality "
                             f"'{var.causality}', variability '{var.variability}') cannot be "
                             "set before initialization")
    text = p.value if p is not None else raw
    try:
        value = _convert(var, text)
    except ValueError:
        if var.type == "Enumeration" and var.declaredType is not None:
            raise ParameterError(_not_an_item(comp, var, text, where)) from None
        raise ParameterError(f"{where}: '{text}' is not a valid {var.type} value for "
                             f"'{comp.name}.{name}'") from None
    if p is not None and p.unit is not None and var.type == "Real":
        fu, pu = comp.unit(var), unit(p.unit)
        if not units.compatible(pu, fu):
            raise UnitError(f"unit mismatch: {where}: parameter '{name}' is given in "
                            f"'{pu}' but '{comp.name}.{name}' is in '{fu}'")
        f, o = units.conversion(pu, fu)
        value = f * value + o
    return var, value, where


def _items(var: ModelVariable) -> list[tuple[str, int]]:
    return [(i.name, int(i.value) if i.value is not None else k + 1)
            for k, i in enumerate(var.declaredType.items)]


def _not_an_item(comp: FmuComponent, var: ModelVariable, text: object, where: str) -> str:
    """The error of a value that names no item of an Enumeration: its items listed, and the
    one meant when only the case differs."""
    items = _items(var)
    close = [n for n, _ in items if n.lower() == str(text).strip().lower()] or \
        difflib.get_close_matches(str(text), [n for n, _ in items], n=1)
    hint = f"did you mean '{close[0]}'? " if close else ""
    return (f"{where}: '{text}' is not an item of '{comp.name}.{var.name}' ({hint}"
            f"{var.declaredType.name}: " + ", ".join(f"{n} = {v}" for n, v in items) + ")")


def _convert(var: ModelVariable, text: object) -> object:
    if var.type == "Real":
        value = float(text)
        if not math.isfinite(value):
            raise ValueError
        return value
    if var.type in ("Integer", "Enumeration"):
        if isinstance(text, str) and var.type == "Enumeration" and var.declaredType:
            for k, item in enumerate(var.declaredType.items):
                if item.name == text:
                    return int(item.value) if item.value is not None else k + 1
        f = float(text)
        if f != int(f):
            raise ValueError
        if var.type == "Enumeration" and var.declaredType and \
                int(f) not in [v for _, v in _items(var)]:
            raise ValueError
        return int(f)
    if var.type == "Boolean":
        s = str(text).strip().lower()
        if s not in ("true", "false", "1", "0"):
            raise ValueError
        return s in ("true", "1")
    return str(text)


def start_value(comp: FmuComponent, var: ModelVariable) -> object:
    """The value a variable starts with: its last binding or --set, else the FMU's start."""
    bound = [value for v, value, _ in comp.start if v.name == var.name]
    if bound:
        return bound[-1]
    return _convert(var, var.start) if var.start is not None else 0


def component_of(comps: Mapping[str, object], name: str) -> str | None:
    """The component of 'component.variable' (the longest component name that prefixes it:
    component names may contain dots), or None."""
    return next((c for c in sorted(comps, key=len, reverse=True)
                 if name.startswith(c + ".")), None)


def parse_override(text: str) -> tuple[str, str]:
    """'component.variable=value' -> ('component.variable', 'value')."""
    key, sep, value = text.partition("=")
    if not sep or not key.strip() or not value.strip():
        raise ParameterError(f"--set '{text}': expected component.variable=value")
    return key.strip(), value.strip()


def resolve_override(comps: Mapping[str, FmuComponent], key: str, value: object,
                     where: str | None = None) -> tuple[str, tuple[ModelVariable, object, str]]:
    """Checks one 'component.variable' = value against the components: the component, the
    variable (with a "did you mean" for either), that it may be set, and the value's type.

    Parameters:
        comps: the bound components by name.
        key: 'component.variable' (the longest matching component name wins).
        value: the value, as text or a number.
        where: the place named in an error (default '--set key=value').

    Returns the component name and its (variable, typed value, where) start entry."""
    where = where or f"--set {key}={value}"
    comp = component_of(comps, key)
    if comp is None:
        head = key.partition(".")[0]
        close = difflib.get_close_matches(head, list(comps), n=1)
        hint = f"did you mean '{close[0]}'? " if close else ""
        raise ParameterError(f"{where}: no component '{head}' ({hint}components: "
                             f"{', '.join(comps)})")
    return comp, _typed_value(comps[comp], key[len(comp) + 1:], None, where, raw=value)


def _apply_overrides(comps: dict[str, FmuComponent],
                     overrides: Sequence[str] | Mapping[str, object]) -> None:
    items = (list(overrides.items()) if isinstance(overrides, Mapping)
             else [parse_override(o) for o in overrides])
    given: dict[str, object] = {}
    for key, value in items:  # a parameter given twice is a typo or a script bug: refuse it
        if key in given:
            raise ParameterError(f"--set {key}={value}: {key} is already set by --set "
                                 f"{key}={given[key]} (give each parameter once)")
        given[key] = value
    done: set[str] = set()
    for key, value in items:
        comp, entry = resolve_override(comps, key, value)
        other = modes.twin(comps[comp], entry[0].name)
        done.add(f"{comp}.{entry[0].name}")
        if other is not None and f"{comp}.{other}" in done:
            raise ParameterError(f"--set {key}={value}: {comp}.{other} is set too, by --set "
                                 f"{comp}.{other}={given[f'{comp}.{other}']}, and the two are "
                                 f"one setting (the Integer {entry[0].name.removesuffix('_code')}"
                                 "_code is the twin of the Enumeration, for importers without "
                                 "Enumerations): give one of them")
        comps[comp].start.append(entry)
