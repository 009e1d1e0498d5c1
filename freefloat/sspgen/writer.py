"""Writes the SSP 1.0 sources of an archive: one .ssd per variant and the .ssv sets.

    python -m freefloat.sspgen.writer --table ssp/system.toml --out DIR FMU...

Run at build time (ssp/CMakeLists.txt) on the packaged FMUs, and by anything that makes an
archive from FMUs at run time (`write_archives`). Writes DIR/<Variant>.ssd and
DIR/resources/<set>.ssv (and removes other .ssd/.ssv files there); the same inputs give the same
bytes. Standard library only.
"""

from __future__ import annotations

import argparse
import sys
import xml.etree.ElementTree as ET
import zipfile
from collections.abc import Callable
from pathlib import Path

from freefloat.errors import GenerateError
from freefloat.sspgen import package
from freefloat.sspgen.system import (
    DIMENSIONLESS,
    FMU_TYPE,
    SET_TYPE,
    SSC,
    SSD,
    SSV,
    System,
    load,
)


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
    for comp in v.components:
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


def render_sources(
    system: System,
    ssd_of: Callable[[System, str], ET.ElementTree],
    ssv_of: Callable[[System, str], ET.ElementTree],
) -> dict[str, bytes]:
    """Archive-relative file name -> content: <variant>.ssd of every variant, resources/<set>.ssv
    of every parameter set.

    system: the resolved table.
    ssd_of, ssv_of: the version's writers (ssd and ssv here; ssp2.py's for SSP 2.0).
    """
    out = {f"{name}.ssd": render(ssd_of(system, name)) for name in system.variants}
    out.update({f"resources/{name}.ssv": render(ssv_of(system, name)) for name in system.sets})
    return out


def sources(system: System) -> dict[str, bytes]:
    """Archive-relative file name -> content of every generated source."""
    return render_sources(system, ssd, ssv)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--table", required=True, help="the hand-written system table (TOML)")
    parser.add_argument("--out", required=True, help="folder for the .ssd and resources/*.ssv")
    parser.add_argument("fmus", nargs="+", help="the .fmu files of the system")
    args = parser.parse_args(argv)
    try:
        files = sources(load(args.table, args.fmus))
    except (GenerateError, OSError, KeyError, zipfile.BadZipFile) as e:
        print(f"freefloat.sspgen.writer: {e}", file=sys.stderr)
        return 1
    write_sources(files, Path(args.out))
    return 0


def write_sources(files: dict[str, bytes], out: Path) -> None:
    """The sources into a folder, rewriting only what changed (a build stays incremental)."""
    (out / "resources").mkdir(parents=True, exist_ok=True)
    for old in [*out.glob("*.ssd"), *out.glob("resources/*.ssv")]:
        if old.relative_to(out).as_posix() not in files:
            old.unlink()  # a variant or set that the table no longer has
    for rel, content in files.items():
        path = out / rel
        if not path.is_file() or path.read_bytes() != content:
            path.write_bytes(content)


def write_archives(table: str | Path, fmus: list[str | Path], sources: str | Path,
                   ssp: str | Path | None = None, variants_dir: str | Path | None = None,
                   options: dict[str, dict[str, dict[str, object]]] | None = None) -> None:
    """Generates the sources of `table` on `fmus` into the folder `sources` and packages them:
    every variant into the archive `ssp`, one archive per variant into `variants_dir`.

    Parameters:
        table: the system table (TOML, as ssp/system.toml).
        fmus: the .fmu files, each named resources/<stem>.fmu in the archive.
        sources: a folder for the generated .ssd and resources/*.ssv.
        ssp: the archive of every variant to write (None: none).
        variants_dir: the folder for <Variant>.ssp archives (None: none).
        options: the table's [options.<name>] merged in, with their sets' values
            (system.with_options; None: none, the build's archives).
    Raises GenerateError or PackageError (freefloat.errors) naming what is wrong.
    """
    write_sources(sources_of(table, fmus, options), Path(sources))
    files = package.entries(str(sources), [str(f) for f in fmus])
    package.check_references(files)
    if ssp is not None:
        package.write_zip(str(ssp), files)
    if variants_dir is not None:
        package.write_variants(str(variants_dir), files)


def sources_of(table: str | Path, fmus: list[str | Path],
               options: dict[str, dict[str, dict[str, object]]] | None = None
               ) -> dict[str, bytes]:
    """Archive-relative name -> content of every source generated from table and FMUs (with
    the table's `options` merged in)."""
    return sources(load(table, [Path(f) for f in fmus], options=options))


if __name__ == "__main__":
    sys.exit(main())
