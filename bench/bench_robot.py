"""What a URDF robot costs: `freefloat fmus` itself, and the per-step cost of its FMUs.

    .venv/bin/python bench/bench_robot.py [--runs 3]

Prints the time of the q0 search (freefloat/robot/search.py, no --q0) on robots of
example-robot-data taken with no option (Kinova, Talos' left arm, the Z1 on the B1, TIAGo with
its torso locked), best of --runs; the wall time of `freefloat fmus` for robots/chapter.urdf,
the Panda and the UR5 (the amplitude search runs the motion without adaptation once per
amplitude tried), then the
stepping loop of our master (loading and initialization excluded, SimulationResult.wall_time)
on the gradient variant over 20 s at 1 ms: dist/freefloat.ssp, the chapter's generated set (the
same binaries: the figure should be the same within the machine's noise), the Panda's (7
joints) and the UR5's (6 joints, the same binaries with a table of 6: it should cost no more
than the 7-joint sets). Best of --runs, interleaved (the machine may be shared).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from freefloat.cosim.master import simulate  # noqa: E402
from freefloat.robot.geometry import Placement  # noqa: E402
from freefloat.robot.mount import CHAPTER_BASE  # noqa: E402
from freefloat.robot.pipeline import Satellite, write_fmus  # noqa: E402

ROBOTS = {"chapter": (ROOT / "robots" / "chapter.urdf", "ee", {"base_as_is": True}),
          "panda": (ROOT / "robots" / "panda" / "panda.urdf", "panda_hand_tcp",
                    {"satellite": Satellite(CHAPTER_BASE,
                                            Placement(np.eye(3), np.array([0.3, 0.0, 0.5]))),
                     "q0_deg": [0, -45, 0, -135, 0, 90, 45]}),
          "ur5": (ROOT / "robots" / "ur5" / "ur5_robot.urdf", "ee_link",
                  {"satellite": Satellite(CHAPTER_BASE,
                                          Placement(np.eye(3), np.array([0.3, 0.0, 0.5])))})}


#: example-robot-data's robots as tests/py/test_robot_any.py and test_robot_lock.py take them.
THIRD_PARTY = {"kinova": ("kinova_description/robots/kinova.urdf", "j2s6s200_end_effector", {}),
               "talos_left_arm": ("talos_data/robots/talos_left_arm.urdf",
                                  "gripper_left_base_link", {}),
               "b1_z1": ("b1_description/urdf/b1-z1.urdf", "gripperStator", {}),
               "tiago": ("tiago_description/robots/tiago.urdf", "arm_7_link",
                         {"locks": {"torso_lift_joint": 0.1}})}


def q0_search(runs: int, dist: Path) -> None:
    """The search alone: the robot read and mounted once, initial_configuration timed."""
    from importlib.metadata import distribution

    from freefloat.robot.arrange import initial_configuration
    from freefloat.robot.fmu_writer import start_values
    from freefloat.robot.pipeline import plan
    share = Path(distribution("example-robot-data").locate_file(
        "cmeel.prefix/share/example-robot-data/robots"))
    target = start_values(dist / "plant.fmu", "target.com")
    for name, (rel, ee, options) in THIRD_PARTY.items():
        p = plan(share / rel, ee, dist, **options)
        best = float("inf")
        for _ in range(runs):
            t0 = time.perf_counter()
            c = initial_configuration(p.robot, target_com=target)
            best = min(best, time.perf_counter() - t0)
        print(f"q0 search {name:15s} ({p.robot.n} joints): {best:.3f} s, best of {runs}; {c.how}")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3)
    args = parser.parse_args()
    dist = ROOT / "dist"
    q0_search(args.runs, dist)
    with tempfile.TemporaryDirectory() as tmp:
        ssps = {"dist": dist / "freefloat.ssp"}
        for name, (urdf, ee, options) in ROBOTS.items():
            t0 = time.perf_counter()
            w = write_fmus(urdf, ee, Path(tmp) / name, dist, **options)
            print(f"freefloat fmus {urdf.relative_to(ROOT)}: {time.perf_counter() - t0:.2f} s "
                  f"(amplitude {w.amplitude:g} m)")
            ssps[name] = Path(tmp) / name / "freefloat.ssp"
        best = {name: float("inf") for name in ssps}
        for _ in range(args.runs):
            for name, ssp in ssps.items():
                r = simulate(ssp, "SystemStructure", record=["controller.e_p"], progress=False)
                best[name] = min(best[name], r.wall_time)
        for name, wall in best.items():
            print(f"{name:8s} gradient variant, 20 s at 1 ms: loop {wall:.3f} s "
                  f"({wall / 20000 * 1e6:.1f} us a step), best of {args.runs}")
        print(f"chapter / dist: {best['chapter'] / best['dist']:.3f}")
        print(f"ur5 (6 joints) / chapter (7): {best['ur5'] / best['chapter']:.3f}, "
              f"ur5 / panda (7): {best['ur5'] / best['panda']:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
