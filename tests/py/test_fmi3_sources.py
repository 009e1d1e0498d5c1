"""Every FMI 3.0 FMU builds from its own sources/ (DESIGN §12, §19), as the FMI 2.0 ones do
(tests/py/test_fmu_sources.py, whose compiler cache it shares): the FMU unzipped into an empty
directory, `cmake -S sources -B b && cmake --build b`, nothing else. sources/buildDescription.xml
names files that are there; the binary lands in binaries/x86_64-linux, exports only fmi3*,
and, put in place of the shipped one, gives bit-identical outputs (the same compiler and flags
on the same code compute the same bits)."""

from __future__ import annotations

import shutil
import subprocess
import xml.etree.ElementTree as ET
import zipfile

import numpy as np
import pytest
from fmpy import simulate_fmu
from test_fmu_sources import build_sources, compiler_cache  # noqa: F401 (a fixture)

NAMES = ["adaptation", "controller", "controller_gj", "plant", "sensor", "trajectory"]


@pytest.mark.parametrize("name", NAMES)
def test_fmi3_sources_build_a_binary_equal_to_the_shipped_one(name, dist_dir, tmp_path,
                                                             compiler_cache):  # noqa: F811
    fmu = dist_dir / "fmi3" / f"{name}.fmu"
    unzipped = tmp_path / "fmu"
    with zipfile.ZipFile(fmu) as zf:
        zf.extractall(unzipped)
    build_description = ET.parse(unzipped / "sources" / "buildDescription.xml").getroot()
    listed = [f.get("name") for f in build_description.iter("SourceFile")]
    assert any(n.endswith("fmi3Functions.cpp") for n in listed), listed
    for f in listed:
        assert (unzipped / "sources" / f).is_file(), f"{name}: buildDescription names missing {f}"
    for d in build_description.iter("IncludeDirectory"):
        assert (unzipped / "sources" / d.get("name")).is_dir(), d.get("name")
    build = tmp_path / "b"
    build_sources(unzipped, build, name, compiler_cache)
    built = build / "binaries" / "x86_64-linux" / f"{name}.so"
    assert built.is_file(), f"{name}: the sources build made no {built}"
    symbols = subprocess.run(["nm", "-D", "--defined-only", str(built)], capture_output=True,
                             text=True, check=True).stdout.split()[2::3]
    assert symbols and all(s.startswith("fmi3") for s in symbols), symbols[:10]
    shipped = simulate_fmu(str(unzipped), stop_time=0.2, output_interval=0.01)
    shutil.copyfile(built, unzipped / "binaries" / "x86_64-linux" / f"{name}.so")
    rebuilt = simulate_fmu(str(unzipped), stop_time=0.2, output_interval=0.01)
    for column in shipped.dtype.names:
        np.testing.assert_array_equal(rebuilt[column], shipped[column], err_msg=column)
    shutil.rmtree(build)
