"""dist/trajectory.fmu's `shape = approach` (DESIGN §17) through fmpy, driven by a handle that
drifts and turns at a constant rate (in closed form here): the closing speeds stay within
approach.v_max and w_max, the reference meets the handle with its velocity (rendezvous), grasp
rises once the reference is inside the tolerances and stays up, and after the plant's captured
the reference detumbles from the end-effector's pose and twist to rest within its acceleration
bounds, then holds or runs the Table 4 motion from the pose where it came to rest."""

import numpy as np
import pytest
from fmikit import Instance
from scipy.spatial.transform import Rotation

H = 1e-2
P0 = np.array([-0.507806, -0.536343, 0.624681])
QUAT0 = np.array([0.192773, -0.116381, -0.232860, 0.946082])
V_H = np.array([0.01, -0.02, 0.005])         # m/s
W_H = np.radians([2.0, -3.0, 1.5])           # rad/s
OFFSET = np.array([0.25, 0.1, -0.15])        # the handle's start, from p0 (m)
TURN0 = Rotation.from_rotvec([0.3, -0.2, 0.25])  # the handle's start attitude, from quat0


def wxyz(r):
    x = r.as_quat()
    return np.array([x[3], *x[:3]])


def handle_at(t):
    """Pose and twist (world) of a handle moving at constant v and w (origin velocity v)."""
    r0 = Rotation.from_quat([*QUAT0[1:], QUAT0[0]])
    rot = Rotation.from_rotvec(W_H * t) * TURN0 * r0
    return P0 + OFFSET + V_H * t, wxyz(rot), np.concatenate([V_H, W_H])


def body_twist(q, tw):
    """(R^T v, R^T w) of a world twist at attitude q (w, x, y, z): the plant's ee.twist."""
    r = Rotation.from_quat([*q[1:], q[0]])
    return np.concatenate([r.inv().apply(tw[:3]), r.inv().apply(tw[3:])])


def run(fmu, stop, params=None, captured_at=None, ee=True):
    """The approach driven by handle_at(t); ee: the end-effector's inputs are the handle's
    (an arm on the handle; the detumble starts from them), False leaves them unconnected."""
    inst = Instance(fmu, "approach", {"shape": 4, **(params or {})})
    names = (["ref.r", "ref.quat", "ref.twist", "ref.acc"])
    rows = []
    try:
        def drive(t):
            p, q, tw = handle_at(t)
            inst.port(["handle.r", "handle.quat", "handle.twist"]).set(np.concatenate([p, q, tw]))
            if ee:
                inst.port(["ee.r", "ee.quat", "ee.twist"]).set(
                    np.concatenate([p, q, body_twist(q, tw)]))
            cap = 1.0 if captured_at is not None and t >= captured_at - 1e-12 else 0.0
            inst.fmu.setReal([inst.variables["captured"].valueReference], [cap])
        drive(0.0)
        inst.fmu.exitInitializationMode()
        for k in range(int(round(stop / H)) + 1):
            t = k * H
            if k:
                drive(t)
            y = inst.port(names).get().copy()
            g = inst.fmu.getReal([inst.variables["grasp"].valueReference])[0]
            rows.append((t, y, g))
            inst.fmu.doStep(t, H)
    finally:
        inst.close()
    return rows


def test_closing_speeds_rendezvous_and_grasp(dist_fmu):
    rows = run(dist_fmu("trajectory"), 40.0)
    first_grasp = None
    for t, y, g in rows:
        _, _, tw = handle_at(t)
        # |v_d - v_h| <= v_max once sigma = 1 (to rounding).
        if t >= 2.0:  # after the ramp
            assert np.linalg.norm(y[7:10] - tw[:3]) <= 0.05 + 1e-12, t
            assert np.linalg.norm(y[10:13] - tw[3:]) <= 0.05 + 1e-12, t
        else:  # on the ramp: below the handle's speed plus the bound
            assert np.linalg.norm(y[7:10]) <= np.linalg.norm(tw[:3]) + 0.05 + 1e-12, t
        if g == 1.0 and first_grasp is None:
            first_grasp = t
        if first_grasp is not None:
            assert g == 1.0, t  # raised once, stays up
    assert rows[0][2] == 0.0 and np.allclose(rows[0][1][:3], P0, atol=1e-12)
    np.testing.assert_array_equal(rows[0][1][7:13], 0.0)  # leaves at rest
    # 0.35 m at 0.05 m/s is ~7 s saturated, then exp(-0.5 t) from 0.1 m to 2 mm: ~8 s more.
    assert first_grasp is not None and 8.0 < first_grasp < 25.0, first_grasp
    t, y, _ = rows[-1]
    p, q, tw = handle_at(t)
    # Rendezvous: on the handle, with its velocity (the closing term decayed as exp(-0.5 t)).
    assert np.linalg.norm(y[:3] - p) < 1e-4
    assert np.linalg.norm(y[7:13] - tw) < 1e-4
    angle = Rotation.from_quat([*y[4:7], y[3]]).inv() * Rotation.from_quat([*q[1:], q[0]])
    assert angle.magnitude() < 1e-4


