"""Benchmark of the dynamics core on trees (not a test): nanoseconds per call of what the plant
and the controllers evaluate per step, for the chapter's 7-joint robot through the core of a
base revision (before the tree code) and through today's, side by side, and for a 14-joint dual
arm through today's.

    .venv/bin/python bench/bench_dynamics_tree.py [--base REV] [--reps N] [--rounds R]

It compiles one small C++ driver (below) twice, against fmu/dynamics of the working tree and
against fmu/dynamics of REV (default: the merge base with main), with the compiler and flags of
the Release build (-O3 -DNDEBUG), then runs the two binaries in turn, R rounds, and prints the
ns per call of each group (thread CPU time, so that a loaded machine's preemptions do not count;
the fastest of the rounds, the least disturbed, and the median) and the ratio today / base.
Groups (each one the calls of fmu/plant/src/plant_dynamics.cpp and
fmu/controller/src/controller_*.cpp):
- plant rhs (acceleration): forwardKinematics + crba + nonLinearEffects
- plant rhs (torque): forwardKinematics + crba + forwardDynamics
- plant outputs: computeVelocities + computeJacobianTimeVariation + momentum + kineticEnergy +
  eeAcceleration (once per communication point)
- controller law: forwardKinematics + computeJacobian + crbaTopRows + coriolisMatrixTopRows +
  updateJacobianTimeVariation + invertedChainTaskRows
and the single algorithms crba, coriolisMatrix, invertedChain.
"""

from __future__ import annotations

import argparse
import os
import pathlib
import shlex
import statistics
import subprocess
import sys
import tarfile
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[1]

DRIVER = r"""
#include <algorithm>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <random>
#include <vector>
#include "freefloat/dynamics/api.hpp"
using namespace ff::dyn;

static double sink = 0;

static double cpuNs() {  // this thread's CPU time: the time the machine gave it, not the wall
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e9 * t.tv_sec + t.tv_nsec;
}

static Model dualArm() {  // 14 joints: two 7-joint arms of the chapter's links, the ee on arm 1
#ifdef FF_TREE
  RobotParams r;
  r.nj = 14;
  for (int i = 0; i < 7; ++i) {
    r.parent[i] = i;
    r.parent[7 + i] = i == 0 ? 0 : 7 + i;
    r.linkMass[7 + i] = r.linkMass[i];
    r.linkCom[7 + i] = r.linkCom[i];
    r.linkInertia[7 + i] = r.linkInertia[i];
    r.jointXyz[7 + i] = r.jointXyz[i];
    r.jointRpy[7 + i] = r.jointRpy[i];
  }
  r.jointXyz[7][0] = -r.jointXyz[0][0];  // the second arm on the other side of the base
  r.eeJoint = 7;
  return buildModel(r, TargetParams());
#else
  std::exit(3);
#endif
}

int main(int argc, char** argv) {
  const bool dual = argc > 1 && argv[1][0] == 'd';
  const long reps = argc > 2 ? std::atol(argv[2]) : 20000;
  const Model m = dual ? dualArm() : buildModel(RobotParams(), TargetParams());
  Data d(m);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1, 1);
  VecX q(m.nj), v(m.nv), tau(m.nv), vdot(m.nv), qdd(m.nj);
  for (int i = 0; i < m.nj; ++i) q[i] = 3 * u(rng), qdd[i] = u(rng);
  for (int i = 0; i < m.nv; ++i) v[i] = u(rng), tau[i] = u(rng), vdot[i] = u(rng);
  const Vec3 pb(0.1, 0.2, 0.3);
  const Quat Qb = Quat(0.9, 0.1, -0.2, 0.3).normalized();
  forwardKinematics(m, d, pb, Qb, q);
  std::vector<std::pair<const char*, std::function<void()>>> groups = {
      {"plant rhs (acceleration)", [&] {
         forwardKinematics(m, d, pb, Qb, q);
         crba(m, d);
         nonLinearEffects(m, d, v);
       }},
      {"plant rhs (torque)", [&] {
         forwardKinematics(m, d, pb, Qb, q);
         crba(m, d);
         forwardDynamics(m, d, v, tau);
       }},
      {"plant outputs", [&] {
         computeVelocities(m, d, v);
         computeJacobianTimeVariation(m, d, v);
         sink += momentum(m, d, v)[0] + kineticEnergy(m, d, v);
         sink += eeAcceleration(m, d, vdot)[0];
       }},
      {"controller law", [&] {
         forwardKinematics(m, d, pb, Qb, q);
         computeJacobian(m, d);
         crbaTopRows(m, d);
         coriolisMatrixTopRows(m, d, v);
         updateJacobianTimeVariation(m, d, v);
         invertedChainTaskRows(m, d);
       }},
      {"crba", [&] { crba(m, d); }},
      {"coriolisMatrix", [&] { coriolisMatrix(m, d, v); }},
      {"invertedChain", [&] { invertedChain(m, d); }},
  };
  crba(m, d);
  coriolisMatrix(m, d, v);
  computeJacobianTimeVariation(m, d, v);
  for (auto& [name, f] : groups) {
    for (long i = 0; i < reps / 10; ++i) f();  // warm up
    const double t0 = cpuNs();
    for (long i = 0; i < reps; ++i) f();
    const double ns = cpuNs() - t0;
    sink += d.M(0, 0);
    std::printf("%s\t%.1f\n", name, ns / reps);
  }
  return sink == 12345.678 ? 1 : 0;
}
"""


