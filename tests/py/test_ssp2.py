"""The SSP 2.0 archive dist/freefloat-ssp2.ssp of the FMI 3.0 FMUs (DESIGN §19): what it holds
(every variant and parameter set of dist/freefloat.ssp, arrays connected whole, valid against
the standard's SSP 2.0 schemas) and our master running it (fmpy's FMU3Slave, the C and the
Python stepping loops on fmi3GetFloat64/fmi3SetFloat64/fmi3DoStep) to the numbers of the FMI
2.0 archive."""

from __future__ import annotations

import shutil
import zipfile
from pathlib import Path

import numpy as np
import pytest
from clikit import run_cli
from lxml import etree

from freefloat.cosim.master import simulate
from freefloat.errors import FmuCallError, GenerateError, SspError
from freefloat.report.analysis import rms_of_run
from freefloat.report.table4 import VARIANTS

SSD_NS = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
          "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
          "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues"}
SCHEMAS = Path(__file__).parents[2] / "freefloat" / "cosim" / "loading" / "ssp2_schema"
RECORD = ["controller.e_p", "plant.q", "plant.ee.twist", "adaptation.ahat"]


@pytest.fixture(scope="module")
def ssp2(dist_dir) -> Path:
    path = dist_dir / "freefloat-ssp2.ssp"
    assert path.is_file(), f"{path} missing: run `make build`"
    return path


def _xml(archive: Path, name: str) -> etree._Element:
    with zipfile.ZipFile(archive) as z:
        return etree.fromstring(z.read(name))


def _names(archive: Path) -> list[str]:
    with zipfile.ZipFile(archive) as z:
        return sorted(z.namelist())


def test_the_archive_has_every_variant_and_set_of_the_fmi2_archive(ssp2, freefloat_ssp):
    assert _names(ssp2) == _names(freefloat_ssp)
    with zipfile.ZipFile(ssp2) as z:
        for n in z.namelist():
            if n.endswith(".fmu"):  # the FMI 3.0 FMUs
                fmu = zipfile.ZipFile(z.open(n))
                assert b'fmiVersion="3.0"' in fmu.read("modelDescription.xml"), n


def test_every_document_is_valid_ssp2(ssp2):
    schemas = {ext: etree.XMLSchema(etree.parse(str(SCHEMAS / f)))
               for ext, f in ((".ssd", "SystemStructureDescription.xsd"),
                              (".ssv", "SystemStructureParameterValues.xsd"))}
    checked = 0
    for n in _names(ssp2):
        if n[-4:] in schemas:
            root = _xml(ssp2, n)
            assert root.get("version") == "2.0", n
            assert schemas[n[-4:]].validate(root), (n, schemas[n[-4:]].error_log)
            checked += 1
    # every variant and set of the FMI 2.0 archive (the test above: the same names)
    assert checked == sum(n[-4:] in schemas for n in _names(ssp2)) >= 14
    # the schema can fail: an SSP 2.0 Dimension without its size attribute's type
    root = _xml(ssp2, "SystemStructure.ssd")
    root.find(".//ssc:Dimension", SSD_NS).set("size", "seven")
    assert not schemas[".ssd"].validate(root)


def test_arrays_are_connected_whole_and_mixed_units_stay_scalars(ssp2):
    root = _xml(ssp2, "SystemStructure.ssd")
    conns = {(c.get("startElement"), c.get("startConnector"), c.get("endElement"),
              c.get("endConnector")) for c in root.iterfind(".//ssd:Connection", SSD_NS)}
    assert ("plant", "q", "controller", "q") in conns
    assert ("controller", "qdd_cmd", "plant", "qdd_cmd") in conns
    assert ("plant", "ee.r", "controller", "ee.r") in conns
    assert not any(c[1].startswith(("q[", "ee.r[")) for c in conns)
    assert {("plant", f"ee.twist[{k}]", "controller", f"ee.twist[{k}]")
            for k in range(1, 7)} <= conns
    q = root.find(".//ssd:Component[@name='plant']/ssd:Connectors/ssd:Connector[@name='q']",
                  SSD_NS)
    assert q.find("ssc:Float64", SSD_NS).get("unit") == "rad"
    assert [d.get("size") for d in q.iterfind("ssc:Dimension", SSD_NS)] == ["7"]


