"""The capture scenario (DESIGN §17): the approach to a drifting, tumbling target, the grasp
and what the adaptation makes of the target it has never held.

Each law is one variant of the archive (Capture: the composite law; CaptureNoAdaptation),
run to the end time of scenarios/capture.json. Per law: the capture time, the impulse of the
weld, the base's peak angular rate after the grasp, the position RMS error after the grasp
(chapter eq. 28 over the points from the capture on), the mass estimate at the end. Writes
capture.json, capture.md, one CSV per law and the figures.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Mapping, Sequence

import numpy as np

from freefloat.cosim.master import SimulationResult, StreamedResult, simulate
from freefloat.report.analysis import columns, true_pi
from freefloat.report.plots import plot_runs, write_csv, write_summary

#: law -> variant (.ssd) of dist/freefloat.ssp
VARIANTS = {"none": "CaptureNoAdaptation", "composite": "Capture"}
SCENARIO = Path(__file__).resolve().parents[2] / "scenarios" / "capture.json"
#: What the table and the figures need.
RECORD = ["controller.e_p", "controller.e_o", "plant.ee.r", "trajectory.ref.r",
          "adaptation.ahat", "plant.base.twist", "plant.captured", "plant.capture",
          "trajectory.grasp", "target.handle.r", "target.handle.quat", "plant.held.r",
          "plant.held.quat", "plant.momentum"]
FIGURE_POINTS = 20_000


@dataclass
class Capture:
    rows: dict[str, dict[str, float | None]]   # law -> figures of merit
    results: dict[str, SimulationResult | StreamedResult]
    markdown: str
    files: list[Path]


def figures_of(data: np.ndarray) -> dict[str, float | None]:
    """The figures of merit of one run (every recorded point; None: never captured)."""
    t = data["time"]
    held = np.flatnonzero(data["plant.captured"] > 0.5)
    row: dict[str, float | None] = {"capture_time": None, "impulse_force": None,
                                    "impulse_torque": None, "base_peak_rate_deg_s": None,
                                    "rms_after": None,
                                    "misses": float(data["plant.capture.misses"][-1])}
    if held.size == 0:
        return row
    k = int(held[0])
    impulse = columns(data, "plant.capture.impulse", 6)[-1]
    w = columns(data, "plant.base.twist", 6)[k:, 3:]
    e = columns(data, "controller.e_p", 3)[k:]
    row.update(capture_time=float(data["plant.capture.time"][-1]),
               impulse_force=float(np.linalg.norm(impulse[:3])),
               impulse_torque=float(np.linalg.norm(impulse[3:])),
               base_peak_rate_deg_s=math.degrees(float(np.linalg.norm(w, axis=1).max())),
               rms_after=float(np.sqrt(np.mean(np.sum(e * e, axis=1)))),
               held_from=float(t[k]))
    return row


def markdown_table(rows: Mapping[str, Mapping[str, float | None]], step: float,
                   stop: float) -> str:
    def num(x: float | None, fmt: str) -> str:
        return "–" if x is None else format(x, fmt)

    lines = [f"The capture (DESIGN §17), step {step * 1e3:g} ms, 0 to {stop:g} s; after the "
             "grasp: from the capture to the end:", "",
             "| law | capture time [s] | impulse [N s] | impulse [N m s] | base peak rate after "
             "grasp [deg/s] | position RMS after grasp [m] | mass estimate [kg] |",
             "|---|---|---|---|---|---|---|"]
    for law, r in rows.items():
        lines.append(f"| {law} | {num(r['capture_time'], '.3f')} | "
                     f"{num(r['impulse_force'], '.3g')} | {num(r['impulse_torque'], '.3g')} | "
                     f"{num(r['base_peak_rate_deg_s'], '.3g')} | {num(r['rms_after'], '.3g')} | "
                     f"{num(r.get('mass_estimate'), '.1f')} |")
    missed = [law for law, r in rows.items() if r["capture_time"] is None]
    if missed:
        lines += ["", f"No capture: {', '.join(missed)}."]
    return "\n".join(lines) + "\n"


def run_capture(ssp: str | Path, out: str | Path, overrides: Sequence[str] = (),
                step: float | None = None, stop: float | None = None,
                progress: bool | None = None,
                on_start: Callable[[str, str], None] | None = None,
                record_extra: Sequence[str] = ()) -> Capture:
    """Runs both laws of the capture scenario and writes the table, CSVs and figures to `out`.

    Parameters:
        ssp: the archive (normally dist/freefloat.ssp).
        out: output directory (created).
        overrides: 'component.variable=value' strings, applied to both laws.
        step, stop: communication step and stop time (defaults: the archive's step, the
            scenario's end).
        progress: progress bar on stderr (default: when stderr is a terminal).
        on_start: called with (law, variant) before each run.
        record_extra: outputs recorded beside RECORD (the replay's base pose and q).
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    results, rows, files = {}, {}, []
    for law, variant in VARIANTS.items():
        if on_start is not None:
            on_start(law, variant)
        results[law] = r = simulate(ssp, variant, stop=stop, step=step, overrides=overrides,
                                    record=RECORD + [p for p in record_extra if p not in RECORD],
                                    progress=progress, scenario=str(SCENARIO))
        rows[law] = figures_of(r.data)
        rows[law]["mass_estimate"] = float(r.data["adaptation.ahat[1]"][-1])
        files.append(write_csv(r.data, out / f"result_{law}.csv"))
    first = results["none"]
    md = markdown_table(rows, first.step, first.stop)
    files += write_summary(rows, md, out, "capture")
    drawn = {law: r.table(max_points=FIGURE_POINTS) for law, r in results.items()}
    files += plot_runs(drawn, lambda law: f"End-effector trajectory, capture, {law}",
                       ["composite"], lambda: true_pi(results["composite"].parameters), out)
    return Capture(rows, results, md, files)
