"""A second end-effector through the FMU set (DESIGN §18; docs/robots.md, "Robots with more
than one arm"): `freefloat fmus baxter.urdf --ee left_gripper --ee2 right_gripper --freeze head`
and `freefloat table4 --ssp DIR` as a user runs them, then the SSP's variants with the second
hand's ports recorded.

- The intake puts the second end-effector frame where Pinocchio's free-flyer model of the same
  URDF puts the right_gripper frame (1e-12 m: as tests/py/test_tree_table4.py's first hand),
  and every variant of the SSP wires trajectory2 (trajectory.fmu again) to the controller's
  ref2.* and the plant's ee2.* to its ee2.*.
- Table 4 with the target in the left hand keeps the ordering none > gradient > composite;
  the right hand holds its pose at q0 (trajectory2's default) within HELD_BOUND, and follows
  trajectory2's own Table 4 motion (`trajectory2.A`) within the same bound, while the left
  hand's error stays what it is with the right hand held.
- An --ee2 misspelt, on the ee's chain, on the base refused in one line.
"""

from __future__ import annotations

import json
import shlex
import zipfile

import clikit
import fmikit
import numpy as np
import pinocchio as pin
import pytest
import robotkit
from fmpy.ssp.ssd import read_ssd

from freefloat import DIST_DIR
from freefloat.cosim.master import simulate
from freefloat.errors import UrdfError
from freefloat.robot.mount import DEFAULT_SATELLITE
from freefloat.robot.pipeline import plan

BAXTER = "baxter_description/urdf/baxter.urdf"
EE, EE2, FREEZE = "left_gripper", "right_gripper", ("head",)
LAWS = {"none": "NoAdaptation", "gradient": "SystemStructure", "composite": "Composite"}
#: The second hand's largest position error (m) and attitude error (rad) over a law's 0 to 20 s
#: run: measured, not derived. Its task (Kp2 10 /s, Kv2 20 /s) tracks its own reference closely;
#: what moves it off is the first hand's Table 4 motion, which reaches the right arm through the
#: base: the second task is computed in the controller's model with the estimated target (ahat),
#: not the true one, so the first task's reaction is predicted only as well as ahat is. Measured
#: 1.01 mm and 1.2 mrad without adaptation, 0.67 mm and 2.4 mrad with the gradient law,
#: 0.24 mm and 1.1 mrad with the composite law (the same with trajectory2 moving 0.1 m); the
#: bounds are the largest with a margin of about 100 %.
HELD_BOUND = (2e-3, 5e-3)
#: At 20 s both references are at rest and the errors decay as e^-10t or faster: 3e-8 m seen
#: without adaptation; 1e-6 m bounds it.
FINAL_BOUND = 1e-6
#: trajectory2's amplitude in the moving run (m): a third of the first hand's 0.3 m, along u.
MOVE = 0.1
RECORD = [f"{c}.{p}[{k}]" for c, p, n in (("plant", "ee2.r", 3), ("plant", "ee2.quat", 4),
                                          ("trajectory2", "ref.r", 3),
                                          ("trajectory2", "ref.quat", 4),
                                          ("plant", "ee.r", 3), ("trajectory", "ref.r", 3))
          for k in range(1, n + 1)]


def _written(folder):
    out = folder / "tree_baxter_ee2"
    argv = ["fmus", robotkit.share() / BAXTER, "--ee", EE, "--ee2", EE2, "--out", out]
    argv += [a for link in FREEZE for a in ("--freeze", link)]
    r = clikit.run_cli(argv)
    assert r.returncode == 0, r.stderr
    t4 = clikit.run_cli(["table4", "--ssp", out, "--out", out / "table4", "--no-progress"])
    assert t4.returncode == 0, t4.stderr
    return out, r.stdout, t4.stdout


@pytest.fixture(scope="module")
def baxter(shared):
    return shared.get("tree-baxter-ee2", (str(DIST_DIR),), lambda: _written(shared.folder))