def _values(root: etree._Element) -> dict[str, list[str]]:
    """Parameter -> its values, an array's split into elements name[k]."""
    out = {}
    for p in root.iterfind("ssv:Parameters/ssv:Parameter", SSD_NS):
        v = p[0].get("value")
        if p.find("ssc:Dimension", SSD_NS) is not None:
            out.update({f"{p.get('name')}[{k}]": x for k, x in enumerate(v.split(), 1)})
        else:
            out[p.get("name")] = v
    return out


def test_the_parameter_sets_give_the_values_of_the_fmi2_sets(ssp2, freefloat_ssp):
    sets = [n for n in _names(ssp2) if n.endswith(".ssv")]
    for n in sets:
        assert _values(_xml(ssp2, n)) == _values(_xml(freefloat_ssp, n)), n
    robot = _xml(ssp2, "resources/robot.ssv")
    com = robot.find("ssv:Parameters/ssv:Parameter[@name='robot.base.com']", SSD_NS)
    assert com is not None and len(com.find("ssv:Float64", SSD_NS).get("value").split()) == 3


def test_fmpys_ssd_reader_does_not_read_ssp2(ssp2):
    """Why loading/ssp2.py reads SSP 2.0 itself: fmpy validates the .ssv sets against SSP 1.0,
    which has no Float64 nor Dimension."""
    from fmpy.ssp.ssd import read_ssd
    with pytest.raises(Exception, match="Float64|Dimension"):
        read_ssd(str(ssp2))


@pytest.mark.parametrize("law", ["none", "gradient", "composite"])
def test_table4_from_the_ssp2_archive_is_the_fmi2_archives(ssp2, table4_run, law):
    fmi2 = table4_run(law)
    fmi3 = simulate(ssp2, VARIANTS[law], record=RECORD, progress=False)
    # Acceptance: the RMS to 1e-12. The FMI 3.0 FMUs compute what their FMI 2.0 forms do, bit
    # for bit (tests/py/test_fmi3_fmus.py), and the master moves the same values in the same
    # order, so the recorded columns are equal exactly; the bound is the issue's.
    assert abs(rms_of_run(fmi3) - rms_of_run(fmi2)) <= 1e-12
    compared = [n for n in fmi3.names if n != "time" and n in fmi2.names]
    assert len(compared) == 3 + 7 + 10  # e_p, q (whole arrays in the FMI 3.0 FMUs), ahat
    for name in compared:
        assert np.array_equal(fmi3.column(name), fmi2.column(name)), name
    assert fmi3.record.parameters == fmi2.record.parameters


@pytest.mark.parametrize("variant", ["GeneralizedJacobian", "CompositeFiltered"])
def test_the_other_variants_run_as_in_the_fmi2_archive(ssp2, freefloat_ssp, variant):
    a = simulate(freefloat_ssp, variant, stop=1.0, record=RECORD, progress=False)
    b = simulate(ssp2, variant, stop=1.0, record=RECORD, progress=False)
    assert a.names == b.names
    for name in a.names:
        assert np.array_equal(a.column(name), b.column(name)), name


def test_the_python_loop_on_fmi3_gives_the_c_loops_values(ssp2, monkeypatch):
    c = simulate(ssp2, "Composite", stop=0.5, record=RECORD, progress=False)
    monkeypatch.setenv("FREEFLOAT_STEPPER", "python")
    py = simulate(ssp2, "Composite", stop=0.5, record=RECORD, progress=False)
    for name in c.names:
        assert np.array_equal(c.column(name), py.column(name)), name


