"""Running the same archive in other masters, for comparison: OSP libcosim and fmpy's own
`simulate_ssp`. A helper of the tests and of the benchmarks (bench/ puts tests/py on its
path), not of the runtime package (it uses libcosimpy's internal C bindings). Both step
Jacobi: every FMU steps with the inputs of the previous communication point, so each
direct-feedthrough path (controller -> plant command) is one step late compared with our
Gauss–Seidel master.

What fmpy 0.3.32's `simulate_ssp` does not do (FMPY_GAPS), and how `run_simulate_ssp` makes
it run at all: it starts every connector at 0.0 and feeds that to the inputs of the first
step, without propagating initial outputs; the controller rejects the zero quaternion
that results. With prime=True the connectors start at the values of our master's
initialization instead; nothing else of fmpy's algorithm is changed.
"""

from __future__ import annotations

import ctypes
import os
import shutil
import tempfile
import time
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator, Sequence

import numpy as np

from freefloat.cosim.loading.archive import SspArchive
from freefloat.errors import FreeFloatError

FMPY_GAPS = [
    "reads SystemStructure.ssd only (no variants)",
    "ignores ParameterBindings (.ssv sets and inline values): FMU defaults are used",
    "ignores connection LinearTransformations (looks for them in the wrong namespace)",
    "ignores units (connector types are not read)",
    "ignores DefaultExperiment (stop time 1 s, step stop/100 unless given)",
    "starts every connector at 0.0: the first step sees zero inputs, no initial propagation",
    "fails on an input connector without a connection, or gives it the source of the "
    "input connector before it",
    "steps Jacobi, with one ctypes call per variable per step",
    "accumulates time as t += h",
]


def started_slave(unzipdir: str, name: str):
    """One FMU instance through fmpy's FMU2Slave, initialized at t = 0 with its defaults (no
    stop time): the set-up of the benchmarks that drive a single FMU by hand. Returns the slave
    and its model description."""
    from fmpy import read_model_description
    from fmpy.fmi2 import FMU2Slave
    md = read_model_description(unzipdir)
    slave = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
    slave.instantiate()
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    return slave, md


@contextmanager
def ecos_scratch() -> Iterator[Path]:
    """Where Ecos may unpack archives: Ecos (ecospy 0.7) extracts an SSP into
    ecos_ssp_<uuid> under the temporary directory and leaves it there after free() (10-15 MB a
    run); with TMPDIR pointing into a directory of ours for the block, that directory goes with
    it. Not for concurrent use from threads (TMPDIR is the process's)."""
    scratch = Path(tempfile.mkdtemp(prefix="freefloat-ecos-"))
    before = os.environ.get("TMPDIR")
    os.environ["TMPDIR"] = str(scratch)
    try:
        yield scratch
    finally:
        if before is None:
            del os.environ["TMPDIR"]
        else:
            os.environ["TMPDIR"] = before
        shutil.rmtree(scratch, ignore_errors=True)


@dataclass
class ForeignRun:
    data: np.ndarray      # structured: time, then 'component.variable'
    wall_time: float      # seconds in the stepping loop
    steps: int


def _stack(times: np.ndarray, cols: dict[str, np.ndarray]) -> np.ndarray:
    dtype = np.dtype([("time", np.float64)] + [(c, np.float64) for c in cols])
    out = np.empty(len(times), dtype=dtype)
    out["time"] = times
    for c, v in cols.items():
        out[c] = v
    return out


def _libcosim_samples(obs, slave: int, vr: int, count: int) -> tuple[np.ndarray, np.ndarray]:
    """All samples of one variable. libcosimpy 0.0.6 trims its sample list by counting step
    numbers equal to 0, which drops a real sample; the C function is called directly."""
    from libcosimpy._internal import libcosimc, wrap_function
    from libcosimpy.CosimObserver import CosimObserver
    get = wrap_function(lib=libcosimc(), funcname="cosim_observer_slave_get_real_samples",
                        argtypes=[ctypes.POINTER(CosimObserver), ctypes.c_int, ctypes.c_uint32,
                                  ctypes.c_int64, ctypes.c_size_t,
                                  ctypes.c_double * count, ctypes.c_int64 * count,
                                  ctypes.c_int64 * count], restype=ctypes.c_int64)
    values, steps, times = (ctypes.c_double * count)(), (ctypes.c_int64 * count)(), \
        (ctypes.c_int64 * count)()
    n = get(obs.ptr(), slave, vr, 0, count, values, steps, times)
    if n < 0:
        raise FreeFloatError(f"libcosim: no samples for variable reference {vr} of slave {slave}")
    return np.array(times[:n], dtype=np.float64) * 1e-9, np.array(values[:n])


