"""The SSP sources of dist/freefloat.ssp: generated at build time from the FMUs and
ssp/system.toml (none committed), standard SSP 1.0, complete, and every bound value the FMU's
own default unless the table means to change it. Counts are derived from the table."""

from __future__ import annotations

import zipfile
from pathlib import Path

import pytest
from fmpy import read_model_description
from lxml import etree

from freefloat.cosim.loading.archive import SspArchive, parse_xml, validate
from freefloat.cosim.loading.pipeline import read_variant
from freefloat.cosim.loading.ssp import NS

ROOT = Path(__file__).resolve().parents[2]
STANDARD = {"http://ssp-standard.org/SSP1/SystemStructureDescription",
            "http://ssp-standard.org/SSP1/SystemStructureCommon",
            "http://ssp-standard.org/SSP1/SystemStructureParameterValues"}


@pytest.fixture(scope="module")
def entries(freefloat_ssp: Path) -> dict[str, bytes]:
    """The archive's .ssd and .ssv files."""
    with zipfile.ZipFile(freefloat_ssp) as z:
        return {n: z.read(n) for n in z.namelist() if n.endswith((".ssd", ".ssv"))}


@pytest.fixture(scope="module")
def unpacked(entries: dict[str, bytes], tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("sources")
    for name, data in entries.items():
        (folder / name).parent.mkdir(parents=True, exist_ok=True)
        (folder / name).write_bytes(data)
    return folder


def test_no_generated_source_is_committed():
    assert not list((ROOT / "ssp").rglob("*.ss[dv]")), "ssp/ holds generated files"


def test_archive_sources_are_what_the_generator_makes(entries, ssp_generator, ssp_system):
    assert entries == ssp_generator.sources(ssp_system)
    assert sorted(n[:-4] for n in entries if n.endswith(".ssd")) == sorted(ssp_system.variants)


def test_every_file_validates_and_uses_only_standard_namespaces(unpacked: Path, entries):
    for name in entries:
        tree = parse_xml(unpacked / name)
        schema = ("SystemStructureDescription.xsd" if name.endswith(".ssd")
                  else "SystemStructureParameterValues.xsd")
        validate(tree, schema, name)
        used = {etree.QName(el).namespace for el in tree.iter()}
        assert used <= STANDARD, f"{name} uses {used - STANDARD}"


def test_every_connector_has_its_fmu_variables_unit(unpacked: Path, ssp_system, ssp_fmus):
    for name, variant in ssp_system.variants.items():
        root = parse_xml(unpacked / f"{name}.ssd").getroot()
        defined = {u.get("name") for u in root.findall("ssd:Units/ssc:Unit", NS)}
        wired = {c.end for c in variant.connections}
        expected = 0
        for comp in root.findall(".//ssd:Component", NS):
            md = read_model_description(str(ssp_fmus[Path(comp.get("source")).stem]))
            by_name = {v.name: v for v in md.modelVariables}
            expected += sum(v.causality == "output" or (v.causality == "input" and (
                comp.get("name"), v.name) in wired) for v in md.modelVariables)
            for c in comp.findall("ssd:Connectors/ssd:Connector", NS):
                var = by_name[c.get("name")]
                typed = c.find(f"ssc:{var.type}", NS)  # the connector has its variable's type
                assert typed is not None and len(c) == 1, (name, c.get("name"), var.type)
                if var.type == "Real":  # a unit only where SSP gives one: Real connectors
                    unit = typed.get("unit")
                    assert unit == (var.unit or "1") and unit in defined, (name, c.get("name"))
                else:
                    assert typed.get("unit") is None, (name, c.get("name"))
        # every output, and the inputs that a connection of the table feeds
        assert len(root.findall(".//ssd:Connector", NS)) == expected, name
        de = root.find("ssd:DefaultExperiment", NS)
        assert (de.get("startTime"), de.get("stopTime")) == ssp_system.experiment()


def test_every_bound_value_is_the_fmu_default_unless_the_set_changes_it(freefloat_ssp: Path,
                                                                       ssp_system, ssp_fmus):
    """Read by the master's SSP reader and fmpy's modelDescription reader, not the generator:
    a value in an .ssv equals the start value of the variable it binds, except the values that
    the table's `set` lists (the adaptation law of each law_*.ssv, law 3's filter cutoff), which
    hold the value the table gives (an "@set:variable" reference resolved)."""
    changes = {name: {var.name: value for var, value in ssp_system.set_values[name]
                      if var.name in spec.get("set", {})}
               for name, spec in ssp_system.sets.items()}
    changed = 0
    with SspArchive(freefloat_ssp) as archive:
        for variant in ssp_system.variants:
            for comp in read_variant(archive, variant).components.values():
                md = read_model_description(str(ssp_fmus[Path(comp.source).stem]))
                start = {v.name: v.start for v in md.modelVariables}
                for p in comp.parameters:
                    listed = changes[Path(p.origin).stem]
                    where = f"{variant}: {comp.name}.{p.name} from {p.origin}"
                    if p.name in listed:
                        assert p.value == listed[p.name], where
                        changed += 1
                    else:
                        assert number(p.value) == number(start[p.name]), where
    assert changed > 0  # the exceptions are bound somewhere: the check sees them


def number(value) -> float:
    """A start value as a number: a Boolean's 'true' / 'false' (the .ssv's and the
    modelDescription's spelling, e.g. trajectory approach.detumble) as 1 / 0."""
    text = str(value).lower()
    if text in ("true", "false"):
        return float(text == "true")
    return float(value)


def test_every_set_gives_an_enumeration_by_its_integer_twin(entries, ssp_system, ssp_fmus):
    """An importer without Enumeration variables (OSP libcosim) skips an ssv:Enumeration, so a
    set that changes a setting with an Integer twin (`<name>_code`, fmu/sensor acc.source)
    gives the twin: the setting then reaches every importer."""
    twins = 0
    for name, spec in ssp_system.sets.items():
        md = read_model_description(str(ssp_fmus[spec["fmu"]]))
        kinds = {v.name: v.type for v in md.modelVariables}
        tree = etree.fromstring(entries[f"resources/{name}.ssv"])
        for p in tree.iter(f"{{{NS['ssv']}}}Parameter"):
            pname = p.get("name")
            if kinds.get(pname) == "Enumeration" and kinds.get(pname + "_code") == "Integer":
                raise AssertionError(f"resources/{name}.ssv sets the Enumeration {pname}: give "
                                     f"{pname}_code (Integer) instead")
            twins += pname.endswith("_code") and kinds.get(pname) == "Integer"
    assert twins >= 3  # capture_trajectory's shape and after, sensing_realistic's acc.source


def test_variants_differ_only_as_the_table_says(unpacked: Path, entries, ssp_system):
    path = unpacked.parent / "sources_only.ssp"
    with zipfile.ZipFile(path, "w") as zf:
        for name, data in entries.items():
            zf.writestr(name, data)
    with SspArchive(path) as a:
        assert a.variants() == sorted(ssp_system.variants)
        systems = {v: read_variant(a, v) for v in ssp_system.variants}
    for name, s in systems.items():
        v = ssp_system.variants[name]
        assert list(s.components) == v.components  # the system's, then the variant's own
        for comp, spec in s.components.items():
            assert spec.source == f"resources/{v.fmus[comp]}.fmu"
            assert sorted({Path(p.origin).stem for p in spec.parameters}) == sorted(
                v.bindings[comp]), (name, comp)
        assert [(c.start, c.end) for c in s.connections] == [(c.start, c.end)
                                                            for c in v.connections]
    # the robot set binds to the plant and to both controllers, the target set to the plant only
    base = systems["SystemStructure"]
    robot = [p for p in base.components["plant"].parameters if p.name.startswith("robot.")]
    for s in systems.values():
        assert [p for p in s.components["controller"].parameters
                if p.name.startswith("robot.")] == robot
        assert not any(p.name.startswith("target.")
                       for p in s.components["controller"].parameters)


def test_fmpy_read_ssd_reads_the_default_structure(unpacked: Path, entries, ssp_system):
    """fmpy's own reader accepts the archive and reads from it the structure the table means:
    the components with their FMUs, and every connection end to end."""
    from fmpy.ssp.ssd import read_ssd
    path = unpacked.parent / "for_fmpy.ssp"
    with zipfile.ZipFile(path, "w") as zf:
        for name, data in entries.items():
            zf.writestr(name, data)
    ssd = read_ssd(str(path))
    comps = {c.name: c for c in ssd.system.elements}
    table = ssp_system.variants["SystemStructure"]
    assert list(comps) == list(ssp_system.components)
    assert {n: c.source for n, c in comps.items()} == {
        n: f"resources/{table.fmus[n]}.fmu" for n in comps}
    assert [((c.startElement, c.startConnector), (c.endElement, c.endConnector))
            for c in ssd.system.connections] == [(c.start, c.end) for c in table.connections]


@pytest.mark.parametrize("edit, message", [
    (lambda t: t["connections"][0]["ports"].append("ref.rr"),
     "connection trajectory -> controller (SystemStructure): controller.fmu has no input "
     "named 'ref.rr'"),
    (lambda t: t["parameter_sets"]["law_none"].update(set={"lawn": 0}),
     "parameter set law_none: 'set' names ['lawn'], which its variables do not select"),
    (lambda t: t["components"]["plant"]["bindings"].append("gains"),
     "variant SystemStructure: component plant binds no parameter set 'gains'"),
    (lambda t: t["variants"]["Composite"].update(fmus={"controller": "controller_x"}),
     "variant Composite, component controller: no FMU 'controller_x' among"),
    (lambda t: t["components"]["plant"]["bindings"].append("controller_gains"),
     "parameter set controller_gains bound to plant: plant.fmu has no Real parameter 'Kv[1]'"),
])
def test_a_table_error_names_the_place(ssp_generator, ssp_fmus, edit, message):
    import tomllib
    table = tomllib.loads((ROOT / "ssp" / "system.toml").read_text())
    edit(table)
    fmus = {name: ssp_generator.read_fmu(path) for name, path in ssp_fmus.items()}
    with pytest.raises(ssp_generator.GenerateError) as err:
        ssp_generator.System(table, fmus)
    assert str(err.value).startswith("system.toml: ") and message in str(err.value)


def test_an_option_adds_to_every_variant_and_a_wrong_one_is_named(ssp_generator, ssp_fmus):
    """[options.ee2] (freefloat fmus --ee2): merged in, trajectory2 is a component of every
    variant, bound to its set with the values given, its ports wired; the table alone has none
    of it; an option or a set of it that is not there is named."""
    import tomllib

    from freefloat.sspgen.system import with_options
    table = tomllib.loads((ROOT / "ssp" / "system.toml").read_text())
    fmus = {name: ssp_generator.read_fmu(path) for name, path in ssp_fmus.items()}
    alone = ssp_generator.System(table, fmus)
    merged = ssp_generator.System(
        with_options(table, {"ee2": {"trajectory2": {"A": 0.05, "p0[1]": 0.5}}}, "system.toml"),
        fmus)
    assert all("trajectory2" not in v.components for v in alone.variants.values())
    for v in merged.variants.values():
        assert v.components.count("trajectory2") == 1 and v.fmus["trajectory2"] == "trajectory"
        wired = [c for c in v.connections if "trajectory2" in (c.start[0], c.end[0])]
        assert len(wired) == 3 + 4 + 6 + 6 and all(c.end[0] == "controller" for c in wired)
        assert len(v.connections) == len(alone.variants[v.name].connections) + len(wired) + 13
    values = {var.name: value for var, value in merged.set_values["trajectory2"]}
    assert values["A"] == "0.05" and values["p0[1]"] == "0.5" and values["n"] == "4.0"
    with pytest.raises(ssp_generator.GenerateError, match=r"no option 'ee3' \(options: ee2\)"):
        with_options(table, {"ee3": {}}, "system.toml")
    with pytest.raises(ssp_generator.GenerateError, match="option ee2 has no parameter set 'x'"):
        with_options(table, {"ee2": {"x": {}}}, "system.toml")