def build_flags(build_dir: pathlib.Path) -> tuple[str, list[str]]:
    """The C++ compiler and the Eigen include of the configured build (CMakeCache, flags.make)."""
    cache = (build_dir / "CMakeCache.txt").read_text()
    cxx = next(line.split("=", 1)[1] for line in cache.splitlines()
               if line.startswith("CMAKE_CXX_COMPILER:"))
    flags = (build_dir / "fmu/dynamics/CMakeFiles/freefloat_dynamics.dir/flags.make").read_text()
    inc = next(line.split("=", 1)[1] for line in flags.splitlines()
               if line.startswith("CXX_INCLUDES"))
    words = shlex.split(inc)
    system = [w for i, w in enumerate(words) if i > 0 and words[i - 1] == "-isystem"]
    return cxx, [a for s in system for a in ("-isystem", s)]


def compile_driver(cxx, includes, dynamics: pathlib.Path, out: pathlib.Path, tree: bool):
    sources = sorted(str(p) for p in (dynamics / "src").glob("*.cpp"))
    driver = out.with_suffix(".cpp")
    driver.write_text(DRIVER)
    cmd = [cxx, "-O3", "-DNDEBUG", "-std=c++17", *includes, f"-I{dynamics / 'include'}",
           f"-I{dynamics / 'src'}", *(["-DFF_TREE"] if tree else []), str(driver), *sources,
           "-o", str(out)]
    subprocess.run(cmd, check=True)


def run(binary, model, reps) -> dict[str, float]:
    out = subprocess.run([str(binary), model, str(reps)], check=True, capture_output=True,
                         text=True).stdout
    return {name: float(ns) for name, ns in (line.split("\t") for line in out.splitlines())}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--base", default=None, help="the base revision (default: merge base "
                                                     "with main)")
    parser.add_argument("--reps", type=int, default=20000, help="calls per group (default 20000)")
    parser.add_argument("--rounds", type=int, default=7, help="rounds, median (default 7)")
    args = parser.parse_args(argv)
    build_dir = pathlib.Path(os.environ.get("FREEFLOAT_BUILD_DIR", ROOT / "_build"))
    if not (build_dir / "CMakeCache.txt").is_file():
        parser.error(f"{build_dir}: not configured, run `make build`")
    base = args.base
    for ref in ("main", "origin/main"):
        if base:
            break
        found = subprocess.run(["git", "-C", str(ROOT), "merge-base", "HEAD", ref],
                               capture_output=True, text=True)
        base = found.stdout.strip() if found.returncode == 0 else None
    if not base:
        parser.error("no branch main or origin/main to compare with: give --base REV")
    cxx, includes = build_flags(build_dir)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        archive = tmp / "base.tar"
        subprocess.run(["git", "-C", str(ROOT), "archive", "-o", str(archive), base,
                        "fmu/dynamics"], check=True)
        with tarfile.open(archive) as tar:
            tar.extractall(tmp / "base", filter="data")
        today, before = tmp / "today", tmp / "base_driver"
        compile_driver(cxx, includes, ROOT / "fmu/dynamics", today, True)
        compile_driver(cxx, includes, tmp / "base/fmu/dynamics", before, False)
        rounds = {"base": [], "today": [], "dual": []}
        for _ in range(args.rounds):  # interleaved, so that the load of the machine is shared
            rounds["base"].append(run(before, "chapter", args.reps))
            rounds["today"].append(run(today, "chapter", args.reps))
            rounds["dual"].append(run(today, "dual", args.reps))
    print(f"CPU ns per call, {args.rounds} rounds of {args.reps} calls; base {base[:10]}; "
          f"load {os.getloadavg()[0]:.1f}")
    for label, pick in (("fastest round", min), ("median round", statistics.median)):
        fig = {k: {g: pick(r[g] for r in rs) for g in rs[0]} for k, rs in rounds.items()}
        print(f"\n{label:<26}{'7 joints base':>14}{'7 joints today':>16}{'today/base':>12}"
              f"{'14-joint dual arm':>19}{'dual/7':>8}")
        for g in fig["base"]:
            b, t, d = fig["base"][g], fig["today"][g], fig["dual"][g]
            print(f"{g:<26}{b:>14.0f}{t:>16.0f}{t / b:>12.3f}{d:>19.0f}{d / t:>8.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