def test_one_element_of_an_array_parameter_set_alone(ssp2, freefloat_ssp):
    """--set of one element: the FMI 3.0 array is written whole, its other elements as bound."""
    over = ["plant.target.com[3]=0.07", "controller.Kv[2]=12"]
    a = simulate(freefloat_ssp, "Composite", stop=0.3, overrides=over, record=RECORD,
                 progress=False)
    b = simulate(ssp2, "Composite", stop=0.3, overrides=over, record=RECORD, progress=False)
    assert b.record.parameters["plant.target.com[3]"] == 0.07
    assert b.record.parameters == a.record.parameters
    for name in a.names:
        assert np.array_equal(a.column(name), b.column(name)), name


def _edited(ssp2: Path, tmp_path: Path, edit) -> Path:
    out = tmp_path / "edited.ssp"
    shutil.copy(ssp2, out)
    with zipfile.ZipFile(ssp2) as z:
        text = z.read("SystemStructure.ssd").decode()
    with zipfile.ZipFile(ssp2) as src, zipfile.ZipFile(out, "w") as dst:
        for info in src.infolist():
            data = src.read(info.filename)
            if info.filename == "SystemStructure.ssd":
                data = edit(text).encode()
            dst.writestr(info, data)
    return out


def test_an_indexed_connection_is_refused_naming_the_line(ssp2, tmp_path):
    bad = _edited(ssp2, tmp_path, lambda t: t.replace(
        'startConnector="q" endElement="controller"',
        'startConnector="q" startIndices="1" endElement="controller"', 1))
    with pytest.raises(SspError, match=r"SystemStructure.ssd:\d+: connections of array "
                                       "elements"):
        simulate(bad, stop=0.01, progress=False)


def test_an_invalid_ssp2_document_is_named_with_its_schema(ssp2, tmp_path):
    bad = _edited(ssp2, tmp_path, lambda t: t.replace('<ssc:Dimension size="7" />',
                                                      '<ssc:Dimension size="x" />', 1))
    with pytest.raises(SspError, match=r"SystemStructure.ssd:\d+: not valid SSP 2.0"):
        simulate(bad, stop=0.01, progress=False)


def test_a_set_of_part_of_an_array_is_refused_by_the_generator(repo_root, dist_dir, tmp_path):
    from freefloat.sspgen import ssp2 as gen
    table = (repo_root / "ssp" / "system.toml").read_text().replace(
        'variables = ["Kv", "Lambda"', 'variables = ["Kv[1]", "Lambda"')
    (tmp_path / "system.toml").write_text(table)
    fmus = sorted((dist_dir / "fmi3").glob("*.fmu"))
    with pytest.raises(GenerateError, match="part of the array 'Kv'"):
        gen.write_archive(tmp_path / "system.toml", fmus, tmp_path / "x.ssp")
    assert not (tmp_path / "x.ssp").exists()


def test_an_isolated_fmi3_component_is_refused_by_name(ssp2):
    with pytest.raises(SspError, match="component 'sensor': an FMI 3.0 FMU, which --isolate "
                                       "does not run"):
        simulate(ssp2, stop=0.01, isolate="sensor", progress=False)


def test_an_fmi2_fmu_replaces_a_component_of_the_ssp2_archive(ssp2, dist_fmu):
    """A user's FMI 2.0 FMU beside FMI 3.0 ones: both kinds in one loop, the same values."""
    a = simulate(ssp2, "Composite", stop=0.3, record=RECORD, progress=False)
    b = simulate(ssp2, "Composite", stop=0.3, record=RECORD, progress=False,
                 replace={"sensor": dist_fmu("sensor")})
    for name in a.names:
        assert np.array_equal(a.column(name), b.column(name)), name
    with pytest.raises(Exception, match="--replace takes FMI 2.0 FMUs"):
        simulate(ssp2, stop=0.01, replace={"sensor": dist_fmu("sensor").parent / "fmi3" /
                                           "sensor.fmu"}, progress=False)


