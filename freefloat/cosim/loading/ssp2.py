"""Stage 2 for an SSP 2.0 system description (version="2.0", DESIGN §19), read with lxml.

fmpy's SSD reader (fmpy.ssp.ssd, used by ssp.py for SSP 1.0) does not read SSP 2.0: it
validates every bound .ssv against the SSP 1.0 schema, which has no `ssv:Float64` nor
`ssc:Dimension`, and knows the connector and parameter types of SSP 1.0 only. So the
documents that stage 1 validated against the SSP 2.0 schemas (archive.py, ssp2_schema/, the
standard's own) are read here, per the standard (§5 SSD, §6 SSV):

- a connector is typed by one of `ssc:Real`, `ssc:Float64`, `ssc:Int32`, ... and is an array
  when it has `ssc:Dimension size` elements (a `sizeConnector` is refused: our FMUs' sizes are
  constants);
- a connection without startIndices/endIndices joins two connectors whole: two arrays of one
  size element by element (indices are refused);
- an `ssv:Parameter` of an array has its values space-separated in row-major order and its
  `ssc:Dimension`s.

The result is the SystemSpec of ssp.py, element by element as the FMI 3.0 FMUs are seen
(fmi3.py): an array connector `q` of 7 is the connectors `q[1]` .. `q[7]`, a whole connection
seven, a parameter of 3 values three, with the FMI 2.0 type names (Float64 is Real).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from lxml import etree

from freefloat.cosim.loading.fmi3 import TYPES
from freefloat.cosim.loading.ssp import (
    NS,
    ComponentSpec,
    Connection,
    Connector,
    ParameterValue,
    SystemSpec,
    UnitDef,
    _SsdReader,
    _units,
)
from freefloat.errors import SspError

if TYPE_CHECKING:
    from freefloat.cosim.loading.archive import OpenedVariant


def is_ssp2(opened: OpenedVariant) -> bool:
    return opened.tree.getroot().get("version") == "2.0"


def _type(el: etree._Element, where: str) -> tuple[str | None, str | None, int]:
    """(type, unit name, element count) of a connector or parameter."""
    typ, unit = None, None
    for t in el:
        if not isinstance(t.tag, str):  # a comment or processing instruction
            continue
        tag = etree.QName(t).localname
        if tag in TYPES:
            typ, unit = tag, t.get("unit")
            break
    count = 1
    for d in el.findall("ssc:Dimension", NS):
        if d.get("size") is None:
            raise SspError(f"{where}: a Dimension without a size (sizeConnector) is not "
                           "supported")
        count *= int(d.get("size"))
    shaped = el.find("ssc:Dimension", NS) is not None
    return typ, unit, count if shaped else 0


def _names(name: str, count: int) -> list[str]:
    return [f"{name}[{k}]" for k in range(1, count + 1)] if count else [name]


class Ssd2Reader:
    def __init__(self, opened: OpenedVariant) -> None:
        self.opened, self.name, self.root = opened, opened.ssd, opened.tree.getroot()
        self.units = _units(self.root, "ssd:Units/ssc:Unit")
        self.sizes: dict[tuple[str, str], int] = {}  # (component, connector) -> count (0: scalar)

    def read(self) -> SystemSpec:
        sys_el = self.root.find("ssd:System", NS)
        check = _SsdReader(self.opened)
        check._reject_unsupported(sys_el)
        check._check_unique_names(sys_el)
        if sys_el.find("ssd:ParameterBindings", NS) is not None:
            raise SspError(f"{self.name}: system-level parameter bindings are not supported in "
                           "an SSP 2.0 archive")
        comps = {}
        for el in sys_el.findall("ssd:Elements/ssd:Component", NS):
            comps[el.get("name")] = self._component(el)
        conns = []
        for el in sys_el.findall("ssd:Connections/ssd:Connection", NS):
            conns += self._connections(el, comps)
        start, stop = 0.0, None
        de = self.root.find("ssd:DefaultExperiment", NS)
        if de is not None:
            start = float(de.get("startTime", 0.0))
            stop = float(de.get("stopTime")) if de.get("stopTime") is not None else None
        return SystemSpec(self.name, sys_el.get("name"), comps, conns, start, stop)

    def _component(self, el: etree._Element) -> ComponentSpec:
        name = el.get("name")
        spec = ComponentSpec(name, el.get("source"))
        for c in el.findall("ssd:Connectors/ssd:Connector", NS):
            where = f"{self.name}:{c.sourceline}: connector '{name}.{c.get('name')}'"
            typ, unit_name, count = _type(c, where)
            unit = None
            if unit_name is not None:
                if unit_name not in self.units:
                    raise SspError(f"{where} uses unit '{unit_name}', which the SSD's Units "
                                   "element does not define")
                unit = self.units[unit_name]
            self.sizes[name, c.get("name")] = count
            for n in _names(c.get("name"), count):
                spec.connectors[n] = Connector(name, n, c.get("kind"),
                                               TYPES.get(typ) if typ else None, unit)
        for pb in el.findall("ssd:ParameterBindings/ssd:ParameterBinding", NS):
            spec.parameters += self._binding(pb)
        return spec

    def _binding(self, pb: etree._Element) -> list[ParameterValue]:
        src = pb.get("source")
        if src is None or pb.find("ssd:ParameterValues", NS) is not None \
                or pb.find("ssd:ParameterMapping", NS) is not None:
            raise SspError(f"{self.name}:{pb.sourceline}: only a parameter binding to an .ssv "
                           "file (source, no mapping) is supported in an SSP 2.0 archive")
        return set_parameters(self.opened.sets[src], src, pb.get("prefix") or "")

    def _connections(self, el: etree._Element, comps: dict[str, ComponentSpec]
                     ) -> list[Connection]:
        where = f"{self.name}:{el.sourceline}"
        if el.get("startIndices") is not None or el.get("endIndices") is not None:
            raise SspError(f"{where}: connections of array elements (startIndices, endIndices) "
                           "are not supported")
        ends = [(el.get("startElement"), el.get("startConnector")),
                (el.get("endElement"), el.get("endConnector"))]
        for elem, conn in ends:
            if elem not in comps:
                raise SspError(f"{where}: connection names unknown element '{elem}'")
            if (elem, conn) not in self.sizes:
                raise SspError(f"{where}: connection names unknown connector '{elem}.{conn}'")
        na, nb = self.sizes[ends[0]], self.sizes[ends[1]]
        if na != nb:
            raise SspError(f"{where}: connection {'.'.join(ends[0])} -> {'.'.join(ends[1])} joins "
                           f"connectors of {na or 1} and {nb or 1} elements")
        factor, offset = 1.0, 0.0
        lt = el.find("ssc:LinearTransformation", NS)
        if lt is not None:
            factor, offset = float(lt.get("factor", 1.0)), float(lt.get("offset", 0.0))
        elif len(el.findall("ssc:*", NS)):
            raise SspError(f"{where}: only LinearTransformation is supported on connections")
        suppress = el.get("suppressUnitConversion") in ("true", "1")
        return [Connection((ends[0][0], s), (ends[1][0], e), factor, offset, suppress)
                for s, e in zip(_names(ends[0][1], na), _names(ends[1][1], nb))]


def set_parameters(tree: etree._ElementTree, src: str, prefix: str = "") -> list[ParameterValue]:
    """The parameters of an SSP 2.0 .ssv (stage 1 validated it), element by element: an array
    parameter `robot.base.com` of 3 values is `robot.base.com[1]` .. `[3]`."""
    known = _units(tree.getroot(), "ssv:Units/ssc:Unit")
    out = []
    for p in tree.getroot().findall("ssv:Parameters/ssv:Parameter", NS):
        where = f"{src}:{p.sourceline}: parameter '{p.get('name')}'"
        typ, unit_name, count = _type(p, where)
        if typ is None:
            raise SspError(f"{where} has no value element")
        value_el = p.find(f"ssv:{typ}", NS)
        if value_el.get("value") is None:
            raise SspError(f"{where}: no value attribute (Value elements are not "
                           "supported)")
        values = (value_el.get("value") or "").split() if count else [value_el.get("value")]
        if typ == "String" or len(values) != max(count, 1):
            raise SspError(f"{where}: {len(values)} values for {max(count, 1)} elements"
                           if typ != "String" else f"{where}: String parameters are not "
                           "supported")
        unit = None if unit_name is None else known.get(unit_name,
                                                        UnitDef(unit_name, None))
        for n, v in zip(_names(p.get("name"), count), values):
            out.append(ParameterValue(prefix + n, TYPES[typ], v, unit, src))
    return out


def read_system(opened: OpenedVariant) -> SystemSpec:
    """Stage 2 of an SSP 2.0 variant."""
    return Ssd2Reader(opened).read()
