"""The capture scenario (DESIGN §17, scenarios/capture.json) in the archive: the variants Capture
(composite law) and CaptureNoAdaptation run in our master and in OSP libcosim to the same
capture and close RMS after it (the detumble, the estimate held until the grasp),
`freefloat capture` prints and writes its table."""

import json

import numpy as np
import pytest
from clikit import run_cli
from interop import run_libcosim

from freefloat import simulate
from freefloat.report.capture import SCENARIO

STEP = 1e-3
STOP = json.loads(SCENARIO.read_text())["end"]
RECORD = ["plant.captured", "plant.capture.time", "controller.e_p[1]", "controller.e_p[2]",
          "controller.e_p[3]", *[f"adaptation.ahat[{i}]" for i in range(1, 11)],
          *[f"trajectory.ref.twist[{i}]" for i in range(1, 7)],
          *[f"sensor.{v}[{i}]" for v in ("ee.twist", "ee.acc", "ft.wrench") for i in range(1, 7)]]
AHAT = [f"adaptation.ahat[{i}]" for i in range(1, 11)]


def figures(data):
    """Capture time, and the position RMS error (eq. 28) from the capture to the end."""
    k = int(np.argmax(data["plant.captured"] > 0.5))
    assert data["plant.captured"][k] == 1.0 and data["plant.captured"][-1] == 1.0
    e = np.column_stack([data[f"controller.e_p[{i}]"] for i in (1, 2, 3)])[k:]
    return float(data["plant.capture.time"][-1]), float(np.sqrt(np.mean(np.sum(e * e, 1))))


def simulate_both(ssp, variant, step, record):
    ours = simulate(ssp, variant, stop=STOP, step=step,
                    record=sorted({r.split("[")[0] for r in record}), progress=False)
    return ours.data, run_libcosim(ssp, variant, STOP, step, record).data


@pytest.fixture(scope="module")
def runs(freefloat_ssp):
    out = {}
    for variant in ("Capture", "CaptureNoAdaptation"):
        ours, theirs = simulate_both(freefloat_ssp, variant, STEP, RECORD)
        out[variant] = (figures(ours), figures(theirs), ours, theirs)
    return out


@pytest.mark.parametrize("variant", ["Capture", "CaptureNoAdaptation"])
def test_same_capture_in_our_master_and_libcosim(runs, variant):
    (t_ours, _), (t_lc, _), ours, _ = runs[variant]
    # The approach takes ~10 s: the handle 0.2 m off, closing at 5 cm/s, then exp(-0.5 t).
    assert 8.0 < t_ours < 14.0
    # libcosim's Jacobi steps hold every input one step longer (tests/py/interop.py): the grasp
    # reaches the plant one step later at most.
    assert abs(t_lc - t_ours) <= STEP * (1 + 1e-9), (t_ours, t_lc)
    # Captured once: the flag rises at one point and stays.
    assert np.count_nonzero(np.diff(ours["plant.captured"]) != 0) == 1


def test_rms_after_the_grasp_close_without_adaptation(runs):
    (_, rms_ours), (_, rms_lc), _, _ = runs["CaptureNoAdaptation"]
    # The same motion from the same start (the detumble starts on the arm in both masters),
    # one step of lag apart in the loop: measured 0.08 % (0.04 % at 0.5 ms); 2 % is the
    # margin of the Table 4 comparison (0.6 %) three times over.
    assert rms_lc == pytest.approx(rms_ours, rel=0.02), (rms_ours, rms_lc)


