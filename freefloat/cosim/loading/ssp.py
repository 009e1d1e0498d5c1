"""Stage 2 of loading a run: the system description of one variant.

The structure (components, connections, parameter bindings with their .ssv sets) is read by
fmpy's SSD reader (`fmpy.ssp.ssd.handle_system`, the body of `read_ssd`), on documents that
were first parsed here without DTDs and validated against fmpy's SSP schemas. What fmpy does
not read is supplemented from the same documents:

- connector types and units (fmpy keeps name and kind only);
- ssc:LinearTransformation on connections (fmpy looks for it in the ssd namespace, where the
  SSP 1.0 schema never puts it) and suppressUnitConversion;
- the ssd:Units of the SSD and of each .ssv (fmpy reads only the SSD's);
- DefaultExperiment start and stop time;
- variants: any root-level .ssd of the archive (read_ssd opens SystemStructure.ssd only).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from types import SimpleNamespace
from typing import TYPE_CHECKING

from fmpy.ssp import ssd as fssd
from lxml import etree

from freefloat.errors import SspError

if TYPE_CHECKING:  # stage 1's types: this stage reads what it hands on, never calls it
    from freefloat.cosim.loading.archive import OpenedVariant, SspArchive

NS = fssd.ns
FMU_TYPE = "application/x-fmu-sharedlibrary"
SET_TYPE = "application/x-ssp-parameter-set"


@dataclass(frozen=True)
class UnitDef:
    """A unit as the SSD or an .ssv defines it: its name and its ssc:BaseUnit attributes (the
    base-unit exponents, factor and offset, as written), None where no definition is given."""
    name: str
    base: object | None

    def __str__(self) -> str:
        return self.name


@dataclass
class Connector:
    element: str
    name: str
    kind: str             # input, output, parameter, calculatedParameter, inout
    type: str | None      # Real, Integer, Boolean, String, Enumeration, Binary; None = untyped
    unit: UnitDef | None

    @property
    def path(self) -> str:
        return f"{self.element}.{self.name}"


@dataclass
class Connection:
    start: tuple[str, str]  # (element, connector)
    end: tuple[str, str]
    factor: float = 1.0
    offset: float = 0.0
    suppress_unit_conversion: bool = False


@dataclass
class ParameterValue:
    name: str               # variable name in the component
    type: str               # Real, Integer, Boolean, String, Enumeration
    value: str              # as written in the file
    unit: UnitDef | None
    origin: str             # where it came from, for error messages


@dataclass
class ComponentSpec:
    name: str
    source: str             # archive-relative, e.g. resources/plant.fmu
    connectors: dict[str, Connector] = field(default_factory=dict)
    parameters: list[ParameterValue] = field(default_factory=list)  # in precedence order


@dataclass
class SystemSpec:
    ssd: str                # file name inside the archive
    name: str
    components: dict[str, ComponentSpec]
    connections: list[Connection]
    start_time: float
    stop_time: float | None


def parameter_values(archive: SspArchive, rel: str) -> list[tuple[str, str]]:
    """(name, value text) of the parameters of an archive's .ssv, in file order: checked by
    stage 1, read by fmpy's .ssv reader."""
    archive.parameter_set(rel)
    path = archive.file(rel, "parameter set")
    return [(p.name, p.value) for p in fssd.read_ssv(str(path), validate=False).parameters]


def read_system(opened: OpenedVariant) -> SystemSpec:
    """Stage 2: the system description of a variant opened by stage 1, with its parameter
    sets, connectors, connections and unit definitions (converted by the next stage)."""
    return _SsdReader(opened).read()


