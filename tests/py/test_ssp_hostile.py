"""Hostile archives and XML are rejected before anything is written outside the temporary
directory (and the temporary directory is removed again)."""

from __future__ import annotations

import io
import stat
import zipfile
from pathlib import Path

import pytest
from sspkit import SSC_NS, SSD_NS, Comp, files_under, ssd_text

from freefloat.cosim.loading.archive import SspArchive, safe_extract
from freefloat.cosim.master import Master
from freefloat.errors import ArchiveError, SspError

BILLION_LAUGHS = """<?xml version="1.0"?>
<!DOCTYPE lolz [
 <!ENTITY lol "lol">
 <!ENTITY lol2 "&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;">
 <!ENTITY lol3 "&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;">
 <!ENTITY lol4 "&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;">
 <!ENTITY lol5 "&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;">
 <!ENTITY lol6 "&lol5;&lol5;&lol5;&lol5;&lol5;&lol5;&lol5;&lol5;&lol5;&lol5;">
 <!ENTITY lol7 "&lol6;&lol6;&lol6;&lol6;&lol6;&lol6;&lol6;&lol6;&lol6;&lol6;">
 <!ENTITY lol8 "&lol7;&lol7;&lol7;&lol7;&lol7;&lol7;&lol7;&lol7;&lol7;&lol7;">
 <!ENTITY lol9 "&lol8;&lol8;&lol8;&lol8;&lol8;&lol8;&lol8;&lol8;&lol8;&lol8;">
]>
<ssd:SystemStructureDescription xmlns:ssd="%s" version="1.0" name="&lol9;">
<ssd:System name="S"/></ssd:SystemStructureDescription>""" % SSD_NS

XXE = """<?xml version="1.0"?>
<!DOCTYPE x [<!ENTITY secret SYSTEM "file:///etc/hostname">]>
<ssd:SystemStructureDescription xmlns:ssd="%s" version="1.0" name="&secret;">
<ssd:System name="S"/></ssd:SystemStructureDescription>""" % SSD_NS

MINIMAL = ssd_text([], [])


def _zip(path: Path, entries: list[tuple[zipfile.ZipInfo | str, bytes | str]]) -> Path:
    with zipfile.ZipFile(path, "w") as zf:
        for info, data in entries:
            zf.writestr(info, data)
    return path


def _symlink(name: str) -> zipfile.ZipInfo:
    info = zipfile.ZipInfo(name)
    info.external_attr = (stat.S_IFLNK | 0o777) << 16
    return info


@pytest.fixture
def work(tmp_path: Path) -> Path:
    (tmp_path / "work").mkdir()
    return tmp_path / "work"


def _only_archive_left(tmp_path: Path, ssp: Path) -> None:
    """After a rejection: the archive, the (empty) work dir, nothing else anywhere."""
    assert files_under(tmp_path) == {ssp, tmp_path / "work"}


@pytest.mark.parametrize("entry, why", [
    ("../evil.txt", "'..'"),
    ("resources/../../evil.txt", "'..'"),
    ("/ABSOLUTE/evil.txt", "absolute path"),
    ("C:/evil.txt", "absolute path"),
    ("resources\\..\\evil.txt", "backslash"),
])
def test_path_escapes_are_rejected(tmp_path: Path, work: Path, entry: str, why: str):
    if entry.startswith("/ABSOLUTE"):
        entry = str(tmp_path / "abs" / "evil.txt")  # would land beside the work dir
    ssp = _zip(tmp_path / "h.ssp", [("SystemStructure.ssd", MINIMAL), (entry, "pwned")])
    with pytest.raises(ArchiveError, match=why) as err:
        SspArchive(ssp, workdir=work)
    assert "nothing was extracted" in str(err.value) and "\n" not in str(err.value)
    _only_archive_left(tmp_path, ssp)


def test_symlink_entry_is_rejected(tmp_path: Path, work: Path):
    # A link first, then a file written "through" it: the classic two-step escape.
    ssp = _zip(tmp_path / "h.ssp", [("SystemStructure.ssd", MINIMAL),
                                     (_symlink("resources"), str(tmp_path)),
                                     ("resources/evil.txt", "pwned")])
    with pytest.raises(ArchiveError, match="symbolic link"):
        SspArchive(ssp, workdir=work)
    _only_archive_left(tmp_path, ssp)


def test_duplicate_entry_is_rejected(tmp_path: Path, work: Path):
    with pytest.warns(UserWarning):  # zipfile itself warns about the duplicate
        ssp = _zip(tmp_path / "h.ssp", [("SystemStructure.ssd", MINIMAL),
                                         ("SystemStructure.ssd", MINIMAL)])
    with pytest.raises(ArchiveError, match="appears twice"):
        SspArchive(ssp, workdir=work)
    _only_archive_left(tmp_path, ssp)


