"""Wall time and macro steps per second of the gradient case (SystemStructure.ssd) with our
master, OSP libcosim and fmpy's simulate_ssp, side by side in one run.

    .venv/bin/python bench/bench_master.py [--ssp dist/freefloat.ssp] [--stop 2] [--step 0.001]

Wall time is the stepping loop only for ours and libcosim (loading excluded) and the whole
call for simulate_ssp (it offers no other hook). simulate_ssp runs with primed start values
(see bench/interop.py): unprimed it fails at the first step. The RMS column (chapter eq. 28
over the run) shows that the three compute the same case.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from interop import initial_values, run_libcosim, run_simulate_ssp  # noqa: E402

from freefloat import DIST_DIR  # noqa: E402
from freefloat.analysis import rms_position_error  # noqa: E402
from freefloat.master import simulate  # noqa: E402

E_P = ["controller.e_p[1]", "controller.e_p[2]", "controller.e_p[3]"]


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--ssp", default=str(DIST_DIR / "freefloat.ssp"))
    p.add_argument("--stop", type=float, default=2.0, help="simulated seconds (default 2)")
    p.add_argument("--step", type=float, default=1e-3, help="communication step (default 1 ms)")
    args = p.parse_args(argv)

    ours = simulate(args.ssp, stop=args.stop, step=args.step, record=["controller.e_p"],
                    progress=False)
    rows = [("freefloat (Gauss-Seidel)", ours.steps, ours.wall_time,
             rms_position_error(ours.data))]
    cosim = run_libcosim(args.ssp, "SystemStructure", args.stop, args.step, E_P)
    rows.append(("OSP libcosim (Jacobi)", cosim.steps, cosim.wall_time,
                 rms_position_error(cosim.data)))
    fmpy = run_simulate_ssp(args.ssp, args.stop, args.step, E_P,
                            prime=initial_values(args.ssp, args.step))
    rows.append(("fmpy simulate_ssp (Jacobi)", fmpy.steps, fmpy.wall_time,
                 rms_position_error(fmpy.data)))

    print(f"gradient case, {args.stop:g} s at {args.step * 1e3:g} ms")
    print(f"{'master':28s} {'steps':>7s} {'wall [s]':>9s} {'steps/s':>9s} {'vs ours':>8s} "
          f"{'RMS [m]':>10s}")
    base = ours.steps / ours.wall_time
    for name, steps, wall, rms in rows:
        rate = steps / wall
        print(f"{name:28s} {steps:7d} {wall:9.2f} {rate:9.0f} {rate / base:7.2f}x {rms:10.6f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
