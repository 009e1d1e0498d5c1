"""Command line: parses arguments and dispatches; the work is done elsewhere in the package."""

from __future__ import annotations

import argparse
import difflib
import math
import shlex
import sys
from typing import Callable, Sequence

import freefloat
from freefloat import DIST_DIR, __version__
from freefloat.cli.intake import fmus_parser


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


def _cases(text: str) -> int | list[int]:
    """--cases: N (the first N cases) or a selection 'i,j,k-l' (case numbers from 0)."""
    if text.strip().isdigit():
        return _count(text)
    picked: list[int] = []
    for part in text.split(","):
        a, sep, b = part.strip().partition("-")
        if not a.isdigit() or (sep and not b.isdigit()) or (sep and int(b) < int(a)):
            raise argparse.ArgumentTypeError(f"'{text}' is not N or a list of case numbers "
                                             "and ranges such as 0,3,10-12")
        picked += range(int(a), int(b or a) + 1)
    return list(dict.fromkeys(picked))


def _replacement(text: str) -> tuple[str, str]:
    name, sep, path = text.partition("=")
    if not sep or not name.strip() or not path.strip():
        raise argparse.ArgumentTypeError(f"'{text}' is not COMPONENT=FILE.fmu")
    return name.strip(), path.strip()


def _replace_option(p: argparse.ArgumentParser) -> None:
    p.add_argument("--replace", action="append", default=[], type=_replacement,
                   metavar="COMPONENT=FILE",
                   help="run a user's FMI 2.0 co-simulation FMU in place of a component, e.g. "
                        "controller=my.fmu (repeatable; docs/own-fmu.md)")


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


def _recording(p: argparse.ArgumentParser, default: str = "both") -> None:
    p.add_argument("--record-interval", type=_positive, metavar="DT",
                   help="record every DT s (a whole number of steps; default every point); "
                        "the RMS of eq. 28 stays over every point")
    p.add_argument("--format", choices=["csv", "parquet", "both"], default=default,
                   help=f"result files: result.csv, result.parquet or both (default {default})")


#: What `--variant` takes beside the .ssd names (freefloat.cosim.loading.archive.ALIASES).
VARIANT_HELP = ("the variant: a law (none, gradient, composite, composite_filtered) or gj, or "
                "the .ssd name inside the archive (default SystemStructure, the gradient law)")
SSP = str(DIST_DIR / "freefloat.ssp")

EPILOG = """\
where to start:
  freefloat run                      the gradient law's 20 s case (dist/freefloat.ssp)
  freefloat run --variant composite --plots --format both
                                     another law, with its figures and result.csv
  freefloat table4                   the chapter's Table 4: the three laws side by side
  freefloat COMMAND --help           the options of a command
The README's first screen shows these and where to go next."""


def _view_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--view", action="store_true",
                   help="also write DIR/replay.html, a 3D replay that opens offline in a "
                        "browser (records the base pose and joint angles it needs)")
    p.add_argument("--view-rate", type=_positive, default=30.0, metavar="FPS",
                   help="replay frames per simulated second (default 30)")


