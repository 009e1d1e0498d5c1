"""`freefloat fmus --fmi 3`: a URDF robot's FMU set as FMI 3.0 (DESIGN §19), from dist/fmi3's
binaries and the build's FMI 3.0 descriptions for the joint count (dist/fmi3/descriptions/).

For the Panda (7 joints) and the UR5 (6 joints, another count than the build's), written with
the choices of their FMI 2.0 sets (robotkit.write_arm, the README's rows):
- the build's FMI 3.0 description of every joint count 6 to 12 is valid, of that count;
- the set is the seven FMI 3.0 FMUs and nothing else (no SSP: SSP 1.0 wires FMI 2.0 FMUs only),
  each valid for fmpy, with the same amplitude and q0 as the FMI 2.0 set;
- the plant's joint count `robot.joints` is the robot's, and its joint arrays have that length;
  its Model Exchange interface takes the robot too (fmpy's CVode against the FMI 2.0 plant);
- each FMU carries its FMI 2.0 form's resources/parameters.txt (and the plant its drawing), byte
  for byte, and the same documentation;
- each FMU run alone by fmpy (FMU3Slave; FMU2Slave for the FMI 2.0 form) under the same varying
  inputs gives the FMI 2.0 FMU's outputs bit for bit: the same binary code on the same start
  values, the FMI 3.0 layer only maps value references (tolerance 0, as
  tests/py/test_fmi3_fmus.py for dist/). (fmpy's simulate_fmu cannot drive these FMI 3.0 FMUs'
  inputs: it stacks the inputs of one type into one table, which fails on arrays of different
  sizes.)
"""

from __future__ import annotations

import re
import shutil
import zipfile

import clikit
import numpy as np
import pytest
from fmi3kit import Slave3, extract_to
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu
from fmurun3 import elements
from robotkit import ARMS, MOUNT, SHIPPED

from freefloat.errors import FreeFloatError
from freefloat.robot.pipeline import write_fmus
from freefloat.robot.write import FMUS

JOINT_ARRAYS = ("q", "qd", "tau", "qdd_cmd", "q0", "qd0")


def write_arm3(out, dist, name):
    """robotkit.write_arm of `name` with fmi=3: (out, the Written)."""
    from freefloat.robot import Satellite, write_fmus
    from freefloat.robot.mount import CHAPTER_BASE
    path, ee, _ = SHIPPED[name]
    return out, write_fmus(path, ee, out, dist, satellite=Satellite(CHAPTER_BASE, MOUNT),
                           q0_deg=ARMS[name], fmi=3)


@pytest.fixture(params=sorted(ARMS))
def arm_sets(request, shared, dist_dir):
    """(name, joints, FMI 2.0 set's folder and Written, FMI 3.0 set's folder and Written)."""
    name = request.param
    out2, w2 = request.getfixturevalue(f"{name}_set")
    out3, w3 = shared.get("arm3", (name, str(dist_dir)),
                          lambda: write_arm3(shared.folder / f"{name}_set3", dist_dir, name))
    return name, SHIPPED[name][2], out2, w2, out3, w3


def test_written_fmi3_set(arm_sets):
    name, n, _, w2, out3, w3 = arm_sets
    assert sorted(p.relative_to(out3).as_posix() for p in w3.files) == \
        sorted(f"{f}.fmu" for f in FMUS)
    assert w3.amplitude == w2.amplitude and np.array_equal(w3.q0, w2.q0)
    assert w3.robot.n == n
    for f in FMUS:
        assert validate_fmu(str(out3 / f"{f}.fmu")) == [], f"{name} {f}"
        assert read_model_description(str(out3 / f"{f}.fmu")).fmiVersion == "3.0"


