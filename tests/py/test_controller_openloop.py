"""Open loop: both controller FMUs against an independent numpy/Pinocchio evaluation of
DESIGN §6 for random inputs (issue 4: to 1e-9).

The oracle shares no code with the FMUs: the inverted-chain H', C' come from Pinocchio through
the T transform (pinmodel.inverted_chain), the target from Pinocchio's Inertia, the quaternion
error derivative by the product rule on e_o = xi eps_d - xi_d eps - eps_d x eps with the
quaternion kinematics (the FMU uses the closed form of README "Quaternion error").
"""

from __future__ import annotations

import numpy as np
import pinmodel
import pinocchio as pin
import pytest
from fmikit import Instance

INPUTS = ["q", "qd", "ee.r", "ee.quat", "ee.twist", "ref.r", "ref.quat", "ref.twist", "ref.acc",
          "ahat"]
SIZES = {"q": 7, "qd": 7, "ee.r": 3, "ee.quat": 4, "ee.twist": 6, "ref.r": 3, "ref.quat": 4,
         "ref.twist": 6, "ref.acc": 6, "ahat": 10}
OUTPUTS = ["qdd_cmd", "s", "eta", "deta", "e_p", "e_o", "cond"]
OUT_SIZES = [7, 6, 6, 6, 3, 3, 1]
# Non-default gains, so that the test also sees the parameters reach the law.
PARAMS = {"Kv": [8.0, 9.0, 11.0, 900.0, 1000.0, 1100.0],
          "Lambda": [15.0, 20.0, 25.0, 2500.0, 3000.0, 3500.0],
          "k_null": 7.0, "cond_max": 1e8}
# Both sides evaluate the same formulas in double precision, in different orders: the gap is
# round-off amplified by cond(H_em) (< 1e3 for these poses) and by the pseudo-inverse, i.e.
# ~1e-16 * 1e3 * a few = 1e-12 relative. 1e-9 (the bound) leaves three decades; a wrong
# term, sign or frame moves outputs by O(1) relative.
RTOL = 1e-9


def skew(v):
    return np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


def cross_motion(v):
    """v x for v = (linear, angular)."""
    out = np.zeros((6, 6))
    out[:3, :3] = out[3:, 3:] = skew(v[3:])
    out[:3, 3:] = skew(v[:3])
    return out


def target_inertia(pi):
    """M_t(pi) from Pinocchio's Inertia (pi in our order, about the ee origin)."""
    return pin.Inertia.FromDynamicParameters(pinmodel.pi_to_pin(pi)).matrix()


def target_coriolis(v, pi):
    """C_t(v, pi) = (v x*) M_t + M_t (v x), with v x* = -(v x)^T."""
    mt = target_inertia(pi)
    return -cross_motion(v).T @ mt + mt @ cross_motion(v)


def rotation(quat):
    w, e = quat[0], quat[1:]
    return (w * w - e @ e) * np.eye(3) + 2 * np.outer(e, e) + 2 * w * skew(e)


def quat_rate(quat, omega):
    """Qdot = 1/2 (0, omega) Q, omega in world axes."""
    w, e = quat[0], quat[1:]
    return 0.5 * np.concatenate([[-omega @ e], w * omega + np.cross(omega, e)])


