"""What the CLI commands do, given parsed arguments (cli.py only parses and dispatches)."""

from __future__ import annotations

import argparse
import logging
import sys
import tempfile
from pathlib import Path

from freefloat.cosim.master import simulate
from freefloat.errors import FreeFloatError, OutputError
from freefloat.report.analysis import rms_position_error, true_pi
from freefloat.report.plots import (
    plot_changes,
    plot_errors,
    plot_estimates,
    plot_result,
    plot_trajectory,
    write_csv,
)
from freefloat.report.table4 import run_table4


def _logging() -> None:
    logging.basicConfig(level=logging.WARNING, format="%(name)s: %(message)s",
                        stream=sys.stderr)
    # An FMU's error messages reach the user in the one-line error that ends the run (the
    # first one, the cause); printed as they come they would be a second, third... line.
    for handler in logging.getLogger().handlers:
        handler.addFilter(lambda r: not (r.name == "freefloat.fmu" and r.levelno >= logging.ERROR))


def output_dir(text: str) -> Path:
    """The --out directory, created and proven writable before the run starts (a run of
    minutes must not end in a traceback because its results cannot be written)."""
    out = Path(text)
    for p in (out, *out.parents):
        if p.exists() and not p.is_dir():
            raise OutputError(f"--out {text}: '{p}' is a file, not a directory")
    try:
        out.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=out):
            pass
    except OSError as e:
        raise OutputError(f"--out {text}: cannot write there ({e.strerror or e})") from None
    return out


def _progress(args: argparse.Namespace) -> bool | None:
    return False if args.no_progress else None


def _figures(data, parameters: dict, out: Path) -> list[Path]:
    """The Table 4 figures when the run has their columns, else a generic plot."""
    files = []
    try:
        files.append(out / "trajectory.png")
        plot_trajectory(data, "End-effector trajectory", files[-1])
        files.append(out / "error.png")
        plot_errors({"run": data}, files[-1])
        files.append(out / "estimates.png")
        plot_estimates({"run": data}, true_pi(parameters), files[-1])
    except FreeFloatError:  # columns missing (a subset, or another system): plot what there is
        files = files[:-1] + [out / "result.png"]  # the figures already written stay listed
        plot_result(data, files[-1])
    return files


def _record(record: list[str] | None, view: bool) -> list[str] | None:
    """--record, widened by what the replay draws with when --view asks for one."""
    if record is None or not view:
        return record
    from freefloat.view import REPLAY_RECORD

    return list(record) + [p for p in REPLAY_RECORD if p not in record]


def run(args: argparse.Namespace) -> int:
    from freefloat.view.results import view_results, write_parameters

    _logging()
    out = output_dir(args.out)
    r = simulate(args.ssp, args.variant, stop=args.stop, step=args.step, overrides=args.set,
                 record=_record(args.record, args.view), progress=_progress(args),
                 scenario=args.scenario)
    files = [write_csv(r.data, out / "result.csv"), write_parameters(out, r)]
    files += _figures(r.data, r.parameters, out)
    if r.changed:
        files.append(out / "scenario.png")
        plot_changes(r.data, r.changed, files[-1])
    if args.view:
        files.append(view_results(out, {"run": r}, rate=args.view_rate,
                                  title=f"FreeFloat replay: {r.variant}", labels=[r.variant]))
    print(f"{r.variant}: {r.steps} steps of {r.step:g} s to t = {r.stop:g} s in "
          f"{r.wall_time:.2f} s ({r.steps / max(r.wall_time, 1e-9):.0f} steps/s)")
    if "controller.e_p[1]" in r.data.dtype.names:
        print(f"position RMS error (eq. 28): {rms_position_error(r.data):.6f} m")
    for line in r.ignored:
        print(f"warning: parameter matches no FMU variable (ignored): {line}", file=sys.stderr)
    print("wrote " + ", ".join(str(f) for f in files))
    return 0


def table4(args: argparse.Namespace) -> int:
    _logging()
    def starting(law: str, variant: str) -> None:
        print(f"law {law}: {variant}.ssd", file=sys.stderr, flush=True)

    from freefloat.view import REPLAY_RECORD
    from freefloat.view.results import view_results, write_parameters

    out = output_dir(args.out)
    t = run_table4(args.ssp, out, args.set, step=args.step, stop=args.stop,
                   progress=_progress(args), on_start=starting, sensing=args.sensing,
                   record_extra=REPLAY_RECORD if args.view else ())
    t.files += [write_parameters(out, r, law) for law, r in t.results.items()]
    if args.view:
        t.files.append(view_results(out, t.results, rate=args.view_rate,
                                    title="FreeFloat replay: Table 4 (DESIGN §7)",
                                    labels=[f"{law}" for law in t.results]))
    print("wrote " + ", ".join(str(f) for f in t.files))
    print()
    print(t.markdown, end="")  # the comparison is the last thing a user sees
    return 0


def view(args: argparse.Namespace) -> int:
    from freefloat.view.results import view_directory

    path = view_directory(args.dir, args.ssp, rate=args.rate, out=args.out)
    print(f"wrote {path} ({path.stat().st_size / 1e6:.1f} MB)")
    return 0


def sweep(args: argparse.Namespace) -> int:
    from freefloat.study.sweep import sweep as run_sweep  # Dask and pyarrow only for this command

    _logging()
    try:
        r = run_sweep(args.study, args.out, workers=args.workers, scheduler=args.scheduler,
                      resume=args.resume, batch=args.batch, progress=_progress(args))
    except KeyboardInterrupt:
        print(f"freefloat: interrupted; the finished runs are in {args.out}/results.parquet "
              "(--resume continues)", file=sys.stderr)
        return 130
    print(f"{r.rows} rows ({r.ran} run now, {r.errors} errors) in {r.out / 'results.parquet'}")
    print("wrote " + ", ".join(str(f) for f in r.files[1:]))
    print()
    print(r.summary.markdown, end="")
    return 0
