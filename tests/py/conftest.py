"""Shared pytest fixtures: where the repository, the build directory and dist/ are.

`make test` sets FREEFLOAT_BUILD_DIR to the absolute build directory. A test that needs the
build fails (it never skips) when that directory is missing, so a broken set-up cannot pass.
"""

from __future__ import annotations

import os
import pathlib
from collections.abc import Callable

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def repo_root() -> pathlib.Path:
    """The repository's top directory."""
    return ROOT


@pytest.fixture(scope="session")
def build_dir() -> pathlib.Path:
    """The CMake build directory named by FREEFLOAT_BUILD_DIR (must exist)."""
    value = os.environ.get("FREEFLOAT_BUILD_DIR")
    if not value:
        pytest.fail("FREEFLOAT_BUILD_DIR is not set: run the tests with `make test`, or set it "
                    "to the absolute CMake build directory")
    path = pathlib.Path(value)
    if not path.is_dir():
        pytest.fail(f"FREEFLOAT_BUILD_DIR={value} is not a directory: build first (make build)")
    return path


@pytest.fixture(scope="session")
def dist_dir() -> pathlib.Path:
    """Where `make build` puts the FMUs and the SSP (FREEFLOAT_DIST_DIR overrides)."""
    return pathlib.Path(os.environ.get("FREEFLOAT_DIST_DIR", ROOT / "dist"))


@pytest.fixture(scope="session")
def dist_fmu(dist_dir: pathlib.Path) -> Callable[[str], pathlib.Path]:
    """dist_fmu(name) -> dist/<name>.fmu, asserting that it was built."""
    def find(name: str) -> pathlib.Path:
        path = dist_dir / f"{name}.fmu"
        assert path.is_file(), f"{path} missing: run `make build`"
        return path
    return find


@pytest.fixture(scope="session")
def plant_fmu(dist_fmu) -> pathlib.Path:
    """dist/plant.fmu (must exist)."""
    return dist_fmu("plant")


@pytest.fixture(scope="session")
def probe_fmu(build_dir: pathlib.Path) -> pathlib.Path:
    """Path of the layer's probe FMU (tests/cpp/fmi_probe), built into the build dir, not dist/."""
    path = build_dir / "fmus" / "fmi_probe.fmu"
    assert path.is_file(), f"{path} missing: build the probe FMU (make build)"
    return path
