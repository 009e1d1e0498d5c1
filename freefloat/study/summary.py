"""The summary of a sweep: summary.json, summary.md and its figures.

Per variant: runs, errors, median / 95th percentile / max of the position RMS error (chapter
eq. 28) over the runs that finished; the share of cases where none > gradient > composite
holds (when the three variants of the Table 4 scenario are in the study); rms.png (ECDF per
variant), rms_vs_mass.png and mass_estimate.png (estimate error against the true mass).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa

from freefloat.report.plots import _finish, _pyplot  # pyplot on the Agg backend, on first use
from freefloat.report.table4 import VARIANTS
from freefloat.study.spec import Study


@dataclass
class Summary:
    data: dict[str, Any]
    markdown: str
    errors: int
    files: list[Path]


def _variant_stats(variant: str, status: np.ndarray, rms: np.ndarray) -> dict[str, Any]:
    ok = rms[status == "ok"]
    stats = {"variant": variant, "runs": int(len(status)),
             "errors": int((status != "ok").sum())}
    for key, q in (("rms_median", 50), ("rms_p95", 95), ("rms_max", 100)):
        stats[key] = float(np.percentile(ok, q)) if ok.size else None
    return stats


def _ordering(rows: dict[str, np.ndarray], variants: list[str]) -> dict[str, Any] | None:
    """Share of cases, among those where the three laws' runs all finished, with
    rms(none) > rms(gradient) > rms(composite)."""
    names = [VARIANTS[law] for law in ("none", "gradient", "composite")]
    if not all(n in variants for n in names):
        return None
    by = {}
    for case, variant, status, rms in zip(rows["case"], rows["variant"], rows["status"],
                                          rows["rms"]):
        if status == "ok":
            by.setdefault(int(case), {})[variant] = rms
    full = [c for c in by.values() if all(n in c for n in names)]
    holds = sum(c[names[0]] > c[names[1]] > c[names[2]] for c in full)
    return {"variants": names, "cases": len(full), "holds": int(holds),
            "share": holds / len(full) if full else None}


def _markdown(stats: list[dict], ordering: dict | None, study: Study) -> str:
    def f(x):
        return "–" if x is None else f"{x:.3g}"
    lines = [f"Study {study.path.name}: {study.n_cases} cases × {len(study.variants)} variants, "
             f"0 to {study.stop:g} s, step {study.step * 1e3:g} ms; position RMS error "
             "(chapter eq. 28) in m over the runs that finished:", "",
             "| variant | runs | errors | median rms [m] | p95 rms [m] | max rms [m] |",
             "|---|---|---|---|---|---|"]
    for s in stats:
        lines.append(f"| {s['variant']} | {s['runs']} | {s['errors']} | {f(s['rms_median'])} "
                     f"| {f(s['rms_p95'])} | {f(s['rms_max'])} |")
    if ordering is not None:
        share = "–" if ordering["share"] is None else f"{100 * ordering['share']:.1f} %"
        lines += ["", f"Ordering none > gradient > composite ({' > '.join(ordering['variants'])})"
                  f" holds in {ordering['holds']} of {ordering['cases']} cases ({share})."]
    return "\n".join(lines) + "\n"


def write_summary(table: pa.Table, study: Study, out: Path) -> Summary:
    """Writes summary.json, summary.md, rms.png, rms_vs_mass.png and mass_estimate.png."""
    rows = {n: np.array(table.column(n).to_pylist(), dtype=object if n in
                        ("variant", "status") else float)
            for n in ("case", "variant", "status", "rms", "mass_estimate")}
    mass_col = f"{study.target.component if study.target else 'plant'}.target.mass"
    rows["mass"] = (np.array(table.column(mass_col).to_pylist(), dtype=float)
                    if mass_col in table.column_names else np.full(table.num_rows, np.nan))
    stats = [_variant_stats(v, rows["status"][rows["variant"] == v],
                            rows["rms"][rows["variant"] == v]) for v in study.variants]
    ordering = _ordering(rows, study.variants)
    md = _markdown(stats, ordering, study)
    data = {"study": study.path.name, "cases": study.n_cases, "stop": study.stop,
            "step": study.step, "variants": stats, "ordering": ordering}
    out = Path(out)
    (out / "summary.json").write_text(json.dumps(data, indent=2) + "\n")
    (out / "summary.md").write_text(md)
    files = [out / "summary.json", out / "summary.md"]
    files += _figures(rows, study.variants, out)
    return Summary(data, md, sum(s["errors"] for s in stats), files)


def _log(values: np.ndarray) -> str:
    """A log axis where the figure has positive points; a study whose runs all failed (a
    user's FMU that crashes in every run) gets empty linear axes, not matplotlib's error."""
    values = np.asarray(values, dtype=float)
    return "log" if np.any(np.isfinite(values) & (values > 0)) else "linear"


def _figures(rows: dict[str, np.ndarray], variants: list[str], out: Path) -> list[Path]:
    plt = _pyplot()
    ok = rows["status"] == "ok"
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for v in variants:
        x = np.sort(rows["rms"][ok & (rows["variant"] == v)])
        if x.size:
            ax.step(x, np.arange(1, x.size + 1) / x.size, where="post", label=f"{v} ({x.size})")
    ax.set(xscale=_log(rows["rms"][ok]), xlabel="position RMS error, eq. 28 [m]",
           ylabel="share of runs ≤ x", title="Distribution of the RMS error per variant (ECDF)")
    ax.grid(True, which="both", alpha=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend()
    files = [out / "rms.png"]
    _finish(fig, files[-1])
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for v in variants:
        sel = ok & (rows["variant"] == v) & np.isfinite(rows["mass"])
        ax.scatter(rows["mass"][sel], rows["rms"][sel], s=12, label=v)
    shown = ok & np.isfinite(rows["mass"])
    ax.set(xscale=_log(rows["mass"][shown]), yscale=_log(rows["rms"][shown]),
           xlabel="target mass [kg]", ylabel="position RMS error, eq. 28 [m]",
           title="RMS error against the target mass")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    files.append(out / "rms_vs_mass.png")
    _finish(fig, files[-1])
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for v in variants:
        sel = ok & (rows["variant"] == v) & np.isfinite(rows["mass"]) \
            & np.isfinite(rows["mass_estimate"])
        if sel.any() and np.any(rows["mass_estimate"][sel] != 0):  # no law: estimate stays 0
            ax.scatter(rows["mass"][sel], rows["mass_estimate"][sel] - rows["mass"][sel], s=12,
                       label=v)
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set(xscale=_log(rows["mass"][ok & np.isfinite(rows["mass_estimate"])]),
           xlabel="true target mass [kg]",
           ylabel="mass estimate − true mass at the end [kg]",
           title="Mass estimate error (adaptation.ahat[1] at the stop time)")
    ax.grid(True, which="both", alpha=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend()
    files.append(out / "mass_estimate.png")
    _finish(fig, files[-1])
    return files
