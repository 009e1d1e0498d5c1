#!/usr/bin/env python3
"""Writes the SSP 1.0 sources of dist/freefloat.ssp: one .ssd per variant and the .ssv sets.

    generate.py --table ssp/system.toml --out DIR FMU...

Run at build time (ssp/CMakeLists.txt) on the packaged FMUs. The hand-written table
(system.toml) says which FMUs, how they are wired, which parameter sets bind where and how the
variants differ; every connector, unit, component description and parameter value is read from
the FMUs' modelDescription.xml, which the FMUs generate from their variable tables. So a port,
unit or default is written once, in the FMU's code. Writes DIR/<Variant>.ssd and
DIR/resources/<set>.ssv (and removes other .ssd/.ssv files there); the same inputs give the same
bytes. Standard library only (Python 3.11 or newer, for tomllib).
"""

from __future__ import annotations

import argparse
import sys
import tomllib
import xml.etree.ElementTree as ET
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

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


class GenerateError(Exception):
    """A table or FMU that cannot make a consistent system; the message names the place."""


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
        for key in ("fmus", "bindings"):
            unknown = set(spec.get(key, {})) - set(self.components)
            if unknown:
                raise GenerateError(f"{self.where}: variant {name}: {key} of no component "
                                    f"{sorted(unknown)}")
        fmus = {c: spec.get("fmus", {}).get(c, comp["fmu"])
                for c, comp in self.components.items()}
        bindings = {c: spec.get("bindings", {}).get(c, comp.get("bindings", []))
                    for c, comp in self.components.items()}
        v = Variant(name, spec["description"], fmus, bindings)
        for c in self.components:
            fmu = self.fmu(fmus[c], f"variant {name}, component {c}")
            for s in bindings[c]:
                if s not in self.sets:
                    raise GenerateError(f"{self.where}: variant {name}: component {c} binds "
                                        f"no parameter set '{s}'")
                self._check_binding(s, c, fmu)
        for conn in self.table.get("connections", []):
            src, dst = conn["from"], conn["to"]
            for comp in (src, dst):
                if comp not in self.components:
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


def _q(ns: str, tag: str) -> str:
    return f"{{{ns}}}{tag}"


def _units(parent: ET.Element, ns: str, defs: dict[str, dict[str, str]]) -> None:
    units = ET.SubElement(parent, _q(ns, "Units"))
    for name, base in defs.items():
        unit = ET.SubElement(units, _q(SSC, "Unit"), name=name)
        ET.SubElement(unit, _q(SSC, "BaseUnit"), base)


def ssd(system: System, variant: str) -> ET.ElementTree:
    """The system structure of one variant."""
    v = system.variants[variant]
    root = ET.Element(_q(SSD, "SystemStructureDescription"), version="1.0", name=v.name,
                      description=v.description)
    sys_el = ET.SubElement(root, _q(SSD, "System"), name=system.system["name"],
                           description=system.system["description"])
    elements_el = ET.SubElement(sys_el, _q(SSD, "Elements"))
    used: set[str] = set()
    wired = {c.end for c in v.connections}
    for comp in system.components:
        fmu = system.fmus[v.fmus[comp]]
        el = ET.SubElement(elements_el, _q(SSD, "Component"), name=comp,
                           source=f"resources/{fmu.name}.fmu", description=fmu.description,
                           type=FMU_TYPE)
        conns = ET.SubElement(el, _q(SSD, "Connectors"))
        inputs = [x for x in fmu.of("input") if (comp, x.name) in wired]
        for kind, variables in (("input", inputs), ("output", fmu.of("output"))):
            for var in variables:
                c = ET.SubElement(conns, _q(SSD, "Connector"), name=var.name, kind=kind)
                attrs = {}
                if var.type == "Real":
                    attrs["unit"] = var.unit or DIMENSIONLESS
                    used.add(attrs["unit"])
                ET.SubElement(c, _q(SSC, var.type), attrs)
        if v.bindings[comp]:
            pbs = ET.SubElement(el, _q(SSD, "ParameterBindings"))
            for s in v.bindings[comp]:
                ET.SubElement(pbs, _q(SSD, "ParameterBinding"), source=f"resources/{s}.ssv",
                              type=SET_TYPE)
    conns = ET.SubElement(sys_el, _q(SSD, "Connections"))
    for c in v.connections:
        ET.SubElement(conns, _q(SSD, "Connection"), startElement=c.start[0],
                      startConnector=c.start[1], endElement=c.end[0], endConnector=c.end[1])
    _units(root, SSD, system.unit_definitions(used))
    start, stop = system.experiment()
    ET.SubElement(root, _q(SSD, "DefaultExperiment"), startTime=start, stopTime=stop)
    return ET.ElementTree(root)


def ssv(system: System, name: str) -> ET.ElementTree:
    """One parameter set."""
    root = ET.Element(_q(SSV, "ParameterSet"), version="1.0", name=name,
                      description=system.sets[name]["description"])
    params = ET.SubElement(root, _q(SSV, "Parameters"))
    used = set()
    for var, value in system.set_values[name]:
        p = ET.SubElement(params, _q(SSV, "Parameter"), name=var.name)
        attrs = {"value": value}
        if var.type == "Real" and var.unit:
            attrs["unit"] = var.unit
            used.add(var.unit)
        ET.SubElement(p, _q(SSV, var.type), attrs)
    if used:
        _units(root, SSV, system.unit_definitions(used))
    return ET.ElementTree(root)


def render(tree: ET.ElementTree) -> bytes:
    ET.indent(tree, "  ")
    return ET.tostring(tree.getroot(), encoding="UTF-8", xml_declaration=True) + b"\n"


def sources(system: System) -> dict[str, bytes]:
    """Archive-relative file name -> content of every generated source."""
    out = {f"{name}.ssd": render(ssd(system, name)) for name in system.variants}
    out.update({f"resources/{name}.ssv": render(ssv(system, name)) for name in system.sets})
    return out


def load(table: str | Path, fmus: list[str | Path]) -> System:
    """The table resolved against the FMU files (named resources/<stem>.fmu)."""
    table = Path(table)
    try:
        spec = tomllib.loads(table.read_text())
    except (OSError, tomllib.TOMLDecodeError) as e:
        raise GenerateError(f"{table}: {e}") from None
    return System(spec, {Path(f).stem: read_fmu(f) for f in fmus}, table.name)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--table", required=True, help="the hand-written system table (TOML)")
    parser.add_argument("--out", required=True, help="folder for the .ssd and resources/*.ssv")
    parser.add_argument("fmus", nargs="+", help="the .fmu files of the system")
    args = parser.parse_args(argv)
    try:
        files = sources(load(args.table, args.fmus))
    except (GenerateError, OSError, KeyError, zipfile.BadZipFile) as e:
        print(f"generate.py: {e}", file=sys.stderr)
        return 1
    out = Path(args.out)
    (out / "resources").mkdir(parents=True, exist_ok=True)
    for old in [*out.glob("*.ssd"), *out.glob("resources/*.ssv")]:
        if old.relative_to(out).as_posix() not in files:
            old.unlink()  # a variant or set that the table no longer has
    for rel, content in files.items():
        path = out / rel
        if not path.is_file() or path.read_bytes() != content:
            path.write_bytes(content)
    return 0


if __name__ == "__main__":
    sys.exit(main())