def test_size_lie_is_stopped(tmp_path: Path, work: Path):
    """An entry whose data is longer than its header says (a bomb hiding its size)."""
    ssp = _zip(tmp_path / "h.ssp", [("SystemStructure.ssd", MINIMAL), ("big.bin", b"x" * 4096)])
    with zipfile.ZipFile(ssp) as zf:
        infos = zf.infolist()
    infos[1].file_size = 10
    # zipfile stops at the declared size and the CRC then fails; either way: refused.
    with pytest.raises(ArchiveError, match="big.bin' is (corrupt|larger than its declared)"):
        with zipfile.ZipFile(ssp) as zf:
            safe_extract_with(zf, infos, work)
    assert (work / "big.bin").stat().st_size <= 10


def safe_extract_with(zf: zipfile.ZipFile, infos, dest: Path) -> None:
    # Same code path as safe_extract, with headers we altered in memory.
    from freefloat.cosim.loading.unzip import _write_entry
    for info in infos:
        _write_entry(zf, Path("h.ssp"), dest.resolve(), info, info.filename)


def test_not_a_zip_is_a_clear_error(tmp_path: Path, work: Path):
    ssp = tmp_path / "h.ssp"
    ssp.write_text("not a zip")
    with pytest.raises(ArchiveError, match="not a readable zip archive"):
        SspArchive(ssp, workdir=work)


@pytest.mark.parametrize("doc", [BILLION_LAUGHS, XXE], ids=["entity-bomb", "external-entity"])
def test_dtd_in_ssd_is_rejected(tmp_path: Path, work: Path, doc: str):
    ssp = _zip(tmp_path / "h.ssp", [("SystemStructure.ssd", doc)])
    with pytest.raises(SspError, match="SystemStructure.ssd: contains a DTD"):
        Master(ssp, workdir=work)
    _only_archive_left(tmp_path, ssp)


def test_dtd_in_bound_ssv_is_rejected(tmp_path: Path, work: Path):
    ssd = ssd_text([Comp("a", "a.fmu", [])], []).replace(
        'source="resources/a.fmu">', 'source="resources/a.fmu"><ssd:ParameterBindings>'
        '<ssd:ParameterBinding source="resources/p.ssv"/></ssd:ParameterBindings>')
    ssv = BILLION_LAUGHS.replace("ssd:SystemStructureDescription", "ssv:ParameterSet")
    ssp = _zip(tmp_path / "h.ssp", [("SystemStructure.ssd", ssd), ("resources/p.ssv", ssv),
                                     ("resources/a.fmu", b"")])
    with pytest.raises(SspError, match="resources/p.ssv: contains a DTD"):
        Master(ssp, workdir=work)
    _only_archive_left(tmp_path, ssp)


def test_hostile_fmu_inside_the_archive_is_rejected(tmp_path: Path, work: Path):
    fmu = _zip(tmp_path / "bad.fmu", [("modelDescription.xml", "<x/>"),
                                       ("../../../evil.so", "pwned")])
    ssd = ssd_text([Comp("a", "bad.fmu", [])], [])
    ssp = _zip(tmp_path / "h.ssp", [("SystemStructure.ssd", ssd),
                                     ("resources/bad.fmu", fmu.read_bytes())])
    fmu.unlink()
    with pytest.raises(ArchiveError, match=r"bad.fmu: entry '../../../evil.so'"):
        Master(ssp, workdir=work)
    _only_archive_left(tmp_path, ssp)


@pytest.mark.parametrize("name", ["../../../escaped", "/ABSOLUTE/escaped"])
def test_component_name_cannot_place_its_fmu_outside(tmp_path: Path, work: Path, name: str):
    # The component's name is the archive's text too: its FMU is extracted under the
    # temporary directory whatever the name says (this FMU is then refused: no XML).
    name = name.replace("/ABSOLUTE", str(tmp_path))
    fmu = _zip(tmp_path / "x.fmu", [("payload.txt", "pwned")])
    ssp = _zip(tmp_path / "h.ssp", [("SystemStructure.ssd", ssd_text([Comp(name, "x.fmu", [])],
                                                                     [])),
                                     ("resources/x.fmu", fmu.read_bytes())])
    fmu.unlink()
    with pytest.raises(SspError, match=r"resources/x.fmu: no modelDescription.xml"):
        Master(ssp, workdir=work)
    _only_archive_left(tmp_path, ssp)


def test_safe_extract_keeps_ordinary_archives(tmp_path: Path):
    ssp = _zip(tmp_path / "ok.ssp", [("SystemStructure.ssd", MINIMAL),
                                      ("resources/x.ssv", "<a/>"), ("./resources/y.txt", "y")])
    (tmp_path / "out").mkdir()
    files = safe_extract(ssp, tmp_path / "out")
    assert sorted(p.relative_to(tmp_path / "out").as_posix() for p in files) == [
        "SystemStructure.ssd", "resources/x.ssv", "resources/y.txt"]
    assert (tmp_path / "out/resources/y.txt").read_text() == "y"


