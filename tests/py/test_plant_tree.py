"""The plant on a kinematic tree (DESIGN §18; the tree of treekit.py: the chapter's arm with a
two-joint branch on the base, the end-effector and its target on joint 7 of 9), written by
fmu_writer: an open-loop torque run against Pinocchio's forward dynamics of the same tree (in
co-simulation, and as Model Exchange under fmpy's CVode), the end-effector outputs, F/T wrench
and momentum against Pinocchio's, the FMU state, a capture, and bad trees refused at
instantiation naming the variable."""

from __future__ import annotations

import numpy as np
import pinmodel as pm
import pinocchio as pin
import pytest
import treekit as tk
from fmikit import Instance, try_instantiate
from plant_harness import STATE_OUTPUTS, Oracle, ivp_zoh
from scipy.integrate import solve_ivp

from freefloat.robot.fmu_writer import start_values

H = 1e-3
N = tk.N
QD0 = 0.2 * np.sin(1.0 + np.arange(N))
TWIST0 = np.array([0.02, -0.01, 0.015, 0.01, -0.02, 0.01])


@pytest.fixture(scope="module")
def tree_plant(dist_dir, tmp_path_factory):
    values = tk.robot_values() | tk.array("q0", tk.Q0)
    return tk.write(dist_dir, "plant", tmp_path_factory.mktemp("tree_plant"), values)


def open_tree(fmu, params, name):
    inst = Instance(fmu, name, params)
    inst.fmu.exitInitializationMode()
    return inst


def oracle_rows(rows: np.ndarray) -> np.ndarray:
    """(base.r 3, base.quat 4, base.twist 6, q n, qd n) rows in the oracle's order
    (p, quat, q, v_b, qd)."""
    return np.concatenate([rows[:, 0:7], rows[:, 13:13 + N], rows[:, 7:13], rows[:, 13 + N:]],
                          axis=1)


def torque_profile(t: float) -> np.ndarray:
    i = np.arange(N)
    return 0.3 * np.sin(0.8 * (1.0 + 0.2 * i) * t + i)


def y0() -> np.ndarray:
    return np.concatenate([np.zeros(3), [1.0, 0, 0, 0], tk.Q0, TWIST0, QD0])


def test_the_written_tree_is_the_fmus_start_values(tree_plant):
    parents = [start_values(tree_plant, f"robot.joint[{k}].parent")[0] for k in range(1, N + 1)]
    assert parents == tk.PARENT
    assert start_values(tree_plant, "robot.ee.joint")[0] == tk.EE_JOINT
    np.testing.assert_array_equal(start_values(tree_plant, "q0"), tk.Q0)


def test_torque_run_of_the_tree_is_pinocchios_forward_dynamics(tree_plant):
    """1 s under a torque on every joint, held over 10 ms segments (10 plant steps each) so
    that scipy's DOP853 integrates the very same piecewise-constant input segment by segment;
    the momentum is constant (no base wrench)."""
    seg, n_seg = 10, 100
    taus = np.array([np.concatenate([np.zeros(6), torque_profile(j * seg * H)])
                     for j in range(n_seg)])
    inst = open_tree(tree_plant, {"actuation": 2, "qd0": QD0, "base.twist0": TWIST0}, "tree")
    try:
        u_tau = inst.port(["tau"])
        y = inst.port(STATE_OUTPUTS)
        h = inst.port(["momentum"])
        h0 = h.get().copy()
        rows = [y.get().copy()]
        for j, tau in enumerate(taus):
            u_tau.set(tau[6:])
            for i in range(seg):
                inst.fmu.doStep((j * seg + i) * H, H)
            rows.append(y.get().copy())
        h1 = h.get().copy()
    finally:
        inst.close()
    fmu = oracle_rows(np.array(rows))
    oracle = Oracle(tk.pin_model())
    ref = ivp_zoh(oracle.rhs_torque, y0(), taus, seg * H)
    err = np.abs(fmu - ref).max(axis=0)
    print(f"max error: joints {err[7:7 + N].max():.2e} rad, rates {err[13 + N:].max():.2e} "
          f"rad/s, base {err[0:3].max():.2e} m")
    # Tolerance: the plant's CVODE runs at rtol 1e-13 (restarted every 1 ms step), DOP853 at
    # rtol 1e-12 / atol 1e-13 per 10 ms segment, on states of O(1) (rad, rad/s, m): their global
    # errors over 1 s are ~1e3 local tolerances times the growth of the linearized motion, and
    # an adaptive solver's global error exceeds its tolerance by a further 10-100: ~1e-8 (5e-10
    # seen here, 7e-9 for a serial arm of 9 joints). 1e-6, the bound of the serial arm's test
    # (test_plant_torque.py), still fails for any wrong term of the tree's dynamics: a misplaced
    # branch or target moves the joints by ~1e-2 rad over this run.
    assert err.max() < 1e-6
    assert np.abs(ref[-1, 13 + N:] - ref[0, 13 + N:]).max() > 0.05  # the torques do act
    assert np.abs(ref[-1, 7 + 7:7 + N] - tk.Q0[7:]).max() > 0.05  # the branch moves too
    # The momentum is a state whose derivative is the base wrench (zero): constant to round-off.
    assert np.abs(h0).max() > 1e-2
    np.testing.assert_allclose(h1, h0, rtol=0, atol=1e-12 * np.abs(h0).max())
    # Pinocchio's momentum of the FMU's last state is that of its first (independent of the
    # plant's own output): to the integration error above, relative.
    assert np.abs(oracle.momentum(fmu[-1]) - oracle.momentum(fmu[0])).max() < (
        1e-6 * np.abs(h0).max())


