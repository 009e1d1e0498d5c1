"""The gradient case (SystemStructure.ssd) in every master we have, side by side in one run:
ours, OSP libcosim, Ecos (ecospy), the FMU container of fmu-manipulation-toolbox built from the
archive's SystemStructure.ssd (run by fmpy), fmpy's simulate_ssp (primed) and bench/monolithic
(the same models in one C++ loop, no FMI layer); then where our master's time goes.

    .venv/bin/python bench/bench_master.py [--ssp dist/freefloat.ssp] [--stop 20] [--runs 3]

Wall time is the stepping loop only (loading and initialization excluded) for every master
but simulate_ssp, which offers no hook (the whole call; primed start values, see
tests/py/interop.py: unprimed it fails at the first step). Each master runs --runs times,
interleaved, and the best run counts (the machine may be shared). cpu is the process CPU time
(every thread) of that loop where it runs in this process (ours, Ecos, the container), of the
whole call for libcosim and simulate_ssp (loading included), of the child for monolithic (its
short set-up included): on a shared machine the figure of the work. Ours is also given for the
whole call (import excluded, loading included) to show what the loop's figure leaves out.

Then the command a user types: `freefloat run` of the same case (its default outputs) as a
process, its wall time against the stepping loop's it reports, and ours' loop CPU against the
monolithic loop's.
The RMS column (chapter eq. 28) shows that all compute the same case; the Jacobi masters
(libcosim, Ecos, the container, simulate_ssp) hold the controller's command one step longer,
so theirs differs slightly. The container does not apply the .ssv bindings, which only restate
the FMU defaults.
"""

from __future__ import annotations

import argparse
import ctypes
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
# tests/py/interop.py: the other masters, run as the tests run them
sys.path.insert(0, str(ROOT / "tests" / "py"))

from interop import (  # noqa: E402
    ecos_scratch,
    initial_values,
    run_libcosim,
    run_simulate_ssp,
    started_slave,
)

from freefloat import DIST_DIR  # noqa: E402
from freefloat.cosim.master import Master, simulate  # noqa: E402
from freefloat.report.analysis import rms_position_error  # noqa: E402
from freefloat.report.table4 import VARIANTS  # noqa: E402

E_P = ["controller.e_p[1]", "controller.e_p[2]", "controller.e_p[3]"]


@dataclass
class Run:
    wall: float
    cpu: float | None
    steps: int
    rms: float
    call_cpu: float | None = None  # ours: the whole call's CPU, loading included


def rms_of(e: np.ndarray) -> float:
    """Chapter eq. (28) of an (N, 3) array of e_p."""
    return float(np.sqrt(np.mean(np.sum(e * e, axis=1))))


def ours(ssp: Path, stop: float, step: float) -> Run:
    c0 = time.process_time()
    with Master(ssp, record=["controller.e_p"]) as m:
        m.initialize(stop=stop, step=step, progress=False)
        c1, w1 = time.process_time(), time.perf_counter()
        m.step_until(stop)
        wall, cpu = time.perf_counter() - w1, time.process_time() - c1
        r = m.result()
    return Run(wall, cpu, r.steps, rms_position_error(r.data), time.process_time() - c0)


