"""Robot FMUs of any joint count (6 to 12) on the one binary of dist/.

- dist/descriptions/<fmu>/<n>/ is what the binary's table for n gives: for the build's own 7 it
  is the FMU's modelDescription.xml and documentation byte for byte (one generator, one table);
  every n is a valid FMI 2.0 description (fmpy's validation) with arrays of n and its own GUID;
- the binary builds the table its resources/parameters.txt names (`joints n`) and accepts only
  the description of that table: an FMU of 6 joints with the 7-joint description, or without
  its file, fails to instantiate with one line;
- an FMU state of a 6-joint instance is refused by a 7-joint one (the snapshot's GUID tag);
- the UR5's replay and a generated 12-joint arm (the largest count) run where Pinocchio puts
  them.
"""

from __future__ import annotations

import re
import shutil
import zipfile

import fmikit
import lark
import numpy as np
import pytest
from fmpy import read_model_description

from freefloat.robot.geometry import Placement
from freefloat.robot.mount import CHAPTER_BASE, Satellite
from freefloat.robot.pipeline import write_fmus
from freefloat.robot.tree import MAX_JOINTS
from freefloat.robot.write import ROBOT_FMUS

COUNTS = range(6, 13)
#: The arrays of the joint count, by FMU (other arrays, e.g. Kv[1..6], are fixed).
JOINT_ARRAYS = {"plant": ("q", "qd", "qdd_cmd", "tau", "q0", "qd0", "limits.effort"),
                "controller": ("q", "qd", "qdd_cmd"), "controller_gj": ("q", "qd", "qdd_cmd")}


def _arm_urdf(n: int) -> str:
    """A serial arm of n revolute joints, axes alternating z, y, x, 0.18 m links."""
    axes = ["0 0 1", "0 1 0", "1 0 0"]
    parts = ['<?xml version="1.0"?>', f'<robot name="arm{n}">',
             '<link name="root"><inertial><mass value="5"/><origin xyz="0 0 0"/>'
             '<inertia ixx="0.05" iyy="0.05" izz="0.05" ixy="0" ixz="0" iyz="0"/>'
             '</inertial></link>']
    parent = "root"
    for i in range(1, n + 1):
        parts.append(f'<link name="l{i}"><inertial><mass value="{2.0 - 0.1 * i:.2f}"/>'
                     '<origin xyz="0 0 0.09"/><inertia ixx="0.006" iyy="0.006" izz="0.002" '
                     'ixy="0" ixz="0" iyz="0"/></inertial></link>')
        z = 0.1 if i == 1 else 0.18
        parts.append(f'<joint name="j{i}" type="revolute"><parent link="{parent}"/>'
                     f'<child link="l{i}"/><origin xyz="0 0 {z}" rpy="0 0 0"/>'
                     f'<axis xyz="{axes[(i - 1) % 3]}"/>'
                     '<limit effort="100" velocity="2" lower="-3" upper="3"/></joint>')
        parent = f"l{i}"
    parts.append('<link name="tool"/>')
    parts.append(f'<joint name="tool_fixed" type="fixed"><parent link="{parent}"/>'
                 '<child link="tool"/><origin xyz="0 0 0.1"/></joint>')
    parts.append("</robot>")
    return "\n".join(parts) + "\n"


@pytest.fixture(scope="module")
def arm12_set(tmp_path_factory, dist_dir):
    """The largest arm the binaries take: 12 joints, axes alternating z, y, x."""
    where = tmp_path_factory.mktemp("arm12")
    (where / "arm12.urdf").write_text(_arm_urdf(12))
    mount = Placement(np.eye(3), np.array([0.3, 0.0, 0.5]))
    written = write_fmus(where / "arm12.urdf", "tool", where / "out", dist_dir,
                         satellite=Satellite(CHAPTER_BASE, mount))
    return where / "out", written, where / "arm12.urdf", mount


@pytest.mark.parametrize("name", ROBOT_FMUS)
def test_the_builds_count_is_the_fmus_own_description(dist_dir, dist_fmu, name):
    folder = dist_dir / "descriptions" / name / "7"
    with zipfile.ZipFile(dist_fmu(name)) as z:
        assert (folder / "modelDescription.xml").read_bytes() == z.read("modelDescription.xml")
        assert (folder / "documentation" / "index.html").read_bytes() == z.read(
            "documentation/index.html")


_LARK = lark.Lark  # the real one, kept before any test replaces it


