"""The system an SSP is generated from: the hand-written table (ssp/system.toml) resolved
against the FMUs' modelDescription.xml.

The table says which FMUs, how they are wired, which parameter sets bind where and how the
variants differ; every connector, unit, component description and parameter value is read from
the FMUs' modelDescription.xml, which the FMUs generate from their variable tables. So a port,
unit or default is written once, in the FMU's code. writer.py turns a `System` into files.
Standard library only (Python 3.11 or newer, for tomllib).
"""

from __future__ import annotations

import tomllib
import xml.etree.ElementTree as ET
import zipfile
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from freefloat.errors import GenerateError

SSD = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSC = "http://ssp-standard.org/SSP1/SystemStructureCommon"
SSV = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"
for _prefix, _uri in (("ssd", SSD), ("ssc", SSC), ("ssv", SSV)):
    ET.register_namespace(_prefix, _uri)
FMU_TYPE = "application/x-fmu-sharedlibrary"
SET_TYPE = "application/x-ssp-parameter-set"
DIMENSIONLESS = "1"  # the unit of connectors whose FMU variable has none
BASE_UNIT_ATTRIBUTES = ("kg", "m", "s", "A", "K", "mol", "cd", "rad", "factor", "offset")
SSV_TYPES = ("Real", "Integer", "Boolean", "Enumeration")  # parameter types the sets may hold


@dataclass
class Variable:
    name: str
    causality: str
    type: str                 # Real, Integer, Boolean, String, Enumeration
    unit: str | None
    start: str | None
    items: dict[str, str] = field(default_factory=dict)  # Enumeration: value -> item name


@dataclass
class Fmu:
    name: str                 # file stem: resources/<name>.fmu
    description: str
    variables: dict[str, Variable]               # in the modelDescription's order
    units: dict[str, dict[str, str]]             # unit name -> BaseUnit attributes
    experiment: tuple[str, str] | None           # DefaultExperiment (startTime, stopTime)

    def of(self, causality: str) -> list[Variable]:
        return [v for v in self.variables.values() if v.causality == causality]


def read_fmu(path: str | Path) -> Fmu:
    """The parts of an FMU's modelDescription.xml that the SSP needs."""
    path = Path(path)
    with zipfile.ZipFile(path) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    units = {}
    for u in root.iterfind("UnitDefinitions/Unit"):
        base = u.find("BaseUnit")
        units[u.get("name")] = {} if base is None else {
            k: v for k, v in base.attrib.items() if k in BASE_UNIT_ATTRIBUTES}
    types = {t.get("name"): t[0] for t in root.iterfind("TypeDefinitions/SimpleType")}
    items = {name: {i.get("value"): i.get("name") for i in t.iterfind("Item")}
             for name, t in types.items()}
    variables = {}
    for sv in root.iterfind("ModelVariables/ScalarVariable"):
        el = sv[0]
        declared = types.get(el.get("declaredType"))
        unit = el.get("unit") or (declared.get("unit") if declared is not None else None)
        variables[sv.get("name")] = Variable(sv.get("name"), sv.get("causality", "local"),
                                             el.tag, unit, el.get("start"),
                                             items.get(el.get("declaredType"), {}))
    de = root.find("DefaultExperiment")
    experiment = None if de is None else (de.get("startTime", "0"), de.get("stopTime"))
    return Fmu(path.stem, root.get("description") or root.get("modelName"), variables, units,
               experiment)


def elements(fmu: Fmu, causality: str, array: str) -> list[Variable]:
    """The variables of one causality named `array` or `array[...]` (scalar or its elements)."""
    found = [v for v in fmu.of(causality)
             if v.name == array or (v.name.startswith(array + "[")
                                    and "." not in v.name[len(array):].partition("]")[2])]
    if not found:
        raise GenerateError(f"{fmu.name}.fmu has no {causality} named '{array}'")
    return found


def selected(fmu: Fmu, selectors: list[str], where: str) -> list[Variable]:
    """Parameters of `fmu` chosen by scalar names, array names or prefixes ending in '.'."""
    chosen: dict[str, Variable] = {}
    for sel in selectors:
        if sel.endswith("."):
            found = [v for v in fmu.of("parameter") if v.name.startswith(sel)]
            if not found:
                raise GenerateError(f"{where}: {fmu.name}.fmu has no parameter '{sel}*'")
        else:
            try:
                found = elements(fmu, "parameter", sel)
            except GenerateError as e:
                raise GenerateError(f"{where}: {e}") from None
        chosen.update({v.name: v for v in found})
    order = list(fmu.variables)
    return sorted(chosen.values(), key=lambda v: order.index(v.name))


