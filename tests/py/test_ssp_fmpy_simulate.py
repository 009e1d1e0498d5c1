"""What fmpy's own `simulate_ssp` (0.3.32) ignores, shown on probe systems where the right
answer is known, next to our master on the same archive (bench/interop.py, FMPY_GAPS)."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest
from fmpy.ssp.simulation import simulate_ssp
from interop import FMPY_GAPS, reset_fmpy_logger
from sspkit import Comp, ssd_text, write_ssp

from freefloat.cosim.master import simulate

IO = [("u", "input", "m"), ("x", "output", "m"), ("y", "output", "m")]


@pytest.fixture(autouse=True, scope="module")
def _fmpy_default_logger():
    """Other tests may have left fmpy's logger proxy pointing at a freed logger (module
    scope: autouse fixtures of a scope come before the module's other fixtures)."""
    reset_fmpy_logger()


@pytest.fixture(scope="module")
def ssp(build_dir: Path, tmp_path_factory) -> Path:
    """a.x -> b.u with a LinearTransformation; a bound to k = 5, u = 1, x0 = 1; stop 2 s."""
    probe = build_dir / "fmus" / "fmi_probe.fmu"
    assert probe.is_file(), f"{probe} missing: build the probe FMU (make build)"
    # a.u has no connector: fmpy fails on input connectors without a connection (below).
    comps = [Comp("a", "fmi_probe.fmu", IO[1:], {"k": 5.0, "u": 1.0, "x0": 1.0}),
             Comp("b", "fmi_probe.fmu", IO)]
    text = ssd_text(comps, [("a", "x", "b", "u",
                             '<ssc:LinearTransformation factor="10" offset="3"/>')], stop=2.0)
    return write_ssp(tmp_path_factory.mktemp("fmpy") / "lag.ssp", text,
                     {"fmi_probe.fmu": probe})


@pytest.fixture(scope="module")
def runs(ssp: Path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        theirs = simulate_ssp(str(ssp), step_size=0.01)   # no stop time: see below
    ours = simulate(ssp, step=0.01).data
    return theirs, ours


def test_parameter_bindings_are_ignored(runs):
    theirs, ours = runs
    # a.y - a.x = k * a.u: ours applies the bound k = 5 and u = 1; fmpy keeps the defaults
    # (k = 2, u = 0), so its a.x never leaves the default x0 = 0 either.
    np.testing.assert_allclose(ours["a.y"] - ours["a.x"], 5.0, rtol=1e-12)
    assert np.all(theirs["a.x"] == 0.0) and np.all(theirs["a.y"] == 0.0)


def test_linear_transformation_and_initial_values_are_ignored(ssp: Path, runs):
    theirs, ours = runs
    # b.y - b.x = k_b * b.u; ours: b.u = 10 a.x + 3 at the same point (a.x(0) = x0 = 1).
    np.testing.assert_allclose(ours["b.y"] - ours["b.x"], 2.0 * (10.0 * ours["a.x"] + 3.0),
                               rtol=1e-12)
    assert ours["b.y"][0] == pytest.approx(26.0)
    # fmpy passes a.x unchanged (no transformation), one step late: b.u = a.x = 0 throughout.
    np.testing.assert_array_equal(theirs["b.y"] - theirs["b.x"], 0.0)


def test_default_experiment_and_time_grid_are_its_own(runs):
    theirs, ours = runs
    # The SSD's DefaultExperiment says 2 s: ours runs 200 steps, fmpy its default 1 s. Its
    # time column is summed (t += h) and holds the time *before* each step.
    assert ours["time"][-1] == 2.0 and len(ours) == 201
    assert theirs["time"][0] == 0.0 and theirs["time"][-1] == pytest.approx(0.99)
    assert not np.array_equal(theirs["time"], np.arange(len(theirs)) * 0.01)


def test_only_the_default_structure_is_read(ssp: Path, tmp_path: Path):
    import zipfile
    renamed = tmp_path / "variant.ssp"
    with zipfile.ZipFile(ssp) as src, zipfile.ZipFile(renamed, "w") as dst:
        for info in src.infolist():
            name = "Variant.ssd" if info.filename == "SystemStructure.ssd" else info.filename
            dst.writestr(name, src.read(info))
    with pytest.raises(KeyError):
        simulate_ssp(str(renamed), stop_time=0.1, step_size=0.01)
    assert simulate(renamed, "Variant", stop=0.1, step=0.01).steps == 10
    assert len(FMPY_GAPS) == 9 and any("SystemStructure.ssd only" in g for g in FMPY_GAPS)


def test_an_unconnected_input_connector_breaks_it(build_dir: Path, tmp_path: Path):
    """fmpy looks up the source of every input connector; without a connection it reuses the
    previous connector's (if any) or fails. Our SSDs therefore declare connected inputs only."""
    comps = [Comp("a", "fmi_probe.fmu", IO)]
    ssp = write_ssp(tmp_path / "open.ssp", ssd_text(comps, []),
                    {"fmi_probe.fmu": build_dir / "fmus" / "fmi_probe.fmu"})
    with pytest.raises(UnboundLocalError):
        simulate_ssp(str(ssp), stop_time=0.1, step_size=0.01)
    assert simulate(ssp, stop=0.1, step=0.01).steps == 10


@pytest.fixture(scope="module")
def freefloat_ssp(dist_dir: Path) -> Path:
    path = dist_dir / "freefloat.ssp"
    assert path.is_file(), f"{path} missing: run make build"
    return path


def test_on_the_archive_zero_start_inputs_stop_it(freefloat_ssp: Path, tmp_path: Path,
                                                  monkeypatch):
    """Its first step feeds 0.0 to every input: the controller refuses ee.quat = 0."""
    import tempfile
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))  # it leaves its extraction behind
    with pytest.raises(Exception, match="fmi2GetReal failed with status 3"):
        simulate_ssp(str(freefloat_ssp), stop_time=0.01, step_size=1e-3)


def test_on_the_archive_primed_it_computes_the_gradient_case(freefloat_ssp: Path):
    """With the start values of our initialization (and FMU defaults, which equal the
    archive's parameter sets for the gradient case) fmpy's Jacobi stepping tracks like ours:
    RMS within 2 % over 0.5 s (its one-step delay of the command; measured 0.8 % at 2 s)."""
    from interop import initial_values, run_simulate_ssp

    from freefloat.report.analysis import rms_position_error
    e_p = [f"controller.e_p[{i}]" for i in (1, 2, 3)]
    theirs = run_simulate_ssp(freefloat_ssp, 0.5, 1e-3, e_p,
                              prime=initial_values(freefloat_ssp, 1e-3))
    ours = simulate(freefloat_ssp, stop=0.5, step=1e-3, record=["controller.e_p"])
    a, b = rms_position_error(ours.data[1:]), rms_position_error(theirs.data)
    assert abs(a - b) < 0.02 * a and a > 0
