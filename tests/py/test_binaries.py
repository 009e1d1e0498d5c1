"""Every FMU binary is portable and exports the FMI functions only (DESIGN §9): the probe FMU
always, and each FMU the build makes for dist/ (listed in <build>/fmus/manifest.txt, so a
missing one fails). For each: `readelf -d` NEEDED lists only glibc's libc, libm and
the loader; `nm -D --defined-only` lists only fmi2* symbols and all co-simulation functions;
its modelDescription.xml passes fmpy's validation and its GUID is the one the binary accepts."""

from __future__ import annotations

import os
import pathlib
import re
import subprocess
import zipfile

import pytest
from fmikit import Probe, extract_fmu, validation_problems
from fmpy import read_model_description

ROOT = pathlib.Path(__file__).resolve().parents[2]
DIST = pathlib.Path(os.environ.get("FREEFLOAT_DIST_DIR", ROOT / "dist"))
ALLOWED_NEEDED = {"libc.so.6", "libm.so.6", "ld-linux-x86-64.so.2"}
# Windows system DLLs (present on every Windows): what a static MinGW-w64 build may import.
ALLOWED_IMPORTS = {"kernel32.dll", "msvcrt.dll", "user32.dll", "advapi32.dll", "ntdll.dll"}
OBJDUMP_PE = "x86_64-w64-mingw32-objdump"
REQUIRED = {  # FMI 2.0 common and co-simulation functions
    "fmi2GetTypesPlatform", "fmi2GetVersion", "fmi2SetDebugLogging", "fmi2Instantiate",
    "fmi2FreeInstance", "fmi2SetupExperiment", "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode", "fmi2Terminate", "fmi2Reset", "fmi2GetReal",
    "fmi2GetInteger", "fmi2GetBoolean", "fmi2GetString", "fmi2SetReal", "fmi2SetInteger",
    "fmi2SetBoolean", "fmi2SetString", "fmi2GetFMUstate", "fmi2SetFMUstate",
    "fmi2FreeFMUstate", "fmi2SerializedFMUstateSize", "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate", "fmi2GetDirectionalDerivative", "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives", "fmi2DoStep", "fmi2CancelStep", "fmi2GetStatus",
    "fmi2GetRealStatus", "fmi2GetIntegerStatus", "fmi2GetBooleanStatus", "fmi2GetStringStatus",
}


def manifest(build_dir: pathlib.Path) -> list[tuple[str, str, pathlib.Path]]:
    """(name, "dist" or "test", .fmu path) for every FMU the configured build makes."""
    path = build_dir / "fmus" / "manifest.txt"
    assert path.is_file(), f"{path} is missing: configure and build first (make build)"
    rows = [line.split(" ", 2) for line in path.read_text().splitlines() if line.strip()]
    return [(name, kind, pathlib.Path(fmu)) for name, kind, fmu in rows]


def candidate_ids() -> list[str]:
    """Names for parametrization at collection time: the manifest of the build, else the
    probe plus whatever dist/ holds."""
    build = os.environ.get("FREEFLOAT_BUILD_DIR")
    if build and (pathlib.Path(build) / "fmus" / "manifest.txt").is_file():
        return [name for name, _, _ in manifest(pathlib.Path(build))]
    return ["fmi_probe"] + sorted(p.stem for p in DIST.glob("*.fmu"))


ARCHIVE: dict[pathlib.Path, pathlib.Path] = {}  # extracted directory -> its .fmu


@pytest.fixture(scope="module", params=candidate_ids())
def unzipped(request, build_dir, tmp_path_factory) -> pathlib.Path:
    where = {name: fmu for name, _, fmu in manifest(build_dir)}
    directory = extract_fmu(where[request.param], tmp_path_factory.mktemp(request.param))
    ARCHIVE[directory] = where[request.param]
    return directory


def test_every_configured_fmu_was_built(build_dir):
    rows = manifest(build_dir)
    assert ("fmi_probe", "test") in {(n, k) for n, k, _ in rows}
    for name, kind, fmu in rows:
        assert fmu.is_file(), f"{name}: {fmu} was not built"
        if kind == "dist":
            assert fmu.parent.resolve() == DIST.resolve(), f"{name} is not in {DIST}"
        with zipfile.ZipFile(fmu) as zf:
            names = set(zf.namelist())
        assert {"modelDescription.xml", "documentation/index.html",
                f"binaries/linux64/{name}.so"} <= names, fmu


