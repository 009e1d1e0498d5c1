"""build/package_fmu.py: the same inputs give the same bytes, no temporary file is left, and
an FMU whose modelDescription names another binary is refused."""

from __future__ import annotations

import pathlib
import subprocess
import sys
import zipfile

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "build" / "package_fmu.py"


@pytest.fixture(scope="module")
def staged(build_dir: pathlib.Path) -> pathlib.Path:
    stage = build_dir / "tests" / "cpp" / "fmi_probe" / "fmi_probe.fmu.d"
    assert (stage / "modelDescription.xml").is_file(), f"{stage} missing: build first"
    return stage


def package(stage: pathlib.Path, out: pathlib.Path, identifier: str = "fmi_probe"):
    entries = [f"binaries/linux64/fmi_probe.so={stage / 'binaries/linux64/fmi_probe.so'}",
               f"modelDescription.xml={stage / 'modelDescription.xml'}",
               f"documentation/index.html={stage / 'documentation/index.html'}"]
    return subprocess.run([sys.executable, str(SCRIPT), "--output", str(out),
                           "--model-identifier", identifier, *entries],
                          capture_output=True, text=True)


def test_packaging_is_deterministic_and_atomic(staged, tmp_path):
    a, b = tmp_path / "a" / "p.fmu", tmp_path / "b" / "p.fmu"
    assert package(staged, a).returncode == 0
    assert package(staged, b).returncode == 0
    assert a.read_bytes() == b.read_bytes()
    assert sorted(p.name for p in a.parent.iterdir()) == ["p.fmu"]  # no temporary left over
    with zipfile.ZipFile(a) as zf:
        infos = zf.infolist()
        assert [i.filename for i in infos] == sorted(i.filename for i in infos)
        assert {i.date_time for i in infos} == {(1980, 1, 1, 0, 0, 0)}
        so = zf.getinfo("binaries/linux64/fmi_probe.so")
        assert (so.external_attr >> 16) & 0o777 == 0o755
        assert zf.read("modelDescription.xml") == (staged / "modelDescription.xml").read_bytes()


def test_mismatched_model_identifier_is_refused(staged, tmp_path):
    out = tmp_path / "x.fmu"
    res = package(staged, out, identifier="plant")
    assert res.returncode != 0
    assert "modelIdentifier 'fmi_probe', expected 'plant'" in res.stderr
    assert not out.exists() and list(tmp_path.iterdir()) == []