def _errors(ssp, variant: str, overrides=()) -> dict[str, np.ndarray]:
    """The run's second-hand position and attitude errors and its first-hand position error,
    per communication point, and how far trajectory2's reference moved."""
    d = simulate(ssp, variant, record=RECORD, overrides=list(overrides), progress=False).data

    def col(name: str, n: int) -> np.ndarray:
        return np.column_stack([d[f"{name}[{k}]"] for k in range(1, n + 1)])
    q, qd = col("plant.ee2.quat", 4), col("trajectory2.ref.quat", 4)
    ref2 = col("trajectory2.ref.r", 3)
    return {"r2": np.linalg.norm(col("plant.ee2.r", 3) - ref2, axis=1),
            "angle2": 2 * np.arccos(np.abs(np.sum(q * qd, axis=1)).clip(max=1.0)),
            "r1": np.linalg.norm(col("plant.ee.r", 3) - col("trajectory.ref.r", 3), axis=1),
            "moved2": np.linalg.norm(ref2 - ref2[0], axis=1).max()}


@pytest.fixture(scope="module")
def held(baxter, shared):
    out, _, _ = baxter
    return shared.get("tree-baxter-ee2-held", (str(out),), lambda: {
        law: _errors(out / "freefloat.ssp", v) for law, v in LAWS.items()})


def test_the_second_frame_is_pinocchios_and_every_variant_wires_trajectory2(baxter, tmp_path):
    out, fmus_out, _ = baxter
    p = plan(robotkit.share() / BAXTER, EE, DIST_DIR, freeze=FREEZE, ee2=EE2)
    assert p.robot.n == 14 and p.robot.joints[p.robot.ee2_joint - 1].name == "right_w2"
    assert "a second end-effector 'right_gripper' on joint 'right_w2'" in fmus_out, fmus_out
    model = robotkit.oracle_on(robotkit.share() / BAXTER, p.robot, DEFAULT_SATELLITE)
    data = model.createData()
    pin.framesForwardKinematics(model, data, robotkit.pin_configuration(
        model, pin.SE3.Identity(), p.arranged.q0))
    want = data.oMf[model.getFrameId(EE2, pin.FrameType.BODY)]
    probe = fmikit.Probe(fmikit.extract_fmu(out / "plant.fmu", tmp_path / "plant"), name="ee2")
    try:
        probe.start(stop_time=1.0)
        r2 = np.array(probe.reals([f"ee2.r[{k}]" for k in (1, 2, 3)]))
        quat2 = np.array(probe.reals([f"ee2.quat[{k}]" for k in (1, 2, 3, 4)]))
    finally:
        probe.free()
    np.testing.assert_allclose(r2, want.translation, rtol=0, atol=1e-12)
    w = pin.Quaternion(want.rotation)
    w = np.array([w.w, w.x, w.y, w.z]) * np.sign(w.w * quat2[0])
    np.testing.assert_allclose(quat2, w, rtol=0, atol=1e-12)
    ports = {"ref2.r": 3, "ref2.quat": 4, "ref2.twist": 6, "ref2.acc": 6, "ee2.r": 3,
             "ee2.quat": 4, "ee2.twist": 6}
    variants = sorted(p.name for p in (out / "variants").glob("*.ssp"))
    assert len(variants) == 7, variants
    for name in variants:
        ssd = read_ssd(str(out / "variants" / name))  # fmpy reads one .ssd an archive
        comps = {c.name: c for c in ssd.system.elements}
        assert comps["trajectory2"].source == "resources/trajectory.fmu", name
        into = {c.endConnector: c.startElement for c in ssd.system.connections
                if c.endElement == "controller"}
        for port, n in ports.items():
            source = "trajectory2" if port.startswith("ref2") else "plant"
            assert [into.get(f"{port}[{k}]") for k in range(1, n + 1)] == [source] * n, \
                (name, port)


