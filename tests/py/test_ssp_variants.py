"""dist/variants/<Variant>.ssp (DESIGN §12): one archive per variant of dist/freefloat.ssp, that
variant as its SystemStructure.ssd and only the FMUs and parameter sets it names, for importers
that read nothing else (Ecos, fmpy's simulate_ssp).

Ecos (pip ecospy) runs each for 20 s at 1 ms. Ecos reads the SSD's components and connections
but not its ParameterBindings, so the test applies the .ssv sets of each component (read by
our SSP reader, in binding order) as Ecos start values before its initialization. Ecos steps
Jacobi, as libcosim does: the plant integrates each step with the command computed from the
previous point's state, one step (1 ms) late; the RMS error differs from our Gauss-Seidel
master's by what that lag makes of each law (measured: +0.06 % without adaptation, -3.59 %
gradient and generalized Jacobian, +1.55 % composite, +1.63 % composite filtered;
docs/other-tools.md; the Capture variants from the capture on). libcosim runs each
one-variant archive too, with the same results as the variant in the full archive.
"""

from __future__ import annotations

import os
import pathlib
import tempfile
import zipfile

import numpy as np
import pytest
from interop import ecos_scratch, run_libcosim

from freefloat.cosim.loading.archive import SspArchive
from freefloat.cosim.loading.pipeline import read_variant
from freefloat.report.analysis import rms_position_error

ROOT = pathlib.Path(__file__).resolve().parents[2]


def built_variants() -> list[str]:
    """The variants of the built dist/freefloat.ssp (generated at build time), at collection."""
    full = pathlib.Path(os.environ.get("FREEFLOAT_DIST_DIR", ROOT / "dist")) / "freefloat.ssp"
    assert full.is_file(), f"{full} missing: run make build"
    with zipfile.ZipFile(full) as zf:
        return sorted(n[:-4] for n in zf.namelist() if n.endswith(".ssd") and "/" not in n)


VARIANTS = built_variants()
STOP, STEP = 20.0, 1e-3
# |Ecos / ours - 1| bounds: the lag is a fixed difference of the same models stepped alike (no
# noise), so each bound is about twice the measured one (module docstring): 0.06 % -> 0.15 %,
# 1.55 % and 1.63 % -> 3.5 %. The gradient laws' 3.59 % keeps the former 5 % (1.4 times), as
# twice it would be wider than that.
ECOS_BOUND = {"NoAdaptation": 0.0015, "Composite": 0.035, "CompositeFiltered": 0.035,
              "SystemStructure": 0.05, "GeneralizedJacobian": 0.05,
              # the capture (DESIGN §17), its RMS from the capture to 20 s: measured +0.20 %
              # without adaptation, +2.90 % with the composite law (libcosim alike,
              # tests/py/test_capture_scenario.py)
              "Capture": 0.06, "CaptureNoAdaptation": 0.004}
E_P = ["controller.e_p[1]", "controller.e_p[2]", "controller.e_p[3]"]


def variant_archive(dist_dir: pathlib.Path, variant: str) -> pathlib.Path:
    path = dist_dir / "variants" / f"{variant}.ssp"
    assert path.is_file(), f"{path} missing: run make build"
    return path


@pytest.mark.parametrize("variant", VARIANTS)
def test_variant_archive_holds_that_variant_only(variant, dist_dir):
    with zipfile.ZipFile(dist_dir / "freefloat.ssp") as full, \
            zipfile.ZipFile(variant_archive(dist_dir, variant)) as one:
        names = set(one.namelist())
        assert [n for n in names if n.endswith(".ssd")] == ["SystemStructure.ssd"]
        assert one.read("SystemStructure.ssd") == full.read(f"{variant}.ssd")
        for n in names - {"SystemStructure.ssd"}:
            assert one.read(n) == full.read(n), n
    with SspArchive(variant_archive(dist_dir, variant)) as a:
        spec = read_variant(a)
        used = {c.source for c in spec.components.values()}
        assert {n for n in names if n.endswith(".fmu")} == used


