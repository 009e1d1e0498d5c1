"""The master on dist/freefloat.ssp: every variant binds cleanly to the six FMUs, and the
one-line errors name the place when the real archive is broken on purpose."""

from __future__ import annotations

import zipfile
from pathlib import Path

import pytest

from freefloat.errors import ParameterError, SspError, UnitError
from freefloat.master import Master

VARIANTS = ["SystemStructure", "NoAdaptation", "Composite", "GeneralizedJacobian",
            "CompositeFiltered"]


@pytest.fixture(scope="module")
def ssp(dist_dir: Path) -> Path:
    path = dist_dir / "freefloat.ssp"
    assert path.is_file(), f"{path} missing: run make build"
    return path


def _copy(ssp: Path, dest: Path, edit: dict[str, bytes | None]) -> Path:
    """The archive with some entries replaced (bytes) or dropped (None)."""
    with zipfile.ZipFile(ssp) as src, zipfile.ZipFile(dest, "w") as out:
        for info in src.infolist():
            data = edit.get(info.filename, src.read(info))
            if data is not None:
                out.writestr(info, data)
    return dest


@pytest.mark.parametrize("variant", VARIANTS)
def test_every_variant_binds_completely(ssp: Path, variant: str):
    with Master(ssp, variant) as m:
        # every parameter of every .ssv names a variable of its FMU: nothing ignored
        assert m.system.ignored == []
        # robot set: base 10 + 7 links x (mass, com 3, inertia 6, xyz 3, rpy 3) + ee 6 = 128
        # (law 3 binds its filter cutoff too; the sensor is bound to nothing: identity)
        assert {c: len(s.start) for c, s in m.system.components.items()} == {
            "plant": 128 + 10, "controller": 128 + 13,
            "adaptation": 28 if variant == "CompositeFiltered" else 27, "trajectory": 13,
            "sensor": 0}
        # the plant's F/T and acceleration feed through from this point's command, so they
        # are read after it is set, and the sensor passes them through at the same point
        # (its twist, which does not wait for the command, earlier); everything else moves
        # once per step
        assert m.schedule.describe() == (
            "get plant[47]; get adaptation[10]; get trajectory[19]; set controller[56]; "
            "set sensor[6]; get controller[32]; get sensor[6]; set plant[7]; get plant[12]; "
            "set sensor[12]; get sensor[12]; set adaptation[36]")
        assert len(m.system.transfers) == 117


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