def test_schema_violation_names_file_and_line(tmp_path: Path, work: Path):
    bad = MINIMAL.replace('name="test"', 'name="test" bogus="1"')
    ssp = _zip(tmp_path / "h.ssp", [("Variant.ssd", bad)])
    with pytest.raises(SspError, match=r"^Variant.ssd:\d+: not valid SSP 1.0") as err:
        Master(ssp, "Variant", workdir=work)
    assert "bogus" in str(err.value)
    assert SSC_NS  # the helper's namespaces are the standard ones


def test_only_selected_entries_are_written_but_all_are_checked(tmp_path: Path):
    entries = [("modelDescription.xml", "<x/>"), ("sources/a.c", "int a;"),
               ("binaries/linux64/m.so", "so"), ("binaries/win64/m.dll", "dll")]
    fmu = _zip(tmp_path / "m.fmu", entries)
    (tmp_path / "out").mkdir()
    files = safe_extract(fmu, tmp_path / "out", lambda rel: not rel.startswith("sources/"))
    assert sorted(p.relative_to(tmp_path / "out").as_posix() for p in files) == [
        "binaries/linux64/m.so", "binaries/win64/m.dll", "modelDescription.xml"]
    bad = _zip(tmp_path / "bad.fmu", entries + [("sources/../../evil.c", "x")])
    (tmp_path / "out2").mkdir()
    with pytest.raises(ArchiveError, match=r"'sources/../../evil.c' leaves"):
        safe_extract(bad, tmp_path / "out2", lambda rel: rel == "modelDescription.xml")
    assert files_under(tmp_path / "out2") == set()


def test_master_extracts_what_running_needs(freefloat_ssp: Path):
    """The FMUs carry their sources (most of their entries); the master writes only the model
    description, this platform's binaries and the resources."""
    import fmpy
    with Master(freefloat_ssp, "SystemStructure") as m:
        for c in m.system.components.values():
            names = {p.relative_to(c.unzipdir).parts[0] for p in c.unzipdir.rglob("*")}
            plats = {p.name for p in (c.unzipdir / "binaries").iterdir()}
            assert names <= {"modelDescription.xml", "binaries", "resources"}, c.name
            assert plats == {fmpy.platform}, c.name
            with zipfile.ZipFile(freefloat_ssp) as ssp, \
                    zipfile.ZipFile(io.BytesIO(ssp.read(c.fmu_file))) as zf:
                assert any(n.startswith("sources/") for n in zf.namelist())


def test_the_archive_writes_its_documents_and_the_variants_fmus_only(freefloat_ssp: Path):
    """The archive holds the FMUs of every variant as zips: a run writes none of those zips,
    and extracts the FMUs of its own components only (SystemStructure runs no controller_gj),
    each once (one directory with one model description per component)."""
    with zipfile.ZipFile(freefloat_ssp) as zf:
        names = [n for n in zf.namelist() if not n.endswith("/")]
    fmus = {n for n in names if n.endswith(".fmu")}
    assert "resources/controller_gj.fmu" in fmus
    with Master(freefloat_ssp, "SystemStructure") as m:
        root = m.archive.dir
        written = {p.relative_to(root).as_posix() for p in root.rglob("*") if p.is_file()}
        assert {n for n in names if n not in fmus} <= written  # the .ssd and .ssv files
        assert not any(w.endswith(".fmu") for w in written)
        used = {c.fmu_file for c in m.system.components.values()}
        assert "resources/controller_gj.fmu" not in used and used < fmus
        descriptions = sorted(root.rglob("modelDescription.xml"))
        assert sorted(c.unzipdir / "modelDescription.xml"
                      for c in m.system.components.values()) == descriptions
        r = m.run(stop=0.01)
    assert r.steps == 10 and not root.exists()


def test_runs_sharing_an_archive_extract_its_fmus_once(freefloat_ssp: Path):
    """`freefloat run` opens the archive once for the start's probe (cli/start.py) and the
    run: the second Master runs the FMUs the first extracted, gives the same rows, and
    leaves the archive open to its owner."""
    import numpy as np
    with SspArchive(freefloat_ssp) as archive:
        with Master(archive, "SystemStructure", record=["controller.e_p"]) as a:
            first = {n: c.unzipdir for n, c in a.system.components.items()}
            ra = a.run(stop=0.02)
        assert archive.dir.is_dir() and all(d.is_dir() for d in first.values())
        with Master(archive, "gradient", record=["controller.e_p"]) as b:
            assert {n: c.unzipdir for n, c in b.system.components.items()} == first
            rb = b.run(stop=0.02)
        assert len(list(archive.dir.rglob("modelDescription.xml"))) == len(first)
        assert b.ssp == freefloat_ssp
    assert not archive.dir.exists()
    assert ra.steps == rb.steps == 20
    np.testing.assert_array_equal(ra.data["controller.e_p[1]"], rb.data["controller.e_p[1]"])
