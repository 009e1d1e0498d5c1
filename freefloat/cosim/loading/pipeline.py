"""Loading a run as a pipeline: each stage one module, entered once, its output the next
stage's input.

    open the archive safely     archive.open_variant   -> OpenedVariant
    read the system description ssp.read_system        -> SystemSpec
                                 (ssp2.read_system for SSP 2.0)
    (replace components         replace.replace_components -> SystemSpec, Check:
                                 users' FMUs opened by archive.open_user_fmu, --replace)
    bind components and units   binding.bind           -> BoundSystem
    schedule                    graph.schedule_system  -> Schedule
    allocate                    buffers.allocate       -> Buffers

No stage calls back into an earlier one; each reads only what the one before handed on.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Sequence

from freefloat.cosim.isolation.client import isolation
from freefloat.cosim.loading import ssp2
from freefloat.cosim.loading.archive import SspArchive, open_user_fmu, open_variant
from freefloat.cosim.loading.binding import BoundSystem, bind
from freefloat.cosim.loading.buffers import Buffers, allocate
from freefloat.cosim.loading.graph import Schedule, schedule_system
from freefloat.cosim.loading.replace import Check, check_variant, read_fmu, replace_components
from freefloat.cosim.loading.ssp import SystemSpec
from freefloat.cosim.loading.ssp import parameter_values as _ssp1_values
from freefloat.cosim.loading.ssp import read_system as _read_ssp1
from freefloat.errors import ReplaceError

#: --replace as given: component -> the user's FMU file
Replacements = Mapping[str, "str | Path"]


def read_system(opened) -> SystemSpec:
    """Stage 2: ssp.read_system, or ssp2.read_system for an SSP 2.0 variant."""
    return (ssp2.read_system if ssp2.is_ssp2(opened) else _read_ssp1)(opened)


def parameter_values(archive: SspArchive, rel: str) -> list[tuple[str, str]]:
    """(name, value text) of an archive's .ssv: ssp.parameter_values, or for an SSP 2.0 set
    its values element by element (ssp2.set_parameters)."""
    tree = archive.parameter_set(rel)
    if tree.getroot().get("version") != "2.0":
        return _ssp1_values(archive, rel)
    return [(p.name, p.value) for p in ssp2.set_parameters(tree, rel)]


@dataclass
class LoadedRun:
    """Everything a run is built from, before any FMU is loaded."""
    archive: SspArchive        # the extraction; close() removes it
    spec: SystemSpec
    system: BoundSystem
    schedule: Schedule
    buffers: Buffers
    check: Check | None = None  # the replacements' compatibility check, with replace
    owned: bool = True          # the extraction is the run's own (closed with it)


def load_run(ssp: str | Path | SspArchive, variant: str | None = None,
             overrides: Sequence[str] | Mapping[str, object] = (),
             record: Sequence[str] | None = None,
             workdir: str | Path | None = None, replace: Replacements | None = None,
             isolate: object = None, timeout: float | None = None) -> LoadedRun:
    """The five stages for one variant of an archive, with components replaced by users' FMUs
    between the second and the third (see Master for the parameters). On any error the
    extraction is removed before the error propagates (ssp an SspArchive: its owner's, used
    as it is and left open)."""
    owned = not isinstance(ssp, SspArchive)
    archive = SspArchive(ssp, workdir) if owned else ssp
    try:
        opened = open_variant(archive, variant)
        spec, check = _replaced(archive, opened, read_system(opened), replace)
        system = bind(opened, spec, overrides)
        system.isolation = isolation(isolate, list(system.components),
                                     list(replace or ()), timeout)
        schedule = schedule_system(system)
        return LoadedRun(archive, spec, system, schedule, allocate(system, schedule, record),
                         check, owned)
    except BaseException:
        if owned:
            archive.close()
        raise


def _replaced(archive: SspArchive, opened, spec: SystemSpec, replace: Replacements | None
              ) -> tuple[SystemSpec, Check | None]:
    """The system description with the users' FMUs in place of their components (none: as it
    is) and the compatibility check; a replacement that does not fit raises naming the
    variants where it would."""
    if not replace:
        return spec, None
    fmus, mds = open_replacements(archive, replace)
    try:
        return replace_components(opened, spec, fmus, mds)
    except ReplaceError as e:
        raise _with_variants(e, archive, fmus, mds) from None


def open_replacements(archive: SspArchive, replace: Replacements) -> tuple[dict, dict]:
    """Each user's FMU opened (stage 1) and its model description read and accepted."""
    fmus = {c: open_user_fmu(archive, c, f) for c, f in replace.items()}
    return fmus, {c: read_fmu(f, c) for c, f in fmus.items()}


def _with_variants(e: ReplaceError, archive: SspArchive, fmus: dict, mds: dict
                   ) -> ReplaceError:
    """The error of a replacement that does not fit, with the variants where it would."""
    if e.check is None:
        return e
    fit = runnable_variants(archive, fmus, mds)
    where = (f"variants that can run with it: {', '.join(fit)}" if fit
             else "no variant of the archive can run with it")
    return ReplaceError(f"{e.check.variant}: {e} ({where}; `freefloat check` prints the "
                        "table)", e.check)


def runnable_variants(archive: SspArchive, fmus: dict, mds: dict) -> list[str]:
    """The archive's variants in which the replacements pass the check."""
    out = []
    for v in archive.variants():
        try:
            if not check_variant(read_variant(archive, v), fmus, mds)[1].errors:
                out.append(v)
        except ReplaceError:  # a variant without the component
            continue
    return out


def check_replacements(ssp: str | Path, variant: str | None, replace: Replacements,
                       workdir: str | Path | None = None) -> tuple[Check, list[str]]:
    """`freefloat check`: the compatibility table of the replacements in a variant, and the
    variants where they pass; nothing is bound or run. Raises ReplaceError only for an FMU
    the master cannot run at all (platform, FMI version, kind)."""
    with SspArchive(ssp, workdir) as archive:
        fmus, mds = open_replacements(archive, replace)
        check = check_variant(read_variant(archive, variant), fmus, mds)[1]
        if not check.errors:  # the binding's own checks (units of both ends) as well
            opened = open_variant(archive, variant)
            spec, _ = replace_components(opened, read_system(opened), fmus, mds)
            bind(opened, spec)
        return check, runnable_variants(archive, fmus, mds)


def read_variant(archive: SspArchive, variant: str | None = None) -> SystemSpec:
    """Stages 1 and 2 on an open archive: a variant's system description."""
    return read_system(open_variant(archive, variant, fmus=False))


def bind_variant(archive: SspArchive, variant: str | None = None,
                 overrides: Sequence[str] | Mapping[str, object] = (),
                 replace: Replacements | None = None) -> BoundSystem:
    """Stages 1 to 3 on an open archive: a variant bound to its FMUs (with replacements)."""
    opened = open_variant(archive, variant)
    spec, _ = _replaced(archive, opened, read_system(opened), replace)
    return bind(opened, spec, overrides)
