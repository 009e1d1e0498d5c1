"""freefloat/robot/fmu_writer.py with Integer parameters (a robot's tree, DESIGN §18): the start
values it patches into modelDescription.xml (FMI 2.0 <Integer>, FMI 3.0 <Int32>) and
documentation/index.html are those the binaries serve from resources/parameters.txt, and what
the file may not say (a Real-looking value for an Integer) is refused by the binary naming the
line, and by the writer naming the variable."""

from __future__ import annotations

import re
import zipfile

import fmpy
import pytest
import treekit as tk
from fmi3kit import Slave3, extract_to
from fmikit import Instance, try_instantiate

from freefloat.errors import FreeFloatError
from freefloat.robot.fmu_writer import (
    effective_guid,
    fmi2_guid,
    fnv1a,
    format_integer,
    parameter_file,
    write_fmu,
)


def tree_names() -> list[str]:
    return [f"robot.joint[{k}].parent" for k in range(1, tk.N + 1)] + ["robot.ee.joint"]


@pytest.mark.parametrize("name", ["plant", "controller", "controller_gj"])
def test_integer_starts_in_the_description_page_and_binary(dist_dir, tmp_path, name):
    fmu = tk.write(dist_dir, name, tmp_path, tk.robot_values())
    with zipfile.ZipFile(fmu) as z:
        xml = z.read("modelDescription.xml").decode()
        page = z.read("documentation/index.html").decode()
        pfile = z.read("resources/parameters.txt").decode()
    assert "robot.joint[8].parent 0\n" in pfile and "robot.ee.joint 7\n" in pfile
    for var, value in zip(tree_names(), tk.PARENT + [tk.EE_JOINT]):
        m = re.search(r'<ScalarVariable name="' + re.escape(var) + r'"[^>]*>\s*<Integer start="'
                      r'(-?\d+)"', xml)
        assert m and int(m.group(1)) == value, var
        row = re.search(r"<code>" + re.escape(var) + r"</code></td>(?:<td>[^<]*</td>){4}<td>"
                        r"([^<]*)</td>", page)
        assert row and row.group(1) == str(value), var
    # The default (serial) start of joint 8 is 7: the writer did change it.
    dist_xml = (dist_dir / "descriptions" / name / str(tk.N) / "modelDescription.xml").read_text()
    assert re.search(r'name="robot.joint\[8\].parent"[^>]*>\s*<Integer start="7"', dist_xml)
    # The binary serves them: its GUID (the writer's mirror of effectiveGuid) is accepted and
    # fmi2GetInteger gives the file's values.
    inst = Instance(fmu, f"w_{name}")
    try:
        vrs = [inst.variables[v].valueReference for v in tree_names()]
        assert list(inst.fmu.getInteger(vrs)) == tk.PARENT + [tk.EE_JOINT]
    finally:
        inst.close()


def test_integer_starts_in_the_fmi3_description(dist_dir, tmp_path):
    fmu = tk.write_fmi3(dist_dir, "plant", tmp_path, tk.robot_values() | tk.array("q0", tk.Q0))
    with zipfile.ZipFile(fmu) as z:
        xml = z.read("modelDescription.xml").decode()
    for var, value in zip(tree_names(), tk.PARENT + [tk.EE_JOINT]):
        m = re.search(r'<Int32 name="' + re.escape(var) + r'"[^>]*?\sstart="(-?\d+)"', xml)
        assert m and int(m.group(1)) == value, var
    inst = Slave3(extract_to(fmu, tmp_path / "unzipped"), "w3")
    try:
        inst.start()
        got = [int(inst.get(v)[0]) for v in tree_names()]
        assert got == tk.PARENT + [tk.EE_JOINT]
    finally:
        inst.free()


def test_a_real_looking_integer_is_refused_by_the_writer_and_the_binary(dist_dir, tmp_path):
    values = tk.robot_values()
    values["robot.ee.joint"] = 7.5
    with pytest.raises(FreeFloatError, match=r"plant.fmu: robot.ee.joint: value 7.5 of an Integer"):
        tk.write(dist_dir, "plant", tmp_path, values)
    assert format_integer("x", 7.0) == "7"  # an integral float is the integer
    # A file that says "7.0" (by hand: the writer never does), with the GUID it implies: the
    # binary refuses it naming the line and the variable.
    fmu = tk.write(dist_dir, "plant", tmp_path, tk.robot_values())
    unzipped = tmp_path / "unzipped"
    fmpy.extract(str(fmu), str(unzipped))
    table = fmi2_guid(dist_dir, "plant", tk.N)
    good = (unzipped / "resources" / "parameters.txt").read_bytes()
    body = good[:good.rindex(b"end ")].replace(b"robot.ee.joint 7\n", b"robot.ee.joint 7.0\n")
    bad = body + f"end {fnv1a(body):016x}\n".encode()
    (unzipped / "resources" / "parameters.txt").write_bytes(bad)
    md = unzipped / "modelDescription.xml"
    md.write_text(md.read_text().replace(effective_guid(table, good), effective_guid(table, bad)))
    slave, log = try_instantiate(unzipped)
    assert slave is None
    line = body.decode().splitlines().index("robot.ee.joint 7.0") + 1
    assert any(f"resources/parameters.txt: line {line}: value '7.0' of Integer 'robot.ee.joint' "
               "is not an integer literal" in m for m in log), log


def test_parameter_file_writes_integers_as_literals():
    text = parameter_file("plant", "{g}", {"a": 2.0, "k": 3}, 9, frozenset({"k"})).decode()
    assert text.splitlines()[4:7] == ["count 2", "a 2", "k 3"]
    with pytest.raises(FreeFloatError, match="k: value 2.5"):
        parameter_file("plant", "{g}", {"k": 2.5}, 9, frozenset({"k"}))


def test_a_joint_count_beyond_24_is_refused(dist_dir, tmp_path):
    with pytest.raises(FreeFloatError, match="no description of plant for 25 joints"):
        write_fmu(dist_dir / "plant.fmu", tmp_path / "p.fmu", {}, joints=25,
                  descriptions=dist_dir / "descriptions")


@pytest.mark.parametrize("name", ["plant", "controller", "controller_gj"])
@pytest.mark.parametrize("joints", [6, 24])
def test_the_ends_of_the_joint_range_instantiate_and_step(dist_dir, tmp_path, name, joints):
    """6 and 24 joints (DESIGN §18): the build's description for the count, the binary's table
    for it (ports of n elements), a few steps without error."""
    fmu = tmp_path / f"{name}.fmu"
    write_fmu(dist_dir / f"{name}.fmu", fmu, {}, joints=joints,
              descriptions=dist_dir / "descriptions")
    inst = Instance(fmu, f"n{joints}_{name}")
    try:
        inst.fmu.exitInitializationMode()
        for k in range(5):
            inst.fmu.doStep(k * 1e-3, 1e-3)
        out = inst.port(["qdd_cmd" if name != "plant" else "q"]).get()
        assert len(out) == joints and all(abs(x) < 1e3 for x in out)
        vr = inst.variables["robot.joints"].valueReference
        assert inst.fmu.getInteger([vr]) == [joints]
    finally:
        inst.close()