def test_table4_keeps_the_ordering_and_the_second_hand_its_pose(baxter, held):
    out, _, t4_out = baxter
    rms = json.loads((out / "table4" / "table4.json").read_text())
    assert list(rms) == list(LAWS), rms
    assert rms["none"] > rms["gradient"] > rms["composite"] > 0, rms
    assert t4_out.rstrip().endswith("Ordering: none > gradient > composite (the chapter's).")
    for law, e in held.items():
        print(f"{law}: eq. 28 RMS {rms[law]:.4g} m; second hand error max {e['r2'].max():.3g} m, "
              f"{e['angle2'].max():.3g} rad, at 20 s {e['r2'][-1]:.2g} m")
        assert e["moved2"] == 0.0  # trajectory2 holds by default (A = 0)
        assert e["r2"].max() <= HELD_BOUND[0] and e["angle2"].max() <= HELD_BOUND[1], law
        assert e["r2"][-1] <= FINAL_BOUND, law
        # the first hand's error as table4 measured it (eq. 28 over the same points)
        assert np.sqrt(np.mean(e["r1"] ** 2)) == pytest.approx(rms[law], rel=1e-9), law
    # the estimate enters the second task's model: the composite law's hand is held best
    assert held["composite"]["r2"].max() < held["none"]["r2"].max()


@pytest.mark.parametrize("law", list(LAWS))
def test_the_second_hand_follows_its_own_motion(baxter, held, law):
    """trajectory2.A = 0.1 (--set of the archive's trajectory2): the right hand's reference
    moves 0.1 m along u and back over the 20 s, as Table 4 moves the left one."""
    out, _, _ = baxter
    e = _errors(out / "freefloat.ssp", LAWS[law], [f"trajectory2.A={MOVE}"])
    rms1, rms1_held = (np.sqrt(np.mean(x["r1"] ** 2)) for x in (e, held[law]))
    print(f"{law}: trajectory2 moved {e['moved2']:.4g} m; second hand error max "
          f"{e['r2'].max():.3g} m, {e['angle2'].max():.3g} rad; first hand RMS {rms1:.6g} m "
          f"({rms1_held:.6g} m held)")
    assert e["moved2"] == pytest.approx(MOVE, rel=1e-3)
    assert e["r2"].max() <= HELD_BOUND[0] and e["angle2"].max() <= HELD_BOUND[1]
    assert e["r2"][-1] <= FINAL_BOUND
    # The second task acts in the null space of the first's rows in the controller's model; the
    # model's target is ahat, not the true one, so a little reaches the first hand: 0.14 % of
    # its RMS seen (composite), 1 % bounds it.
    assert rms1 == pytest.approx(rms1_held, rel=1e-2)


@pytest.mark.parametrize(("ee2", "freeze", "expected"), [
    ("rigth_gripper", FREEZE, "no link 'rigth_gripper' for --ee2 (a link on a branch off the "
     "chain to 'left_gripper') (did you mean 'right_gripper'"),
    ("left_lower_forearm", FREEZE, "--ee2 left_lower_forearm: the link rides on joint 'left_w1' "
     "of the chain to 'left_gripper'"),
    ("left_gripper", FREEZE, "--ee2 left_gripper: the link rides on joint 'left_w2' of the "
     "chain to 'left_gripper'"),
    ("base", FREEZE, "--ee2 base: the link is the root link"),
    ("torso", FREEZE, "--ee2 torso: the link rides on the base"),
    ("right_gripper", (*FREEZE, "right_arm_mount"), "--ee2 right_gripper: the link rides on the "
     "base (no moving joint above it, or its branch frozen)"),
])
def test_a_bad_second_end_effector_is_refused(ee2, freeze, expected):
    with pytest.raises(UrdfError) as err:
        plan(robotkit.share() / BAXTER, EE, DIST_DIR, freeze=freeze, ee2=ee2)
    assert expected in str(err.value) and "\n" not in str(err.value), str(err.value)