class _NameParser:
    """lark.Lark for fmpy's validation of structured variable names, each distinct name parsed
    once per process. fmpy builds an Earley parser of the FMI grammar and parses every name
    with it, for every description: ~300 names a count, seven counts, three FMUs, most names
    (q[1], robot.link[1].mass, ...) the same in all of them: 20 to 25 s an FMU. A name's parse
    depends only on the grammar and the name, so its outcome (a tree, or the exception it
    raised, raised again) is the one the Earley parser gives: every name is still checked."""

    _parsers: dict[tuple[str, str, str], lark.Lark] = {}  # (grammar, start, options)
    _outcomes: dict[tuple[str, str, str, str], tuple[bool, object]] = {}  # and the name

    def __init__(self, grammar: str, start: str = "start", **options) -> None:
        self.key = (grammar, start, repr(sorted(options.items())))
        if self.key not in self._parsers:
            self._parsers[self.key] = _LARK(grammar, start=start, **options)
        self.real = self._parsers[self.key]

    def parse(self, text: str):
        key = (*self.key, text)
        if key not in self._outcomes:
            try:
                self._outcomes[key] = (True, self.real.parse(text))
            except Exception as e:  # what fmpy catches: the name's problem
                self._outcomes[key] = (False, e)
        ok, outcome = self._outcomes[key]
        if not ok:
            raise outcome
        return outcome


@pytest.mark.parametrize("name", ROBOT_FMUS)
def test_every_count_is_a_valid_description_of_its_own(dist_dir, name, tmp_path, monkeypatch):
    from fmpy.validation import validate_fmu
    monkeypatch.setattr("lark.Lark", _NameParser)  # fmpy imports it when it validates names
    guids = set()
    for n in COUNTS:
        xml = dist_dir / "descriptions" / name / str(n) / "modelDescription.xml"
        # fmpy validates an FMU archive: the description alone in one (no binary needed).
        fmu = tmp_path / f"{name}{n}.fmu"
        with zipfile.ZipFile(fmu, "w") as z:
            z.write(xml, "modelDescription.xml")
        assert validate_fmu(str(fmu)) == [], (name, n)
        md = read_model_description(str(fmu), validate=False)  # just validated, schema too
        guids.add(md.guid)
        names = [v.name for v in md.modelVariables]
        assert [v.valueReference for v in md.modelVariables] == list(range(len(names)))
        joints = [v for v in md.modelVariables if v.name == "robot.joints"]
        assert [(v.type, v.causality, v.variability, int(v.start)) for v in joints] == [
            ("Integer", "local", "constant", n)]
        for array in JOINT_ARRAYS[name]:
            got = [x for x in names if re.fullmatch(re.escape(array) + r"\[\d+\]", x)]
            assert got == [f"{array}[{k}]" for k in range(1, n + 1)], (name, n, array)
        links = {int(m) for m in re.findall(r"robot\.link\[(\d+)\]\.mass", " ".join(names))}
        assert links == set(range(1, n + 1))
        assert f"{n}-DOF" in md.description or name != "plant"
    assert len(guids) == len(COUNTS)  # a table per count, a GUID per table


def test_the_description_must_be_the_resources_count(ur5_set, dist_dir, tmp_path):
    out, written = ur5_set
    assert written.robot.n == 6
    good = fmikit.extract_fmu(out / "plant.fmu", tmp_path / "good")
    slave, messages = fmikit.try_instantiate(good)
    assert slave is not None, messages
    slave.freeInstance()
    # The 7-joint description beside the 6-joint resource: another table, another GUID.
    seven = fmikit.extract_fmu(out / "plant.fmu", tmp_path / "seven")
    shutil.copyfile(dist_dir / "descriptions" / "plant" / "7" / "modelDescription.xml",
                    seven / "modelDescription.xml")
    slave, messages = fmikit.try_instantiate(seven)
    assert slave is None and len(messages) == 1, messages
    assert "does not match this binary of model 'plant'" in messages[0]
    assert "with its resources/parameters.txt" in messages[0]
    # The 6-joint description without the resource: the binary builds its own 7-joint table.
    bare = fmikit.extract_fmu(out / "plant.fmu", tmp_path / "bare")
    (bare / "resources" / "parameters.txt").unlink()
    slave, messages = fmikit.try_instantiate(bare)
    assert slave is None and len(messages) == 1, messages
    assert "no resources/parameters.txt" in messages[0]
    # A count the binary does not take: one line naming the file and the range.
    text = (good / "resources" / "parameters.txt").read_text()
    assert "\njoints 6\n" in text
    (good / "resources" / "parameters.txt").write_text(text.replace("\njoints 6\n", "\njoints 5\n"))
    slave, messages = fmikit.try_instantiate(good)
    assert slave is None and messages == [
        "fmi2Instantiate: resources/parameters.txt: line 3: joints 5: model 'plant' takes 6 "
        f"to {MAX_JOINTS} joints"], messages


