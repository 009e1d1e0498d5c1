"""What the CLI commands do, given parsed arguments (cli.py only parses and dispatches)."""

from __future__ import annotations

import argparse
import logging
import shlex
import sys
import tempfile
import time
from pathlib import Path

from freefloat.cli.archives import archive_of
from freefloat.cosim.loading.archive import SspArchive
from freefloat.cosim.loading.pipeline import check_replacements
from freefloat.cosim.loading.replace import Check, group
from freefloat.cosim.master import Master, Recording, load_result
from freefloat.errors import FreeFloatError, OutputError, ParameterError
from freefloat.report.analysis import (
    ACTUAL,
    E_P,
    REFERENCE,
    error_columns,
    rms_of_run,
    rms_position_error,
    true_pi,
)
from freefloat.report.table4 import FIGURE_POINTS, run_table4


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


#: --format -> the files written
FORMATS = {"csv": ("csv",), "parquet": ("parquet",), "both": ("parquet", "csv")}


def recording(args: argparse.Namespace, out: Path, stem: str = "result") -> Recording:
    """The run's recording as the options ask: streamed to out, the RMS of eq. 28 kept."""
    return Recording(out=out, formats=FORMATS[args.format], interval=args.record_interval,
                     squares=[E_P], stem=stem,
                     metadata={"command": getattr(args, "command_line", "freefloat")})


def _figures(data, parameters: dict, out: Path) -> list[Path]:
    """The Table 4 figures when the run has their columns, else a generic plot."""
    from freefloat.report.plots import plot_errors, plot_estimates, plot_result, plot_trajectory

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


def notices(check: Check | None, system=None) -> None:
    """What a user should know of a replacement that passed its check, and of inputs that a
    parameter leaves unread or reads unconnected (the bound system's notices), on stderr."""
    for line in getattr(system, "notices", ()):
        print(f"notice: {line}", file=sys.stderr)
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
    _logging()
    out = output_dir(args.out)
    # One extraction for the start's probe and the run (its FMUs extracted once).
    with SspArchive(archive_of(args.ssp)) as archive:
        return _run(args, out, archive)


def _run(args: argparse.Namespace, out: Path, archive: SspArchive) -> int:
    from freefloat.cli.start import followed_start
    from freefloat.view.results import view_results, write_parameters

    overrides, moved = followed_start(archive, args.variant, args.set, replacements(args),
                                      args.isolate, args.timeout)
    if moved:
        print(f"notice: {moved}", file=sys.stderr)
    began = time.time() - 0.02  # file times come from a coarser clock (a tick behind)
    try:
        with Master(archive, args.variant, overrides, _record(args.record, args.view),
                    replace=replacements(args), isolate=args.isolate,
                    timeout=args.timeout) as m:
            notices(m.check, m.system)
            r = m.run(stop=args.stop, step=args.step, progress=_progress(args),
                      scenario=args.scenario, recording=recording(args, out),
                      real_time=args.real_time)
    except KeyboardInterrupt:
        print(f"freefloat: interrupted{_kept(out, began)}", file=sys.stderr)
        raise
    except FreeFloatError as e:  # the rows before it are in the files (an FMU's crash too)
        kept = _kept(out, began)
        if kept:
            e.args = (f"{e}{kept}",)  # the same error, its one line saying where they are
        raise
    files = list(r.files) + [write_parameters(out, r)]  # every file it wrote
    if args.plots:  # figures when asked: drawing them takes longer than the run's loop
        files += _plots(r, out)
    if args.view:
        files.append(view_results(out, {"run": r}, rate=args.view_rate,
                                  title=f"FreeFloat replay: {r.variant}", labels=[r.variant]))
    print(f"{r.variant}: {r.steps} steps of {r.step:g} s to t = {r.stop:g} s in "
          f"{r.wall_time:.2f} s ({r.steps / max(r.wall_time, 1e-9):.0f} steps/s)")
    if r.pacing is not None:
        p = r.pacing
        print(f"real time x{p['factor']:g}: largest lag {1e3 * p['max_lag']:.2f} ms, "
              f"{p['overrun_steps']} of {r.steps} steps overran")
    if line := _rms_line(r):
        print(line)
    for line in r.ignored:
        print(f"warning: parameter matches no FMU variable (ignored): {line}", file=sys.stderr)
    print("wrote " + ", ".join(str(f) for f in files))
    return 0


