"""`freefloat capture`: the capture scenario (DESIGN §17) under the composite law and without
adaptation; the table, the figures and the replay."""

from __future__ import annotations

import argparse
import sys

from freefloat.cli.archives import archive_of
from freefloat.report.capture import run_capture


def capture(args: argparse.Namespace) -> int:
    from freefloat.cli.commands import _logging, _progress, output_dir
    from freefloat.view import REPLAY_RECORD
    from freefloat.view.results import view_results, write_parameters

    _logging()

    def starting(law: str, variant: str) -> None:
        print(f"law {law}: {variant}.ssd", file=sys.stderr, flush=True)

    out = output_dir(args.out)
    c = run_capture(archive_of(args.ssp), out, args.set, step=args.step, stop=args.stop,
                    progress=_progress(args), on_start=starting,
                    record_extra=REPLAY_RECORD if args.view else ())
    c.files += [write_parameters(out, r, law) for law, r in c.results.items()]
    if args.view:
        c.files.append(view_results(out, c.results, rate=args.view_rate,
                                    title="FreeFloat replay: the capture (DESIGN §17)",
                                    labels=list(c.results)))
    print("wrote " + ", ".join(str(f) for f in c.files))
    print()
    print(c.markdown, end="")
    return 0
