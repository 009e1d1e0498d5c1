"""The FMI 3.0 co-simulation FMUs (DESIGN §19): every distributed FMU also as dist/fmi3/<name>.fmu,
generated from the same variable table as its FMI 2.0 form. fmpy validates each and simulates
each alone; the two forms of an FMU give the same numbers; arrays are whole where their elements
share a unit; instances are independent; FMU state get/set/serialize and reset; bad calls are
fmi3Error with a message naming what was wrong."""

from __future__ import annotations

import ctypes
import re
import subprocess
import zipfile

import numpy as np
import pytest
from fmi3kit import ERROR, Slave3, extract_to, fmi3_manifest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu
from test_binaries import manifest

DIST_NAMES = ["adaptation", "controller", "controller_gj", "plant", "sensor", "trajectory"]


@pytest.fixture(scope="module")
def fmi3_fmus(build_dir):
    return fmi3_manifest(build_dir)


@pytest.fixture(scope="module")
def unzipped3(fmi3_fmus, tmp_path_factory):
    where = tmp_path_factory.mktemp("fmi3")
    return {name: extract_to(fmu, where / name) for name, fmu in fmi3_fmus.items()}


def test_every_distributed_fmu_has_an_fmi3_form(build_dir, fmi3_fmus, dist_dir):
    dist = sorted(name for name, kind, _ in manifest(build_dir) if kind == "dist")
    assert sorted(fmi3_fmus) == dist
    assert set(DIST_NAMES) <= set(dist)
    for name, fmu in fmi3_fmus.items():
        assert fmu.parent.resolve() == (dist_dir / "fmi3").resolve()
        with zipfile.ZipFile(fmu) as zf:
            names = set(zf.namelist())
        with zipfile.ZipFile(dist_dir / f"{name}.fmu") as zf:
            has_win64 = f"binaries/win64/{name}.dll" in zf.namelist()
        expected = {"modelDescription.xml", "documentation/index.html",
                    f"binaries/x86_64-linux/{name}.so", "sources/buildDescription.xml",
                    "sources/CMakeLists.txt", "sources/fmi3_exports.map"}
        if has_win64:  # the FMI 2.0 form has win64 binaries: so must the FMI 3.0 one
            expected.add(f"binaries/x86_64-windows/{name}.dll")
        assert expected <= names, f"{name}: lacks {sorted(expected - names)}"


@pytest.mark.parametrize("name", DIST_NAMES)
def test_fmpy_validates(name, fmi3_fmus):
    assert validate_fmu(str(fmi3_fmus[name])) == []


@pytest.mark.parametrize("name", DIST_NAMES)
def test_exports_only_fmi3_functions(name, unzipped3):
    so = unzipped3[name] / "binaries" / "x86_64-linux" / f"{name}.so"
    out = subprocess.run(["nm", "-D", "--defined-only", str(so)], capture_output=True, text=True,
                         check=True).stdout
    symbols = {line.split()[-1] for line in out.splitlines() if line.strip()}
    assert symbols and all(s.startswith("fmi3") for s in symbols), sorted(symbols)[:10]
    assert {"fmi3InstantiateCoSimulation", "fmi3DoStep", "fmi3GetFloat64", "fmi3SetFloat64",
            "fmi3GetFMUState", "fmi3SerializeFMUState", "fmi3Reset"} <= symbols


def element_of(name: str) -> tuple[str, int]:
    m = re.fullmatch(r"(.*)\[(\d+)\]", name)
    return (m.group(1), int(m.group(2))) if m else (name, 0)


def number(text) -> float:
    """A start value as a number, booleans as 0/1 (fmpy gives them as text or bool)."""
    return float({"true": 1, "false": 0}.get(str(text).lower(), text))


@pytest.mark.parametrize("name", DIST_NAMES)
def test_same_table_arrays_whole(name, dist_fmu, unzipped3):
    """Each FMI 2.0 scalar is an FMI 3.0 scalar of its name or element k of an array, with its
    causality, variability, unit, description and start; an array has one unit."""
    md2 = read_model_description(str(dist_fmu(name)))
    md3 = read_model_description(str(unzipped3[name]))
    by_name = {v.name: v for v in md3.modelVariables}
    joints = by_name.get("robot.joints")
    if joints is not None:  # a robot model: the joint count an UInt64 constant
        assert (joints.type, joints.variability, int(joints.start)) == ("UInt64", "constant", 7)
    assert [v.name for v in md3.modelVariables if v.causality == "independent"] == ["time"]
    for v2 in md2.modelVariables:
        v3, k = (by_name[v2.name], 0) if v2.name in by_name else (None, 0)
        if v3 is None:
            base, k = element_of(v2.name)
            v3 = by_name[base]
            assert v3.dimensions, f"{name}: {base} holds {v2.name} but is no array"
            if v2.name.startswith(("q[", "qd[", "tau[", "qdd_cmd[")):
                assert v3.dimensions[0].valueReference == joints.valueReference
        assert (v3.causality, v3.variability, v3.unit, v3.description) == (
            v2.causality, v2.variability, v2.unit, v2.description), v2.name
        if v2.start is not None:
            starts = str(v3.start).split() if v3.dimensions else [str(v3.start)]
            assert number(starts[max(k - 1, 0)]) == number(v2.start), v2.name
    # elements of different units stay scalars, each with its own
    if name == "plant":
        assert by_name["ee.twist[1]"].unit == "m/s" and by_name["ee.twist[4]"].unit == "rad/s"
        assert by_name["q"].unit == "rad" and by_name["ee.r"].dimensions[0].start == 3


