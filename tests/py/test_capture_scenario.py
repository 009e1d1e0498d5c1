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
          "controller.e_p[3]", "adaptation.ahat[1]"]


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
    # With the composite law the estimate comes from the wrench of the held target, whose
    # first sample sits at the capture point: there the two masters differ by their step of
    # lag, and the weakly excited parameters settle elsewhere (position RMS after the grasp
    # 1.9 mm ours, 0.45 mm libcosim). What both must show: the mass learnt (87.5 kg, Table 3)
    # and a better tracking than without adaptation.
    for i in (0, 1):
        with_law = runs["Capture"][i][1]
        without = runs["CaptureNoAdaptation"][i][1]
        assert with_law < 0.5 * without, (i, with_law, without)
    for data in runs["Capture"][2:]:
        assert data["adaptation.ahat[1]"][-1] == pytest.approx(87.5, rel=0.02)
    assert runs["CaptureNoAdaptation"][2]["adaptation.ahat[1]"][-1] == 0.0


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
