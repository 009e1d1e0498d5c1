"""Command line: parses arguments and dispatches; the work is done elsewhere in the package."""

from __future__ import annotations

import argparse
import math
import shlex
import sys
from typing import Callable, Sequence

import freefloat
from freefloat import DIST_DIR, __version__


def _positive(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not a number") from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"'{text}' is not a positive number")
    return value


def _count(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not an integer") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"'{text}' is not a positive integer")
    return value


def _replacement(text: str) -> tuple[str, str]:
    name, sep, path = text.partition("=")
    if not sep or not name.strip() or not path.strip():
        raise argparse.ArgumentTypeError(f"'{text}' is not COMPONENT=FILE.fmu")
    return name.strip(), path.strip()


def _replace_option(p: argparse.ArgumentParser) -> None:
    p.add_argument("--replace", action="append", default=[], type=_replacement,
                   metavar="COMPONENT=FILE",
                   help="run a user's FMI 2.0 co-simulation FMU in place of a component, e.g. "
                        "controller=my.fmu (repeatable; README 'Your own FMU')")


def _isolate_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--isolate", nargs="?", const=True, default=None, metavar="WHICH",
                   help="run FMUs in processes of their own, so that a crash or a hang is an "
                        "error, not the end of the run's process: the replaced ones (default, "
                        "or all without --replace), 'all', or component names (a,b)")
    p.add_argument("--timeout", type=_positive, metavar="S",
                   help="seconds an FMI call of an isolated FMU may take (default 60)")


class _Parser(argparse.ArgumentParser):
    """argparse with its errors on one line (usage is what --help is for)."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def _common(p: argparse.ArgumentParser, out: str) -> None:
    p.add_argument("--stop", type=_positive, metavar="T",
                   help="stop time in s (default: the SSD's DefaultExperiment)")
    p.add_argument("--step", type=_positive, metavar="H",
                   help="communication step in s (default: the FMUs' DefaultExperiment)")
    p.add_argument("--set", action="append", default=[], metavar="COMPONENT.VARIABLE=VALUE",
                   help="override a parameter of a component, e.g. plant.target.mass=50 "
                        "(repeatable)")
    p.add_argument("--out", default=out, metavar="DIR", help=f"output directory (default {out})")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    _replace_option(p)
    _isolate_options(p)


def _recording(p: argparse.ArgumentParser) -> None:
    p.add_argument("--record-interval", type=_positive, metavar="DT",
                   help="record every DT s (a whole number of steps; default every point); "
                        "the RMS of eq. 28 stays over every point")
    p.add_argument("--format", choices=["csv", "parquet", "both"], default="both",
                   help="result files: result.csv, result.parquet or both (default both)")


def _view_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--view", action="store_true",
                   help="also write DIR/replay.html, a 3D replay that opens offline in a "
                        "browser (records the base pose and joint angles it needs)")
    p.add_argument("--view-rate", type=_positive, default=30.0, metavar="FPS",
                   help="replay frames per simulated second (default 30)")


def _build_parser() -> argparse.ArgumentParser:
    # The package's one-line summary: this module's docstring is for readers of the code.
    parser = _Parser(prog="freefloat",
                     description=freefloat.__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"freefloat {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    run = sub.add_parser("run", help="run one variant of an SSP archive",
                         description="Run one system structure of an SSP archive and write "
                                     "DIR/result.parquet, result.csv and plots.")
    run.add_argument("ssp", help="the .ssp archive, e.g. dist/freefloat.ssp")
    run.add_argument("--variant", metavar="NAME",
                     help="the .ssd inside the archive (default SystemStructure)")
    _common(run, "out/run")
    run.add_argument("--record", action="append", metavar="NAME",
                     help="record only these outputs (component.variable, array names or "
                          "'*' patterns; repeatable; default all)")
    run.add_argument("--scenario", metavar="FILE",
                     help="an OSP scenario file (.json, .yml, .yaml): override, bias and reset "
                          "events at given times; its 'end' is the stop time unless --stop")
    _recording(run)
    run.add_argument("--real-time", type=_positive, nargs="?", const=1.0, metavar="FACTOR",
                     help="pace the run: simulated time follows the wall clock times FACTOR "
                          "(default 1); the numbers are those of the free run")
    _view_options(run)
    t4 = sub.add_parser("table4", help="the chapter's Table 4: three adaptation laws",
                        description="Run the Table 4 scenario for the laws none, gradient and "
                                    "composite (and composite_filtered with --sensing "
                                    "realistic); write table4.json, table4.md, CSVs and PNGs.")
    t4.add_argument("--ssp", default=str(DIST_DIR / "freefloat.ssp"),
                    help="the archive (default: dist/freefloat.ssp of this checkout)")
    t4.add_argument("--sensing", choices=["ideal", "realistic"], default="ideal",
                    help="ideal: the plant's signals (the sensor's identity defaults); "
                         "realistic: resources/sensing_realistic.ssv bound to the sensor, and "
                         "law 3 (composite_filtered) as a fourth row")
    _common(t4, "out/table4")
    _recording(t4)
    _view_options(t4)
    ck = sub.add_parser("check", help="check users' FMUs against a variant, without running",
                        description="Print the compatibility table of --replace FMUs in a "
                                    "variant (every connection matched by name, causality, "
                                    "type and unit) and the variants they can run in.")
    ck.add_argument("ssp", help="the .ssp archive, e.g. dist/freefloat.ssp")
    ck.add_argument("--variant", metavar="NAME",
                    help="the .ssd inside the archive (default SystemStructure)")
    _replace_option(ck)
    vw = sub.add_parser("view", help="write the 3D replay of a result directory",
                        description="Write DIR/replay.html: the runs of a result directory "
                                    "(of run or table4) replayed in 3D, one self-contained "
                                    "file that opens offline in a browser.")
    vw.add_argument("dir", metavar="RESULT_DIR", help="the --out directory of run or table4")
    vw.add_argument("--ssp", default=str(DIST_DIR / "freefloat.ssp"),
                    help="the archive whose plant start values draw the robot when the "
                         "directory has no parameters file (default: dist/freefloat.ssp)")
    vw.add_argument("--rate", type=_positive, default=30.0, metavar="FPS",
                    help="frames per simulated second (default 30)")
    vw.add_argument("--out", metavar="FILE", help="the page to write (default "
                                                  "RESULT_DIR/replay.html)")
    sw = sub.add_parser("sweep", help="a robustness study: many cases x variants on Dask",
                        description="Run every (case, variant) of a study file on a Dask "
                                    "cluster; write DIR/results.parquet, summary.json, "
                                    "summary.md and PNGs.")
    sw.add_argument("study", help="the study file (TOML), e.g. studies/targets.toml")
    sw.add_argument("--out", required=True, metavar="DIR", help="output directory")
    where = sw.add_mutually_exclusive_group()
    where.add_argument("--workers", type=_count, metavar="N",
                       help="worker processes of the local cluster (default: the cores)")
    where.add_argument("--scheduler", metavar="ADDRESS",
                       help="a running Dask scheduler, e.g. tcp://10.0.0.5:8786")
    sw.add_argument("--resume", action="store_true",
                    help="continue the sweep in DIR: run only the pairs it lacks")
    sw.add_argument("--batch", type=_count, metavar="K",
                    help="runs per Dask task (default: the study's batch, else about a second "
                         "of runs a task, from the run times measured)")
    sw.add_argument("--no-progress", action="store_true", help="no progress bar")
    _fmus_parser(sub)
    _capture_parser(sub)
    return parser


def _numbers(*counts: int) -> Callable[[str], list[float]]:
    """A comma-separated list of finite numbers with one of the given lengths."""
    def parse(text: str) -> list[float]:
        try:
            values = [float(t) for t in text.split(",")]
        except ValueError:
            raise argparse.ArgumentTypeError(f"'{text}' is not a comma-separated list of "
                                             "numbers") from None
        if len(values) not in counts or not all(math.isfinite(v) for v in values):
            raise argparse.ArgumentTypeError(
                f"'{text}' is not {' or '.join(map(str, counts))} finite numbers")
        return values
    return parse


def _fmus_parser(sub) -> None:
    p = sub.add_parser("fmus", help="the FMU set and SSP for a robot of a URDF file",
                       description="Write plant.fmu, controller.fmu, controller_gj.fmu, "
                                   "adaptation.fmu, trajectory.fmu, sensor.fmu, target.fmu, "
                                   "freefloat.ssp and variants/ for the robot of a URDF file "
                                   "(the shipped binaries; no compiler).")
    p.add_argument("urdf", help="the URDF file, e.g. robots/chapter.urdf")
    p.add_argument("--ee", required=True, metavar="LINK", help="the end-effector link")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory")
    p.add_argument("--ee-xyz", type=_numbers(3), metavar="X,Y,Z",
                   help="end-effector frame origin in the LINK frame (m)")
    p.add_argument("--ee-rpy", type=_numbers(3), metavar="R,P,Y",
                   help="end-effector frame rotation in the LINK frame (deg, URDF's order)")
    p.add_argument("--q0", type=_numbers(*range(1, 13)), metavar="DEG,...",
                   help="initial joint angles (deg; default: the chapter's q0 inside the "
                        "joint limits, refused where singular)")
    p.add_argument("--base-mass", type=_positive, metavar="KG",
                   help="mount the URDF's root on a satellite of this mass (default 140)")
    p.add_argument("--base-com", type=_numbers(3), metavar="X,Y,Z",
                   help="the satellite's CoM in its frame (m; default 0,0,0)")
    p.add_argument("--base-inertia", type=_numbers(3, 6), metavar="IXX,IYY,IZZ[,IXY,IYZ,IXZ]",
                   help="the satellite's inertia about its CoM (kg m2; default 18,20,22)")
    p.add_argument("--mount-xyz", type=_numbers(3), metavar="X,Y,Z",
                   help="the URDF root's origin in the satellite frame (m; default 0,0,0)")
    p.add_argument("--mount-rpy", type=_numbers(3), metavar="R,P,Y",
                   help="the URDF root's rotation in the satellite frame (deg, URDF's order)")


def _capture_parser(sub) -> None:
    p = sub.add_parser("capture", help="the capture: approach, grasp and adaptation (DESIGN §17)",
                       description="Run the capture scenario (scenarios/capture.json) with the "
                                   "composite law (variant Capture) and without adaptation "
                                   "(CaptureNoAdaptation); print per law the capture time, the "
                                   "impulse, the base's peak angular rate and the position RMS "
                                   "error after the grasp; write capture.json, capture.md, CSVs "
                                   "and PNGs.")
    p.add_argument("--ssp", default=str(DIST_DIR / "freefloat.ssp"),
                   help="the archive (default: dist/freefloat.ssp of this checkout)")
    p.add_argument("--stop", type=_positive, metavar="T",
                   help="stop time in s (default: the scenario's end)")
    p.add_argument("--step", type=_positive, metavar="H",
                   help="communication step in s (default: the FMUs' DefaultExperiment)")
    p.add_argument("--set", action="append", default=[], metavar="COMPONENT.VARIABLE=VALUE",
                   help="override a parameter of a component in both runs (repeatable)")
    p.add_argument("--out", default="out/capture", metavar="DIR",
                   help="output directory (default out/capture)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    _view_options(p)


def _dispatch(name: str) -> Callable[[argparse.Namespace], int]:
    if name == "capture":  # a module of its own (freefloat/cli/capture.py)
        from freefloat.cli.capture import capture
        return capture
    from freefloat.cli import commands  # heavy imports (numpy, matplotlib) only when needed
    return getattr(commands, name)


COMMANDS: dict[str, str] = {"run": "run", "table4": "table4", "sweep": "sweep", "view": "view",
                            "check": "check", "fmus": "fmus", "capture": "capture"}


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``freefloat`` console script; returns the process exit code."""
    parser = _build_parser()
    argv = list(sys.argv[1:] if argv is None else argv)
    args = parser.parse_args(argv)
    args.command_line = shlex.join(["freefloat", *map(str, argv)])  # for the result's metadata
    from freefloat.errors import FreeFloatError
    try:
        return _dispatch(COMMANDS[args.command])(args)
    except FreeFloatError as e:
        print(f"freefloat: error: {e}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:  # Ctrl-C: the command said what it kept
        return 130
    except OSError as e:  # a file that vanished or cannot be written, mid-run
        print(f"freefloat: error: {e.filename or ''}: {e.strerror or e}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
