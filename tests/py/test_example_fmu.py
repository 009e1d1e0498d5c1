"""examples/controller_c as a user takes it: the folder copied out of the repository, built
with its own CMakeLists.txt and the FMI headers it ships, and run in place of the controller
through the command line."""

from __future__ import annotations

import filecmp
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "controller_c"


def test_the_example_names_nothing_outside_its_folder():
    text = (EXAMPLE / "CMakeLists.txt").read_text()
    assert "../" not in text and "build/cmake" not in text
    assert (EXAMPLE / "README.md").is_file()
    # third_party/fmi2/ is a deliberate copy of the headers the FMUs build with: the same files
    ours = EXAMPLE.parents[1] / "fmu" / "common" / "third_party" / "fmi2"
    names = sorted(p.name for p in (EXAMPLE / "third_party" / "fmi2").iterdir())
    assert names == sorted(p.name for p in ours.iterdir())
    copy = EXAMPLE / "third_party" / "fmi2"
    assert all(filecmp.cmp(copy / n, ours / n, shallow=False) for n in names)


def test_a_copy_outside_the_tree_builds_and_runs(tmp_path: Path, example_fmu: Path,
                                                 freefloat_ssp: Path):
    copy = tmp_path / "joint_pd"
    shutil.copytree(EXAMPLE, copy)
    for cmd in (["cmake", "-S", copy, "-B", copy / "build"], ["cmake", "--build", copy / "build"]):
        r = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, cwd=tmp_path)
        assert r.returncode == 0, r.stdout + r.stderr
    fmu = copy / "build" / "joint_pd.fmu"
    with zipfile.ZipFile(fmu) as a, zipfile.ZipFile(example_fmu) as b:
        assert sorted(a.namelist()) == ["binaries/linux64/joint_pd.so", "modelDescription.xml"]
        assert a.read("modelDescription.xml") == b.read("modelDescription.xml")
    out = tmp_path / "run"
    r = subprocess.run([sys.executable, "-m", "freefloat", "run", freefloat_ssp, "--variant",
                        "none", "--replace", f"controller={fmu}", "--stop", "0.05", "--out",
                        out, "--no-progress"], capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "NoAdaptation.ssd: 50 steps of 0.001 s" in r.stdout
    assert "position RMS error (eq. 28, from trajectory.ref.r - plant.ee.r)" in r.stdout
