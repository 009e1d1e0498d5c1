"""The profiles of tests/fmu_runner's fmu_runner3 (an FMI 3.0 binary alone): the profile of an
FMU's FMI 2.0 form (tests/py/fmurun.py: the inputs of a recorded closed-loop run, the plant once
per actuation mode) carried over to its FMI 3.0 form by variable name, an FMI 2.0 scalar
``x[k]`` being element k of the FMI 3.0 array ``x`` where the FMI 3.0 form has one. The outputs
of the two forms are then column for column the same variables."""

from __future__ import annotations

import pathlib
from dataclasses import dataclass

import numpy as np
from fmpy import read_model_description
from fmurun import STEP, profiles


@dataclass
class Profile3:
    name: str                          # e.g. "plant-torque"
    token: str
    int64s: dict[int, int]             # start values set before initialization (Enumeration)
    int32s: dict[int, int]
    inputs: list[tuple[int, int]]      # (value reference, element count) of each row's inputs
    outputs: list[tuple[int, int]]
    output_names: list[str]            # the FMI 2.0 names of the output elements, in order
    rows: np.ndarray                   # STEPS x (the inputs' elements)
    resources: str | None = None       # the resourcePath (a native path ending in a separator)

    def write(self, path: pathlib.Path) -> pathlib.Path:
        lines = [f"token {self.token}", f"step {STEP!r}"]
        if self.resources is not None:
            lines.append(f"resources {self.resources}")
        lines += [f"int64 {vr} {n}" for vr, n in self.int64s.items()]
        lines += [f"int32 {vr} {n}" for vr, n in self.int32s.items()]
        for key, refs in (("inputs", self.inputs), ("outputs", self.outputs)):
            lines.append(" ".join(map(str, [key, len(refs), *[x for r in refs for x in r]])))
        lines += ["row " + " ".join(repr(float(x)) for x in row) for row in self.rows]
        path.write_text("\n".join(lines) + "\n")
        return path


def elements(md3, v) -> list[str]:
    """The FMI 2.0 names of an FMI 3.0 variable's elements (its own name for a scalar)."""
    if not v.dimensions:
        return [v.name]
    by_vr = {w.valueReference: w for w in md3.modelVariables}
    count = 1
    for d in v.dimensions:
        count *= int(d.start) if d.start is not None else int(by_vr[d.valueReference].start)
    return [f"{v.name}[{k}]" for k in range(1, count + 1)]


def profiles3(fmu2: pathlib.Path, fmu3: pathlib.Path, ssp: pathlib.Path
              ) -> list[tuple[object, Profile3]]:
    """(the FMI 2.0 profile, the same as an FMI 3.0 profile) of each profile of fmu2."""
    md2 = read_model_description(str(fmu2))
    md3 = read_model_description(str(fmu3))
    names2 = {v.valueReference: v.name for v in md2.modelVariables if v.type == "Real"}
    ints2 = {v.valueReference: v.name for v in md2.modelVariables if v.type != "Real"}
    ints3 = {v.name: v for v in md3.modelVariables}
    ins = [v for v in md3.modelVariables if v.causality == "input" and v.type == "Float64"]
    outs = [v for v in md3.modelVariables if v.causality == "output" and v.type == "Float64"]
    result = []
    for p in profiles(fmu2, ssp):
        columns = {names2[vr]: p.rows[:, j] for j, vr in enumerate(p.inputs)}
        inputs = [(v.valueReference, len(elements(md3, v))) for v in ins]
        rows = np.column_stack([columns[n] for v in ins for n in elements(md3, v)]) \
            if ins else np.empty((len(p.rows), 0))
        int64s, int32s = {}, {}
        for vr, n in p.integers.items():
            v3 = ints3[ints2[vr]]
            (int64s if v3.type == "Enumeration" else int32s)[v3.valueReference] = n
        output_names = [n for v in outs for n in elements(md3, v)]
        assert sorted(output_names) == sorted(p.output_names), "the two forms' outputs differ"
        result.append((p, Profile3(
            name=p.name, token=md3.instantiationToken, int64s=int64s, int32s=int32s,
            inputs=inputs, outputs=[(v.valueReference, len(elements(md3, v))) for v in outs],
            output_names=output_names, rows=rows)))
    return result