def _build_parser() -> argparse.ArgumentParser:
    # The package's one-line summary: this module's docstring is for readers of the code.
    parser = _Parser(prog="freefloat", description=freefloat.__doc__.splitlines()[0],
                     epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"freefloat {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    run = sub.add_parser("run", help="run one variant of an SSP archive",
                         description="Run one system structure of an SSP archive and write "
                                     "DIR/result.parquet and result.json (result.csv with "
                                     "--format csv or both, figures with --plots).")
    run.add_argument("ssp", nargs="?", default=SSP, help="the .ssp archive, or the --out folder of "
                     "`freefloat fmus` (default: dist/freefloat.ssp of this checkout)")
    run.add_argument("--variant", metavar="NAME", help=VARIANT_HELP)
    _common(run, "out/run")
    run.add_argument("--record", action="append", metavar="NAME",
                     help="record only these outputs (component.variable, array names or "
                          "'*' patterns; repeatable; default all)")
    run.add_argument("--scenario", metavar="FILE",
                     help="an OSP scenario file (.json, .yml, .yaml): override, bias and reset "
                          "events at given times; its 'end' is the stop time unless --stop")
    _recording(run, default="parquet")
    run.add_argument("--plots", action="store_true",
                     help="also draw the figures: trajectory.png, error.png, estimates.png "
                          "(result.png for another system) and scenario.png")
    run.add_argument("--real-time", type=_positive, nargs="?", const=1.0, metavar="FACTOR",
                     help="pace the run: simulated time follows the wall clock times FACTOR "
                          "(default 1); the numbers are those of the free run")
    _view_options(run)
    t4 = sub.add_parser("table4", help="the chapter's Table 4: three adaptation laws",
                        description="Run the Table 4 scenario for the laws none, gradient and "
                                    "composite (and composite_filtered with --sensing "
                                    "realistic); write table4.json, table4.md, CSVs and PNGs.")
    t4.add_argument("--ssp", default=SSP,
                    help="the archive, or the --out folder of `freefloat fmus` (its "
                         "freefloat.ssp; default: dist/freefloat.ssp of this checkout)")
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
    ck.add_argument("ssp", nargs="?", default=SSP,
                    help="the .ssp archive (default: dist/freefloat.ssp of this checkout)")
    ck.add_argument("--variant", metavar="NAME", help=VARIANT_HELP)
    _replace_option(ck)
    vw = sub.add_parser("view", help="write the 3D replay of a result directory",
                        description="Write DIR/replay.html: the runs of a result directory "
                                    "(of run or table4) replayed in 3D, one self-contained "
                                    "file that opens offline in a browser.")
    vw.add_argument("dir", metavar="RESULT_DIR", help="the --out directory of run or table4")
    vw.add_argument("--ssp", default=SSP,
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
    sw.add_argument("--cases", type=_cases, metavar="N|LIST",
                    help="run only some cases: the first N, or a list of case numbers and "
                         "ranges from 0 (e.g. 0,3,10-12)")
    sw.add_argument("--no-progress", action="store_true", help="no progress bar")
    fmus_parser(sub, _positive)
    _capture_parser(sub)
    return parser


def _capture_parser(sub) -> None:
    p = sub.add_parser("capture", help="the capture: approach, grasp and adaptation (DESIGN §17)",
                       description="Run scenarios/capture.json with the composite law "
                                   "(Capture) and without adaptation (CaptureNoAdaptation); print "
                                   "per law the capture time, the impulse, the base's peak angular "
                                   "rate and the position RMS error after the grasp; write "
                                   "capture.json, capture.md, CSVs and PNGs.")
    p.add_argument("--ssp", default=SSP, help="the archive, or the --out folder of `freefloat "
                   "fmus` (default: dist/freefloat.ssp of this checkout)")
    p.add_argument("--stop", type=_positive, metavar="T",
                   help="stop time in s (default: the scenario's end)")
    p.add_argument("--step", type=_positive, metavar="H",
                   help="communication step in s (default: the FMUs' DefaultExperiment)")
    p.add_argument("--set", action="append", default=[], metavar="COMPONENT.VARIABLE=VALUE",
                   help="override a parameter of a component in both runs (repeatable)")
    p.add_argument("--out", default="out/capture", metavar="DIR", help="output dir (%(default)s)")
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


def _subparser(parser: argparse.ArgumentParser, command: str) -> argparse.ArgumentParser:
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return action.choices[command]


def _unknown(parser: argparse.ArgumentParser, command: str, extra: list[str]) -> None:
    """Exits naming the arguments the command does not take, each option with the closest
    one it has ("did you mean --variant?")."""
    sub = _subparser(parser, command)
    options = [o for a in sub._actions for o in a.option_strings if o.startswith("--")]
    said = []
    for arg in extra:
        name = arg.split("=", 1)[0]
        close = difflib.get_close_matches(name, options, n=1, cutoff=0.6) \
            if name.startswith("-") else []
        said.append(f"{arg} (did you mean {close[0]}?)" if close else arg)
    sub.error(f"unrecognized arguments: {' '.join(said)}")


#: The commands that run FMUs in their own process: watched by a parent (supervise.py).
WATCHED = ("run", "table4")


def main(argv: Sequence[str] | None = None, supervise: bool | None = None) -> int:
    """Entry point of the ``freefloat`` console script; returns the process exit code.

    Parameters:
        argv: the arguments (default sys.argv[1:]).
        supervise: run `run` and `table4` in a child process that a crashing FMU may take
            down (cli/supervise.py); default: when called as the console script (no argv).
    """
    parser = _build_parser()
    watch = argv is None if supervise is None else supervise
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0].startswith("-") and argv[0] not in ("-h", "--help", "--version"):
        # an option before the command: the command's, or a typo of --help or --version
        close = difflib.get_close_matches(argv[0].split("=")[0], ["--help", "--version"], n=1)
        parser.error(f"unrecognized arguments: {argv[0]}" + (f" (did you mean {close[0]}?)"
                     if close else " (options go after the command: freefloat COMMAND ...)"))
    args, extra = parser.parse_known_args(argv)
    if extra:
        _unknown(parser, args.command, extra)
    args.command_line = shlex.join(["freefloat", *map(str, argv)])  # for the result's metadata
    if watch and args.command in WATCHED:
        from freefloat.cli.supervise import supervised

        return supervised(lambda: _execute(args), args.out)
    return _execute(args)


def _execute(args: argparse.Namespace) -> int:
    """The command, its errors as one line on stderr and an exit code."""
    from freefloat.errors import FreeFloatError
    try:
        return _dispatch(COMMANDS[args.command])(args)
    except FreeFloatError as e:
        print(f"freefloat: error: {e}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:  # Ctrl-C: the command said what it kept
        return 130
    except BrokenPipeError:  # `freefloat run | head`: the reader has what it wanted
        sys.stderr.close()
        return 141
    except OSError as e:  # a file that vanished or cannot be written, mid-run
        where = f"{e.filename}: " if e.filename else ""
        print(f"freefloat: error: {where}{e.strerror or e}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