def test_reference_twist_is_the_rate_of_its_pose(dist_fmu):
    rows = run(dist_fmu("trajectory"), 10.0)
    r = np.array([y[:3] for _, y, _ in rows])
    v = np.array([y[7:10] for _, y, _ in rows])
    a = np.array([y[13:16] for _, y, _ in rows])
    # Each step takes p + h v + h^2/2 a: the central difference equals the mean velocity to
    # O(h^2 |da/dt|) (the closing term's jerk, below 0.05 m/s * (0.5 1/s)^2 = 1e-2 m/s^3).
    mid = (r[2:] - r[:-2]) / (2 * H)
    np.testing.assert_allclose(mid, v[1:-1], rtol=0, atol=1e-3)
    # ... and the acceleration is the rate of the velocity, to the same order.
    np.testing.assert_allclose((v[2:] - v[:-2]) / (2 * H), a[1:-1], rtol=0, atol=2e-2)


U = np.array([-0.457873, -0.507206, 0.730133]) / np.linalg.norm([-0.457873, -0.507206, 0.730133])


def table4_from(p, t):
    """Table 4 from p (DESIGN §7): p + u A (1 - cos th) / 2, th = 2 pi n sigma(t / T), A = 0.3,
    n = 4, T = 10 s."""
    tau = min(max(t / 10.0, 0.0), 1.0)
    th = 2 * np.pi * 4 * (10 * tau ** 3 - 15 * tau ** 4 + 6 * tau ** 5)
    return p + U * 0.15 * (1 - np.cos(th))


@pytest.mark.parametrize("after", [1, 2])
def test_the_detumble_after_the_capture(dist_fmu, after):
    """From the end-effector's pose and twist at the point where captured rises, the twist
    comes to rest on the quintic law, its acceleration within approach.brake_acc and
    brake_alpha (0.05 m/s2, rad/s2), its direction held; then `after` from the rest pose."""
    rows = run(dist_fmu("trajectory"), 30.0, {"after_code": after, "T": 10.0}, captured_at=20.0)
    at = [row for row in rows if row[0] >= 20.0 - 1e-12]
    p, q, tw = handle_at(20.0)
    y0 = at[0][1]
    # The reference starts on the arm: its pose and twist, to rounding.
    np.testing.assert_allclose(y0[:3], p, atol=1e-15)
    np.testing.assert_allclose(np.abs(y0[3:7] @ q), 1.0, atol=1e-15)
    np.testing.assert_allclose(y0[7:13], tw, atol=1e-15)
    # The binding bound is the larger of |v| / 0.05 and |w| / 0.05; the duration is 1.875 times
    # it (the quintic's peak rate).
    duration = 1.875 * max(np.linalg.norm(tw[:3]), np.linalg.norm(tw[3:])) / 0.05
    acc = np.array([y[13:19] for t, y, _ in at if t - 20.0 <= duration])
    peak = (np.linalg.norm(acc[:, :3], axis=1).max(), np.linalg.norm(acc[:, 3:], axis=1).max())
    # Within the bounds; the binding one reached to the sampling of the peak (H = 0.01 s of a
    # duration of ~2.5 s: sigma' is flat there to 1e-4).
    assert peak[0] <= 0.05 + 1e-12 and peak[1] <= 0.05 + 1e-12, peak
    assert max(peak) == pytest.approx(0.05, rel=1e-3), peak
    for t, y, _ in at:
        s = t - 20.0
        tau = min(s / duration, 1.0)
        rest = 1 - (10 * tau ** 3 - 15 * tau ** 4 + 6 * tau ** 5)
        if s <= duration:  # the twist (1 - sigma) times the capture's, direction held
            np.testing.assert_allclose(y[7:13], rest * tw, atol=1e-12)
    # At rest, 1/2 duration v from the capture (the integral of 1 - sigma), turned by
    # 1/2 duration w about the fixed axis.
    p_rest = p + 0.5 * duration * tw[:3]
    q_rest = Rotation.from_rotvec(0.5 * duration * tw[3:]) * Rotation.from_quat([*q[1:], q[0]])
    for t, y, _ in at:
        if t - 20.0 < duration:
            continue
        turn = Rotation.from_quat([*y[4:7], y[3]]) * q_rest.inv()
        assert turn.magnitude() < 1e-12, t
        if after == 1:
            np.testing.assert_allclose(y[:3], p_rest, atol=1e-12)
            np.testing.assert_array_equal(y[7:19], 0.0)
        else:
            np.testing.assert_allclose(y[:3], table4_from(p_rest, t - 20.0 - duration),
                                       atol=1e-12)
    if after == 2:
        assert max(np.linalg.norm(y[:3] - p_rest) for _, y, _ in at) > 0.29
    # The pose is the integral of the twist: the central differences equal the twist to
    # O(h^2 |jerk|) (|v| 0.02 m/s over ~2.5 s: jerk below 0.1 m/s3, 1e-5 m/s at h = 0.01 s).
    r = np.array([y[:3] for t, y, _ in at if t - 20.0 <= duration])
    v = np.array([y[7:10] for t, y, _ in at if t - 20.0 <= duration])
    np.testing.assert_allclose((r[2:] - r[:-2]) / (2 * H), v[1:-1], rtol=0, atol=1e-4)