def text(value: object, var: Variable) -> str:
    """A value as SSP writes it for the variable's type (an Enumeration by its item name)."""
    type_ = var.type
    if type_ == "Enumeration":
        name = var.items.get(str(value), value)
        if name not in var.items.values():
            raise GenerateError(f"'{var.name}': {value!r} is none of its items "
                                f"{sorted(var.items.values())}")
        return str(name)
    if type_ == "Boolean":
        return "true" if value in (True, "true", "1", 1) else "false"
    if type_ == "Integer":
        return str(int(value))
    return repr(float(value))


@dataclass
class Connection:
    start: tuple[str, str]    # (component, connector)
    end: tuple[str, str]


@dataclass
class Variant:
    name: str
    description: str
    fmus: dict[str, str]                       # component -> FMU name
    bindings: dict[str, list[str]]             # component -> parameter sets
    connections: list[Connection] = field(default_factory=list)
    components: list[str] = field(default_factory=list)  # in the order of the .ssd


class System:
    """The table, resolved against the FMUs: variants, connections and parameter sets."""

    def __init__(self, table: dict, fmus: dict[str, Fmu], where: str = "system.toml"):
        self.table, self.fmus, self.where = table, fmus, where
        try:
            self.system = table["system"]
            self.components = table["components"]
            self.sets = table.get("parameter_sets", {})
            self.variants = {name: self._variant(name, v)
                             for name, v in table["variants"].items()}
        except KeyError as e:
            raise GenerateError(f"{where}: no {e}") from None
        self.set_values = {name: self._set(name) for name in self.sets}

    def fmu(self, name: str, where: str) -> Fmu:
        if name not in self.fmus:
            raise GenerateError(f"{self.where}: {where}: no FMU '{name}' among "
                                f"{', '.join(sorted(self.fmus))}")
        return self.fmus[name]

    def _variant(self, name: str, spec: dict) -> Variant:
        # A variant may add components of its own (`components`) and the connections that wire
        # them (`connections`, as the system's), after the system's.
        added = spec.get("components", {})
        clash = set(added) & set(self.components)
        if clash:
            raise GenerateError(f"{self.where}: variant {name}: components {sorted(clash)} "
                                "are the system's already")
        components = {**self.components, **added}
        for key in ("fmus", "bindings"):
            unknown = set(spec.get(key, {})) - set(components)
            if unknown:
                raise GenerateError(f"{self.where}: variant {name}: {key} of no component "
                                    f"{sorted(unknown)}")
        fmus = {c: spec.get("fmus", {}).get(c, comp["fmu"]) for c, comp in components.items()}
        bindings = {c: spec.get("bindings", {}).get(c, comp.get("bindings", []))
                    for c, comp in components.items()}
        v = Variant(name, spec["description"], fmus, bindings, components=list(components))
        for c in components:
            fmu = self.fmu(fmus[c], f"variant {name}, component {c}")
            for s in bindings[c]:
                if s not in self.sets:
                    raise GenerateError(f"{self.where}: variant {name}: component {c} binds "
                                        f"no parameter set '{s}'")
                self._check_binding(s, c, fmu)
        for conn in [*self.table.get("connections", []), *spec.get("connections", [])]:
            src, dst = conn["from"], conn["to"]
            for comp in (src, dst):
                if comp not in components:
                    raise GenerateError(f"{self.where}: connection {src} -> {dst}: no "
                                        f"component '{comp}'")
            a, b = self.fmus[fmus[src]], self.fmus[fmus[dst]]
            for port in conn["ports"]:
                # an array of the same name at both ends, or [output array, input array]
                start, end = (port, port) if isinstance(port, str) else port
                try:
                    ins = elements(b, "input", end)
                    outs = {o.name for o in elements(a, "output", start)}
                except GenerateError as e:
                    raise GenerateError(f"{self.where}: connection {src} -> {dst} ({name}): "
                                        f"{e}") from None
                for var in ins:
                    out = start + var.name[len(end):]
                    if out not in outs:
                        raise GenerateError(f"{self.where}: connection {src} -> {dst}: "
                                            f"{a.name}.fmu has no output '{out}'")
                    v.connections.append(Connection((src, out), (dst, var.name)))
        return v

    def _check_binding(self, set_name: str, comp: str, fmu: Fmu) -> None:
        """Every parameter of the set exists in the FMU it is bound to, with its type."""
        for var in selected(self.fmu(self.sets[set_name]["fmu"], f"set {set_name}"),
                            self._selectors(set_name), f"parameter set {set_name}"):
            other = fmu.variables.get(var.name)
            if other is None or other.causality != "parameter" or other.type != var.type:
                raise GenerateError(f"{self.where}: parameter set {set_name} bound to {comp}: "
                                    f"{fmu.name}.fmu has no {var.type} parameter '{var.name}'")

    def _set(self, name: str) -> list[tuple[Variable, str]]:
        spec = self.sets[name]
        where = f"parameter set {name}"
        chosen = selected(self.fmu(spec["fmu"], where), self._selectors(name), where)
        changes = dict(spec.get("set", {}))
        unknown = set(changes) - {v.name for v in chosen}
        if unknown:
            raise GenerateError(f"{self.where}: {where}: 'set' names {sorted(unknown)}, which "
                                "its variables do not select")
        out = []
        for var in chosen:
            if var.type not in SSV_TYPES:
                raise GenerateError(f"{self.where}: {where}: '{var.name}' is {var.type}; a set "
                                    f"holds {', '.join(SSV_TYPES)}")
            try:
                if var.name in changes:
                    out.append((var, text(self._resolve(changes[var.name], where), var)))
                elif var.start is None:
                    raise GenerateError(f"'{var.name}' has no start value")
                else:
                    out.append((var, text(var.start, var)))
            except GenerateError as e:
                raise GenerateError(f"{self.where}: {where}: {e}") from None
        return out

    def _selectors(self, set_name: str) -> list[str]:
        """The set's `variables`; without them, the names its `set` gives values to."""
        spec = self.sets[set_name]
        return spec["variables"] if "variables" in spec else list(spec.get("set", {}))

    def _resolve(self, value: object, where: str) -> object:
        """A `set` value, or "@<set>:<variable>", the value another set gives (a number that
        two sets share is written once)."""
        if not (isinstance(value, str) and value.startswith("@")):
            return value
        other, _, name = value[1:].partition(":")
        if other == where.rpartition(" ")[2] or name not in self.sets.get(other, {}).get(
                "set", {}):
            raise GenerateError(f"{value!r} names no value that another set's 'set' gives")
        return self._resolve(self.sets[other]["set"][name], f"parameter set {other}")

    def unit_definitions(self, names: set[str]) -> dict[str, dict[str, str]]:
        """BaseUnit attributes of each unit, as the FMUs define it (they must agree)."""
        out: dict[str, dict[str, str]] = {}
        for name in sorted(names):
            if name == DIMENSIONLESS:
                out[name] = {}
                continue
            defs = {f.name: f.units[name] for f in self.fmus.values() if name in f.units}
            if not defs:
                raise GenerateError(f"unit '{name}' is defined by no FMU")
            first = next(iter(defs.values()))
            if any(d != first for d in defs.values()):
                raise GenerateError(f"unit '{name}' is defined differently by {sorted(defs)}")
            out[name] = first
        return out

    def experiment(self) -> tuple[str, str]:
        name = self.system["experiment"]
        exp = self.fmu(name, "system.experiment").experiment
        if exp is None or exp[1] is None:
            raise GenerateError(f"{name}.fmu declares no DefaultExperiment stopTime")
        return exp