@pytest.mark.parametrize("name", DIST_NAMES)
def test_simulates_alone_as_its_fmi2_form(name, dist_fmu, fmi3_fmus):
    """The same model code on the same start values and inputs: the layer only maps value
    references, so the two forms give bit-identical outputs (tolerance 0)."""
    a = simulate_fmu(str(dist_fmu(name)), stop_time=0.2, output_interval=0.01)
    b = simulate_fmu(str(fmi3_fmus[name]), stop_time=0.2, output_interval=0.01)
    assert len(a) == len(b) == 21
    compared = 0
    for column in b.dtype.names:
        x = b[column]
        if x.ndim == 2:
            for k in range(x.shape[1]):
                np.testing.assert_array_equal(a[f"{column}[{k + 1}]"], x[:, k])
                compared += 1
        else:
            np.testing.assert_array_equal(a[column], x)
            compared += 1
    assert compared == len(a.dtype.names)


def run_plant(inst: Slave3, steps: int, t0: float = 0.0, h: float = 1e-3) -> np.ndarray:
    for k in range(steps):
        inst.slave.doStep(t0 + k * h, h)
    return np.concatenate([inst.get("q"), inst.get("qd"), inst.get("base.r")])


def started_plant(unzipped, name):
    inst = Slave3(unzipped, name)
    inst.start()
    inst.set("qdd_cmd", [0.5, -0.3, 0.2, 0.1, -0.4, 0.3, 0.2])
    return inst


def test_plant_instances_state_serialize_reset(unzipped3):
    d = unzipped3["plant"]
    a, b = started_plant(d, "a"), started_plant(d, "b")
    start = np.concatenate([a.get("q"), a.get("qd"), a.get("base.r")])
    middle = run_plant(a, 50)
    state = a.slave.getFMUState()
    blob = a.slave.serializeFMUState(state)
    after = run_plant(a, 50, 0.05)
    assert np.all(after[7:14] != middle[7:14]) and np.all(middle[:7] != start[:7])  # it moves
    # b, stepped interleaved with a, gives a's numbers (the instances share nothing)
    run_plant(b, 50)
    assert np.array_equal(run_plant(b, 50, 0.05), after)
    a.slave.setFMUState(state)
    assert np.array_equal(run_plant(a, 50, 0.05), after)
    c = Slave3(d, "c")
    restored = c.slave.deserializeFMUState(blob)
    c.slave.setFMUState(restored)
    c.set("qdd_cmd", [0.5, -0.3, 0.2, 0.1, -0.4, 0.3, 0.2])
    assert np.array_equal(run_plant(c, 50, 0.05), after)
    a.slave.reset()
    a.start()
    a.set("qdd_cmd", [0.5, -0.3, 0.2, 0.1, -0.4, 0.3, 0.2])
    assert np.array_equal(run_plant(a, 100), after)
    for x in (a, b, c):
        x.free()


def test_bad_calls_are_errors_naming_what(unzipped3):
    inst = Slave3(unzipped3["plant"], "bad")
    step = inst.status("DoStep", 0.0, 1e-3, True, *(ctypes.byref(ctypes.c_bool())
                                                     for _ in range(3)),
                       ctypes.byref(ctypes.c_double()))
    assert step == ERROR
    assert "illegal call sequence" in inst.log.messages(ERROR)[-1]
    inst.slave.reset()
    inst.start()
    q = inst.var["q"].valueReference
    vr = (ctypes.c_uint32 * 1)(q)
    ints = (ctypes.c_int32 * 7)()
    assert inst.status("GetInt32", vr, 1, ints, 7) == ERROR
    assert "variable 'q'" in inst.log.messages(ERROR)[-1]
    assert "Float64" in inst.log.messages(ERROR)[-1]
    inst.slave.reset()
    inst.start()
    reals = (ctypes.c_double * 3)()
    assert inst.status("GetFloat64", vr, 1, reals, 3) == ERROR
    assert "nValues is 3" in inst.log.messages(ERROR)[-1]
    assert "hold 7 values" in inst.log.messages(ERROR)[-1]
    inst.free()
    with pytest.raises(Exception, match="instantiate"):
        Slave3(unzipped3["plant"], "token", token="{00000000-0000-0000-0000-000000000000}")
