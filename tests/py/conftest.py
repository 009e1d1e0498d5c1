"""Shared pytest fixtures: where the repository, the build directory and dist/ are, and the
closed-loop runs of dist/freefloat.ssp that several test files assert on.

`make test` sets FREEFLOAT_BUILD_DIR to the absolute build directory. A test that needs the
build fails (it never skips) when that directory is missing, so a broken set-up cannot pass.

Closed loops run through the product master (freefloat.master.simulate). A 20 s run costs
seconds, so each distinct run is computed once per pytest invocation, by whichever process
(pytest-xdist worker) asks first, and shared with the other workers through a pickle in the
invocation's common temporary directory, under a file lock.
"""

from __future__ import annotations

import fcntl
import hashlib
import os
import pathlib
import pickle
import types
import zipfile
from collections.abc import Callable, Sequence

import pytest

from freefloat.cosim.master import SimulationResult, simulate
from freefloat.report.table4 import RECORD as TABLE4_RECORD
from freefloat.report.table4 import VARIANTS as TABLE4_VARIANTS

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


@pytest.fixture(scope="session")
def freefloat_ssp(dist_dir: pathlib.Path) -> pathlib.Path:
    """dist/freefloat.ssp (must exist)."""
    path = dist_dir / "freefloat.ssp"
    assert path.is_file(), f"{path} missing: run `make build`"
    return path


@pytest.fixture(scope="session")
def ssp(freefloat_ssp: pathlib.Path) -> pathlib.Path:
    """dist/freefloat.ssp, under the short name the closed-loop and study tests use."""
    return freefloat_ssp


@pytest.fixture(scope="session")
def probe_dir(probe_fmu: pathlib.Path) -> pathlib.Path:
    """The probe FMU extracted once per process (fmikit.unzipped; read-only)."""
    from fmikit import unzipped
    return pathlib.Path(unzipped(probe_fmu))


@pytest.fixture(scope="session")
def example_fmu(build_dir: pathlib.Path) -> pathlib.Path:
    """The example controller FMU of docs/own-fmu.md, built into the build dir."""
    path = build_dir / "examples" / "joint_pd.fmu"
    assert path.is_file(), f"{path} missing: run `make build`"
    return path


#: What every shared run records: the Table 4 columns, plus what the closed-loop tests check
#: and what the replay draws with (base pose, joint angles: tests/py/test_view*.py).
SHARED_RECORD = [*TABLE4_RECORD, "controller.cond", "controller.qdd_cmd", "plant.ft.wrench",
                 "plant.base.r", "plant.base.quat", "plant.q"]


class Shared:
    """get(kind, args, compute) -> compute(), once for all workers of this pytest invocation
    for equal (kind, args): the first process to ask computes it and leaves a pickle in the
    invocation's common temporary directory (under a file lock); the others load it."""

    def __init__(self, folder: pathlib.Path):
        self.folder = folder
        self._memo: dict[str, object] = {}

    def get(self, kind: str, args: tuple, compute: Callable[[], object]):
        key = f"{kind}-" + hashlib.sha256(repr(args).encode()).hexdigest()[:16]
        if key not in self._memo:
            self._memo[key] = self._load_or_compute(key, compute)
        return self._memo[key]

    def _load_or_compute(self, key: str, compute: Callable[[], object]):
        path = self.folder / f"{key}.pickle"
        with open(self.folder / f"{key}.lock", "w") as lock:
            fcntl.flock(lock, fcntl.LOCK_EX)  # released when the file closes
            if path.is_file():
                with open(path, "rb") as f:
                    return pickle.load(f)
            result = compute()
            tmp = path.with_suffix(".tmp")
            with open(tmp, "wb") as f:
                pickle.dump(result, f)
            tmp.replace(path)
            return result


@pytest.fixture(scope="session")
def shared(tmp_path_factory) -> Shared:
    """What several tests and workers compute alike, computed once (Shared)."""
    base = tmp_path_factory.getbasetemp()
    # Under pytest-xdist each worker has its own basetemp below the invocation's common one.
    return Shared(base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base)


class SharedRuns:
    """run(variant, stop=..., step=..., overrides=...) -> the SimulationResult of simulate() on
    dist/freefloat.ssp, recording SHARED_RECORD. stop and step None: the archive's
    DefaultExperiment (0 to 20 s) and step (1 ms). Equal arguments give the same run, computed
    once for all workers of this pytest invocation."""

    def __init__(self, ssp: pathlib.Path, shared: Shared):
        self.ssp, self.shared = ssp, shared

    def __call__(self, variant: str, *, stop: float | None = None, step: float | None = None,
                 overrides: Sequence[str] = ()) -> SimulationResult:
        overrides = tuple(overrides)
        return self.shared.get("run", (variant, stop, step, overrides), lambda: simulate(
            self.ssp, variant, stop=stop, step=step, overrides=overrides,
            record=SHARED_RECORD, progress=False))