def test_ee_outputs_ft_wrench_and_momentum_are_pinocchios(tree_plant):
    """After 200 ms of torque, the end-effector (on joint 7 of 9) pose, body twist and
    acceleration, the wrist wrench of the target and the momentum, each against Pinocchio at
    the FMU's own state (so only round-off separates them)."""
    inst = open_tree(tree_plant, {"actuation": 2, "qd0": QD0, "base.twist0": TWIST0}, "ee")
    try:
        tau = torque_profile(0.3)
        inst.port(["tau"]).set(tau)
        for k in range(200):
            inst.fmu.doStep(k * H, H)
        state = oracle_rows(inst.port(STATE_OUTPUTS).get()[None, :])[0]
        out = {name: inst.port([name]).get().copy()
               for name in ("ee.r", "ee.quat", "ee.twist", "ee.acc", "ft.wrench", "momentum")}
    finally:
        inst.close()
    oracle = Oracle(tk.pin_model())
    model, data = oracle.model, oracle.data
    qp, v = oracle.pin_q(state), state[7 + N:]
    a = pin.aba(model, data, qp, v, np.concatenate([np.zeros(6), tau])).copy()
    nu, acc = oracle.ee_motion(state, a)
    pin.updateFramePlacements(model, data)
    oMee = data.oMf[oracle.fid]
    np.testing.assert_allclose(out["ee.r"], oMee.translation, rtol=0, atol=1e-12)
    quat = pin.Quaternion(oMee.rotation)
    wxyz = np.array([quat.w, quat.x, quat.y, quat.z])
    assert min(np.abs(out["ee.quat"] - wxyz).max(), np.abs(out["ee.quat"] + wxyz).max()) < 1e-12
    # Twists O(0.1), accelerations O(1): round-off of a few hundred operations, 1e-12 / 1e-10.
    np.testing.assert_allclose(out["ee.twist"], nu, rtol=0, atol=1e-12)
    np.testing.assert_allclose(out["ee.acc"], acc, rtol=0, atol=1e-10)
    # The true wrist wrench W(nu, a) pi: the target's inertia at the ee times its acceleration
    # plus its gyroscopic term, in ee axes (force, torque); O(10) N, so 1e-9.
    it = tk.target_inertia()
    f = it * pin.Motion(acc) + pin.Motion(nu).cross(it * pin.Motion(nu))
    np.testing.assert_allclose(out["ft.wrench"], f.vector, rtol=0, atol=1e-9)
    assert np.abs(f.vector).max() > 1e-2
    np.testing.assert_allclose(out["momentum"], oracle.momentum(state), rtol=0, atol=1e-11)


def test_model_exchange_of_the_tree_is_pinocchios_forward_dynamics(dist_dir, tmp_path):
    """The FMI 3.0 plant of the tree (Model Exchange and co-simulation in one FMU) integrated by
    fmpy's CVode for 1 s under a constant torque on every joint, against DOP853 on Pinocchio.

    Tolerance: CVode's error test holds each internal step's local error to rtol |x| + atol
    (fmpy: atol = rtol * nominal, 1 here); over the ~1e3 internal steps of 1 s these add, and
    the error estimate is an estimate (x 10): |error| <= 1e4 rtol (max|x| + 1), ~7e-6 at rtol
    1e-10 (1.6e-7 seen); DOP853 at 1e-12 adds nothing at that scale."""
    from fmpy import simulate_fmu
    fmu = tk.write_fmi3(dist_dir, "plant", tmp_path, tk.robot_values() | tk.array("q0", tk.Q0)
                        | tk.array("qd0", QD0))
    tau = 0.3 * np.sin(np.arange(N))
    rows = np.zeros(2, dtype=[("time", float), ("tau", float, (N,))])
    rows["time"], rows["tau"] = [0.0, 1.0], tau
    rtol = 1e-10
    me = simulate_fmu(str(fmu), stop_time=1.0, output_interval=0.01, input=rows, solver="CVode",
                      relative_tolerance=rtol, fmi_type="ModelExchange", record_events=False,
                      start_values={"actuation": 2}, output=["q", "qd"])
    oracle = Oracle(tk.pin_model())
    y_0 = np.concatenate([np.zeros(3), [1.0, 0, 0, 0], tk.Q0, np.zeros(6), QD0])
    sol = solve_ivp(lambda _t, y: oracle.rhs_torque(y, np.r_[np.zeros(6), tau]), (0.0, 1.0), y_0,
                    method="DOP853", rtol=1e-12, atol=1e-13, t_eval=me["time"])
    assert sol.success
    ref = {"q": sol.y[7:7 + N].T, "qd": sol.y[13 + N:].T}
    for name in ("q", "qd"):
        bound = 1e4 * rtol * (np.abs(ref[name]).max() + 1.0)
        err = np.abs(me[name] - ref[name]).max()
        print(f"{name}: {err:.2e} (bound {bound:.1e})")
        assert err < bound, name
    assert np.ptp(ref["q"][:, 7:], axis=0).max() > 0.1  # the branch moves