def _plots(r, out: Path) -> list[Path]:
    """run --plots: the figures from the result's rows, sampled."""
    data = r.table(max_points=FIGURE_POINTS)
    files = _figures(data, r.parameters, out)
    if r.changed:
        from freefloat.report.plots import plot_changes

        files.append(out / "scenario.png")
        plot_changes(data, r.changed, files[-1])
    return files


def _rms_line(r) -> str:
    """The run's figure of eq. 28: over every point from the running sum, else (a controller
    without e_p) over the recorded rows from the reference and actual positions."""
    if E_P in r.sums:
        every = "" if r.record_interval is None else \
            f", a running sum; recorded every {r.record_interval:g} s"
        return f"position RMS error (eq. 28, every point{every}): {rms_of_run(r):.6f} m"
    cols = error_columns(r.names)
    if cols is None or cols[0].startswith(E_P):
        return ""
    rms = rms_position_error(r.table(cols))
    every = "" if r.record_interval is None else f", the points every {r.record_interval:g} s"
    return f"position RMS error (eq. 28, from {REFERENCE} - {ACTUAL}{every}): {rms:.6f} m"


def _kept(out: Path, began: float) -> str:
    """After a run that ended early: where its rows are, if it wrote any (files older than
    the run are an earlier run's: this one failed before it opened its own)."""
    try:
        if (out / "result.json").stat().st_mtime < began:
            return ""
        r = load_result(out)
        if not len(r):
            return ""
        files = ", ".join(str(f) for f in r.files if f.suffix != ".json")
        return f" (the rows up to t = {r.stop:g} s are in {files})"
    except (FreeFloatError, OSError, KeyError, ValueError):
        return ""  # nothing was written: the error says why


def table4(args: argparse.Namespace) -> int:
    _logging()
    def starting(law: str, variant: str) -> None:
        print(f"law {law}: {variant}.ssd", file=sys.stderr, flush=True)

    from freefloat.cli.start import followed_start
    from freefloat.view import REPLAY_RECORD
    from freefloat.view.results import view_results, write_parameters

    out = output_dir(args.out)
    args.ssp = archive_of(args.ssp)  # or the --out folder of `freefloat fmus`
    overrides, moved = followed_start(args.ssp, None, args.set, replacements(args),
                                      args.isolate, args.timeout)
    if moved:
        print(f"notice: {moved}", file=sys.stderr)
    t = run_table4(args.ssp, out, overrides, step=args.step, stop=args.stop,
                   progress=_progress(args), on_start=starting, sensing=args.sensing,
                   record_extra=REPLAY_RECORD if args.view else (),
                   replace=replacements(args), isolate=args.isolate, timeout=args.timeout,
                   recording=lambda law: recording(args, out, f"result_{law}"))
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
    from freefloat.errors import ViewError
    from freefloat.view.results import view_directory

    if not Path(args.dir).is_dir():
        raise ViewError(f"{args.dir}: no such directory" if not Path(args.dir).exists() else
                        f"{args.dir}: not a directory (give the --out directory of run or "
                        "table4)")
    path = view_directory(args.dir, args.ssp, rate=args.rate, out=args.out)
    print(f"wrote {path} ({path.stat().st_size / 1e6:.1f} MB)")
    return 0


def sweep(args: argparse.Namespace) -> int:
    from freefloat.study.sweep import sweep as run_sweep  # Dask and pyarrow only for this command

    _logging()
    try:
        r = run_sweep(args.study, args.out, workers=args.workers, scheduler=args.scheduler,
                      resume=args.resume, batch=args.batch, progress=_progress(args),
                      cases=args.cases)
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


def _short(values) -> str:
    """Numbers as the shortest text that reads back to the same doubles."""
    values = values if hasattr(values, "__len__") else [values]
    return ",".join(repr(float(v)).removesuffix(".0") for v in values)


def _fmus_replay(args: argparse.Namespace, w) -> str:
    """The `freefloat fmus` command line with every choice written out (the defaults taken and
    the q0, amplitude and direction found): it writes the same set again. Numbers as
    --option=VALUE, so that a negative first number is not read as an option."""
    argv = ["freefloat", "fmus", args.urdf, "--ee", args.ee, "--out", args.out]
    argv += ["--ee2", args.ee2] if args.ee2 else []
    argv += ["--fmi", "3"] if args.fmi == 3 else []
    numbers = [("--ee-xyz", args.ee_xyz), ("--ee-rpy", args.ee_rpy)]
    numbers = [(flag, value) for flag, value in numbers if value is not None]
    if w.satellite is None:
        argv.append("--base-as-is")
    else:
        b = w.satellite.base
        numbers += [("--base-mass", b.mass), ("--base-com", b.com), ("--base-inertia", b.inertia),
                    ("--mount-xyz", args.mount_xyz or [0, 0, 0]),
                    ("--mount-rpy", args.mount_rpy or [0, 0, 0])]
    numbers += [("--q0", w.q0_deg), ("--amplitude", w.amplitude), ("--direction", w.direction)]
    argv += [f"--lock={name}={_short(value)}" for name, value in args.lock]
    argv += [f"--freeze={link}" for link in args.freeze]
    return shlex.join(argv + [f"{flag}={_short(value)}" for flag, value in numbers])


