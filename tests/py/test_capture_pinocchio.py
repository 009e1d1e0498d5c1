"""The plant's capture (DESIGN §17) against Pinocchio, the oracle: one model with two
free-flyers, the chaser (the DESIGN §2 robot with an empty hand) and the target (its body frame
the handle frame), Pinocchio's mass matrix and LOCAL frame Jacobians of the end-effector and the
handle, and the impulse equations [M Gᵀ; G 0] [v⁺; Λ] = [M v⁻; 0] solved here with NumPy
(G = J_ee − ee X_h J_h, the handle's relative twist). pin 4.1's impulseDynamics with a 6D contact
between two moving joints left the relative twist in its answer, so it is not used.

The plant captures at the start of a step; the step after it is 1e-12 s in acceleration mode
with qdd_cmd = 0, so q and qd are the post-impact ones exactly and the base twist moves by
|v| 1e-12 at most: the outputs of that step are the post-impact state."""

import numpy as np
import pinmodel as pm
import pinocchio as pin
import pytest
from plant_harness import open_plant

H = 1e-12
rng = np.random.default_rng(17)


def two_body_model():
    """Chaser (joints 1..8 of the model: base and arm) and target (a second free-flyer)."""
    model = pm.build_model(with_target=False)
    tid = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "target")
    model.appendBodyToJoint(tid, pin.Inertia(pm.TARGET_MASS, np.array(pm.TARGET_COM),
                                             pm.TARGET_INERTIA), pin.SE3.Identity())
    model.addFrame(pin.Frame("handle", tid, pin.SE3.Identity(), pin.FrameType.OP_FRAME))
    return model


def random_case():
    """A chaser in motion and a handle within the plant's default tolerances of its hand."""
    q = pm.default_q0() + rng.uniform(-0.2, 0.2, pm.N_JOINTS)
    base_quat = pin.Quaternion(pin.rpy.rpyToMatrix(*rng.uniform(-0.3, 0.3, 3)))
    base = {"base.r0": rng.uniform(-0.1, 0.1, 3),
            "base.quat0": [base_quat.w, base_quat.x, base_quat.y, base_quat.z],
            "q0": q, "qd0": rng.uniform(-0.05, 0.05, pm.N_JOINTS),
            "base.twist0": rng.uniform(-0.02, 0.02, 6)}
    return base


def chaser_state(model, data, case):
    nq_c = 7 + pm.N_JOINTS
    qc = pm.to_pin_q(case["base.r0"], case["base.quat0"], case["q0"])
    vc = np.concatenate([case["base.twist0"], case["qd0"]])
    return qc, vc, nq_c


def momentum(model, data, q, v):
    """Total spatial momentum (linear, angular about the world origin), world axes."""
    pin.forwardKinematics(model, data, q, v)
    h = pin.Force.Zero()
    for i in range(1, model.njoints):
        h += data.oMi[i].act(model.inertias[i] * data.v[i])
    return np.concatenate([h.linear, h.angular])


