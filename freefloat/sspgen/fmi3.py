"""The FMI 3.0 FMUs as the SSP generator reads them: each model description seen element by
element, so that the system table (ssp/system.toml) resolves against them as against the FMI
2.0 FMUs, with the arrays each element belongs to (DESIGN §19).

An FMI 3.0 array variable `q` of dimension 7 is seen as the elements `q[1]` .. `q[7]`, the
names of the FMI 2.0 form of the same variable table, each with its share of the start value;
a scalar is itself. `system.System` then resolves connections, bindings and parameter sets on
elements, and ssp2.py writes them back whole, one connector, connection or parameter per FMI
3.0 variable. Standard library only.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

from freefloat.errors import GenerateError
from freefloat.sspgen.system import BASE_UNIT_ATTRIBUTES, Fmu, Variable

#: FMI 3.0 type -> the FMI 2.0 type the table's checks know (system.SSV_TYPES).
TYPES = {"Float64": "Real", "Float32": "Real", "Int32": "Integer", "Int64": "Integer",
         "Boolean": "Boolean", "String": "String", "Enumeration": "Enumeration"}


@dataclass
class Array:
    """One FMI 3.0 variable: its type and the element names the table sees of it."""
    name: str
    type: str                 # Float64, Int32, Boolean, Enumeration, ...
    elements: list[str]
    shape: list[int] = field(default_factory=list)  # [] for a scalar


@dataclass
class Fmu3(Fmu):
    arrays: dict[str, Array] = field(default_factory=dict)   # FMI 3.0 variable by name
    owner: dict[str, str] = field(default_factory=dict)      # element -> FMI 3.0 variable


def _shape(var: ET.Element, by_vr: dict[str, ET.Element], where: str) -> list[int]:
    shape = []
    for d in var.iterfind("Dimension"):
        if d.get("start") is not None:
            shape.append(int(d.get("start")))
        elif d.get("valueReference") in by_vr and by_vr[d.get("valueReference")].get("start"):
            shape.append(int(by_vr[d.get("valueReference")].get("start")))
        else:
            raise GenerateError(f"{where}: '{var.get('name')}' has a Dimension of no size")
    return shape


def read_fmu3(path: str | Path) -> Fmu3:
    """An FMI 3.0 FMU's model description, element by element, with its arrays."""
    path = Path(path)
    with zipfile.ZipFile(path) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    if root.get("fmiVersion", "").split(".")[0] != "3":
        raise GenerateError(f"{path.name}: fmiVersion {root.get('fmiVersion')!r}, not FMI 3.0")
    units = {}
    for u in root.iterfind("UnitDefinitions/Unit"):
        base = u.find("BaseUnit")
        units[u.get("name")] = {} if base is None else {
            k: v for k, v in base.attrib.items() if k in BASE_UNIT_ATTRIBUTES}
    defs = root.find("TypeDefinitions")
    declared = {t.get("name"): t for t in (defs if defs is not None else [])}
    mv = root.find("ModelVariables")
    by_vr = {v.get("valueReference"): v for v in mv}
    fmu = Fmu3(path.stem, root.get("description") or root.get("modelName"), {}, units, None)
    for el in mv:
        name, type_ = el.get("name"), el.tag
        decl = declared.get(el.get("declaredType"))
        unit = el.get("unit") or (decl.get("unit") if decl is not None else None)
        items = ({i.get("value"): i.get("name") for i in decl.iterfind("Item")}
                 if decl is not None and type_ == "Enumeration" else {})
        shape = _shape(el, by_vr, path.name)
        count = 1
        for n in shape:
            count *= n
        starts = (el.get("start") or "").split() if el.get("start") is not None else []
        if shape and starts and len(starts) != count:
            raise GenerateError(f"{path.name}: '{name}' has {len(starts)} start values for "
                                f"{count} elements")
        names = [f"{name}[{k}]" for k in range(1, count + 1)] if shape else [name]
        for k, element in enumerate(names):
            start = starts[k] if shape and starts else el.get("start")
            fmu.variables[element] = Variable(element, el.get("causality", "local"),
                                              TYPES.get(type_, type_), unit, start, items)
            fmu.owner[element] = name
        fmu.arrays[name] = Array(name, type_, names, shape)
    de = root.find("DefaultExperiment")
    fmu.experiment = None if de is None else (de.get("startTime", "0"), de.get("stopTime"))
    return fmu
