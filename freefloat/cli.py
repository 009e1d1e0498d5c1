"""Command line: parses arguments and dispatches; the work is done elsewhere in the package."""

from __future__ import annotations

import argparse
import sys
from typing import Callable, Sequence

from freefloat import __version__


def _build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="freefloat", description=__doc__)
    parser.add_argument("--version", action="version", version=f"freefloat {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    return parser


COMMANDS: dict[str, Callable[[argparse.Namespace], int]] = {}


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``freefloat`` console script; returns the process exit code."""
    parser = _build_parser()
    args = parser.parse_args(argv)
    return COMMANDS[args.command](args)


if __name__ == "__main__":
    sys.exit(main())