def load(
    table: str | Path, fmus: list[str | Path], read: Callable[[str | Path], Any] = read_fmu,
    options: dict[str, dict[str, dict[str, object]]] | None = None,
) -> System:
    """The table resolved against the FMU files (named resources/<stem>.fmu).

    table: the hand-written system table (TOML).
    fmus: the .fmu files of the system.
    read: what reads one FMU's variables (read_fmu; ssp2.py: fmi3.read_fmu3 for FMI 3.0).
    options: the table's [options.<name>] to merge in (with_options), by name.
    """
    table = Path(table)
    try:
        spec = tomllib.loads(table.read_text())
    except (OSError, tomllib.TOMLDecodeError) as e:
        raise GenerateError(f"{table}: {e}") from None
    if options:
        spec = with_options(spec, options, table.name)
    return System(spec, {Path(f).stem: read(f) for f in fmus}, table.name)


def with_options(spec: dict, options: dict[str, dict[str, dict[str, object]]],
                 where: str) -> dict:
    """The table with the options of `options` merged in: their components, parameter sets and
    connections added to the system's (so every variant has them). `options`: option name ->
    {parameter set of the option -> the values its `set` gets besides the table's} (a robot's
    numbers, freefloat/robot/write.py)."""
    known = spec.get("options", {})
    out = {**spec, "components": dict(spec.get("components", {})),
           "parameter_sets": dict(spec.get("parameter_sets", {})),
           "connections": list(spec.get("connections", []))}
    for name, values in options.items():
        if name not in known:
            raise GenerateError(f"{where}: no option '{name}' (options: "
                                f"{', '.join(sorted(known)) or 'none'})")
        option = known[name]
        for key in ("components", "parameter_sets"):
            clash = set(option.get(key, {})) & set(out[key])
            if clash:
                raise GenerateError(f"{where}: option {name}: {key} {sorted(clash)} are the "
                                    "system's already")
            out[key].update(option.get(key, {}))
        out["connections"] += option.get("connections", [])
        for set_name, given in values.items():
            if set_name not in option.get("parameter_sets", {}):
                raise GenerateError(f"{where}: option {name} has no parameter set '{set_name}'")
            ps = out["parameter_sets"][set_name]
            out["parameter_sets"][set_name] = {**ps, "set": {**ps.get("set", {}), **given}}
    return out
