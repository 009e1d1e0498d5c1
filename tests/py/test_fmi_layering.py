"""fmu/common, the generic FMI layer, depends on nothing robot-specific: its sources include
only the standard library, the FMI headers and its own files, and its CMake targets link
nothing of the project but each other. Robot-specific FMI helpers live in fmu/robot_fmi; the
probe FMU (tests/cpp/fmi_probe), built on FreeFloat::fmi alone, shows that the layer suffices
for an FMU."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
COMMON = ROOT / "fmu" / "common"
INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]([^>"]+)[>"]', re.M)


def test_the_layer_includes_only_itself_the_fmi_headers_and_the_standard_library():
    own = {p.name for p in (COMMON / "src").iterdir()} | {
        p.relative_to(COMMON / "include").as_posix()
        for p in (COMMON / "include").rglob("*.hpp")}
    fmi = {p.name for version in ("fmi2", "fmi3")
           for p in (COMMON / "third_party" / version).iterdir()}
    checked = 0
    for src in [*COMMON.glob("src/*.[ch]pp"), *COMMON.glob("include/**/*.hpp")]:
        for inc in INCLUDE.findall(src.read_text()):
            checked += 1
            if inc in own or inc in fmi:
                continue
            # the standard library: <vector>, <cstdio>, ... (no folder, no extension)
            assert "/" not in inc and "." not in inc, f"{src.relative_to(ROOT)} includes {inc}"
    assert checked > 20


def test_the_layer_links_no_other_part():
    text = (COMMON / "CMakeLists.txt").read_text()
    linked = set()
    for args in re.findall(r"target_link_libraries\(([^)]*)\)", text):
        linked |= set(args.split()[1:]) - {"PUBLIC", "PRIVATE", "INTERFACE"}
    assert linked <= {"freefloat_fmi", "FreeFloat::fmi"}, linked
    probe = (ROOT / "tests" / "cpp" / "fmi_probe" / "CMakeLists.txt").read_text()
    assert "robot_fmi" not in probe and "dynamics" not in probe