def cli_run(ssp: Path, runs: int) -> tuple[float, float, float]:
    """`freefloat run SSP` as a user runs it, best of runs: (process wall, the stepping loop's
    wall it prints, process CPU). Byte-compiled modules kept (in a temporary prefix) as a
    user's installation keeps them, whatever this environment says."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    best = (math.inf, math.inf, math.inf)
    with tempfile.TemporaryDirectory(prefix="ff-bench-run-") as tmp:
        env["PYTHONPYCACHEPREFIX"] = str(Path(tmp) / "pycache")
        cmd = [sys.executable, "-m", "freefloat", "run", str(ssp), "--out", str(Path(tmp) / "o"),
               "--no-progress"]
        for k in range(runs + 1):  # the first run byte-compiles the package: not counted
            c0, w0 = os.times(), time.perf_counter()
            out = subprocess.run(cmd, check=True, capture_output=True, text=True, env=env,
                                 cwd=ROOT).stdout
            wall, c1 = time.perf_counter() - w0, os.times()
            loop = float(out.split(" in ", 1)[1].split(" s", 1)[0])
            cpu = c1.children_user - c0.children_user + c1.children_system - c0.children_system
            if k and wall < best[0]:
                best = (wall, loop, cpu)
    return best


def libcosim(ssp: Path, stop: float, step: float) -> Run:
    c0 = time.process_time()
    r = run_libcosim(ssp, "SystemStructure", stop, step, E_P)
    return Run(r.wall_time, time.process_time() - c0, r.steps, rms_position_error(r.data))


def ecos(ssp: Path, stop: float, step: float) -> Run:
    from ecospy.EcosSimulation import EcosSimulation
    n = round(stop / step)
    with ecos_scratch() as tmp:
        csv = tmp / "ecos.csv"
        with EcosSimulation(step_size=step, ssp_path=str(ssp)) as sim:
            sim.add_csv_writer(str(csv), identifiers=[f"controller::e_p[{i}]" for i in (1, 2, 3)])
            sim.init()
            c0, w0 = time.process_time(), time.perf_counter()
            sim.step(n)
            wall, cpu = time.perf_counter() - w0, time.process_time() - c0
            sim.terminate()
        data = np.genfromtxt(csv, delimiter=",", names=True)
    cols = [c for c in data.dtype.names if "e_p" in c]
    return Run(wall, cpu, n, rms_of(np.column_stack([data[c] for c in cols])))


def build_container(ssp: Path, workdir: Path) -> Path:
    """fmucontainer's SSP reader: SystemStructure.ssd only, no bindings, the FMUs initialized
    in the order of the SSD (plant, controller, adaptation, trajectory, sensor). e_p is exposed
    as outputs of the container so that its RMS can be computed."""
    from fmu_manipulation_toolbox.assembly import Assembly
    local = workdir / "freefloat.ssp"
    shutil.copy(ssp, local)
    assembly = Assembly(local.name, fmu_directory=workdir, default_step_size=None)
    for i in (1, 2, 3):
        assembly.root.add_output("controller.fmu", f"e_p[{i}]", f"e_p_{i}")
    assembly.make_fmu()
    fmu = workdir / "freefloat.fmu"
    if not fmu.is_file():
        raise RuntimeError(f"fmucontainer made no {fmu}")
    return fmu


def container(fmu: Path, stop: float, step: float) -> Run:
    from fmpy import extract
    unzip = extract(str(fmu))
    try:
        slave, md = started_slave(unzip, "c")
        vr = {v.name: v.valueReference for v in md.modelVariables}
        out = [vr[f"e_p_{i}"] for i in (1, 2, 3)]
        n = round(stop / step)
        e = np.empty((n + 1, 3))
        vrs = (ctypes.c_uint * 3)(*out)
        buf = (ctypes.c_double * 3)()
        get, do = slave.fmi2GetReal, slave.fmi2DoStep
        comp = slave.component
        c0, w0 = time.process_time(), time.perf_counter()
        for k in range(n + 1):
            get(comp, vrs, 3, buf)
            e[k] = buf[:]
            if k < n:
                do(comp, k * step, step, 1)
        wall, cpu = time.perf_counter() - w0, time.process_time() - c0
        slave.terminate()
        slave.freeInstance()
    finally:
        shutil.rmtree(unzip, ignore_errors=True)
    return Run(wall, cpu, n, rms_of(e))


def fmpy_ssp(ssp: Path, stop: float, step: float, prime: dict[str, float]) -> Run:
    c0 = time.process_time()
    r = run_simulate_ssp(ssp, stop, step, E_P, prime=prime)
    return Run(r.wall_time, time.process_time() - c0, r.steps, rms_position_error(r.data))


def monolithic(exe: Path, stop: float, step: float) -> Run:
    c0 = os.times()
    out = subprocess.run([str(exe), "--law", "gradient", "--stop", repr(stop), "--step",
                          repr(step)], check=True, capture_output=True, text=True).stdout
    c1 = os.times()
    f = dict(item.split("=", 1) for item in out.split())
    # the child's CPU time includes its (short) set-up
    return Run(float(f["wall"]), c1.children_user - c0.children_user, int(f["steps"]),
               float(f["rms"]))


def timed_calls(ssp: Path | str, variant: str | None, record: list[str], stop: float,
                step: float | None) -> tuple[dict[str, float], int, float, str]:
    """One run of a variant in which the C loop reads a clock around every FMU call: the
    seconds spent in each call, the steps, the loop's wall time and the schedule."""
    with Master(ssp, variant, record=record) as m:
        m.initialize(stop=stop, step=step, progress=False)
        if m._stepper is None:
            raise RuntimeError("the C stepping loop is not built (pip install -e .)")
        m._stepper.time_calls()
        w0 = time.perf_counter()
        m.step_until(stop)
        wall = time.perf_counter() - w0
        return m._stepper.call_seconds(m.order), m.n, wall, m.schedule.describe()


def breakdown(ssp: Path, stop: float, step: float) -> list[tuple[str, float]]:
    """µs per macro step inside each FMU call of our master, and the rest (the master's own:
    the C loop's transfers and checks, the recording, and the Python around it), from one run
    in which the C loop reads a clock around every FMU call (~50 ns a call, counted in the
    calls)."""
    spent, n, wall, _ = timed_calls(ssp, None, ["controller.e_p"], stop, step)
    rows = [(k, v / n * 1e6) for k, v in spent.items() if v > 0]
    rows.append(("master (the rest)", (wall - sum(spent.values())) / n * 1e6))
    rows.append(("total", wall / n * 1e6))
    return rows


