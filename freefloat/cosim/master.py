"""The co-simulation master of DESIGN §8, on fmpy's FMU2Slave.

One run: the archive loaded as a pipeline of five stages (loading/pipeline.py: open safely,
read the system description, bind components and units, schedule, allocate), then the FMUs
instantiated, initialized and stepped (stepping/loop.py), changes applied between steps
(changes/modifiers.py; a scenario, changes/scenario.py, is a list of them at given times), the
record kept in a bounded buffer and, for a streamed run, written to its files as it goes
(recording/recorder.py), and the result collected (recording/result.py; recording/resultfile.py
reads a streamed run's files).

The run can be driven step by step (initialize, step_until, get/set/bias/reset between steps,
result); `run` and `simulate` are that with no change between the first and the last step.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Mapping, Sequence

import freefloat
from freefloat.cosim.access import BetweenSteps
from freefloat.cosim.changes.modifiers import Changes
from freefloat.cosim.changes.scenario import Scenario, load_scenario
from freefloat.cosim.loading.archive import SspArchive
from freefloat.cosim.loading.limits import check_points, count_points
from freefloat.cosim.loading.pipeline import load_run
from freefloat.cosim.recording.record import RunRecord
from freefloat.cosim.recording.recorder import Recorder, Recording, Sums
from freefloat.cosim.recording.result import SimulationResult, changed, collect, plan
from freefloat.cosim.recording.resultfile import StreamedResult, load_result
from freefloat.cosim.recording.sinks import writers
from freefloat.cosim.stepping.loop import Stepping
from freefloat.cosim.stepping.pacing import Pacer
from freefloat.errors import IsolationError, OutputError, ScenarioError, SspError

__all__ = ["Master", "Recording", "RunRecord", "SimulationResult", "StreamedResult",
           "load_result", "simulate"]
ScenarioLike = str | Path | Mapping | Scenario | None


class Master(BetweenSteps):
    """Loads an SSP variant and runs it, at once (`run`) or step by step. Parameters:

    ssp: path of the .ssp archive, or an open SspArchive (loading/archive.py) that runs one
        after the other share, with the FMUs extracted for the first (its owner closes it).
    variant: .ssd name inside the archive (default SystemStructure).
    overrides: 'component.variable=value' strings applied after every .ssv binding.
    record: outputs to record: 'component.variable' names, prefixes ('plant', 'plant.q' for
        plant.q[1..7]) or patterns with '*' (default: every Real output of every FMU).
    workdir: where the temporary extraction goes (default: the system's temp dir).
    replace: component -> a user's FMI 2.0 co-simulation FMU taking its place and its
        connections by variable name, after the compatibility check (replace.py; `check`).
    isolate: FMUs that run in a process of their own (isolation/client.py): True (the replaced ones,
        or all when none is), "all", "replaced" or component names. Their crash or hang is
        an IsolationError carrying the rows up to that point (`result`).
    timeout: seconds one FMI call of an isolated FMU may take (default 60).

    Step by step::

        with Master("dist/freefloat.ssp", "Composite") as m:
            m.initialize(stop=10.0)
            m.step_until(2.0)
            m.set("plant.base_wrench[1]", 50.0)   # from t = 2 s on
            m.step_until(2.5)
            m.reset("plant.base_wrench[1]")
            m.step_until(10.0)
            r = m.result()
    """

    def __init__(self, ssp: str | Path | SspArchive, variant: str | None = None,
                 overrides: Sequence[str] | Mapping[str, object] = (),
                 record: Sequence[str] | None = None, workdir: str | Path | None = None,
                 replace: Mapping[str, str | Path] | None = None, isolate: object = None,
                 timeout: float | None = None):
        loaded = load_run(ssp, variant, overrides, record, workdir, replace, isolate, timeout)
        self.ssp = loaded.archive.path
        self._owns_archive = loaded.owned
        self.archive, self.spec, self.system = loaded.archive, loaded.spec, loaded.system
        self.check = loaded.check  # the replacements' compatibility table, or None
        self.schedule, self.buffers = loaded.schedule, loaded.buffers
        self.order = list(self.system.components)
        self.changes = Changes(self.system, self.buffers, self._now)
        self.run_: Stepping | None = None  # the run of the last initialize
        self.loop = "python"  # the stepping loop of the last initialize: "c" or "python"

    def close(self) -> None:
        self.terminate()
        if self._owns_archive:
            self.archive.close()

    def __enter__(self) -> "Master":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ---- the state of the run ---------------------------------------------------------

    @property
    def inst(self):
        """The FMU instances while the run is initialized, else None."""
        return None if self.run_ is None else self.run_.inst

    @property
    def initialized(self) -> bool:
        return self.inst is not None

    @property
    def time(self) -> float:
        """The current communication point t0 + k·h."""
        if self.inst is None:
            raise ScenarioError("time: the run is not initialized (call initialize())")
        return self.run_.time

    k = property(lambda self: self.run_.k, doc="The current communication point's index.")
    n = property(lambda self: self.run_.n, doc="The run's number of macro steps.")
    h = property(lambda self: self.run_.h, doc="The communication step in s.")
    t0 = property(lambda self: self.run_.t0, doc="The run's start time in s.")
    _stepper = property(lambda self: None if self.run_ is None else self.run_.stepper)

    def _now(self) -> Stepping | None:
        """The running run, for the changes (None before initialization and once ended)."""
        return None if self.inst is None else self.run_

    def _check_running(self, what: str) -> None:
        if self.inst is None:
            raise ScenarioError(f"{what}: the run is not initialized (call initialize())")
        if self.run_.failed is not None:
            raise ScenarioError(f"{what}: the run ended with an error: {self.run_.failed}")

    # ---- step by step -----------------------------------------------------------------

    def initialize(self, start: float | None = None, stop: float | None = None,
                   step: float | None = None, progress: bool | None = None,
                   scenario: ScenarioLike = None, recording: Recording | None = None,
                   real_time: float | None = None) -> float:
        """Instantiates the FMUs, applies start values (and changes made with set before),
        initializes them and propagates the first communication point; returns t0.

        Parameters:
            start, stop: simulation interval in s (default: the SSD's DefaultExperiment;
                a scenario's `end` is the stop time when stop is None).
            step: communication step in s (default: the smallest FMU stepSize).
            progress: progress bar on stderr (None: when stderr is a terminal, long runs).
            scenario: an OSP scenario (file, dict or Scenario) whose events act at their
                communication points; every event is checked before the FMUs are loaded.
            recording: where and how the run records (Recording; default every point in
                memory); with `out`, the run streams to its files and result() reads them.
            real_time: pace the loop so that simulated time follows the wall clock times
                this factor (1: real time); None: as fast as it goes. Results are the same.
        """
        if self.inst is not None:
            raise ScenarioError("initialize: the run is already initialized (terminate() it "
                                "first)")
        sc = None if scenario is None else load_scenario(scenario)
        if stop is None and sc is not None and sc.end is not None:
            stop = (self.spec.start_time if start is None else float(start)) + sc.end
        t0, h, n = run_times(self, start, stop, step)
        pacer = None if real_time is None else Pacer(real_time, h)
        self.changes.schedule(sc, t0, h, n)
        self.recording = rec = recording or Recording()
        record, recorder = self._recorder(rec, t0, h, n)
        self.run_ = Stepping(self.system, self.buffers, self.changes, t0, h, n, progress,
                             recorder, Sums(self.buffers, rec.squares), record, pacer)
        try:
            self.run_.start()
        except BaseException:
            self.terminate()
            raise
        finally:
            self.loop = "python" if self.run_.stepper is None else "c"
        return t0

    def _recorder(self, rec: Recording, t0: float, h: float, n: int
                  ) -> tuple[RunRecord, Recorder]:
        """The run's record as it starts (status running) and its recorder: the columns
        known when it starts, checked for size, kept in memory or with its files opened."""
        every = rec.every(h)
        names, rec_y, rec_u, free = plan(self.buffers, self.changes)
        if rec.out is not None:
            make_dir(Path(rec.out))
        check_points(t0, t0 + n * h, h, len(names) + 1, every, rec.out)
        changed_columns = changed(self.buffers, rec_u, [name for name, _ in free])
        record = RunRecord(freefloat=freefloat.__version__, archive=str(self.ssp),
                           variant=self.spec.ssd, start=t0, stop=t0 + n * h, step=h,
                           record_interval=rec.interval, columns=names, changed=changed_columns,
                           schedule=self.schedule.describe(),
                           ignored=list(self.system.ignored), metadata=dict(rec.metadata))
        # In memory, the free variables' columns come from their change logs (collect).
        recorder = Recorder(names, rec_y, rec_u, [] if rec.out is None else free, self.changes,
                            every, t0, h, writers(rec, record), rec.chunk_rows)
        return record, recorder

    def step_until(self, t: float) -> float:
        """Steps whole communication steps to the last point t0 + k·h not after t (to 1e-9
        of a step); returns that time. Raises after the stop time or before now."""
        self._check_running(f"step_until({t:g})")
        run = self.run_
        k_end = math.floor((float(t) - run.t0) / run.h + 1e-9)
        if k_end < run.k or k_end > run.n:
            raise ScenarioError(f"step_until({t:g}): t is outside the run from "
                                f"t={run.time:g} s (now) to {run.t0 + run.n * run.h:g} s "
                                "(stop)")
        run.advance(k_end)
        return run.time

    def result(self) -> SimulationResult | StreamedResult:
        """The recorded rows from t0 to now (see result.collect); of a streamed run, its
        files (a StreamedResult; while the run goes, the chunks written so far)."""
        if self.run_ is None:
            raise ScenarioError("result: nothing was run (call initialize())")
        if not self.run_.recorder.in_memory:
            rec = self.recording
            return load_result(Path(rec.out) / f"{rec.stem}.json")
        return collect(self.run_.record_now(), self.run_.recorder, self.buffers, self.changes)

    def terminate(self) -> None:
        """Terminates and frees the FMU instances and closes the result files; result()
        stays available. Raises only when a result file cannot be written."""
        if self.inst is not None:
            try:
                self.run_.terminate()
            finally:
                self.changes.clear()

    def run(self, start: float | None = None, stop: float | None = None,
            step: float | None = None, progress: bool | None = None,
            scenario: ScenarioLike = None, recording: Recording | None = None,
            real_time: float | None = None) -> SimulationResult | StreamedResult:
        """Simulates from start to stop with communication step `step` (see initialize)."""
        self.initialize(start, stop, step, progress, scenario, recording, real_time)
        try:
            try:
                self.run_.advance(self.run_.n)
            finally:
                self.terminate()  # a streamed run's files closed, whatever happened
        except IsolationError as e:  # the Python process lives on: the run so far is kept
            e.result = self.result()
            raise
        return self.result()


def make_dir(out: Path) -> None:
    """The directory of a streamed run's files, created."""
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise OutputError(f"{out}: cannot write the result there ({e.strerror or e})") from None


def run_times(m: Master, start: float | None, stop: float | None, step: float | None
              ) -> tuple[float, float, int]:
    """(t0, h, n) of a run: the SSD's DefaultExperiment and the FMUs' step where not given;
    t0 + n·h must be the stop time."""
    t0 = m.spec.start_time if start is None else float(start)
    t1 = m.spec.stop_time if stop is None else float(stop)
    h = m.system.default_step if step is None else float(step)
    if t1 is None:
        raise SspError(f"{m.spec.ssd}: no DefaultExperiment stopTime; give a stop time")
    if h is None or not h > 0:
        raise SspError(f"{m.spec.ssd}: no positive step size (the FMUs declare none); "
                       "give one")
    n = count_points(t0, t1, h)  # the record's size is checked once its columns are known
    # t_k = t0 + k h must hit the stop time; 1e-9 relative leaves room for decimal steps.
    if n < 1 or abs(t0 + n * h - t1) > 1e-9 * max(1.0, abs(t1)):
        raise SspError(f"stop time {t1} is not start time {t0} plus a positive whole "
                       f"number of steps {h}")
    return t0, h, n


def simulate(ssp: str | Path, variant: str | None = None, *, start: float | None = None,
             stop: float | None = None, step: float | None = None,
             overrides: Sequence[str] | Mapping[str, object] = (),
             record: Sequence[str] | None = None, progress: bool | None = None,
             workdir: str | Path | None = None, scenario: ScenarioLike = None,
             replace: Mapping[str, str | Path] | None = None, isolate: object = None,
             timeout: float | None = None, recording: Recording | None = None,
             real_time: float | None = None) -> SimulationResult | StreamedResult:
    """Loads and runs one variant of an SSP archive.

    Parameters:
        ssp: path of the .ssp archive.
        variant: .ssd inside the archive, with or without the suffix (default SystemStructure).
        start, stop: simulation interval in s (default: the SSD's DefaultExperiment, or the
            scenario's end).
        step: communication step in s (default: the smallest FMU DefaultExperiment stepSize).
        overrides: 'component.variable=value' strings (or a mapping), after every .ssv binding.
        record: outputs to record (see Master); default every Real output.
        progress: progress bar on stderr; None: when stderr is a terminal and the run is long.
        workdir: parent of the temporary extraction directory.
        scenario: an OSP scenario file (.json, .yml, .yaml) or its content as a dict.
        replace, isolate, timeout: users' FMUs and isolation (see Master).
        recording: where and how to record (Recording: out directory and formats, record
            interval, running sums of squares); default every point in memory.
        real_time: pace the run at this multiple of the wall clock (None: free running).

    Returns a SimulationResult (in memory) or a StreamedResult (recording.out: the files,
    read lazily); raises a FreeFloatError subclass with a one-line message (an
    IsolationError carries the result up to the failure as `result`).
    """
    with Master(ssp, variant, overrides, record, workdir, replace, isolate, timeout) as m:
        return m.run(start, stop, step, progress, scenario, recording, real_time)