def run_libcosim(ssp: str | Path, variant: str, stop: float, step: float,
                 record: Sequence[str], scenario: str | Path | None = None) -> ForeignRun:
    """Runs one .ssd of the archive in OSP libcosim (fixed step, Jacobi) and returns the
    recorded 'component.variable' Real outputs at every communication point, t = 0 included.

    libcosim reads the SSD itself (its ParameterBindings: only the first one per component
    enters its default parameter set; LinearTransformations; no unit checks). scenario: an
    OSP scenario file, run by libcosim's scenario manager from the start."""
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    log_output_level(CosimLogLevel.ERROR)
    n = round(stop / step)
    with SspArchive(ssp, write_fmus=True) as archive:  # libcosim reads the FMU files
        name = variant if variant.endswith(".ssd") else variant + ".ssd"
        ssd = archive.file(name, f"libcosim: variant '{variant}'")
        ex = CosimExecution.from_ssp_file(str(ssd), step_size=round(step * 1e9))
        obs = CosimObserver.create_time_series(buffer_size=n + 2)
        ex.add_observer(obs)
        manager = None
        if scenario is not None:
            from libcosimpy.CosimManipulator import CosimManipulator
            manager = CosimManipulator.create_scenario_manager()
            if not (ex.add_manipulator(manager) and ex.load_scenario(manager, str(scenario))):
                from libcosimpy._internal import get_last_error_message
                raise FreeFloatError(f"libcosim: scenario {scenario}: "
                                     f"{get_last_error_message()}")
        refs = {}
        for full in record:
            comp, _, var = full.partition(".")
            idx = ex.slave_index_from_instance_name(comp)
            vrs = {v.name.decode(): v.reference for v in ex.slave_variables(idx)}
            refs[full] = (idx, vrs[var])
            obs.start_time_series(idx, vrs[var], CosimVariableType.REAL)
        begin = time.perf_counter()
        if not ex.simulate_until(round(n * step * 1e9)):
            from libcosimpy._internal import get_last_error_message
            raise FreeFloatError(f"libcosim failed on {name}: {get_last_error_message()}")
        wall = time.perf_counter() - begin
        cols, times = {}, None
        for full, (idx, vr) in refs.items():
            times, cols[full] = _libcosim_samples(obs, idx, vr, n + 2)
        del ex, obs, manager
    return ForeignRun(_stack(times, cols), wall, n)


@contextmanager
def _primed(start_values: dict[str, float]) -> Iterator[None]:
    """Makes fmpy's simulate_ssp start each connector at start_values['component.connector']
    instead of 0.0 (its only initial value), by patching the read_ssd it calls."""
    import fmpy.ssp.simulation as sim
    from fmpy.ssp.ssd import find_connectors

    original = sim.read_ssd

    def read_ssd(filename, validate=True):
        ssd = original(filename, validate)
        for c in find_connectors(ssd.system):
            key = f"{c.parent.name}.{c.name}"
            if key in start_values:
                c.__class__ = _first_assignment_kept(type(c))
                c.value = start_values[key]
        return ssd

    sim.read_ssd = read_ssd
    try:
        yield
    finally:
        sim.read_ssd = original


def _first_assignment_kept(base: type) -> type:
    """A subclass whose `value` keeps the primed value when simulate_ssp zeroes it once."""
    class Kept(base):
        @property
        def value(self):
            return self._value

        @value.setter
        def value(self, v):
            if getattr(self, "_primed", False) and not getattr(self, "_zeroed", False):
                self._zeroed = True  # simulate_ssp's `connector.value = 0.0`: ignore it
                return
            self._value = v
            self._primed = True
    return Kept


def reset_fmpy_logger() -> None:
    """Re-arms fmpy's default FMU callbacks before simulate_ssp uses them.

    fmpy's native logger proxy (which formats printf-style messages) keeps the Python logger
    it forwards to in one process-wide slot, and every `addLoggerProxy` call (fmpy's
    simulate_fmu with a custom logger does one) overwrites it. Once that logger is freed, the
    next FMU message through fmpy's default callbacks crashes the process. This restores the
    state fmpy's import leaves: the default callbacks, with a logger that lives as long as
    the module."""
    import fmpy.fmi2 as fmi2
    from fmpy.fmi1 import printLogMessage
    from fmpy.logging import addLoggerProxy
    fmi2.defaultCallbacks.logger = fmi2.fmi2CallbackLoggerTYPE(printLogMessage)
    addLoggerProxy(ctypes.byref(fmi2.defaultCallbacks))


def run_simulate_ssp(ssp: str | Path, stop: float, step: float, record: Sequence[str],
                     prime: dict[str, float] | None = None) -> ForeignRun:
    """fmpy's simulate_ssp on the archive's SystemStructure.ssd; prime: start values of the
    connectors ('component.connector' -> value), see the module docstring."""
    from fmpy.ssp.simulation import simulate_ssp
    reset_fmpy_logger()
    begin = time.perf_counter()
    if prime is None:
        r = simulate_ssp(str(ssp), stop_time=stop, step_size=step)
    else:
        with _primed(prime):
            r = simulate_ssp(str(ssp), stop_time=stop, step_size=step)
    wall = time.perf_counter() - begin
    # fmpy names columns by connector path; its time column is the time *before* each step
    # and each row holds the outputs *after* it.
    cols = {full: np.asarray(r[_fmpy_column(r, full)]) for full in record}
    return ForeignRun(_stack(np.asarray(r["time"]) + step, cols), wall, len(r))


def _fmpy_column(r: np.ndarray, full: str) -> str:
    for name in r.dtype.names:
        if name == full or name.endswith("." + full):
            return name
    raise FreeFloatError(f"simulate_ssp result has no column for '{full}'")


def initial_values(ssp: str | Path, step: float) -> dict[str, float]:
    """'component.connector' -> value at the start time, for every output and connected input
    of SystemStructure.ssd, from our master's initialization (one step run)."""
    from freefloat.cosim.master import Master
    with Master(ssp) as m:
        r = m.run(stop=m.spec.start_time + step, step=step)
        row = {n: float(r.data[n][0]) for n in r.data.dtype.names if n != "time"}
        for t in m.system.transfers:
            row[f"{t.dst[0]}.{t.dst[1]}"] = t.factor * row[f"{t.src[0]}.{t.src[1]}"] + t.offset
    return row