@pytest.mark.parametrize("case_no", range(4))
def test_weld_against_pinocchio(plant_fmu, case_no):
    model = two_body_model()
    data = model.createData()
    case = random_case()
    qc, vc, _ = chaser_state(model, data, case)
    # The handle: the hand's pose moved by 1 cm and 2 deg, its twist the hand's plus up to
    # 0.02 m/s and rad/s (inside capture.tol_r 0.02 m, tol_angle 5 deg, tol_v 0.05).
    chaser = pm.build_model(with_target=False)
    cdata = chaser.createData()
    pin.forwardKinematics(chaser, cdata, qc, vc)
    fee = chaser.getFrameId("ee")
    o_ee = pin.updateFramePlacement(chaser, cdata, fee)
    v_ee = pin.getFrameVelocity(chaser, cdata, fee, pin.LOCAL_WORLD_ALIGNED).vector
    axis = rng.normal(size=3)
    offset = pin.SE3(pin.exp3(np.radians(2.0) * axis / np.linalg.norm(axis)),
                     0.01 * rng.normal(size=3) / np.sqrt(3))
    o_h = o_ee * offset
    v_h = v_ee + rng.uniform(-0.02, 0.02, 6) / np.sqrt(3)  # world: origin velocity, angular
    # The target's configuration and LOCAL twist in Pinocchio.
    qh = pin.SE3ToXYZQUAT(o_h)
    vt = np.concatenate([o_h.rotation.T @ v_h[:3], o_h.rotation.T @ v_h[3:]])
    q = np.concatenate([qc, qh])
    v = np.concatenate([vc, vt])
    m = pm.mass_matrix(model, data, q)
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    j_ee = pin.getFrameJacobian(model, data, model.getFrameId("ee"), pin.LOCAL)
    j_h = pin.getFrameJacobian(model, data, model.getFrameId("handle"), pin.LOCAL)
    ee_X_h = (data.oMf[model.getFrameId("ee")].inverse() * data.oMf[model.getFrameId("handle")])
    g = j_ee - ee_X_h.action @ j_h
    nv = model.nv
    kkt = np.block([[m, g.T], [g, np.zeros((6, 6))]])
    sol = np.linalg.solve(kkt, np.concatenate([m @ v, np.zeros(6)]))
    v_plus, impulse = sol[:nv], sol[nv:]
    assert np.abs(g @ v_plus).max() < 1e-12  # the weld holds in the oracle's own answer

    quat_h = pin.Quaternion(o_h.rotation)
    params = {**case, "capture": True, "grasp": True, "handle.r": o_h.translation,
              "handle.quat": [quat_h.w, quat_h.x, quat_h.y, quat_h.z], "handle.twist": v_h}
    inst = open_plant(plant_fmu, params, f"weld{case_no}")
    try:
        before = inst.port(["momentum", "kinetic_energy"]).get().copy()
        inst.fmu.doStep(0.0, H)
        out = inst.port(["base.twist", "qd", "held.twist", "capture.impulse", "momentum",
                         "kinetic_energy"]).get().copy()
        captured = inst.fmu.getReal([inst.variables["captured"].valueReference])[0] == 1.0
    finally:
        inst.close()
    assert captured
    n = pm.N_JOINTS
    # The chaser's momentum and energy before the capture are its own: the oracle's chaser.
    h_chaser = momentum(chaser, cdata, qc, vc)
    np.testing.assert_allclose(before[:6], h_chaser, rtol=0, atol=1e-12)
    # Post-impact velocities to 1e-9 (the plant solves the same equations with Eigen: they
    # agree to the conditioning of the KKT matrix, ~1e3, times rounding).
    nc = 6 + n
    np.testing.assert_allclose(out[0:6], v_plus[:6], rtol=0, atol=1e-9)
    np.testing.assert_allclose(out[6:6 + n], v_plus[6:nc], rtol=0, atol=1e-9)
    r_h = o_h.rotation
    held = np.concatenate([r_h @ v_plus[nc:nc + 3], r_h @ v_plus[nc + 3:]])
    np.testing.assert_allclose(out[6 + n:12 + n], held, rtol=0, atol=1e-9)
    np.testing.assert_allclose(out[12 + n:18 + n], impulse, rtol=0, atol=1e-9)
    assert np.abs(impulse).max() > 1e-3  # a real impact: the handle moved relative to the hand
    # Momentum of chaser and target, before and after, to 1e-10 relative; the plant's output
    # after is that total.
    h_before = momentum(model, data, q, v)
    h_after = momentum(model, data, q, v_plus)
    scale = np.abs(h_before).max()
    assert np.abs(h_after - h_before).max() <= 1e-10 * scale
    assert np.abs(out[18 + n:24 + n] - h_before).max() <= 1e-10 * scale
    # A perfectly inelastic impact loses energy, never gains.
    e_before, e_after = 0.5 * v @ m @ v, 0.5 * v_plus @ m @ v_plus
    assert e_after < e_before
    assert out[24 + n] == pytest.approx(e_after, rel=1e-9)