def test_the_command_refuses_it_in_one_line(tmp_path):
    r = clikit.run_cli(["fmus", robotkit.share() / BAXTER, "--ee", EE, "--ee2", "left_wrist",
                        "--freeze", "head", "--out", tmp_path / "out"])
    assert r.returncode == 1 and r.stderr.count("\n") == 1, r.stderr
    assert "--ee2 left_wrist: the link rides on joint" in r.stderr, r.stderr
    assert not (tmp_path / "out" / "plant.fmu").exists()


@pytest.mark.parametrize("variant", ["Capture", "CaptureNoAdaptation"])
def test_a_capture_runs_with_the_second_task_off(baxter, variant):
    """The capture variants have trajectory2 too; with the second task on they stop after the
    grasp (docs/robots.md, "A second end-effector"), with it off
    (controller.robot.ee2.joint = 0, as docs/robots.md says to run one) they capture and end."""
    out, _, _ = baxter
    d = simulate(out / "freefloat.ssp", variant, record=["plant.captured"],
                 overrides=["controller.robot.ee2.joint=0"], progress=False).data
    assert d["time"][-1] == pytest.approx(20.0) and d["plant.captured"][-1] == 1.0


def test_the_printed_command_writes_the_same_set(baxter, tmp_path):
    """The line of choices `fmus` prints (with --ee2 and the 14 angles of --q0), run again,
    writes the same archive: every .ssd and .ssv of freefloat.ssp, trajectory2's among them."""
    out, fmus_out, _ = baxter
    replay = "every choice, to run again: "
    line = next(x for x in fmus_out.splitlines() if replay in x).split(replay, 1)[1]
    argv = shlex.split(line)
    assert argv[:2] == ["freefloat", "fmus"] and argv[argv.index("--ee2") + 1] == EE2
    assert len(argv[-3].removeprefix("--q0=").split(",")) == 14, argv[-3]
    argv[argv.index("--out") + 1] = str(tmp_path / "again")
    r = clikit.run_cli(argv[1:])
    assert r.returncode == 0, r.stderr
    with zipfile.ZipFile(out / "freefloat.ssp") as a, \
            zipfile.ZipFile(tmp_path / "again" / "freefloat.ssp") as b:
        documents = [m for m in a.namelist() if m.endswith((".ssd", ".ssv"))]
        assert "resources/trajectory2.ssv" in documents and b.namelist() == a.namelist()
        for member in documents:
            assert a.read(member) == b.read(member), member


def test_trajectory2_starts_where_a_set_q0_puts_the_second_hand(baxter, tmp_path):
    """--set plant.q0[9] (right_s1) moves the second hand at t = 0: trajectory2 starts there (as
    the trajectory follows the first hand, freefloat/cli/start.py), with a notice, and the
    second hand starts on its reference (its p0, quat0 the plant's own, to round-off)."""
    out, _, _ = baxter
    r = clikit.run_cli(["run", out / "freefloat.ssp", "--variant", "NoAdaptation", "--set",
                        "plant.q0[9]=-0.5", "--stop", "1", "--out", tmp_path / "run",
                        "--record", "plant.ee2.r", "--record", "trajectory2.ref.r",
                        "--format", "csv", "--no-progress"])
    assert r.returncode == 0, r.stderr
    assert "moves the second end effector (ee2) at t = 0 by " in r.stderr, r.stderr
    assert "moves the end effector" not in r.stderr  # the right arm does not move the left hand
    path = tmp_path / "run" / "result.csv"
    names = path.read_text().split("\n", 1)[0].split(",")
    data = np.loadtxt(path, skiprows=1, delimiter=",")
    e = np.linalg.norm(data[:, [names.index(f"plant.ee2.r[{k}]") for k in (1, 2, 3)]]
                       - data[:, [names.index(f"trajectory2.ref.r[{k}]") for k in (1, 2, 3)]],
                       axis=1)
    assert e[0] <= 1e-12 and e.max() <= HELD_BOUND[0], (e[0], e.max())