def test_rms_after_the_grasp_close_with_the_composite_law(runs):
    """The acceptance of the capture (DESIGN §17): close RMS in both masters. What made them
    4 times apart (docs/capture.md, "Two masters"): the reference left the handle's twist for
    Table 4 from rest at the capture, and its 200 N braking decided the estimates, three steps
    of lag apart; and libcosim's arm, 4.8 mm behind the approach's reference, carried that
    offset into the RMS. The detumble starts from the arm's pose and twist and brakes at
    0.05 m/s2, rad/s2, and the estimate waits for the grasp (adaptation.hold)."""
    (_, rms_ours), (_, rms_lc), _, _ = runs["Capture"]
    # Measured 0.1865 and 0.1964 mm (5.3 %); 1.0 % at 0.5 ms, 0.2 % at 0.25 ms: libcosim's
    # step of lag, gone with the step. 25 % is "close" as the Table 4 comparison asks of two masters
    # that differ by a step of lag on a weakly excited estimate; a return of the braking
    # (a factor of four) or of the offset (2.3 mm) is far outside it.
    assert rms_lc == pytest.approx(rms_ours, rel=0.25), (rms_ours, rms_lc)
    for i in (0, 1):  # in both: the law learns, and tracks better than without it
        assert runs["Capture"][i][1] < 0.5 * runs["CaptureNoAdaptation"][i][1], i


def test_the_masters_learn_the_same_estimate(runs):
    ours, theirs = runs["Capture"][2:]
    a = np.array([ours[n][-1] for n in AHAT])
    b = np.array([theirs[n][-1] for n in AHAT])
    # The mass learnt (87.5 kg, Table 3) to 2 % in both, the masters to 0.5 % of each other
    # (measured 0.002 %); the whole estimate to 2 % in norm (measured 0.5 %); I_xx, which
    # Table 4's motion barely excites (2.4 kg m2 against the true 33.1, in both), to 10 %
    # (measured 3 %; it was 37.2 and 7.8 with the braking).
    assert a[0] == pytest.approx(87.5, rel=0.02) and b[0] == pytest.approx(87.5, rel=0.02)
    assert b[0] == pytest.approx(a[0], rel=0.005)
    assert np.linalg.norm(b - a) < 0.02 * np.linalg.norm(a), (a, b)
    assert b[4] == pytest.approx(a[4], rel=0.10), (a[4], b[4])
    assert runs["CaptureNoAdaptation"][2]["adaptation.ahat[1]"][-1] == 0.0


@pytest.mark.parametrize("master", [2, 3], ids=["ours", "libcosim"])
def test_nothing_is_learnt_before_the_grasp(runs, master):
    """adaptation.hold is the plant's captured: with an empty hand the estimate stays at
    ahat0 = 0 bit for bit (it drifted to -0.73 kg ours, +7.6 kg libcosim before), and it
    learns from the capture on."""
    data = runs["Capture"][master]
    k = int(np.argmax(data["plant.captured"] > 0.5))
    for n in AHAT:
        np.testing.assert_array_equal(data[n][:k + 1], 0.0)
    assert data["adaptation.ahat[1]"][k + 1000] > 1.0


