"""An FMI 3.0 co-simulation FMU as the master's stages see an FMU: element by element
(DESIGN §19).

fmpy reads an FMI 3.0 model description with its arrays (`q` of dimension 7, `Kv` of 6, ...).
The stages after this one (binding, graph, buffers, the record, the sums) work on scalar
names, so the model description is presented as the FMI 2.0 form of the same variable table
presents it: an array `q` as the elements `q[1]` .. `q[7]`, typed Real, Integer, Boolean or
Enumeration, each with its share of the start value and as value reference that of the table's
element (the array's value reference + k - 1: DESIGN §19 gives an FMI 3.0 variable the value
reference of its first element). `Elements` keeps what the FMI 3.0 calls need: per element
value reference its variable, index and type; `compress` turns a list of element value
references (all elements of each array, in order) into the variables' value references that
fmi3GetFloat64/fmi3SetFloat64 take, with the element count as nValues.
"""

from __future__ import annotations

import copy
import ctypes
from dataclasses import dataclass, field

from fmpy.model_description import ModelDescription, ModelVariable, Unknown

from freefloat.errors import SspError

#: FMI 3.0 type -> the type the stages know (those of FMI 2.0).
TYPES = {"Float64": "Real", "Float32": "Real", "Int8": "Integer", "UInt8": "Integer",
         "Int16": "Integer", "UInt16": "Integer", "Int32": "Integer", "UInt32": "Integer",
         "Int64": "Integer", "UInt64": "Integer", "Boolean": "Boolean", "String": "String",
         "Binary": "Binary", "Enumeration": "Enumeration", "Clock": "Clock"}


@dataclass
class Elements:
    """The FMI 3.0 variables behind the element view of one model description."""
    of: dict[int, tuple[int, int, int, str]] = field(default_factory=dict)
    # element value reference -> (variable value reference, index, element count, fmi3 type)
    starts: dict[int, str] = field(default_factory=dict)  # element vr -> its start text

    def compress(self, vrs: list[int], where: str) -> list[int]:
        """The variables' value references of a list of element value references that holds
        every element of each of its arrays, in order; raises naming the array otherwise."""
        out, k = [], 0
        while k < len(vrs):
            vr, index, count, _ = self.of[vrs[k]]
            if index != 0 or vrs[k:k + count] != list(range(vrs[k], vrs[k] + count)):
                raise SspError(f"{where}: an FMI 3.0 array is read and written whole (element "
                               f"value reference {vrs[k]} is not the start of all {count})")
            out.append(vr)
            k += count
        return out

    def fmi3_type(self, vr: int) -> str:
        return self.of[vr][3]


def _count(var: ModelVariable) -> int:
    n = 1
    for d in var.shape or ():
        n *= d
    return n


def element_view(md: ModelDescription, where: str) -> tuple[ModelDescription, Elements]:
    """A copy of an FMI 3.0 model description whose variables and outputs are elements, with
    the map back to the FMI 3.0 variables."""
    view, elements = copy.copy(md), Elements()
    by_var: dict[int, list[ModelVariable]] = {}
    variables = []
    for var in md.modelVariables:
        if var.type not in TYPES:
            raise SspError(f"{where}: variable '{var.name}' has type {var.type}, which the "
                           "master does not take")
        count = _count(var) if var.dimensions else 1
        starts = var.start.split() if (var.dimensions and var.start is not None) else None
        items = []
        for k in range(count):
            el = copy.copy(var)
            el.type = TYPES[var.type]
            if var.dimensions:
                el.name = f"{var.name}[{k + 1}]"
                el.valueReference = var.valueReference + k
                el.dimensions, el.shape = [], None
                el.start = starts[k] if starts and len(starts) == count else None
            elements.of[el.valueReference] = (var.valueReference, k, count, var.type)
            if el.start is not None:
                elements.starts[el.valueReference] = el.start
            items.append(el)
        by_var[var.valueReference] = items
        variables += items
    view.modelVariables = variables
    view.outputs = []
    for u in md.outputs:
        deps = None if u.dependencies is None else [
            e for d in u.dependencies for e in by_var[d.valueReference]]
        view.outputs += [Unknown(variable=e, dependencies=deps)
                         for e in by_var[u.variable.valueReference]]
    return view, elements


def vr_array(vrs: list[int]) -> ctypes.Array:
    return (ctypes.c_uint * len(vrs))(*vrs)