def shared_objects(unzipped: pathlib.Path) -> list[pathlib.Path]:
    found = sorted((unzipped / "binaries").rglob("*.so"))
    identifier = read_model_description(str(unzipped)).coSimulation.modelIdentifier
    assert unzipped / "binaries" / "linux64" / f"{identifier}.so" in found
    return found


def test_needs_only_glibc(unzipped):
    for so in shared_objects(unzipped):
        out = subprocess.run(["readelf", "-d", str(so)], capture_output=True, text=True,
                             check=True).stdout
        needed = set(re.findall(r"\(NEEDED\)\s+Shared library: \[(.+?)\]", out))
        assert needed, f"readelf found no NEEDED entries in {so}: is it dynamic?"
        assert needed <= ALLOWED_NEEDED, f"{so.name} needs {sorted(needed - ALLOWED_NEEDED)}"


def test_exports_only_fmi2_functions(unzipped):
    for so in shared_objects(unzipped):
        out = subprocess.run(["nm", "-D", "--defined-only", str(so)], capture_output=True,
                             text=True, check=True).stdout
        symbols = {line.split()[-1] for line in out.splitlines() if line.strip()}
        assert symbols, f"nm found no exported symbols in {so}"
        foreign = sorted(s for s in symbols if not s.startswith("fmi2"))
        assert not foreign, f"{so.name} exports {foreign[:10]}"
        assert REQUIRED <= symbols, f"{so.name} lacks {sorted(REQUIRED - symbols)}"


def dll_of(unzipped: pathlib.Path) -> pathlib.Path | None:
    """binaries/win64/<id>.dll, which every FMU for dist/ has (DESIGN §12); None for the probe,
    the layer's test FMU, which the cross build leaves out."""
    identifier = read_model_description(str(unzipped)).coSimulation.modelIdentifier
    dll = unzipped / "binaries" / "win64" / f"{identifier}.dll"
    if identifier == "fmi_probe":
        assert not dll.exists(), "the probe is built for linux64 only"
        return None
    assert dll.is_file(), f"{unzipped.name}: no binaries/win64/{identifier}.dll"
    return dll


def pe_table(dll: pathlib.Path) -> tuple[set[str], set[str]]:
    """(imported DLL names, exported symbol names) from `objdump -p`."""
    out = subprocess.run([OBJDUMP_PE, "-p", str(dll)], capture_output=True, text=True,
                         check=True).stdout
    imports = {m.lower() for m in re.findall(r"DLL Name: (\S+)", out)}
    table = out.split("[Ordinal/Name Pointer] Table", 1)
    assert len(table) == 2, f"{dll.name} has no export table"
    exports = set(re.findall(r"^\s*\[\s*\d+\]\s+(\S+)\s*$", table[1].split("\n\n")[0],
                             re.MULTILINE))
    return imports, exports


def test_win64_imports_only_system_dlls_and_exports_only_fmi2(unzipped):
    dll = dll_of(unzipped)
    if dll is None:
        return
    imports, exports = pe_table(dll)
    assert "kernel32.dll" in imports, f"{dll.name}: objdump found no imports: {imports}"
    assert imports <= ALLOWED_IMPORTS, f"{dll.name} imports {sorted(imports - ALLOWED_IMPORTS)}"
    foreign = sorted(s for s in exports if not s.startswith("fmi2"))
    assert not foreign, f"{dll.name} exports {foreign[:10]}"
    assert REQUIRED <= exports, f"{dll.name} lacks {sorted(REQUIRED - exports)}"


def test_model_description_validates_and_matches_the_binary(unzipped):
    # what `fmpy validate` runs on the archive, in this process (an interpreter per FMU costs
    # more than it) and once per process (the FMU's own test file asks too)
    assert validation_problems(ARCHIVE[unzipped]) == []
    p = Probe(unzipped, "guid_check")  # instantiation checks the XML's GUID against the binary
    try:
        assert p.c is not None and p.log.records == []
    finally:
        p.free()