def task_reference(x, kv):
    """e_p, e_o, eta, deta, s of DESIGN §6 (product-rule derivative of e_o)."""
    qe = x["ee.quat"] / np.linalg.norm(x["ee.quat"])
    qd = x["ref.quat"] / np.linalg.norm(x["ref.quat"])
    if qd[0] * qe[0] + qd[1:] @ qe[1:] < 0:  # the same attitude, the shorter error
        qd = -qd
    r = rotation(qe)
    nu = x["ee.twist"]
    pdot, omega = r @ nu[:3], r @ nu[3:]
    pdot_d, omega_d = x["ref.twist"][:3], x["ref.twist"][3:]
    dqe, dqd = quat_rate(qe, omega), quat_rate(qd, omega_d)
    xi, eps, xi_d, eps_d = qe[0], qe[1:], qd[0], qd[1:]
    e_o = xi * eps_d - xi_d * eps - np.cross(eps_d, eps)
    de_o = (dqe[0] * eps_d + xi * dqd[1:] - dqd[0] * eps - xi_d * dqe[1:]
            - np.cross(dqd[1:], eps) - np.cross(eps_d, dqe[1:]))
    e_p = x["ref.r"] - x["ee.r"]
    de_p = pdot_d - pdot
    w_r = np.concatenate([pdot_d + kv[:3] * e_p, omega_d + kv[3:] * e_o])
    dw_r = x["ref.acc"] + np.concatenate([kv[:3] * de_p, kv[3:] * de_o])
    eta = np.concatenate([r.T @ w_r[:3], r.T @ w_r[3:]])
    deta = np.concatenate([r.T @ dw_r[:3], r.T @ dw_r[3:]])
    deta -= np.concatenate([np.cross(nu[3:], eta[:3]), np.cross(nu[3:], eta[3:])])
    return {"e_p": e_p, "e_o": e_o, "eta": eta, "deta": deta, "s": eta - nu}


def base_velocity(model, data, q, nu, qd):
    """v = (v_b, qd) with v_b = J_b^-1 (nu - J_m qd); the base at the origin."""
    qp = pinmodel.to_pin_q(np.zeros(3), [1, 0, 0, 0], q)
    pin.computeJointJacobians(model, data, qp)
    pin.updateFramePlacements(model, data)
    j = pin.getFrameJacobian(model, data, pinmodel.ee_frame_id(model), pin.LOCAL)
    return qp, np.concatenate([np.linalg.solve(j[:, :6], nu - j[:, 6:] @ qd), qd])


def damped_pinv(a, cond_max, damping):
    """README "Pseudo-inverse": A^T (A A^T + lambda^2)^-1 with the variable damping."""
    sig = np.linalg.svd(a, compute_uv=False)
    cond = sig[0] / sig[-1]
    lam2 = 0.0
    if cond > cond_max:
        lam2 = (1 - (sig[-1] * cond_max / sig[0]) ** 2) * (damping * sig[0]) ** 2
    return a.T @ np.linalg.inv(a @ a.T + lam2 * np.eye(6)), cond


def oracle_passivity(x, p, robot):
    """DESIGN §6, eq. (14)."""
    model, data = robot
    ref = task_reference(x, np.asarray(p["Kv"]))
    qp, v = base_velocity(model, data, x["q"], x["ee.twist"], x["qd"])
    _, _, hp, cp = pinmodel.inverted_chain(model, data, qp, v)
    h_e = hp[:6, :6] + target_inertia(x["ahat"])
    c_e = cp[:6, :6] + target_coriolis(x["ee.twist"], x["ahat"])
    u = (h_e @ ref["deta"] + c_e @ ref["eta"] + cp[:6, 6:] @ x["qd"]
         + np.asarray(p["Lambda"]) * ref["s"])
    h_em = hp[:6, 6:]
    pinv, cond = damped_pinv(h_em, p.get("cond_max", 500.0), p.get("pinv_damping", 1e-3))
    null = np.eye(7) - pinv @ h_em
    ref["qdd_cmd"] = -pinv @ u - p["k_null"] * null @ x["qd"]
    ref["cond"] = np.array([cond])
    return ref


def oracle_gj(x, p):
    """Resolved acceleration through the generalized Jacobian of robot + ahat (README)."""
    model = pinmodel.build_model(with_target=True, target_pi=x["ahat"])
    data = model.createData()
    ref = task_reference(x, np.asarray(p["Kv"]))
    qp, v = base_velocity(model, data, x["q"], x["ee.twist"], x["qd"])
    m = pinmodel.mass_matrix(model, data, qp)
    c = pin.nonLinearEffects(model, data, qp, v).copy()  # C v (zero gravity)
    pin.computeJointJacobiansTimeVariation(model, data, qp, v)
    pin.updateFramePlacements(model, data)
    fid = pinmodel.ee_frame_id(model)
    j = pin.getFrameJacobian(model, data, fid, pin.LOCAL)
    dj = pin.getFrameJacobianTimeVariation(model, data, fid, pin.LOCAL)
    jb, hbb = j[:, :6], m[:6, :6]
    jstar = j[:, 6:] - jb @ np.linalg.solve(hbb, m[:6, 6:])
    drift = dj @ v - jb @ np.linalg.solve(hbb, c[:6])
    a_des = ref["deta"] + jb @ np.linalg.solve(hbb, jb.T @ (np.asarray(p["Lambda"]) * ref["s"]))
    pinv, cond = damped_pinv(jstar, p.get("cond_max", 500.0), p.get("pinv_damping", 1e-3))
    ref["qdd_cmd"] = pinv @ (a_des - drift) - p["k_null"] * (np.eye(7) - pinv @ jstar) @ x["qd"]
    ref["cond"] = np.array([cond])
    return ref


