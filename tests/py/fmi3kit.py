"""Helpers for the tests of the FMI 3.0 FMUs (DESIGN §19): the FMI 3.0 FMUs the build makes
(<build>/fmus/manifest_fmi3.txt), and Slave3, one instance through fmpy's FMU3Slave with a
logger that records every message, values by name (an array name gives all its elements)."""

from __future__ import annotations

import pathlib
from dataclasses import dataclass, field

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi3 import FMU3Slave

OK, WARNING, DISCARD, ERROR, FATAL = 0, 1, 2, 3, 4


def fmi3_manifest(build_dir: pathlib.Path) -> dict[str, pathlib.Path]:
    """name -> dist/fmi3/<name>.fmu for every FMI 3.0 FMU the configured build makes."""
    path = build_dir / "fmus" / "manifest_fmi3.txt"
    assert path.is_file(), f"{path} is missing: configure and build first (make build)"
    rows = [line.split(" ", 2) for line in path.read_text().splitlines() if line.strip()]
    return {name: pathlib.Path(fmu) for name, kind, fmu in rows if kind == "fmi3"}


@dataclass
class Log3:
    records: list[tuple[int, str, str]] = field(default_factory=list)

    def __call__(self, env, status, category, message):
        self.records.append((status, category.decode(), message.decode()))

    def messages(self, status: int | None = None) -> list[str]:
        return [m for s, _, m in self.records if status is None or s == status]


class Slave3:
    """One FMI 3.0 co-simulation instance of an extracted FMU."""

    def __init__(self, unzipped: pathlib.Path, name: str = "inst", token: str | None = None):
        self.md = read_model_description(str(unzipped))
        self.var = {v.name: v for v in self.md.modelVariables}
        self.log = Log3()
        self.slave = FMU3Slave(guid=token or self.md.guid, unzipDirectory=str(unzipped),
                               modelIdentifier=self.md.coSimulation.modelIdentifier,
                               instanceName=name)
        self.slave.instantiate(logMessage=self.log)

    def size(self, name: str) -> int:
        v = self.var[name]
        n = 1
        for d in v.dimensions:
            n *= int(d.start) if d.start is not None else int(
                next(x for x in self.md.modelVariables
                     if x.valueReference == d.valueReference).start)
        return n

    def get(self, name: str) -> np.ndarray:
        v = self.var[name]
        getter = {"Float64": self.slave.getFloat64, "Int32": self.slave.getInt32,
                  "UInt64": self.slave.getUInt64, "Boolean": self.slave.getBoolean,
                  "Enumeration": self.slave.getInt64}[v.type]
        return np.asarray(getter([v.valueReference], self.size(name)))

    def set(self, name: str, values) -> None:
        v = self.var[name]
        setter = {"Float64": self.slave.setFloat64, "Int32": self.slave.setInt32,
                  "Boolean": self.slave.setBoolean, "Enumeration": self.slave.setInt64}[v.type]
        setter([v.valueReference], list(np.atleast_1d(values)))

    def start(self, stop_time: float | None = None, **params) -> None:
        self.slave.enterInitializationMode(startTime=0.0, stopTime=stop_time)
        for name, value in params.items():
            self.set(name, value)
        self.slave.exitInitializationMode()

    def status(self, function: str, *args) -> int:
        """fmi3<function>(instance, *args) -> its status (fmpy raises above Warning)."""
        try:
            return getattr(self.slave, "fmi3" + function)(self.slave.component, *args)
        except FMICallException as e:
            return e.status

    def free(self) -> None:
        self.slave.freeInstance()


def extract_to(fmu: pathlib.Path, where: pathlib.Path) -> pathlib.Path:
    assert fmu.is_file(), f"{fmu} is missing: build first (make build)"
    return pathlib.Path(extract(str(fmu), unzipdir=str(where)))