@pytest.mark.parametrize("fmu", ["plant", "controller", "controller_gj"])
def test_joint_arrays_have_the_robots_joint_count(arm_sets, fmu):
    name, n, out2, _, out3, _ = arm_sets
    md = read_model_description(str(out3 / f"{fmu}.fmu"))
    by_name = {v.name: v for v in md.modelVariables}
    joints = by_name["robot.joints"]
    assert (joints.type, joints.variability, int(joints.start)) == ("UInt64", "constant", n)
    arrays = [by_name[a] for a in JOINT_ARRAYS if a in by_name]
    assert len(arrays) >= 3, f"{name} {fmu}: {[v.name for v in arrays]}"
    md2 = {v.name: v for v in read_model_description(str(out2 / f"{fmu}.fmu")).modelVariables}
    for v in arrays:
        assert [d.valueReference for d in v.dimensions] == [joints.valueReference], v.name
        if v.start is not None:  # the FMI 2.0 set's n start values, element by element
            assert [float(x) for x in str(v.start).split()] == \
                [float(md2[f"{v.name}[{k}]"].start) for k in range(1, n + 1)], v.name
    result = simulate_fmu(str(out3 / f"{fmu}.fmu"), stop_time=0.01, output_interval=0.01)
    for a in ("q", "qd", "qdd_cmd"):
        if a in result.dtype.names:
            assert result[a].shape == (2, n), f"{name} {fmu}: {a} {result[a].shape}"


@pytest.mark.parametrize("fmu", FMUS)
def test_same_resources_and_documentation_as_fmi2(arm_sets, fmu):
    _, _, out2, _, out3, _ = arm_sets
    with zipfile.ZipFile(out2 / f"{fmu}.fmu") as z2, zipfile.ZipFile(out3 / f"{fmu}.fmu") as z3:
        res2 = sorted(n for n in z2.namelist() if n.startswith("resources/"))
        res3 = sorted(n for n in z3.namelist() if n.startswith("resources/"))
        assert res2 == res3
        if fmu in ("plant", "controller", "controller_gj", "trajectory"):
            assert "resources/parameters.txt" in res3  # the robot's, or the motion's
        for n in res2 + ["documentation/index.html"]:
            assert z2.read(n) == z3.read(n), n
        guid = re.search(r'guid="(\{[^"]+\})"', z2.read("modelDescription.xml").decode())
        token = re.search(r'instantiationToken="(\{[^"]+\})"',
                          z3.read("modelDescription.xml").decode())
    # Both derived from their own table with the same file: equal only where the tables'
    # GUIDs are (every FMU but the plant, whose FMI 3.0 table has its continuous states).
    assert (guid.group(1) == token.group(1)) == (fmu != "plant")


STEPS, STEP = 200, 1e-3  # communication points and step (s), as in the scenarios


def varying_inputs(md2) -> dict[str, np.ndarray]:
    """Each Real input of the FMI 2.0 form: its start plus a small sine of its own frequency (a
    tenth of its start's size, at least 0.01), at the STEPS communication points."""
    t = np.arange(STEPS) * STEP
    starts = [(v.name, float(v.start or 0.0)) for v in md2.modelVariables
              if v.causality == "input" and v.type == "Real"]
    return {name: s + max(0.1 * abs(s), 0.01) * np.sin(2 * np.pi * (1 + j % 5) * t / 0.2)
            for j, (name, s) in enumerate(starts)}


