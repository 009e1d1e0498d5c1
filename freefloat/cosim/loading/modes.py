"""Parameters that decide what an FMU reads, and Integer twins of Enumeration parameters: a part
of stage 3 (binding.py) that a model description cannot say.

- An Enumeration parameter `<name>` with an Integer `<name>_code` beside it is one setting
  twice (the FMUs store both in one field: libcosim and other importers without Enumerations
  set the twin). Both given by --set is refused, as any parameter given twice.
- Some inputs are read only under some values of a parameter: the plant reads `qdd_cmd` in the
  acceleration and servo modes and `tau` in the torque and servo modes (fmu/plant/README.md,
  `ports` in fmu/plant/src/plant_model.cpp; READS is a copy of that rule, which the plant's
  model description cannot state). A connected input that the setting leaves unread, or an
  unconnected one that it needs (servo adds `tau` to its torque: its start 0 is the servo
  alone, so only the torque mode needs it), is a notice: the run goes on, and says so.
"""

from __future__ import annotations

import re
from typing import Any, Mapping

# binding.FmuComponent and binding.Transfer, which import this module (so not named here)
FmuComponent = Transfer = Any

#: component -> (parameter, {input array: (the parameter's values under which it is read,
#: those under which it must be connected)})
READS: dict[str, tuple[str, dict[str, tuple[tuple[int, ...], tuple[int, ...]]]]] = {
    "plant": ("actuation", {"qdd_cmd": ((1, 3), (1, 3)), "tau": ((2, 3), (2,))})}

TWIN = "_code"


def twin(comp: FmuComponent, name: str) -> str | None:
    """The other variable of an Enumeration/Integer pair `<name>`, `<name>_code`, or None."""
    other = name.removesuffix(TWIN) if name.endswith(TWIN) else name + TWIN
    pair = {comp.variables.get(name), comp.variables.get(other)}
    if None in pair:
        return None
    kinds = {v.type for v in pair}
    return other if kinds == {"Enumeration", "Integer"} else None


def setting(comp: FmuComponent, name: str) -> int | None:
    """The value a parameter (or its twin) starts with: the last binding or --set of either,
    else the FMU's start value; None when the component has no such variable."""
    names = {name, twin(comp, name) or name}
    given = [value for var, value, _ in comp.start if var.name in names]
    if given:
        return int(given[-1])
    var = comp.variables.get(name)
    return None if var is None or var.start is None else int(float(var.start))


def _item(comp: FmuComponent, name: str, value: int) -> str:
    var = comp.variables[name]
    items = var.declaredType.items if var.declaredType is not None else []
    return next((i.name for k, i in enumerate(items)
                 if int(i.value if i.value is not None else k + 1) == value), str(value))


def notices(comps: Mapping[str, FmuComponent], transfers: list[Transfer]) -> list[str]:
    """What the reading parameters of READS make of the connections: one line a dead
    connected input or a live unconnected one."""
    out = []
    for name, (param, reads) in READS.items():
        comp = comps.get(name)
        value = setting(comp, param) if comp is not None else None
        if value is None:
            continue
        said = f"{name}.{param} = {_item(comp, param, value)}"
        for array, (read, needed) in reads.items():
            elements = sorted((int(m.group(1)), v) for v in comp.variables
                              if (m := re.fullmatch(re.escape(array) + r"\[(\d+)\]", v)))
            if not elements:
                continue
            ports = f"{name}.{array}[{elements[0][0]}..{elements[-1][0]}]"
            sources = sorted({".".join(t.src).split("[")[0] for t in transfers
                              if t.dst[0] == name and t.dst[1].startswith(array + "[")})
            if sources and value not in read:
                out.append(f"{ports} is connected (from {', '.join(sources)}) but {said} does "
                           f"not read it: what {', '.join(sources)} gives has no effect")
            elif not sources and value in needed:
                out.append(f"{ports} drives the joints under {said}, but nothing is connected to "
                           "it: it keeps its start value (or what a scenario sets)")
    return out
