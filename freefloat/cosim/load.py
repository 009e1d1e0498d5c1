"""Loading a run as a pipeline: each stage one module, entered once, its output the next
stage's input.

    open the archive safely     archive.open_variant   -> OpenedVariant
    read the system description ssp.read_system        -> SystemSpec
    bind components and units   binding.bind           -> BoundSystem
    schedule                    graph.schedule_system  -> Schedule
    allocate                    buffers.allocate       -> Buffers

No stage calls back into an earlier one; each reads only what the one before handed on.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Sequence

from freefloat.cosim.archive import SspArchive, open_variant
from freefloat.cosim.binding import BoundSystem, bind
from freefloat.cosim.buffers import Buffers, allocate
from freefloat.cosim.graph import Schedule, schedule_system
from freefloat.cosim.ssp import SystemSpec, read_system


@dataclass
class LoadedRun:
    """Everything a run is built from, before any FMU is loaded."""
    archive: SspArchive        # the extraction; close() removes it
    spec: SystemSpec
    system: BoundSystem
    schedule: Schedule
    buffers: Buffers


def load_run(ssp: str | Path, variant: str | None = None,
             overrides: Sequence[str] | Mapping[str, object] = (),
             record: Sequence[str] | None = None,
             workdir: str | Path | None = None) -> LoadedRun:
    """The five stages for one variant of an archive (see Master for the parameters). On any
    error the extraction is removed before the error propagates."""
    archive = SspArchive(ssp, workdir)
    try:
        opened = open_variant(archive, variant)
        spec = read_system(opened)
        system = bind(opened, spec, overrides)
        schedule = schedule_system(system)
        return LoadedRun(archive, spec, system, schedule, allocate(system, schedule, record))
    except BaseException:
        archive.close()
        raise


def read_variant(archive: SspArchive, variant: str | None = None) -> SystemSpec:
    """Stages 1 and 2 on an open archive: a variant's system description."""
    return read_system(open_variant(archive, variant, fmus=False))


def bind_variant(archive: SspArchive, variant: str | None = None,
                 overrides: Sequence[str] | Mapping[str, object] = ()) -> BoundSystem:
    """Stages 1 to 3 on an open archive: a variant bound to its FMUs."""
    opened = open_variant(archive, variant)
    return bind(opened, read_system(opened), overrides)
