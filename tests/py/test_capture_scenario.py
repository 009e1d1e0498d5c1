"""The capture scenario (DESIGN §17, scenarios/capture.json) in the archive: the variants Capture
(composite law) and CaptureNoAdaptation run in our master and in OSP libcosim to the same
capture, `freefloat capture` prints and writes its table."""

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
          *[f"sensor.{v}[{i}]" for v in ("ee.twist", "ee.acc", "ft.wrench") for i in range(1, 7)]]


def figures(data):
    """Capture time, and the position RMS error (eq. 28) from the capture to the end."""
    k = int(np.argmax(data["plant.captured"] > 0.5))
    assert data["plant.captured"][k] == 1.0 and data["plant.captured"][-1] == 1.0
    e = np.column_stack([data[f"controller.e_p[{i}]"] for i in (1, 2, 3)])[k:]
    return float(data["plant.capture.time"][-1]), float(np.sqrt(np.mean(np.sum(e * e, 1))))


@pytest.fixture(scope="module")
def runs(freefloat_ssp):
    out = {}
    for variant in ("Capture", "CaptureNoAdaptation"):
        ours = simulate(freefloat_ssp, variant, stop=STOP, step=STEP,
                        record=[r.split("[")[0] for r in RECORD], progress=False)
        theirs = run_libcosim(freefloat_ssp, variant, STOP, STEP, RECORD)
        out[variant] = (figures(ours.data), figures(theirs.data), ours.data, theirs.data)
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
    # The same motion and the same weld, one step of lag apart: measured 3.2 % (the arms'
    # libcosim comparison measured 0.6 % on Table 4; the capture's jolt makes it larger).
    assert rms_lc == pytest.approx(rms_ours, rel=0.06), (rms_ours, rms_lc)


def test_composite_law_learns_the_captured_target_in_both_masters(runs):
    # The position RMS after the grasp differs between the masters with the composite law
    # (1.9 mm ours, 0.45 mm libcosim; docs/capture.md, "Two masters"): the weakly excited
    # parameters settle where the braking after the grasp leaves them, and that transient is
    # three steps of lag apart. What both must show: the mass learnt (87.5 kg, Table 3) and a
    # better tracking than without adaptation.
    for i in (0, 1):
        with_law = runs["Capture"][i][1]
        without = runs["CaptureNoAdaptation"][i][1]
        assert with_law < 0.5 * without, (i, with_law, without)
    for data in runs["Capture"][2:]:
        assert data["adaptation.ahat[1]"][-1] == pytest.approx(87.5, rel=0.02)
    assert runs["CaptureNoAdaptation"][2]["adaptation.ahat[1]"][-1] == 0.0


def held_target_wrench(data, k):
    """The F/T wrench the held target needs at point k by Newton-Euler (Pinocchio), from the
    sensor's own twist and acceleration, the target's true numbers in the end-effector frame."""
    import pinocchio as pin
    inertia = pin.Inertia(87.5, np.array([0, 0, 0.5]), np.diag([11.25, 12.5, 12.5]))
    nu, acc = (pin.Motion(np.array([data[f"sensor.{v}[{i}]"][k] for i in range(1, 7)]))
               for v in ("ee.twist", "ee.acc"))
    return (inertia * acc + nu.cross(inertia * nu)).vector


