"""What freefloat/cosim/loading/ssp.py takes from fmpy beyond its public API, checked so that an
fmpy release that changes it fails here, loudly and by name, rather than as a wrong binding
somewhere else.

freefloat/cosim/loading/ssp.py calls fmpy.ssp.ssd.handle_system(system_element, filename=...) on an
element it parsed itself, pairs the returned components, connections and parameter bindings
with its own lxml elements by position (document order), reads Parameter.name/type/value/unit
and builds fmpy.ssp.ssd.Unit(**attributes). pyproject.toml allows fmpy's minor version only."""

from __future__ import annotations

import inspect
import tomllib
import zipfile
from pathlib import Path

import fmpy
import pytest
from fmpy.ssp import ssd as fssd
from lxml import etree
from packaging.requirements import Requirement

from freefloat.cosim.loading.ssp import NS

ROOT = Path(__file__).resolve().parents[2]


def test_installed_fmpy_is_in_the_range_pyproject_allows():
    deps = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["dependencies"]
    req = next(Requirement(d) for d in deps if Requirement(d).name.lower() == "fmpy")
    assert fmpy.__version__ in req.specifier, (fmpy.__version__, str(req.specifier))
    # held to one minor version: an upper bound below the next minor
    assert any(s.operator == "<" for s in req.specifier), str(req.specifier)


def test_handle_system_keeps_its_signature():
    params = list(inspect.signature(fssd.handle_system).parameters)
    # called as handle_system(system_element, filename=...)
    assert len(params) == 2 and params[1] == "filename", params
    assert {"ssd", "ssc", "ssv"} <= set(fssd.ns), fssd.ns


def test_unit_takes_the_base_unit_attributes():
    u = fssd.Unit(name="N.m", kg="1", m="2", s="-2", factor="1", offset="0")
    # freefloat.units.from_base reads these attributes (absent ones as 0, factor 1, offset 0)
    assert (u.name, u.kg, u.m, u.s, u.A, u.K, u.mol, u.cd, u.rad) == (
        "N.m", 1, 2, -2, 0, 0, 0, 0, 0)
    assert (u.factor, u.offset) == (1.0, 0.0)


@pytest.fixture(scope="module")
def ssd_and_system(freefloat_ssp: Path, tmp_path_factory):
    """The default variant of dist/freefloat.ssp: lxml's root and fmpy's System of it."""
    folder = tmp_path_factory.mktemp("fmpy_internals")
    with zipfile.ZipFile(freefloat_ssp) as z:
        names = [n for n in z.namelist() if n.endswith((".ssd", ".ssv"))]
        z.extractall(folder, names)
        sources = folder / "sources.ssp"
        with zipfile.ZipFile(sources, "w") as out:
            for n in names:
                out.writestr(n, z.read(n))
    root = etree.parse(str(folder / "SystemStructure.ssd")).getroot()
    sys_el = root.find("ssd:System", NS)
    return sys_el, fssd.handle_system(sys_el, filename=str(sources)), folder


def test_objects_come_in_document_order(ssd_and_system):
    sys_el, system, _ = ssd_and_system
    comps = sys_el.findall("ssd:Elements/ssd:Component", NS)
    assert [c.name for c in system.elements] == [c.get("name") for c in comps]
    assert [c.source for c in system.elements] == [c.get("source") for c in comps]
    conns = sys_el.findall("ssd:Connections/ssd:Connection", NS)
    assert len(conns) > 1
    assert [(c.startElement, c.startConnector, c.endElement, c.endConnector)
            for c in system.connections] == [
        (c.get("startElement"), c.get("startConnector"), c.get("endElement"),
         c.get("endConnector")) for c in conns]
    for comp, el in zip(system.elements, comps):
        pbs = el.findall("ssd:ParameterBindings/ssd:ParameterBinding", NS)
        assert [pb.source for pb in comp.parameterBindings] == [pb.get("source") for pb in pbs]


def test_bound_parameters_carry_name_type_value_and_unit(ssd_and_system):
    _, system, folder = ssd_and_system
    checked = 0
    for comp in system.elements:
        for pb in comp.parameterBindings:
            ssv = etree.parse(str(folder / pb.source)).getroot()
            expected = []
            for p in ssv.findall("ssv:Parameters/ssv:Parameter", NS):
                value = p[0]
                expected.append((p.get("name"), etree.QName(value).localname, value.get("value"),
                                 value.get("unit")))
            got = [(p.name, p.type, p.value, p.unit)
                   for pset in pb.parameterValues for p in pset.parameters]
            assert got == expected, pb.source
            checked += len(got)
    assert checked > 100  # the robot set alone has 128


def test_the_engine_imports_fmpy_without_ldconfig_and_with_the_same_c_library():
    """freefloat.cosim imports fmpy with ctypes.util.find_library("c") answered without
    running /sbin/ldconfig (a process at every run's start): no process is started, and the C
    library fmpy allocates with is the one find_library itself names."""
    import os
    import subprocess
    import sys

    if not os.confstr("CS_GNU_LIBC_VERSION"):
        pytest.skip("not glibc: fmpy looks for the C library itself")
    code = ("import subprocess, sys\n"
            "started = []\n"
            "popen = subprocess.Popen.__init__\n"
            "def record(self, args, *a, **k):\n"
            "    started.append(args)\n"
            "    popen(self, args, *a, **k)\n"
            "subprocess.Popen.__init__ = record\n"
            "import freefloat.cosim, fmpy\n"
            "print(started, fmpy.libc._name)\n"
            "import ctypes.util\n"
            "print(ctypes.util.find_library('c'), len(started) > 0)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=ROOT, check=True).stdout.split("\n")
    assert out[0] == "[] libc.so.6", out
    # find_library, asked afterwards, does start ldconfig (the recorder works) and names it
    assert out[1] == "libc.so.6 True", out
