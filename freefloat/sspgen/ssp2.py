"""Writes dist/freefloat-ssp2.ssp: the SSP 2.0 archive of the FMI 3.0 FMUs (DESIGN §19).

    python -m freefloat.sspgen.ssp2 --table ssp/system.toml --output dist/freefloat-ssp2.ssp FMU...

The same table as the SSP 1.0 archive, resolved by the same `system.System` on the FMI 3.0
FMUs seen element by element (fmi3.py): the same variants, bindings and parameter sets. What
differs is the writing, per the SSP 2.0 standard (its schemas keep the SSP 1.0 namespaces,
`version="2.0"`): one connector per FMI 3.0 variable, typed `ssc:Float64`, `ssc:Int32`, ...,
with `ssc:Dimension size` for an array; a connection between two arrays joins them whole (the
table's element connections, all of them, in order), a scalar to a scalar (every twist, wrench,
`ahat` element stays a scalar of its own unit); a parameter set holds one `ssv:Parameter` per
FMI 3.0 variable, an array's values space-separated in row-major order with its
`ssc:Dimension`. Packaged like the SSP 1.0 archive (package.py: deterministic, atomic).
Standard library only.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import tomllib
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

from freefloat.errors import GenerateError, PackageError
from freefloat.sspgen import package, system
from freefloat.sspgen.fmi3 import Fmu3, read_fmu3
from freefloat.sspgen.system import DIMENSIONLESS, FMU_TYPE, SET_TYPE, SSC, SSD, SSV, System
from freefloat.sspgen.writer import render, write_sources

VERSION = "2.0"


def _q(ns: str, tag: str) -> str:
    return f"{{{ns}}}{tag}"


def _type(parent: ET.Element, ns: str, fmu: Fmu3, var: str, attrs: dict[str, str]) -> None:
    """The type element of a connector or parameter and, for an array, its Dimension."""
    a = fmu.arrays[var]
    ET.SubElement(parent, _q(ns, a.type), attrs)
    for n in a.shape:
        ET.SubElement(parent, _q(SSC, "Dimension"), size=str(n))


def _units(parent: ET.Element, ns: str, defs: dict[str, dict[str, str]]) -> None:
    units = ET.SubElement(parent, _q(ns, "Units"))
    for name, base in defs.items():
        ET.SubElement(ET.SubElement(units, _q(SSC, "Unit"), name=name), _q(SSC, "BaseUnit"), base)


def _whole(fmus: dict[str, Fmu3], variant: system.Variant, where: str
           ) -> list[tuple[tuple[str, str], tuple[str, str]]]:
    """The variant's element connections joined per FMI 3.0 variable: (component, variable)
    pairs; an array is connected whole or the table is refused."""
    out, seen = [], set()
    by_end = {c.end: c.start for c in variant.connections}
    for c in variant.connections:
        (sc, so), (dc, di) = c.start, c.end
        src, dst = fmus[variant.fmus[sc]], fmus[variant.fmus[dc]]
        a, b = src.arrays[src.owner[so]], dst.arrays[dst.owner[di]]
        if (dc, b.name) in seen:
            continue
        pairs = list(zip(a.elements, b.elements))
        if a.shape != b.shape or any(by_end.get((dc, e)) != (sc, s) for s, e in pairs):
            raise GenerateError(f"{where}: {sc}.{a.name} -> {dc}.{b.name}: an SSP 2.0 connection "
                                "joins two variables whole (same dimensions, every element)")
        seen.add((dc, b.name))
        out.append(((sc, a.name), (dc, b.name)))
    return out


def ssd(sys_: System, variant: str) -> ET.ElementTree:
    """The SSP 2.0 system structure of one variant."""
    v = sys_.variants[variant]
    fmus: dict[str, Fmu3] = sys_.fmus  # type: ignore[assignment]
    root = ET.Element(_q(SSD, "SystemStructureDescription"), version=VERSION, name=v.name,
                      description=v.description)
    sys_el = ET.SubElement(root, _q(SSD, "System"), name=sys_.system["name"],
                           description=sys_.system["description"])
    elements_el = ET.SubElement(sys_el, _q(SSD, "Elements"))
    connections = _whole(fmus, v, f"variant {variant}")
    wired = {end for _, end in connections}
    used: set[str] = set()
    for comp in v.components:  # the system's and the variant's own (DESIGN §17: the target)
        fmu = fmus[v.fmus[comp]]
        el = ET.SubElement(elements_el, _q(SSD, "Component"), name=comp,
                           source=f"resources/{fmu.name}.fmu", description=fmu.description,
                           type=FMU_TYPE)
        conns = ET.SubElement(el, _q(SSD, "Connectors"))
        for kind in ("input", "output"):
            for a in fmu.arrays.values():
                first = fmu.variables[a.elements[0]]
                if first.causality != kind or (kind == "input" and (comp, a.name) not in wired):
                    continue
                c = ET.SubElement(conns, _q(SSD, "Connector"), name=a.name, kind=kind)
                attrs = {}
                if first.type == "Real":
                    attrs["unit"] = first.unit or DIMENSIONLESS
                    used.add(attrs["unit"])
                _type(c, SSC, fmu, a.name, attrs)
        if v.bindings[comp]:
            pbs = ET.SubElement(el, _q(SSD, "ParameterBindings"))
            for s in v.bindings[comp]:
                ET.SubElement(pbs, _q(SSD, "ParameterBinding"), source=f"resources/{s}.ssv",
                              type=SET_TYPE)
    conns = ET.SubElement(sys_el, _q(SSD, "Connections"))
    for (sc, so), (dc, di) in connections:
        ET.SubElement(conns, _q(SSD, "Connection"), startElement=sc, startConnector=so,
                      endElement=dc, endConnector=di)
    _units(root, SSD, sys_.unit_definitions(used))
    start, stop = sys_.experiment()
    ET.SubElement(root, _q(SSD, "DefaultExperiment"), startTime=start, stopTime=stop)
    return ET.ElementTree(root)


def ssv(sys_: System, name: str) -> ET.ElementTree:
    """One parameter set, a parameter per FMI 3.0 variable."""
    fmu: Fmu3 = sys_.fmus[sys_.sets[name]["fmu"]]  # type: ignore[assignment]
    root = ET.Element(_q(SSV, "ParameterSet"), version=VERSION, name=name,
                      description=sys_.sets[name]["description"])
    params = ET.SubElement(root, _q(SSV, "Parameters"))
    values = {var.name: text for var, text in sys_.set_values[name]}
    used, done = set(), set()
    for var, _ in sys_.set_values[name]:
        a = fmu.arrays[fmu.owner[var.name]]
        if a.name in done:
            continue
        missing = [e for e in a.elements if e not in values]
        if missing:
            raise GenerateError(f"parameter set {name}: selects part of the array '{a.name}' of "
                                f"{fmu.name}.fmu (not {', '.join(missing)}); an SSP 2.0 set "
                                "gives an array whole")
        done.add(a.name)
        attrs = {"value": " ".join(values[e] for e in a.elements)}
        if var.type == "Real" and var.unit:
            attrs["unit"] = var.unit
            used.add(var.unit)
        _type(ET.SubElement(params, _q(SSV, "Parameter"), name=a.name), SSV, fmu, a.name, attrs)
    if used:
        _units(root, SSV, sys_.unit_definitions(used))
    return ET.ElementTree(root)


def load(table: str | Path, fmus: list[str | Path]) -> System:
    """The table resolved against FMI 3.0 FMU files (named resources/<stem>.fmu)."""
    table = Path(table)
    try:
        spec = tomllib.loads(table.read_text())
    except (OSError, tomllib.TOMLDecodeError) as e:
        raise GenerateError(f"{table}: {e}") from None
    return System(spec, {Path(f).stem: read_fmu3(f) for f in fmus}, table.name)


def sources(sys_: System) -> dict[str, bytes]:
    """Archive-relative file name -> content of every generated SSP 2.0 source."""
    out = {f"{name}.ssd": render(ssd(sys_, name)) for name in sys_.variants}
    out.update({f"resources/{name}.ssv": render(ssv(sys_, name)) for name in sys_.sets})
    return out


def write_archive(table: str | Path, fmus: list[str | Path], output: str | Path) -> None:
    """The SSP 2.0 archive of `table` on the FMI 3.0 `fmus`, written to `output` atomically.
    Raises GenerateError or PackageError (freefloat.errors) naming what is wrong."""
    files = sources(load(table, [Path(f) for f in fmus]))
    with tempfile.TemporaryDirectory(prefix="freefloat-ssp2-") as tmp:
        write_sources(files, Path(tmp))
        entries = package.entries(tmp, [str(f) for f in fmus])
        package.check_references(entries)
        package.write_zip(str(output), entries)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--table", required=True, help="the hand-written system table (TOML)")
    parser.add_argument("--output", required=True, help="the SSP 2.0 archive to write")
    parser.add_argument("fmus", nargs="+", help="the FMI 3.0 .fmu files of the system")
    args = parser.parse_args(argv)
    try:
        write_archive(args.table, args.fmus, args.output)
    except (GenerateError, PackageError, OSError, KeyError, zipfile.BadZipFile) as e:
        print(f"freefloat.sspgen.ssp2: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
