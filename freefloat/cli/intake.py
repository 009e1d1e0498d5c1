"""`freefloat fmus`'s options: the FMU set and SSP of a URDF robot (freefloat/robot)."""

from __future__ import annotations

import argparse
import math
from typing import Callable

#: freefloat.robot.tree.MAX_JOINTS (not imported: parsing a command loads no numpy).
MAX_JOINTS = 24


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


def _lock(text: str) -> tuple[str, float]:
    name, sep, value = text.partition("=")
    try:
        number = float(value)
    except ValueError:
        number = math.nan
    if not sep or not name.strip() or not math.isfinite(number):
        raise argparse.ArgumentTypeError(f"'{text}' is not JOINT=VALUE (VALUE a number)")
    return name.strip(), number


def fmus_parser(sub, _positive: Callable[[str], float]) -> None:
    """The subcommand `fmus`: its options (freefloat.cli.commands.fmus runs it); _positive:
    the command line's type of a positive number (freefloat.cli.main)."""
    p = sub.add_parser("fmus", help="the FMU set and SSP for a robot of a URDF file",
                       description="Write plant.fmu, controller.fmu, controller_gj.fmu, "
                                   "adaptation.fmu, trajectory.fmu, sensor.fmu, target.fmu, "
                                   "freefloat.ssp and variants/ for the robot of a URDF file "
                                   "(the shipped binaries; no compiler).")
    p.add_argument("urdf", help="the URDF file, e.g. robots/chapter.urdf")
    p.add_argument("--ee", required=True, metavar="LINK",
                   help="the end-effector link: any link but the root (what hangs off it is "
                        "lumped into it)")
    p.add_argument("--ee2", metavar="LINK2",
                   help="a second end-effector link, on a branch off the chain to --ee (DESIGN "
                        "§18): the controllers' second pose task, below the held target's; "
                        "the SSP's component trajectory2 (trajectory.fmu again) gives its "
                        "reference, by default its pose at q0 held (--set trajectory2.A=M moves "
                        "it along u as Table 4 moves the first)")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory")
    p.add_argument("--fmi", type=int, choices=(2, 3), default=2,
                   help="the FMI version of the FMUs (default 2); 3: their FMI 3.0 forms, "
                        "arrays of the joint count, and no freefloat.ssp or variants/ (SSP 1.0 "
                        "wires FMI 2.0 FMUs only)")
    p.add_argument("--ee-xyz", type=_numbers(3), metavar="X,Y,Z",
                   help="end-effector frame origin in the LINK frame (m)")
    p.add_argument("--ee-rpy", type=_numbers(3), metavar="R,P,Y",
                   help="end-effector frame rotation in the LINK frame (deg, URDF's order)")
    p.add_argument("--q0", type=_numbers(*range(1, MAX_JOINTS + 1)), metavar="DEG,...",
                   help="initial joint angles (deg; refused where singular; default: found by "
                        "a deterministic search inside the joint limits less a tenth of each "
                        "range, the chapter's q0 first, for a well-conditioned end-effector "
                        "Jacobian at q0 and along the Table 4 motion of the largest amplitude)")
    p.add_argument("--amplitude", type=_positive, metavar="M",
                   help="the Table 4 motion's amplitude (m; default: the largest of 0.3, 0.2, "
                        "0.15, 0.1, 0.05 whose run without adaptation stays in the workspace)")
    p.add_argument("--direction", type=_numbers(3), metavar="X,Y,Z",
                   help="the Table 4 motion's direction in the world frame (normalized; "
                        "default: from the base CoM to the target CoM at q0)")
    p.add_argument("--lock", action="append", default=[], type=_lock, metavar="JOINT=VALUE",
                   help="lock a revolute or continuous (VALUE in deg) or prismatic (m) joint at "
                        "VALUE, on the chain or off it: what it carries is lumped into the body "
                        "it hangs from (repeatable)")
    p.add_argument("--freeze", action="append", default=[], metavar="LINK",
                   help="fold the branch from LINK down into the body it hangs from, its joints "
                        "at zero (repeatable; every other branch is active, DESIGN §18)")
    base = p.add_argument_group(
        "base", "the URDF's root link is mounted on a satellite: by default the chapter's (140 kg, "
        "CoM at its origin, inertia diag(18, 20, 22) kg m2 about it, the root's frame at the "
        "satellite's origin; DESIGN §13); each --base-*/--mount-* option changes one number of "
        "it; --base-as-is mounts it on nothing")
    base.add_argument("--base-mass", type=_positive, metavar="KG",
                      help="the satellite's mass (kg; default 140)")
    base.add_argument("--base-com", type=_numbers(3), metavar="X,Y,Z",
                      help="the satellite's CoM in its frame (m; default 0,0,0)")
    base.add_argument("--base-inertia", type=_numbers(3, 6), metavar="IXX,IYY,IZZ[,IXY,IYZ,IXZ]",
                      help="the satellite's inertia about its CoM (kg m2; default 18,20,22)")
    base.add_argument("--mount-xyz", type=_numbers(3), metavar="X,Y,Z",
                      help="the URDF root's origin in the satellite frame (m; default 0,0,0)")
    base.add_argument("--mount-rpy", type=_numbers(3), metavar="R,P,Y",
                      help="the URDF root's rotation in the satellite frame (deg, URDF's order; "
                           "default 0,0,0)")
    base.add_argument("--base-as-is", action="store_true",
                      help="no satellite: the URDF's root link is the spacecraft (its own mass "
                           "and inertia are the base's), e.g. robots/chapter.urdf")