def random_unit_quat(rng):
    q = rng.normal(size=4)
    return q / np.linalg.norm(q)


def random_target(rng):
    """A physical target: pi in our order from mass, CoM and a positive inertia."""
    a = rng.normal(size=(3, 3))
    inertia = a @ a.T + np.diag(rng.uniform(1.0, 10.0, 3))
    dp = pin.Inertia(rng.uniform(20.0, 120.0), rng.normal(0.0, 0.3, 3), inertia)
    return pinmodel.pin_to_pi(dp.toDynamicParameters())


def random_inputs(rng):
    """Poses near q0 (cond(H_em) stays moderate), errors of every size, physical target."""
    qe = random_unit_quat(rng)
    # half the references near the ee attitude, half anywhere; either sign of the quaternion
    small = np.concatenate([[1.0], rng.normal(0.0, 0.2, 3)])
    near = _qmul(small / np.linalg.norm(small), qe)
    qd = random_unit_quat(rng) if rng.random() < 0.5 else near
    return {
        "q": pinmodel.default_q0() + rng.normal(0.0, 0.3, 7), "qd": rng.normal(0.0, 0.5, 7),
        "ee.r": rng.normal(0.0, 0.5, 3), "ee.quat": qe, "ee.twist": rng.normal(0.0, 0.3, 6),
        "ref.r": rng.normal(0.0, 0.5, 3), "ref.quat": rng.choice([1.0, -1.0]) * qd,
        "ref.twist": rng.normal(0.0, 0.3, 6), "ref.acc": rng.normal(0.0, 1.0, 6),
        "ahat": random_target(rng),
    }


def _qmul(a, b):
    return np.concatenate([[a[0] * b[0] - a[1:] @ b[1:]],
                           a[0] * b[1:] + b[0] * a[1:] + np.cross(a[1:], b[1:])])


def evaluate(inst, x):
    inst.port(INPUTS).set(np.concatenate([x[k] for k in INPUTS]))
    y = inst.port(OUTPUTS).get().copy()
    return dict(zip(OUTPUTS, np.split(y, np.cumsum(OUT_SIZES)[:-1])))


@pytest.fixture(scope="module")
def robot():
    model = pinmodel.build_model(with_target=False)
    return model, model.createData()


def open_instance(path, params):
    inst = Instance(path, "ctrl", params)
    inst.fmu.exitInitializationMode()
    return inst


def assert_outputs_close(got, want, label):
    for name in OUTPUTS:
        err = np.linalg.norm(got[name] - want[name])
        assert err <= RTOL * max(np.linalg.norm(want[name]), 1e-3), \
            f"{label}: {name} = {got[name]}, oracle {want[name]} (|diff| {err:.3g})"


@pytest.mark.parametrize("fmu", ["controller", "controller_gj"])
def test_open_loop_matches_oracle(dist_dir, robot, fmu):
    rng = np.random.default_rng(20240604)
    inst = open_instance(dist_dir / f"{fmu}.fmu", PARAMS)
    try:
        for k in range(25):
            x = random_inputs(rng)
            want = (oracle_passivity(x, PARAMS, robot) if fmu == "controller"
                    else oracle_gj(x, PARAMS))
            assert want["cond"][0] < 1e3  # the sampled poses stay well-conditioned (see RTOL)
            assert_outputs_close(evaluate(inst, x), want, f"{fmu} sample {k}")
    finally:
        inst.close()