@pytest.fixture(scope="session")
def shared_run(freefloat_ssp: pathlib.Path, shared: Shared) -> SharedRuns:
    """Closed-loop runs of dist/freefloat.ssp shared by every test and worker (SharedRuns)."""
    return SharedRuns(freefloat_ssp, shared)


#: How long the shared libcosim runs last: the 4 s of tests/py/test_libcosim_interop.py; the
#: one-variant archives' test compares their first second.
LIBCOSIM_STOP, LIBCOSIM_RECORD = 4.0, ["controller.e_p[1]", "controller.e_p[2]",
                                       "controller.e_p[3]"]


@pytest.fixture(scope="session")
def shared_libcosim(freefloat_ssp: pathlib.Path, shared: Shared) -> Callable[[str], object]:
    """shared_libcosim(variant) -> interop.run_libcosim of that variant of dist/freefloat.ssp,
    LIBCOSIM_STOP s at 1 ms recording LIBCOSIM_RECORD, once for the whole invocation
    (libcosim steps a fixed step: a shorter run is this run's first rows)."""
    from interop import run_libcosim

    def run(variant: str):
        return shared.get("libcosim", (variant, LIBCOSIM_STOP), lambda: run_libcosim(
            freefloat_ssp, variant, LIBCOSIM_STOP, 1e-3, LIBCOSIM_RECORD))
    return run


@pytest.fixture(scope="session")
def table4_run(shared_run: SharedRuns) -> Callable[[str], SimulationResult]:
    """table4_run(law) -> the 20 s, 1 ms run of DESIGN §7 for law none, gradient or composite:
    the archive's variant for that law with its bound parameters, as `freefloat table4` runs
    it."""
    def run(law: str) -> SimulationResult:
        return shared_run(TABLE4_VARIANTS[law])
    return run



@pytest.fixture(scope="session")
def ssp_generator():
    """The SSP generator of the package: its table reader and its writer under one name."""
    from freefloat.errors import GenerateError
    from freefloat.sspgen import system, writer
    return types.SimpleNamespace(GenerateError=GenerateError, System=system.System,
                                 load=system.load, read_fmu=system.read_fmu,
                                 sources=writer.sources)


@pytest.fixture(scope="session")
def ssp_fmus(freefloat_ssp: pathlib.Path, tmp_path_factory) -> dict[str, pathlib.Path]:
    """The FMUs inside dist/freefloat.ssp, extracted: name -> path."""
    folder = tmp_path_factory.mktemp("ssp_fmus")
    with zipfile.ZipFile(freefloat_ssp) as z:
        names = [n for n in z.namelist() if n.startswith("resources/") and n.endswith(".fmu")]
        z.extractall(folder, names)
    return {pathlib.Path(n).stem: folder / n for n in names}


@pytest.fixture(scope="session")
def ssp_system(ssp_generator, ssp_fmus):
    """ssp/system.toml resolved against the archive's FMUs (generate.System): what the archive's
    structure must be, derived from the hand-written table and the FMUs' variables."""
    return ssp_generator.load(ROOT / "ssp" / "system.toml", list(ssp_fmus.values()))


def _arm_set(shared: Shared, dist_dir: pathlib.Path, name: str):
    """robotkit.write_arm of `name` into the invocation's common temporary directory, once for
    all workers (Shared): writing a set checks its motion along every amplitude, seconds that
    each pytest-xdist worker running a test of the arm would otherwise spend again. The tests
    read the set's files and never change them (a test that damages one works on a copy)."""
    from robotkit import write_arm
    return shared.get("arm", (name, str(dist_dir)),
                      lambda: write_arm(shared.folder / f"{name}_set", dist_dir, name))


@pytest.fixture(scope="session")
def panda_set(shared, dist_dir):
    """The Panda's FMU set as its row in docs/robots.md (robotkit.write_arm): (out, Written)."""
    return _arm_set(shared, dist_dir, "panda")


@pytest.fixture(scope="session")
def ur5_set(shared, dist_dir):
    """The UR5's FMU set (6 joints) as docs/robots.md's row writes it: (out, Written)."""
    return _arm_set(shared, dist_dir, "ur5")


@pytest.fixture(scope="session")
def dask_scheduler(tmp_path_factory):
    """The address of a `dask scheduler` with two `dask worker` processes (sweepkit.dask_cluster),
    started once per pytest process and shared by the sweep tests that need a cluster and no
    particular one: starting a scheduler and its workers, and each worker's runner process and
    masters, costs more than those tests' runs. A test that kills a worker, or whose sweep is
    killed, has a cluster of its own (this one must stay whole for the next test). The workers
    keep their runners and built masters from one test to the next, as they do from one batch
    to the next within a sweep: the rows compared with serial runs are those of warm runners."""
    from sweepkit import dask_cluster
    with dask_cluster(tmp_path_factory.mktemp("dask")) as (address, _):
        yield address
