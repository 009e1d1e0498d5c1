"""What the CLI commands do, given parsed arguments (cli.py only parses and dispatches)."""

from __future__ import annotations

import argparse
import logging
import sys
import tempfile
from pathlib import Path

from freefloat.cosim.load import check_replacements
from freefloat.cosim.master import Master
from freefloat.cosim.replace import Check, group
from freefloat.errors import FreeFloatError, IsolationError, OutputError, ParameterError
from freefloat.report.analysis import ACTUAL, REFERENCE, has_columns, rms_position_error, true_pi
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


def replacements(args: argparse.Namespace) -> dict[str, str]:
    """--replace COMPONENT=FILE options as a mapping; a component given twice is refused."""
    out: dict[str, str] = {}
    for name, path in args.replace:
        if name in out:
            raise ParameterError(f"--replace {name}={path}: {name} is already replaced by "
                                 f"{out[name]} (give each component once)")
        out[name] = path
    return out


def notices(check: Check | None) -> None:
    """What a user should know of a replacement that passed its check, on stderr."""
    if check is None:
        return
    for r in group(check.rows, by_unit=False):
        if r.status in ("assumed", "idle", "not given", "free"):
            print(f"notice: {check.variant}: {r.component}.{r.port}: {r.status}: {r.detail}",
                  file=sys.stderr)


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
    with Master(args.ssp, args.variant, args.set, _record(args.record, args.view),
                replace=replacements(args), isolate=args.isolate, timeout=args.timeout) as m:
        notices(m.check)
        try:
            r = m.run(stop=args.stop, step=args.step, progress=_progress(args),
                      scenario=args.scenario)
        except IsolationError as e:  # the run up to the crash or hang is kept
            if e.result is not None:
                f = write_csv(e.result.data, out / "result.csv")
                print(f"partial result to t = {e.result.stop:g} s: wrote {f}", file=sys.stderr)
            raise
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
    if has_columns(r.data, "controller.e_p", 3):
        print(f"position RMS error (eq. 28): {rms_position_error(r.data):.6f} m")
    elif has_columns(r.data, REFERENCE, 3) and has_columns(r.data, ACTUAL, 3):
        print(f"position RMS error (eq. 28, from {REFERENCE} - {ACTUAL}): "
              f"{rms_position_error(r.data):.6f} m")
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
                   record_extra=REPLAY_RECORD if args.view else (),
                   replace=replacements(args), isolate=args.isolate, timeout=args.timeout)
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
                      resume=args.resume, progress=_progress(args))
    except KeyboardInterrupt:
        print(f"freefloat: interrupted; the finished runs are in {args.out}/results.parquet "
              "(--resume continues)", file=sys.stderr)
        return 130
    print(f"{r.rows} rows ({r.ran} run now, {r.errors} errors) in {r.out / 'results.parquet'}")
    print("wrote " + ", ".join(str(f) for f in r.files[1:]))
    print()
    print(r.summary.markdown, end="")
    return 0


def check(args: argparse.Namespace) -> int:
    """The compatibility table of the --replace FMUs in a variant; exit code 1 on errors."""
    if not args.replace:
        raise ParameterError("check: give the FMUs to check with --replace COMPONENT=FILE")
    table, fit = check_replacements(args.ssp, args.variant, replacements(args))
    print(table.table(), end="")
    print("variants that can run with it: " + (", ".join(fit) or "none"))
    if table.errors:
        print(f"freefloat: error: {table.variant}: {table.summary()}", file=sys.stderr)
        return 1
    return 0


def fmus(args: argparse.Namespace) -> int:
    """The FMU set and SSP of a URDF robot (freefloat.robot.fmus)."""
    import numpy as np

    from freefloat import DIST_DIR
    from freefloat.robot.arrange import CHAPTER_BASE
    from freefloat.robot.chain import Body
    from freefloat.robot.fmus import Satellite, degrees, write_fmus
    from freefloat.robot.spatial import Placement, urdf_rpy_matrix

    def placement(xyz, rpy_deg) -> Placement | None:
        if xyz is None and rpy_deg is None:
            return None
        rpy = np.radians(rpy_deg) if rpy_deg is not None else np.zeros(3)
        return Placement(urdf_rpy_matrix(rpy), np.array(xyz if xyz is not None else [0, 0, 0],
                                                         dtype=float))

    satellite = None
    options = (args.base_mass, args.base_com, args.base_inertia, args.mount_xyz, args.mount_rpy)
    if any(o is not None for o in options):
        inertia = list(args.base_inertia or CHAPTER_BASE.inertia)
        inertia += [0.0] * (6 - len(inertia))
        base = Body(args.base_mass or CHAPTER_BASE.mass,
                    np.array(args.base_com or CHAPTER_BASE.com, dtype=float), np.array(inertia))
        satellite = Satellite(base, placement(args.mount_xyz, args.mount_rpy)
                              or Placement.identity())
    out = output_dir(args.out)
    w = write_fmus(args.urdf, args.ee, out, DIST_DIR,
                   ee_offset=placement(args.ee_xyz, args.ee_rpy), satellite=satellite,
                   q0_deg=args.q0)
    for line in w.notices:
        print(f"notice: {line}", file=sys.stderr)
    r = w.robot
    print(f"{r.name}: {r.n} joints from '{r.base_link}' to '{r.ee_link}', base "
          f"{r.base.mass:g} kg, q0 = ({degrees(w.q0)}) deg, Table 4 amplitude {w.amplitude:g} m")
    print(f"wrote {len(w.files)} files to {out}: " + ", ".join(
        str(f.relative_to(out)) for f in w.files if f.parent == out))
    return 0
