"""Every FMU for dist/ builds from its own sources/ (DESIGN §12): the FMU unzipped into an empty
directory, `cmake -S sources -B b && cmake --build b` there, nothing else (the repository is
not on any path: Eigen and CVODE come from sources/third_party; the system has neither on its
default include path). The binary built there exports only fmi2*, needs only glibc, and gives
bit-identical outputs to the shipped linux64 binary on the profile of tests/py/fmurun.py: the
same compiler and flags on the same code compute the same bits, so any difference means the
shipped sources are not the ones the binary was built from.
"""

from __future__ import annotations

import fcntl
import os
import pathlib
import re
import shutil
import subprocess
import xml.etree.ElementTree as ET
import zipfile
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass

import numpy as np
import pytest
from fmurun import profiles, run
from test_win64_wine import dist_names

ROOT = pathlib.Path(__file__).resolve().parents[2]


def build_env() -> dict[str, str]:
    env = dict(os.environ)
    for var in ("CMAKE_PREFIX_PATH", "SUNDIALS_ROOT", "CPATH", "CPLUS_INCLUDE_PATH",
                "C_INCLUDE_PATH", "LIBRARY_PATH"):
        env.pop(var, None)  # nothing but what sources/ has
    return env


@dataclass
class CompilerCache:
    """ccache for the builds, in the cache `make build` uses: the user's CCACHE_DIR when set,
    else ccache's own default directory, with the user's ccache configuration. Every FMU's
    sources/ holds the same FMI runtime and dynamics files, so a session compiles them once
    instead of six times, and a later session (the FMUs' sources unchanged) compiles nothing:
    the six builds drop from minutes to the seconds of CMake, the links and the runs.

    That weakens nothing: a hit needs the same preprocessed text (every header included, so a
    changed file under sources/ misses), the same compiler (its size and modification time)
    and the same options, so ccache hands back the object the compiler would make; the build
    still configures, compiles what misses and links the binary from sources/ alone, and the
    binary is still compared with the shipped one bit for bit on the profiles. The settings
    that would let a hit be looser (sloppiness, the compiler check) are set here to ccache's
    strict defaults whatever the user's configuration says.

    The builds' paths differ from session to session (each in its own temporary directory):
    paths below the session's temporary root are hashed relative to the build directory (the
    same layout in every session, CCACHE_BASEDIR), so the hits of a later session are real.
    The builds take turns (a lock shared by the xdist workers): two builds at once would both
    miss on the files they share, and each build already runs on every core. Without ccache
    the builds simply compile everything."""
    cmake_args: list[str]
    env: dict[str, str]
    lock: pathlib.Path

    @contextmanager
    def turn(self) -> Iterator[None]:
        with open(self.lock, "w") as f:
            fcntl.flock(f, fcntl.LOCK_EX)  # released when the file closes
            yield


def build_sources(unzipped: pathlib.Path, build: pathlib.Path, name: str,
                  compiler_cache: CompilerCache) -> None:
    """Configures and builds an unzipped FMU's sources/ into build, as a user's CMake would
    (Release, every core), through the shared compiler cache; a failure names the FMU and the
    command with the end of its output."""
    with compiler_cache.turn():
        for cmd in (["cmake", "-S", "sources", "-B", str(build), "-DCMAKE_BUILD_TYPE=Release",
                     *compiler_cache.cmake_args],
                    ["cmake", "--build", str(build), "-j", str(os.cpu_count() or 2)]):
            proc = subprocess.run(cmd, cwd=unzipped, capture_output=True, text=True,
                                  env={**build_env(), **compiler_cache.env}, timeout=1200)
            assert proc.returncode == 0, f"{name}: {' '.join(cmd)}:\n{proc.stdout[-3000:]}" \
                                         f"{proc.stderr[-3000:]}"


@pytest.fixture(scope="session")
def compiler_cache(tmp_path_factory) -> CompilerCache:
    root = tmp_path_factory.getbasetemp().parent  # shared by the xdist workers
    lock = root / "sources-build.lock"
    if shutil.which("ccache") is None:
        return CompilerCache([], {}, lock)
    return CompilerCache(
        ["-DCMAKE_C_COMPILER_LAUNCHER=ccache", "-DCMAKE_CXX_COMPILER_LAUNCHER=ccache"],
        {"CCACHE_BASEDIR": str(root), "CCACHE_NOHASHDIR": "1", "CCACHE_SLOPPINESS": "",
         "CCACHE_COMPILERCHECK": "mtime"},
        lock)


@pytest.mark.parametrize("name", dist_names())
def test_sources_build_a_binary_equal_to_the_shipped_one(name, dist_dir, build_dir, tmp_path,
                                                        compiler_cache):
    fmu = dist_dir / f"{name}.fmu"
    with zipfile.ZipFile(fmu) as zf:
        zf.extractall(tmp_path / "fmu")
        md = ET.fromstring(zf.read("modelDescription.xml"))
    unzipped = tmp_path / "fmu"
    listed = [f.get("name") for f in md.iter("File")]
    assert listed, f"{name}: modelDescription.xml has no <SourceFiles>"
    for f in listed:
        assert (unzipped / "sources" / f).is_file(), f"{name}: <SourceFiles> names missing {f}"
    cmake_text = (unzipped / "sources" / "CMakeLists.txt").read_text()
    assert str(ROOT) not in cmake_text, "sources/CMakeLists.txt refers to the repository"
    for folder in ("third_party/eigen",) + (("third_party/cvode",) if name == "plant" else ()):
        licences = list((unzipped / "sources" / folder).glob("[A-Z]*")) + \
            list((unzipped / "sources" / folder).glob("copyright"))
        assert licences, f"{name}: no licence file in sources/{folder}"

    build = tmp_path / "b"
    build_sources(unzipped, build, name, compiler_cache)
    built = build / "binaries" / "linux64" / f"{name}.so"
    assert built.is_file(), f"{name}: the sources build made no {built}"

    needed = set(re.findall(r"\(NEEDED\)\s+Shared library: \[(.+?)\]", subprocess.run(
        ["readelf", "-d", str(built)], capture_output=True, text=True, check=True).stdout))
    assert needed <= {"libc.so.6", "libm.so.6", "ld-linux-x86-64.so.2"}, needed
    symbols = subprocess.run(["nm", "-D", "--defined-only", str(built)], capture_output=True,
                             text=True, check=True).stdout.split()[2::3]
    assert symbols and all(s.startswith("fmi2") for s in symbols), symbols[:10]

    runner = [str(build_dir / "tests" / "fmu_runner" / "fmu_runner")]
    shipped = unzipped / "binaries" / "linux64" / f"{name}.so"
    for p in profiles(fmu, dist_dir / "freefloat.ssp"):
        profile = p.write(tmp_path / f"{p.name}.txt")
        a = run(runner, shipped, profile, tmp_path / f"{p.name}.shipped").outputs
        b = run(runner, built, profile, tmp_path / f"{p.name}.built").outputs
        assert a.shape == b.shape and np.isfinite(a).all(), p.name
        differ = np.argwhere(a != b)
        assert differ.size == 0, (f"{p.name}: {p.output_names[differ[0][1]]} differs at row "
                                  f"{differ[0][0]}: built {b[tuple(differ[0])]!r} vs shipped "
                                  f"{a[tuple(differ[0])]!r}")
    shutil.rmtree(build)