def test_a_state_of_another_joint_count_is_refused(ur5_set, dist_fmu, tmp_path):
    out, _ = ur5_set
    six = fmikit.Probe(fmikit.extract_fmu(out / "plant.fmu", tmp_path / "six"), name="six")
    seven = fmikit.Probe(fmikit.extract_fmu(dist_fmu("plant"), tmp_path / "seven"), name="seven",
                         logging_on=True)
    try:
        for p in (six, seven):
            p.start(stop_time=1.0)
            p.slave.doStep(0.0, 1e-3)
        q6 = six.reals([f"q[{k}]" for k in range(1, 7)])
        blob = six.slave.serializeFMUstate(six.slave.getFMUstate())
        assert len(blob) == len(seven.slave.serializeFMUstate(seven.slave.getFMUstate()))
        from fmpy.fmi1 import FMICallException
        with pytest.raises(FMICallException) as failed:
            seven.slave.deSerializeFMUstate(blob)
        assert failed.value.status == 3  # fmi2Error
        message = seven.log.messages()[-1]
        assert "serialized state belongs to model 'plant' (GUID " in message, message
        # (fmi2Error: the 7-joint instance may now only be reset or freed.) The state goes back
        # into a 6-joint instance.
        state = six.slave.deSerializeFMUstate(blob)
        six.slave.doStep(1e-3, 1e-3)
        six.slave.setFMUstate(state)
        np.testing.assert_array_equal(six.reals([f"q[{k}]" for k in range(1, 7)]), q6)
    finally:
        six.free()
        seven.free()


def test_the_replay_draws_the_six_joint_arm_where_the_plant_puts_it(ur5_set):
    """The replay's kinematics (freefloat.view, from the run's parameters) of a 6-joint run:
    six joints, and the end-effector where the plant FMU recorded it."""
    from freefloat.cosim.master import simulate
    from freefloat.view import RobotModel
    out, _ = ur5_set
    r = simulate(out / "freefloat.ssp", "SystemStructure", stop=2.0, progress=False,
                 record=["plant.base", "plant.q", "plant.ee.r"])
    robot = RobotModel.from_parameters(r.parameters)
    assert robot.joints == 6 and RobotModel.from_archive(out / "freefloat.ssp").joints == 6
    d = r.data
    assert "plant.q[6]" in d.dtype.names and "plant.q[7]" not in d.dtype.names
    for k in (0, 1000, 2000):
        ee = robot.forward([d[f"plant.base.r[{i}]"][k] for i in (1, 2, 3)],
                           [d[f"plant.base.quat[{i}]"][k] for i in (1, 2, 3, 4)],
                           [d[f"plant.q[{i}]"][k] for i in range(1, 7)])[-1][:3, 3]
        # the plant's placement chain in doubles: rounding only (~1e-15 m)
        np.testing.assert_allclose(ee, [d[f"plant.ee.r[{i}]"][k] for i in (1, 2, 3)], rtol=0,
                                   atol=1e-12)


def test_a_twelve_joint_arm_runs_where_pinocchio_puts_it(arm12_set, tmp_path):
    """12 joints: the plant FMU's end-effector at q0 is Pinocchio's reading of the URDF
    (1e-12 m: a product of ~14 placements, rounding a few 1e-16), and the Table 4 laws track
    its motion in our master with the ordering none > gradient > composite."""
    import pinocchio as pin
    from conftest import Shared, SharedRuns
    from robotkit import oracle, pin_configuration

    from freefloat.report.analysis import rms_position_error
    from freefloat.report.table4 import VARIANTS
    out, written, urdf, mount = arm12_set
    assert written.robot.n == 12
    probe = fmikit.Probe(fmikit.extract_fmu(out / "plant.fmu", tmp_path / "plant"), name="arm12")
    probe.start(stop_time=1.0)
    ee = probe.reals([f"ee.r[{k}]" for k in (1, 2, 3)])
    q = probe.reals([f"q[{k}]" for k in range(1, 13)])
    probe.free()
    np.testing.assert_array_equal(q, written.q0)
    model = oracle(urdf, written.robot)
    data = model.createData()
    pin.framesForwardKinematics(model, data,
                                pin_configuration(model, pin.SE3(mount.R, mount.p), written.q0))
    np.testing.assert_allclose(ee, data.oMf[model.getFrameId("tool")].translation, rtol=0,
                               atol=1e-12)
    runs = SharedRuns(out / "freefloat.ssp", Shared(tmp_path))
    rms = {law: rms_position_error(runs(VARIANTS[law]).data)
           for law in ("none", "gradient", "composite")}
    assert rms["none"] > rms["gradient"] > rms["composite"], rms
