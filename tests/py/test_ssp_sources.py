"""The SSP sources in ssp/: current with their generator, standard SSP 1.0, complete."""

from __future__ import annotations

import importlib.util
import zipfile
from pathlib import Path

import pytest
from lxml import etree

from freefloat.archive import parse_xml, validate
from freefloat.ssp import NS, SspArchive

ROOT = Path(__file__).resolve().parents[2]
SSP = ROOT / "ssp"
VARIANTS = ["SystemStructure", "NoAdaptation", "Composite", "GeneralizedJacobian",
            "CompositeFiltered"]
STANDARD = {"http://ssp-standard.org/SSP1/SystemStructureDescription",
            "http://ssp-standard.org/SSP1/SystemStructureCommon",
            "http://ssp-standard.org/SSP1/SystemStructureParameterValues"}


def _generator():
    spec = importlib.util.spec_from_file_location("ssp_generate", SSP / "generate.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_committed_sources_match_the_generator():
    for rel, content in _generator().sources().items():
        assert (SSP / rel).read_bytes() == content, f"ssp/{rel} is stale: run ssp/generate.py"
    on_disk = {p.relative_to(SSP).as_posix() for p in SSP.rglob("*.ss[dv]")}
    assert on_disk == set(_generator().sources()), "ssp/ holds files the generator does not make"


@pytest.mark.parametrize("path", sorted(SSP.glob("*.ssd")) + sorted(SSP.glob("resources/*.ssv")),
                         ids=lambda p: p.name)
def test_every_file_validates_and_uses_only_standard_namespaces(path: Path):
    tree = parse_xml(path)
    schema = ("SystemStructureDescription.xsd" if path.suffix == ".ssd"
              else "SystemStructureParameterValues.xsd")
    validate(tree, schema, path.name)
    used = {etree.QName(el).namespace for el in tree.iter()}
    assert used <= STANDARD, f"{path.name} uses {used - STANDARD}"


@pytest.mark.parametrize("variant", VARIANTS)
def test_every_connector_is_typed_with_a_defined_unit(variant: str):
    root = parse_xml(SSP / f"{variant}.ssd").getroot()
    defined = {u.get("name") for u in root.findall("ssd:Units/ssc:Unit", NS)}
    connectors = root.findall(".//ssd:Connector", NS)
    # the ports of DESIGN §5, without the plant's unconnected inputs tau and base_wrench, and
    # the sensor's 18 inputs and 18 outputs
    assert len(connectors) == 79 - 13 + 87 + 46 + 19 + 36
    for c in connectors:
        real = c.find("ssc:Real", NS)
        assert real is not None and real.get("unit") in defined, c.get("name")
    de = root.find("ssd:DefaultExperiment", NS)
    assert (float(de.get("startTime")), float(de.get("stopTime"))) == (0.0, 20.0)


@pytest.fixture(scope="module")
def sources_only(tmp_path_factory) -> Path:
    """The archive without FMUs: enough to read the system structures."""
    path = tmp_path_factory.mktemp("ssp") / "sources.ssp"
    with zipfile.ZipFile(path, "w") as zf:
        for p in sorted(SSP.glob("*.ssd")) + sorted(SSP.glob("resources/*.ssv")):
            zf.write(p, p.relative_to(SSP).as_posix())
    return path


def test_variants_differ_only_in_controller_and_law(sources_only: Path):
    with SspArchive(sources_only) as a:
        assert a.variants() == sorted(VARIANTS)
        systems = {v: a.read_system(v) for v in VARIANTS}
    base = systems["SystemStructure"]
    assert list(base.components) == ["plant", "controller", "adaptation", "trajectory",
                                     "sensor"]
    law = {v: {p.name: p.value for p in s.components["adaptation"].parameters}["law"]
           for v, s in systems.items()}
    assert law == {"SystemStructure": "1", "NoAdaptation": "0", "Composite": "2",
                   "GeneralizedJacobian": "1", "CompositeFiltered": "3"}
    sources = {v: s.components["controller"].source for v, s in systems.items()}
    assert sources["GeneralizedJacobian"] == "resources/controller_gj.fmu"
    assert {sources[v] for v in VARIANTS if v != "GeneralizedJacobian"} == {
        "resources/controller.fmu"}
    for s in systems.values():
        assert s.connections == base.connections and len(s.connections) == 117
        # the sensor between plant and adaptation in every variant, at its identity defaults
        assert s.components["sensor"].parameters == []
        into = {(c.start[0], c.end[0]) for c in s.connections
                if c.end[0] in ("sensor", "adaptation")}
        assert ("plant", "adaptation") not in into and {("plant", "sensor"),
                                                         ("sensor", "adaptation")} <= into
        assert s.components["plant"].parameters == base.components["plant"].parameters
        # robot set bound to the plant and to both controllers, target set to the plant only
        robot = [p for p in s.components["controller"].parameters if p.name.startswith("robot.")]
        assert robot == [p for p in base.components["plant"].parameters
                         if p.name.startswith("robot.")]
        assert not any(p.name.startswith("target.")
                       for p in s.components["controller"].parameters)


def test_fmpy_read_ssd_reads_the_default_structure(sources_only: Path):
    """fmpy's own reader accepts the archive; it sees the structure but not the units."""
    from fmpy.ssp.ssd import read_ssd
    ssd = read_ssd(str(sources_only))
    comps = {c.name: c for c in ssd.system.elements}
    assert set(comps) == {"plant", "controller", "adaptation", "trajectory", "sensor"}
    assert len(ssd.system.connections) == 117
    assert not hasattr(comps["plant"].connectors[0], "unit")
    assert ssd.defaultExperiment is None  # fmpy does not read DefaultExperiment
