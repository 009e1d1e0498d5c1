"""What our archive needs fmpy to read correctly, asserted on dist/freefloat.ssp and
dist/variants/*.ssp: for our master (fmpy's model-description reader gives the binding its
value references, causalities, start values, units and declared feedthrough) and for users of
fmpy's own `simulate_ssp` (0.3.32), which reads only SystemStructure.ssd and leaves out
ParameterBindings, LinearTransformations and units (tests/py/interop.py FMPY_GAPS,
docs/other-tools.md). Each property of the archive that such a user relies on is checked
directly: the one-variant archives read by fmpy are their variants, every input connector has
exactly one source, every connector is a Real variable of its FMU, no connection needs a
transformation or a unit conversion, and the default structure binds only FMU defaults. Then
the gradient case run by `simulate_ssp` itself (primed) tracks like ours. What fmpy gets wrong
is documented there, not pinned here: a release that fixes it must not fail a test of ours.
"""

from __future__ import annotations

import zipfile
from pathlib import Path

import pytest
from fmpy import read_model_description
from fmpy.ssp.ssd import read_ssd
from interop import reset_fmpy_logger
from lxml import etree

from freefloat.cosim.loading.archive import SspArchive
from freefloat.cosim.loading.pipeline import read_variant
from freefloat.cosim.loading.ssp import NS
from freefloat.cosim.master import simulate


@pytest.fixture(autouse=True, scope="module")
def _fmpy_default_logger():
    """Other tests may have left fmpy's logger proxy pointing at a freed logger (module
    scope: autouse fixtures of a scope come before the module's other fixtures)."""
    reset_fmpy_logger()


@pytest.fixture(scope="module")
def variants(freefloat_ssp: Path, dist_dir: Path):
    """variant -> (fmpy's System of dist/variants/<variant>.ssp, our master's reading of that
    variant in dist/freefloat.ssp)."""
    out = {}
    with SspArchive(freefloat_ssp) as archive:
        for name in archive.variants():
            path = dist_dir / "variants" / f"{name}.ssp"
            assert path.is_file(), f"{path} missing: run make build"
            out[name] = (read_ssd(str(path)).system, read_variant(archive, name))
    return out


@pytest.fixture(scope="module")
def fmus(ssp_fmus: dict[str, Path]):
    """FMU name -> fmpy's ModelDescription of the archive's copy."""
    return {name: read_model_description(str(path)) for name, path in ssp_fmus.items()}


def test_fmpy_reads_each_variant_archive_as_that_variant(variants):
    """simulate_ssp reads SystemStructure.ssd only: each one-variant archive must give fmpy the
    components (name, FMU source) and connections that our master reads for the variant."""
    assert "SystemStructure" in variants and len(variants) > 1
    for name, (system, ours) in variants.items():
        assert [(c.name, c.source) for c in system.elements] == [
            (n, c.source) for n, c in ours.components.items()], name
        assert [((c.startElement, c.startConnector), (c.endElement, c.endConnector))
                for c in system.connections] == [(c.start, c.end) for c in ours.connections], name


def test_every_input_connector_has_exactly_one_source(variants):
    """simulate_ssp looks up the source of every input connector (without one it fails or
    reuses the previous connector's); a second connection to it would overwrite the first."""
    for name, (system, _) in variants.items():
        ends = [(c.endElement, c.endConnector) for c in system.connections]
        inputs = [(comp.name, k.name) for comp in system.elements for k in comp.connectors
                  if k.kind == "input"]
        assert inputs, name
        assert sorted(ends) == sorted(inputs), (name, set(ends) ^ set(inputs))
        assert len(set(ends)) == len(ends), name


def test_every_connector_is_a_real_variable_of_its_fmu(variants, fmus):
    """fmpy maps a connector to the FMU variable of that name: each one must be a variable of
    the component's FMU with the connector's causality, and every connected one, which fmpy
    moves with getReal/setReal, a Real one (an unconnected counter such as the plant's
    limits.clipped_steps may be an Integer)."""
    checked = connected = 0
    for name, (system, _) in variants.items():
        ends = {e for c in system.connections
                for e in ((c.startElement, c.startConnector), (c.endElement, c.endConnector))}
        for comp in system.elements:
            md = fmus[Path(comp.source).stem]
            by_name = {v.name: v for v in md.modelVariables}
            for k in comp.connectors:
                v = by_name.get(k.name)
                assert v is not None, f"{name}: {comp.name}.{k.name} not in {comp.source}"
                assert v.causality == k.kind, (name, comp.name, k.name)
                if (comp.name, k.name) in ends:
                    assert v.type == "Real", (name, comp.name, k.name)
                    connected += 1
                checked += 1
    assert checked > 100 * len(variants)  # the plant alone has 59 output connectors
    assert connected > 50 * len(variants)  # both ends of each connection: over 100 a variant