@pytest.mark.parametrize("stepper", ["c", "python"])
def test_a_failing_fmi3_step_is_named_by_its_fmi3_function(ssp2, freefloat_ssp, monkeypatch,
                                                            stepper):
    """A gain that drives the plant beyond what it integrates: fmi3DoStep fails at the first
    step, in either loop, with the message the FMI 2.0 archive gives for fmi2DoStep."""
    monkeypatch.setenv("FREEFLOAT_STEPPER", stepper)
    over = ["controller.Kv[1]=1e9"]
    with pytest.raises(FmuCallError) as two:
        simulate(freefloat_ssp, stop=0.1, overrides=over, progress=False)
    with pytest.raises(FmuCallError) as three:
        simulate(ssp2, stop=0.1, overrides=over, progress=False)
    assert three.value.call == "fmi3DoStep" and three.value.instance == "plant"
    assert str(three.value) == str(two.value).replace("fmi2DoStep", "fmi3DoStep")


def test_freefloat_run_takes_the_ssp2_archive_by_law(ssp2, tmp_path):
    r = run_cli(["run", str(ssp2), "--variant", "composite", "--stop", "0.2", "--out",
                 tmp_path / "out", "--no-progress"], cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("Composite.ssd: 200 steps of 0.001 s")
    assert (tmp_path / "out" / "result.parquet").is_file()


def test_a_set_of_value_elements_is_refused_naming_the_parameter(ssp2, tmp_path):
    """SSP 2.0 lets an Enumeration or String parameter give its values as Value elements;
    the master takes the value attribute only, and says so."""
    out = tmp_path / "values.ssp"
    with zipfile.ZipFile(ssp2) as src, zipfile.ZipFile(out, "w") as dst:
        for info in src.infolist():
            data = src.read(info.filename)
            if info.filename == "resources/target.ssv":
                data = data.replace(b"<ssv:Parameters>", b'<ssv:Parameters><ssv:Parameter '
                                    b'name="actuation"><ssv:Enumeration><ssv:Value value='
                                    b'"acceleration" /></ssv:Enumeration></ssv:Parameter>', 1)
                assert b"<ssv:Value " in data
            dst.writestr(info, data)
    with pytest.raises(SspError, match=r"target.ssv:\d+: parameter 'actuation': no value "
                                       "attribute"):
        simulate(out, stop=0.01, progress=False)


def test_realistic_sensing_binds_the_same_values_from_either_archive(ssp2, freefloat_ssp):
    """`table4 --sensing realistic` reads resources/sensing_realistic.ssv of the archive it
    runs: the SSP 2.0 set (arrays whole) gives the values of the SSP 1.0 one, and the run
    with them the same numbers."""
    from freefloat.report.table4 import sensing_overrides
    over = sensing_overrides(ssp2, "realistic")
    assert sorted(over) == sorted(sensing_overrides(freefloat_ssp, "realistic"))
    assert "sensor.ft.bias[2]=-0.15" in over
    a = simulate(freefloat_ssp, "CompositeFiltered", stop=0.3, overrides=over, record=RECORD,
                 progress=False)
    b = simulate(ssp2, "CompositeFiltered", stop=0.3, overrides=over, record=RECORD,
                 progress=False)
    for name in a.names:
        assert np.array_equal(a.column(name), b.column(name)), name


def test_the_capture_from_the_ssp2_archive_is_the_fmi2_archives(ssp2, freefloat_ssp):
    """The Capture variant (six FMUs, the target among them, DESIGN §17) through the grasp
    (about 10.5 s in the scenario): the FMI 3.0 FMUs give the FMI 2.0 forms' values bit for bit
    and the master moves the same values in the same order, so the capture happens at the same
    point with the same impulse."""
    record = RECORD + ["plant.captured", "plant.capture.time", "plant.capture.impulse"]
    a = simulate(freefloat_ssp, "Capture", stop=11.0, record=record, progress=False)
    b = simulate(ssp2, "Capture", stop=11.0, record=record, progress=False)
    assert a.names == b.names
    assert a.column("plant.captured")[-1] == 1.0, "the scenario captures before 11 s"
    for name in a.names:
        assert np.array_equal(a.column(name), b.column(name)), name
