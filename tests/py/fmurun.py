"""One FMU alone through a fixed input profile, by the fmu_runner harness (tests/fmu_runner).

The profile of an FMU is its inputs from a recorded closed-loop run of dist/freefloat.ssp (the
first variant that has the FMU; the outputs of the master's record, mapped through the SSD's
connections and linear transformations), so every FMU sees the signals it sees in a real run;
the plant runs once per actuation mode, with a smooth joint torque and base wrench added. The
same profile drives the linux64 binary natively and the win64 binary under Wine, or the shipped
binary and one built from the FMU's sources/.
"""

from __future__ import annotations

import fcntl
import math
import os
import pathlib
import subprocess
import xml.etree.ElementTree as ET
import zipfile
from dataclasses import dataclass

import numpy as np
from fmpy import read_model_description

from freefloat.cosim.master import simulate

SSD = "{http://ssp-standard.org/SSP1/SystemStructureDescription}"
STEPS = 300      # communication points per profile
STEP = 1e-3      # s, as in the scenarios
WINE = "/usr/lib/wine/wine64"


@dataclass
class Profile:
    name: str                      # e.g. "plant-torque"
    guid: str
    reals: dict[int, float]        # start values set before initialization
    integers: dict[int, int]
    inputs: list[int]              # value references of each row
    outputs: list[int]
    output_names: list[str]
    rows: np.ndarray               # STEPS x len(inputs)

    def write(self, path: pathlib.Path) -> pathlib.Path:
        lines = [f"guid {self.guid}", f"step {STEP!r}"]
        lines += [f"real {vr} {x!r}" for vr, x in self.reals.items()]
        lines += [f"integer {vr} {n}" for vr, n in self.integers.items()]
        lines.append(" ".join(map(str, ["inputs", len(self.inputs), *self.inputs])))
        lines.append(" ".join(map(str, ["outputs", len(self.outputs), *self.outputs])))
        lines += ["row " + " ".join(repr(float(x)) for x in row) for row in self.rows]
        path.write_text("\n".join(lines) + "\n")
        return path


def variant_with(ssp: pathlib.Path, fmu: str) -> tuple[str, ET.Element, str] | None:
    """(variant, its System element, the component name) of the first .ssd using fmu."""
    with zipfile.ZipFile(ssp) as zf:
        names = sorted(n for n in zf.namelist() if n.endswith(".ssd") and "/" not in n)
        names.sort(key=lambda n: n != "SystemStructure.ssd")
        for name in names:
            system = ET.fromstring(zf.read(name)).find(SSD + "System")
            for comp in system.iter(SSD + "Component"):
                if comp.get("source") == f"resources/{fmu}.fmu":
                    return name[:-4], system, comp.get("name")
    return None


def recorded_inputs(ssp: pathlib.Path, fmu: str, md) -> dict[str, np.ndarray]:
    """Input name -> its values at the STEPS communication points of a closed-loop run."""
    found = variant_with(ssp, fmu)
    if found is None:
        return {}
    variant, system, comp = found
    result = simulate(ssp, variant, stop=(STEPS - 1) * STEP, step=STEP)
    inputs = {v.name for v in md.modelVariables if v.causality == "input"}
    out = {}
    for c in system.iter(SSD + "Connection"):
        end = c.get("endConnector")
        if c.get("endElement") != comp or end not in inputs:
            continue
        x = np.asarray(result.data[f"{c.get('startElement')}.{c.get('startConnector')}"])
        lin = c.find(f"{SSD}LinearTransformation")
        if lin is not None:
            x = float(lin.get("factor", 1)) * x + float(lin.get("offset", 0))
        out[end] = x[:STEPS]
    return out


def profiles(fmu_path: pathlib.Path, ssp: pathlib.Path) -> list[Profile]:
    """The profiles of one FMU: one, or one per actuation mode for an FMU that has them."""
    md = read_model_description(str(fmu_path))
    name = md.coSimulation.modelIdentifier
    recorded = recorded_inputs(ssp, name, md)
    t = np.arange(STEPS) * STEP
    ins = [v for v in md.modelVariables if v.causality == "input" and v.type == "Real"]
    outs = [v for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
    rows = np.empty((STEPS, len(ins)))
    for j, v in enumerate(ins):
        rows[:, j] = recorded.get(v.name, np.full(STEPS, float(v.start or 0.0)))
    modes = [(None, None)]
    for v in md.modelVariables:
        if v.name == "actuation":
            modes = [(v.valueReference, (int(it.value), it.name)) for it in v.declaredType.items]
    result = []
    for vr, mode in modes:
        r = rows.copy()
        if mode is not None:
            # Unconnected in the closed loop: a smooth torque (N.m) and base wrench to drive the
            # torque and servo modes; the acceleration mode ignores tau.
            for j, v in enumerate(ins):
                k = int(v.name[v.name.index("[") + 1:-1]) if "[" in v.name else 1
                if v.name.startswith("tau["):
                    r[:, j] += 2.0 * math.sin(k) * np.sin(2 * math.pi * (k + 1) * t / 0.3)
                elif v.name.startswith("base_wrench["):
                    r[:, j] += 5.0 * np.cos(2 * math.pi * k * t / 0.3)
        result.append(Profile(
            name=name if mode is None else f"{name}-{mode[1]}", guid=md.guid, reals={},
            integers={} if mode is None else {vr: mode[0]},
            inputs=[v.valueReference for v in ins], outputs=[v.valueReference for v in outs],
            output_names=[v.name for v in outs], rows=r))
    return result


@dataclass
class RunResult:
    outputs: np.ndarray   # (STEPS + 1) x len(profile.outputs)
    stdout: str
    stderr: str


def run(runner: list[str], binary: pathlib.Path, profile: pathlib.Path, out: pathlib.Path,
        env: dict[str, str] | None = None, wine: bool = False) -> RunResult:
    """runner + [binary, profile, out] (as Windows paths under Wine); asserts success and
    returns the outputs written."""
    args = [windows_path(x) if wine else str(x) for x in (binary, profile, out)]
    proc = subprocess.run([*runner, *args], capture_output=True, text=True, env=env,
                          timeout=600)
    assert proc.returncode == 0, f"{' '.join(runner)} {binary}: {proc.stderr[-2000:]}"
    return RunResult(np.loadtxt(out, ndmin=2), proc.stdout, proc.stderr)


def windows_path(path: pathlib.Path | str) -> str:
    """The Wine path of a Unix path (Wine maps / to drive Z:)."""
    return "Z:" + str(pathlib.Path(path).resolve()).replace("/", "\\")


def wine_env(build_dir: pathlib.Path) -> dict[str, str]:
    """Environment with a Wine prefix of the build's own, created once (under a lock, since
    pytest-xdist workers start together); no debug output, no Mono or Gecko installers."""
    prefix = build_dir / "wineprefix"
    env = dict(os.environ, WINEPREFIX=str(prefix), WINEDEBUG="-all",
               WINEDLLOVERRIDES="mscoree,mshtml=")
    with open(build_dir / "wineprefix.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not (prefix / "system.reg").is_file():
            subprocess.run([WINE, "wineboot", "-i"], env=env, check=True, capture_output=True,
                           timeout=300)
            subprocess.run(["/usr/lib/wine/wineserver", "-w"], env=env, timeout=300)
    return env