def test_no_connection_needs_a_transformation_or_a_unit_conversion(freefloat_ssp: Path):
    """simulate_ssp applies no LinearTransformation and converts no unit: every connection of
    every variant (read from the SSD itself, since fmpy drops both) joins connectors of the
    same unit with nothing inside it."""
    with zipfile.ZipFile(freefloat_ssp) as z:
        ssds = {n: etree.fromstring(z.read(n)) for n in z.namelist()
                if n.endswith(".ssd") and "/" not in n}
    assert "SystemStructure.ssd" in ssds
    for name, root in ssds.items():
        # Real connectors by their unit (other types have none and are never connected)
        unit = {(comp.get("name"), k.get("name")): k.find("ssc:Real", NS).get("unit")
                for comp in root.iterfind(".//ssd:Component", NS)
                for k in comp.iterfind("ssd:Connectors/ssd:Connector", NS)
                if k.find("ssc:Real", NS) is not None}
        conns = root.findall(".//ssd:Connection", NS)
        assert conns, name
        for c in conns:
            start = (c.get("startElement"), c.get("startConnector"))
            end = (c.get("endElement"), c.get("endConnector"))
            assert len(c) == 0, f"{name}: {start} -> {end} holds {c[0].tag}"
            assert unit.get(start) is not None and unit[start] == unit.get(end), (name, start,
                                                                                end)


def test_the_default_structure_binds_only_fmu_defaults(freefloat_ssp: Path, fmus):
    """simulate_ssp ignores ParameterBindings, so it runs what SystemStructure.ssd means only if
    every value that structure binds is the FMU's own start value (the gradient case): read
    with fmpy's SSD and .ssv reader, compared with fmpy's model descriptions."""
    system = read_ssd(str(freefloat_ssp)).system
    checked = 0
    for comp in system.elements:
        start = {v.name: v.start for v in fmus[Path(comp.source).stem].modelVariables}
        for pb in comp.parameterBindings:
            for pset in pb.parameterValues:
                for p in pset.parameters:
                    assert p.name in start, (comp.name, p.name)
                    assert float(p.value) == float(start[p.name]), (
                        f"{comp.name}.{p.name} = {p.value} from {pb.source}, FMU default "
                        f"{start[p.name]}")
                    checked += 1
    assert checked > 100  # the robot set alone has 128


def test_fmpy_reads_each_fmu_as_its_model_description_declares(ssp_fmus: dict[str, Path],
                                                              fmus):
    """Our master binds through fmpy's ModelDescription: each variable's value reference,
    causality, variability, type, start and unit, and each output's declared dependencies (the
    Gauss-Seidel order), must be what the FMU's modelDescription.xml says (read here with
    lxml)."""
    for name, path in ssp_fmus.items():
        with zipfile.ZipFile(path) as z:
            root = etree.fromstring(z.read("modelDescription.xml"))
        svs = root.findall("ModelVariables/ScalarVariable")
        md = fmus[name]
        assert len(md.modelVariables) == len(svs), name
        for v, sv in zip(md.modelVariables, svs):
            typ = sv[0]
            assert (v.name, v.valueReference, v.causality, v.variability, v.type) == (
                sv.get("name"), int(sv.get("valueReference")), sv.get("causality", "local"),
                sv.get("variability", "continuous"), etree.QName(typ).localname), (name, v.name)
            assert (v.start, v.unit) == (typ.get("start"), typ.get("unit")), (name, v.name)
        unknowns = root.findall("ModelStructure/Outputs/Unknown")
        assert len(md.outputs) == len(unknowns) > 0, name
        for out, u in zip(md.outputs, unknowns):
            assert out.variable is md.modelVariables[int(u.get("index")) - 1], (name, u.attrib)
            deps = u.get("dependencies")
            want = None if deps is None else [md.modelVariables[int(i) - 1]
                                              for i in deps.split()]
            assert out.dependencies == want, (name, out.variable.name)


def test_on_the_archive_primed_it_computes_the_gradient_case(freefloat_ssp: Path):
    """With the start values of our initialization (and FMU defaults, which equal the
    archive's parameter sets for the gradient case) fmpy's Jacobi stepping tracks like ours:
    RMS within 2 % over 0.5 s (its one-step delay of the command; measured 0.8 % at 2 s)."""
    from interop import initial_values, run_simulate_ssp

    from freefloat.report.analysis import rms_position_error
    e_p = [f"controller.e_p[{i}]" for i in (1, 2, 3)]
    theirs = run_simulate_ssp(freefloat_ssp, 0.5, 1e-3, e_p,
                              prime=initial_values(freefloat_ssp, 1e-3))
    ours = simulate(freefloat_ssp, stop=0.5, step=1e-3, record=["controller.e_p"])
    a, b = rms_position_error(ours.data[1:]), rms_position_error(theirs.data)
    assert abs(a - b) < 0.02 * a and a > 0