def run_fmi2(unzipped, values: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """fmpy's FMU2Slave through the inputs: each Real output's value at every point."""
    md = read_model_description(str(unzipped))
    s = FMU2Slave(guid=md.guid, unzipDirectory=str(unzipped),
                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName="fmi2")
    s.instantiate()
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    by_name = {v.name: v.valueReference for v in md.modelVariables}
    ins = [by_name[n] for n in values]
    outs = [v for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
    rows = []
    for k in range(STEPS):
        s.setReal(ins, [float(values[n][k]) for n in values])
        rows.append(s.getReal([v.valueReference for v in outs]))
        s.doStep(k * STEP, STEP)
    s.terminate()
    s.freeInstance()
    return {v.name: np.array(rows)[:, j] for j, v in enumerate(outs)}


def run_fmi3(unzipped, values: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """fmpy's FMU3Slave (fmi3kit.Slave3) through the same inputs, an FMI 2.0 name x[k] set as
    element k of the FMI 3.0 array x: each Float64 output element by its FMI 2.0 name."""
    s = Slave3(unzipped, "fmi3")
    s.start()
    ins = [v for v in s.md.modelVariables if v.causality == "input" and v.type == "Float64"]
    outs = [v for v in s.md.modelVariables if v.causality == "output" and v.type == "Float64"]
    names = {v.name: elements(s.md, v) for v in ins + outs}
    rows = []
    for k in range(STEPS):
        for v in ins:
            s.set(v.name, [values[n][k] for n in names[v.name]])
        rows.append(np.concatenate([s.get(v.name) for v in outs]))
        s.slave.doStep(k * STEP, STEP)
    s.slave.terminate()
    s.free()
    order = [n for v in outs for n in names[v.name]]
    return {n: np.array(rows)[:, j] for j, n in enumerate(order)}


@pytest.mark.parametrize("fmu", FMUS)
def test_simulates_alone_as_the_fmi2_fmu(arm_sets, fmu, tmp_path):
    name, _, out2, _, out3, _ = arm_sets
    u2 = extract_to(out2 / f"{fmu}.fmu", tmp_path / "fmi2")
    u3 = extract_to(out3 / f"{fmu}.fmu", tmp_path / "fmi3")
    values = varying_inputs(read_model_description(str(u2)))
    if fmu == "target":  # at rest by default: held, it follows the varying held.* inputs
        values["attached"] = np.ones_like(values["attached"])
    a, b = run_fmi2(u2, values), run_fmi3(u3, values)
    assert sorted(a) == sorted(b)
    moving = 0
    for column, y in a.items():
        np.testing.assert_array_equal(b[column], y, err_msg=f"{name} {fmu}: {column}")
        moving += np.ptp(y) > 0
    assert moving > 0, f"{name} {fmu}: no output changes: the comparison shows nothing"


def test_plant_as_model_exchange_is_the_robots(arm_sets):
    """The written FMI 3.0 plant's Model Exchange interface takes the robot too: 13 + 3n
    continuous states, and fmpy's CVode integrates it to the FMI 2.0 co-simulation plant's
    numbers under a constant joint command qdd_cmd = 0.05 rad/s2 for 1 s. Tolerance as in
    tests/py/test_plant_me.py: CVode's local error held to rtol |x| + atol (atol = rtol times a
    nominal of 1) on each of the at most N = 100 output intervals where fmpy stops it, summed,
    times 10 for the error estimate being an estimate: 10 N rtol (max|x| + 1); the
    co-simulation plant's own error (~1e-13 per step) adds nothing at that scale."""
    name, n, out2, _, out3, _ = arm_sets
    md = read_model_description(str(out3 / "plant.fmu"))
    assert md.modelExchange is not None and len(md.derivatives) == 13 + 3 * n
    t = np.array([0.0, 1.0])
    u3 = np.zeros(2, dtype=[("time", float), ("qdd_cmd", float, (n,))])
    u3["time"], u3["qdd_cmd"] = t, 0.05
    u2 = np.zeros(2, dtype=[("time", float)] + [(f"qdd_cmd[{k}]", float)
                                                 for k in range(1, n + 1)])
    u2["time"] = t
    for k in range(1, n + 1):
        u2[f"qdd_cmd[{k}]"] = 0.05
    rtol = 1e-10
    me = simulate_fmu(str(out3 / "plant.fmu"), fmi_type="ModelExchange", solver="CVode",
                      relative_tolerance=rtol, stop_time=1.0, output_interval=0.01, input=u3,
                      record_events=False)
    cs = simulate_fmu(str(out2 / "plant.fmu"), stop_time=1.0, output_interval=0.01, input=u2)
    assert len(me) == len(cs) == 101
    a, b = me["q"], np.column_stack([cs[f"q[{k}]"] for k in range(1, n + 1)])
    assert np.ptp(b[:, 0]) > 0.02  # 0.05 t^2 / 2: it moves
    bound = 10 * 100 * rtol * (np.max(np.abs(b)) + 1.0)
    assert np.max(np.abs(a - b)) < bound, f"{name}: {np.max(np.abs(a - b))} > {bound}"


def test_command_writes_fmi3_and_says_no_ssp(tmp_path):
    path, ee, _ = SHIPPED["ur5"]
    out = tmp_path / "out"
    r = clikit.run_cli(["fmus", str(path), "--ee", ee, "--out", str(out), "--fmi", "3"])
    assert r.returncode == 0, r.stderr
    assert f"wrote {len(FMUS)} files" in r.stdout and "--fmi 3" in r.stdout
    assert "no SSP: freefloat.ssp (SSP 1.0) wires FMI 2.0 FMUs only" in r.stdout
    assert sorted(p.name for p in out.iterdir()) == sorted(f"{f}.fmu" for f in FMUS)
    md = read_model_description(str(out / "plant.fmu"))
    assert md.fmiVersion == "3.0"
    assert [int(v.start) for v in md.modelVariables if v.name == "robot.joints"] == [6]


def test_a_joint_count_without_fmi3_descriptions_is_refused_before_writing(tmp_path, dist_dir):
    """A dist/ whose FMI 3.0 part lacks the descriptions for the robot's count: one line naming
    dist/fmi3 and the FMU, nothing written (the FMI 2.0 part is complete)."""
    dist = tmp_path / "dist"
    shutil.copytree(dist_dir / "descriptions", dist / "descriptions")
    shutil.copytree(dist_dir / "fmi3", dist / "fmi3")
    for name in FMUS:
        shutil.copyfile(dist_dir / f"{name}.fmu", dist / f"{name}.fmu")
    shutil.rmtree(dist / "fmi3" / "descriptions" / "plant" / "6")
    path, ee, _ = SHIPPED["ur5"]
    with pytest.raises(FreeFloatError, match=r"fmi3: no description of plant.fmu for 6 joints"):
        write_fmus(path, ee, tmp_path / "out", dist, fmi=3)
    assert not (tmp_path / "out").exists()
    write_fmus(path, ee, tmp_path / "out2", dist)  # FMI 2.0 from the same dist/: complete
    assert (tmp_path / "out2" / "freefloat.ssp").is_file()


@pytest.mark.parametrize("fmu", ["plant", "controller", "controller_gj"])
def test_every_count_has_a_valid_fmi3_description(dist_dir, fmu, tmp_path, monkeypatch):
    """dist/fmi3/descriptions/<fmu>/<n>/ for n = 6 .. 12: fmpy validates each (the description
    alone in an archive), robot.joints = n and the joint arrays of that dimension, a token per
    count; the build's count 7 is dist/fmi3/<fmu>.fmu's own description byte for byte."""
    from fmpy.validation import validate_fmu
    from test_robot_joint_counts import COUNTS, _NameParser
    monkeypatch.setattr("lark.Lark", _NameParser)  # as test_robot_joint_counts: names parsed once
    tokens = set()
    for n in COUNTS:
        folder = dist_dir / "fmi3" / "descriptions" / fmu / str(n)
        archive = tmp_path / f"{fmu}{n}.fmu"
        with zipfile.ZipFile(archive, "w") as z:
            z.write(folder / "modelDescription.xml", "modelDescription.xml")
        assert validate_fmu(str(archive)) == [], (fmu, n)
        md = read_model_description(str(archive), validate=False)
        assert md.fmiVersion == "3.0"
        tokens.add(md.instantiationToken)
        by_name = {v.name: v for v in md.modelVariables}
        joints = by_name["robot.joints"]
        assert (joints.type, joints.variability, int(joints.start)) == ("UInt64", "constant", n)
        assert [d.valueReference for d in by_name["q"].dimensions] == [joints.valueReference]
        starts = [v for a, v in by_name.items() if a in JOINT_ARRAYS and v.start is not None]
        assert all(len(str(v.start).split()) == n for v in starts), (fmu, n)
    assert len(tokens) == len(COUNTS)
    with zipfile.ZipFile(dist_dir / "fmi3" / f"{fmu}.fmu") as z:
        own = dist_dir / "fmi3" / "descriptions" / fmu / "7"
        assert (own / "modelDescription.xml").read_bytes() == z.read("modelDescription.xml")
        assert (own / "documentation" / "index.html").read_bytes() == z.read(
            "documentation/index.html")