def test_fmu_state_of_the_tree_is_bit_identical(tree_plant):
    """get/set and serialize/deserialize of the tree plant's FMU state: the run from a restored
    state repeats the original bit for bit."""
    inst = open_tree(tree_plant, {"actuation": 2, "qd0": QD0}, "state")
    try:
        u, y = inst.port(["tau"]), inst.port(STATE_OUTPUTS + ["ee.r", "momentum"])

        def run(k0, k1):
            for k in range(k0, k1):
                u.set(torque_profile(k * H))
                inst.fmu.doStep(k * H, H)
            return y.get().copy()
        run(0, 20)
        state = inst.fmu.getFMUstate()
        blob = inst.fmu.serializeFMUstate(state)
        first = run(20, 60)
        inst.fmu.setFMUstate(state)
        again = run(20, 60)
        inst.fmu.setFMUstate(inst.fmu.deSerializeFMUstate(blob))
        restored = run(20, 60)
        inst.fmu.freeFMUstate(state)
    finally:
        inst.close()
    np.testing.assert_array_equal(again, first)
    np.testing.assert_array_equal(restored, first)


def test_capture_on_the_tree_lumps_the_target_into_the_ee_joint(tree_plant):
    """At rest and with the handle exactly on the hand, the weld removes nothing and the plant
    then moves as the one that held the target from t = 0, which test above checks against
    Pinocchio with the target on joint 7 (not the last joint, 9)."""
    cap = open_tree(tree_plant, {"capture": True, "grasp": True, "actuation": 2}, "cap")
    ref = open_tree(tree_plant, {"actuation": 2}, "ref")
    try:
        ee = cap.port(["ee.r", "ee.quat", "held.twist"]).get().copy()
        cap.port(["handle.r", "handle.quat", "handle.twist"]).set(ee)
        for k in range(300):
            for p in (cap, ref):
                p.port(["tau"]).set(torque_profile(k * H))
                p.fmu.doStep(k * H, H)
        captured = cap.port(["captured"]).get()[0]
        impulse = cap.port(["capture.impulse"]).get()
        names = ["q", "qd", "base.r", "base.quat", "ee.r", "momentum", "ft.wrench"]
        got, want = cap.port(names).get(), ref.port(names).get()
    finally:
        cap.close()
        ref.close()
    assert captured == 1.0 and np.abs(impulse).max() < 1e-12
    # Without the target on joint 7 the motion under these torques differs by ~1e-3 (the
    # target is 87.5 kg); the lumped numbers agree to ~1e-16, the motion to rounding.
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-11)


@pytest.mark.parametrize(("parent", "ee_joint", "variable", "expected"), [
    ([0, 1, 2, 3, 4, 5, 6, 9, 8], 7, "robot.joint[8].parent", "parent 9 does not exist"),
    ([0, 1, 2, 3, 4, 5, 6, 0, 10], 7, "robot.joint[9].parent", "parent 10 does not exist"),
    ([0, 1, 2, 3, 4, 5, 6, -1, 8], 7, "robot.joint[8].parent", "parent -1 does not exist"),
    (tk.PARENT, 10, "robot.ee.joint", "ee joint 10"),
    (tk.PARENT, -2, "robot.ee.joint", "ee joint -2"),
], ids=["loop", "missing", "negative", "ee-beyond", "ee-negative"])
def test_bad_tree_is_refused_at_instantiation_naming_the_variable(dist_dir, tmp_path, parent,
                                                                  ee_joint, variable, expected):
    """A parameters file with a bad tree (a loop shows as a parent not before its child, since
    joints are numbered parents first): fmi2Instantiate refuses it with one line naming the
    variable and the core's reason."""
    import fmpy
    fmu = tk.write(dist_dir, "plant", tmp_path, tk.robot_values(parent, ee_joint))
    unzipped = tmp_path / "unzipped"
    fmpy.extract(str(fmu), str(unzipped))
    slave, log = try_instantiate(unzipped)
    assert slave is None, log
    lines = [m for m in log if variable in m]
    assert len(lines) == 1 and expected in lines[0], log