def ecos_rms(path: pathlib.Path, from_capture: bool = False) -> float:
    """RMS position error of the archive's SystemStructure.ssd run in Ecos, .ssv applied; with
    from_capture, from the first point where plant.captured is 1 (DESIGN §17) to the end."""
    import ecospy
    with SspArchive(path) as a:
        spec = read_variant(a)
    with ecos_scratch():  # Ecos leaves its unpacked archive in the temporary directory
        sim = ecospy.EcosSimulation(step_size=STEP, ssp_path=str(path))
        try:
            setters = {"Real": lambda k, v: sim.set_real(k, float(v)),
                       "Integer": lambda k, v: sim.set_integer(k, int(v)),
                       "Enumeration": lambda k, v: sim.set_integer(k, int(v)),
                       "Boolean": lambda k, v: sim.set_bool(k, str(v).lower() in ("true", "1"))}
            for comp in spec.components.values():
                for p in comp.parameters:
                    setters[p.type](f"{comp.name}::{p.name}", p.value)
            assert sim.init(0, None), ecospy.EcosLib.get_last_error()
            n = round(STOP / STEP)
            keys = [f"controller::e_p[{i}]" for i in (1, 2, 3)]
            keys += ["plant::captured"] if from_capture else []
            e = np.empty((n + 1, len(keys)))
            e[0] = [sim.get_real(k) for k in keys]
            for k in range(1, n + 1):
                sim.step(1)
                e[k] = [sim.get_real(key) for key in keys]
            assert abs(sim.get_time() - STOP) < STEP / 2, sim.get_time()
            sim.terminate()
        finally:
            sim.free()
    if from_capture:
        e = e[int(np.argmax(e[:, 3] > 0.5)):, :3]
    return float(np.sqrt((e ** 2).sum(axis=1).mean()))


def rms_from_capture(ssp: pathlib.Path, variant: str) -> float:
    """Our master's RMS position error of the variant from the capture to STOP."""
    from freefloat import simulate
    data = simulate(ssp, variant, stop=STOP, step=STEP, record=["controller.e_p", "plant.captured"],
                    progress=False).data
    k = int(np.argmax(data["plant.captured"] > 0.5))
    e = np.column_stack([data[f"controller.e_p[{i}]"] for i in (1, 2, 3)])[k:]
    return float(np.sqrt((e ** 2).sum(axis=1).mean()))


@pytest.mark.parametrize("variant", VARIANTS)
def test_ecos_runs_the_variant_to_the_lag_it_makes(variant, dist_dir, shared_run):
    # The capture's figure is the RMS from the capture (DESIGN §17): before it the Jacobi
    # masters track the approach's moving reference up to 4.8 mm behind (ours 0.3 mm; first
    # order in the step, docs/capture.md), which over 0-20 s outweighs what follows.
    capture = variant.startswith("Capture")
    if capture:
        ours = rms_from_capture(dist_dir / "freefloat.ssp", variant)
    else:
        ours = shared_run(variant)  # the archive's experiment, the session's shared run
        assert (ours.start, ours.stop, ours.step) == (0.0, STOP, STEP)
        ours = rms_position_error(ours.data)
    left = set(pathlib.Path(tempfile.gettempdir()).glob("ecos_ssp_*"))
    theirs = ecos_rms(variant_archive(dist_dir, variant), from_capture=capture)
    # Ecos unpacked the archive into ecos_scratch, which is gone: nothing new in the temporary
    # directory (every Ecos run of the suite goes through ecos_scratch)
    assert set(pathlib.Path(tempfile.gettempdir()).glob("ecos_ssp_*")) <= left
    print(f"{variant}: ours {ours:.6g} m, Ecos {theirs:.6g} m ({theirs / ours - 1:+.2%})")
    assert abs(theirs - ours) < ECOS_BOUND[variant] * ours, \
        f"{variant}: ours {ours:.6g}, Ecos {theirs:.6g}"


@pytest.mark.parametrize("variant", VARIANTS)
def test_libcosim_runs_the_variant_archive(variant, dist_dir, shared_libcosim):
    one = run_libcosim(variant_archive(dist_dir, variant), "SystemStructure", 1.0, STEP, E_P).data
    # the first second of the session's libcosim run of the full archive (fixed steps: the
    # same points a 1 s run has)
    full = shared_libcosim(variant).data[:len(one)]
    assert len(one) == round(1.0 / STEP) + 1
    for c in E_P:
        np.testing.assert_array_equal(one[c], full[c], err_msg=f"{variant} {c}")
    assert np.abs(np.asarray(one[E_P[0]])).max() > 0, "no motion: nothing was compared"