@pytest.mark.parametrize("after", [1, 2])
def test_without_the_detumble_after_runs_from_the_reference_at_the_capture(dist_fmu, after):
    rows = run(dist_fmu("trajectory"), 30.0,
               {"after_code": after, "T": 10.0, "approach.detumble": False}, captured_at=20.0,
               ee=False)
    at = [row for row in rows if row[0] >= 20.0 - 1e-12]
    pc = at[0][1][:3]
    for _, y, _ in at:
        if after == 1:
            np.testing.assert_array_equal(y[:3], pc)
            np.testing.assert_array_equal(y[7:16], 0.0)
        np.testing.assert_array_equal(y[3:7], at[0][1][3:7])  # the attitude of the capture
    if after == 2:
        for t, y, _ in at:
            np.testing.assert_allclose(y[:3], table4_from(pc, t - 20.0), atol=1e-12)
        assert max(np.linalg.norm(y[:3] - pc) for _, y, _ in at) > 0.29


def test_a_detumble_without_the_end_effector_inputs_is_an_error_naming_them(dist_fmu):
    """ee.quat starts at 0: a detumble that finds the end-effector's inputs unconnected fails
    at the point where captured rises, naming ee.quat, instead of starting from the origin."""
    inst = Instance(dist_fmu("trajectory"), "unwired", {"shape": 4, "after_code": 2})
    try:
        p, q, tw = handle_at(0.0)
        inst.port(["handle.r", "handle.quat", "handle.twist"]).set(np.concatenate([p, q, tw]))
        inst.fmu.exitInitializationMode()
        inst.fmu.doStep(0.0, H)
        inst.fmu.setReal([inst.variables["captured"].valueReference], [1.0])
        with pytest.raises(Exception):
            inst.fmu.doStep(H, H)
        assert any("input ee.quat" in m for s, _, m in inst.log if s >= 3), inst.log
    finally:
        inst.close()


@pytest.mark.parametrize("name", ["approach.brake_acc", "approach.brake_alpha"])
def test_a_brake_that_is_not_positive_is_an_error_naming_it(dist_fmu, name):
    inst = Instance(dist_fmu("trajectory"), "brake", {"shape": 4, name: 0.0})
    try:
        with pytest.raises(Exception):
            inst.fmu.exitInitializationMode()
        assert any(name in m for s, _, m in inst.log if s >= 3), inst.log
    finally:
        inst.close()
