"""`freefloat fmus`: the FMU set of a URDF robot on the shipped binaries (resources/parameters.txt).

- the Python mirror of the description's number format is the generator's, on every start value
  of dist/ (the written descriptions change only the robot's start values and the GUID);
- the Panda on the chapter's base: the plant FMU (the C++ dynamics with the URDF's numbers) puts
  the end-effector where Pinocchio's reading of the same URDF does (1e-12 m), with zero momentum;
- a robot FMU whose resource is removed, truncated, bit-flipped or claims a huge count fails to
  instantiate with one line naming resources/parameters.txt and what is wrong;
- robots/chapter.urdf gives FMUs whose Table 4 runs equal dist/'s (bit for bit, asserted to
  1e-12), the chapter's numbers being written as the binaries' own defaults.
"""

from __future__ import annotations

import re
import shutil
import zipfile

import clikit
import fmikit
import numpy as np
import pinocchio as pin
import pytest
from robotkit import ARMS, MOUNT, SHIPPED

from freefloat.errors import FreeFloatError, UrdfError
from freefloat.robot.fmu_writer import format_real
from freefloat.robot.geometry import Placement
from freefloat.robot.mount import CHAPTER_BASE, Satellite
from freefloat.robot.pipeline import write_fmus
from freefloat.robot.tree import MAX_JOINTS
from freefloat.robot.write import AMPLITUDES, FMUS


@pytest.fixture(params=sorted(ARMS))
def arm_set(request):
    """(name, out, written) of each shipped third-party arm."""
    return (request.param, *request.getfixturevalue(f"{request.param}_set"))


def test_number_format_is_the_generators(dist_fmu):
    checked = 0
    for name in FMUS:
        with zipfile.ZipFile(dist_fmu(name)) as z:
            xml = z.read("modelDescription.xml").decode()
        for text in re.findall(r'<Real\b[^>]*\sstart="([^"]+)"', xml):
            assert format_real(float(text)) == text
            checked += 1
    assert checked > 500  # the robot block alone has ~150 per robot FMU


def test_written_set(panda_set):
    out, written = panda_set
    names = {p.relative_to(out).as_posix() for p in written.files}
    assert {f"{n}.fmu" for n in FMUS} | {"freefloat.ssp"} <= names
    assert any(n.startswith("variants/") and n.endswith(".ssp") for n in names)
    for name in ("adaptation", "sensor"):
        with zipfile.ZipFile(out / f"{name}.fmu") as z:
            assert "resources/parameters.txt" not in z.namelist()
    assert len(written.notices) == 2  # the two fingers
    # The chapter's 0.3 m takes the Panda (a smaller arm) near-singular: a smaller amplitude
    # was chosen, and it is the trajectory FMU's start value.
    assert written.amplitude in AMPLITUDES and written.amplitude < 0.3
    a = [v for v in fmikit.model_description(out / "trajectory.fmu").modelVariables
         if v.name == "A"]
    assert float(a[0].start) == written.amplitude
    limits = {v.name: float(v.start) for v in fmikit.model_description(out / "plant.fmu")
              .modelVariables if v.name.startswith("limits.") and "[" in v.name}
    assert limits == written.robot.limit_parameters()
    assert limits["limits.effort[5]"] == 12.0 and limits["limits.upper[6]"] == 3.7525  # URDF
    # The documentation page tells the same: GUID and start values of the description.
    md = fmikit.model_description(out / "plant.fmu")
    with zipfile.ZipFile(out / "plant.fmu") as z:
        page = z.read("documentation/index.html").decode()
    assert f"GUID <code>{md.guid}</code>" in page
    mass = format_real(written.robot.base.mass)
    assert mass != "140"  # the satellite and the Panda's root: not dist/'s default
    assert re.search(r"<code>robot\.base\.mass</code></td>(?:<td>[^<]*</td>){4}<td>"
                     + re.escape(mass) + "</td>", page), mass