@pytest.mark.parametrize("master", [2, 3], ids=["ours", "libcosim"])
def test_the_detumble_starts_on_the_arm_and_brakes_gently(runs, master):
    """At the point the trajectory learns of the capture (ours: the capture's point; libcosim:
    one step later) the reference is the end-effector's pose and twist, so the position error
    the approach left (0.27 mm ours, 4.8 mm libcosim) is gone; the twist then comes to rest
    within 0.05 m/s2 and 0.05 rad/s2 before Table 4 starts from rest."""
    data = runs["Capture"][master]
    k = int(np.argmax(data["plant.captured"] > 0.5))
    e = np.linalg.norm(np.column_stack([data[f"controller.e_p[{i}]"] for i in (1, 2, 3)]), axis=1)
    assert e[k - 1] > 2e-4  # the approach's tracking error at the grasp
    # The controller sees the new reference 0 (ours) or 2 (libcosim: trajectory, controller)
    # steps after the capture's point: the error then is one step of the arm's motion against
    # a reference a step old at most, 2.5 cm/s * 1 ms * (1 ms / 1 s of the error's decay) and
    # rounding: measured 0 and 6e-10 m.
    first = k + (0 if master == 2 else 2)
    assert e[first] < 1e-8, e[k - 1:first + 2]
    twist = np.column_stack([data[f"trajectory.ref.twist[{i}]"] for i in range(1, 7)])
    start = first if master == 2 else k + 1  # the trajectory's first detumble point
    # At rest where the twist is least before Table 4 picks up (it leaves rest as t^2 and
    # the detumble arrives as (T - t)^3: the sample next to the end, within a step).
    rest = start + int(np.argmin(np.linalg.norm(twist[start:start + 5000], axis=1)))
    # The angular bound binds: 2.7 deg/s of tumble at 0.05 rad/s2, times the quintic's 1.875.
    w0 = np.linalg.norm(twist[start, 3:])
    duration = 1.875 * max(np.linalg.norm(twist[start, :3]) / 0.05, w0 / 0.05)
    assert (rest - start) * STEP == pytest.approx(duration, abs=1.5 * STEP)
    assert np.degrees(w0) == pytest.approx(2.7, abs=0.1)
    # The held target feels the detumble: its Newton-Euler wrench at those accelerations is
    # at most m (a + alpha |c| + w^2 |c|) = 87.5 (0.05 + 0.025 + 0.0011) = 6.7 N (c = 0.5 m,
    # its CoM from the handle); measured 0.9 N, against 208 N of the braking before.
    force = np.linalg.norm(np.column_stack([data[f"sensor.ft.wrench[{i}]"] for i in (1, 2, 3)]),
                           axis=1)
    assert force[k:rest].max() < 6.7


def held_target_wrench(data, k):
    """The F/T wrench the held target needs at point k by Newton-Euler (Pinocchio), from the
    sensor's own twist and acceleration, the target's true numbers in the end-effector frame."""
    import pinocchio as pin
    inertia = pin.Inertia(87.5, np.array([0, 0, 0.5]), np.diag([11.25, 12.5, 12.5]))
    nu, acc = (pin.Motion(np.array([data[f"sensor.{v}[{i}]"][k] for i in range(1, 7)]))
               for v in ("ee.twist", "ee.acc"))
    return (inertia * acc + nu.cross(inertia * nu)).vector


@pytest.mark.parametrize("master", [2, 3], ids=["ours", "libcosim"])
def test_the_law_sees_the_held_targets_wrench(runs, master):
    """No spike at the capture point (the weld happens inside a step); from the plant's first
    point holding the target the F/T wrench is that of the held target at the recorded
    acceleration, in both masters: around the capture and at the run's largest wrench
    (Table 4's peak acceleration, 73 N)."""
    data = runs["Capture"][master]
    k = int(np.argmax(data["plant.captured"] > 0.5))
    wrench = np.column_stack([data[f"sensor.ft.wrench[{i}]"] for i in range(1, 7)])
    # The sensor's wrench leaves 0 at the plant's first point holding the target (libcosim:
    # one step after `captured`, its Jacobi step passes the plant's outputs on a step later).
    first = k + int(np.argmax(np.abs(wrench[k:]).sum(axis=1) > 0))
    assert first - k <= 1
    peak = k + int(np.argmax(np.linalg.norm(wrench[k:, :3], axis=1)))
    assert np.linalg.norm(wrench[peak, :3]) > 50.0
    for j in [*range(first, first + 20), *range(peak - 10, peak + 10)]:
        # The target is lumped at the handle's pose at the grasp, within the approach's 2 mm
        # and 0.5 deg of the end-effector frame used here: 0.5 deg turns h = 43.75 kg m by
        # 0.9 % and 2 mm moves it by 0.4 %: 2 % of the wrench, and 1e-3 N, m of rounding in
        # the sensor's differentiated acceleration near the capture (wrenches below 1 N);
        # measured 0.2 % ours and 0.3 % libcosim at the peak; near the capture 0.8 % and 2.3 %
        # of wrenches of a few hundredths of N to 1 N, inside the 1e-3.
        assert np.allclose(wrench[j], held_target_wrench(data, j),
                           atol=0.02 * np.linalg.norm(wrench[j]) + 1e-3), j


