"""Builds small SSP archives in temporary directories for the master's tests.

A system is described in a few Python lines (components with their FMU file and connectors,
connections, parameters) and written as a valid SSP 1.0 .ssd plus archive, so that each test
can break exactly one thing (a unit, a missing FMU, a loop) and check the message.
"""

from __future__ import annotations

import zipfile
from dataclasses import dataclass, field
from pathlib import Path

SSD_NS = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSC_NS = "http://ssp-standard.org/SSP1/SystemStructureCommon"
SSV_NS = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"

UNIT_DEFS = {"1": "", "m": 'm="1"', "mm": 'm="1" factor="0.001"', "s": 's="1"',
             "rad": 'rad="1"', "kg": 'kg="1"', "m/s": 'm="1" s="-1"'}


@dataclass
class Comp:
    name: str
    fmu: str                                  # file name under resources/
    connectors: list[tuple[str, str, str]]    # (name, kind, unit)
    parameters: dict[str, float] = field(default_factory=dict)


def ssd_text(comps: list[Comp], connections: list[tuple[str, str, str, str, str]],
             name: str = "test", stop: float = 1.0) -> str:
    """connections: (start element, start connector, end element, end connector,
    extra XML inside the Connection, e.g. a LinearTransformation)."""
    units = sorted({u for c in comps for _, _, u in c.connectors})
    out = ['<?xml version="1.0" encoding="UTF-8"?>',
           f'<ssd:SystemStructureDescription xmlns:ssd="{SSD_NS}" xmlns:ssc="{SSC_NS}" '
           f'xmlns:ssv="{SSV_NS}" version="1.0" name="{name}">',
           '<ssd:System name="S"><ssd:Elements>']
    for c in comps:
        out.append(f'<ssd:Component name="{c.name}" source="resources/{c.fmu}">')
        if c.connectors:
            out.append("<ssd:Connectors>")
            out += [f'<ssd:Connector name="{n}" kind="{k}"><ssc:Real unit="{u}"/>'
                    '</ssd:Connector>' for n, k, u in c.connectors]
            out.append("</ssd:Connectors>")
        if c.parameters:
            out.append('<ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>'
                       '<ssv:ParameterSet version="1.0" name="p"><ssv:Parameters>')
            out += [f'<ssv:Parameter name="{k}"><ssv:Real value="{v!r}"/></ssv:Parameter>'
                    for k, v in c.parameters.items()]
            out.append('</ssv:Parameters></ssv:ParameterSet></ssd:ParameterValues>'
                       '</ssd:ParameterBinding></ssd:ParameterBindings>')
        out.append("</ssd:Component>")
    out.append("</ssd:Elements>")
    if connections:
        out.append("<ssd:Connections>")
        out += [f'<ssd:Connection startElement="{a}" startConnector="{b}" endElement="{c}" '
                f'endConnector="{d}">{extra}</ssd:Connection>' for a, b, c, d, extra in connections]
        out.append("</ssd:Connections>")
    out.append("</ssd:System>")
    if units:
        out.append("<ssd:Units>")
        out += [f'<ssc:Unit name="{u}"><ssc:BaseUnit {UNIT_DEFS[u]}/></ssc:Unit>' for u in units]
        out.append("</ssd:Units>")
    out.append(f'<ssd:DefaultExperiment startTime="0" stopTime="{stop!r}"/>')
    out.append("</ssd:SystemStructureDescription>")
    return "\n".join(out)


def write_ssp(path: Path, ssd: str, fmus: dict[str, Path], extra: dict[str, bytes] | None = None,
              ssd_name: str = "SystemStructure.ssd") -> Path:
    """An archive with the .ssd at the root and each FMU as resources/<name>."""
    with zipfile.ZipFile(path, "w") as zf:
        zf.writestr(ssd_name, ssd)
        for name, src in fmus.items():
            zf.write(src, f"resources/{name}")
        for name, data in (extra or {}).items():
            zf.writestr(name, data)
    return path


def files_under(root: Path) -> set[Path]:
    return {p for p in root.rglob("*")}