def test_arm_plant_puts_the_ee_where_pinocchio_does(arm_set, tmp_path, dist_fmu):
    name, out, written = arm_set
    n = written.robot.n
    unzipped = fmikit.extract_fmu(out / "plant.fmu", tmp_path)
    probe = fmikit.Probe(unzipped, name="plant")
    probe.start(stop_time=1.0)
    ee = probe.reals([f"ee.r[{k}]" for k in range(1, 4)] + [f"ee.quat[{k}]" for k in range(1, 5)])
    q = probe.reals([f"q[{k}]" for k in range(1, n + 1)])
    momentum = probe.reals([f"momentum[{k}]" for k in range(1, 7)])
    probe.free()
    np.testing.assert_array_equal(q, written.q0)
    path, link, _ = SHIPPED[name]
    from robotkit import oracle, pin_configuration
    model = oracle(path, written.robot)  # the URDF's, the joints off the chain locked at 0
    data = model.createData()
    # The root at its mount, t = 0.
    qp = pin_configuration(model, pin.SE3(MOUNT.R, MOUNT.p), written.q0)
    pin.framesForwardKinematics(model, data, qp)
    oMe = data.oMf[model.getFrameId(link)]
    # A product of ~12 placements of entries <= 1 m: rounding is a few 1e-16.
    np.testing.assert_allclose(ee[:3], oMe.translation, rtol=0, atol=1e-12)
    quat = pin.Quaternion(oMe.rotation)
    want = np.array([quat.w, quat.x, quat.y, quat.z]) * np.sign(quat.w * ee[3])
    np.testing.assert_allclose(ee[3:], want, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(momentum, 0.0)  # at rest
    # The controllers' default inputs are this initial state (C++ and numpy kinematics of the
    # same numbers: rounding apart), so that one run alone starts with zero error.
    for name in ("controller", "controller_gj"):
        starts = {v.name: float(v.start) for v in
                  fmikit.model_description(out / f"{name}.fmu").modelVariables
                  if v.causality == "input"}
        got = [starts[f"ee.r[{k}]"] for k in range(1, 4)] + [starts[f"ee.quat[{k}]"]
                                                             for k in range(1, 5)]
        np.testing.assert_allclose(got, ee, rtol=0, atol=1e-12)
        np.testing.assert_array_equal([starts[f"q[{k}]"] for k in range(1, n + 1)], q)
        assert f"q[{n + 1}]" not in starts
        assert [starts[f"ref.r[{k}]"] for k in range(1, 4)] == got[:3]


@pytest.mark.parametrize("damage, expected", [
    ("removed", "no resources/parameters.txt"),
    ("truncated", "resources/parameters.txt: line "),
    ("bit flipped", "does not match the file's"),
    ("huge count", "exceeds the"),
    ("huge joint count", "line 3: joints '4000000000' is not a joint count from 1 to 64"),
    ("other joint count", f"line 3: joints {MAX_JOINTS + 1}: model 'plant' takes 6 to "
                          f"{MAX_JOINTS} joints"),
    ("another table's joint count", "line 4: written for another build of 'plant'"),
    ("wrong model", "written for model 'controller', this is 'plant'"),
])
def test_damaged_resource_fails_to_instantiate(panda_set, tmp_path, damage, expected):
    out, _ = panda_set
    unzipped = fmikit.extract_fmu(out / "plant.fmu", tmp_path)
    resource = unzipped / "resources" / "parameters.txt"
    text = resource.read_bytes()
    if damage == "removed":
        resource.unlink()
    elif damage == "truncated":
        resource.write_bytes(text[:len(text) // 2])
    elif damage == "bit flipped":
        at = text.index(b"robot.link[3].mass ") + len(b"robot.link[3].mass ")
        resource.write_bytes(text[:at] + bytes([text[at] ^ 0x01]) + text[at + 1:])
    elif damage == "huge count":
        resource.write_bytes(re.sub(rb"count \d+", b"count 4000000000", text))
    elif damage == "huge joint count":
        resource.write_bytes(text.replace(b"\njoints 7\n", b"\njoints 4000000000\n"))
    elif damage == "other joint count":
        resource.write_bytes(text.replace(b"\njoints 7\n", f"\njoints {MAX_JOINTS + 1}\n".encode()))
    elif damage == "another table's joint count":  # a count the binary takes: its table is 8's
        resource.write_bytes(text.replace(b"\njoints 7\n", b"\njoints 8\n"))
    elif damage == "wrong model":
        resource.write_bytes(text.replace(b"model plant", b"model controller"))
    assert damage == "removed" or resource.read_bytes() != text
    slave, messages = fmikit.try_instantiate(unzipped)
    assert slave is None
    assert len(messages) == 1 and "\n" not in messages[0], messages
    assert messages[0].startswith("fmi2Instantiate: ") and expected in messages[0], messages


def test_unchanged_resource_instantiates_and_dist_fmu_still_does(panda_set, tmp_path, dist_fmu):
    """The control case of the test above, and dist/'s FMU (no resource) as it always was."""
    out, _ = panda_set
    for fmu, where in ((out / "plant.fmu", tmp_path / "ours"), (dist_fmu("plant"), tmp_path / "d")):
        where.mkdir()
        slave, messages = fmikit.try_instantiate(fmikit.extract_fmu(fmu, where))
        assert slave is not None, messages
        slave.freeInstance()


def test_a_joint_count_without_descriptions_is_refused_before_writing(tmp_path, dist_dir):
    """A dist/ without the build's descriptions for the robot's count: one line, nothing
    written (the build writes 6 to 12: the URDF reader's range)."""
    dist = tmp_path / "dist"
    dist.mkdir()
    for name in FMUS:
        shutil.copyfile(dist_dir / f"{name}.fmu", dist / f"{name}.fmu")
    shutil.copytree(dist_dir / "descriptions", dist / "descriptions")
    shutil.rmtree(dist / "descriptions" / "controller_gj" / "6")
    path, ee, _ = SHIPPED["ur5"]
    with pytest.raises(FreeFloatError, match=r"no description of controller_gj.fmu for 6 "
                                             r"joints \(build dist/ first: make build\)"):
        write_fmus(path, ee, tmp_path / "out", dist)
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("args, expected", [
    (["--q0", "0,0,0,0,0,0,0"], "is singular: the end-effector Jacobian's condition number"),
    (["--q0", "1,2,3"], "--q0 has 3 angles, the robot 7 joints"),
    (["--ee", "link9"], "no link 'link9' for the end-effector"),
])
def test_command_refuses(tmp_path, args, expected):
    path, ee, _ = SHIPPED["chapter"]
    argv = ["fmus", str(path), "--out", str(tmp_path / "out")]
    argv += args if "--ee" in args else ["--ee", ee, *args]
    r = clikit.run_cli(argv)
    assert r.returncode == 1 and expected in r.stderr and r.stderr.count("\n") == 1, r.stderr
    assert not (tmp_path / "out" / "plant.fmu").exists()


def test_chapter_urdf_reproduces_dists_table4(tmp_path, table4_run):
    """The Table 4 runs of `freefloat fmus robots/chapter.urdf --ee ee --base-as-is` equal
    dist/'s (its root link is the chapter's satellite already)."""
    from conftest import Shared, SharedRuns

    from freefloat.report.analysis import rms_position_error
    from freefloat.report.table4 import VARIANTS
    path, ee, _ = SHIPPED["chapter"]
    r = clikit.run_cli(["fmus", str(path), "--ee", ee, "--base-as-is",
                        "--out", str(tmp_path / "chapter")])
    assert r.returncode == 0, r.stderr
    assert r.stderr == ""  # nothing off the chain, nothing to notice
    ours = SharedRuns(tmp_path / "chapter" / "freefloat.ssp", Shared(tmp_path))
    for law in ("none", "gradient", "composite"):
        a, b = ours(VARIANTS[law]).data, table4_run(law).data
        assert a.dtype.names == b.dtype.names
        for name, count in (("plant.ee.r", 3), ("controller.e_p", 3), ("adaptation.ahat", 10)):
            cols = [c for c in a.dtype.names if c.startswith(name + "[")]
            assert len(cols) == count, a.dtype.names
            for c in cols:
                np.testing.assert_allclose(a[c], b[c], rtol=0, atol=1e-12, err_msg=c)
        assert rms_position_error(a) == pytest.approx(rms_position_error(b), rel=0, abs=1e-12)
    # ... so `table4` on it keeps the chapter's and the prototype's columns.
    from freefloat import DIST_DIR
    from freefloat.report.table4 import is_chapter_robot
    assert is_chapter_robot(ours(VARIANTS["none"]).parameters, DIST_DIR / "plant.fmu")
    shutil.rmtree(tmp_path / "chapter")


def test_arm_table4_ordering(arm_set, tmp_path):
    """Each arm on the chapter's base runs every Table 4 law in our master, and adaptation
    helps as in the chapter: none > gradient > composite (docs/robots.md). For the UR5 (6
    joints) the null-space term has nothing to act on: the pseudo-inverse is the inverse."""
    from conftest import Shared, SharedRuns

    from freefloat.report.analysis import rms_position_error
    from freefloat.report.table4 import VARIANTS
    _, out, _ = arm_set
    runs = SharedRuns(out / "freefloat.ssp", Shared(tmp_path))
    rms = {law: rms_position_error(runs(VARIANTS[law]).data)
           for law in ("none", "gradient", "composite")}
    assert rms["none"] > rms["gradient"] > rms["composite"], rms


def test_arm_plant_torque_run_is_pinocchios_forward_dynamics(arm_set):
    """An open-loop run of each arm's plant FMU (torque mode, the default target grasped)
    under a torque profile against scipy's DOP853 integration of Pinocchio's ABA on the URDF
    (fingers locked, the satellite lumped into the root body): the same joint motion.

    Pinocchio's free-flyer frame is the root link's, at the mount in the satellite frame; the
    joint angles and rates do not depend on that choice of base frame, so they are compared.
    """
    import pinmodel
    from plant_harness import STATE_OUTPUTS, Oracle, ivp_zoh, open_plant
    from robotkit import oracle
    from test_plant_torque import torque_profile

    from freefloat.robot import read_robot
    from freefloat.robot.geometry import Inertia

    name, out, written = arm_set
    n = written.robot.n
    path, link, _ = SHIPPED[name]
    model = oracle(path, read_robot(path, link))
    rMs = Placement(MOUNT.R.T, -(MOUNT.R.T @ MOUNT.p))  # the satellite in the root's frame
    sat = Inertia(CHAPTER_BASE.mass, CHAPTER_BASE.com, np.diag(CHAPTER_BASE.inertia[:3]))
    sat = sat.moved(rMs)
    model.inertias[1] = model.inertias[1] + pin.Inertia(sat.mass, sat.com, sat.tensor)
    fid = model.getFrameId(link)
    target = pin.Inertia(pinmodel.TARGET_MASS, np.array(pinmodel.TARGET_COM),
                         pinmodel.TARGET_INERTIA)
    model.appendBodyToJoint(model.frames[fid].parentJoint, target, model.frames[fid].placement)
    model.gravity = pin.Motion.Zero()
    qd0 = 0.2 * np.sin(1.0 + np.arange(n))
    seg, n_seg, h = 10, 50, 1e-3
    taus = np.array([np.concatenate([np.zeros(6), 3.0 * torque_profile(j * seg * h, n)])
                     for j in range(n_seg)])
    inst = open_plant(out / "plant.fmu", {"actuation": 2, "qd0": qd0}, name=name)
    try:
        u_tau, y = inst.port(["tau"]), inst.port(STATE_OUTPUTS)
        momentum = inst.port(["momentum"])
        rows, h0 = [y.get().copy()], momentum.get().copy()
        for j, tau in enumerate(taus):
            u_tau.set(tau[6:])
            for i in range(seg):
                inst.fmu.doStep((j * seg + i) * h, h)
            rows.append(y.get().copy())
        h1 = momentum.get().copy()
    finally:
        inst.close()
    # No external wrench: the total momentum stays what qd0 gave it (the plant integrates it
    # as a state whose derivative is the external wrench: exactly constant).
    assert np.abs(h0).max() > 1e-3
    np.testing.assert_allclose(h1, h0, rtol=0, atol=1e-12 * np.abs(h0).max())
    rows = np.array(rows)  # base.r 3, base.quat 4, base.twist 6, q n, qd n
    assert rows.shape[1] == 13 + 2 * n
    y0 = np.concatenate([MOUNT.p, [1.0, 0, 0, 0], written.q0, np.zeros(6), qd0])
    ref = ivp_zoh(Oracle(model).rhs_torque, y0, taus, seg * h)  # pose 7, q n, twist 6, qd n
    err_q = np.abs(rows[:, 13:13 + n] - ref[:, 7:7 + n]).max()
    err_qd = np.abs(rows[:, 13 + n:] - ref[:, 13 + n:]).max()
    print(f"max error: joints {err_q:.2e} rad, rates {err_qd:.2e} rad/s")
    # CVODE (rtol 1e-13 per restarted step) and DOP853 (1e-12) agree far below this bound,
    # the one the chapter robot's torque test uses (test_plant_torque.py).
    assert err_q < 1e-6 and err_qd < 1e-6
    assert np.abs(ref[-1, 13 + n:] - ref[0, 13 + n:]).max() > 0.05  # the torques do act


@pytest.mark.parametrize("name", ["plant", "controller"])
def test_fuzzer_on_a_robot_fmu(arm_set, build_dir, tmp_path, name):
    """fmi_fuzz on an FMU with resources/parameters.txt: its legal life cycle succeeds, and its
    random sequences include instantiations with the file truncated, bit-flipped, removed or
    claiming a huge count, each of which must be refused with one line."""
    import subprocess
    _, out, _ = arm_set
    fuzz = build_dir / "tests" / "fuzz" / "fmi_fuzz"
    assert fuzz.is_file(), f"{fuzz} missing: build first (make build)"
    unzipped = fmikit.extract_fmu(out / f"{name}.fmu", tmp_path)
    r = subprocess.run([str(fuzz), str(unzipped), "--sequences", "150"], capture_output=True,
                       text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    assert "legal life cycles, every call fmi2OK" in r.stdout and "0 wrong statuses" in r.stdout


@pytest.mark.parametrize("variant", ["SystemStructure", "NoAdaptation", "Composite",
                                     "GeneralizedJacobian", "CompositeFiltered"])
def test_arm_variants_run_in_libcosim(arm_set, variant):
    """OSP libcosim loads each arm's FMUs (their resources/parameters.txt found through the
    resource location it passes) and runs every variant; its RMS is a little above our
    master's over 4 s (its Jacobi stepping holds the command one step longer, as for dist/:
    tests/py/test_libcosim_interop.py)."""
    from interop import run_libcosim

    from freefloat.cosim.master import simulate
    from freefloat.report.analysis import rms_position_error
    _, out, _ = arm_set
    stop, step = 4.0, 1e-3
    ours = simulate(out / "freefloat.ssp", variant, stop=stop, step=step,
                    record=["controller.e_p"], progress=False).data
    theirs = run_libcosim(out / "freefloat.ssp", variant, stop, step,
                          [f"controller.e_p[{k}]" for k in (1, 2, 3)]).data
    a, b = rms_position_error(ours), rms_position_error(theirs)
    # Measured (b - a) / a: +0.17 to +0.21 % without adaptation, with the gradient law and the
    # generalized Jacobian, +0.55 to +0.93 % with the composite laws (Panda and UR5): the lag
    # of one step always adds error. The bounds are about 3x the largest of each group.
    bound = 0.025 if variant.startswith("Composite") else 0.006
    assert a > 0 and 0 < (b - a) / a < bound, f"{variant}: ours {a:.6g} m, libcosim {b:.6g} m"


@pytest.mark.parametrize("name", FMUS)
def test_panda_fmus_alone_log_nothing(panda_set, name):
    """As dist/'s (tests/py/test_standalone.py): each FMU of the Panda's set run alone by
    fmpy's simulate_fmu with its default inputs logs no warning or error, outputs finite. (The
    controllers' default inputs are still the chapter's rest pose: a tracking error, no
    warning; the binaries compute them from the compiled robot.)"""
    from fmpy import simulate_fmu
    out, _ = panda_set
    messages = []

    def logger(env, instance, status, category, message):
        if status != 0:
            messages.append((status, message.decode(errors="replace")))
    result = simulate_fmu(str(out / f"{name}.fmu"), stop_time=0.2, output_interval=1e-3,
                          logger=logger, debug_logging=True)
    assert messages == [], messages[:3]
    assert all(np.isfinite(result[n]).all() for n in result.dtype.names)


def test_arm_plant_win64_under_wine_reads_its_resource(arm_set, build_dir, tmp_path):
    """The win64 binary finds resources/parameters.txt from a Windows resource URI
    (file:///Z:/...), builds the table of its joint count, and runs each arm as the linux64
    binary does (tests/fmu_runner, the
    acceleration-mode profile; the tolerance of test_win64_wine.py's plant in that mode)."""
    from fmurun import WINE, profiles, run, wine_env
    from test_win64_wine import DEFAULT_TOLERANCE

    _, out, _ = arm_set
    unzipped = fmikit.extract_fmu(out / "plant.fmu", tmp_path / "fmu")
    native = build_dir / "tests" / "fmu_runner" / "fmu_runner"
    exe = build_dir / "win64" / "tests" / "fmu_runner" / "fmu_runner.exe"
    assert native.is_file() and exe.is_file(), "build first (make build)"
    p = profiles(out / "plant.fmu", out / "freefloat.ssp")[0]
    assert p.name == "plant-acceleration", p.name
    resources = (unzipped / "resources").resolve()
    lin_profile = p.write(tmp_path / "linux.txt")
    win_profile = p.write(tmp_path / "win.txt")
    with open(lin_profile, "a") as f:
        f.write(f"resources file://{resources}\n")
    with open(win_profile, "a") as f:
        f.write(f"resources file:///Z:{resources}\n")
    so = unzipped / "binaries" / "linux64" / "plant.so"
    dll = unzipped / "binaries" / "win64" / "plant.dll"
    lin = run([str(native)], so, lin_profile, tmp_path / "out.linux64")
    win = run([WINE, str(exe)], dll, win_profile, tmp_path / "out.win64", wine_env(build_dir),
              wine=True)
    for r in (lin, win):
        assert r.stdout.strip().endswith("warnings 0"), r.stderr
    scale = np.maximum(np.abs(lin.outputs).max(axis=0), 1e-300)
    assert (np.abs(lin.outputs - win.outputs) / scale).max() <= DEFAULT_TOLERANCE


def test_motion_leaving_the_workspace_everywhere_is_refused(tmp_path, dist_dir):
    """The Panda with the chapter's q0 clipped to its joint stops (elbow nearly straight):
    the Jacobian check passes (cond ~37), but H_em is near-singular along every amplitude's
    run; the command refuses, naming each amplitude's cond(H_em), and writes nothing."""
    path, ee, _ = SHIPPED["panda"]
    q0 = [9, -80.8008, -63, -21.1994, 69, 46, 72]
    out = tmp_path / "out"
    with pytest.raises(UrdfError) as err:
        write_fmus(path, ee, out, dist_dir, satellite=Satellite(CHAPTER_BASE, MOUNT), q0_deg=q0)
    message = str(err.value)
    assert message.startswith("panda.urdf: the Table 4 motion leaves the workspace at q0 for "
                              "every amplitude") and "give another --q0" in message, message
    assert all(f"{a:g} m: " in message for a in AMPLITUDES)
    assert not any(p.is_file() for p in out.rglob("*"))


def test_freefloat_run_on_the_written_set(arm_set, tmp_path):
    """`freefloat run DIR/freefloat.ssp` (with a scenario file and a --set of a robot
    parameter, as on dist/) works on a written set unchanged."""
    import csv

    from robotkit import ROOT
    _, out, _ = arm_set
    r = clikit.run_cli(["run", str(out / "freefloat.ssp"), "--stop", "10", "--no-progress",
                        "--scenario", str(ROOT / "scenarios" / "ft_bias_step.json"),
                        "--set", "plant.target.mass=60", "--format", "csv",
                        "--out", str(tmp_path / "run")])
    assert r.returncode == 0, r.stderr
    with open(tmp_path / "run" / "result.csv") as f:
        rows = list(csv.reader(f))
    assert rows[0][0] == "time" and len(rows) == 10002  # header, t = 0 .. 10 s at 1 ms
