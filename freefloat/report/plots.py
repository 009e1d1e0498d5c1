"""Output helpers in one place: CSV, a generic plot, and the figures of the chapter's Figs. 6–8."""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING, Callable, Mapping, Sequence

import numpy as np

from freefloat.report.analysis import PI_LABELS, PI_UNITS, columns, has_columns, position_error

if TYPE_CHECKING:
    import matplotlib.pyplot as plt


def _pyplot():
    """matplotlib.pyplot on the file-only Agg backend (no display is needed or assumed),
    imported on first use: the import is most of the CLI's start-up time, which a command that
    fails or writes only CSV should not pay."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def write_csv(result: np.ndarray, filename: str | Path) -> Path:
    """Writes a structured result array as CSV: a header of column names, 12 significant
    digits (far below the integrators' tolerances, so nothing of meaning is rounded away)."""
    filename = Path(filename)
    filename.parent.mkdir(parents=True, exist_ok=True)
    names = result.dtype.names
    table = np.column_stack([result[n] for n in names])
    np.savetxt(filename, table, fmt="%.12g", delimiter=",", header=",".join(names),
               comments="")
    return filename


def plot_result(result: np.ndarray, filename: str | Path | None = None,
                names: Sequence[str] | None = None, max_plots: int = 12) -> plt.Figure:
    """One subplot per column over time (default: the first max_plots columns after time).

    Parameters:
        result: structured array with a 'time' column.
        filename: PNG to write; None returns the figure without writing.
        names: the columns to plot.
        max_plots: cap on the number of subplots.
    """
    names = list(names or [n for n in result.dtype.names if n != "time"])[:max_plots]
    fig, axes = _pyplot().subplots(len(names), 1, sharex=True, squeeze=False,
                             figsize=(8, 1.6 * len(names) + 1))
    for ax, name in zip(axes[:, 0], names):
        ax.plot(result["time"], result[name], lw=1)
        ax.set_ylabel(name, rotation=0, ha="right", fontsize=8)
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("time [s]")
    return _finish(fig, filename)


def _finish(fig: plt.Figure, filename: str | Path | None) -> plt.Figure:
    fig.tight_layout()
    if filename is not None:
        Path(filename).parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(filename, dpi=120)
        _pyplot().close(fig)
    return fig


def plot_trajectory(result: np.ndarray, title: str, filename: str | Path | None = None,
                    magnify: float = 10.0) -> plt.Figure:
    """Like the chapter's Figs. 6 and 7: desired (solid) and actual (dashed) end-effector
    position in the xy plane and the xz plane. Millimetre errors vanish at the scale of the
    motion, so the deviation is also drawn magnified (dotted); a third panel shows the
    coordinate along the main direction of the desired path over time, with its error."""
    ref = columns(result, "trajectory.ref.r", 3)
    act = columns(result, "plant.ee.r", 3)
    big = ref + magnify * (act - ref)
    fig, axes = _pyplot().subplots(1, 3, figsize=(15, 4.6))
    for ax, (i, j, label) in zip(axes, ((0, 1, "y"), (0, 2, "z"))):
        ax.plot(ref[:, i], ref[:, j], "k-", lw=1.5, label="desired")
        ax.plot(act[:, i], act[:, j], "r--", lw=1.2, label="actual")
        ax.plot(big[:, i], big[:, j], "b:", lw=1.0, label=f"actual, deviation x{magnify:g}")
        ax.plot(ref[0, i], ref[0, j], "ko", ms=4)
        ax.set_xlabel("x [m]")
        ax.set_ylabel(f"{label} [m]")
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(alpha=0.3)
        ax.legend(loc="best", fontsize=8)
    _along_path(axes[2], result["time"], ref, act)
    fig.suptitle(title)
    return _finish(fig, filename)


def _along_path(ax: plt.Axes, t: np.ndarray, ref: np.ndarray, act: np.ndarray) -> None:
    # Main direction of the desired path: its first principal axis (the line of DESIGN §7).
    d = ref - ref[0]
    u = np.linalg.svd(d, full_matrices=False)[2][0] if np.any(d) else np.array([1.0, 0, 0])
    sd, sa = d @ u, (act - ref[0]) @ u
    ax.plot(t, sd, "k-", lw=1.5, label="desired")
    ax.plot(t, sa, "r--", lw=1.2, label="actual")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("along the path [m]")
    ax.grid(alpha=0.3)
    err = ax.twinx()
    err.plot(t, 1e3 * np.linalg.norm(act - ref, axis=1), color="0.5", lw=0.8)
    err.set_ylabel("|p_d - p| [mm] (grey)")
    ax.legend(loc="upper left", fontsize=8)


def plot_errors(results: Mapping[str, np.ndarray], filename: str | Path | None = None
                ) -> plt.Figure:
    """Norm of the position error |e_p| and orientation error |e_o| over time, one line per
    run (e_p from the reference and actual positions, and no e_o line, for a controller that
    gives neither: docs/own-fmu.md)."""
    fig, (ax1, ax2) = _pyplot().subplots(2, 1, sharex=True, figsize=(9, 6))
    for label, data in results.items():
        ep = np.linalg.norm(position_error(data), axis=1)
        ax1.plot(data["time"], 1e3 * ep, lw=1, label=label)
        if has_columns(data, "controller.e_o", 3):
            eo = np.linalg.norm(columns(data, "controller.e_o", 3), axis=1)
            ax2.semilogy(data["time"], np.maximum(eo, 1e-12), lw=1, label=label)
    ax1.set_ylabel("|e_p| [mm]")
    ax2.set_ylabel("|e_o| [-]")
    ax2.set_xlabel("time [s]")
    for ax in (ax1, ax2):
        ax.grid(alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=8)
    fig.suptitle("Tracking error")
    return _finish(fig, filename)


def plot_estimates(results: Mapping[str, np.ndarray], true_pi: np.ndarray,
                   filename: str | Path | None = None) -> plt.Figure:
    """Like the chapter's Fig. 8: the estimates over time against the true values (dotted).
    Panels: m, h, diagonal of I_O, products of inertia."""
    groups = [([0], "mass"), ([1, 2, 3], "first moment h = m c"),
              ([4, 5, 6], "moments of inertia (EE origin)"), ([7, 8, 9], "products of inertia")]
    fig, axes = _pyplot().subplots(2, 2, sharex=True, figsize=(11, 7))
    styles = ["-", "--", "-."]
    for ax, (idx, title) in zip(axes.flat, groups):
        for (label, data), ls in zip(results.items(), styles):
            est = columns(data, "adaptation.ahat", 10)
            for k, colour in zip(idx, ("C0", "C1", "C2")):
                ax.plot(data["time"], est[:, k], ls, color=colour, lw=1,
                        label=f"{PI_LABELS[k]} {label}")
        for k, colour in zip(idx, ("C0", "C1", "C2")):
            ax.axhline(true_pi[k], color=colour, ls=":", lw=1.5)
        ax.set_title(f"{title} [{PI_UNITS[idx[0]]}], dotted: true", fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, ncol=2)
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    fig.suptitle("Parameter adaptation")
    return _finish(fig, filename)


def plot_changes(result: np.ndarray, changed: Sequence[tuple[str, str | None]],
                 filename: str | Path | None = None, max_plots: int = 6) -> plt.Figure:
    """What a scenario changed: one panel per changed variable (array elements together),
    what the consumer got (solid) beside what the producer gave (dashed, same colour), or the
    value of a changed input or parameter; and |e_p| when the run has it, to see the reaction.

    Parameters:
        result: structured array with a 'time' column.
        changed: (column, producer column or None) pairs, SimulationResult.changed.
        filename: PNG to write; None returns the figure without writing.
        max_plots: cap on the number of panels of changed variables.
    """
    groups: dict[str, list[tuple[str, str | None]]] = {}
    for name, producer in changed:
        groups.setdefault(name.partition("[")[0], []).append((name, producer))
    panels = list(groups.values())[:max_plots]
    error = "controller.e_p[1]" in result.dtype.names
    n = len(panels) + error
    fig, axes = _pyplot().subplots(n, 1, sharex=True, squeeze=False, figsize=(9, 1.9 * n + 1))
    t = result["time"]
    for ax, pairs in zip(axes[:, 0], panels):
        for k, (name, producer) in enumerate(pairs):
            colour = f"C{k % 10}"
            if producer is not None:
                ax.plot(t, result[producer], "--", color=colour, lw=1, label=producer)
            ax.plot(t, result[name], "-", color=colour, lw=1.2, label=name)
        ax.legend(fontsize=7, loc="best", ncol=2)
        ax.grid(alpha=0.3)
    if error:
        ax = axes[-1, 0]
        ax.plot(t, 1e3 * np.linalg.norm(columns(result, "controller.e_p", 3), axis=1), lw=1)
        ax.set_ylabel("|e_p| [mm]")
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("time [s]")
    fig.suptitle("Scenario: changed signals (solid: what the consumer got or the value set; "
                 "dashed: the producer's)", fontsize=10)
    return _finish(fig, filename)


def write_summary(rows: Mapping[str, object], md: str, out: Path, stem: str) -> list[Path]:
    """A table of runs as <stem>.json (rows) and <stem>.md (md) in out; returns both paths.

    rows: law -> its figures (JSON-serializable).
    md: the table as Markdown.
    out: the output directory (exists).
    stem: the file name without its suffix ("table4", "capture").
    """
    files = [out / f"{stem}.json", out / f"{stem}.md"]
    files[0].write_text(json.dumps(rows, indent=2) + "\n")
    files[1].write_text(md)
    return files


def plot_runs(drawn: Mapping[str, np.ndarray], title: Callable[[str], str],
              estimated: Sequence[str], true_pi: Callable[[], np.ndarray],
              out: Path) -> list[Path]:
    """The figures of a set of runs in out: trajectory_<law>.png of each, error.png of all,
    estimates.png of the laws that adapt; returns their paths in that order.

    drawn: law -> its (thinned) result, in the order of the table.
    title: law -> the title of its trajectory figure.
    estimated: the laws whose estimates are drawn, in that order.
    true_pi: the true parameters (10), drawn dotted; asked for when that figure is drawn.
    out: the output directory (exists).
    """
    files = []
    for law, data in drawn.items():
        files.append(out / f"trajectory_{law}.png")
        plot_trajectory(data, title(law), files[-1])
    files.append(out / "error.png")
    plot_errors(drawn, files[-1])
    files.append(out / "estimates.png")
    plot_estimates({law: drawn[law] for law in estimated}, true_pi(), files[-1])
    return files