def fmus(args: argparse.Namespace) -> int:
    """The FMU set and SSP of a URDF robot (freefloat.robot.pipeline)."""
    import numpy as np

    from freefloat import DIST_DIR
    from freefloat.robot.geometry import Placement
    from freefloat.robot.model import Body
    from freefloat.robot.mount import CHAPTER_BASE, Satellite
    from freefloat.robot.pipeline import degrees, write_fmus

    def placement(xyz, rpy_deg) -> Placement | None:
        """--*-xyz (m) and --*-rpy (deg, URDF's convention, as an <origin> reads)."""
        if xyz is None and rpy_deg is None:
            return None
        return Placement.of_urdf_rpy(xyz if xyz is not None else [0, 0, 0],
                                     np.radians(rpy_deg) if rpy_deg is not None else np.zeros(3))

    satellite = None
    options = (args.base_mass, args.base_com, args.base_inertia, args.mount_xyz, args.mount_rpy)
    if any(o is not None for o in options):
        if args.base_as_is:
            raise ParameterError("fmus: --base-as-is takes the URDF's root as the spacecraft: "
                                 "give no --base-* or --mount-* option with it")
        inertia = list(args.base_inertia or CHAPTER_BASE.inertia)
        inertia += [0.0] * (6 - len(inertia))
        base = Body(args.base_mass or CHAPTER_BASE.mass,
                    np.array(args.base_com or CHAPTER_BASE.com, dtype=float), np.array(inertia))
        satellite = Satellite(base, placement(args.mount_xyz, args.mount_rpy)
                              or Placement.identity())
    out = output_dir(args.out)
    w = write_fmus(args.urdf, args.ee, out, DIST_DIR,
                   ee_offset=placement(args.ee_xyz, args.ee_rpy), satellite=satellite,
                   base_as_is=args.base_as_is, q0_deg=args.q0, amplitude=args.amplitude,
                   direction=args.direction, locks=dict(args.lock), freeze=args.freeze,
                   fmi=args.fmi, ee2=args.ee2)
    for line in w.notices:
        print(f"notice: {line}", file=sys.stderr)
    r = w.robot
    joints = f"{r.n} joints from '{r.base_link}' to '{r.ee_link}'" if r.serial else \
        f"{r.n} joints, {int(r.ee_chain().sum())} from '{r.base_link}' to '{r.ee_link}'"
    if r.ee2_joint:
        joints += (f", a second end-effector '{r.ee2_link}' on joint "
                   f"'{r.joints[r.ee2_joint - 1].name}'")
    print(f"{r.name}: {joints}, base "
          f"{r.base.mass:g} kg, q0 = ({degrees(w.q0)}) deg, Table 4 amplitude {w.amplitude:g} m")
    print(f"{w.q0_how}; every choice, to run again: {_fmus_replay(args, w)}")
    print(f"wrote {len(w.files)} files to {out}: " + _listing(out, w.files))
    if args.fmi == 3:
        print("FMI 3.0 FMUs, no SSP: freefloat.ssp (SSP 1.0) wires FMI 2.0 FMUs only; for it "
              "(and `freefloat run`), write the set again without --fmi 3"
              + (f" (the {out / 'freefloat.ssp'} there is of an earlier FMI 2.0 set)"
                 if (out / "freefloat.ssp").exists() else ""))
    return 0


def _listing(out: Path, files: list[Path]) -> str:
    """The files at the top of out by name, those in its folders counted per folder (so that
    the count said and the names listed agree)."""
    top = [str(f.relative_to(out)) for f in files if f.parent == out]
    below: dict[str, int] = {}
    for f in files:
        if f.parent != out:
            folder = f.relative_to(out).parts[0]
            below[folder] = below.get(folder, 0) + 1
    return ", ".join(top + [f"{d}/ ({n} file{'s' if n != 1 else ''})" for d, n in below.items()])