@pytest.mark.parametrize("master", [2, 3], ids=["ours", "libcosim"])
def test_the_law_sees_a_consistent_wrench_through_the_braking_after_the_grasp(runs, master):
    """No spike at the capture point: the weld happens inside a step, so no recorded
    acceleration or wrench holds the impulse; at every point after it the wrench is that of the
    held target at the recorded acceleration, in both masters. The large values are the
    braking of the target's tumble (the reference leaves the handle's velocity for the Table 4
    motion from rest), which the law learns from in both; the estimates it leaves settle."""
    data = runs["Capture"][master]
    k = int(np.argmax(data["plant.captured"] > 0.5))
    wrench = np.column_stack([data[f"sensor.ft.wrench[{i}]"] for i in range(1, 7)])
    peak = k + int(np.argmax(np.linalg.norm(wrench[k:k + 100, :3], axis=1)))
    # The braking: a few hundred newtons within 10 steps of the capture (measured 208 and
    # 178 N of force).
    assert peak - k <= 10 and np.linalg.norm(wrench[peak, :3]) > 100.0
    # The sensor's wrench leaves 0 at the plant's first point holding the target (libcosim:
    # one step after `captured`, its Jacobi step passes the plant's outputs on a step later).
    first = k + int(np.argmax(np.abs(wrench[k:]).sum(axis=1) > 0))
    assert first - k <= 1
    for j in range(first, first + 20):
        # The target is lumped at the handle's pose at the grasp, within the approach's 2 mm
        # and 0.5 deg of the end-effector frame used here: 0.5 deg turns h = 43.75 kg m by
        # 0.9 % and 2 mm moves it by 0.4 %: 2 % of the wrench (measured at most 1.6 %).
        assert np.allclose(wrench[j], held_target_wrench(data, j),
                           atol=0.02 * np.linalg.norm(wrench[j]) + 1e-3), j
    # Within 0.2 s of the capture the weakly excited I_xx is where it stays (Table 4's motion
    # barely excites it): measured 37.2 ours and 7.8 libcosim kg m2 (true 33.1), moving by
    # 0.06 % and 0.25 % from there to the end; 1 % says "settled".
    ixx = data["adaptation.ahat[5]"]
    assert ixx[-1] == pytest.approx(ixx[k + 200], rel=0.01)


def test_the_masters_leave_the_braking_with_different_estimates(runs):
    ours, theirs = runs["Capture"][2:]
    # That is the RMS difference: the same physics three steps apart leaves I_xx 4.8 times
    # apart (docs/capture.md); the mass agrees to 0.5 % in both.
    assert ours["adaptation.ahat[5]"][-1] > 2 * theirs["adaptation.ahat[5]"][-1]
    assert ours["adaptation.ahat[1]"][-1] == pytest.approx(theirs["adaptation.ahat[1]"][-1],
                                                           rel=0.01)


def test_libcosim_comes_to_our_estimate_as_its_lag_shrinks(freefloat_ssp, runs):
    """The difference is libcosim's step of lag at the instant the estimate is decided: at half
    the step its run moves towards ours, ours hardly moves (docs/capture.md)."""
    half = STEP / 2
    ours = simulate(freefloat_ssp, "Capture", stop=STOP, step=half,
                    record=[r.split("[")[0] for r in RECORD[:15]], progress=False).data
    theirs = run_libcosim(freefloat_ssp, "Capture", STOP, half, RECORD[:15]).data
    (_, rms_ours), (_, rms_lc), ours_1ms, lc_1ms = runs["Capture"]
    # Measured at 1 ms / 0.5 ms: RMS ours 1.92 / 2.01 mm, libcosim 0.45 / 0.93 mm; I_xx ours
    # 37.2 / 39.2, libcosim 7.8 / 38.0 kg m2 (and at 0.25 ms: RMS 2.05 and 1.46 mm, I_xx 39.7
    # and 40.5). Ours is converged to 10 % at 1 ms; libcosim's RMS grows by half at least and
    # its I_xx comes within 10 % of ours (it was 4.8 times below).
    assert figures(ours)[1] == pytest.approx(rms_ours, rel=0.10)
    assert figures(theirs)[1] > 1.5 * rms_lc
    assert lc_1ms["adaptation.ahat[5]"][-1] < 0.5 * ours_1ms["adaptation.ahat[5]"][-1]
    assert theirs["adaptation.ahat[5]"][-1] == pytest.approx(ours["adaptation.ahat[5]"][-1],
                                                             rel=0.10)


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
                     (("plant", "captured"), ("trajectory", "captured"))]:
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
