"""The x86_64-windows binary of every FMI 3.0 FMU (dist/fmi3/, DESIGN §19) runs under Wine and
gives the outputs of its x86_64-linux binary on the same input profile (tests/py/fmurun3.py: the
profile of test_win64_wine.py carried over to the FMI 3.0 variables; the plant once per
actuation mode). Both run under tests/fmu_runner's fmu_runner3, built natively and with
MinGW-w64, which also checks the FMI 3.0 state machine, the FMU state serialization round trip
and fmi3Reset (bit-identical replays); no warning is logged.

The tolerances are test_win64_wine.py's, for the same reason (the C runtime's sin, cos, ...
differ in the last bit between msvcrt and glibc; CVODE's step selection can then diverge in
the plant's torque and servo modes): the FMI 3.0 binary is the same model code as the FMI 2.0
one, only the layer that maps the value references differs. That the layer changes nothing is
asserted first: natively, the FMI 3.0 binary's outputs equal the FMI 2.0 binary's bit for bit
on the same profile (fmu_runner against fmu_runner3).
"""

from __future__ import annotations

import numpy as np
import pytest
from fmi3kit import extract_to, fmi3_manifest
from fmikit import extract_fmu
from fmurun import WINE, run, windows_path, wine_env
from fmurun3 import profiles3
from robotkit import SHIPPED
from test_win64_wine import DEFAULT_TOLERANCE, TOLERANCE, dist_names


@pytest.fixture(scope="module")
def runners(build_dir) -> tuple[list[str], list[str], list[str], dict[str, str]]:
    native2 = build_dir / "tests" / "fmu_runner" / "fmu_runner"
    native3 = build_dir / "tests" / "fmu_runner" / "fmu_runner3"
    exe = build_dir / "win64" / "tests" / "fmu_runner" / "fmu_runner3.exe"
    assert native2.is_file() and native3.is_file() and exe.is_file(), \
        "the harness was not built (make build)"
    return [str(native2)], [str(native3)], [WINE, str(exe)], wine_env(build_dir)


def fmi2_order(names3: list[str], names2: list[str]) -> list[int]:
    """The columns of the FMI 3.0 outputs in the order of the FMI 2.0 outputs."""
    where = {n: j for j, n in enumerate(names3)}
    return [where[n] for n in names2]


@pytest.mark.parametrize("name", dist_names())
def test_fmi3_win64_binary_under_wine_equals_x86_64_linux(name, runners, build_dir, dist_dir,
                                                          tmp_path):
    native2, native3, wine, env = runners
    fmu3 = fmi3_manifest(build_dir)[name]
    unzipped2 = extract_fmu(dist_dir / f"{name}.fmu", tmp_path / "fmu2")
    unzipped3 = extract_to(fmu3, tmp_path / "fmu3")
    so2 = unzipped2 / "binaries" / "linux64" / f"{name}.so"
    so = unzipped3 / "binaries" / "x86_64-linux" / f"{name}.so"
    dll = unzipped3 / "binaries" / "x86_64-windows" / f"{name}.dll"
    assert dll.is_file(), f"{fmu3} has no x86_64-windows binary"
    for p2, p in profiles3(dist_dir / f"{name}.fmu", fmu3, dist_dir / "freefloat.ssp"):
        fmi2 = run(native2, so2, p2.write(tmp_path / f"{p.name}.fmi2.txt"),
                   tmp_path / f"{p.name}.fmi2.out")
        profile = p.write(tmp_path / f"{p.name}.txt")
        lin = run(native3, so, profile, tmp_path / f"{p.name}.linux")
        win = run(wine, dll, profile, tmp_path / f"{p.name}.windows", env, wine=True)
        for r, where in ((lin, "x86_64-linux"), (win, "x86_64-windows under Wine")):
            assert "state machine, serialize, reset: ok" in r.stdout, f"{p.name} {where}"
            assert r.stdout.strip().endswith("warnings 0"), f"{p.name} {where}: {r.stderr}"
        a, b = lin.outputs, win.outputs
        assert a.shape == b.shape == (len(p.rows) + 1, len(p.output_names))
        assert np.isfinite(a).all() and np.isfinite(b).all(), p.name
        # The FMI 3.0 layer on the FMI 2.0 form's model code: bit for bit (tolerance 0).
        np.testing.assert_array_equal(a[:, fmi2_order(p.output_names, p2.output_names)],
                                      fmi2.outputs, err_msg=f"{p.name}: FMI 3.0 vs FMI 2.0")
        scale = np.maximum(np.abs(a).max(axis=0), 1e-300)
        err = np.abs(a - b) / scale
        k, j = np.unravel_index(np.argmax(err), err.shape)
        tol = TOLERANCE.get(p.name, DEFAULT_TOLERANCE)
        assert err.max() <= tol, (f"{p.name}: {p.output_names[j]} at row {k}: Windows "
                                  f"{b[k, j]!r} vs Linux {a[k, j]!r} ({err.max():.3g} > {tol:g})")


@pytest.fixture(params=["panda", "ur5"])
def arm_fmi3_plant(request, shared, dist_dir):
    """(name, the FMI 2.0 set's folder, the FMI 3.0 set's plant.fmu) of a shipped arm
    (test_robot_fmi3.py's sets)."""
    from test_robot_fmi3 import write_arm3
    name = request.param
    out2, _ = request.getfixturevalue(f"{name}_set")
    out3, _ = shared.get("arm3", (name, str(dist_dir)),
                         lambda: write_arm3(shared.folder / f"{name}_set3", dist_dir, name))
    return name, out2, out3 / "plant.fmu"


def test_arm_fmi3_plant_win64_under_wine_reads_its_resource(arm_fmi3_plant, runners, tmp_path):
    """The x86_64-windows binary of a robot's FMI 3.0 plant (`freefloat fmus --fmi 3`) finds
    resources/parameters.txt from a Windows resourcePath (Z:\\...\\resources\\), builds the table
    of its joint count, and runs the arm as the x86_64-linux binary does (the acceleration-mode
    profile; the tolerance of test_win64_wine.py's plant in that mode)."""
    _, native3, wine, env = runners
    name, out2, fmu3 = arm_fmi3_plant
    unzipped = extract_to(fmu3, tmp_path / "fmu")
    _, p = profiles3(out2 / "plant.fmu", fmu3, out2 / "freefloat.ssp")[0]
    assert p.name == "plant-acceleration", p.name
    resources = (unzipped / "resources").resolve()
    p.resources = f"{resources}/"
    lin_profile = p.write(tmp_path / "linux.txt")
    p.resources = windows_path(resources) + "\\"
    win_profile = p.write(tmp_path / "win.txt")
    so = unzipped / "binaries" / "x86_64-linux" / "plant.so"
    dll = unzipped / "binaries" / "x86_64-windows" / "plant.dll"
    lin = run(native3, so, lin_profile, tmp_path / "out.linux")
    win = run(wine, dll, win_profile, tmp_path / "out.windows", env, wine=True)
    for r in (lin, win):
        assert r.stdout.strip().endswith("warnings 0"), r.stderr
    # the robot's plant (its token holds the file: without it, no instance): n joints
    assert sum(n.startswith("q[") for n in p.output_names) == SHIPPED[name][2]
    scale = np.maximum(np.abs(lin.outputs).max(axis=0), 1e-300)
    assert (np.abs(lin.outputs - win.outputs) / scale).max() <= DEFAULT_TOLERANCE