def table4_walls(ssp: Path, stop: float, step: float, runs: int) -> dict[str, float]:
    """Stepping-loop wall time of each Table 4 run (none, gradient, composite), as the table4
    command runs them (every output recorded), best of `runs`."""
    best: dict[str, float] = {}
    for _ in range(runs):
        for law in ("none", "gradient", "composite"):
            r = simulate(ssp, VARIANTS[law], stop=stop, step=step, progress=False)
            best[law] = min(best.get(law, math.inf), r.wall_time)
    return best


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--ssp", default=str(DIST_DIR / "freefloat.ssp"))
    p.add_argument("--stop", type=float, default=20.0, help="simulated seconds (default 20)")
    p.add_argument("--step", type=float, default=1e-3, help="communication step (default 1 ms)")
    p.add_argument("--runs", type=int, default=3, help="runs of each master, best counts")
    build = Path(os.environ.get("FREEFLOAT_BUILD_DIR", ROOT / "_build"))
    p.add_argument("--monolithic", default=str(build / "bench" / "monolithic"))
    args = p.parse_args(argv)
    ssp = Path(args.ssp)
    for path in (ssp, Path(args.monolithic)):
        if not path.is_file():
            p.error(f"{path} not found: run `make build`")
    work = Path(tempfile.mkdtemp(prefix="ff-bench-"))
    try:
        fmu = build_container(ssp, work)
        prime = initial_values(ssp, args.step)
        masters: dict[str, Callable[[], Run]] = {
            "freefloat (Gauss-Seidel)": lambda: ours(ssp, args.stop, args.step),
            "OSP libcosim (Jacobi)": lambda: libcosim(ssp, args.stop, args.step),
            "Ecos / ecospy (Jacobi)": lambda: ecos(ssp, args.stop, args.step),
            "FMU container (Jacobi)": lambda: container(fmu, args.stop, args.step),
            "fmpy simulate_ssp (Jacobi)": lambda: fmpy_ssp(ssp, args.stop, args.step, prime),
            "monolithic C++ (no FMI)": lambda: monolithic(Path(args.monolithic), args.stop,
                                                           args.step),
        }
        best: dict[str, Run] = {}
        for _ in range(args.runs):  # interleaved: each round runs every master once
            for name, run in masters.items():
                r = run()
                if name not in best or r.wall < best[name].wall:
                    best[name] = r
        rows = breakdown(ssp, args.stop, args.step)
        cli = cli_run(ssp, args.runs)
        t4 = table4_walls(ssp, args.stop, args.step, args.runs)
    finally:
        shutil.rmtree(work, ignore_errors=True)

    print(f"gradient case, {args.stop:g} s at {args.step * 1e3:g} ms, best of {args.runs} "
          "interleaved runs")
    print(f"{'master':28s} {'steps':>7s} {'wall [s]':>9s} {'cpu [s]':>8s} {'steps/s':>9s} "
          f"{'vs ours':>8s} {'RMS [m]':>12s}")
    base = best["freefloat (Gauss-Seidel)"]
    for name, r in best.items():
        rate = r.steps / r.wall
        cpu = f"{r.cpu:8.2f}" if r.cpu is not None else f"{'-':>8s}"
        print(f"{name:28s} {r.steps:7d} {r.wall:9.3f} {cpu} {rate:9.0f} "
              f"{rate / (base.steps / base.wall):7.2f}x {r.rms:12.9f}")
    mono = best["monolithic C++ (no FMI)"]
    print(f"\nours, CPU: the loop {base.cpu:.3f} s = {base.cpu / mono.cpu:.2f}x the monolithic "
          f"loop's {mono.cpu:.3f} s (the whole call, loading included: {base.call_cpu:.3f} s)")
    wall, loop, cpu = cli
    print(f"`freefloat run` (default outputs), best of {args.runs}: {wall:.3f} s of process "
          f"wall time = {wall / loop:.2f}x the stepping loop's {loop:.2f} s it reports; process "
          f"CPU {cpu:.3f} s = {cpu / loop:.2f}x (on a busy machine the wall time also holds "
          "the waits for a core)")
    print("\nours, µs per macro step (one run with timed FMU calls):")
    for key, us in rows:
        print(f"  {key:28s} {us:8.2f}")
    print(f"\nTable 4, stepping-loop wall time of each run (best of {args.runs}), every output "
          "recorded:")
    for law, wall in t4.items():
        print(f"  {law:12s} {wall:7.3f} s")
    print(f"  {'together':12s} {sum(t4.values()):7.3f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