def test_default_parameters_are_the_chapter_gains(dist_dir, robot):
    """Defaults of DESIGN §6; at q0 the exact pseudo-inverse applies (cond 35.7 < 500)."""
    rng = np.random.default_rng(5)
    defaults = {"Kv": [10, 10, 10, 1000, 1000, 1000], "Lambda": [20, 20, 20, 3000, 3000, 3000],
                "k_null": 10.0}
    inst = open_instance(dist_dir / "controller.fmu", {})
    try:
        x = random_inputs(rng)
        x["q"] = pinmodel.default_q0()
        want = oracle_passivity(x, defaults, robot)
        assert want["cond"][0] == pytest.approx(35.716, abs=1e-3)  # DESIGN §2
        assert_outputs_close(evaluate(inst, x), want, "defaults")
        assert not inst.warnings()
    finally:
        inst.close()


@pytest.mark.parametrize("fmu", ["controller", "controller_gj"])
def test_damped_pseudo_inverse_past_threshold(dist_dir, robot, fmu):
    """Past cond_max: the damped inverse of the README; a warning on entering, an info on
    leaving, nothing repeated while the regime lasts."""
    params = dict(PARAMS, cond_max=30.0, pinv_damping=0.05)
    oracle = (lambda x: oracle_passivity(x, params, robot)) if fmu == "controller" else \
        (lambda x: oracle_gj(x, params))
    rng = np.random.default_rng(11)
    damped, exact = [], []
    while len(damped) < 3 or len(exact) < 1:  # ~20 % of the poses have cond > 30
        x = random_inputs(rng)
        want = oracle(x)
        (damped if want["cond"][0] > 30.0 else exact).append((x, want))
    inst = open_instance(dist_dir / f"{fmu}.fmu", params)
    try:
        for x, want in damped[:2] + exact[:1] + damped[2:3]:
            assert_outputs_close(evaluate(inst, x), want, f"{fmu} damped")
        warnings = [m for m in inst.warnings() if "damped" in m]
        infos = [m for status, _, m in inst.log if status == 0 and "again" in m]
        assert len(warnings) == 2 and len(infos) == 1, inst.log
        assert "cond(" in warnings[0] and "lambda" in warnings[0]
    finally:
        inst.close()


def test_gj_is_eq14_without_the_ce_s_term(dist_dir, robot):
    """README "Why controller_gj nearly equals controller": the base rows of the inverted-chain
    dynamics give J* = -H_e^-1 H_em, so J*^+ = -H_em^+ H_e and both null projectors agree;
    with the exact pseudo-inverses the two commands differ by H_em^+ c_e s alone."""
    rng = np.random.default_rng(20240605)
    a = open_instance(dist_dir / "controller.fmu", PARAMS)
    b = open_instance(dist_dir / "controller_gj.fmu", PARAMS)
    model, data = robot
    try:
        for k in range(10):
            x = random_inputs(rng)
            ya, yb = evaluate(a, x), evaluate(b, x)
            ref = task_reference(x, np.asarray(PARAMS["Kv"]))
            qp, v = base_velocity(model, data, x["q"], x["ee.twist"], x["qd"])
            _, _, hp, cp = pinmodel.inverted_chain(model, data, qp, v)
            c_e = cp[:6, :6] + target_coriolis(x["ee.twist"], x["ahat"])
            want = np.linalg.pinv(hp[:6, 6:]) @ c_e @ ref["s"]
            got = yb["qdd_cmd"] - ya["qdd_cmd"]
            # Each command is within ~1e-12 of its exact value relative to its size (RTOL's
            # derivation); the difference inherits that absolute error, so 1e-9 of the larger
            # command bounds it with the same margin. The term itself is O(1) relative here
            # (random s), so a law that dropped or doubled it fails.
            scale = max(np.linalg.norm(ya["qdd_cmd"]), np.linalg.norm(yb["qdd_cmd"]))
            assert np.linalg.norm(got - want) <= RTOL * scale, (k, got, want)
            assert np.linalg.norm(want) > 1e-3 * scale
    finally:
        a.close()
        b.close()
