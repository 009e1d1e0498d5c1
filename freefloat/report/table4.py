"""The Table 4 scenario (DESIGN §7): the same motion under the three adaptation laws.

Each law is one variant of the archive; `--set` overrides apply to all three. Writes
table4.json ({"none": rms, "gradient": rms, "composite": rms}, metres, chapter eq. 28 over
every communication point), table4.md (beside the chapter's Table 4 and the prototype of
DESIGN §7 for the chapter's robot; for another robot, as ``freefloat fmus`` writes it, its own
three laws and their ordering only), one CSV per law and the figures of the chapter's Figs. 6–8.

With sensing "realistic" (DESIGN §11) the archive's resources/sensing_realistic.ssv is bound
to the sensor component of every run (before `--set`), and law 3 (composite_filtered) is a
fourth row.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Mapping, Sequence

from freefloat.cosim.loading.archive import ALIASES, SspArchive
from freefloat.cosim.loading.pipeline import check_replacements, parameter_values
from freefloat.cosim.master import Recording, SimulationResult, StreamedResult, simulate
from freefloat.errors import ParameterError, ReplaceError
from freefloat.report.analysis import E_P, rms_of_run, true_pi
from freefloat.report.plots import plot_runs, write_csv, write_summary

#: law -> variant (.ssd) of dist/freefloat.ssp
VARIANTS = {law: ALIASES[law] for law in ("none", "gradient", "composite", "composite_filtered")}
#: sensing -> (parameter set bound to the sensor component, or None: its identity defaults;
#: the laws of the table)
SENSING = {"ideal": (None, ("none", "gradient", "composite")),
           "realistic": ("resources/sensing_realistic.ssv", tuple(VARIANTS))}
SENSOR = "sensor"  # the component the sensing set is bound to
CHAPTER = {"none": 0.0141, "gradient": 0.0048, "composite": 0.0032}     # chapter Table 4
PROTOTYPE = {"none": 0.0082, "gradient": 0.0037, "composite": 0.0004}   # DESIGN §7
TITLES = {"none": "without adaptation (w/o AC)", "gradient": "gradient law, eq. 23 (with AC)",
          "composite": "composite law, eq. 25 (with CAC)",
          "composite_filtered": "composite law on filtered signals (law 3)"}

#: Rows drawn in a figure (every stride-th row of longer runs).
FIGURE_POINTS = 20_000
#: What the figures and the table need; recording only this keeps the CSVs small.
RECORD = ["controller.e_p", "controller.e_o", "plant.ee.r", "trajectory.ref.r",
          "adaptation.ahat", "plant.momentum"]


@dataclass
class Table4:
    rms: dict[str, float]
    results: dict[str, SimulationResult | StreamedResult]
    markdown: str
    files: list[Path]


def markdown_table(rms: dict[str, float], step: float, stop: float,
                   sensing: str = "ideal", record_interval: float | None = None,
                   chapter_robot: bool = True) -> str:
    """The table of the laws' RMS; beside the chapter's and the prototype's numbers for the
    chapter's robot only (``chapter_robot``: :func:`is_chapter_robot`), which mean nothing for
    another robot: its own laws and their ordering then."""
    def ref(table: dict[str, float], law: str) -> str:
        return f"{table[law]:.4f}" if law in table else "–"

    sampled = "" if record_interval is None else \
        f"; a running sum in the loop, the files record every {record_interval:g} s"
    if not chapter_robot:
        return _own_table(rms, step, stop, sensing, sampled)
    lines = [f"Position RMS error, chapter eq. (28), over every communication point "
             f"(step {step * 1e3:g} ms, 0 to {stop:g} s, {sensing} sensing{sampled}):", "",
             "| law | FreeFloat [m] | chapter Table 4 [m] | prototype (DESIGN §7) [m] "
             "| FreeFloat / prototype |",
             "|---|---|---|---|---|"]
    for law, value in rms.items():
        ratio = f"{value / PROTOTYPE[law]:.2f}" if law in PROTOTYPE else "–"
        lines.append(f"| {law} | {value:.3g} | {ref(CHAPTER, law)} | {ref(PROTOTYPE, law)} "
                     f"| {ratio} |")
    order = " > ".join(sorted(rms, key=rms.get, reverse=True))
    lines += ["", f"Ordering: {order} (chapter: none > gradient > composite)."]
    if sensing == "ideal":
        close = [law for law, v in rms.items() if abs(v / PROTOTYPE[law] - 1) <= 0.10]
        lines.append(f"Within 10 % of the prototype: {len(close)} of {len(rms)} laws"
                     + (f" ({', '.join(close)})." if close else "."))
    else:
        lines.append(f"Sensor: {SENSING[sensing][0]}; the chapter's and the prototype's "
                     "values are for the ideal signals.")
    return "\n".join(lines) + "\n"


def _own_table(rms: dict[str, float], step: float, stop: float, sensing: str,
               sampled: str) -> str:
    lines = [f"Position RMS error, chapter eq. (28), over every communication point "
             f"(step {step * 1e3:g} ms, 0 to {stop:g} s, {sensing} sensing{sampled}), for this "
             "robot (not the chapter's: its numbers are not compared with the chapter's or "
             "the prototype's):", "", "| law | FreeFloat [m] |", "|---|---|"]
    lines += [f"| {law} | {value:.3g} |" for law, value in rms.items()]
    ranked = sorted(rms, key=rms.get, reverse=True)
    order = " > ".join(ranked)
    chapter = [law for law in SENSING["ideal"][1] if law in rms]
    holds = "the chapter's" if [law for law in ranked if law in chapter] == chapter else \
        f"not the chapter's, {' > '.join(chapter)}"
    lines += ["", f"Ordering: {order} ({holds})."]
    return "\n".join(lines) + "\n"


#: The robot.* and q0 parameters of a run equal the plant's compiled defaults (DESIGN §2) to
#: this relative difference: the chapter's URDF through `freefloat fmus` gives them to ~1e-16.
CHAPTER_RTOL = 1e-9


def is_chapter_robot(parameters: Mapping[str, float], plant_fmu: str | Path) -> bool:
    """Whether a run's plant is the chapter's robot: every ``plant.robot.*`` and ``plant.q0``
    parameter the compiled defaults of ``plant_fmu`` (dist/plant.fmu) give, to CHAPTER_RTOL,
    and no other of these names."""
    import math

    import fmpy
    if not Path(plant_fmu).is_file():
        return True  # no defaults to compare with: the archive's own table stays as it was
    md = fmpy.read_model_description(str(plant_fmu), validate=False)
    defaults = {f"plant.{v.name}": float(v.start) for v in md.modelVariables
                if v.causality == "parameter" and v.start is not None
                and v.type in ("Real", "Integer")  # Integer: the tree (DESIGN §18)
                and v.name.startswith(("robot.", "q0["))}
    ours = {k: v for k, v in parameters.items()
            if k.startswith(("plant.robot.", "plant.q0[")) and not k.endswith("joints")}
    return set(ours) == set(defaults) and all(
        math.isclose(ours[k], defaults[k], rel_tol=CHAPTER_RTOL, abs_tol=1e-12)
        for k in defaults)


def sensing_overrides(ssp: str | Path, sensing: str) -> list[str]:
    """'sensor.<name>=<value>' for every parameter of the sensing set in the archive."""
    if sensing not in SENSING:
        raise ParameterError(f"sensing '{sensing}' is not one of {', '.join(SENSING)}")
    rel = SENSING[sensing][0]
    if rel is None:
        return []
    with SspArchive(ssp) as archive:
        return [f"{SENSOR}.{name}={value}" for name, value in parameter_values(archive, rel)]


def check_every_law(ssp: str | Path, laws: Sequence[str],
                    replace: Mapping[str, str | Path]) -> None:
    """The replacements checked in every law's variant before the first run: a table that
    would stop at its second law leaves nothing behind (ReplaceError with that check)."""
    for law in laws:
        check, _ = check_replacements(ssp, VARIANTS[law], replace)
        if check.errors:
            raise ReplaceError(f"{check.variant}: {check.summary()} (law {law}; nothing was "
                               "run: --replace is checked in every law's variant first)", check)


def run_table4(ssp: str | Path, out: str | Path, overrides: Sequence[str] = (),
               step: float | None = None, stop: float | None = None,
               progress: bool | None = None,
               on_start: Callable[[str, str], None] | None = None,
               sensing: str = "ideal", record_extra: Sequence[str] = (),
               replace: Mapping[str, str | Path] | None = None, isolate: object = None,
               timeout: float | None = None,
               recording: Callable[[str], Recording] | None = None) -> Table4:
    """Runs the laws and writes the table, the CSVs and the figures into `out`.

    Parameters:
        ssp: the archive (normally dist/freefloat.ssp).
        out: output directory (created).
        overrides: 'component.variable=value' strings, applied to every law.
        step, stop: communication step and stop time (defaults: the archive's).
        progress: progress bar on stderr (default: when stderr is a terminal).
        on_start: called with (law, variant) before each run.
        sensing: "ideal" (the sensor's identity defaults; laws none, gradient, composite) or
            "realistic" (resources/sensing_realistic.ssv bound to the sensor; law 3 as well).
        record_extra: outputs recorded beside RECORD (the replay's base pose and q).
        replace, isolate, timeout: users' FMUs and isolation in every law (see Master); a
            replacement that does not fit a law's variant stops the table with its check.
        recording: law -> how its run records (streamed to `result_<law>.*` in out, sampled
            or not); None: in memory, written to result_<law>.csv after the run.
    """
    overrides = sensing_overrides(ssp, sensing) + list(overrides)
    if replace:
        check_every_law(ssp, SENSING[sensing][1], replace)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    results, files = {}, []
    for law in SENSING[sensing][1]:
        variant = VARIANTS[law]
        if on_start is not None:
            on_start(law, variant)
        rec = Recording(squares=[E_P]) if recording is None else recording(law)
        results[law] = r = simulate(ssp, variant, stop=stop, step=step, overrides=overrides,
                                    record=RECORD + [p for p in record_extra if p not in RECORD],
                                    progress=progress, replace=replace, isolate=isolate,
                                    timeout=timeout, recording=rec)
        if recording is None:
            files.append(write_csv(r.data, out / f"result_{law}.csv"))
        else:
            files += [f for f in r.files if f.suffix != ".json"]
    rms = {law: rms_of_run(r) for law, r in results.items()}
    first = results["none"]
    from freefloat import DIST_DIR
    md = markdown_table(rms, first.step, first.stop, sensing, first.record_interval,
                        is_chapter_robot(first.parameters, DIST_DIR / "plant.fmu"))
    files += write_summary(rms, md, out, "table4")
    drawn = {law: r.table(max_points=FIGURE_POINTS) for law, r in results.items()}
    files += plot_runs(drawn, lambda law: f"End-effector trajectory, {TITLES[law]}",
                       [law for law in drawn if law != "none"],
                       lambda: true_pi(results["gradient"].parameters), out)
    return Table4(rms, results, md, files)