class _SsdReader:
    def __init__(self, opened: OpenedVariant) -> None:
        self.opened, self.name, self.root = opened, opened.ssd, opened.tree.getroot()
        self.units = _units(self.root, "ssd:Units/ssc:Unit")
        self.ssv_units = {src: _units(tree.getroot(), "ssv:Units/ssc:Unit")
                          for src, tree in opened.sets.items()}

    def read(self) -> SystemSpec:
        sys_el = self.root.find("ssd:System", NS)
        self._reject_unsupported(sys_el)
        # fmpy reads the bound .ssv files straight from the archive; stage 1 checked them.
        self._check_unique_names(sys_el)
        system = fssd.handle_system(sys_el, filename=str(self.opened.archive))
        comps = {c.name: self._component(c, el) for c, el in
                 zip(system.elements, sys_el.findall("ssd:Elements/ssd:Component", NS))}
        self._system_bindings(system, comps)
        conns = [self._connection(c, el, comps) for c, el in
                 zip(system.connections, sys_el.findall("ssd:Connections/ssd:Connection", NS))]
        start, stop = 0.0, None
        de = self.root.find("ssd:DefaultExperiment", NS)
        if de is not None:
            start = float(de.get("startTime", 0.0))
            stop = float(de.get("stopTime")) if de.get("stopTime") is not None else None
        return SystemSpec(self.name, system.name, comps, conns, start, stop)

    def _reject_unsupported(self, sys_el: etree._Element) -> None:
        for tag, what in (("ssd:Elements/ssd:System", "nested systems"),
                          ("ssd:Elements/ssd:SignalDictionaryReference", "signal dictionaries"),
                          ("ssd:SignalDictionaries", "signal dictionaries"),
                          (".//ssd:ParameterMapping", "parameter mappings"),
                          ("ssd:Connectors/ssd:Connector", "system-level connectors")):
            el = sys_el.find(tag, NS)
            if el is not None:
                raise SspError(f"{self.name}:{el.sourceline}: {what} are not supported")
        for c in sys_el.findall("ssd:Elements/ssd:Component", NS):
            if c.get("type", FMU_TYPE) != FMU_TYPE:
                raise SspError(f"{self.name}:{c.sourceline}: component '{c.get('name')}' has "
                               f"type '{c.get('type')}'; only FMUs are supported")
        for pb in sys_el.iter(f"{{{NS['ssd']}}}ParameterBinding"):
            if pb.get("type", SET_TYPE) != SET_TYPE:
                raise SspError(f"{self.name}:{pb.sourceline}: parameter binding of type "
                               f"'{pb.get('type')}' is not supported")

    def _check_unique_names(self, sys_el: etree._Element) -> None:
        """Component names, and connector names within a component, are identifiers."""
        first: dict[str, int] = {}
        for c in sys_el.findall("ssd:Elements/ssd:Component", NS):
            name = c.get("name")
            if name in first:
                raise SspError(f"{self.name}:{c.sourceline}: component name '{name}' is used "
                               f"twice (first at line {first[name]})")
            first[name] = c.sourceline
            seen: dict[str, int] = {}
            for k in c.findall("ssd:Connectors/ssd:Connector", NS):
                if k.get("name") in seen:
                    raise SspError(f"{self.name}:{k.sourceline}: component '{name}' has two "
                                   f"connectors '{k.get('name')}' (first at line "
                                   f"{seen[k.get('name')]})")
                seen[k.get("name")] = k.sourceline

    def _component(self, comp: fssd.Component, el: etree._Element) -> ComponentSpec:
        spec = ComponentSpec(comp.name, comp.source)
        for c in el.findall("ssd:Connectors/ssd:Connector", NS):
            typ, unit = _connector_type(c, self.units, f"{self.name}:{c.sourceline}")
            spec.connectors[c.get("name")] = Connector(comp.name, c.get("name"), c.get("kind"),
                                                       typ, unit)
        for pb, pb_el in zip(comp.parameterBindings,
                             el.findall("ssd:ParameterBindings/ssd:ParameterBinding", NS)):
            spec.parameters += self._binding_values(pb, pb_el)
        return spec

    def _binding_values(self, pb: fssd.ParameterBinding, el: etree._Element
                        ) -> list[ParameterValue]:
        origin = pb.source or f"{self.name}:{el.sourceline}"
        known = self.ssv_units.get(pb.source, self.units)
        out = []
        for pset in pb.parameterValues:
            for p in pset.parameters:
                if p.type is None:
                    raise SspError(f"{origin}: parameter '{p.name}' has no value element")
                unit = None
                if p.unit is not None:
                    unit = known.get(p.unit, UnitDef(p.unit, None))
                out.append(ParameterValue((pb.prefix or "") + p.name, p.type, p.value, unit,
                                          origin))
        return out

    def _system_bindings(self, system: fssd.System, comps: dict[str, ComponentSpec]) -> None:
        # SSP 1.0: system-level names are hierarchical (element.variable) and take precedence
        # over component-level bindings, so they are appended after them.
        sys_el = self.root.find("ssd:System", NS)
        for pb, el in zip(system.parameterBindings,
                          sys_el.findall("ssd:ParameterBindings/ssd:ParameterBinding", NS)):
            for v in self._binding_values(pb, el):
                comp, _, var = v.name.partition(".")
                if comp not in comps or not var:
                    raise SspError(f"{v.origin}: parameter '{v.name}' names no component of "
                                   f"{self.name} (expected <component>.<variable>)")
                v.name = var
                comps[comp].parameters.append(v)

    def _connection(self, c: fssd.Connection, el: etree._Element,
                    comps: dict[str, ComponentSpec]) -> Connection:
        where = f"{self.name}:{el.sourceline}"
        for elem, conn in ((c.startElement, c.startConnector), (c.endElement, c.endConnector)):
            if elem not in comps:
                raise SspError(f"{where}: connection names unknown element '{elem}'")
            if conn not in comps[elem].connectors:
                raise SspError(f"{where}: connection names unknown connector '{elem}.{conn}'")
        conn = Connection((c.startElement, c.startConnector), (c.endElement, c.endConnector))
        lt = el.find("ssc:LinearTransformation", NS)
        if lt is not None:
            conn.factor = float(lt.get("factor", 1.0))
            conn.offset = float(lt.get("offset", 0.0))
        elif len(el.findall("ssc:*", NS)):
            raise SspError(f"{where}: only LinearTransformation is supported on connections")
        conn.suppress_unit_conversion = el.get("suppressUnitConversion") in ("true", "1")
        return conn


def _units(root: etree._Element, xpath: str) -> dict[str, UnitDef]:
    out = {}
    for u in root.findall(xpath, NS):
        attrs = dict(u.attrib)
        base = u.find("ssc:BaseUnit", NS)
        attrs.update(base.attrib)
        out[u.get("name")] = UnitDef(u.get("name"), SimpleNamespace(**attrs))
    return out


def _connector_type(c: etree._Element, known: dict[str, UnitDef], where: str
                    ) -> tuple[str | None, UnitDef | None]:
    for typ in ("Real", "Integer", "Boolean", "String", "Enumeration", "Binary"):
        t = c.find(f"ssc:{typ}", NS)
        if t is None:
            continue
        name = t.get("unit")
        if name is None:
            return typ, None
        if name not in known:
            raise SspError(f"{where}: connector '{c.get('name')}' uses unit '{name}', which "
                           "the SSD's Units element does not define")
        return typ, known[name]
    return None, None