@pytest.mark.parametrize("name", ["plant", "controller"])
def test_fuzzer_on_a_tree_robots_fmu(dist_dir, build_dir, tmp_path, name):
    """fmi_fuzz (tests/fuzz) on the tree's FMU: its resources/parameters.txt holds the tree
    (Integer lines); the legal life cycle succeeds, and its random sequences include
    instantiations with the file truncated, bit-flipped, removed or claiming a huge count or
    another joint count, and random fmi2SetInteger calls on the tree's parents, each of which
    must be refused with one line or an fmi2Error, never a crash."""
    import subprocess

    import fmpy
    fuzz = build_dir / "tests" / "fuzz" / "fmi_fuzz"
    assert fuzz.is_file(), f"{fuzz} missing: build first (make build)"
    values = tk.robot_values() | tk.array("q0", tk.Q0)
    unzipped = tmp_path / "unzipped"
    fmpy.extract(str(tk.write(dist_dir, name, tmp_path, values)), str(unzipped))
    assert "robot.joint[8].parent 0\n" in (unzipped / "resources" / "parameters.txt").read_text()
    r = subprocess.run([str(fuzz), str(unzipped), "--sequences", "150"], capture_output=True,
                       text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    assert "legal life cycles, every call fmi2OK" in r.stdout and "0 wrong statuses" in r.stdout


EE2_XYZ, EE2_RPY = (0.1, -0.05, 0.2), (0.3, -0.2, 0.5)


def test_second_end_effector_outputs_are_pinocchios(dist_dir, tmp_path):
    """robot.ee2.joint = 9 (the branch's tip) with a placement there: ee2.r, ee2.quat and
    ee2.twist after 200 ms of torque are Pinocchio's frame on joint 9 (round-off apart); with
    robot.ee2.joint = 0 they are zero and the identity."""
    values = tk.robot_values() | tk.array("q0", tk.Q0) | {"robot.ee2.joint": 9} | tk.array(
        "robot.ee2.xyz", EE2_XYZ) | tk.array("robot.ee2.rpy", EE2_RPY)
    fmu = tk.write(dist_dir, "plant", tmp_path, values)
    inst = open_tree(fmu, {"actuation": 2, "qd0": QD0, "base.twist0": TWIST0}, "ee2")
    try:
        inst.port(["tau"]).set(torque_profile(0.3))
        for k in range(200):
            inst.fmu.doStep(k * H, H)
        state = oracle_rows(inst.port(STATE_OUTPUTS).get()[None, :])[0]
        r, quat, twist = (inst.port([n]).get().copy() for n in ("ee2.r", "ee2.quat", "ee2.twist"))
    finally:
        inst.close()
    model = tk.pin_model()
    joint9 = model.getJointId("joint9")
    fid = model.addFrame(pin.Frame("ee2", joint9, pin.SE3(pm.rpy_matrix(*EE2_RPY),
                                                             np.array(EE2_XYZ)),
                                   pin.FrameType.OP_FRAME))
    oracle = Oracle(model)
    pin.forwardKinematics(model, oracle.data, oracle.pin_q(state), state[7 + N:])
    pin.updateFramePlacements(model, oracle.data)
    oM2 = oracle.data.oMf[fid]
    np.testing.assert_allclose(r, oM2.translation, rtol=0, atol=1e-12)
    q = pin.Quaternion(oM2.rotation)
    wxyz = np.array([q.w, q.x, q.y, q.z])
    assert min(np.abs(quat - wxyz).max(), np.abs(quat + wxyz).max()) < 1e-12
    nu2 = pin.getFrameVelocity(model, oracle.data, fid, pin.LOCAL).vector
    np.testing.assert_allclose(twist, nu2, rtol=0, atol=1e-12)
    assert np.abs(nu2).max() > 1e-2
    # No second end-effector (the default): zero position and twist, the identity attitude.
    (tmp_path / "none").mkdir()
    inst = open_tree(tk.write(dist_dir, "plant", tmp_path / "none", tk.robot_values()), {}, "no2")
    try:
        got = inst.port(["ee2.r", "ee2.quat", "ee2.twist"]).get()
    finally:
        inst.close()
    np.testing.assert_array_equal(got, np.r_[np.zeros(3), 1.0, np.zeros(3), np.zeros(6)])