def test_the_agreement_holds_at_half_the_step(freefloat_ssp, runs):
    """Ours is converged at 1 ms; the masters' difference is libcosim's step of lag: at 0.5 ms
    it shrinks (docs/capture.md, the table of steps)."""
    ours, theirs = simulate_both(freefloat_ssp, "Capture", STEP / 2, RECORD[:15])
    (_, rms_ours), (_, rms_lc), _, _ = runs["Capture"]
    half_ours, half_lc = figures(ours)[1], figures(theirs)[1]
    # Measured: ours 0.1865 / 0.1858 mm at 1 / 0.5 ms (0.4 %), libcosim 0.1964 / 0.1876 mm.
    assert half_ours == pytest.approx(rms_ours, rel=0.02)
    # The difference 5.3 % -> 1.0 % measured (0.2 % at 0.25 ms), faster than first order
    # would halve it; below 0.75 of the 1 ms one says "shrinks with the step" with margin.
    assert abs(half_lc - half_ours) < 0.75 * abs(rms_lc - rms_ours), (rms_ours, rms_lc,
                                                                      half_ours, half_lc)


def test_freefloat_capture_prints_and_writes_the_table(tmp_path):
    r = run_cli(["capture", "--out", tmp_path, "--no-progress"])
    assert r.returncode == 0, r.stderr
    table = json.loads((tmp_path / "capture.json").read_text())
    assert set(table) == {"none", "composite"}
    for law, row in table.items():
        assert 8.0 < row["capture_time"] < 14.0, law
        assert row["impulse_force"] > 0 and row["base_peak_rate_deg_s"] > 0
        assert row["misses"] == 0.0  # the approach raises grasp only on the handle
    assert table["composite"]["rms_after"] < table["none"]["rms_after"]
    assert "| composite | " in r.stdout and "position RMS after grasp" in r.stdout
    for f in ("result_none.csv", "result_composite.csv", "error.png", "estimates.png",
              "capture.md"):
        assert (tmp_path / f).is_file(), f


def test_capture_variants_add_the_target_and_its_connections(ssp_system):
    """The generator's variant-own components and connections (ssp/system.toml): the Capture
    variants hold the system's components then the target, the system's connections then
    theirs; the other variants have no target."""
    for name, v in ssp_system.variants.items():
        if not name.startswith("Capture"):
            assert "target" not in v.components, name
            continue
        assert v.components == [*ssp_system.components, "target"]
        ends = {(c.start, c.end) for c in v.connections}
        for want in [(("target", "handle.r[1]"), ("plant", "handle.r[1]")),
                     (("target", "handle.twist[6]"), ("trajectory", "handle.twist[6]")),
                     (("plant", "captured"), ("target", "attached")),
                     (("trajectory", "grasp"), ("plant", "grasp")),
                     (("plant", "captured"), ("trajectory", "captured")),
                     (("plant", "ee.twist[6]"), ("trajectory", "ee.twist[6]")),
                     (("plant", "captured"), ("adaptation", "hold"))]:
            assert want in ends, (name, want)
        assert v.bindings["plant"][0] == "capture_plant"  # first: what libcosim applies


def test_a_variant_component_named_like_the_systems_is_refused(ssp_generator, ssp_fmus):
    import tomllib

    from freefloat.report.capture import SCENARIO
    table = tomllib.loads((SCENARIO.parents[1] / "ssp" / "system.toml").read_text())
    table["variants"]["Capture"]["components"]["plant"] = {"fmu": "plant"}
    fmus = {p.stem: ssp_generator.read_fmu(p) for p in ssp_fmus.values()}
    with pytest.raises(ssp_generator.GenerateError, match=r"variant Capture: components "
                                                          r"\['plant'\] are the system's"):
        ssp_generator.System(table, fmus)
