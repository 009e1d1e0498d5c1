"""The master on dist/freefloat.ssp: every variant binds cleanly to the five FMUs, and the
one-line errors name the place when the real archive is broken on purpose."""

from __future__ import annotations

import zipfile
from pathlib import Path

import pytest

from freefloat.cosim.master import Master
from freefloat.errors import ParameterError, SspError, UnitError


def _copy(ssp: Path, dest: Path, edit: dict[str, bytes | None]) -> Path:
    """The archive with some entries replaced (bytes) or dropped (None)."""
    with zipfile.ZipFile(ssp) as src, zipfile.ZipFile(dest, "w") as out:
        for info in src.infolist():
            data = edit.get(info.filename, src.read(info))
            if data is not None:
                out.writestr(info, data)
    return dest


def test_every_variant_binds_completely(ssp: Path, ssp_system):
    """Counts from ssp/system.toml and the FMUs' variables (conftest ssp_system)."""
    for variant, spec in ssp_system.variants.items():
        with Master(ssp, variant) as m:
            # every parameter of every .ssv names a variable of its FMU: nothing ignored
            assert m.system.ignored == []
            bound = {c: len({v.name for s in sets for v, _ in ssp_system.set_values[s]})
                     for c, sets in spec.bindings.items()}
            assert {c: len(s.start) for c, s in m.system.components.items()} == bound
            assert len(m.system.transfers) == len(spec.connections)
            _check_schedule(m, spec)


def _check_schedule(m: Master, spec) -> None:
    """Every Real output read once and every connected input set once per point; a value is
    set after it is read, and an output that feeds through from an input is read after that
    input is set (the plant's F/T and acceleration depend on this point's command)."""
    comps = m.system.components
    got, put = {}, {}
    for k, op in enumerate(m.schedule.ops):
        for v in op.variables:
            assert (op.component, v) not in (got if op.kind == "get" else put)
            (got if op.kind == "get" else put)[(op.component, v)] = k
    assert set(got) == {(c, v.name) for c, s in comps.items() for v in s.md.modelVariables
                        if v.causality == "output" and v.type == "Real"}
    assert set(put) == {c.end for c in spec.connections}
    for c in spec.connections:
        assert got[c.start] < put[c.end], c
    for c, s in comps.items():
        inputs = [v for v in s.md.modelVariables if v.causality == "input"]
        for out in s.md.outputs:
            # FMI 2.0: no dependencies attribute means a dependency on every input
            for dep in inputs if out.dependencies is None else out.dependencies:
                if (c, dep.name) in put:
                    assert put[(c, dep.name)] < got[(c, out.variable.name)], (c, dep.name)


def test_the_guide_shows_the_default_schedule(ssp: Path, repo_root: Path):
    page = repo_root / "docs" / "master.md"  # "How the master runs a system"
    with Master(ssp) as m:
        assert m.schedule.describe() in " ".join(page.read_text().split())


def test_unit_mismatch_names_both_ends(ssp: Path, tmp_path: Path):
    with zipfile.ZipFile(ssp) as z:
        text = z.read("SystemStructure.ssd").decode()
    good = 'startConnector="ee.r[1]" endElement="controller" endConnector="ee.r[1]"'
    assert text.count(good) == 1
    bad = text.replace(good, 'startConnector="q[1]" endElement="controller" '
                             'endConnector="ee.r[1]"')
    broken = _copy(ssp, tmp_path / "units.ssp", {"SystemStructure.ssd": bad.encode()})
    with pytest.raises(UnitError) as err:
        Master(broken)
    assert str(err.value) == ("unit mismatch in SystemStructure.ssd: plant.q[1] [rad] -> "
                              "controller.ee.r[1] [m]")


def test_missing_fmu_names_variant_and_component(ssp: Path, tmp_path: Path):
    broken = _copy(ssp, tmp_path / "nofmu.ssp", {"resources/controller_gj.fmu": None})
    with Master(broken):  # the other variants do not need it
        pass
    with pytest.raises(SspError) as err:
        Master(broken, "GeneralizedJacobian")
    assert str(err.value) == ("GeneralizedJacobian.ssd: component 'controller': "
                              "'resources/controller_gj.fmu' is not in the archive nofmu.ssp")


def test_unknown_variable_in_set(ssp: Path):
    with pytest.raises(ParameterError) as err:
        Master(ssp, overrides=["plant.target.mas=50"])
    assert str(err.value) == ("--set plant.target.mas=50: component 'plant' (plant.fmu) has no "
                              "variable 'target.mas' (did you mean 'target.mass'?)")
